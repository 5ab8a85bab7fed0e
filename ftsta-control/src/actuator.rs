//! Actuator-aware command shaping: the rotor commands that make first-order motors (time
//! constant τ, computation delay of whole steps) deliver the allocator's rotor speeds with a
//! chosen response time, with the yaw mode shaped so that the rotors' spin-up reaction torque
//! and their drag torque add up to the requested yaw torque. Derivation: `method.md`,
//! "Realistic actuators".
//!
//! Off by default ([`ActuatorConfig::response_time`] = 0): the commands are then the allocator's
//! unchanged, as in the paper.

use serde::{Deserialize, Serialize};

use crate::geometry::RotorGeometry;
use crate::params::{check_closed, ParamError, VehicleParams};

/// Largest accepted computation delay, communication steps.
pub const MAX_DELAY_STEPS: u32 = 1;

/// Lowest speed ratio √k used to turn a desired rotor speed into a command: below it a rotor
/// is taken as (nearly) lost and is commanded as if it had this ratio, so the division stays
/// bounded.
const MIN_SPEED_RATIO: f64 = 0.2;

/// Settings of the actuator-aware shaping.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorConfig {
    /// Response time T_c that the shaping asks of the rotor speeds (thrust, roll and pitch
    /// modes), s; 0 = off (commands as allocated, the paper). Effective only with a motor time
    /// constant τ > 0 (`estimator.motor_time_constant`); the command gain is τ/T_c (≥ 1).
    pub response_time: f64,
    /// Shape the yaw mode so that spin-up torque plus drag torque is the requested yaw torque
    /// (the yaw mode's speeds then follow with T_z = J_R/(2·K_m·ω̄) instead of T_c).
    pub spin_up_compensation: bool,
    /// Whole communication steps between the sample and the command taking effect (0 or 1).
    pub delay_steps: u32,
    /// Time constant with which the model's rotor speeds are pulled toward the measured ones,
    /// s; 0 = use the measured speeds directly.
    pub speed_observer_time_constant: f64,
}

impl ActuatorConfig {
    /// Refuses out-of-range settings, naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_closed("actuator.response_time", self.response_time, 0.0, 1e3)?;
        check_closed(
            "actuator.delay_steps",
            f64::from(self.delay_steps),
            0.0,
            f64::from(MAX_DELAY_STEPS),
        )?;
        check_closed(
            "actuator.speed_observer_time_constant",
            self.speed_observer_time_constant,
            0.0,
            1e3,
        )
    }

    /// Whether the shaping changes the commands, given the motor time constant τ (s).
    pub fn is_active(&self, motor_time_constant: f64) -> bool {
        self.response_time > 0.0 && motor_time_constant > 0.0
    }
}

/// The controller's model of its rotors: speeds now and the command in flight.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ActuatorState {
    /// Whether `speed` has been initialised from a measurement.
    pub initialised: bool,
    /// Model speed of each rotor at the current sample (after the measurement update), rad/s.
    pub speed: [f64; 4],
    /// The command issued last step, rad/s (with one step of delay: the one acting over the
    /// coming interval).
    pub in_flight: [f64; 4],
}

/// What the motors are predicted to do over the interval [t, t + h) that starts now.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RotorPrediction {
    /// Mean rotor speed over the interval, rad/s.
    pub mean_speed: [f64; 4],
    /// Speed change over the interval, rad/s (spin-up torque = −J_R·Σ c_i·Δω_i/h); 0 with ideal
    /// motors (τ = 0), whose jumps exert no torque in the model, as in the plant.
    pub speed_change: [f64; 4],
    /// Whether a shaped command fell outside [0, Ω_max] this step and was clipped.
    pub limited: bool,
}

/// First-order motor: speed after `h` from `w0` toward `target` with time constant `tau`
/// (exact for a target held over h), and the mean over the interval.
fn first_order(w0: f64, target: f64, tau: f64, h: f64) -> (f64, f64) {
    if h <= 0.0 {
        // No time passes (an evaluation without a step).
        return (w0, w0);
    }
    if tau <= 0.0 {
        return (target, target);
    }
    let a = (-h / tau).exp();
    let end = target + (w0 - target) * a;
    let mean = target + (w0 - target) * tau / h * (1.0 - a);
    (end, mean)
}

/// One step's shaping, between the measurement update and the command: the speeds at which
/// the new command starts to act and the gains of (L1)–(L3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shaping {
    /// Speed per unit command ρ̂_i, bounded below (see `MIN_SPEED_RATIO`).
    pub speed_ratio: [f64; 4],
    /// Speeds when the new command starts to act, (A4), rad/s.
    pub start: [f64; 4],
    /// Command gain G of the thrust, roll and pitch modes, (L1) (1 when the shaping is off).
    pub gain: f64,
    /// Command gain of the yaw mode, G_z of (L2) with the spin-up compensation, else G.
    pub yaw_gain: f64,
    /// Whether the shaping changes the commands (response time set, τ > 0).
    pub active: bool,
    /// Spin direction c_i per rotor (+1 counter-clockwise).
    spin: [f64; 4],
}

