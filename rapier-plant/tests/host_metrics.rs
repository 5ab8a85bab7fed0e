//! The stepinfo-style measures against hand-computed responses: a first-order step response
//! (rise 10–90 % = τ·ln 9 = 2.197τ, 2 % settling = τ·ln 50 = 3.912τ, no overshoot) and an
//! underdamped second-order one (overshoot 100·exp(−ζπ/√(1−ζ²)) %); tracking measures on an
//! error signal with known RMS and peak.

use rapier_plant::metrics::{stepinfo, tracking};

fn samples(t_end: f64, dt: f64, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
    let n = (t_end / dt).round() as usize;
    let t: Vec<f64> = (0..=n).map(|i| i as f64 * dt).collect();
    let y = t.iter().map(|&t| f(t)).collect();
    (t, y)
}

/// A first-order step response's measures: rise τ·ln 9, 2 % settling τ·ln 50 (to 1e-5 s, the
/// bound of linear interpolation between samples 1e-4 s apart), no overshoot.
fn assert_first_order(s: &rapier_plant::metrics::StepInfo, tau: f64) {
    assert!(
        (s.rise_time.unwrap() - tau * 9f64.ln()).abs() < 1e-5,
        "{s:?}"
    );
    assert!(
        (s.settling_time.unwrap() - tau * 50f64.ln()).abs() < 1e-5,
        "{s:?}"
    );
    assert_eq!(s.overshoot, 0.0);
}

#[test]
fn first_order_step_response() {
    let tau = 0.3;
    let dt = 1e-4;
    let (t, y) = samples(20.0 * tau, dt, |t| 1.0 - (-t / tau).exp());
    // yfinal = 1 exactly (as stepinfo(sys) would use the steady state), yinit = 0.
    let s = stepinfo(&t, &y, 0.0, 1.0, 0.02).unwrap();
    // Linear interpolation between samples 1e-4 s apart on a curve with |y''| ≤ 1/τ² ≈ 11:
    // the crossing-time error is below dt²·|y''|/|y'| ≈ 1e-6 s; 1e-5 s is a safe bound.
    assert_first_order(&s, tau);
    // The brief's rounded figures: 2.197τ and 3.912τ (to the 4 digits quoted, 1e-3τ).
    assert!((s.rise_time.unwrap() / tau - 2.197).abs() < 1e-3);
    assert!((s.settling_time.unwrap() / tau - 3.912).abs() < 1e-3);
}

#[test]
fn first_order_with_offset_and_downward_step() {
    // Same shape from 5 down to 3: stepinfo(y, t, 3, 5) must give the same times.
    let tau = 0.5;
    let (t, y) = samples(20.0 * tau, 1e-4, |t| 3.0 + 2.0 * (-t / tau).exp());
    let s = stepinfo(&t, &y, 5.0, 3.0, 0.02).unwrap();
    // Same interpolation bound as above (curvature is smaller here).
    assert_first_order(&s, tau);
}

#[test]
fn second_order_overshoot() {
    for zeta in [0.2f64, 0.5, 0.7] {
        let wn = 4.0;
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let (t, y) = samples(15.0, 1e-4, |t| {
            1.0 - (-zeta * wn * t).exp()
                * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
        });
        let s = stepinfo(&t, &y, 0.0, 1.0, 0.02).unwrap();
        let expected = 100.0 * (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
        // The peak is sampled, not interpolated: at the peak y' = 0, so a 1e-4 s offset
        // changes y by ≤ ½·|y''|·dt² ≈ ½·16·1e-8 → 1e-5 % of the unit step; 1e-4 % is safe.
        assert!(
            (s.overshoot - expected).abs() < 1e-4,
            "ζ = {zeta}: {s:?} vs {expected}"
        );
    }
}

#[test]
fn a_response_that_never_settles_or_rises_says_so() {
    let (t, y) = samples(1.0, 0.01, |t| 0.5 * t);
    // Asked for a final value of 1 it never reaches: rise undefined, not settled.
    let s = stepinfo(&t, &y, 0.0, 1.0, 0.02).unwrap();
    assert_eq!(s.rise_time, None);
    assert_eq!(s.settling_time, None);
    assert!(stepinfo(&t, &y, 1.0, 1.0, 0.02).is_none());
}

#[test]
fn tracking_measures_of_a_known_error() {
    // e(t) = 0.01·sin(2πt) over whole periods: RMS = 0.01/√2, peak 0.01.
    let (t, e) = samples(2.0, 1e-4, |t| 0.01 * (std::f64::consts::TAU * t).sin());
    let tr = tracking(&t, &e, Some(0.5));
    // Riemann sum of sin² over 2 whole periods with 20001 points: relative error ≈ 1/20001
    // (the duplicated end point), i.e. ≈ 2e-7 absolute here; bound 1e-6.
    assert!((tr.rms_error - 0.01 / 2f64.sqrt()).abs() < 1e-6, "{tr:?}");
    // The grid hits the peak at t = 0.25 exactly up to rounding.
    assert!((tr.peak_error - 0.01).abs() < 1e-12);
    assert!((tr.peak_error_pct.unwrap() - 2.0).abs() < 1e-9);
    // |e| > 2 % of 0.5 = 0.01 never happens (the peak equals the bound).
    assert_eq!(tr.last_outside_2pct, None);
    let tr = tracking(&t, &e, Some(0.25));
    // |e| > 0.005 last near t = 2 − 1/12 (sin = −0.5 on the way back up) = 1.9167 s; the grid
    // step bounds the error to 1e-4 s.
    assert!(
        (tr.last_outside_2pct.unwrap() - (2.0 - 1.0 / 12.0)).abs() < 2e-4,
        "{tr:?}"
    );
}
