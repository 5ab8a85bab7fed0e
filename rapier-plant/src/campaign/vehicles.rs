//! A sweep over vehicle files: `sweep.vehicles` (each run's controller model and plant from one
//! file, as a scenario's `vehicle =` gives them), `sweep.motor_time_constant_scale` (the
//! vehicle's own motor time constants times each factor, plant and controller alike) and
//! `sweep.profiles` (`ideal`: the paper's controller settings on an exact vehicle; `realistic`:
//! the derived settings, `tuning = 1`, with the noise, delay and mismatch of the scenario
//! `sweep.realistic_profile` names).
//!
//! One scenario per (vehicle, factor, profile) is built when the campaign is loaded, so a bad
//! vehicle file or profile is refused before any run, and each run only lays its fault on it.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use cosim::contract::StartValue;
use cosim::scenario::{vehicle, Scenario};
use quadrotor_model::{Mismatch, VehicleFile};
use quadrotor_plant::{envelope, SensorNoise};

/// The controller and plant settings a vehicle flies with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Profile {
    /// The paper's controller (`tuning = 0`, no actuator or filter settings), no sensor noise,
    /// no computation delay, the true vehicle equal to the model; the plant's motors have the
    /// vehicle's (scaled) time constants.
    Ideal,
    /// `tuning = 1` with the declared noise, one step of computation delay, the sensor noise
    /// and the true vehicle's factors of the profile scenario.
    Realistic,
}

impl Profile {
    /// The name the campaign file uses.
    pub fn name(self) -> &'static str {
        match self {
            Profile::Ideal => "ideal",
            Profile::Realistic => "realistic",
        }
    }
}

impl std::fmt::Display for Profile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What the realistic profile takes from its scenario (one source for the noise figures: the
/// scenario the realistic AR.Drone runs use).
#[derive(Debug, Clone, PartialEq)]
struct RealisticSettings {
    sensor_noise: SensorNoise,
    computation_delay_steps: usize,
    delay_steps: Option<StartValue>,
    mismatch: Mismatch,
}

impl RealisticSettings {
    fn from_scenario(sc: &Scenario) -> RealisticSettings {
        RealisticSettings {
            sensor_noise: sc.file.plant.sensor_noise,
            computation_delay_steps: sc.file.plant.computation_delay_steps,
            delay_steps: sc.file.parameters.get("actuator.delay_steps").copied(),
            mismatch: sc.file.true_vehicle.unwrap_or_default(),
        }
    }
}

/// The FMU's noise figures of the derivation rule, from the plant's noise table.
fn noise_parameters(n: &SensorNoise) -> [(&'static str, f64); 5] {
    [
        ("noise.attitude", n.euler),
        ("noise.body_rates", n.body_rates),
        ("noise.position", n.position),
        ("noise.velocity", n.velocity),
        ("noise.rotor_speed", n.rotor_speeds),
    ]
}

/// One (vehicle, factor, profile) of the campaign: what its report states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VehicleVariant {
    /// The vehicle file as the campaign names it.
    pub file: String,
    /// Its file stem (the `vehicle` column of runs.csv).
    pub stem: String,
    /// The vehicle's name in its file.
    pub name: String,
    /// Factor on the vehicle's motor time constants.
    pub motor_tau_scale: f64,
    /// The plant's motor time constants (up, down), s.
    pub motor_tau: [f64; 2],
    /// Profile.
    pub profile: Profile,
    /// The physical limits of the true vehicle (the plant's) along the base's references.
    pub limits: envelope::Limits,
}

/// The report's part of a vehicle sweep (in `campaign.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VehicleDetails {
    /// The references' amplitudes z (m), φ, θ, ψ (rad): the 100 % of the error percentages.
    pub amplitudes: [f64; 4],
    /// The variants, in run order (profile fastest, then factor, then vehicle).
    pub variants: Vec<VehicleVariant>,
    /// Whether the total-loss mode's entry threshold is each vehicle's hover limit.
    pub total_loss_at_hover_limit: bool,
}

/// The vehicle axes of a loaded sweep.
#[derive(Debug, Clone)]
pub(crate) struct VehicleAxes {
    /// Factors on the motor time constants.
    pub tau_scales: Vec<f64>,
    /// Profiles.
    pub profiles: Vec<Profile>,
    /// Number of vehicle files.
    pub count: usize,
    /// One scenario per variant, index `(vehicle · factors + factor) · profiles + profile`.
    pub scenarios: Vec<Scenario>,
    /// What the report states.
    pub details: VehicleDetails,
}

