//! The one-rotor-off equilibria against Euler's equations written out in `tests/euler` (not the crate's
//! balance), against an independent feasibility study, and the relaxed-hover law's refusals.

use ftsta_control::relaxed_hover::{equilibrium, EquilibriumError};
use ftsta_control::VehicleParams;

mod euler;
use euler::angular_acceleration;

#[test]
fn every_equilibrium_is_a_steady_spin_of_eulers_equations() {
    let p = VehicleParams::default();
    for lost in 0..4 {
        for gamma in [0.0, 1e-3, 2.75e-3, 5e-3] {
            for tilt_deg in [5.0f64, 10.0, 15.0] {
                let eq = equilibrium(&p, lost, tilt_deg.to_radians(), gamma).unwrap();
                let wdot = angular_acceleration(&p, eq.rotor_speeds, eq.body_rates, gamma);
                // Bisection to rounding leaves the balance at ~1e-12 N·m; / I ~ 1e-3 gives
                // 1e-9 rad/s². 1e-6 rad/s² (0.06°/s after a 1000 s) is far below anything a
                // controller would notice.
                for (axis, v) in wdot.iter().enumerate() {
                    assert!(
                        v.abs() < 1e-6,
                        "rotor {} γ {gamma} tilt {tilt_deg}: ω̇[{axis}] = {v}",
                        lost + 1
                    );
                }
                assert_eq!(eq.rotor_speeds[lost], 0.0);
                // Vertical balance: thrust along body z projected on the (vertical) axis.
                let thrust: f64 = eq
                    .rotor_speeds
                    .iter()
                    .map(|w| p.thrust_coefficient * w * w)
                    .sum();
                let vertical = thrust * eq.axis[2];
                assert!((vertical - p.mass * p.gravity).abs() < 1e-9 * p.mass * p.gravity);
                // The axis is the spin axis, oriented up (body z side).
                let n = eq.body_rates.iter().map(|x| x * x).sum::<f64>().sqrt();
                let s = eq.body_rates[2].signum();
                for i in 0..3 {
                    assert!((eq.axis[i] - s * eq.body_rates[i] / n).abs() < 1e-12);
                }
                assert!((eq.axis[2].acos() - tilt_deg.to_radians()).abs() < 1e-12);
                // The spin turns the way the lost rotor's missing drag reaction pushes: a lost
                // clockwise rotor (2, 4) gives r < 0.
                let expected_sign = if lost % 2 == 1 { -1.0 } else { 1.0 };
                assert_eq!(eq.body_rates[2].signum(), expected_sign);
            }
        }
    }
}

#[test]
fn without_yaw_damping_the_opposite_rotor_carries_twice_a_side_rotor() {
    // γ = 0: the drag reactions alone must cancel, −κ(2 f_s − f_o) = 0 (analytic).
    let p = VehicleParams::default();
    let eq = equilibrium(&p, 3, 10f64.to_radians(), 0.0).unwrap();
    let f = eq.rotor_speeds.map(|w| w * w);
    // Rotor 4 lost: sides 1 and 3, opposite 2. Ratio of squares to rounding.
    assert!((f[1] / f[0] - 2.0).abs() < 1e-9, "{:?}", eq.rotor_speeds);
    assert!((f[0] - f[2]).abs() < 1e-9 * f[0]);
}

#[test]
fn agrees_with_an_independent_feasibility_study() {
    // A feasibility study (Table 1, rotor 4 lost, γ = 2.75e-3 N·m·s) found a steady spin
    // r ≈ −26 rad/s at a tilt ≈ 10° with rotors 1/2/3 ≈ 450/340/460 rad/s. Its figures are
    // rounded to two digits (and it split rotors 1 and 3 unevenly by 2 %), so 3 % is the
    // agreement that can be asked for.
    let p = VehicleParams::default();
    let eq = equilibrium(&p, 3, 10f64.to_radians(), 2.75e-3).unwrap();
    let close = |a: f64, b: f64| ((a - b) / b).abs() < 0.03;
    assert!(close(eq.body_rates[2], -26.0), "{eq:?}");
    assert!(close(eq.rotor_speeds[0], 455.0), "{eq:?}");
    assert!(close(eq.rotor_speeds[1], 340.0), "{eq:?}");
    assert!(close(eq.rotor_speeds[2], 455.0), "{eq:?}");
}

#[test]
fn bad_requests_name_the_argument() {
    let p = VehicleParams::default();
    let e = equilibrium(&p, 0, 2.0, 0.0).unwrap_err().to_string();
    assert!(e.contains("`tilt`") && e.contains("allowed"), "{e}");
    let e = equilibrium(&p, 0, 0.1, -1.0).unwrap_err().to_string();
    assert!(e.contains("`yaw_damping`"), "{e}");
    let e = equilibrium(&p, 7, 0.1, 0.0).unwrap_err().to_string();
    assert!(e.contains("lost_rotor"), "{e}");
    // A motor too weak for the spin: Ω_max just above hover.
    let weak = VehicleParams {
        omega_max: 380.0,
        ..p
    };
    assert!(matches!(
        equilibrium(&weak, 3, 0.17, 2.75e-3),
        Err(EquilibriumError::Infeasible { .. })
    ));
}

