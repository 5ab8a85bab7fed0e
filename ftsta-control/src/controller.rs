//! The four sliding-mode channels (z, φ, θ, ψ), the equivalent control with body rates
//! converted to Euler-angle rates, and the closed step: control law → allocation → estimator.

use serde::{Deserialize, Serialize};

use crate::actuator::{ActuatorConfig, ActuatorState};
use crate::allocation::{AllocationMode, Allocator};
use crate::detector::{DetectorConfig, DetectorState};
use crate::estimator::{EstimatorConfig, EstimatorState};
use crate::geometry::RotorGeometry;
use crate::observer::{FilterConfig, FilterState};
use crate::params::{ParamError, VehicleParams};
pub use crate::signals::{Measurements, Reference};
use crate::sliding::{ChannelGains, SwitchingLaw};

/// Channel order used by every `[f64; 4]` indexed by channel: z, φ, θ, ψ.
pub const CHANNELS: [&str; 4] = ["z", "phi", "theta", "psi"];

/// Gains of the four channels, in the order z, φ, θ, ψ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gains {
    /// Altitude channel.
    pub z: ChannelGains,
    /// Roll channel.
    pub phi: ChannelGains,
    /// Pitch channel.
    pub theta: ChannelGains,
    /// Yaw channel.
    pub psi: ChannelGains,
}

/// Everything that configures a [`FlightController`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ControllerConfig {
    /// Vehicle model used by the equivalent control and the allocator.
    pub params: VehicleParams,
    /// λ and k per channel.
    pub gains: Gains,
    /// Switching law (sign, continuous, super-twisting).
    pub switching: SwitchingLaw,
    /// Which rotor effectiveness the allocator uses.
    pub allocation: AllocationMode,
    /// Loss-of-effectiveness estimator settings.
    pub estimator: EstimatorConfig,
    /// Actuator-aware command shaping (lag compensation, spin-up torque, delay); off by default.
    #[serde(default)]
    pub actuator: ActuatorConfig,
    /// Measurement filters (noise-aware feedback); off by default.
    #[serde(default)]
    pub filter: FilterConfig,
    /// Thrust-fault detection from the attitude dynamics (allocation 1); off by default.
    #[serde(default)]
    pub detector: DetectorConfig,
}

/// One sample of the controller's inputs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ControllerInputs {
    /// Sensor data.
    pub measurements: Measurements,
    /// References.
    pub reference: Reference,
    /// Rotor effectiveness supplied from outside, used with [`AllocationMode::External`].
    pub k_ext: [f64; 4],
}

impl Default for ControllerInputs {
    fn default() -> Self {
        ControllerInputs {
            measurements: Measurements::default(),
            reference: Reference::default(),
            k_ext: [1.0; 4],
        }
    }
}

/// One sample of the controller's outputs.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ControllerOutputs {
    /// Rotor speed commands, within [0, Ω_max], rad/s.
    pub omega_cmd: [f64; 4],
    /// Virtual controls U1..U4 (N, N·m, body frame) that `omega_cmd` produces with the
    /// effectiveness in use.
    pub u: [f64; 4],
    /// Sliding variables s = ė + λe, eq. (13), channel order z, φ, θ, ψ.
    pub s: [f64; 4],
    /// Rotor effectiveness the allocator used.
    pub k_est: [f64; 4],
    /// A rotor limit was hit or an axis was given up.
    pub saturated: bool,
}

/// The controller's internal state: plain data, printable, comparable and serializable.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ControllerState {
    /// Super-twisting integral term w per channel (acceleration units: m/s², rad/s²).
    pub sta_integral: [f64; 4],
    /// Loss-of-effectiveness estimator.
    pub estimator: EstimatorState,
    /// Rotor commands issued by the previous step (what the measured speeds respond to), rad/s.
    pub last_omega_cmd: [f64; 4],
    /// Whether `last_omega_cmd` holds a command (false before the first step).
    pub has_last_command: bool,
    /// Axes (z, φ, θ, ψ) that the allocator could not deliver last step, with the sign of the
    /// shortfall (requested − achieved): used to stop the integral winding up.
    pub shortfall_sign: [f64; 4],
    /// The command issued the step before `last_omega_cmd`, rad/s: with one step of
    /// computation delay, the one the measured speeds answer.
    pub before_last_omega_cmd: [f64; 4],
    /// Length of the previous step, s (0 before the first): the interval the measured rotor
    /// speeds and the filters' predictions answer.
    pub last_step: f64,
    /// The controller's model of its rotors (actuator-aware shaping).
    pub actuator: ActuatorState,
    /// Measurement filters.
    pub filter: FilterState,
    /// Thrust-fault detector.
    #[serde(default)]
    pub detector: DetectorState,
}

impl ControllerState {
    /// Whether every number of the state is finite (a restored state must be, or the next step
    /// would fly a NaN).
    pub fn is_finite(&self) -> bool {
        let a = &self.actuator;
        let f = &self.filter;
        let e = &self.estimator;
        [
            &self.sta_integral[..],
            &e.k_hat,
            &e.expected_speed,
            &self.last_omega_cmd,
            &self.shortfall_sign,
            &self.before_last_omega_cmd,
            &[self.last_step],
            &a.speed,
            &a.in_flight,
            &f.euler,
            &f.position,
            &f.velocity,
            &f.body_rates,
            &f.accel_bias,
            &f.angular_bias,
            &f.predicted_accel,
            &f.predicted_angular,
        ]
        .iter()
        .all(|v| v.iter().all(|x| x.is_finite()))
            && self.detector.is_finite()
    }
}

/// The fault-tolerant super-twisting sliding-mode controller with control allocation.
#[derive(Debug, Clone)]
pub struct FlightController {
    config: ControllerConfig,
    geometry: RotorGeometry,
    allocator: Allocator,
    state: ControllerState,
    /// The filters' gains for the last step length (not state: a function of it).
    lag_gains: LagGains,
}

/// The gains `1 − e^(−h/T)` of the exactly discretised first-order lags of one step (estimator
/// filter, motor model, detector filter) for the step length `h` they were computed for. Every
/// step of a fixed-step run has the same `h`, and the time constants are fixed for the
/// controller's life, so `exp` runs only when `h` changes (the gains are the same numbers).
#[derive(Debug, Clone, Copy)]
struct LagGains {
    /// The step length they hold for (NaN: none yet, equal to no step).
    interval: f64,
    estimator: f64,
    motor: f64,
    detector: f64,
}

impl LagGains {
    const NONE: LagGains = LagGains {
        interval: f64::NAN,
        estimator: 0.0,
        motor: 0.0,
        detector: 0.0,
    };

