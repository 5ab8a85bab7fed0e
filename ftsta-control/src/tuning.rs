//! The design rule that derives every actuator and filter setting of the realistic controller
//! from the vehicle, the motor time constant, the step, the computation delay and the declared
//! sensor noise (crate docs, "Settings derived from the vehicle", eqs. (D1)–(D9)).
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
/// Share of a rotor's headroom above hover, Ω_max − ω_h, that the super-twisting term's noise
/// may take (at [`GAIN_NOISE_SIGMAS`] standard deviations), (D8): the rest is for the
/// manoeuvre and for a faulty rotor's larger command.
pub const GAIN_NOISE_HEADROOM_SHARE: f64 = 0.25;
/// Standard deviations of the command noise that must fit the budget of (D8): about the largest
/// excursion of Gaussian noise over 10⁴ steps.
pub const GAIN_NOISE_SIGMAS: f64 = 4.0;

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
    /// `estimator.lag_regression` (D9): on with lagging motors.
    pub lag_regression: bool,
    /// Largest super-twisting gain k of roll, pitch and yaw that keeps the noise its switching
    /// term passes to the rotors within the headroom budget, rad/s³ (D8); ∞ with exact
    /// measurements or no headroom.
    pub attitude_gain_caps: [f64; 3],
}

/// Evaluates (D1)–(D9) for the configuration's vehicle, gains, motor time constant and delay, the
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
    let spin_up_compensation = response_time > 0.0 && p.rotor_inertia > 0.0;
    let filters = Filters {
        response_time: explicit_or(config.actuator.response_time, response_time),
        spin_up: config.actuator.spin_up_compensation || spin_up_compensation,
        attitude: explicit_or(config.filter.attitude_time_constant, attitude_time_constant),
        rates: explicit_or(config.filter.velocity_time_constant, velocity_time_constant),
    };
    DerivedSettings {
        dead_time,
        response_time,
        spin_up_compensation,
        speed_observer_time_constant: observer,
        attitude_time_constant,
        position_time_constant,
        velocity_time_constant,
        activation_hysteresis,
        // (D9) with lagging motors the loss is estimated from the speed increments (E1)–(E4),
        // which need no assumption on the motors' state before the first sample.
        lag_regression: tau > 0.0,
        attitude_gain_caps: attitude_gain_caps(config, noise, h, &filters),
    }
}

/// The settings (D8) depends on, as they will be flown: an explicit value wins over (D2)–(D6).
struct Filters {
    response_time: f64,
    spin_up: bool,
    attitude: f64,
    rates: f64,
}

fn explicit_or(explicit: f64, derived: f64) -> f64 {
    if explicit == 0.0 {
        derived
    } else {
        explicit
    }
}

/// (D8) for roll, pitch and yaw. The super-twisting term answers noise σ_s on the sliding
/// variable with about α·√σ_s = 1.5·√(k·σ_s) (rad/s²); the allocator turns an angular
/// acceleration a of one axis into rotor-speed changes of D·a, D = I/(4·l·K_f·ω_h) on roll and
/// pitch (two opposite rotors, ±δ each) and I_z/(8·K_m·ω_h) on yaw (all four), and the lag
/// compensation multiplies the command change by its gain on that axis (G = τ/T_c, the yaw mode
/// G_z = τ/T_z with the spin-up shaping (L2)). Keeping 4σ of that command noise within a quarter
/// of the headroom Ω_max − ω_h gives `k ≤ (¼·(Ω_max − ω_h)/(4·1.5·G·D))²/σ_s`.
fn attitude_gain_caps(
    config: &ControllerConfig,
    noise: &NoiseFigures,
    h: f64,
    f: &Filters,
) -> [f64; 3] {
    let p = &config.params;
    let hover_speed = p.hover_speed_squared().sqrt();
    let headroom = p.omega_max - hover_speed;
    // A first-order filter of time constant T averages white noise of one sample per step by
    // √(h/(2T)); no filter, no averaging.
    let averaged = |sigma: f64, t: f64| {
        if t > 0.0 {
            sigma * (h / (2.0 * t)).min(1.0).sqrt()
        } else {
            sigma
        }
    };
    let rate_noise = averaged(noise.body_rates, f.rates);
    let angle_noise = averaged(noise.attitude, f.attitude);
    let tau = config.estimator.motor_time_constant;
    let g = if f.response_time > 0.0 {
        (tau / f.response_time).max(1.0)
    } else {
        1.0
    };
    let g_yaw = if f.spin_up && f.response_time > 0.0 && p.rotor_inertia > 0.0 {
        // (Y2) T_z = J_R/(2·K_m·ω_h), (L2) G_z = τ/T_z.
        tau * 2.0 * p.drag_coefficient * hover_speed / p.rotor_inertia
    } else {
        g
    };
    let roll_pitch = 4.0 * p.arm_length * p.thrust_coefficient * hover_speed;
    let speed_per_accel = [
        p.inertia_x / roll_pitch,
        p.inertia_y / roll_pitch,
        p.inertia_z / (8.0 * p.drag_coefficient * hover_speed),
    ];
    let command_gain = [g, g, g_yaw];
    let lambdas = [
        config.gains.phi.lambda,
        config.gains.theta.lambda,
        config.gains.psi.lambda,
    ];
    let budget = GAIN_NOISE_HEADROOM_SHARE * headroom;
    std::array::from_fn(|i| {
        // The angle and rate noises are independent: their contributions to s = ė + λe add in
        // quadrature.
        let sigma_s = (lambdas[i] * angle_noise).hypot(rate_noise);
        if sigma_s <= 0.0 || budget <= 0.0 {
            return f64::INFINITY;
        }
        let root = budget / (GAIN_NOISE_SIGMAS * 1.5 * command_gain[i] * speed_per_accel[i]);
        root * root / sigma_s
    })
}