#[test]
fn the_quaternion_rotation_is_the_euler_rotation() {
    // Two derivations of the same body → world matrix: the ZYX product of eq. (1) and the
    // quaternion formula, on q = q_z(ψ)·q_y(θ)·q_x(φ) (scaled by 2: normalised where used),
    // including θ = ±90° where the angles are singular and the rotation is not. Both are a few
    // products of numbers ≤ 1: 1e-12 is rounding.
    use ftsta_control::relaxed_hover::{rotation_from_euler, rotation_from_quaternion};
    for &(phi, theta, psi) in &[
        (0.0, 0.0, 0.0),
        (0.3, -0.2, 2.9),
        (-1.2, 0.7, -3.1),
        (0.4, std::f64::consts::FRAC_PI_2, 1.0),
        (2.0, -std::f64::consts::FRAC_PI_2, -0.5),
    ] {
        let (sf, cf) = (0.5_f64 * phi).sin_cos();
        let (st, ct) = (0.5_f64 * theta).sin_cos();
        let (sp, cp) = (0.5_f64 * psi).sin_cos();
        let q = [
            cp * ct * cf + sp * st * sf,
            cp * ct * sf - sp * st * cf,
            cp * st * cf + sp * ct * sf,
            sp * ct * cf - cp * st * sf,
        ]
        .map(|v| 2.0 * v);
        let a = rotation_from_euler([phi, theta, psi]);
        let b = rotation_from_quaternion(q);
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (a[i][j] - b[i][j]).abs() < 1e-12,
                    "{phi} {theta} {psi}: {a:?} {b:?}"
                );
            }
        }
    }
}

/// The tilt schedule against the balance about b of Euler's equations written out in
/// `tests/euler` (not the crate's G_b): leaning the axis away from the lost rotor at spin r needs
/// τ_b = −tan α·r·G_b(r) ≥ 0 (crate docs, (R5)), so the schedule of (R6) gives no lean while G_b
/// has the other sign than at the nominal spin, a lean ∝ G_b after it, and the spin schedule's
/// α/spin_fraction at the nominal spin itself. Rotor 2 lost (a = −y, b = +x), γ = 2.75e-3 N·m·s,
/// level, at the hold point, rotor speeds of the nominal spin. Tolerance 1e-12 rad: the expected
/// tilt is the same few operations on the same numbers, so only rounding separates them.
#[test]
fn the_axis_leans_only_once_the_gyroscopic_term_can_hold_the_lean() {
    use ftsta_control::relaxed_hover::{
        HoverTarget, RelaxedHoverConfig, RelaxedHoverController, RelaxedHoverState,
    };
    use ftsta_control::signals::Measurements;
    let p = VehicleParams::default();
    let config = RelaxedHoverConfig {
        yaw_damping: 2.75e-3,
        ..RelaxedHoverConfig::default()
    };
    let lost = 1;
    let rh = RelaxedHoverController::new(&p, &config, lost).unwrap();
    let eq = equilibrium(&p, lost, config.tilt, config.yaw_damping).unwrap();
    let speeds = eq.rotor_speeds;
    let r_bar = eq.body_rates[2];
    // G_b(r) = −I_b·∂ω̇_b/∂ω_a from the hand-written equations (ω_a = 1 rad/s along a = −y).
    let g_b = |r: f64| {
        let with = angular_acceleration(&p, speeds, [0.0, -1.0, r], 0.0)[0];
        let without = angular_acceleration(&p, speeds, [0.0, 0.0, r], 0.0)[0];
        -p.inertia_x * (with - without)
    };
    let g_bar = g_b(r_bar);
    // G_b is affine in r: its zero between r = 0 and r̄.
    let r0 = -g_b(0.0) / ((g_b(r_bar) - g_b(0.0)) / r_bar);
    assert!(
        r0 * r_bar > 0.0 && r0.abs() < r_bar.abs(),
        "r0 {r0}, r̄ {r_bar}"
    );
    let f = config.spin_fraction;
    let expected = |r: f64| {
        let by_spin = (r / (f * r_bar)).clamp(0.0, config.max_tilt_factor);
        config.tilt * by_spin.min((g_b(r) / (f * g_bar)).max(0.0))
    };
    let target = HoverTarget {
        position: [0.0, 0.0, 2.0],
        ..HoverTarget::default()
    };
    let tilt_at = |r: f64| {
        let m = Measurements {
            position: target.position,
            body_rates: [0.0, 0.0, r],
            rotor_speeds: speeds,
            ..Measurements::default()
        };
        let mut state = RelaxedHoverState::default();
        let k = [1.0, 0.0, 1.0, 1.0];
        rh.step_with_motor_lag(&m, &target, &k, &mut state, 1e-3, 0.0)
            .scheduled_tilt
    };
    // Before the crossing the spin schedule alone would lean the axis; the bound holds it at 0.
    let before = 0.6 * r0;
    assert!(config.tilt * (before / (f * r_bar)) > 0.01);
    assert_eq!(tilt_at(before), 0.0);
    for r in [
        before,
        1.2 * r0,
        0.5 * (r0 + r_bar),
        0.9 * r_bar,
        r_bar,
        1.3 * r_bar,
    ] {
        let (got, want) = (tilt_at(r), expected(r));
        assert!(
            (got - want).abs() < 1e-12,
            "r {r}: tilt {got}, expected {want}"
        );
    }
    let nominal = config.tilt * (1.0 / f).min(config.max_tilt_factor);
    assert!((tilt_at(r_bar) - nominal).abs() < 1e-12);
}