    /// The gains for `interval`, recomputed when it is not the last one.
    fn for_interval(&mut self, config: &ControllerConfig, interval: f64) -> LagGains {
        if interval.to_bits() != self.interval.to_bits() {
            *self = LagGains {
                interval,
                estimator: crate::estimator::lag_gain(interval, config.estimator.time_constant),
                motor: crate::estimator::motor_gain(interval, &config.estimator),
                detector: crate::estimator::lag_gain(interval, config.detector.time_constant),
            };
        }
        *self
    }
}

/// What a step needs of the controller besides its state (so the state can be advanced in
/// place while these are read).
struct Law<'a> {
    config: &'a ControllerConfig,
    geometry: &'a RotorGeometry,
    allocator: &'a Allocator,
}

/// An input sample or step that the controller refuses, naming the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputError {
    /// A non-finite input value.
    #[error("input `{field}` = {value} is not finite: allowed (-inf, inf) excluding NaN")]
    NotFinite {
        /// Name of the input.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A step size that is not positive and finite.
    #[error("step size {0} is out of range: allowed (0, inf)")]
    BadStep(f64),
}

/// Smallest |cos| used when dividing by cos φ·cos θ (altitude) or cos θ (Euler kinematics): the
/// ZYX parametrisation is singular at θ = ±90°, where no altitude controller can work either.
const MIN_COS: f64 = 0.1;

fn safe_cos(c: f64) -> f64 {
    if c.abs() < MIN_COS {
        MIN_COS.copysign(if c == 0.0 { 1.0 } else { c })
    } else {
        c
    }
}

impl Default for Gains {
    /// Tuned on the paper's scenarios (ideal motors, 1 kHz, Table 1): the fault transient before
    /// the estimator converges is a large matched disturbance (a 60 % thrust loss on rotor 4 is
    /// ≈ 50 rad/s² of roll acceleration), which the super-twisting term must absorb quickly, hence
    /// k in the hundreds of rad/s³ on the attitude channels. With slow motors (first-order lag of
    /// tens of ms, which the control law does not model) lower gains chatter less.
    fn default() -> Self {
        Gains {
            z: ChannelGains {
                lambda: 12.0,
                k: 30.0,
            },
            phi: ChannelGains {
                lambda: 30.0,
                k: 500.0,
            },
            theta: ChannelGains {
                lambda: 30.0,
                k: 500.0,
            },
            psi: ChannelGains {
                lambda: 20.0,
                k: 500.0,
            },
        }
    }
}

impl Gains {
    /// Gains of channel `i` in the order z, φ, θ, ψ.
    pub fn channel(&self, i: usize) -> &ChannelGains {
        match i {
            0 => &self.z,
            1 => &self.phi,
            2 => &self.theta,
            _ => &self.psi,
        }
    }

    /// Refuses non-positive gains, naming e.g. `gains.phi.lambda`.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (i, name) in CHANNELS.iter().enumerate() {
            self.channel(i).validate(&format!("gains.{name}"))?;
        }
        Ok(())
    }
}

impl Default for ControllerConfig {
    fn default() -> Self {
        ControllerConfig {
            params: VehicleParams::default(),
            gains: Gains::default(),
            switching: SwitchingLaw::SuperTwisting,
            allocation: AllocationMode::Estimated,
            estimator: EstimatorConfig::default(),
            actuator: ActuatorConfig::default(),
            filter: FilterConfig::default(),
            detector: DetectorConfig::default(),
        }
    }
}

impl ControllerConfig {
    /// Validates every part, naming the first offending field.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.params.validate()?;
        self.gains.validate()?;
        self.switching.validate()?;
        self.estimator.validate()?;
        self.actuator.validate()?;
        self.filter.validate()?;
        self.detector.validate()
    }
}

impl ControllerInputs {
    /// Refuses NaN and ±Inf, naming the input as the FMU's variable table does.
    pub fn validate(&self) -> Result<(), InputError> {
        let m = &self.measurements;
        let r = &self.reference;
        // Every step validates its inputs: one branch-free pass first (`v·0` is ±0 for a
        // finite `v`, NaN otherwise), the field-by-field search only to name a bad value.
        fn zero<const N: usize>(a: &[f64; N]) -> f64 {
            a.iter().fold(0.0, |acc, v| acc + v * 0.0)
        }
        let zero_if_finite = zero(&m.position)
            + zero(&m.velocity)
            + zero(&m.euler)
            + zero(&m.body_rates)
            + zero(&m.rotor_speeds)
            + zero(&r.value)
            + zero(&r.rate)
            + zero(&r.accel)
            + zero(&self.k_ext)
            + m.quaternion.map_or(0.0, |q| zero(&q));
        if zero_if_finite == 0.0 {
            return Ok(());
        }
        let named: [(&'static str, &[f64]); 8] = [
            ("x, y, z", &m.position),
            ("vx, vy, vz", &m.velocity),
            ("phi, theta, psi", &m.euler),
            ("p, q, r", &m.body_rates),
            ("omega_meas", &m.rotor_speeds),
            ("ref (value)", &r.value),
            ("ref (first derivative)", &r.rate),
            ("ref (second derivative)", &r.accel),
        ];
        for (field, values) in named {
            if let Some(&value) = values.iter().find(|v| !v.is_finite()) {
                return Err(InputError::NotFinite { field, value });
            }
        }
        if let Some(&value) = m.quaternion.iter().flatten().find(|v| !v.is_finite()) {
            return Err(InputError::NotFinite {
                field: "q.w, q.x, q.y, q.z",
                value,
            });
        }
        if let Some(&value) = self.k_ext.iter().find(|v| !v.is_finite()) {
            return Err(InputError::NotFinite {
                field: "k_ext",
                value,
            });
        }
        Ok(())
    }
}

/// What one evaluation of the control law produces before the state is advanced.
struct Evaluation {
    outputs: ControllerOutputs,
    /// Requested − achieved per channel, in U units.
    shortfall: [f64; 4],
    /// Channels the allocator had no authority over this sample.
    uncontrolled: [bool; 4],
}

impl FlightController {
    /// A controller with validated `config`, internal state at rest.
    pub fn new(config: ControllerConfig) -> Result<Self, ParamError> {
        config.validate()?;
        let geometry = RotorGeometry::from_params(&config.params);
        Ok(FlightController {
            allocator: Allocator::new(&config.params, &geometry),
            geometry,
            config,
            state: ControllerState::default(),
            lag_gains: LagGains::NONE,
        })
    }

    /// The configuration in use.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// The rotor layout the mixer is derived from.
    pub fn geometry(&self) -> &RotorGeometry {
        &self.geometry
    }

    /// The allocator in use.
    pub fn allocator(&self) -> &Allocator {
        &self.allocator
    }

