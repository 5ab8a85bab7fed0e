//! Plant configuration: the true vehicle, motors, faults, sensor noise, disturbance, ground, and
//! the initial state; their validation with errors that name the field and the allowed range.

use std::fmt;
use std::str::FromStr;

use quadrotor_model::{ParamError, VehicleParams};
use serde::{Deserialize, Serialize};

/// A plant configuration or initial state that cannot be simulated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// A field is outside its allowed range; `field` is the dotted path, e.g. `faults[0].rotor`.
    #[error("plant option `{field}` = {value} is out of range: allowed {allowed}")]
    Invalid {
        /// Dotted path of the offending field.
        field: String,
        /// The value that was given, as text.
        value: String,
        /// Human-readable allowed range or set.
        allowed: String,
    },
    /// A required field is missing.
    #[error("plant option `{field}` is required: {why}")]
    Missing {
        /// Dotted path of the missing field.
        field: String,
        /// Why it is needed.
        why: String,
    },
    /// An unknown plant name (see [`PlantKind`]).
    #[error("unknown plant `{0}`: allowed rapier, ode")]
    UnknownPlant(String),
}

impl PlantError {
    fn invalid(field: impl Into<String>, value: impl fmt::Display, allowed: &str) -> Self {
        PlantError::Invalid {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    /// Re-homes a [`ParamError`] from the vehicle parameters under `prefix` (e.g. `params`).
    fn from_param(prefix: &str, e: ParamError) -> Self {
        match e {
            ParamError::OutOfRange {
                field,
                value,
                allowed,
            } => PlantError::Invalid {
                field: format!("{prefix}.{field}"),
                value: value.to_string(),
                allowed,
            },
            ParamError::Parse(msg) => PlantError::Invalid {
                field: prefix.to_string(),
                value: msg,
                allowed: "valid vehicle parameters".to_string(),
            },
        }
    }
}

/// `lo <= v <= hi`, finite, else an error naming `field`.
fn check_closed(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), PlantError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(PlantError::invalid(field, v, &format!("[{lo}, {hi}]")))
    }
}

/// `lo < v` and finite, else an error naming `field`.
fn check_positive(field: &str, v: f64) -> Result<(), PlantError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(PlantError::invalid(field, v, "(0, inf)"))
    }
}

fn check_finite(field: &str, values: &[f64]) -> Result<(), PlantError> {
    for (i, v) in values.iter().enumerate() {
        if !v.is_finite() {
            return Err(PlantError::invalid(
                format!("{field}[{i}]"),
                v,
                "finite (-inf, inf)",
            ));
        }
    }
    Ok(())
}

/// How a rotor's speed follows its command.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MotorModel {
    /// The speed equals the (limited) command at once: the paper's assumption. The rotors'
    /// angular momentum then jumps with the command; its reaction on the airframe would be an
    /// impulse (infinite torque for no time), which the paper's model does not have either, so
    /// this plant applies no spin-up torque with ideal motors. Every motor model with a rate
    /// does (see [`crate::RotorWrench::spin_up_torque`]).
    #[default]
    Ideal,
    /// First-order lag `T·ω̇ = ω_target − ω`, T = `time_constant` (s) while speeding up and
    /// `time_constant_down` (default: the same) while slowing down, with |ω̇| at most
    /// `slew_limit` (rad/s², default: no limit).
    FirstOrder {
        /// Time constant T while the speed rises, s, in (0, inf).
        time_constant: f64,
        /// Time constant while the speed falls, s, in (0, inf); absent = `time_constant`.
        #[serde(default)]
        time_constant_down: Option<f64>,
        /// Largest |ω̇|, rad/s², in (0, inf); absent = no limit.
        #[serde(default)]
        slew_limit: Option<f64>,
    },
}

impl MotorModel {
    /// First-order motor with one time constant `time_constant` (s) up and down, no slew limit.
    pub fn first_order(time_constant: f64) -> Self {
        MotorModel::FirstOrder {
            time_constant,
            time_constant_down: None,
            slew_limit: None,
        }
    }
}

