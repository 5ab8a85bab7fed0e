//! Fault kinds, motor model, sensor noise and refusal of bad configurations.

use quadrotor_plant::{
    build_plant, FaultEvent, FaultKind, InitialState, MotorModel, Plant, PlantConfig, PlantKind,
    SensorModel, SensorNoise,
};

fn with_fault(kind: FaultKind, level: Option<f64>, time: f64) -> PlantConfig {
    PlantConfig {
        faults: vec![FaultEvent {
            time,
            rotor: 4,
            kind,
            level,
        }],
        ..PlantConfig::default()
    }
}

/// Rotor 1's speed on the RK4 plant with `motor` after `steps` steps commanding `target`
/// rad/s to every rotor from hover; first the hover speed it starts at.
fn motor_response(motor: MotorModel, target: f64, steps: usize) -> (f64, f64) {
    let config = PlantConfig {
        motor,
        ..PlantConfig::default()
    };
    let w0 = config.params.hover_speed_squared().sqrt();
    let mut plant = build_plant(PlantKind::Ode, &config, &InitialState::default()).unwrap();
    run(&mut plant, [target; 4], steps);
    (w0, plant.state().rotor_speeds[0])
}

/// The default configuration with the ground plane at `height` m (world z).
fn ground_at(height: f64) -> PlantConfig {
    PlantConfig {
        ground: true,
        ground_height: height,
        ..PlantConfig::default()
    }
}

/// The RK4 plant of the default configuration at the default initial state.
fn default_ode() -> Box<dyn Plant + Send> {
    build_plant(
        PlantKind::Ode,
        &PlantConfig::default(),
        &InitialState::default(),
    )
    .unwrap()
}

fn run(plant: &mut Box<dyn Plant + Send>, cmd: [f64; 4], steps: usize) {
    for _ in 0..steps {
        plant.set_rotor_commands(&cmd);
        plant.step(1e-3);
    }
}

#[test]
fn speed_fault_slows_the_rotor_to_sqrt_k() {
    let config = with_fault(FaultKind::Speed, Some(0.4), 0.0);
    for kind in PlantKind::ALL {
        let mut plant = build_plant(kind, &config, &InitialState::default()).unwrap();
        let cmd = [400.0, 410.0, 420.0, 430.0];
        run(&mut plant, cmd, 3);
        let s = plant.state();
        // Ideal motor: the measured speed is exactly √k·command (one multiplication, 1e-12 is
        // rounding); the healthy rotors follow their commands exactly.
        assert!(
            (s.rotor_speeds[3] - 0.4f64.sqrt() * 430.0).abs() < 1e-12,
            "{:?}",
            s.rotor_speeds
        );
        assert_eq!(&s.rotor_speeds[..3], &cmd[..3]);
        assert!((s.rotor_effectiveness[3] - 0.4).abs() < 1e-15);
    }
}

/// Vertical acceleration over the first 10 ms at hover commands, from z = ½·a·t²; with rotor 4's
/// thrust × k the net force is (k − 1)·mg/4, so a = (k − 1)·g/4. The roll torque this causes
/// tilts the vehicle by ≤ ½·84 rad/s²·(10 ms)² = 4e-3 rad, changing a by < 3e-5 relative.
fn vertical_accel(config: &PlantConfig, kind: PlantKind) -> (f64, [f64; 4]) {
    let w = config.params.hover_speed_squared().sqrt();
    let mut plant = build_plant(kind, config, &InitialState::default()).unwrap();
    run(&mut plant, [w; 4], 10);
    let s = plant.state();
    (2.0 * s.position[2] / (0.01f64 * 0.01), s.rotor_speeds)
}