    /// Replaces the gains (tunable during a run); the state is kept.
    pub fn set_gains(&mut self, gains: Gains) -> Result<(), ParamError> {
        gains.validate()?;
        self.config.gains = gains;
        Ok(())
    }

    /// Switches the allocation mode (tunable during a run).
    pub fn set_allocation_mode(&mut self, mode: AllocationMode) {
        self.config.allocation = mode;
    }

    /// The internal state.
    pub fn state(&self) -> &ControllerState {
        &self.state
    }

    /// Restores an internal state taken with [`FlightController::state`].
    pub fn set_state(&mut self, state: ControllerState) {
        self.state = state;
    }

    /// The thrust effectiveness per rotor that allocation 1 and the loss mode's automatic entry
    /// see: the speed-based estimate k̂ (unclipped, eqs. (30)–(31)) times the thrust-fault
    /// detector's estimate where the detector is enabled.
    pub fn effectiveness_estimate(&self) -> [f64; 4] {
        let k = self.state.estimator.k_hat;
        if self.config.detector.enabled {
            let d = self.state.detector.effectiveness();
            std::array::from_fn(|i| k[i] * d[i])
        } else {
            k
        }
    }

    /// The parts of the controller a step reads.
    fn law(&self) -> Law<'_> {
        Law {
            config: &self.config,
            geometry: &self.geometry,
            allocator: &self.allocator,
        }
    }

    /// Back to the initial state (integrals zero, effectiveness 1, no previous command).
    pub fn reset(&mut self) {
        self.state = ControllerState::default();
    }

    /// The outputs for this input sample with the current state, without advancing it.
    pub fn evaluate(&self, inputs: &ControllerInputs) -> Result<ControllerOutputs, InputError> {
        inputs.validate()?;
        // The filters and the shaping advance on a copy; no time passes since the previous
        // step's end is assumed for them (their prediction over the previous interval was made
        // when that step was taken).
        let mut state = self.state;
        Ok(self
            .law()
            .compute_realistic(inputs, &mut state, 0.0, 0.0)
            .outputs)
    }

    /// One sampled-data step: folds the measured rotor speeds into the estimator (they answer the
    /// previous command), computes the command to hold over `[t, t + dt)` from this sample, and
    /// advances the super-twisting integrals to `t + dt`.
    pub fn step(
        &mut self,
        inputs: &ControllerInputs,
        dt: f64,
    ) -> Result<ControllerOutputs, InputError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(InputError::BadStep(dt));
        }
        inputs.validate()?;
        Ok(self.step_validated(inputs, dt))
    }

    /// [`FlightController::step`] for inputs that passed [`ControllerInputs::validate`] and a
    /// finite `dt > 0`, as the supervisor has checked them already (the check is not repeated on
    /// every step).
    pub(crate) fn step_validated(
        &mut self,
        inputs: &ControllerInputs,
        dt: f64,
    ) -> ControllerOutputs {
        // The state advances in place: nothing below fails or reads the state as it was.
        let FlightController {
            config,
            geometry,
            allocator,
            state: next,
            lag_gains,
        } = self;
        let law = Law {
            config,
            geometry,
            allocator,
        };
        // The measured speeds answer the command that acted over the interval just ended, of
        // the previous step's length (with one step of delay: the command before last).
        let interval = if next.last_step > 0.0 {
            next.last_step
        } else {
            dt
        };
        if next.has_last_command {
            let acted = if config.actuator.delay_steps >= 1 {
                &next.before_last_omega_cmd
            } else {
                &next.last_omega_cmd
            };
            let gains = lag_gains.for_interval(config, interval);
            next.estimator.update_with_gains(
                &config.estimator,
                acted,
                &inputs.measurements.rotor_speeds,
                gains.estimator,
                gains.motor,
            );
        }
        if config.detector.enabled {
            // Raw (unfiltered) gyro and tachometer samples: the detector does its own filtering,
            // and the measurement filters' predictions already assume healthy rotors.
            let gain = lag_gains.for_interval(config, interval).detector;
            next.detector.update(
                &config.detector,
                &config.params,
                geometry,
                &inputs.measurements.body_rates,
                &inputs.measurements.rotor_speeds,
                config.estimator.motor_time_constant,
                interval,
                gain,
            );
        }
        let eval = law.compute_realistic(inputs, next, interval, dt);
        let law = config.switching;
        for i in 0..4 {
            let gains = config.gains.channel(i);
            let rate = law.integral_rate(gains, eval.outputs.s[i]);
            // Conditional integration: while the allocator cannot deliver this axis in the
            // direction the integral pushes, hold it (no wind-up during rotor saturation).
            // An axis with no authority at all (yaw with a dead rotor) holds its integral too.
            let winds_up =
                eval.uncontrolled[i] || (eval.outputs.saturated && rate * eval.shortfall[i] > 0.0);
            if !winds_up {
                next.sta_integral[i] += rate * dt;
            }
        }
        next.before_last_omega_cmd = if next.has_last_command {
            next.last_omega_cmd
        } else {
            eval.outputs.omega_cmd
        };
        next.last_omega_cmd = eval.outputs.omega_cmd;
        next.last_step = dt;
        next.has_last_command = true;
        next.shortfall_sign = eval.shortfall.map(crate::sliding::sign);
        eval.outputs
    }
}

/// Yaw-rate error, rad/s, above which a given-up, lost yaw axis brakes the spin instead of
/// tracking the angle (G3): the precession torque (P1) of a slower spin is below 1e-3 of any
/// vehicle file's roll and pitch authority.
const SPIN_BRAKE_RATE: f64 = 0.5;

/// Yaw error, rad, beyond which a given-up yaw axis counts as lost for (G3): eight times the
/// tracking tolerance (0.05 rad), five times Table 3's ψ peak; the fault transients of the
/// vehicles campaign stay below it (measured in the crate docs).
const YAW_LOST_ANGLE: f64 = 0.4;

/// Yaw-rate error, rad/s, beyond which a given-up yaw axis counts as lost for (G3) whatever its
/// angle: sixteen times the references' largest yaw rate (0.25 rad/s), where (P1) reaches 1–3 %
/// of the vehicle files' roll and pitch authority.
const YAW_LOST_RATE: f64 = 4.0;

/// Full-scale control of each axis, [N, N·m, N·m, N·m]: the units in which a shortfall counts.
fn axis_scale(p: &crate::params::VehicleParams) -> [f64; 4] {
    [
        p.mass * p.gravity,
        p.thrust_coefficient * p.omega_max.powi(2) * p.arm_length,
        p.thrust_coefficient * p.omega_max.powi(2) * p.arm_length,
        p.drag_coefficient * p.omega_max.powi(2),
    ]
}

