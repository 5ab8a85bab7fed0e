//! The campaign file, its validation, and the parameters and scenario of each run.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use fmi_schema::fmi2::Causality;
use serde::{Deserialize, Serialize};

use super::common::{
    field_errors, fingerprint, load_base, require_fields, require_values, resolve_plant, SweepCheck,
};
use super::vehicles::{Profile, VehicleAxes, VehicleDetails, VehicleFields, VehicleVariant};
use super::{err, CampaignError};
use cosim::contract::{Allocation, StartValue};
use cosim::scenario::{step_count, Scenario, CHANNELS};
use fmi_import::Fmu;
use quadrotor_plant::envelope;
use quadrotor_plant::{FaultEvent, FaultKind, MotorModel, PlantKind, SensorNoise};
use serde::de::DeserializeOwned;

/// Loss levels, % of thrust effectiveness lost: a list, or `{ from, to, step }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Levels {
    /// Explicit values.
    List(Vec<f64>),
    /// `from`, `from + step`, … up to `to` (inclusive, to rounding).
    Range {
        /// First level, %.
        from: f64,
        /// Last level, %.
        to: f64,
        /// Increment, % (> 0).
        step: f64,
    },
}

impl Levels {
    fn values(&self) -> Result<Vec<f64>, CampaignError> {
        match self {
            Levels::List(v) => Ok(v.clone()),
            Levels::Range { from, to, step } => {
                if !(step.is_finite() && *step > 0.0 && from.is_finite() && to >= from) {
                    return err(format!(
                        "field `sweep.loss_percent`: from = {from}, to = {to}, step = {step}: \
                         allowed step in (0, inf) and from <= to"
                    ));
                }
                let n = ((to - from) / step + 1e-9).floor() as usize;
                // From the index, not a running sum, so 5 % steps land on 5, 10, … exactly.
                Ok((0..=n).map(|i| from + i as f64 * step).collect())
            }
        }
    }
}

/// The dimensions of the sweep. Each is a list; the campaign is their cartesian product.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Faulty rotor, 1..=4 (numbered as in eq. (6)).
    pub rotors: Vec<usize>,
    /// Loss of thrust effectiveness, % in [0, 100]: the fault's level is k = 1 − loss/100.
    pub loss_percent: Levels,
    /// `thrust` (propeller damage, invisible in the measured speed) and/or `speed` (motor
    /// degradation, the rotor spins at √k of its command).
    pub kinds: Vec<FaultKind>,
    /// Fault start times, s [default: 0].
    #[serde(default = "zero")]
    pub fault_times: Vec<f64>,
    /// The FMU's `allocation` parameter: 0 nominal, 1 estimated, 2 k_ext = true effectiveness.
    pub allocation: Vec<i64>,
    /// Model mismatch: the TRUE mass over the controller's model mass [default: 1].
    #[serde(default = "one")]
    pub mass_scale: Vec<f64>,
    /// Model mismatch: the TRUE inertias over the model's, all three axes [default: 1].
    #[serde(default = "one")]
    pub inertia_scale: Vec<f64>,
    /// Sensor-noise settings [default: the base scenario's].
    #[serde(default)]
    pub sensor_noise: Vec<SensorNoise>,
    /// Sets of FMU parameter overrides (e.g. `{ "gains.phi.k" = 300.0 }`) [default: none].
    #[serde(default)]
    pub gains: Vec<BTreeMap<String, f64>>,
    /// Time constants of the plant's first-order motors, s, in [0, 10] (0 = ideal motors)
    /// [default: the base scenario's motors]. Where the base scenario tells the controller its
    /// motors (`estimator.motor_time_constant`), the controller is told each value too.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub motor_time_constant: Vec<f64>,
    /// Monte Carlo: repeat every grid point with fresh random draws [default: none].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub monte_carlo: Option<MonteCarlo>,
    /// Vehicle files, relative to the campaign file: each run's controller model and plant
    /// from one of them, as a scenario's `vehicle =` gives them [default: the base's vehicle].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vehicles: Vec<PathBuf>,
    /// Factors in (0, 10) on each vehicle's motor time constants, the plant's motors and the
    /// controller's `estimator.motor_time_constant` alike [default: 1] (needs `vehicles`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub motor_time_constant_scale: Vec<f64>,
    /// `ideal` and/or `realistic` ([`Profile`]) [default: ideal] (needs `vehicles`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub profiles: Vec<Profile>,
    /// The scenario the realistic profile takes its sensor noise, computation delay and true
    /// vehicle factors from, relative to the campaign file (needed with `realistic`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub realistic_profile: Option<PathBuf>,
    /// Sets the total-loss mode's entry threshold to each vehicle's hover limit, 1/(T/W) of
    /// the model, so that beyond it the total-loss mode takes over [default: false].
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub total_loss_at_hover_limit: bool,
}