/// The fields of a sweep that configure the vehicle axes, as written.
pub(crate) struct VehicleFields<'a> {
    pub vehicles: &'a [PathBuf],
    pub tau_scales: &'a [f64],
    pub profiles: &'a [Profile],
    pub realistic_profile: Option<&'a Path>,
    pub total_loss_at_hover_limit: bool,
}

impl VehicleAxes {
    /// Validates the vehicle axes (`dir`: the campaign file's folder) and builds the variants
    /// on `base`. Errors: (field, message).
    pub(crate) fn new(
        f: &VehicleFields,
        base: &Scenario,
        dir: &Path,
    ) -> Result<Option<VehicleAxes>, (String, String)> {
        let bad = |field: &str, msg: String| Err((field.to_string(), msg));
        if f.vehicles.is_empty() {
            for (name, used) in [
                ("motor_time_constant_scale", !f.tau_scales.is_empty()),
                ("profiles", !f.profiles.is_empty()),
                ("realistic_profile", f.realistic_profile.is_some()),
                ("total_loss_at_hover_limit", f.total_loss_at_hover_limit),
            ] {
                if used {
                    return bad(
                        &format!("sweep.{name}"),
                        "applies to vehicle files: give `sweep.vehicles` too".into(),
                    );
                }
            }
            return Ok(None);
        }
        for (i, &s) in f.tau_scales.iter().enumerate() {
            // The range of a scenario's `[true_vehicle]` factors.
            if !(s.is_finite() && s > 0.0 && s < 10.0) {
                return bad(
                    &format!("sweep.motor_time_constant_scale[{i}]"),
                    format!("{s}: allowed (0, 10)"),
                );
            }
        }
        let tau_scales = if f.tau_scales.is_empty() {
            vec![1.0]
        } else {
            f.tau_scales.to_vec()
        };
        let profiles = if f.profiles.is_empty() {
            vec![Profile::Ideal]
        } else {
            f.profiles.to_vec()
        };
        let realistic =
            match (f.realistic_profile, profiles.contains(&Profile::Realistic)) {
                (Some(p), true) => {
                    let sc = Scenario::load(&dir.join(p))
                        .map_err(|e| ("sweep.realistic_profile".to_string(), e.to_string()))?;
                    Some(RealisticSettings::from_scenario(&sc))
                }
                (None, true) => return bad(
                    "sweep.realistic_profile",
                    "missing: profile `realistic` takes its sensor noise, delay and true-vehicle \
                     factors from a scenario, e.g. \"../scenarios/realistic-fault.toml\""
                        .into(),
                ),
                (Some(_), false) => {
                    return bad(
                        "sweep.realistic_profile",
                        "given, but `sweep.profiles` has no `realistic`".into(),
                    )
                }
                (None, false) => None,
            };
        let amplitudes = std::array::from_fn(|i| base.references[i].scale().unwrap_or(1.0));
        let mut scenarios = Vec::new();
        let mut variants = Vec::new();
        for (i, path) in f.vehicles.iter().enumerate() {
            let field = format!("sweep.vehicles[{i}]");
            let full = dir.join(path);
            let file = VehicleFile::load(&full)
                .map_err(|e| (field.clone(), format!("{}: {e}", full.display())))?;
            for &scale in &tau_scales {
                for &profile in &profiles {
                    let sc = variant(
                        base,
                        &file,
                        scale,
                        profile,
                        realistic.as_ref(),
                        f.total_loss_at_hover_limit,
                    )
                    .map_err(|m| (field.clone(), format!("{}: {m}", full.display())))?;
                    let motor_tau = match sc.file.plant.motor {
                        quadrotor_plant::MotorModel::FirstOrder {
                            time_constant,
                            time_constant_down,
                            ..
                        } => [time_constant, time_constant_down.unwrap_or(time_constant)],
                        quadrotor_plant::MotorModel::Ideal => [0.0, 0.0],
                    };
                    variants.push(VehicleVariant {
                        file: path.display().to_string(),
                        stem: path
                            .file_stem()
                            .map_or(String::new(), |s| s.to_string_lossy().into_owned()),
                        name: file.name.clone(),
                        motor_tau_scale: scale,
                        motor_tau,
                        profile,
                        limits: envelope::limits(
                            &sc.file.plant.params,
                            base.reference_trajectory(),
                        ),
                    });
                    scenarios.push(sc);
                }
            }
        }
        Ok(Some(VehicleAxes {
            tau_scales,
            profiles,
            count: f.vehicles.len(),
            scenarios,
            details: VehicleDetails {
                amplitudes,
                variants,
                total_loss_at_hover_limit: f.total_loss_at_hover_limit,
            },
        }))
    }

