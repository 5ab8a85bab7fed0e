//! The design rule that derives every actuator and filter setting of the realistic controller
//! from the vehicle, the motor time constant, the step, the computation delay and the declared
//! sensor noise (crate docs, "Settings derived from the vehicle", eqs. (D1)–(D7)).
//!
//! [`derive`] fills only the settings left at their defaults (0, off): a setting given
//! explicitly keeps its value.

use serde::{Deserialize, Serialize};

use crate::controller::ControllerConfig;
use crate::params::{check_closed, ParamError};

/// Standard deviations of the measurement noise the rule designs for (0 = exact).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NoiseFigures {
    /// Euler angles, rad.
    pub attitude: f64,
    /// Body rates, rad/s.
    pub body_rates: f64,
    /// Position, m.
    pub position: f64,
    /// Velocity, m/s.
    pub velocity: f64,
    /// Rotor speeds, rad/s.
    pub rotor_speed: f64,
}

impl NoiseFigures {
    /// Refuses negative or non-finite figures, naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        let inf = f64::INFINITY;
        check_closed("noise.attitude", self.attitude, 0.0, inf)?;
        check_closed("noise.body_rates", self.body_rates, 0.0, inf)?;
        check_closed("noise.position", self.position, 0.0, inf)?;
        check_closed("noise.velocity", self.velocity, 0.0, inf)?;
        check_closed("noise.rotor_speed", self.rotor_speed, 0.0, inf)
    }
}

/// Response time as a multiple of the effective dead time, (D2).
pub const RESPONSE_TIME_PER_DEAD_TIME: f64 = 4.0;
/// Command noise allowed from the lag compensation, as a fraction of the hover speed, (D2).
pub const COMMAND_NOISE_FRACTION: f64 = 0.02;
/// Filter time constants as a multiple of the sliding surface's corner 1/λ, (D4)–(D5).
pub const FILTER_PER_SURFACE_CORNER: f64 = 1.5;
/// Hysteresis in standard deviations of the estimated effectiveness, (D7).
pub const HYSTERESIS_SIGMAS: f64 = 4.0;

/// The settings the rule gives for step `h` (s), before explicit settings are laid over them.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DerivedSettings {
    /// Effective dead time L of the loop, s (D1).
    pub dead_time: f64,
    /// `actuator.response_time` T_c, s (D2); 0 when the motors are not slower than 4L.
    pub response_time: f64,
    /// `actuator.spin_up_compensation` (D3).
    pub spin_up_compensation: bool,
    /// `actuator.speed_observer_time_constant` T_o, s (D3).
    pub speed_observer_time_constant: f64,
    /// `filter.attitude_time_constant` T_a, s (D4).
    pub attitude_time_constant: f64,
    /// `filter.position_time_constant` T_p, s (D5).
    pub position_time_constant: f64,
    /// `filter.velocity_time_constant` T_v, s (D6).
    pub velocity_time_constant: f64,
    /// `estimator.activation_hysteresis` η (D7).
    pub activation_hysteresis: f64,
}