/// Monte Carlo draws: every point of the grid is run `draws` times, each run with its own
/// sensor-noise seed and, where a range is given, its true mass and inertia scales drawn
/// uniformly from it (instead of the grid's `mass_scale` / `inertia_scale`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonteCarlo {
    /// Runs per grid point, 1..=10⁷.
    pub draws: usize,
    /// `[low, high]` of the true mass over the model's, uniform; in (0, 100].
    #[serde(default)]
    pub mass_scale: Option<[f64; 2]>,
    /// `[low, high]` of the true inertias over the model's (all three axes alike), uniform.
    #[serde(default)]
    pub inertia_scale: Option<[f64; 2]>,
}

/// A uniform number in [0, 1) from a run's seed and a stream number (53 random bits).
fn uniform(seed: u64, stream: u64) -> f64 {
    (run_seed(seed, stream as usize) >> 11) as f64 / (1u64 << 53) as f64
}

fn zero() -> Vec<f64> {
    vec![0.0]
}

fn one() -> Vec<f64> {
    vec![1.0]
}

/// What "tracking kept" allows: the largest |error| per channel after the transient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Tolerance {
    /// Altitude, m.
    pub z: f64,
    /// Roll, rad.
    pub phi: f64,
    /// Pitch, rad.
    pub theta: f64,
    /// Yaw, rad.
    pub psi: f64,
}

impl Default for Tolerance {
    /// 10 % of the paper's reference amplitudes (1 m, 0.5 rad).
    fn default() -> Self {
        Tolerance {
            z: 0.1,
            phi: 0.05,
            theta: 0.05,
            psi: 0.05,
        }
    }
}

impl Tolerance {
    pub(crate) fn as_array(&self) -> [f64; 4] {
        [self.z, self.phi, self.theta, self.psi]
    }
}

fn default_transient() -> f64 {
    2.0
}

/// A campaign file (TOML), as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignFile {
    /// Short name [default: the file stem].
    #[serde(default)]
    pub name: Option<String>,
    /// What the campaign studies.
    #[serde(default)]
    pub description: Option<String>,
    /// Base scenario, relative to the campaign file: references, initial state, plant options.
    /// Its faults are replaced by the campaign's.
    pub base: PathBuf,
    /// Plant: `rapier` or `ode` [default: ode]; `--plant` overrides.
    #[serde(default)]
    pub plant: Option<String>,
    /// Simulated time per run, s [default: the base scenario's].
    #[serde(default)]
    pub duration: Option<f64>,
    /// Time after the fault excluded from the peak and RMS errors, s [default: 2].
    #[serde(default = "default_transient")]
    pub transient: f64,
    /// Campaign seed; run i's sensor-noise seed is derived from it and i.
    #[serde(default)]
    pub seed: u64,
    /// The sweep.
    pub sweep: SweepSpec,
    /// "Tracking kept" tolerances.
    #[serde(default)]
    pub tracking: Tolerance,
}

/// The parameters of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunParams {
    /// Run index, 0-based, in the campaign's cartesian order.
    pub index: usize,
    /// Faulty rotor 1..=4.
    pub rotor: usize,
    /// Loss of effectiveness, %.
    pub loss_percent: f64,
    /// Fault kind.
    pub kind: FaultKind,
    /// Fault time, s.
    pub fault_time: f64,
    /// `allocation` parameter.
    pub allocation: Allocation,
    /// True mass / model mass.
    pub mass_scale: f64,
    /// True inertia / model inertia.
    pub inertia_scale: f64,
    /// Index into `sweep.sensor_noise` (0 when not swept).
    pub noise: usize,
    /// Index into `sweep.gains` (0 when not swept).
    pub gains: usize,
    /// The plant's motor time constant, s (`None`: the base scenario's motors).
    pub motor_time_constant: Option<f64>,
    /// Index of the run's (vehicle, motor factor, profile) variant (`None`: no vehicle axes).
    pub vehicle: Option<usize>,
    /// Sensor-noise seed of this run.
    pub seed: u64,
}