    /// Number of variants.
    pub(crate) fn len(&self) -> usize {
        self.scenarios.len()
    }
}

/// The base scenario with `file`'s vehicle, motors scaled by `scale`, in `profile`.
fn variant(
    base: &Scenario,
    file: &VehicleFile,
    scale: f64,
    profile: Profile,
    realistic: Option<&RealisticSettings>,
    total_loss_at_hover_limit: bool,
) -> Result<Scenario, String> {
    let mut sc = base.clone();
    let f = &mut sc.file;
    let model = file.vehicle();
    // The vehicle file is the one source of the model: whatever the base says of it goes.
    for (name, _) in vehicle::model_parameters(&model) {
        f.parameters.remove(name);
    }
    let told = "estimator.motor_time_constant";
    f.parameters.remove(told);
    let mut mismatch = match (profile, realistic) {
        (Profile::Realistic, Some(r)) => r.mismatch,
        _ => Mismatch::default(),
    };
    mismatch.motor_time_constant *= scale;
    let resolved = vehicle::resolve(file, &mismatch, false, &mut f.parameters)
        .map_err(|(field, m)| format!("{field}: {m}"))?;
    f.plant.params = resolved.plant_params;
    f.plant.motor = resolved
        .plant_motor
        .ok_or("no motor model resolved from the vehicle file")?;
    // The controller's motor model follows the plant's motors as `vehicle =` sets it (the mean
    // of up and down), scaled with them.
    f.parameters
        .insert(told.into(), StartValue::Real(file.motor.mean() * scale));
    match (profile, realistic) {
        (Profile::Realistic, Some(r)) => {
            f.parameters.insert("tuning".into(), StartValue::Integer(1));
            for (name, v) in noise_parameters(&r.sensor_noise) {
                f.parameters.insert(name.into(), StartValue::Real(v));
            }
            match r.delay_steps {
                Some(v) => f.parameters.insert("actuator.delay_steps".into(), v),
                None => f.parameters.remove("actuator.delay_steps"),
            };
            f.plant.sensor_noise = r.sensor_noise;
            f.plant.computation_delay_steps = r.computation_delay_steps;
        }
        (Profile::Realistic, None) => return Err("the realistic profile needs its scenario".into()),
        (Profile::Ideal, _) => {
            f.plant.sensor_noise = SensorNoise::default();
            f.plant.computation_delay_steps = 0;
        }
    }
    if total_loss_at_hover_limit {
        // Below 1/(T/W) of the model the rotor cannot carry its quarter of the weight: from
        // there on only the total-loss mode (three rotors, yaw given up) can hold the vehicle.
        f.parameters.insert(
            "total_loss.threshold".into(),
            StartValue::Real(1.0 / model.thrust_to_weight()),
        );
    }
    f.plant.validate().map_err(|e| e.to_string())?;
    Ok(sc)
}

/// The extra columns of a vehicle sweep's runs.csv, after the common ones.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VehicleColumns {
    /// The vehicle file's stem.
    pub vehicle: String,
    /// Factor on its motor time constants.
    pub motor_tau_scale: f64,
    /// Profile.
    pub profile: Profile,
    /// Peak |error| over the whole run (from t = 0, no transient excluded): z (m).
    pub peak_all_z: Option<f64>,
    /// φ (rad).
    pub peak_all_phi: Option<f64>,
    /// θ (rad).
    pub peak_all_theta: Option<f64>,
    /// ψ (rad, wrapped).
    pub peak_all_psi: Option<f64>,
}

impl VehicleColumns {
    /// Whole-run peaks z, φ, θ, ψ.
    pub fn peaks(&self) -> [Option<f64>; 4] {
        [
            self.peak_all_z,
            self.peak_all_phi,
            self.peak_all_theta,
            self.peak_all_psi,
        ]
    }
}

/// The header of the extra columns (the field names of [`VehicleColumns`]).
pub const VEHICLE_COLUMNS: &str =
    "vehicle,motor_tau_scale,profile,peak_all_z,peak_all_phi,peak_all_theta,peak_all_psi";