/// Evaluates (D1)–(D7) for the configuration's vehicle, gains, motor time constant and delay, the
/// step `h` (s) and the declared noise.
pub fn rule(config: &ControllerConfig, noise: &NoiseFigures, h: f64) -> DerivedSettings {
    let p = &config.params;
    let tau = config.estimator.motor_time_constant;
    let d = f64::from(config.actuator.delay_steps);
    // (D1) d whole steps of computation delay plus half a step of zero-order hold.
    let dead_time = (d + 0.5) * h;
    let hover_speed = p.hover_speed_squared().sqrt();
    // (D3) the speed observer: a third of the response time (it must follow the motors within
    // the time the compensation asks of them); with exact tachometers the measured speeds.
    let observer_for = |t_c: f64| {
        if noise.rotor_speed > 0.0 {
            t_c / 3.0
        } else {
            0.0
        }
    };
    // (D2) T_c = max(4L, τ/G_max): no faster than the loop's dead time allows, and no larger
    // command gain G = τ/T_c than keeps the tachometer noise the compensation passes on,
    // G·σ_Ω·√(h/(2T_o)), within 2 % of the hover speed.
    let floor = RESPONSE_TIME_PER_DEAD_TIME * dead_time;
    let (response_time, observer) = if tau > floor {
        let t_o = observer_for(floor);
        let averaged = if t_o > 0.0 {
            noise.rotor_speed * (h / (2.0 * t_o)).min(1.0).sqrt()
        } else {
            0.0
        };
        let t_c = if averaged > 0.0 {
            let g_max = (COMMAND_NOISE_FRACTION * hover_speed / averaged).max(1.0);
            floor.max(tau / g_max)
        } else {
            floor
        };
        (t_c, observer_for(t_c))
    } else {
        (0.0, 0.0)
    };
    let lambda_att = config.gains.phi.lambda.max(config.gains.theta.lambda);
    // (D4)/(D5) complementary filters: the crossover that balances the averaged measurement noise
    // σ_m²·h/(2T) against the random walk of the integrated rate σ_r²·h·T, T* = σ_m/(√2·σ_r),
    // but no longer than 1.5/λ (a filter longer than the surface's corner would let a rate
    // bias the controller does not model build up unseen).
    let crossover = |sigma_m: f64, sigma_r: f64, lambda: f64| {
        if sigma_m <= 0.0 {
            return 0.0;
        }
        let cap = FILTER_PER_SURFACE_CORNER / lambda;
        if sigma_r > 0.0 {
            (sigma_m / (std::f64::consts::SQRT_2 * sigma_r)).min(cap)
        } else {
            cap
        }
    };
    let attitude_time_constant = crossover(noise.attitude, noise.body_rates, lambda_att);
    let position_time_constant = crossover(noise.position, noise.velocity, config.gains.z.lambda);
    // (D6) the velocity and body-rate observer converges at the attitude surface's corner.
    let velocity_time_constant = if noise.body_rates > 0.0 || noise.velocity > 0.0 {
        1.0 / lambda_att
    } else {
        0.0
    };
    // (D7) k̂ = (ω/ω_exp)²: a speed error δω moves it by 2δω/ω, averaged by the estimator's
    // low-pass (time constant T_e) to σ_k = 2σ_Ω/ω_h·√(h/(2T_e)); the hysteresis is 4σ_k, at
    // most 80 % of the activation threshold.
    let t_e = config.estimator.time_constant;
    let sigma_k = 2.0 * noise.rotor_speed / hover_speed * (h / (2.0 * t_e)).min(1.0).sqrt();
    let activation_hysteresis =
        (HYSTERESIS_SIGMAS * sigma_k).min(0.8 * config.estimator.activation_threshold);
    DerivedSettings {
        dead_time,
        response_time,
        spin_up_compensation: response_time > 0.0 && p.rotor_inertia > 0.0,
        speed_observer_time_constant: observer,
        attitude_time_constant,
        position_time_constant,
        velocity_time_constant,
        activation_hysteresis,
    }
}