/// Errors up to which (S7) waits for yaw strictly, m and rad: 2 cm (the references' 0.5 m/s start
/// over 40 ms, one motor τ of the 450-class frame) and 0.05 rad (the campaigns' yaw tolerance).
const STRICT_YAW_ALTITUDE_ERROR: f64 = 0.02;
const STRICT_YAW_ANGLE_ERROR: f64 = 0.05;

/// Shortfall increase, per axis full scale, that (S7) counts as a cost: 1e-3, below one step's
/// noise in the request.
const AXIS_COST_TOLERANCE: f64 = 1e-3;

/// Bisection steps on the overdrive factor λ of (S5): 2⁻¹² of the overdrive, finer than the
/// noise it is made of.
const OVERDRIVE_BISECTION_STEPS: usize = 12;

/// The lag compensation carried into the allocation (S1)–(S4): where the new command starts to
/// act and the command gain per virtual control.
struct Compensation {
    /// Speeds at which the new command starts to act, (A4), rad/s.
    start: [f64; 4],
    /// Speed per unit command ρ̂_i.
    speed_ratio: [f64; 4],
    /// Command gains of U1..U4: G, G, G and the yaw mode's G_z.
    gain: [f64; 4],
    /// Share μ of the law's thrust change `U1* − U1_start` that is requested, (S6); 1 = all.
    thrust_share: f64,
    /// Thrust, N, below which a cut thrust change is not taken, (S7): the request is at least
    /// `min(U1*, thrust_floor)` (0: no floor, (S6)).
    thrust_floor: f64,
}

impl Compensation {
    /// (S1) The virtual controls of the start speeds as the allocator models them:
    /// `B·diag(k)·(ω_start/ρ̂)²`.
    fn start_controls(&self, b: &nalgebra::Matrix4<f64>, k: &[f64; 4]) -> [f64; 4] {
        let a: [f64; 4] = std::array::from_fn(|i| {
            let u = self.start[i] / self.speed_ratio[i];
            k[i].clamp(0.0, 1.0) * u * u
        });
        std::array::from_fn(|j| (0..4).map(|i| b[(j, i)] * a[i]).sum())
    }
}