/// What a fault does to one rotor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FaultKind {
    /// Propeller damage: thrust and drag torque × `level`, speed as commanded (invisible in the
    /// measured rotor speed).
    Thrust,
    /// Motor degradation: the rotor spins at √`level`·commanded, so its thrust effectiveness is
    /// `level` and the measured speed shows it.
    Speed,
    /// The speed freezes at the value it has when the fault occurs (`level` ignored).
    Stuck,
    /// Total loss: no thrust, no torque, speed 0 (`level` ignored).
    Loss,
}

impl fmt::Display for FaultKind {
    /// The kind as scenario files spell it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FaultKind::Thrust => "thrust",
            FaultKind::Speed => "speed",
            FaultKind::Stuck => "stuck",
            FaultKind::Loss => "loss",
        })
    }
}

impl FaultKind {
    /// Whether this kind takes a `level`.
    pub fn uses_level(self) -> bool {
        matches!(self, FaultKind::Thrust | FaultKind::Speed)
    }
}

/// One fault event of the schedule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultEvent {
    /// Time at which the fault starts, s, in [0, inf).
    pub time: f64,
    /// Rotor number 1..=4, numbered as in eq. (6).
    pub rotor: usize,
    /// What happens to the rotor.
    pub kind: FaultKind,
    /// Thrust effectiveness k in [0, 1] for `thrust` and `speed`; ignored for `stuck`/`loss`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level: Option<f64>,
}

/// Standard deviations of zero-mean Gaussian noise added to each measured quantity (0 = exact).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorNoise {
    /// Position, each world axis, m.
    pub position: f64,
    /// Velocity, each world axis, m/s.
    pub velocity: f64,
    /// Each Euler angle, rad.
    pub euler: f64,
    /// Each body rate, rad/s.
    pub body_rates: f64,
    /// Each rotor speed, rad/s.
    pub rotor_speeds: f64,
}

impl SensorNoise {
    /// True when every standard deviation is zero (the measurement is the true state).
    pub fn is_none(&self) -> bool {
        self.position == 0.0
            && self.velocity == 0.0
            && self.euler == 0.0
            && self.body_rates == 0.0
            && self.rotor_speeds == 0.0
    }

    fn validate(&self) -> Result<(), PlantError> {
        let inf = f64::INFINITY;
        check_closed("sensor_noise.position", self.position, 0.0, inf)?;
        check_closed("sensor_noise.velocity", self.velocity, 0.0, inf)?;
        check_closed("sensor_noise.euler", self.euler, 0.0, inf)?;
        check_closed("sensor_noise.body_rates", self.body_rates, 0.0, inf)?;
        check_closed("sensor_noise.rotor_speeds", self.rotor_speeds, 0.0, inf)
    }
}

/// Time shape of a disturbance, multiplying its force and torque amplitudes.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum DisturbanceProfile {
    /// 1 at all times.
    #[default]
    Constant,
    /// 0 before `time`, 1 from `time` on.
    Step {
        /// Switch-on time, s, in [0, inf).
        time: f64,
    },
    /// sin(2π·`frequency`·t + `phase`).
    Sine {
        /// Frequency, Hz, in (0, inf).
        frequency: f64,
        /// Phase at t = 0, rad.
        #[serde(default)]
        phase: f64,
    },
}

impl DisturbanceProfile {
    /// The shape's value at time `t` (s).
    pub fn value(&self, t: f64) -> f64 {
        match *self {
            DisturbanceProfile::Constant => 1.0,
            DisturbanceProfile::Step { time } => {
                if t >= time {
                    1.0
                } else {
                    0.0
                }
            }
            DisturbanceProfile::Sine { frequency, phase } => {
                (std::f64::consts::TAU * frequency * t + phase).sin()
            }
        }
    }
}

/// An external force (world frame) and torque (body frame) acting on the airframe, e.g. wind.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Disturbance {
    /// Force amplitude on the centre of mass, world frame (z up), N.
    pub force: [f64; 3],
    /// Torque amplitude, body frame, N·m.
    pub torque: [f64; 3],
    /// Time shape.
    pub profile: DisturbanceProfile,
}