/// `config` with every actuator and filter setting left at 0 (off) replaced by its derived
/// value for step `h`; settings given explicitly (non-zero) are kept.
pub fn derive(config: &ControllerConfig, noise: &NoiseFigures, h: f64) -> ControllerConfig {
    let r = rule(config, noise, h);
    let mut c = *config;
    let fill = |v: &mut f64, derived: f64| {
        if *v == 0.0 {
            *v = derived;
        }
    };
    fill(&mut c.actuator.response_time, r.response_time);
    fill(
        &mut c.actuator.speed_observer_time_constant,
        r.speed_observer_time_constant,
    );
    c.actuator.spin_up_compensation |= r.spin_up_compensation;
    fill(
        &mut c.filter.attitude_time_constant,
        r.attitude_time_constant,
    );
    fill(
        &mut c.filter.position_time_constant,
        r.position_time_constant,
    );
    fill(
        &mut c.filter.velocity_time_constant,
        r.velocity_time_constant,
    );
    fill(
        &mut c.estimator.activation_hysteresis,
        r.activation_hysteresis,
    );
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ar_drone_realistic() -> (ControllerConfig, NoiseFigures) {
        let mut c = ControllerConfig::default();
        c.estimator.motor_time_constant = 0.025;
        c.actuator.delay_steps = 1;
        let n = NoiseFigures {
            attitude: 0.005,
            body_rates: 0.01,
            position: 0.01,
            velocity: 0.02,
            rotor_speed: 2.0,
        };
        (c, n)
    }

    #[test]
    fn ar_drone_settings_by_hand() {
        let (c, n) = ar_drone_realistic();
        let r = rule(&c, &n, 0.001);
        // Hand evaluation of (D1)–(D7), Table 1, λ_φ = 30, λ_z = 12, T_e = 5 ms; 1e-12 s is
        // rounding of numbers of order 0.1.
        assert!((r.dead_time - 0.0015).abs() < 1e-12);
        // 4L = 6 ms; T_o = 2 ms averages σ_Ω = 2 to 1 rad/s; G_max = 0.02·361.5/1 = 7.2 > 25/6.
        assert!((r.response_time - 0.006).abs() < 1e-12, "{r:?}");
        assert!((r.speed_observer_time_constant - 0.002).abs() < 1e-12);
        assert!(r.spin_up_compensation);
        // T* = 0.005/(√2·0.01) = 0.354 s, capped at 1.5/30 = 50 ms.
        assert!((r.attitude_time_constant - 0.05).abs() < 1e-12);
        // T* = 0.01/(√2·0.02) = 0.354 s, capped at 1.5/12 = 125 ms.
        assert!((r.position_time_constant - 0.125).abs() < 1e-12);
        assert!((r.velocity_time_constant - 1.0 / 30.0).abs() < 1e-12);
        // σ_k = 2·2/361.5·√(0.001/0.01) = 3.50e-3; 4σ_k = 0.0140.
        assert!((r.activation_hysteresis - 0.0140).abs() < 1e-4, "{r:?}");
    }

    #[test]
    fn explicit_settings_win_and_no_noise_no_filters() {
        let (mut c, n) = ar_drone_realistic();
        c.filter.attitude_time_constant = 0.08;
        let d = derive(&c, &n, 0.001);
        assert_eq!(d.filter.attitude_time_constant, 0.08);
        assert!((d.filter.position_time_constant - 0.125).abs() < 1e-12);
        let quiet = derive(&c, &NoiseFigures::default(), 0.001);
        assert_eq!(quiet.filter.position_time_constant, 0.0);
        assert_eq!(quiet.actuator.speed_observer_time_constant, 0.0);
        // Ideal motors: nothing to compensate.
        let paper = derive(
            &ControllerConfig::default(),
            &NoiseFigures::default(),
            0.001,
        );
        assert_eq!(paper, ControllerConfig::default());
    }

    #[test]
    fn slow_motors_with_noisy_tachometers_cap_the_command_gain() {
        let (mut c, mut n) = ar_drone_realistic();
        c.estimator.motor_time_constant = 0.1;
        n.rotor_speed = 4.0;
        let r = rule(&c, &n, 0.001);
        // T_o = 2 ms: σ averaged to 2 rad/s; G_max = 0.02·361.5/2 = 3.615; T_c = 0.1/3.615.
        let hover = c.params.hover_speed_squared().sqrt();
        let g_max = 0.02 * hover / 2.0;
        assert!((r.response_time - 0.1 / g_max).abs() < 1e-12, "{r:?}");
        assert!((r.speed_observer_time_constant - r.response_time / 3.0).abs() < 1e-15);
    }
}
