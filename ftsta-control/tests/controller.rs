//! The control law against independent computations: the Euler-angle accelerations that the
//! commanded torques really produce (rigid-body equations integrated on SO(3) with nalgebra's own
//! ZYX Euler angles, second derivative by finite differences), hover, anti-windup, step-size
//! exactness and refusals.

use ftsta_control::{
    AllocationMode, ChannelGains, ControllerConfig, ControllerInputs, ControllerState,
    FlightController, Gains, InputError, RotorGeometry, SwitchingLaw, VehicleParams,
};
use nalgebra::{Matrix3, Rotation3, Vector3};
use proptest::prelude::*;

fn no_switching_gains() -> Gains {
    let g = |lambda| ChannelGains { lambda, k: 0.0 };
    Gains {
        z: g(3.0),
        phi: g(5.0),
        theta: g(6.0),
        psi: g(4.0),
    }
}

/// Euler angles (φ, θ, ψ) of body → world rotation R, by nalgebra (ZYX, eq. (1)).
fn euler(r: &Rotation3<f64>) -> Vector3<f64> {
    let (a, b, c) = r.euler_angles();
    Vector3::new(a, b, c)
}

#[test]
fn nalgebra_euler_convention_is_eq1() {
    let (phi, th, psi) = (0.3_f64, -0.2_f64, 1.1_f64);
    let r = Rotation3::from_euler_angles(phi, th, psi);
    let (c, s) = (f64::cos, f64::sin);
    #[rustfmt::skip]
    let eq1 = Matrix3::new(
        c(th) * c(psi), s(phi) * s(th) * c(psi) - c(phi) * s(psi), c(phi) * s(th) * c(psi) + s(phi) * s(psi),
        c(th) * s(psi), s(phi) * s(th) * s(psi) + c(phi) * c(psi), c(phi) * s(th) * s(psi) - s(phi) * c(psi),
        -s(th), s(phi) * c(th), c(phi) * c(th),
    );
    // Same products of the same sines and cosines: rounding only.
    assert!((r.matrix() - eq1).abs().max() < 1e-15);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// With k = 0 the law asks η̈ = η̈_d − λ(η̇ − η̇_d) and z̈ = z̈_d − λ(ż − ż_d); the torques and
    /// thrust it outputs must produce exactly that on the true rigid body.
    #[test]
    fn commanded_torques_produce_the_requested_euler_accelerations(
        phi in -0.6f64..0.6, theta in -0.6f64..0.6, psi in -3.0f64..3.0,
        rates in proptest::array::uniform3(-1.5f64..1.5),
        ref_val in proptest::array::uniform4(-0.5f64..0.5),
        ref_rate in proptest::array::uniform4(-0.5f64..0.5),
        ref_acc in proptest::array::uniform4(-0.5f64..0.5),
        vz in -1.0f64..1.0,
        spin in 300.0f64..420.0,
    ) {
        let params = VehicleParams::default();
        let config = ControllerConfig { gains: no_switching_gains(), ..ControllerConfig::default() };
        let ctl = FlightController::new(config).unwrap();
        let mut inputs = ControllerInputs::default();
        inputs.measurements.euler = [phi, theta, psi];
        inputs.measurements.body_rates = rates;
        inputs.measurements.velocity = [0.0, 0.0, vz];
        inputs.measurements.position = [0.0, 0.0, 1.0];
        // Unequal rotor speeds: a net rotor angular momentum for the gyroscopic term.
        inputs.measurements.rotor_speeds = [spin, 350.0, spin, 370.0];
        inputs.reference.value = [1.0 + ref_val[0], ref_val[1], ref_val[2], ref_val[3]];
        inputs.reference.rate = ref_rate;
        inputs.reference.accel = ref_acc;
        let out = ctl.evaluate(&inputs).unwrap();
        prop_assume!(!out.saturated);

        let inertia = Matrix3::from_diagonal(&Vector3::new(params.inertia_x, params.inertia_y, params.inertia_z));
        let geometry = RotorGeometry::from_params(&params);
        let h = params.rotor_inertia * geometry.net_rotor_speed(&inputs.measurements.rotor_speeds);
        let w = Vector3::from(rates);
        let tau = Vector3::new(out.u[1], out.u[2], out.u[3]);
        // Euler's equations with the rotor angular momentum h·e_z (body frame).
        let wdot = inertia.try_inverse().unwrap()
            * (tau - w.cross(&(inertia * w)) - w.cross(&Vector3::new(0.0, 0.0, h)));
        let r0 = Rotation3::from_euler_angles(phi, theta, psi);
        // Body-frame rotation vector to second order (Magnus: commutator terms are O(δ³)).
        let at = |d: f64| r0 * Rotation3::new(w * d + wdot * (0.5 * d * d));
        let delta = 1e-4;
        let (em, e0, ep) = (euler(&at(-delta)), euler(&at(0.0)), euler(&at(delta)));
        let mut dd = (ep - 2.0 * e0 + em) / (delta * delta);
        // ψ may wrap across ±π between samples.
        let wrap = |x: f64| (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        dd[2] = wrap(ep[2] - e0[2]) / (delta * delta) - wrap(e0[2] - em[2]) / (delta * delta);
        let first = (ep - em) / (2.0 * delta);
        let lambdas = [5.0, 6.0, 4.0];
        for i in 0..3 {
            let rate_i = if i == 2 { (wrap(ep[2] - em[2])) / (2.0 * delta) } else { first[i] };
            let wanted = ref_acc[i + 1] - lambdas[i] * (rate_i - ref_rate[i + 1]);
            // Truncation O(δ)·|d³η/dt³| ≈ 1e-4·O(10) plus rounding 1e-16/δ² ≈ 1e-8: 5e-3 rad/s² is
            // far below the accelerations involved (O(1)–O(10)), so a wrong sign or a missing
            // coupling term (which are O(0.1)–O(1)) cannot pass.
            prop_assert!((dd[i] - wanted).abs() < 5e-3, "axis {}: got {} wanted {}", i, dd[i], wanted);
        }
        // Altitude: z̈ = cos φ cos θ·U1/m − g (eqs. (10)–(12)).
        let zdd = r0.matrix()[(2, 2)] * out.u[0] / params.mass - params.gravity;
        let wanted = ref_acc[0] - 3.0 * (vz - ref_rate[0]);
        prop_assert!((zdd - wanted).abs() < 1e-9, "z: {} vs {}", zdd, wanted);
    }
}

#[test]
fn hover_at_rest_on_reference_commands_hover_speed_everywhere() {
    let params = VehicleParams::default();
    let mut ctl = FlightController::new(ControllerConfig::default()).unwrap();
    let hover = params.hover_speed_squared().sqrt();
    let mut inputs = ControllerInputs::default();
    inputs.measurements.rotor_speeds = [hover; 4];
    for _ in 0..1000 {
        let out = ctl.step(&inputs, 1e-3).unwrap();
        for w in out.omega_cmd {
            // Rounding of the inverse only.
            assert!((w - hover).abs() < 1e-9 * hover, "{w}");
        }
        assert_eq!(out.s, [0.0; 4]);
        assert!(!out.saturated);
    }
}

#[test]
fn integral_does_not_wind_up_while_yaw_is_given_up() {
    let config = ControllerConfig {
        allocation: AllocationMode::External,
        ..ControllerConfig::default()
    };
    let mut ctl = FlightController::new(config).unwrap();
    let mut inputs = ControllerInputs::default();
    inputs.measurements.rotor_speeds = [360.0; 4];
    inputs.measurements.euler = [0.0, 0.0, 0.5];
    inputs.k_ext = [1.0, 1.0, 1.0, 0.0]; // rotor 4 dead: yaw cannot be delivered.
    for _ in 0..2000 {
        let out = ctl.step(&inputs, 1e-3).unwrap();
        assert!(out.saturated);
    }
    assert_eq!(
        ctl.state().sta_integral[3],
        0.0,
        "the yaw integral must be held"
    );
    // A small yaw error with healthy rotors, within the yaw authority: the integral moves (so the
    // test above can fail).
    let mut healthy = FlightController::new(ControllerConfig::default()).unwrap();
    inputs.k_ext = [1.0; 4];
    inputs.measurements.euler = [0.0, 0.0, 0.002];
    for _ in 0..10 {
        healthy.step(&inputs, 1e-3).unwrap();
    }
    assert!(healthy.state().sta_integral[3] < 0.0);
}

#[test]
fn integral_is_exact_for_variable_steps() {
    // Samples whose errors change sign from one to the next, held over steps of different
    // lengths: the integral must be Σ −β·sign(s_j)·h_j with s_j = ė_j + λ·e_j computed here
    // from the inputs, each sign held over its own step (a law that used the next step's
    // length, or the previous sample's sign, gives a different sum).
    let config = ControllerConfig::default();
    let mut ctl = FlightController::new(config).unwrap();
    let steps = [0.5e-3, 2e-3, 1e-3, 3e-3, 0.25e-3, 1.5e-3];
    // (z error, φ error, θ error, ψ error) per sample; rates zero, so s = λ·e.
    let errors = [
        [0.001, -0.002, 0.003, -0.001],
        [-0.002, 0.001, -0.001, 0.002],
        [0.003, 0.002, -0.002, -0.003],
        [-0.001, -0.003, 0.001, 0.001],
        [0.002, 0.001, 0.002, -0.002],
        [-0.003, -0.001, -0.003, 0.003],
    ];
    let mut expected = [0.0f64; 4];
    for (h, e) in steps.iter().zip(errors) {
        let mut inputs = ControllerInputs::default();
        inputs.measurements.rotor_speeds = [360.0; 4];
        inputs.measurements.position = [0.0, 0.0, e[0]];
        inputs.measurements.euler = [e[1], e[2], e[3]];
        let out = ctl.step(&inputs, *h).unwrap();
        assert!(!out.saturated, "the anti-windup must not act in this test");
        for i in 0..4 {
            let gains = config.gains.channel(i);
            let s = gains.lambda * e[i];
            assert!((out.s[i] - s).abs() < 1e-12, "s[{i}] = {} vs {s}", out.s[i]);
            expected[i] += -1.1 * gains.k * s.signum() * h;
        }
    }
    for (i, want) in expected.iter().enumerate() {
        let got = ctl.state().sta_integral[i];
        // Six additions of terms ≤ 1.65 rad/s² (β·h ≤ 550·3e-3): rounding ~1e-15; 1e-12 allows
        // it and no wrong sign or step (the smallest term is 550·0.25e-3 = 0.14).
        assert!((got - want).abs() < 1e-12, "{i}: {got} vs {}", want);
    }
}

#[test]
fn refuses_nan_inputs_and_bad_steps_and_bad_config() {
    let mut ctl = FlightController::new(ControllerConfig::default()).unwrap();
    // A few valid steps first, off the reference, so the state has non-trivial integrals, an
    // estimate and a last command: a refused step must leave all of it as it was.
    let mut valid = ControllerInputs::default();
    valid.measurements.rotor_speeds = [360.0, 350.0, 362.0, 300.0];
    valid.measurements.euler = [0.02, -0.01, 0.03];
    for _ in 0..5 {
        ctl.step(&valid, 1e-3).unwrap();
    }
    let before = *ctl.state();
    assert_ne!(before, ControllerState::default());
    let mut inputs = valid;
    inputs.measurements.body_rates[1] = f64::NAN;
    let e = ctl.step(&inputs, 1e-3).unwrap_err();
    assert!(
        matches!(
            e,
            InputError::NotFinite {
                field: "p, q, r",
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(*ctl.state(), before, "a refused input changed the state");
    for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(matches!(ctl.step(&valid, dt), Err(InputError::BadStep(_))));
        assert_eq!(
            *ctl.state(),
            before,
            "a refused step {dt} changed the state"
        );
    }
    let mut config = ControllerConfig::default();
    config.params.mass = 0.0;
    let e = FlightController::new(config).unwrap_err().to_string();
    assert!(e.contains("`mass`") && e.contains("allowed"), "{e}");
    let mut config = ControllerConfig::default();
    config.gains.psi.lambda = -2.0;
    let e = FlightController::new(config).unwrap_err().to_string();
    assert!(e.contains("gains.psi.lambda"), "{e}");
    let config = ControllerConfig {
        switching: SwitchingLaw::Continuous { n: 3, width: 1.0 },
        ..ControllerConfig::default()
    };
    assert!(FlightController::new(config)
        .unwrap_err()
        .to_string()
        .contains("continuous_exponent"));
}

/// Rotor thrusts F_i = k_i·K_f·ω_i² of a command, N.
fn thrusts(p: &VehicleParams, k: &[f64; 4], w: &[f64; 4]) -> [f64; 4] {
    std::array::from_fn(|i| k[i] * p.thrust_coefficient * w[i] * w[i])
}

/// The yaw torques, N·m, for which thrust `t`, roll torque `tx` and pitch torque `ty` are met
/// with every rotor thrust in [0, k_i·K_f·Ω_max²], from the mixer inverted by hand (rotor 1 at
/// −x, 2 at −y, 3 at +x, 4 at +y; 2 and 4 yaw positive): with c = K_m/K_f,
/// F1,3 = (t − τz/c)/4 ± ty/(2l) and F4,2 = (t + τz/c)/4 ± tx/(2l), each affine in τz.
fn feasible_yaw(p: &VehicleParams, k: &[f64; 4], t: f64, tx: f64, ty: f64) -> (f64, f64) {
    let c = p.drag_coefficient / p.thrust_coefficient;
    let l = p.arm_length;
    // F_i = a_i + b_i·τz.
    let a = [
        t / 4.0 + ty / (2.0 * l),
        t / 4.0 - tx / (2.0 * l),
        t / 4.0 - ty / (2.0 * l),
        t / 4.0 + tx / (2.0 * l),
    ];
    let b = [
        -1.0 / (4.0 * c),
        1.0 / (4.0 * c),
        -1.0 / (4.0 * c),
        1.0 / (4.0 * c),
    ];
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for i in 0..4 {
        let f_max = k[i] * p.thrust_coefficient * p.omega_max * p.omega_max;
        let (e0, e1) = ((0.0 - a[i]) / b[i], (f_max - a[i]) / b[i]);
        lo = lo.max(e0.min(e1));
        hi = hi.min(e0.max(e1));
    }
    (lo, hi)
}

#[test]
fn a_given_up_yaw_axis_brakes_the_spin_at_the_edge_of_the_feasible_yaw_torques() {
    let p = VehicleParams::default();
    let config = ControllerConfig {
        allocation: AllocationMode::External,
        ..ControllerConfig::default()
    };
    let ctl = FlightController::new(config).unwrap();
    // Rotor 1 at k = 0.13, between the hover limit (1/8.39 = 0.119) and the four-axis limit at
    // this tilt: its Ω_max gives 1.15 N of the ≈ 1.3 N a quarter of the thrust needs at
    // φ = θ = 0.45 rad, so yaw is given up and the feasible yaw torques all spin the vehicle up.
    let k = [0.13, 1.0, 1.0, 1.0];
    let (phi, theta) = (0.45_f64, 0.45_f64);
    let mut inputs = ControllerInputs {
        k_ext: k,
        ..ControllerInputs::default()
    };
    inputs.measurements.position = [0.0, 0.0, 2.0];
    inputs.measurements.euler = [phi, theta, 0.0];
    inputs.measurements.rotor_speeds = [p.hover_speed_squared().sqrt(); 4];
    inputs.reference.value = [2.0, phi, theta, 3.0];
    let torque_scale = p.drag_coefficient * p.omega_max * p.omega_max;
    let mut picked = Vec::new();
    // ψ̇ = 2 rad/s (above the brake rate) and 0.3 rad/s (below it), φ̇ = θ̇ = 0:
    // body rates p = −sθ·ψ̇, q = sφ·cθ·ψ̇, r = cφ·cθ·ψ̇. The yaw error −3 rad makes the tracking
    // law ask for more spin (s = ψ̇ + λ·e < 0); the brake asks for less.
    for psi_dot in [2.0, 0.3] {
        inputs.measurements.body_rates = [
            -theta.sin() * psi_dot,
            phi.sin() * theta.cos() * psi_dot,
            phi.cos() * theta.cos() * psi_dot,
        ];
        let out = ctl.evaluate(&inputs).unwrap();
        assert!(out.saturated, "{out:?}");
        // The reported controls are those of the command (rounding of the 4×4 solve: 1e-9).
        let f = thrusts(&p, &k, &out.omega_cmd);
        let c = p.drag_coefficient / p.thrust_coefficient;
        let l = p.arm_length;
        let by_hand = [
            f.iter().sum::<f64>(),
            l * (f[3] - f[1]),
            l * (f[0] - f[2]),
            c * (-f[0] + f[1] - f[2] + f[3]),
        ];
        for j in 0..4 {
            assert!(
                (by_hand[j] - out.u[j]).abs() <= 1e-9 * by_hand[0],
                "{j}: {by_hand:?} vs {:?}",
                out.u
            );
        }
        let (lo, hi) = feasible_yaw(&p, &k, out.u[0], out.u[1], out.u[2]);
        // Thrust, roll and pitch met with a real choice of yaw torque left, all of it positive
        // (spinning up): the test is about which end is taken.
        assert!(lo > 0.0 && hi - lo > 0.01 * torque_scale, "{lo} {hi}");
        picked.push((out.u[3], lo, hi));
    }
    // 1e-9 of the largest yaw torque: the rounding of the allocator's interval and of the solve
    // by hand, far below the interval's width.
    let tol = 1e-9 * torque_scale;
    let (brake, lo, _) = picked[0];
    assert!(
        (brake - lo).abs() <= tol,
        "spinning at 2 rad/s: the least spin-up torque {lo}, got {brake}"
    );
    let (track, _, hi) = picked[1];
    assert!(
        (track - hi).abs() <= tol,
        "at 0.3 rad/s the tracking law keeps the angle's demand: {hi}, got {track}"
    );
}
