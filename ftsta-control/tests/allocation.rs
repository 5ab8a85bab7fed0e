//! Control allocation against analytic results (eq. (6) inverted by hand) and a property test.

use ftsta_control::{Allocator, RotorGeometry, VehicleParams};
use nalgebra::{Matrix4, Vector4};
use proptest::prelude::*;

fn allocator() -> (VehicleParams, Allocator, Matrix4<f64>) {
    let p = VehicleParams::default();
    let g = RotorGeometry::from_params(&p);
    let a = Allocator::new(&p, &g);
    let b = g.effectiveness_matrix(&p);
    (p, a, b)
}

fn hover_u(p: &VehicleParams) -> [f64; 4] {
    [p.mass * p.gravity, 0.0, 0.0, 0.0]
}

fn produced(b: &Matrix4<f64>, k: [f64; 4], a: [f64; 4]) -> Vector4<f64> {
    b * Matrix4::from_diagonal(&Vector4::from(k)) * Vector4::from(a)
}

#[test]
fn hover_gives_equal_speeds_mg_over_4kf() {
    let (p, alloc, _) = allocator();
    let a = alloc.allocate(&hover_u(&p), &[1.0; 4]);
    let expected = p.mass * p.gravity / (4.0 * p.thrust_coefficient);
    for w2 in a.omega_squared {
        // One 4×4 inverse: relative rounding ~1e-15 · condition number (~1e3 here).
        assert!(
            (w2 - expected).abs() < 1e-9 * expected,
            "{w2} vs {expected}"
        );
    }
    // ≈ 361.5 rad/s with Table 1 (hand calculation).
    assert!((a.omega[0] - 361.52).abs() < 0.01);
    assert!(!a.saturated);
}

#[test]
fn rotor4_at_k04_hover_others_carry_04_of_rotor4() {
    let (p, alloc, _) = allocator();
    let a = alloc
        .allocate(&hover_u(&p), &[1.0, 1.0, 1.0, 0.4])
        .omega_squared;
    // Analytic: roll balance a2 = k4·a4; pitch a1 = a3; yaw −a1 + a2 − a3 + k4·a4 = 0 ⇒
    // a1 = a2 = a3 = k4·a4. Tolerance: rounding of one 4×4 inverse.
    for i in 0..3 {
        assert!((a[i] - 0.4 * a[3]).abs() < 1e-9 * a[3], "{a:?}");
    }
    let expected = p.mass * p.gravity / (4.0 * p.thrust_coefficient);
    assert!((a[0] - expected).abs() < 1e-9 * expected);
}

#[test]
fn feasibility_edge_at_k4_0119_then_yaw_is_given_up() {
    let (p, alloc, b) = allocator();
    // Analytic edge: a4 = a_hover/k4 ≤ Ω_max² ⇔ k4 ≥ a_hover/Ω_max² = 1/(T/W) = 0.1192.
    let edge = p.hover_speed_squared() / (p.omega_max * p.omega_max);
    assert!((edge - 0.1192).abs() < 1e-4, "{edge}");
    let above = alloc.allocate(&hover_u(&p), &[1.0, 1.0, 1.0, edge * 1.001]);
    assert!(
        !above.yaw_given_up,
        "full four-axis hover must be feasible just above the edge"
    );
    let w = p.mass * p.gravity;
    let torque_scale = p.thrust_coefficient * p.omega_max.powi(2) * p.arm_length;
    for k4 in [edge * 0.999, 0.08, 0.05, 0.03] {
        let k = [1.0, 1.0, 1.0, k4];
        let a = alloc.allocate(&hover_u(&p), &k);
        assert!(a.saturated && a.yaw_given_up, "k4 = {k4}");
        let u = produced(&b, k, a.omega_squared);
        // Thrust, roll and pitch still met: rounding only (relative 1e-9 of the weight and of the
        // largest single-rotor torque).
        assert!((u[0] - w).abs() < 1e-9 * w, "k4 {k4}: thrust {}", u[0]);
        assert!(u[1].abs() < 1e-9 * torque_scale, "k4 {k4}: roll {}", u[1]);
        assert!(u[2].abs() < 1e-9 * torque_scale, "k4 {k4}: pitch {}", u[2]);
        assert!(u[3].abs() > 0.0, "yaw cannot be zero below the edge");
    }
}