impl Shaping {
    /// (L3) unclipped: the commands, rad/s, that drive the allocator's commands `allocated`
    /// with the response times of (L1)–(L2); outside [0, Ω_max] when the overdrive does not fit.
    pub fn lag_compensate(&self, allocated: &[f64; 4]) -> [f64; 4] {
        let r = &self.speed_ratio;
        let dev: [f64; 4] = std::array::from_fn(|i| r[i] * allocated[i] - self.start[i]);
        // Yaw mode of the deviation (projection on the spin pattern, which is orthogonal to the
        // thrust, roll and pitch patterns of a "+" or "x" quadrotor).
        let yaw = (0..4).map(|i| self.spin[i] * dev[i]).sum::<f64>() / 4.0;
        std::array::from_fn(|i| {
            let target = self.start[i]
                + self.gain * (dev[i] - self.spin[i] * yaw)
                + self.yaw_gain * self.spin[i] * yaw;
            target / r[i]
        })
    }
}

/// The measurement update (A5) of the model speeds and the start speeds (A4) of this step, with
/// the gains of (L1)–(L2). `allocated` initialises the command in flight on the first step.
#[allow(clippy::too_many_arguments)]
pub fn prepare(
    config: &ActuatorConfig,
    params: &VehicleParams,
    geometry: &RotorGeometry,
    state: &mut ActuatorState,
    allocated: &[f64; 4],
    speed_ratio: &[f64; 4],
    measured: &[f64; 4],
    motor_time_constant: f64,
    h: f64,
) -> Shaping {
    let tau = motor_time_constant;
    let r = speed_ratio.map(|k| k.clamp(MIN_SPEED_RATIO, 1.0));
    if !state.initialised {
        state.initialised = true;
        state.speed = measured.map(|w| w.max(0.0));
        state.in_flight = *allocated;
    } else if config.speed_observer_time_constant > 0.0 {
        let gain = 1.0 - (-h / config.speed_observer_time_constant).exp();
        for (w, &m) in state.speed.iter_mut().zip(measured) {
            *w += gain * (m.max(0.0) - *w);
        }
    } else {
        state.speed = measured.map(|w| w.max(0.0));
    }
    // Speeds when the new command starts to act: after the command in flight, with a delay.
    let start: [f64; 4] = if config.delay_steps >= 1 {
        std::array::from_fn(|i| first_order(state.speed[i], r[i] * state.in_flight[i], tau, h).0)
    } else {
        state.speed
    };
    let active = config.is_active(tau);
    let gain = if active {
        (tau / config.response_time).max(1.0)
    } else {
        1.0
    };
    let mean = start.iter().sum::<f64>() / 4.0;
    let t_z = params.rotor_inertia / (2.0 * params.drag_coefficient * mean.max(1.0));
    // Without rotor inertia there is no spin-up lead to shape the yaw mode with.
    let yaw_gain = if active && config.spin_up_compensation && t_z > 0.0 {
        tau / t_z
    } else {
        gain
    };
    Shaping {
        speed_ratio: r,
        start,
        gain,
        yaw_gain,
        active,
        spin: std::array::from_fn(|i| geometry.rotors[i].spin.sign()),
    }
}

/// Issues `command` (rad/s, within [0, Ω_max]): the motors' predicted behaviour over
/// [t, t + h) — under the command in flight when delayed — and the model speeds advanced to
/// t + h. `limited`: whether the shaping had to cut the command back into [0, Ω_max].
pub fn advance(
    config: &ActuatorConfig,
    state: &mut ActuatorState,
    shaping: &Shaping,
    command: &[f64; 4],
    limited: bool,
    motor_time_constant: f64,
    h: f64,
) -> RotorPrediction {
    let tau = motor_time_constant;
    let r = &shaping.speed_ratio;
    // The interval [t, t + h) is driven by the command in flight (delay) or the new one.
    let acting = if config.delay_steps >= 1 {
        state.in_flight
    } else {
        *command
    };
    let mut prediction = RotorPrediction {
        limited,
        ..RotorPrediction::default()
    };
    for i in 0..4 {
        let (end, mean) = first_order(state.speed[i], r[i] * acting[i], tau, h);
        prediction.mean_speed[i] = mean;
        // Ideal motors jump to the command and, as in the plant, exert no spin-up torque.
        prediction.speed_change[i] = if tau > 0.0 { end - state.speed[i] } else { 0.0 };
        state.speed[i] = end;
    }
    state.in_flight = *command;
    prediction
}