impl Law<'_> {
    /// The control law with the realistic-vehicle parts around it (each a no-op while off):
    /// the measurements through the filters (`interval`: time since the previous sample), the
    /// law and allocation on the filtered sample, then the allocator's commands shaped for
    /// lagging motors over the coming step `dt`. Updates the filter and actuator state in
    /// `state`. See the crate docs, "Realistic actuators and measurements".
    fn compute_realistic(
        &self,
        inputs: &ControllerInputs,
        state: &mut ControllerState,
        interval: f64,
        dt: f64,
    ) -> Evaluation {
        let cfg = &self.config;
        if !cfg.filter.is_active() && !cfg.actuator.is_active(cfg.estimator.motor_time_constant) {
            // The paper's controller, bit for bit.
            return self.compute(inputs, state, None);
        }
        let mut filtered = *inputs;
        filtered.measurements = crate::observer::filter_measurements(
            &cfg.filter,
            &mut state.filter,
            &inputs.measurements,
            interval,
        );
        let mut eval = self.compute(&filtered, state, None);
        // Speed per unit command: what the estimator measures (a fault-unaware controller
        // assumes healthy rotors).
        let speed_ratio = match cfg.allocation {
            AllocationMode::Nominal => [1.0; 4],
            _ => state.estimator.speed_ratio(&cfg.estimator),
        };
        let tau = cfg.estimator.motor_time_constant;
        let shaping = crate::actuator::prepare(
            &cfg.actuator,
            &cfg.params,
            self.geometry,
            &mut state.actuator,
            &eval.outputs.omega_cmd,
            &speed_ratio,
            &inputs.measurements.rotor_speeds,
            tau,
            dt,
        );
        let command = if shaping.active {
            let shaped = shaping.lag_compensate(&eval.outputs.omega_cmd);
            let fits = shaped
                .iter()
                .all(|u| (0.0..=cfg.params.omega_max).contains(u));
            if fits && !eval.outputs.saturated {
                shaped
            } else {
                // A limit in the way: the compensation goes through the allocator, so its box
                // and priorities act on the command sent (S1)–(S7).
                // The overdrive of thrust, roll and pitch (gain 1 + λ·(G − 1) on them) is cut
                // before yaw is given up (S5): the largest λ in [0, 1] at which nothing is.
                let with_floor = |lambda: f64, thrust_share: f64, thrust_floor: f64| {
                    let g = 1.0 + lambda * (shaping.gain - 1.0);
                    let compensation = Compensation {
                        start: shaping.start,
                        speed_ratio: shaping.speed_ratio,
                        gain: [g, g, g, shaping.yaw_gain],
                        thrust_share,
                        thrust_floor,
                    };
                    self.compute(&filtered, state, Some(&compensation))
                };
                let with = |lambda: f64, thrust_share: f64| with_floor(lambda, thrust_share, 0.0);
                // The largest x in [0, 1] at which `at(x)` meets every axis, given that x = 0
                // does (`low`).
                let largest_fitting = |low: Evaluation, at: &dyn Fn(f64) -> Evaluation| {
                    let (mut lo, mut hi) = (0.0, 1.0);
                    let mut best = low;
                    for _ in 0..OVERDRIVE_BISECTION_STEPS {
                        let mid = 0.5 * (lo + hi);
                        let e = at(mid);
                        if e.outputs.saturated {
                            hi = mid;
                        } else {
                            lo = mid;
                            best = e;
                        }
                    }
                    best
                };
                let full = with(1.0, 1.0);
                eval = if !full.outputs.saturated {
                    full
                } else {
                    let none = with(0.0, 1.0);
                    if !none.outputs.saturated {
                        largest_fitting(none, &|lambda| with(lambda, 1.0))
                    } else {
                        // (S6) a limit even without overdrive: the thrust change is cut before
                        // an axis is given up, unless holding the thrust does not help either
                        // (then thrust, roll and pitch first, as the allocator ranks them).
                        let held = with(0.0, 0.0);
                        if held.outputs.saturated {
                            self.cut_thrust_change_for_yaw(
                                &filtered,
                                state,
                                &shaping,
                                &with_floor,
                                full,
                            )
                        } else {
                            largest_fitting(held, &|mu| with(0.0, mu))
                        }
                    }
                };
                eval.outputs.omega_cmd
            }
        } else {
            eval.outputs.omega_cmd
        };
        let prediction = crate::actuator::advance(
            &cfg.actuator,
            &mut state.actuator,
            &shaping,
            &command,
            false,
            tau,
            dt,
        );
        crate::observer::predict_accelerations(
            &mut state.filter,
            &cfg.params,
            self.geometry,
            &prediction,
            dt,
        );
        eval.outputs.omega_cmd = command;
        eval
    }

    /// (S7) of the crate docs: with an axis given up even at the held thrust, the largest share
    /// of the thrust change whose yaw torque, spin-up reaction included, stays as close to the
    /// request as the rule there says (`full` when yaw is already lost or μ = 1 meets it).
    fn cut_thrust_change_for_yaw(
        &self,
        filtered: &ControllerInputs,
        state: &ControllerState,
        shaping: &crate::actuator::Shaping,
        with_floor: &dyn Fn(f64, f64, f64) -> Evaluation,
        full: Evaluation,
    ) -> Evaluation {
        let m = &filtered.measurements;
        let psi_error = crate::angle::wrap_to_pi(m.euler[2] - filtered.reference.value[3]);
        if psi_error.abs() > YAW_LOST_ANGLE {
            // Yaw already lost (beyond the four-axis limit): a thrust cut to protect it would
            // only let the vehicle sink.
            return full;
        }
        let k = self.effectiveness(filtered, state);
        let start_yaw = Compensation {
            start: shaping.start,
            speed_ratio: shaping.speed_ratio,
            gain: [1.0; 4],
            thrust_share: 1.0,
            thrust_floor: 0.0,
        }
        .start_controls(self.allocator.matrix(), &k)[3];
        let p = &self.config.params;
        let [phi, theta, _] = m.euler;
        let floor = p.mass * p.gravity / safe_cos(phi.cos() * theta.cos());
        let base = with_floor(1.0, 0.0, floor);
        let yaw_request = base.outputs.u[3] + base.shortfall[3];
        let mut allowed = base.shortfall.map(f64::abs);
        // While altitude and yaw are still tracked the thrust change waits for yaw strictly (no
        // yaw worse than with the thrust held); beyond, up to the start speeds' own torque.
        let z_error = m.position[2] - filtered.reference.value[0];
        if z_error.abs() > STRICT_YAW_ALTITUDE_ERROR || psi_error.abs() > STRICT_YAW_ANGLE_ERROR {
            allowed[3] = allowed[3].max((yaw_request - start_yaw).abs());
        }
        let scale = axis_scale(p);
        let no_worse = |e: &Evaluation| {
            (1..4).all(|j| e.shortfall[j].abs() <= allowed[j] + AXIS_COST_TOLERANCE * scale[j])
        };
        if no_worse(&full) {
            return full;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut best = base;
        for _ in 0..OVERDRIVE_BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            let e = with_floor(1.0, mid, floor);
            if no_worse(&e) {
                lo = mid;
                best = e;
            } else {
                hi = mid;
            }
        }
        best
    }

    /// The effectiveness the allocator uses for this sample.
    // Inlined: it runs on every step of the paper's law, and (S7) calling it too made it a call.
    #[inline(always)]
    fn effectiveness(&self, inputs: &ControllerInputs, state: &ControllerState) -> [f64; 4] {
        match self.config.allocation {
            AllocationMode::Nominal => [1.0; 4],
            AllocationMode::Estimated if self.config.detector.enabled => {
                let k = state.estimator.effectiveness(&self.config.estimator);
                let d = state.detector.effectiveness();
                std::array::from_fn(|i| k[i] * d[i])
            }
            AllocationMode::Estimated => state.estimator.effectiveness(&self.config.estimator),
            AllocationMode::External => inputs.k_ext.map(|k| k.clamp(0.0, 1.0)),
        }
    }

    /// The allocation of `request` with effectiveness `k`; with a `compensation`, of the
    /// lag-compensated request (S2), its achieved controls mapped back (S4).
    fn allocate(
        &self,
        request: &[f64; 4],
        k: &[f64; 4],
        compensation: Option<&Compensation>,
    ) -> crate::allocation::Allocation {
        let Some(c) = compensation else {
            return self.allocator.allocate(request, k);
        };
        let u_start = c.start_controls(self.allocator.matrix(), k);
        let mut request = *request;
        request[0] = (u_start[0] + c.thrust_share * (request[0] - u_start[0]))
            .max(request[0].min(c.thrust_floor));
        let compensated: [f64; 4] =
            std::array::from_fn(|j| u_start[j] + c.gain[j] * (request[j] - u_start[j]));
        let mut alloc = self.allocator.allocate(&compensated, k);
        alloc.achieved =
            std::array::from_fn(|j| u_start[j] + (alloc.achieved[j] - u_start[j]) / c.gain[j]);
        alloc
    }

    fn compute(
        &self,
        inputs: &ControllerInputs,
        state: &ControllerState,
        compensation: Option<&Compensation>,
    ) -> Evaluation {
        let p = &self.config.params;
        let m = &inputs.measurements;
        let r = &inputs.reference;
        let [phi, theta, psi] = m.euler;
        let [wx, wy, wz] = m.body_rates;
        let (sphi, cphi) = phi.sin_cos();
        let (sth, cth) = theta.sin_cos();
        let cth_safe = safe_cos(cth);
        let tth = sth / cth_safe;

        // Euler-angle rates from body rates, η̇ = W(η)·ω (ZYX): the paper's model uses φ̇, θ̇, ψ̇
        // where a gyro gives p, q, r.
        let phi_dot = wx + sphi * tth * wy + cphi * tth * wz;
        let theta_dot = cphi * wy - sphi * wz;
        let psi_dot = (sphi * wy + cphi * wz) / cth_safe;

        let values = [m.position[2], phi, theta, psi];
        let rates = [m.velocity[2], phi_dot, theta_dot, psi_dot];
        let law = self.config.switching;
        let mut s = [0.0; 4];
        let mut accel = [0.0; 4];
        for i in 0..4 {
            let gains = self.config.gains.channel(i);
            let mut e = values[i] - r.value[i];
            if i == 3 {
                // Yaw error on the circle, so a reference across ±π does not turn the long way.
                e = crate::angle::wrap_to_pi(e);
            }
            let e_dot = rates[i] - r.rate[i];
            s[i] = crate::sliding::surface(e, e_dot, gains.lambda);
            // ṡ = ẍ − ẍ_d + λė; asking ṡ = v gives ẍ = ẍ_d − λė + v (eqs. (15)–(18) resolved).
            let v = law.switching_term(gains, s[i], state.sta_integral[i]);
            accel[i] = r.accel[i] - gains.lambda * e_dot + v;
        }

        // Altitude, eq. (15): z̈ = cos φ cos θ·U1/m − g.
        let u1 = p.mass * (p.gravity + accel[0]) / safe_cos(cphi * cth);

        // Attitude: desired η̈ → desired body angular acceleration ω̇ = E(η)·η̈ + Ė·η̇ with
        // E = W⁻¹ (p = φ̇ − sθ ψ̇, q = cφ θ̇ + sφ cθ ψ̇, r = −sφ θ̇ + cφ cθ ψ̇), then Euler's equations
        // with the rotor gyroscopic term give the torques (eqs. (16)–(18) resolved).
        let (pdd, tdd, sdd) = (accel[1], accel[2], accel[3]);
        let wdot_x = pdd - sth * sdd - cth * theta_dot * psi_dot;
        let wdot_y = cphi * tdd + sphi * cth * sdd - sphi * phi_dot * theta_dot
            + cphi * cth * phi_dot * psi_dot
            - sphi * sth * theta_dot * psi_dot;
        let wdot_z_for = |sdd: f64| {
            -sphi * tdd + cphi * cth * sdd
                - cphi * phi_dot * theta_dot
                - sphi * cth * phi_dot * psi_dot
                - cphi * sth * theta_dot * psi_dot
        };
        let wdot_z = wdot_z_for(sdd);
        let (ix, iy, iz) = (p.inertia_x, p.inertia_y, p.inertia_z);
        // Rotor angular momentum along body z, h = J_R·Σ spin_i·ω_i; its gyroscopic torque on the
        // body is −ω × (h·e_z).
        let h = p.rotor_inertia * self.geometry.net_rotor_speed(&m.rotor_speeds);
        let tau_x = ix * wdot_x + (iz - iy) * wy * wz + wy * h;
        let tau_y = iy * wdot_y + (ix - iz) * wz * wx - wx * h;
        let tau_z = iz * wdot_z + (iy - ix) * wx * wy;

        let mut request = [u1, tau_x, tau_y, tau_z];
        let k = self.effectiveness(inputs, state);
        let mut alloc = self.allocate(&request, &k, compensation);
        let yaw_given_up = alloc.yaw_given_up;
        // Yaw given up, lost (angle or rate) and its rate off the reference: the yaw torque left
        // is spent on the rate alone, ψ̈ = ψ̈_d − λ_ψ·(ψ̇ − ψ̇_d) (G3), not on the wrapped angle,
        // whose λ_ψ·e term asks for up to λ_ψ·π of spin, and the spin costs roll and pitch
        // torque ∝ ψ̇² (P1) (the crate docs, "Roll and pitch when yaw is given up").
        // Tested only with yaw given up: the wrapped angle costs an fmod on every step otherwise.
        let psi_rate_error = psi_dot - r.rate[3];
        let yaw_lost = || {
            crate::angle::wrap_to_pi(psi - r.value[3]).abs() > YAW_LOST_ANGLE
                || psi_rate_error.abs() > YAW_LOST_RATE
        };
        if yaw_given_up && psi_rate_error.abs() > SPIN_BRAKE_RATE && yaw_lost() {
            let sdd_brake = r.accel[3] - self.config.gains.psi.lambda * psi_rate_error;
            request[3] = iz * wdot_z_for(sdd_brake) + (iy - ix) * wx * wy;
            alloc = self.allocate(&request, &k, compensation);
        }
        // Yaw given up: ψ̈ will not be the one requested, and ṗ, q̇ carry ψ̈ through
        // −sθ·ψ̈ and sφ·cθ·ψ̈. Recompute the roll and pitch torques for the ψ̈ the allocated yaw
        // torque gives (from the r-row of Euler's equations and of ω̇ = E·η̈ + Ė·η̇), then
        // allocate again; the roll/pitch change moves the achievable yaw torque a little, so
        // the pass is repeated once with the new achieved yaw.
        if yaw_given_up {
            for _ in 0..2 {
                let wdot_z_achieved = (alloc.achieved[3] - (iy - ix) * wx * wy) / iz;
                let sdd_achieved = (wdot_z_achieved
                    + sphi * tdd
                    + cphi * phi_dot * theta_dot
                    + sphi * cth * phi_dot * psi_dot
                    + cphi * sth * theta_dot * psi_dot)
                    / safe_cos(cphi * cth);
                let dx = -sth * (sdd_achieved - sdd);
                let dy = sphi * cth * (sdd_achieved - sdd);
                request[1] = tau_x + ix * dx;
                request[2] = tau_y + iy * dy;
                alloc = self.allocate(&request, &k, compensation);
            }
        }
        let scale = axis_scale(p);
        // The yaw integral's anti-windup answers the tracking request, not the brake of (G3).
        request[3] = tau_z;
        let mut shortfall = [0.0; 4];
        for i in 0..4 {
            let d = request[i] - alloc.achieved[i];
            // Differences at rounding level are not a shortfall.
            if d.abs() > 1e-9 * scale[i] {
                shortfall[i] = d;
            }
        }
        Evaluation {
            outputs: ControllerOutputs {
                omega_cmd: alloc.omega,
                u: alloc.achieved,
                s,
                k_est: k,
                saturated: alloc.saturated,
            },
            shortfall,
            uncontrolled: alloc.uncontrolled,
        }
    }
}