#[test]
fn dead_rotor_gives_no_nan_and_three_rotors_hold_thrust_roll_pitch() {
    let (p, alloc, b) = allocator();
    let w = p.mass * p.gravity;
    for k4 in [0.0, 1e-12, 0.01] {
        let k = [1.0, 1.0, 1.0, k4];
        let a = alloc.allocate(&hover_u(&p), &k);
        assert!(
            a.omega.iter().chain(&a.achieved).all(|x| x.is_finite()),
            "{a:?}"
        );
        assert!(a.yaw_given_up && a.saturated);
        let u = produced(&b, k, a.omega_squared);
        // Rounding only (3×3 inverse).
        assert!((u[0] - w).abs() < 1e-9 * w);
        assert!(u[1].abs() < 1e-9 && u[2].abs() < 1e-9, "{u:?}");
    }
    let a = alloc.allocate(&hover_u(&p), &[0.0; 4]);
    assert!(a.omega.iter().all(|x| x.is_finite()));
    let a = alloc.allocate(&[f64::NAN, 0.0, 0.0, 0.0], &[1.0; 4]);
    assert!(a.omega.iter().all(|x| x.is_finite()) && a.saturated);
}

#[test]
fn priorities_thrust_then_roll_pitch_then_yaw() {
    let (p, alloc, _) = allocator();
    let w = p.mass * p.gravity;
    // Large yaw demand at hover: yaw is cut, thrust/roll/pitch exact (rounding tolerances).
    let a = alloc.allocate(&[w, 0.01, -0.01, 0.5], &[1.0; 4]);
    assert!(a.yaw_given_up && a.roll_pitch_scale == 1.0 && a.thrust_scale == 1.0);
    assert!((a.achieved[0] - w).abs() < 1e-9 * w);
    assert!((a.achieved[1] - 0.01).abs() < 1e-12 && (a.achieved[2] + 0.01).abs() < 1e-12);
    assert!(a.achieved[3] > 0.0 && a.achieved[3] < 0.5);
    // Roll torque beyond what any split of this thrust gives: roll/pitch scaled, thrust kept.
    let a = alloc.allocate(&[w, 2.0, 0.0, 0.0], &[1.0; 4]);
    assert!(a.roll_pitch_scale < 1.0 && a.thrust_scale == 1.0);
    assert!((a.achieved[0] - w).abs() < 1e-9 * w);
    // Thrust beyond 4·Kf·Ω_max²: thrust scaled, rotors at the limit, never above.
    let a = alloc.allocate(&[100.0, 0.0, 0.0, 0.0], &[1.0; 4]);
    assert!(a.thrust_scale < 1.0);
    assert!(a.omega.iter().all(|&x| x <= p.omega_max));
}

proptest! {
    // Round trip: whenever the exact solution is within the limits, B·diag(k)·a = U.
    #[test]
    fn round_trip_reproduces_u_when_feasible(
        t in 0.5f64..30.0, r in -0.5f64..0.5, q in -0.5f64..0.5, y in -0.05f64..0.05,
        k in proptest::array::uniform4(0.05f64..=1.0),
    ) {
        let (p, alloc, b) = allocator();
        let u = [t, r, q, y];
        let m = b * Matrix4::from_diagonal(&Vector4::from(k));
        let exact = m.try_inverse().unwrap() * Vector4::from(u);
        let feasible = exact.iter().all(|&x| (0.0..=p.omega_max.powi(2)).contains(&x));
        let a = alloc.allocate(&u, &k);
        prop_assert!(a.omega.iter().all(|x| x.is_finite() && *x >= 0.0 && *x <= p.omega_max));
        if feasible {
            let got = m * Vector4::from(a.omega_squared);
            // Relative 1e-9: rounding of the inverse for k ≥ 0.05 (condition number ≤ ~1e5).
            for i in 0..4 {
                let scale = if i == 0 { t } else { 1e-3 };
                prop_assert!((got[i] - u[i]).abs() <= 1e-9 * scale.max(u[i].abs()),
                    "axis {} produced {} wanted {}", i, got[i], u[i]);
            }
            prop_assert!(!a.yaw_given_up);
        }
    }
}