impl Disturbance {
    /// Force (world, N) and torque (body, N·m) at time `t` (s).
    pub fn at(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        let s = self.profile.value(t);
        (self.force.map(|f| f * s), self.torque.map(|m| m * s))
    }

    fn validate(&self) -> Result<(), PlantError> {
        check_finite("disturbance.force", &self.force)?;
        check_finite("disturbance.torque", &self.torque)?;
        match self.profile {
            DisturbanceProfile::Constant => Ok(()),
            DisturbanceProfile::Step { time } => {
                check_closed("disturbance.profile.time", time, 0.0, f64::INFINITY)
            }
            DisturbanceProfile::Sine { frequency, phase } => {
                check_positive("disturbance.profile.frequency", frequency)?;
                check_finite("disturbance.profile.phase", &[phase])
            }
        }
    }
}

/// Everything about the simulated vehicle and its world. `Default` is the paper's setting:
/// Table 1 vehicle, ideal motors, no faults, no noise, no disturbance, no yaw damping, no ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantConfig {
    /// The TRUE vehicle; may differ from the controller's model (model mismatch).
    pub params: VehicleParams,
    /// Motor dynamics.
    pub motor: MotorModel,
    /// Fault schedule.
    pub faults: Vec<FaultEvent>,
    /// Measurement noise (applied by [`crate::SensorModel`], not by the plant itself).
    pub sensor_noise: SensorNoise,
    /// External force/torque, if any.
    pub disturbance: Option<Disturbance>,
    /// Aerodynamic yaw damping c: torque −c·r about body z, N·m·s/rad, in [0, inf).
    pub yaw_damping: f64,
    /// Whether a ground plane exists; touching it is a crash.
    pub ground: bool,
    /// Height of the ground plane, world z, m.
    pub ground_height: f64,
    /// Plant integration substeps per `step(dt)` call, 1..=1000.
    pub substeps: usize,
    /// Whole communication steps between the sample a command is computed from and the command
    /// taking effect (the flight computer's computation and transport delay), 0..=100. Applied
    /// by the co-simulation host, which holds the commands in flight; 0 = the paper's setting.
    pub computation_delay_steps: usize,
}

impl Default for PlantConfig {
    fn default() -> Self {
        PlantConfig {
            params: VehicleParams::default(),
            motor: MotorModel::Ideal,
            faults: Vec::new(),
            sensor_noise: SensorNoise::default(),
            disturbance: None,
            yaw_damping: 0.0,
            ground: false,
            ground_height: 0.0,
            substeps: 1,
            computation_delay_steps: 0,
        }
    }
}

/// Largest accepted `computation_delay_steps`: a tenth of a second at 1 kHz.
pub const MAX_DELAY_STEPS: usize = 100;

/// Largest accepted `substeps`: beyond it a 1 kHz loop would be slower than real time.
pub const MAX_SUBSTEPS: usize = 1000;