/// A loaded, validated sweep campaign (the default kind).
#[derive(Debug, Clone)]
pub struct FaultSweep {
    /// Name.
    pub name: String,
    /// As written.
    pub file: CampaignFile,
    /// The base scenario (duration already set to the campaign's).
    pub base: Scenario,
    /// Plant used.
    pub plant: PlantKind,
    levels: Vec<f64>,
    noise: Vec<SensorNoise>,
    gains: Vec<BTreeMap<String, f64>>,
    motors: Vec<Option<f64>>,
    vehicles: Option<VehicleAxes>,
    /// Hash of the definition (campaign and base scenario), to check shards belong together.
    pub hash: String,
}

/// A run index read as digits in the mixed radix of a campaign's dimensions, fastest first.
pub(crate) struct IndexDigits(pub usize);

impl IndexDigits {
    /// The next digit, of a dimension of `n` values.
    pub(crate) fn take(&mut self, n: usize) -> usize {
        let i = self.0 % n;
        self.0 /= n;
        i
    }
}

/// SplitMix64: well-spread seeds from (campaign seed, run index).
fn run_seed(seed: u64, index: usize) -> u64 {
    let mut z = seed ^ (index as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl FaultSweep {
    /// Validates a sweep campaign's fields (`path` resolves `base` and names errors).
    pub(crate) fn new(
        file: CampaignFile,
        path: &Path,
        plant_override: Option<PlantKind>,
    ) -> Result<FaultSweep, CampaignError> {
        let bad = field_errors(path);
        let mut base = load_base(path, &file.base, &bad)?;
        if let Some(d) = file.duration {
            // The step is the base scenario's: whatever is wrong, the campaign's duration is.
            base.steps = step_count(d, base.file.step).map_err(|(_, m)| bad("duration", m))?;
            base.file.duration = d;
        }
        let duration = base.file.duration;
        let plant = resolve_plant(plant_override, file.plant.as_deref(), &bad)?;
        if !(file.transient.is_finite() && file.transient >= 0.0 && file.transient < duration) {
            return Err(bad(
                "transient",
                format!("{} s: allowed [0, duration = {duration}) s", file.transient),
            ));
        }
        let s = &file.sweep;
        require_fields!(s, &bad; rotors, kinds, fault_times, allocation, mass_scale, inertia_scale)?;
        let check = SweepCheck {
            bad: &bad,
            indexed: true,
        };
        check.each(
            "rotors",
            &s.rotors,
            |r| (1..=4).contains(&r),
            ": allowed 1..=4",
        )?;
        let levels = s.loss_percent.values()?;
        require_values(&[("loss_percent", levels.len())], &bad)?;
        check.each(
            "loss_percent",
            &levels,
            |l| l.is_finite() && (0.0..=100.0 + 1e-9).contains(&l),
            " %: allowed [0, 100] %",
        )?;
        for (i, k) in s.kinds.iter().enumerate() {
            if !k.uses_level() {
                return Err(bad(
                    &format!("sweep.kinds[{i}]"),
                    format!("{k:?} takes no level: allowed thrust, speed"),
                ));
            }
        }
        check.each(
            "fault_times",
            &s.fault_times,
            |t| t.is_finite() && t >= 0.0 && t <= duration,
            &format!(" s: allowed [0, duration = {duration}] s"),
        )?;
        check.each(
            "allocation",
            &s.allocation,
            |a| Allocation::from_code(a, "").is_ok(),
            ": allowed 0, 1, 2",
        )?;
        for (name, list) in [
            ("mass_scale", &s.mass_scale),
            ("inertia_scale", &s.inertia_scale),
        ] {
            check.each(
                name,
                list,
                |v| v.is_finite() && v > 0.0 && v <= 100.0,
                ": allowed (0, 100]",
            )?;
        }
        if let Some(mc) = &s.monte_carlo {
            if !(1..=10_000_000).contains(&mc.draws) {
                return Err(bad(
                    "sweep.monte_carlo.draws",
                    format!("{}: allowed 1..=10000000", mc.draws),
                ));
            }
            for (name, range) in [
                ("mass_scale", mc.mass_scale),
                ("inertia_scale", mc.inertia_scale),
            ] {
                if let Some([lo, hi]) = range {
                    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi && hi <= 100.0) {
                        return Err(bad(
                            &format!("sweep.monte_carlo.{name}"),
                            format!("[{lo}, {hi}]: allowed 0 < low <= high <= 100"),
                        ));
                    }
                }
            }
        }
        check.each(
            "motor_time_constant",
            &s.motor_time_constant,
            |t| t.is_finite() && (0.0..=10.0).contains(&t),
            " s: allowed [0, 10] s (0 = ideal motors)",
        )?;
        let motors: Vec<Option<f64>> = if s.motor_time_constant.is_empty() {
            vec![None]
        } else {
            s.motor_time_constant.iter().map(|&t| Some(t)).collect()
        };
        let dir = path.parent().unwrap_or(Path::new("."));
        let vehicles = VehicleAxes::new(
            &VehicleFields {
                vehicles: &s.vehicles,
                tau_scales: &s.motor_time_constant_scale,
                profiles: &s.profiles,
                realistic_profile: s.realistic_profile.as_deref(),
                total_loss_at_hover_limit: s.total_loss_at_hover_limit,
            },
            &base,
            dir,
        )
        .map_err(|(f, m)| bad(&f, m))?;
        if vehicles.is_some() {
            // Both would overwrite what a vehicle's profile sets.
            for (name, used) in [
                ("sensor_noise", !s.sensor_noise.is_empty()),
                ("motor_time_constant", !s.motor_time_constant.is_empty()),
            ] {
                if used {
                    return Err(bad(
                        &format!("sweep.{name}"),
                        "not with `sweep.vehicles`: the profile sets the noise and \
                         `motor_time_constant_scale` the vehicle's motors"
                            .into(),
                    ));
                }
            }
        }
        let noise = if s.sensor_noise.is_empty() {
            vec![base.file.plant.sensor_noise]
        } else {
            s.sensor_noise.clone()
        };
        for (i, n) in noise.iter().enumerate() {
            let mut p = base.file.plant.clone();
            p.sensor_noise = *n;
            p.validate()
                .map_err(|e| bad(&format!("sweep.sensor_noise[{i}]"), e.to_string()))?;
        }
        let gains = if s.gains.is_empty() {
            vec![BTreeMap::new()]
        } else {
            s.gains.clone()
        };
        for (i, g) in gains.iter().enumerate() {
            for (name, v) in g {
                if !v.is_finite() {
                    return Err(bad(
                        &format!("sweep.gains[{i}].{name}"),
                        format!("{v} is not finite"),
                    ));
                }
            }
        }
        let t = Tolerance::as_array(&file.tracking);
        for (i, v) in t.iter().enumerate() {
            if !(v.is_finite() && *v > 0.0) {
                return Err(bad(
                    &format!("tracking.{}", CHANNELS[i]),
                    format!("{v}: allowed (0, inf)"),
                ));
            }
        }
        let name = file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map_or("campaign".into(), |s| s.to_string_lossy().into_owned())
        });
        // The definition as resolved: the campaign, the base scenario as loaded and the plant.
        let mut definition = serde_json::json!({
            "campaign": &file,
            "base": &base.file,
            "plant": plant.name(),
            "levels": &levels,
        });
        if let Some(v) = &vehicles {
            // What the vehicle files resolved to belongs to the definition too.
            let files: Vec<&cosim::scenario::ScenarioFile> =
                v.scenarios.iter().map(|s| &s.file).collect();
            definition["vehicles"] = serde_json::json!(files);
        }
        let hash = fingerprint(&definition);
        Ok(FaultSweep {
            name,
            file,
            base,
            plant,
            levels,
            noise,
            gains,
            motors,
            vehicles,
            hash,
        })
    }

    /// Number of runs (the product of the dimension sizes).
    pub fn len(&self) -> usize {
        let s = &self.file.sweep;
        self.gains.len()
            * self.noise.len()
            * s.mass_scale.len()
            * s.inertia_scale.len()
            * s.fault_times.len()
            * s.kinds.len()
            * s.allocation.len()
            * s.rotors.len()
            * self.levels.len()
            * self.motors.len()
            * self.vehicles.as_ref().map_or(1, VehicleAxes::len)
            * s.monte_carlo.map_or(1, |m| m.draws)
    }

    /// Whether the campaign has no run (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The parameters of run `index` (loss level varies fastest, then rotor, allocation, kind,
    /// fault time, inertia, mass, noise, gains, motor time constant, profile, motor factor,
    /// vehicle).
    pub fn params(&self, index: usize) -> RunParams {
        let s = &self.file.sweep;
        let mut digits = IndexDigits(index);
        let mut take = |n: usize| digits.take(n);
        let loss = take(self.levels.len());
        let rotor = take(s.rotors.len());
        let allocation = take(s.allocation.len());
        let kind = take(s.kinds.len());
        let fault_time = take(s.fault_times.len());
        let inertia = take(s.inertia_scale.len());
        let mass = take(s.mass_scale.len());
        let noise = take(self.noise.len());
        let gains = take(self.gains.len());
        let motor = take(self.motors.len());
        let vehicle = self.vehicles.as_ref().map(|v| {
            let profile = take(v.profiles.len());
            let scale = take(v.tau_scales.len());
            let which = take(v.count);
            (which * v.tau_scales.len() + scale) * v.profiles.len() + profile
        });
        let seed = run_seed(self.file.seed, index);
        let (mut mass_scale, mut inertia_scale) = (s.mass_scale[mass], s.inertia_scale[inertia]);
        if let Some(mc) = &s.monte_carlo {
            // The draw index is the slowest dimension: it needs no name of its own, the seed
            // (derived from the run index) makes each draw different.
            let draw =
                |range: [f64; 2], stream| range[0] + (range[1] - range[0]) * uniform(seed, stream);
            if let Some(r) = mc.mass_scale {
                mass_scale = draw(r, 1);
            }
            if let Some(r) = mc.inertia_scale {
                inertia_scale = draw(r, 2);
            }
        }
        RunParams {
            index,
            rotor: s.rotors[rotor],
            loss_percent: self.levels[loss],
            kind: s.kinds[kind],
            fault_time: s.fault_times[fault_time],
            allocation: Allocation::from_code(s.allocation[allocation], "sweep.allocation")
                .expect("validated when loaded"),
            mass_scale,
            inertia_scale,
            noise,
            gains,
            motor_time_constant: self.motors[motor],
            vehicle,
            seed,
        }
    }

    /// The scenario of one run: the base with the run's fault, allocation, mismatch, noise,
    /// seed and parameter overrides.
    pub fn scenario(&self, p: &RunParams) -> Scenario {
        let mut sc = match (p.vehicle, &self.vehicles) {
            (Some(i), Some(v)) => v.scenarios[i].clone(),
            _ => self.base.clone(),
        };
        sc.name = format!("{}-{}", self.name, p.index);
        let f = &mut sc.file;
        f.plant.faults = vec![FaultEvent {
            time: p.fault_time,
            rotor: p.rotor,
            kind: p.kind,
            level: Some((1.0 - p.loss_percent / 100.0).clamp(0.0, 1.0)),
        }];
        f.parameters.insert(
            "allocation".into(),
            StartValue::Integer(p.allocation.code()),
        );
        for (name, v) in &self.gains[p.gains] {
            f.parameters.insert(name.clone(), StartValue::Real(*v));
        }
        let v = &mut f.plant.params;
        v.mass *= p.mass_scale;
        v.inertia_x *= p.inertia_scale;
        v.inertia_y *= p.inertia_scale;
        v.inertia_z *= p.inertia_scale;
        if p.vehicle.is_none() {
            f.plant.sensor_noise = self.noise[p.noise];
        }
        if let Some(t) = p.motor_time_constant {
            f.plant.motor = if t == 0.0 {
                MotorModel::Ideal
            } else {
                match f.plant.motor {
                    // The base's slew limit stays; both time constants take the swept value.
                    MotorModel::FirstOrder { slew_limit, .. } => MotorModel::FirstOrder {
                        time_constant: t,
                        time_constant_down: None,
                        slew_limit,
                    },
                    MotorModel::Ideal => MotorModel::first_order(t),
                }
            };
            let told = "estimator.motor_time_constant";
            if f.parameters.contains_key(told) {
                f.parameters.insert(told.into(), StartValue::Real(t));
            }
        }
        f.seed = p.seed;
        sc
    }

    /// Checks the parameter overrides against the FMU's variables, before any run.
    pub fn check_against(&self, fmu: &Fmu) -> Result<(), CampaignError> {
        for (i, g) in self.gains.iter().enumerate() {
            for name in g.keys() {
                match fmu.info().variable(name) {
                    Some(v) if v.causality == Causality::Parameter => {}
                    _ => {
                        return err(format!(
                            "field `sweep.gains[{i}].{name}`: not a parameter of the FMU"
                        ))
                    }
                }
            }
        }
        Ok(())
    }

    /// What the sweep's report states besides its rows.
    pub(crate) fn details(&self) -> SweepDetails {
        let b = &self.base;
        SweepDetails {
            plant: self.plant.name().to_string(),
            duration: b.file.duration,
            step: b.file.step,
            transient: self.file.transient,
            tolerance: self.file.tracking,
            references: b.references.iter().map(|r| r.describe()).collect(),
            noise_variants: self.noise.len(),
            gains_variants: self.gains.clone(),
            monte_carlo: self.file.sweep.monte_carlo,
            limits: envelope::limits(&b.file.plant.params, b.reference_trajectory()),
            vehicles: self.vehicles.as_ref().map(|v| v.details.clone()),
        }
    }

    /// The header line of its runs.csv (with the vehicle columns when it sweeps vehicles).
    pub(crate) fn csv_header(&self) -> &'static str {
        if self.vehicles.is_some() {
            super::rows::CSV_HEADER_VEHICLES
        } else {
            super::rows::CSV_HEADER
        }
    }

    /// The vehicle variant `i`'s description.
    pub(crate) fn vehicle_variant(&self, i: usize) -> Option<&VehicleVariant> {
        self.vehicles.as_ref()?.details.variants.get(i)
    }
}