/// `config` with every actuator and filter setting left at 0 (off) replaced by its derived
/// value for step `h`; settings given explicitly (non-zero) are kept.
pub fn derive(config: &ControllerConfig, noise: &NoiseFigures, h: f64) -> ControllerConfig {
    let r = rule(config, noise, h);
    let mut c = *config;
    // A figure left at 0 takes the derived value; any other value is explicit.
    let derived = [
        (&mut c.actuator.response_time, r.response_time),
        (
            &mut c.actuator.speed_observer_time_constant,
            r.speed_observer_time_constant,
        ),
        (
            &mut c.filter.attitude_time_constant,
            r.attitude_time_constant,
        ),
        (
            &mut c.filter.position_time_constant,
            r.position_time_constant,
        ),
        (
            &mut c.filter.velocity_time_constant,
            r.velocity_time_constant,
        ),
        (
            &mut c.estimator.activation_hysteresis,
            r.activation_hysteresis,
        ),
    ];
    for (v, value) in derived {
        if *v == 0.0 {
            *v = value;
        }
    }
    c.actuator.spin_up_compensation |= r.spin_up_compensation;
    c.estimator.lag_regression |= r.lag_regression;
    // (D8) caps a gain left at the paper's value; a gain set to anything else is explicit.
    let paper = crate::controller::Gains::default();
    let cap = |k: &mut f64, paper_k: f64, limit: f64| {
        if *k == paper_k && limit < *k {
            *k = limit;
        }
    };
    cap(&mut c.gains.phi.k, paper.phi.k, r.attitude_gain_caps[0]);
    cap(&mut c.gains.theta.k, paper.theta.k, r.attitude_gain_caps[1]);
    cap(&mut c.gains.psi.k, paper.psi.k, r.attitude_gain_caps[2]);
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
        // (D9) lagging motors: the regression estimator; ideal motors: the model comparison.
        assert!(r.lag_regression && derive(&c, &n, 0.001).estimator.lag_regression);
        let mut ideal = c;
        ideal.estimator.motor_time_constant = 0.0;
        assert!(!derive(&ideal, &n, 0.001).estimator.lag_regression);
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
    fn attitude_gains_by_hand_450_class_capped_ar_drone_kept() {
        let (mut c, n) = ar_drone_realistic();
        // AR.Drone: the caps lie above the paper's k = 500, so the gains stay the paper's.
        let d = derive(&c, &n, 0.001);
        assert_eq!(d.gains, c.gains);
        // Pitch, the tighter of the two: ω_h = 361.52 rad/s, D_θ = 2.98e-3/(4·0.1785·8.05e-6·361.52)
        // = 1.4342, G = 25/6: k = (685.68/4/(4·1.5·4.1667·1.4342))²/0.015050 = 1519 (0.5 %: the
        // hand evaluation's rounding).
        let ar = rule(&c, &n, 0.001);
        assert!(
            (ar.attitude_gain_caps[1] / 1519.0 - 1.0).abs() < 5e-3,
            "{ar:?}"
        );
        // The 450-class frame of vehicles/f450.toml with 40 ms motors.
        c.params.mass = 1.2;
        c.params.arm_length = 0.225;
        c.params.rotor_inertia = 6.0e-5;
        c.params.inertia_x = 0.0122;
        c.params.inertia_y = 0.0122;
        c.params.inertia_z = 0.0224;
        c.params.thrust_coefficient = 8.2e-6;
        c.params.drag_coefficient = 1.34e-7;
        c.params.omega_max = 1200.0;
        c.estimator.motor_time_constant = 0.04;
        let r = rule(&c, &n, 0.001);
        // Hand evaluation of (D8): ω_h = √(1.2·9.81/(4·8.2e-6)) = 599.08 rad/s, headroom 600.92;
        // T_c = 6 ms (G = 6.667), T_a = 50 ms, T_v = 33.3 ms: σ_s = hypot(30·0.005·0.1,
        // 0.01·0.1225) = 0.015050; D_φ = 0.0122/(4·0.225·8.2e-6·599.08) = 2.7595;
        // k = (150.23/(4·1.5·6.667·2.7595))²/0.015050 = 123.0. Yaw: T_z = 0.3737 s, G_z = 0.1070,
        // D_ψ = 34.881, σ_s = hypot(20·5e-4, 1.225e-3) = 0.010075, k = 4.45e3 (above 500).
        // 0.5 % covers the four-digit rounding of the hand evaluation.
        assert!(
            (r.attitude_gain_caps[0] / 123.0 - 1.0).abs() < 5e-3,
            "{r:?}"
        );
        assert_eq!(r.attitude_gain_caps[0], r.attitude_gain_caps[1]);
        assert!(
            (r.attitude_gain_caps[2] / 4.45e3 - 1.0).abs() < 5e-3,
            "{r:?}"
        );
        let d = derive(&c, &n, 0.001);
        assert_eq!(d.gains.phi.k, r.attitude_gain_caps[0]);
        assert_eq!(d.gains.psi.k, 500.0);
        // An explicit gain (anything but the paper's value) is kept.
        c.gains.phi.k = 400.0;
        assert_eq!(derive(&c, &n, 0.001).gains.phi.k, 400.0);
        // Exact measurements: no cap.
        let quiet = rule(&c, &NoiseFigures::default(), 0.001);
        assert!(quiet.attitude_gain_caps.iter().all(|k| k.is_infinite()));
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