#[test]
fn thrust_fault_keeps_the_speed_and_scales_the_thrust() {
    let k = 0.4;
    let config = with_fault(FaultKind::Thrust, Some(k), 0.0);
    let g = config.params.gravity;
    let w = config.params.hover_speed_squared().sqrt();
    for kind in PlantKind::ALL {
        let (a, speeds) = vertical_accel(&config, kind);
        // Invisible in the speeds: exactly as commanded.
        assert_eq!(speeds, [w; 4]);
        let expected = (k - 1.0) * g / 4.0;
        // 1e-3 relative: the tilt argument above plus the z readout being second order.
        assert!(
            (a / expected - 1.0).abs() < 1e-3,
            "{kind}: a = {a}, expected {expected}"
        );
    }
    // A speed fault with the same k gives the same thrust (k·K_f·ω² either way); only the rotor
    // gyroscopic coupling differs (J_R·√k·ω instead of J_R·ω), a 1e-7-level effect on z.
    let (a_speed, speeds) =
        vertical_accel(&with_fault(FaultKind::Speed, Some(k), 0.0), PlantKind::Ode);
    let (a_thrust, _) = vertical_accel(&config, PlantKind::Ode);
    assert!(
        (a_speed / a_thrust - 1.0).abs() < 1e-9,
        "{a_speed} vs {a_thrust}"
    );
    assert!((speeds[3] - k.sqrt() * w).abs() < 1e-9);
}

#[test]
fn loss_removes_thrust_and_speed() {
    let config = with_fault(FaultKind::Loss, None, 0.0);
    let g = config.params.gravity;
    for kind in PlantKind::ALL {
        let (a, speeds) = vertical_accel(&config, kind);
        assert_eq!(speeds[3], 0.0);
        assert!((a / (-g / 4.0) - 1.0).abs() < 1e-3, "{kind}: {a}");
        let plant = build_plant(kind, &config, &InitialState::default()).unwrap();
        // Before the first step the schedule has not run: the rotor is still whole.
        assert_eq!(plant.state().rotor_effectiveness[3], 1.0);
    }
}

#[test]
fn stuck_rotor_keeps_its_speed_at_the_fault_time() {
    let config = PlantConfig {
        motor: MotorModel::first_order(0.05),
        ..with_fault(FaultKind::Stuck, None, 0.1)
    };
    for kind in PlantKind::ALL {
        let mut plant = build_plant(kind, &config, &InitialState::default()).unwrap();
        run(&mut plant, [500.0; 4], 100);
        let at_fault = plant.state().rotor_speeds[3];
        run(&mut plant, [200.0; 4], 100);
        let s = plant.state();
        // Frozen exactly (copied, not integrated), while the healthy rotors moved on.
        assert_eq!(s.rotor_speeds[3], at_fault, "{kind}");
        assert!(
            s.rotor_speeds[0] < at_fault - 50.0,
            "{kind}: {:?}",
            s.rotor_speeds
        );
    }
}

#[test]
fn first_order_motor_follows_the_exponential() {
    let tau = 0.03;
    let (w0, w) = motor_response(MotorModel::first_order(tau), 600.0, 40);
    let expected = 600.0 + (w0 - 600.0) * (-0.04 / tau).exp();
    // Exact discretisation of the lag: only rounding over 40 products (1e-9 rad/s).
    assert!((w - expected).abs() < 1e-9);
    // Commands are limited to [0, Ω_max], NaN is motor off.
    let mut ideal = default_ode();
    run(&mut ideal, [1e6, -5.0, f64::NAN, 300.0], 1);
    assert_eq!(
        ideal.state().rotor_speeds,
        [PlantConfig::default().params.omega_max, 0.0, 0.0, 300.0]
    );
}

/// `ω̇ = clamp((target − ω)/τ, −S, S)` by explicit Euler with 1 µs steps: an independent,
/// first-order-accurate integration of the motor with slew limit and up/down constants.
fn motor_by_small_steps(w0: f64, target: f64, tau: f64, slew: f64, t: f64) -> (f64, f64) {
    let n = (t / 1e-6).round() as usize;
    let (mut w, mut area) = (w0, 0.0);
    for _ in 0..n {
        let rate = ((target - w) / tau).clamp(-slew, slew);
        area += (w + 0.5 * rate * 1e-6) * 1e-6;
        w += rate * 1e-6;
    }
    (w, area / t)
}