#[cfg(test)]
mod compensation_tests {
    use super::*;

    /// The lag compensation's shaping for the law's uncompensated command at `state` (a copy
    /// of its actuator state advances), as `compute_realistic` prepares it, 1 ms step.
    fn shaping_for(
        law: &Law,
        inputs: &ControllerInputs,
        state: &ControllerState,
        speed_ratio: &[f64; 4],
    ) -> crate::actuator::Shaping {
        let mut s0 = *state;
        let primary = law.compute(inputs, &s0, None);
        crate::actuator::prepare(
            &law.config.actuator,
            &law.config.params,
            law.geometry,
            &mut s0.actuator,
            &primary.outputs.omega_cmd,
            speed_ratio,
            &inputs.measurements.rotor_speeds,
            law.config.estimator.motor_time_constant,
            1e-3,
        )
    }

    /// The 450-class frame of `vehicles/f450.toml` with 40 ms motors and the lag compensation
    /// at T_c = 6 ms, yaw mode shaped.
    fn f450() -> FlightController {
        let mut c = ControllerConfig {
            params: quadrotor_model::VehicleFile::load(
                &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles/f450.toml"),
            )
            .unwrap_or_else(|e| panic!("{e}"))
            .vehicle(),
            ..ControllerConfig::default()
        };
        c.estimator.motor_time_constant = 0.04;
        c.actuator.response_time = 0.006;
        c.actuator.spin_up_compensation = true;
        FlightController::new(c).unwrap()
    }