/// What a sweep's report states besides its rows (part of its `campaign.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepDetails {
    /// Plant used.
    pub plant: String,
    /// Simulated time per run, s.
    pub duration: f64,
    /// Communication step, s.
    pub step: f64,
    /// Transient after the fault excluded from the errors, s.
    pub transient: f64,
    /// "Tracking kept" tolerances.
    pub tolerance: Tolerance,
    /// The references z, φ, θ, ψ, in words.
    pub references: Vec<String>,
    /// Number of sensor-noise variants.
    pub noise_variants: usize,
    /// Parameter-override variants.
    pub gains_variants: Vec<BTreeMap<String, f64>>,
    /// The Monte Carlo settings, for a Monte Carlo campaign.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub monte_carlo: Option<MonteCarlo>,
    /// The physical limits of the scenario (see [`envelope::limits`]).
    pub limits: envelope::Limits,
    /// Per vehicle variant, with `sweep.vehicles`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicles: Option<VehicleDetails>,
}

/// Deserialises a campaign file's table into its kind's struct; the error names the field.
pub(crate) fn from_table<T: DeserializeOwned>(
    table: toml::Table,
    where_: &str,
) -> Result<T, CampaignError> {
    serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        CampaignError(format!(
            "{where_}: field `{}`: {}",
            e.path(),
            e.inner().message().trim()
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_ranges_land_on_the_grid() {
        let v = Levels::Range {
            from: 0.0,
            to: 100.0,
            step: 5.0,
        }
        .values()
        .unwrap();
        assert_eq!(v.len(), 21);
        // Integers times 5 are exact in binary floating point.
        assert_eq!(v[12], 60.0);
        assert_eq!(v[20], 100.0);
    }

    #[test]
    fn seeds_differ_between_runs_and_repeat() {
        assert_ne!(run_seed(1, 0), run_seed(1, 1));
        assert_eq!(run_seed(7, 42), run_seed(7, 42));
    }
}