#[test]
fn slew_limited_motor_with_up_and_down_constants_matches_a_fine_integration() {
    let (up, down, slew) = (0.0125, 0.025, 1.5e4);
    for (w0, target, h) in [
        (300.0, 900.0, 0.004), // ramps at S the whole substep (gap 600 > S·τ = 187.5)
        (300.0, 900.0, 0.04),  // ramps ~27 ms, then the exponential
        (300.0, 400.0, 0.004), // within S·τ: exponential only
        (900.0, 200.0, 0.04),  // down: τ = 25 ms, S·τ = 375, ramp then exponential
    ] {
        let tau = if target < w0 { down } else { up };
        let (end, mean) =
            quadrotor_plant::rotors::first_order_substep(w0, target, tau, Some(slew), h);
        let (end_ref, mean_ref) = motor_by_small_steps(w0, target, tau, slew, h);
        // Euler with 1 µs steps on 12.5–25 ms time constants is off by about |ω̇|·1 µs
        // (≤ 0.015 rad/s); 0.02 rad/s allows that, while a wrong time constant, ramp length or
        // mean rule is off by rad/s to tens of rad/s.
        assert!(
            (end - end_ref).abs() < 0.02,
            "{w0}→{target} in {h}: end {end} vs {end_ref}"
        );
        assert!(
            (mean - mean_ref).abs() < 0.02,
            "{w0}→{target} in {h}: mean {mean} vs {mean_ref}"
        );
    }
    // Through the plant: the down constant applies when slowing down.
    let motor = MotorModel::FirstOrder {
        time_constant: up,
        time_constant_down: Some(down),
        slew_limit: None,
    };
    let (w0, w) = motor_response(motor, 100.0, 10);
    let expected = 100.0 + (w0 - 100.0) * (-0.01 / down).exp();
    // Exact discretisation: rounding only.
    assert!((w - expected).abs() < 1e-9);
}

#[test]
fn sensor_noise_is_seeded_and_has_the_configured_spread() {
    let truth = default_ode().state();
    let mut exact = SensorModel::new(&SensorNoise::default(), 1);
    assert_eq!(exact.measure(&truth), truth);
    let noise = SensorNoise {
        euler: 0.01,
        ..SensorNoise::default()
    };
    let (mut a, mut b) = (SensorModel::new(&noise, 7), SensorModel::new(&noise, 7));
    let n = 20_000;
    let mut sum_sq = 0.0;
    for _ in 0..n {
        let (ma, mb) = (a.measure(&truth), b.measure(&truth));
        assert_eq!(ma, mb, "same seed, same stream");
        assert_eq!(ma.position, truth.position);
        sum_sq += (ma.euler[0] - truth.euler[0]).powi(2);
    }
    let sigma = (sum_sq / n as f64).sqrt();
    // Sample standard deviation of 20 000 draws: relative standard error 1/√(2n) = 0.5 %; 3 %
    // is six standard errors.
    assert!((sigma / 0.01 - 1.0).abs() < 0.03, "σ = {sigma}");
    let other = SensorModel::new(&noise, 8).measure(&truth);
    assert_ne!(other, SensorModel::new(&noise, 7).measure(&truth));
}

fn error_of(config: &PlantConfig) -> String {
    config.validate().unwrap_err().to_string()
}

