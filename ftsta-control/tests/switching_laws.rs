//! The three switching laws on a perturbed double integrator, `ẍ = u + d(t)`, with the control
//! sampled every 1 ms and held (as the FMU does). Reference results: super-twisting reaches
//! `s = 0` in finite time against any Lipschitz matched disturbance with |ḋ| ≤ L when
//! k ≥ L (α = 1.5√k, β = 1.1k, Levant's classical tuning); the sign law only keeps |s| within
//! an O(k·h) band and chatters; a boundary layer is smooth but leaves an O(width·|d|/k) error.
//! Run with `--nocapture` to see the measured figures.

use ftsta_control::{ChannelGains, SwitchingLaw};

const H: f64 = 1e-3;
const SUBSTEPS: usize = 20;
const T_END: f64 = 8.0;
const T_TRANSIENT: f64 = 3.0;
const LAMBDA: f64 = 2.0;

/// Matched disturbance: |d| ≤ 2, |ḋ| ≤ 6 + 1.5 = 7.5.
fn disturbance(t: f64) -> f64 {
    1.5 * (3.0 * t).sin() + 0.5 * (3.0 * t + 1.0).cos()
}

struct Run {
    /// First time |s| < 1e-2 and staying below afterwards.
    reach_time: Option<f64>,
    /// max |s| after the transient.
    s_peak: f64,
    /// Total variation of u per second after the transient.
    tv_per_second: f64,
}

fn simulate(law: SwitchingLaw, gains: ChannelGains) -> Run {
    let (mut x, mut v) = (1.0_f64, 0.0_f64);
    let mut w = 0.0;
    let mut t = 0.0;
    let mut last_u: Option<f64> = None;
    let mut tv = 0.0;
    let mut s_peak: f64 = 0.0;
    let mut last_outside = 0.0;
    let steps = (T_END / H).round() as usize;
    for _ in 0..steps {
        let s = v + LAMBDA * x;
        if s.abs() >= 1e-2 {
            last_outside = t;
        }
        let u = -LAMBDA * v + law.switching_term(&gains, s, w);
        if t >= T_TRANSIENT {
            s_peak = s_peak.max(s.abs());
            if let Some(prev) = last_u {
                tv += (u - prev).abs();
            }
            last_u = Some(u);
        }
        w += law.integral_rate(&gains, s) * H;
        // The plant between samples: RK4 on (x, v) with u held and d(t) varying.
        let dt = H / SUBSTEPS as f64;
        for _ in 0..SUBSTEPS {
            let f = |tt: f64, _x: f64, vv: f64| (vv, u + disturbance(tt));
            let (k1x, k1v) = f(t, x, v);
            let (k2x, k2v) = f(t + dt / 2.0, x + dt / 2.0 * k1x, v + dt / 2.0 * k1v);
            let (k3x, k3v) = f(t + dt / 2.0, x + dt / 2.0 * k2x, v + dt / 2.0 * k2v);
            let (k4x, k4v) = f(t + dt, x + dt * k3x, v + dt * k3v);
            x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            t += dt;
        }
    }
    Run {
        reach_time: (last_outside < T_END - 1.0).then_some(last_outside),
        s_peak,
        tv_per_second: tv / (T_END - T_TRANSIENT),
    }
}

#[test]
fn super_twisting_converges_without_chattering_sign_chatters_continuous_loses_accuracy() {
    let sta = simulate(
        SwitchingLaw::SuperTwisting,
        ChannelGains {
            lambda: LAMBDA,
            k: 8.0,
        },
    );
    let sign = simulate(
        SwitchingLaw::Sign,
        ChannelGains {
            lambda: LAMBDA,
            k: 3.0,
        },
    );
    let cont = simulate(
        SwitchingLaw::Continuous { n: 2, width: 0.1 },
        ChannelGains {
            lambda: LAMBDA,
            k: 3.0,
        },
    );
    for (name, r) in [
        ("super-twisting", &sta),
        ("sign", &sign),
        ("continuous n=2 w=0.1", &cont),
    ] {
        println!(
            "{name:>22}: reach |s|<1e-2 at {:?} s, peak |s| after {T_TRANSIENT} s = {:.3e}, \
             total variation of u = {:.1} (m/s²)/s",
            r.reach_time, r.s_peak, r.tv_per_second
        );
    }
    // Finite-time convergence: the classical bound for these gains and s(0) = 2 is a few seconds;
    // reaching the band before the transient window ends and staying is the property.
    let reach = sta
        .reach_time
        .expect("super-twisting must enter and stay in |s| < 1e-2");
    assert!(reach < T_TRANSIENT, "reach time {reach}");
    // Discrete super-twisting keeps |s| = O(h²)-ish: with h = 1 ms, 1e-3 is a generous band.
    assert!(sta.s_peak < 1e-3, "super-twisting peak |s| {}", sta.s_peak);
    // Without chattering the control follows −d, whose total variation is ≈ (2/π)·max|ḋ| ≈ 5/s;
    // the sign law switches ±k every few samples (order 2k/h). A factor 20 separates them clearly.
    assert!(
        sta.tv_per_second < 20.0,
        "super-twisting TV {}",
        sta.tv_per_second
    );
    assert!(
        sign.tv_per_second > 20.0 * sta.tv_per_second,
        "sign TV {}",
        sign.tv_per_second
    );
    // The boundary layer is smooth (TV like super-twisting's) but leaves |s| of the order of
    // width·|d|/k ≈ 0.03, more than ten times super-twisting's.
    assert!(
        cont.tv_per_second < 2.0 * sta.tv_per_second + 5.0,
        "cont TV {}",
        cont.tv_per_second
    );
    assert!(cont.s_peak > 10.0 * sta.s_peak, "cont peak {}", cont.s_peak);
}