impl PlantConfig {
    /// Checks every field, naming the first offending one with its allowed range.
    pub fn validate(&self) -> Result<(), PlantError> {
        self.params
            .validate()
            .map_err(|e| PlantError::from_param("params", e))?;
        if let MotorModel::FirstOrder {
            time_constant,
            time_constant_down,
            slew_limit,
        } = self.motor
        {
            check_positive("motor.time_constant", time_constant)?;
            if let Some(down) = time_constant_down {
                check_positive("motor.time_constant_down", down)?;
            }
            if let Some(slew) = slew_limit {
                check_positive("motor.slew_limit", slew)?;
            }
        }
        for (i, f) in self.faults.iter().enumerate() {
            let path = format!("faults[{i}]");
            check_closed(&format!("{path}.time"), f.time, 0.0, f64::INFINITY)?;
            if !(1..=4).contains(&f.rotor) {
                return Err(PlantError::invalid(
                    format!("{path}.rotor"),
                    f.rotor,
                    "1, 2, 3 or 4",
                ));
            }
            match (f.kind.uses_level(), f.level) {
                (true, Some(k)) => check_closed(&format!("{path}.level"), k, 0.0, 1.0)?,
                (true, None) => {
                    return Err(PlantError::Missing {
                        field: format!("{path}.level"),
                        why: "thrust and speed faults need the thrust effectiveness k in [0, 1]"
                            .to_string(),
                    })
                }
                // Ignored, but a NaN there is still a typo worth reporting.
                (false, Some(k)) if !k.is_finite() => {
                    return Err(PlantError::invalid(
                        format!("{path}.level"),
                        k,
                        "[0, 1] (ignored for stuck/loss)",
                    ))
                }
                (false, _) => {}
            }
        }
        self.sensor_noise.validate()?;
        if let Some(d) = &self.disturbance {
            d.validate()?;
        }
        check_closed("yaw_damping", self.yaw_damping, 0.0, f64::INFINITY)?;
        check_finite("ground_height", &[self.ground_height])?;
        if !(1..=MAX_SUBSTEPS).contains(&self.substeps) {
            return Err(PlantError::invalid(
                "substeps",
                self.substeps,
                &format!("1..={MAX_SUBSTEPS}"),
            ));
        }
        if self.computation_delay_steps > MAX_DELAY_STEPS {
            return Err(PlantError::invalid(
                "computation_delay_steps",
                self.computation_delay_steps,
                &format!("0..={MAX_DELAY_STEPS}"),
            ));
        }
        Ok(())
    }
}

/// Where the vehicle starts. `Default`: at rest at the origin, level.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialState {
    /// Centre-of-mass position, world frame (z up), m.
    pub position: [f64; 3],
    /// Centre-of-mass velocity, world frame, m/s.
    pub velocity: [f64; 3],
    /// ZYX Euler angles [φ, θ, ψ] of eq. (1), rad.
    pub euler: [f64; 3],
    /// Angular velocity, body frame [p, q, r], rad/s.
    pub body_rates: [f64; 3],
}

impl InitialState {
    /// Refuses non-finite values and pitch at or beyond ±90° (where ZYX angles are singular).
    pub fn validate(&self) -> Result<(), PlantError> {
        check_finite("initial_state.position", &self.position)?;
        check_finite("initial_state.velocity", &self.velocity)?;
        check_finite("initial_state.euler", &self.euler)?;
        check_finite("initial_state.body_rates", &self.body_rates)?;
        let half_pi = std::f64::consts::FRAC_PI_2;
        if self.euler[1].abs() >= half_pi {
            return Err(PlantError::invalid(
                "initial_state.euler[1]",
                self.euler[1],
                "(-pi/2, pi/2)",
            ));
        }
        Ok(())
    }
}

/// Which integrator simulates the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlantKind {
    /// rapier3d rigid body with forces at the rotor mount points.
    #[default]
    Rapier,
    /// Newton–Euler equations with fixed-step RK4, independent of rapier.
    Ode,
}

impl PlantKind {
    /// Both kinds, for iteration and help texts.
    pub const ALL: [PlantKind; 2] = [PlantKind::Rapier, PlantKind::Ode];

    /// The lowercase name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Rapier => "rapier",
            PlantKind::Ode => "ode",
        }
    }
}

impl fmt::Display for PlantKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PlantKind {
    type Err = PlantError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "rapier" => Ok(PlantKind::Rapier),
            "ode" | "rk4" => Ok(PlantKind::Ode),
            _ => Err(PlantError::UnknownPlant(s.to_string())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_round_trips_through_toml() {
        let c = PlantConfig::default();
        c.validate().unwrap();
        let text = toml::to_string(&c).unwrap();
        let back: PlantConfig = toml::from_str(&text).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn plant_kind_parses_case_insensitively() {
        assert_eq!("Rapier".parse::<PlantKind>().unwrap(), PlantKind::Rapier);
        assert_eq!("ode".parse::<PlantKind>().unwrap(), PlantKind::Ode);
        let e = "bullet".parse::<PlantKind>().unwrap_err().to_string();
        assert!(e.contains("bullet") && e.contains("rapier, ode"), "{e}");
    }
}
