//! Noise-aware feedback: complementary filters that give the sliding surfaces attitude and
//! position from the integrated rates (whose noise integrates to little) corrected slowly by the
//! measured angles and positions, and a model-based observer of velocity and body rates driven
//! by the acceleration the rotors are predicted to produce. Derivation: `method.md`, "Noise-aware
//! feedback". Off by default (every time constant 0): the measurements are used as they come.

use serde::{Deserialize, Serialize};

use crate::actuator::RotorPrediction;
use crate::geometry::RotorGeometry;
use crate::params::{check_closed, ParamError, VehicleParams};
use crate::signals::Measurements;

/// Damping ratio of the second-order velocity/rate observer (error dynamics s² + 2ζω_n s + ω_n²).
const OBSERVER_DAMPING: f64 = 0.8;

/// Settings of the measurement filters; a time constant of 0 leaves that quantity unfiltered.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FilterConfig {
    /// Crossover time constant of the attitude complementary filter, s.
    pub attitude_time_constant: f64,
    /// Crossover time constant of the position complementary filter, s.
    pub position_time_constant: f64,
    /// 1/ω_n of the velocity and body-rate observer, s.
    pub velocity_time_constant: f64,
}

impl FilterConfig {
    /// Refuses out-of-range settings, naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_closed(
            "filter.attitude_time_constant",
            self.attitude_time_constant,
            0.0,
            1e3,
        )?;
        check_closed(
            "filter.position_time_constant",
            self.position_time_constant,
            0.0,
            1e3,
        )?;
        check_closed(
            "filter.velocity_time_constant",
            self.velocity_time_constant,
            0.0,
            1e3,
        )
    }

    /// Whether any filter is on.
    pub fn is_active(&self) -> bool {
        self.attitude_time_constant > 0.0
            || self.position_time_constant > 0.0
            || self.velocity_time_constant > 0.0
    }
}

/// State of the filters.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FilterState {
    /// Whether the estimates have been initialised from a measurement.
    pub initialised: bool,
    /// Filtered ZYX Euler angles, rad.
    pub euler: [f64; 3],
    /// Filtered position, world, m.
    pub position: [f64; 3],
    /// Observed velocity, world, m/s.
    pub velocity: [f64; 3],
    /// Observed body rates, rad/s.
    pub body_rates: [f64; 3],
    /// Observer's estimate of the unmodelled linear acceleration (mass mismatch, wind), m/s².
    pub accel_bias: [f64; 3],
    /// Observer's estimate of the unmodelled angular acceleration, rad/s².
    pub angular_bias: [f64; 3],
    /// Predicted linear acceleration over the interval just ended, world, m/s².
    pub predicted_accel: [f64; 3],
    /// Predicted angular acceleration over the interval just ended, body, rad/s².
    pub predicted_angular: [f64; 3],
}

/// η̇ = W(η)·ω, ZYX (the controller's kinematics, cos θ kept ≥ 0.1 in magnitude).
fn euler_rates(euler: &[f64; 3], w: &[f64; 3]) -> [f64; 3] {
    let (sp, cp) = euler[0].sin_cos();
    let (st, ct) = euler[1].sin_cos();
    let ct = if ct.abs() < 0.1 {
        0.1f64.copysign(ct)
    } else {
        ct
    };
    [
        w[0] + (sp * w[1] + cp * w[2]) * st / ct,
        cp * w[1] - sp * w[2],
        (sp * w[1] + cp * w[2]) / ct,
    ]
}