    /// U = B·diag(k)·ω², B written out by hand for this layout (rotor 1 at −x, 2 at −y, 3 at
    /// +x, 4 at +y: torque r × K_f·ω²·e_z; 2 and 4 yaw positive), independently of the
    /// geometry module.
    fn controls(p: &VehicleParams, k: &[f64; 4], w: &[f64; 4]) -> [f64; 4] {
        let f: [f64; 4] = std::array::from_fn(|i| k[i] * w[i] * w[i]);
        let (kf, km, l) = (p.thrust_coefficient, p.drag_coefficient, p.arm_length);
        [
            kf * (f[0] + f[1] + f[2] + f[3]),
            kf * l * (f[3] - f[1]),
            kf * l * (f[0] - f[2]),
            km * (-f[0] + f[1] - f[2] + f[3]),
        ]
    }

    #[test]
    fn the_compensated_request_is_what_the_command_delivers_and_yaw_yields_first() {
        let ctl = f450();
        let p = ctl.config().params;
        let k = [1.0, 1.0, 1.0, 0.4];
        let rho = k.map(f64::sqrt);
        let start = [600.0, 640.0, 600.0, 620.0];
        let gain = [0.04 / 0.006, 0.04 / 0.006, 0.04 / 0.006, 0.11];
        let comp = Compensation {
            start,
            speed_ratio: rho,
            gain,
            thrust_share: 1.0,
            thrust_floor: 0.0,
        };
        let u_start = controls(&p, &k, &std::array::from_fn(|i| start[i] / rho[i]));
        let law = ctl.law();
        // A small step in roll: the overdrive fits, and the command delivers U_start + Γ·(U* −
        // U_start) exactly (relative 1e-9: the rounding of a 4×4 solve), and reports U* back.
        let mut request = u_start;
        request[1] += 0.002;
        let a = law.allocate(&request, &k, Some(&comp));
        assert!(!a.saturated, "{a:?}");
        let got = controls(&p, &k, &a.omega);
        for j in 0..4 {
            let want = u_start[j] + gain[j] * (request[j] - u_start[j]);
            assert!((got[j] - want).abs() <= 1e-9 * u_start[0], "{j}: {got:?}");
            assert!(
                (a.achieved[j] - request[j]).abs() <= 1e-8 * u_start[0],
                "{j}"
            );
        }
        // A roll step that needs rotor 4 beyond Ω_max once overdriven by G = 6.7: the command
        // stays in [0, Ω_max], thrust, roll and pitch are delivered as compensated, and only
        // yaw falls short.
        let mut request = u_start;
        request[1] += 0.12;
        request[3] -= 0.01;
        let a = law.allocate(&request, &k, Some(&comp));
        assert!(a.saturated && a.yaw_given_up, "{a:?}");
        assert!(
            a.omega.iter().all(|w| (0.0..=p.omega_max).contains(w)),
            "{a:?}"
        );
        let got = controls(&p, &k, &a.omega);
        for j in 0..3 {
            let want = u_start[j] + gain[j] * (request[j] - u_start[j]);
            assert!((got[j] - want).abs() <= 1e-9 * u_start[0], "{j}: {got:?}");
        }
        let want_yaw = u_start[3] + gain[3] * (request[3] - u_start[3]);
        assert!((got[3] - want_yaw).abs() > 1e-6, "{got:?}");
    }

    #[test]
    fn the_overdrive_yields_before_yaw_is_given_up() {
        let ctl = f450();
        let law = ctl.law();
        let cfg = *ctl.config();
        let p = cfg.params;
        let mut state = ControllerState::default();
        // Rotor 4 at k = 0.4, known to the allocator; every rotor at the hover speed.
        state.estimator.k_hat = [1.0, 1.0, 1.0, 0.4];
        let hover = (p.mass * p.gravity / (4.0 * p.thrust_coefficient)).sqrt();
        let mut inputs = ControllerInputs::default();
        inputs.measurements.position = [0.0, 0.0, 2.0];
        inputs.measurements.rotor_speeds = [hover; 4];
        inputs.reference.value[0] = 2.0;
        let mut found = 0;
        // Roll steps of growing size: find those where the full overdrive makes the allocator
        // give up yaw while the uncompensated request does not (the case (S5) decides).
        for step in [0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2] {
            inputs.reference.value[1] = -step;
            let k = law.effectiveness(&inputs, &state);
            let shaping = shaping_for(&law, &inputs, &state, &k.map(f64::sqrt));
            let at = |g: f64| Compensation {
                start: shaping.start,
                speed_ratio: shaping.speed_ratio,
                gain: [g, g, g, shaping.yaw_gain],
                thrust_share: 1.0,
                thrust_floor: 0.0,
            };
            let full = law.compute(&inputs, &state, Some(&at(shaping.gain)));
            let none = law.compute(&inputs, &state, Some(&at(1.0)));
            if !full.outputs.saturated || none.outputs.saturated {
                continue;
            }
            found += 1;
            let mut s1 = state;
            let got = law.compute_realistic(&inputs, &mut s1, 0.0, 1e-3);
            assert!(!got.outputs.saturated, "{step}: {:?}", got.outputs);
            assert!(
                got.outputs
                    .omega_cmd
                    .iter()
                    .all(|w| (0.0..=p.omega_max).contains(w)),
                "{step}: {:?}",
                got.outputs
            );
            // Part of the overdrive kept: the command is neither the uncompensated one nor the
            // full one (which gives up yaw).
            assert_ne!(got.outputs.omega_cmd, none.outputs.omega_cmd, "{step}");
            assert_ne!(got.outputs.omega_cmd, full.outputs.omega_cmd, "{step}");
        }
        assert!(
            found > 0,
            "no roll step put the overdrive against the yaw limit"
        );
    }