#[test]
fn bad_configurations_name_the_field() {
    let fault = |time, rotor, kind, level| PlantConfig {
        faults: vec![FaultEvent {
            time,
            rotor,
            kind,
            level,
        }],
        ..PlantConfig::default()
    };
    let cases = [
        (
            fault(0.0, 5, FaultKind::Speed, Some(0.5)),
            "faults[0].rotor",
            "1, 2, 3 or 4",
        ),
        (
            fault(0.0, 0, FaultKind::Speed, Some(0.5)),
            "faults[0].rotor",
            "1, 2, 3 or 4",
        ),
        (
            fault(0.0, 1, FaultKind::Speed, Some(1.5)),
            "faults[0].level",
            "[0, 1]",
        ),
        (
            fault(-1.0, 1, FaultKind::Loss, None),
            "faults[0].time",
            "[0, inf]",
        ),
        (
            fault(0.0, 1, FaultKind::Thrust, None),
            "faults[0].level",
            "required",
        ),
        (
            PlantConfig {
                motor: MotorModel::first_order(0.0),
                ..PlantConfig::default()
            },
            "motor.time_constant",
            "(0, inf)",
        ),
        (
            PlantConfig {
                substeps: 0,
                ..PlantConfig::default()
            },
            "substeps",
            "1..=1000",
        ),
        (
            PlantConfig {
                yaw_damping: -1.0,
                ..PlantConfig::default()
            },
            "yaw_damping",
            "[0, inf]",
        ),
        (
            PlantConfig {
                sensor_noise: SensorNoise {
                    velocity: f64::NAN,
                    ..SensorNoise::default()
                },
                ..PlantConfig::default()
            },
            "sensor_noise.velocity",
            "[0, inf]",
        ),
    ];
    for (config, field, allowed) in cases {
        let e = error_of(&config);
        assert!(
            e.contains(&format!("`{field}`")) && e.contains(allowed),
            "{e}"
        );
        // build_plant refuses the same, never panics.
        for kind in PlantKind::ALL {
            assert!(build_plant(kind, &config, &InitialState::default()).is_err());
        }
    }
    let mut p = PlantConfig::default();
    p.params.mass = -1.0;
    assert!(error_of(&p).contains("`params.mass`"));
    let e = InitialState {
        euler: [0.0, 2.0, 0.0],
        ..InitialState::default()
    }
    .validate()
    .unwrap_err();
    assert!(e.to_string().contains("initial_state.euler[1]"), "{e}");
    // Ground above the start point.
    let grounded = ground_at(0.0);
    for kind in PlantKind::ALL {
        let e = build_plant(kind, &grounded, &InitialState::default())
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("initial_state.position[2]"), "{e}");
    }
}

#[test]
fn toml_refuses_unknown_fields_and_reads_faults() {
    let ok: PlantConfig = toml::from_str(
        "substeps = 2\nmotor = { kind = \"first_order\", time_constant = 0.02 }\n\
         [[faults]]\ntime = 0.0\nrotor = 4\nkind = \"speed\"\nlevel = 0.4\n",
    )
    .unwrap();
    ok.validate().unwrap();
    assert_eq!(ok.faults[0].kind, FaultKind::Speed);
    let e = toml::from_str::<PlantConfig>("substep = 2\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("substep"), "{e}");
    let e = toml::from_str::<PlantConfig>("[[faults]]\ntime = 0\nrotor = 1\nkind = \"wobble\"\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("wobble"), "{e}");
}

/// A fast dive from far above the ground: the rapier plant keeps its airframe colliders
/// disabled while the ground is out of reach of a step and must bring them back in time even at
/// 4 cm per step.
#[test]
fn fast_dive_onto_the_ground_is_a_crash_with_its_time() {
    let config = ground_at(-10.0);
    let v0 = -40.0;
    let start = InitialState {
        velocity: [0.0, 0.0, v0],
        ..InitialState::default()
    };
    for kind in PlantKind::ALL {
        let mut plant = build_plant(kind, &config, &start).unwrap();
        run(&mut plant, [0.0; 4], 400);
        // z(t) = v0·t − g·t²/2 reaches −9.99 (arms' underside 1 cm below the centre at −10):
        // g/2·t² − v0·t − 9.99 = 0. Reported at the first step boundary at or after the touch:
        // up to one 1 ms step late (1.5 ms with rounding margin, as for the free fall).
        let g = config.params.gravity;
        let expected = (v0 + (v0 * v0 + 2.0 * g * 9.99).sqrt()) / g;
        let t = plant.crashed_at().expect("dived through the ground");
        assert!(
            (t - expected).abs() < 1.5e-3,
            "{kind}: crash at {t}, expected {expected}"
        );
    }
}

#[test]
fn ground_touch_is_a_crash_with_its_time() {
    let config = ground_at(-1.0);
    let start = InitialState::default();
    for kind in PlantKind::ALL {
        let mut plant = build_plant(kind, &config, &start).unwrap();
        run(&mut plant, [0.0; 4], 1000);
        // Free fall from z = 0 until the arms' underside (1 cm below the centre) reaches
        // z = −1: t = √(2·0.99/g) = 0.4493 s; the crash is reported at the first step boundary at
        // or after the touch, so up to one 1 ms step late (1.5 ms with rounding margin).
        let t = plant.crashed_at().expect("fell through the ground");
        let expected = (2.0 * 0.99 / config.params.gravity).sqrt();
        assert!(
            (t - expected).abs() < 1.5e-3,
            "{kind}: crash at {t}, expected {expected}"
        );
    }
}
