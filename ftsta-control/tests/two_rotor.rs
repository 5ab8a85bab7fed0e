//! The two-opposing-rotors-off equilibrium against Euler's equations written out in `tests/euler` (not the
//! crate's balance) and against the closed form r = κ·m g/γ.

use ftsta_control::two_rotor::{two_rotor_equilibrium, TwoRotorError};
use ftsta_control::VehicleParams;

mod euler;
use euler::angular_acceleration;

#[test]
fn every_two_rotor_equilibrium_is_a_steady_spin_of_eulers_equations() {
    let p = VehicleParams::default();
    for j in 0..4 {
        for gamma in [1e-3, 2.75e-3, 5e-3] {
            let eq = two_rotor_equilibrium(&p, j, gamma).unwrap();
            let wdot = angular_acceleration(&p, eq.rotor_speeds, [0.0, 0.0, eq.spin_rate], gamma);
            // The closed form leaves only rounding: ~1e-16 N·m / I ~ 1e-3 → 1e-13 rad/s²; 1e-9
            // rad/s² is far below anything a controller notices.
            for (axis, v) in wdot.iter().enumerate() {
                assert!(v.abs() < 1e-9, "lost {} γ {gamma}: ω̇[{axis}] = {v}", j + 1);
            }
            assert_eq!(eq.rotor_speeds[j], 0.0);
            assert_eq!(eq.rotor_speeds[(j + 2) % 4], 0.0);
            let thrust: f64 = eq
                .rotor_speeds
                .iter()
                .map(|w| p.thrust_coefficient * w * w)
                .sum();
            assert!((thrust - p.mass * p.gravity).abs() < 1e-12 * thrust);
            // Live 2 and 4 turn clockwise, their reactions push +z: r > 0 when 1 and 3 are lost.
            let expected_sign = if j % 2 == 0 { 1.0 } else { -1.0 };
            assert_eq!(eq.spin_rate.signum(), expected_sign);
        }
    }
}

#[test]
fn the_spin_rate_is_inversely_proportional_to_the_yaw_damping() {
    // Table 1: κ = K_m/K_f, r = κ m g/γ typed out with the paper's numbers (1e-12: rounding).
    let p = VehicleParams::default();
    let r = two_rotor_equilibrium(&p, 0, 2.75e-3).unwrap().spin_rate;
    let expected = 2.42e-7 / 8.05e-6 * 0.429 * 9.81 / 2.75e-3;
    assert!((r - expected).abs() < 1e-12 * expected, "{r} vs {expected}");
    let r2 = two_rotor_equilibrium(&p, 0, 5.5e-3).unwrap().spin_rate;
    assert!((r / r2 - 2.0).abs() < 1e-12);
}

#[test]
fn without_yaw_damping_there_is_no_equilibrium() {
    let p = VehicleParams::default();
    match two_rotor_equilibrium(&p, 1, 0.0) {
        Err(TwoRotorError::NoDamping { a, b, accel }) => {
            assert_eq!((a, b), (2, 4));
            // κ m g / I_z with Table 1 typed in (1e-12: rounding).
            let expected = 2.42e-7 / 8.05e-6 * 0.429 * 9.81 / 4.80e-3;
            assert!((accel - expected).abs() < 1e-12 * expected);
        }
        other => panic!("expected NoDamping, got {other:?}"),
    }
    assert!(two_rotor_equilibrium(&p, 4, 1e-3).is_err());
    assert!(two_rotor_equilibrium(&p, 0, f64::NAN).is_err());
}

/// The two-rotor mode's command lag against the closed-form step response of a first-order lag,
/// 1 − exp(−t/T) with T = 25 ms − τ: exact for a held input, so the tolerance is rounding
/// (1e-9 of the step). With the controller's motor model already that slow, no lag is added.
#[test]
fn the_two_rotor_command_lag_is_the_first_order_lag_the_motor_model_leaves_out() {
    use ftsta_control::relaxed_hover::{
        RelaxedHoverConfig, RelaxedHoverController, RelaxedHoverState,
    };
    let p = VehicleParams::default();
    let rh = RelaxedHoverController::new(&p, &RelaxedHoverConfig::default(), 0).unwrap();
    let start = [0.0, 300.0, 0.0, 300.0];
    let cmd = [0.0, 400.0, 0.0, 500.0];
    let dt = 1e-3;
    for tau in [0.0, 0.01] {
        let lag = 0.025 - tau;
        let mut s = RelaxedHoverState::default();
        let mut out = [0.0; 4];
        for k in 1..=40 {
            out = rh.pair_command_lag(&cmd, &start, tau, &mut s, dt);
            let t = k as f64 * dt;
            for i in [1, 3] {
                let want = cmd[i] + (start[i] - cmd[i]) * (-t / lag).exp();
                assert!(
                    (out[i] - want).abs() < 1e-9 * (cmd[i] - start[i]),
                    "{tau} {k} {i}"
                );
            }
        }
        assert_eq!([out[0], out[2]], [0.0, 0.0], "lost rotors stay off");
        // A zero-length step (an evaluation) changes nothing.
        let before = s;
        rh.pair_command_lag(&cmd, &start, tau, &mut s, 0.0);
        assert_eq!(before, s);
    }
    let mut s = RelaxedHoverState::default();
    assert_eq!(rh.pair_command_lag(&cmd, &start, 0.025, &mut s, dt), cmd);
    assert_eq!(rh.pair_command_lag(&cmd, &start, 0.05, &mut s, dt), cmd);
}