    /// (S6): from hover with rotor 4 at k = 0.4, climb steps too large for four axes even
    /// without overdrive, while holding the thrust fits: the thrust change is cut and no axis
    /// is given up.
    #[test]
    fn the_thrust_change_yields_before_an_axis_is_given_up() {
        let ctl = f450();
        let law = ctl.law();
        let cfg = *ctl.config();
        let p = cfg.params;
        let k = [1.0, 1.0, 1.0, 0.4];
        let mut state = ControllerState::default();
        state.estimator.k_hat = k;
        let hover = (p.mass * p.gravity / (4.0 * p.thrust_coefficient)).sqrt();
        let mut inputs = ControllerInputs::default();
        inputs.measurements.position = [0.0, 0.0, 2.0];
        inputs.measurements.rotor_speeds = [hover; 4];
        let mut found = 0;
        for dz in [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0] {
            inputs.reference.value[0] = 2.0 + dz;
            let shaping = shaping_for(&law, &inputs, &state, &k.map(f64::sqrt));
            let at = |thrust_share: f64| Compensation {
                start: shaping.start,
                speed_ratio: shaping.speed_ratio,
                gain: [1.0, 1.0, 1.0, shaping.yaw_gain],
                thrust_share,
                thrust_floor: 0.0,
            };
            let none = law.compute(&inputs, &state, Some(&at(1.0)));
            let held = law.compute(&inputs, &state, Some(&at(0.0)));
            if !none.outputs.saturated || held.outputs.saturated {
                continue;
            }
            found += 1;
            let mut s1 = state;
            let got = law.compute_realistic(&inputs, &mut s1, 0.0, 1e-3);
            assert!(!got.outputs.saturated, "{dz}: {:?}", got.outputs);
            assert!(
                got.outputs
                    .omega_cmd
                    .iter()
                    .all(|w| (0.0..=p.omega_max).contains(w)),
                "{dz}: {:?}",
                got.outputs
            );
            // The thrust the command amounts to (B by hand) lies between the start thrust, the
            // weight at hover, and the law's request (achieved + shortfall): cut, not dropped
            // and not met. 1e-9 relative: rounding of sums of order 10 N.
            let u = controls(&p, &k, &got.outputs.omega_cmd);
            let weight = p.mass * p.gravity;
            let requested = got.outputs.u[0] + got.shortfall[0];
            assert!(u[0] > weight * (1.0 + 1e-9), "{dz}: {u:?}");
            assert!(
                u[0] < requested * (1.0 - 1e-9),
                "{dz}: {u:?} vs {requested}"
            );
            assert!((u[0] - got.outputs.u[0]).abs() < 1e-9 * weight, "{dz}");
            // Roll, pitch and yaw met: no shortfall on them.
            assert_eq!(&got.shortfall[1..], &[0.0; 3], "{dz}");
        }
        assert!(found > 0, "no climb step put the thrust against a limit");
    }

    /// (S7) on the 450-class frame's start (rotor 4 at k = 0.4, at rest while the references
    /// start with rates): the yaw torque the command gives at the first instant, computed here
    /// from the motor model (A1) alone, the drag of the start speeds plus the spin-up reaction
    /// −J_R·Σ c_i·ω̇_i, is no farther from the law's request than the start speeds' own torque,
    /// while the uncut thrust change (λ = μ = 1) turns it against the request.
    #[test]
    fn the_thrust_change_is_cut_where_its_spin_up_turns_yaw_against_the_request() {
        let ctl = f450();
        let law = ctl.law();
        let cfg = *ctl.config();
        let p = cfg.params;
        let k = [1.0, 1.0, 1.0, 0.4];
        let rho = k.map(f64::sqrt);
        let mut state = ControllerState::default();
        state.estimator.k_hat = k;
        // The true vehicle's hover speeds (+10 % mass): the plant starts its rotors there.
        let hover = (1.1 * p.mass * p.gravity / (4.0 * p.thrust_coefficient)).sqrt();
        let mut inputs = ControllerInputs::default();
        inputs.measurements.position = [0.0, 0.0, 2.0];
        inputs.measurements.rotor_speeds = [hover; 4];
        inputs.reference.value[0] = 2.0;
        let mut found = 0;
        for yaw_rate in [0.25, 0.5, 1.0, 2.0] {
            inputs.reference.rate = [0.5, 0.0, 0.0, yaw_rate];
            let tau = cfg.estimator.motor_time_constant;
            // Yaw torque at the first instant of a command u from the start speeds ω (no delay):
            // Σ s_i·(K_m·ω_i² + J_R·(ρ_i·u_i − ω_i)/τ), s_i the sign of rotor i's drag reaction
            // (rotors 2 and 4 positive, as in `controls`).
            let s = [-1.0, 1.0, -1.0, 1.0];
            let w0 = inputs.measurements.rotor_speeds;
            let yaw_now = |u: &[f64; 4]| -> f64 {
                (0..4)
                    .map(|i| {
                        s[i] * (p.drag_coefficient * w0[i] * w0[i]
                            + p.rotor_inertia * (rho[i] * u[i] - w0[i]) / tau)
                    })
                    .sum()
            };
            let mut s1 = state;
            let got = law.compute_realistic(&inputs, &mut s1, 0.0, 1e-3);
            let request = got.outputs.u[3] + got.shortfall[3];
            // The speeds unchanged: ρ_i·u_i = ω_i, no reaction, the drag of the start speeds.
            let unchanged: [f64; 4] = std::array::from_fn(|i| w0[i] / rho[i]);
            let start = yaw_now(&unchanged);
            let cut = yaw_now(&got.outputs.omega_cmd);
            // The uncut command of (S5)-(S6) before (S7): λ = μ = 1.
            let shaping = shaping_for(&law, &inputs, &state, &rho);
            let full = law.compute(
                &inputs,
                &state,
                Some(&Compensation {
                    start: shaping.start,
                    speed_ratio: shaping.speed_ratio,
                    gain: [shaping.gain, shaping.gain, shaping.gain, shaping.yaw_gain],
                    thrust_share: 1.0,
                    thrust_floor: 0.0,
                }),
            );
            assert!(full.outputs.saturated, "{:?}", full.outputs);
            // The case of (S7), not of (S6): even the held thrust (λ = 0, μ = 0) gives up an axis.
            let held = law.compute(
                &inputs,
                &state,
                Some(&Compensation {
                    start: shaping.start,
                    speed_ratio: shaping.speed_ratio,
                    gain: [1.0, 1.0, 1.0, shaping.yaw_gain],
                    thrust_share: 0.0,
                    thrust_floor: 0.0,
                }),
            );
            if !held.outputs.saturated {
                continue;
            }
            found += 1;
            let uncut = yaw_now(&full.outputs.omega_cmd);
            // The cut command's torque lies within the start's distance from the request (measured
            // 0.04 of 0.49 N·m off; no tolerance beyond rounding, 1e-9 N·m), the uncut one beyond it
            // (−1.3 N·m: the spin-up of rotors 1 and 3).
            assert!(
                (cut - request).abs() <= (start - request).abs() + 1e-9,
                "{yaw_rate}: {cut} {request} {start}"
            );
            assert!(
                (uncut - request).abs() > (start - request).abs(),
                "{yaw_rate}: {uncut} {request} {start}"
            );
            // The thrust is not cut below the weight support (at rest, level: m·g), 1e-9 relative.
            let u = controls(&p, &k, &got.outputs.omega_cmd);
            assert!(u[0] >= p.mass * p.gravity * (1.0 - 1e-9), "{u:?}");
        }
        assert!(found > 0, "no yaw rate put the held thrust against a limit");
    }
}
