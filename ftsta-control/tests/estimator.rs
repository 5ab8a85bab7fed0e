//! Loss-of-effectiveness estimator, eqs. (30)–(31) with k = (ω/ω_d)², against the analytic
//! response of its first-order filter and under seeded measurement noise.

use ftsta_control::{EstimatorConfig, EstimatorState};
use rand::{rngs::StdRng, SeedableRng};
use rand_distr::{Distribution, Normal};

const DT: f64 = 1e-3;

#[test]
fn converges_to_true_effectiveness_after_a_step_fault() {
    let cfg = EstimatorConfig::default();
    let mut est = EstimatorState::default();
    let cmd = [380.0, 360.0, 350.0, 420.0];
    let k_true: f64 = 0.4;
    // A `speed` fault on rotor 4: it spins at √k·command, so (ω/ω_d)² = k exactly.
    let meas = [cmd[0], cmd[1], cmd[2], k_true.sqrt() * cmd[3]];
    let mut t = 0.0;
    let mut settled_at = None;
    while t < 1.0 {
        est.update(&cfg, &cmd, &meas, DT);
        t += DT;
        let k = est.effectiveness(&cfg)[3];
        if settled_at.is_none() && (k - k_true).abs() < 0.01 {
            settled_at = Some(t);
        }
        // Analytic first-order response: k̂(t) = k + (1 − k)·exp(−t/τ), exact for the
        // exp-discretised filter at any step; 1e-12 is rounding over 1000 updates.
        let analytic = k_true + (1.0 - k_true) * (-t / cfg.time_constant).exp();
        assert!(
            (est.k_hat[3] - analytic).abs() < 1e-12,
            "t={t} {} vs {analytic}",
            est.k_hat[3]
        );
    }
    // Within 0.01 of k after τ·ln(0.6/0.01) (analytic: 20 ms for τ = 5 ms); one sample of slack.
    let settled = settled_at.unwrap();
    let bound = cfg.time_constant * (0.6f64 / 0.01).ln() + DT;
    println!("estimator within 0.01 of k4 = 0.4 after {settled:.3} s (analytic {bound:.3} s)");
    assert!(settled <= bound + 1e-9, "{settled}");
    assert_eq!(&est.effectiveness(&cfg)[..3], &[1.0, 1.0, 1.0]);
}

#[test]
fn healthy_rotor_stays_at_one_under_noise_and_low_commands_hold_the_estimate() {
    let cfg = EstimatorConfig::default();
    let mut est = EstimatorState::default();
    let mut rng = StdRng::seed_from_u64(7);
    // 5 rad/s rms speed-sensor noise at 360 rad/s: 2.8 % rms on each raw (ω/ω_d)² sample.
    let noise = Normal::new(0.0, 5.0).unwrap();
    let cmd = [360.0; 4];
    let mut worst: f64 = 1.0;
    for _ in 0..20_000 {
        let meas = cmd.map(|c| c + noise.sample(&mut rng));
        est.update(&cfg, &cmd, &meas, DT);
        for k in est.effectiveness(&cfg) {
            worst = worst.min(k);
        }
    }
    let max_dev = est
        .k_hat
        .iter()
        .map(|k| (k - 1.0).abs())
        .fold(0.0, f64::max);
    println!("healthy rotors under noise: effectiveness in use never below {worst}, |k̂ − 1| now {max_dev:.4}");
    // The filter averages ~2τ/dt = 10 samples: ≈ 0.9 % rms, so the 5 % activation threshold is
    // more than 5 standard deviations away; the effectiveness in use must stay exactly 1.
    assert_eq!(worst, 1.0);
    // Below the minimum command the ratio is not trusted: the estimate is held.
    let held = est.k_hat;
    est.update(&cfg, &[10.0; 4], &[0.0; 4], DT);
    assert_eq!(est.k_hat, held);
}

#[test]
fn a_sample_with_no_rotor_turning_holds_the_estimate_but_one_stopped_rotor_is_a_loss() {
    let cfg = EstimatorConfig::default();
    let cmd = [380.0, 360.0, 350.0, 420.0];
    // All four at 0 rad/s while commanded flight speeds (an FMI master's connections before
    // the first exchange): nothing to learn about how the rotors share the thrust.
    let mut est = EstimatorState::default();
    est.update(&cfg, &cmd, &[0.0; 4], DT);
    assert_eq!(est.k_hat, [1.0; 4]);
    assert_eq!(est.effectiveness(&cfg), [1.0; 4]);
    // Rotor 4 stopped, the others turning: a total loss, followed by the filter's analytic
    // first step k̂ = 1 − (1 − e^(−dt/τ)) (exact to rounding, 1e-15).
    let mut est = EstimatorState::default();
    est.update(&cfg, &cmd, &[cmd[0], cmd[1], cmd[2], 0.0], DT);
    let analytic = (-DT / cfg.time_constant).exp();
    assert!((est.k_hat[3] - analytic).abs() < 1e-15, "{}", est.k_hat[3]);
    assert_eq!(&est.k_hat[..3], &[1.0, 1.0, 1.0]);
}