/// Folds the sample `measured` (taken `h` after the previous one) into the filters and returns
/// the measurements the control law should use.
// The three axes index several arrays in parallel (estimate, measurement, prediction, bias).
#[allow(clippy::needless_range_loop)]
pub fn filter_measurements(
    config: &FilterConfig,
    state: &mut FilterState,
    measured: &Measurements,
    h: f64,
) -> Measurements {
    if !config.is_active() {
        return *measured;
    }
    if !state.initialised {
        state.initialised = true;
        state.euler = measured.euler;
        state.position = measured.position;
        state.velocity = measured.velocity;
        state.body_rates = measured.body_rates;
    } else {
        // Prediction over the interval just ended with the previous estimates (held rates and
        // velocities, the rectangle rule; the interval is one communication step).
        let eta_dot = euler_rates(&state.euler, &state.body_rates);
        let gain = |t: f64| if t > 0.0 { 1.0 - (-h / t).exp() } else { 1.0 };
        let (ga, gp) = (
            gain(config.attitude_time_constant),
            gain(config.position_time_constant),
        );
        for k in 0..3 {
            let predicted = state.euler[k] + h * eta_dot[k];
            state.euler[k] = crate::angle::wrap_to_pi(
                predicted + ga * crate::angle::wrap_to_pi(measured.euler[k] - predicted),
            );
            let predicted = state.position[k] + h * state.velocity[k];
            state.position[k] = predicted + gp * (measured.position[k] - predicted);
        }
        if config.velocity_time_constant > 0.0 {
            let wn = 1.0 / config.velocity_time_constant;
            let (l1, l2) = (2.0 * OBSERVER_DAMPING * wn * h, wn * wn * h);
            for k in 0..3 {
                let ev = measured.velocity[k] - state.velocity[k];
                state.velocity[k] += h * (state.predicted_accel[k] + state.accel_bias[k]) + l1 * ev;
                state.accel_bias[k] += l2 * ev;
                let er = measured.body_rates[k] - state.body_rates[k];
                state.body_rates[k] +=
                    h * (state.predicted_angular[k] + state.angular_bias[k]) + l1 * er;
                state.angular_bias[k] += l2 * er;
            }
        } else {
            state.velocity = measured.velocity;
            state.body_rates = measured.body_rates;
        }
    }
    let mut out = *measured;
    if config.attitude_time_constant > 0.0 {
        out.euler = state.euler;
    } else {
        state.euler = measured.euler;
    }
    if config.position_time_constant > 0.0 {
        out.position = state.position;
    } else {
        state.position = measured.position;
    }
    if config.velocity_time_constant > 0.0 {
        out.velocity = state.velocity;
        out.body_rates = state.body_rates;
    }
    out
}

/// Stores the accelerations the rotors are predicted to produce over [t, t + h) (for the next
/// sample's observer update): thrust along body z rotated to the world minus gravity; torques of
/// the thrusts, drag reactions and spin-up reactions, minus ω × Iω, over I.
pub fn predict_accelerations(
    state: &mut FilterState,
    params: &VehicleParams,
    geometry: &RotorGeometry,
    prediction: &RotorPrediction,
    h: f64,
) {
    let mut thrust = 0.0;
    let mut tau = [0.0; 3];
    for (i, rotor) in geometry.rotors.iter().enumerate() {
        let w = prediction.mean_speed[i];
        let t = params.thrust_coefficient * w * w;
        thrust += t;
        let [x, y, _] = rotor.position;
        tau[0] += y * t;
        tau[1] -= x * t;
        let c = rotor.spin.sign();
        let spin_up = if h > 0.0 {
            params.rotor_inertia * prediction.speed_change[i] / h
        } else {
            0.0
        };
        tau[2] -= c * (params.drag_coefficient * w * w + spin_up);
    }
    let [phi, theta, psi] = state.euler;
    let (sp, cp) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (ss, cs) = psi.sin_cos();
    // Third column of R = Rz(ψ)·Ry(θ)·Rx(φ), eq. (1): the body z axis in the world.
    let body_z = [cp * st * cs + sp * ss, cp * st * ss - sp * cs, cp * ct];
    state.predicted_accel = body_z.map(|b| b * thrust / params.mass);
    state.predicted_accel[2] -= params.gravity;
    let i = [params.inertia_x, params.inertia_y, params.inertia_z];
    let w = state.body_rates;
    let iw = [i[0] * w[0], i[1] * w[1], i[2] * w[2]];
    let gyro = [
        w[1] * iw[2] - w[2] * iw[1],
        w[2] * iw[0] - w[0] * iw[2],
        w[0] * iw[1] - w[1] * iw[0],
    ];
    for k in 0..3 {
        state.predicted_angular[k] = (tau[k] - gyro[k]) / i[k];
    }
}