/// The difference between losing rotor 1/3 and rotor 2/4 is the inertia alone, not the sign of
/// the rotor momentum h relative to the spin: the reflection x ↔ y maps the "+" layout onto
/// itself (rotor 1 ↔ 2, 3 ↔ 4) and, being a reflection, reverses every spin direction, so rotor 2
/// (clockwise, on −y) becomes a counter-clockwise rotor on −x, i.e. rotor 1. Body rates are a
/// pseudovector: (p, q, r) → −(q, p, r). So the equilibrium with rotor 2 lost on a vehicle with
/// (I_x, I_y) must be the mirror of the one with rotor 1 lost on the vehicle with (I_y, I_x) —
/// checked here against that symmetry argument, not against the crate's balance. And in every
/// equilibrium h = J_R Σ spin_i ω_i has the sign opposite to r (the side pair, which turns against
/// the lost rotor, carries it), for both pairs.
#[test]
fn rotor_pairs_differ_by_the_inertia_alone() {
    let p = VehicleParams::default();
    let swapped = VehicleParams {
        inertia_x: p.inertia_y,
        inertia_y: p.inertia_x,
        ..p
    };
    // The spin direction of each rotor in the "+" layout: 1 and 3 counter-clockwise (+1).
    let spin = [1.0, -1.0, 1.0, -1.0];
    for gamma in [0.0, 1e-3, 2.75e-3, 5e-3] {
        for tilt_deg in [5.0f64, 10.0, 15.0] {
            let tilt = tilt_deg.to_radians();
            for (lost, image) in [(1usize, 0usize), (3, 2)] {
                let eq = equilibrium(&p, lost, tilt, gamma).unwrap();
                let mirror = equilibrium(&swapped, image, tilt, gamma).unwrap();
                let [pr, qr, rr] = eq.body_rates;
                let expected = [-qr, -pr, -rr];
                // Both are bisections to rounding of the same residual, summed in another order
                // (≈ 1e-16 relative): 1e-9 relative is far above that and far below any
                // difference the inertia swap would leave (tens of per cent).
                let scale = rr.abs().max(1.0);
                for (got, want) in mirror.body_rates.iter().zip(expected) {
                    assert!(
                        (got - want).abs() < 1e-9 * scale,
                        "γ {gamma}, tilt {tilt_deg}°, rotor {}: rates {:?}, mirror {:?}",
                        lost + 1,
                        eq.body_rates,
                        mirror.body_rates
                    );
                }
                let perm = [1usize, 0, 3, 2];
                for (&w, &image_rotor) in eq.rotor_speeds.iter().zip(&perm) {
                    let w_mirror = mirror.rotor_speeds[image_rotor];
                    assert!(
                        (w - w_mirror).abs() < 1e-9 * w.max(1.0),
                        "{w} vs {w_mirror}"
                    );
                }
                for e in [&eq, &mirror] {
                    let h: f64 =
                        (0..4).map(|i| spin[i] * e.rotor_speeds[i]).sum::<f64>() * p.rotor_inertia;
                    assert!(
                        h * e.body_rates[2] < 0.0,
                        "rotor {} γ {gamma}: h = {h}, r = {}",
                        e.lost_rotor + 1,
                        e.body_rates[2]
                    );
                }
            }
        }
    }
    // The two pairs do differ on the real vehicle (I_x ≠ I_y): the test above is not vacuous.
    let r2 = equilibrium(&p, 1, 10f64.to_radians(), 2.75e-3)
        .unwrap()
        .body_rates[2];
    let r1 = equilibrium(&p, 0, 10f64.to_radians(), 2.75e-3)
        .unwrap()
        .body_rates[2];
    assert!((r2.abs() - r1.abs()).abs() > 0.5, "r2 {r2}, r1 {r1}");
}