#[test]
fn bad_settings_name_the_field() {
    let zero_tau = EstimatorConfig {
        time_constant: 0.0,
        ..EstimatorConfig::default()
    };
    let threshold_above_1 = EstimatorConfig {
        activation_threshold: 1.5,
        ..EstimatorConfig::default()
    };
    for (cfg, field) in [
        (zero_tau, "estimator.time_constant"),
        (threshold_above_1, "estimator.activation_threshold"),
    ] {
        let e = cfg.validate().unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
}

#[test]
fn motor_lag_is_not_mistaken_for_a_fault_when_modelled() {
    // A healthy first-order motor (τ_m = 30 ms) following a command that steps 300 → 450 rad/s.
    let tau_m: f64 = 0.03;
    let mut cfg = EstimatorConfig::default();
    let mut naive = EstimatorState::default();
    let mut modelled = EstimatorState::default();
    let mut speed: f64 = 300.0;
    let mut worst_naive: f64 = 1.0;
    let mut worst_modelled: f64 = 1.0;
    for i in 0..500 {
        let cmd = if i < 100 { 300.0 } else { 450.0 };
        // The true motor, exactly discretised; the measurement answers the command just held.
        speed += (1.0 - (-DT / tau_m).exp()) * (cmd - speed);
        cfg.motor_time_constant = 0.0;
        naive.update(&cfg, &[cmd; 4], &[speed; 4], DT);
        cfg.motor_time_constant = tau_m;
        modelled.update(&cfg, &[cmd; 4], &[speed; 4], DT);
        worst_naive = worst_naive.min(naive.effectiveness(&cfg)[0]);
        worst_modelled = worst_modelled.min(modelled.effectiveness(&cfg)[0]);
    }
    println!("lagging healthy motor: naive estimate dips to {worst_naive:.3}, modelled stays {worst_modelled}");
    // Same model as the plant here, so exact up to rounding: effectiveness in use stays 1.
    assert_eq!(worst_modelled, 1.0);
    // Without the model the lag reads as a loss (≈ (300/450)² at the step): the test can fail.
    assert!(worst_naive < 0.8);
}

/// A rotor whose true loss sits at the activation threshold (5 %), measured with tachometer
/// noise: without hysteresis its allocation toggles between healthy and faulty again and again;
/// with 2 % of hysteresis it switches once and stays (the filtered loss wanders by less than the
/// hysteresis: σ 2 rad/s on 360 rad/s through a 5 ms filter at 1 kHz is ~0.25 % of loss).
#[test]
fn hysteresis_stops_noise_from_toggling_the_activation() {
    use rand::{Rng, SeedableRng};
    let toggles = |hysteresis: f64| {
        let config = EstimatorConfig {
            activation_hysteresis: hysteresis,
            ..EstimatorConfig::default()
        };
        let mut state = EstimatorState::default();
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let command = [360.0; 4];
        // (ω/ω_d)² = 0.95: a loss of exactly the threshold.
        let true_speed = 360.0 * 0.95f64.sqrt();
        let mut last = state.effectiveness(&config)[0];
        let mut count = 0;
        for _ in 0..5000 {
            // Uniform noise of the same standard deviation as N(0, 2²): ±2·√3 rad/s.
            let noise = (rng.random::<f64>() - 0.5) * 2.0 * 2.0 * 3f64.sqrt();
            state.update(&config, &command, &[true_speed + noise; 4], 1e-3);
            let k = state.effectiveness(&config)[0];
            if k != last && (k == 1.0) != (last == 1.0) {
                count += 1;
            }
            last = k;
        }
        count
    };
    let (plain, with) = (toggles(0.0), toggles(0.02));
    println!("activation toggles in 5 s: {plain} without hysteresis, {with} with 0.02");
    assert!(plain > 20, "{plain}");
    assert!(with <= 1, "{with}");
}

/// The true motor of (A1), τ·ω̇ = ρ·u − ω, integrated over one step by 200 explicit Euler
/// sub-steps: a second computation of the motor, independent of the exact discretisation the
/// estimator inverts (its error, of order (h/200)/(2τ) ≈ 6e-5 relative, is far inside the
/// tolerances below).
fn true_motor_step(w: f64, rho: f64, u: f64, tau: f64, h: f64) -> f64 {
    let n = 200;
    let dt = h / f64::from(n);
    (0..n).fold(w, |w, _| w + dt * (rho * u - w) / tau)
}

/// A speed loss already present before the first sample (the rotor at a healthy rotor's
/// hover speed, its true speed ratio ρ = √0.4): the regression (E1)–(E4) has no assumption on
/// the motor's past, so k̂ is only as late as the estimator's low-pass; the model comparison
/// starts its healthy model at the measured speed and sees the loss only as fast as the motor
/// itself settles (τ = 40 ms).
#[test]
fn lag_regression_sees_a_loss_present_before_the_first_sample() {
    let (tau, h, rho) = (0.04, 1e-3, 0.4f64.sqrt());
    let run = |regression: bool| {
        let config = EstimatorConfig {
            motor_time_constant: tau,
            lag_regression: regression,
            ..EstimatorConfig::default()
        };
        let mut state = EstimatorState::default();
        let mut w = 628.0;
        state.update(&config, &[628.0; 4], &[w; 4], h);
        let mut trace = Vec::new();
        for _ in 0..25 {
            w = true_motor_step(w, rho, 1000.0, tau, h);
            state.update(&config, &[1000.0; 4], &[w; 4], h);
            trace.push(state.k_hat[0]);
        }
        trace
    };
    let fast = run(true);
    let slow = run(false);
    // Independent expectation: the first sample only initialises; each later one feeds ρ² into
    // the low-pass of T_e = 5 ms from k̂ = 1, so after n increments k̂ = 0.4 + 0.6·e^(−n·h/T_e).
    // 2e-3 covers the Euler sub-steps of the true motor (ρ̂ to ~1e-4).
    for (i, k) in fast.iter().enumerate() {
        let n = (i + 1) as f64;
        let expected = 0.4 + 0.6 * (-n * h / 0.005).exp();
        assert!(
            (k - expected).abs() < 2e-3,
            "increment {n}: {k} vs {expected}"
        );
    }
    // After 25 ms the model comparison is still above the true 0.4 by more than 0.1 (its
    // speed mismatch (1 − ρ)·628·e^(−t/τ) has decayed only to 54 %).
    assert!(slow[24] - 0.4 > 0.1, "{slow:?}");
}

/// (E3): at a constant command u the regression's ρ̂ − ρ is the newest sample's noise over u,
/// white, so k̂ = ρ̂² through the low-pass of gain g has the standard deviation
/// 2ρ·σ_Ω/u·√(g/(2 − g)), (D7)'s σ_k at hover. 20 000 samples correlated over about 1/g = 5.5
/// steps estimate the standard deviation to about 2 %; the tolerance is 10 %.
#[test]
fn lag_regression_noise_is_the_tachometer_noise_over_the_command() {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let (tau, h, sigma, u) = (0.025, 1e-3, 2.0, 600.0);
    let config = EstimatorConfig {
        motor_time_constant: tau,
        lag_regression: true,
        ..EstimatorConfig::default()
    };
    let mut state = EstimatorState::default();
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let normal = Normal::new(0.0, sigma).unwrap();
    let mut samples = Vec::new();
    for step in 0..21_000 {
        state.update(&config, &[u; 4], &[u + normal.sample(&mut rng); 4], h);
        if step >= 1_000 {
            samples.push(state.k_hat[0]);
        }
    }
    let n = samples.len() as f64;
    let mean = samples.iter().sum::<f64>() / n;
    let sd = (samples.iter().map(|k| (k - mean).powi(2)).sum::<f64>() / n).sqrt();
    let g = 1.0 - (-h / 0.005f64).exp();
    let expected = 2.0 * sigma / u * (g / (2.0 - g)).sqrt();
    assert!((sd / expected - 1.0).abs() < 0.1, "sd {sd} vs {expected}");
    // Unbiased: E[ρ̂²] = 1 + σ²/u² ≈ 1 + 1e-5; 4 standard errors of the mean ≈ 4·sd/√(n/5.5).
    assert!(
        (mean - 1.0).abs() < 4.0 * sd / (n / 5.5).sqrt() + 2e-5,
        "mean {mean}"
    );
}
