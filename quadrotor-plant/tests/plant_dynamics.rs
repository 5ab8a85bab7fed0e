//! Hover, sign conventions and rapier-vs-RK4 agreement of the two plants, open loop.

use quadrotor_plant::{build_plant, InitialState, PlantConfig, PlantKind};

fn hover_speed(config: &PlantConfig) -> f64 {
    config.params.hover_speed_squared().sqrt()
}

#[test]
fn hover_holds_for_ten_seconds() {
    let config = PlantConfig::default();
    let w = hover_speed(&config);
    for kind in PlantKind::ALL {
        let mut plant = build_plant(kind, &config, &InitialState::default()).unwrap();
        let mut worst = [0.0f64; 2];
        for _ in 0..10_000 {
            plant.set_rotor_commands(&[w; 4]);
            plant.step(1e-3);
            let s = plant.state();
            let drift = s.position.iter().map(|x| x * x).sum::<f64>().sqrt();
            let tilt = s.euler.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            worst = [worst[0].max(drift), worst[1].max(tilt)];
        }
        println!(
            "{kind}: hover 10 s, max |position| {:.2e} m, max |angle| {:.2e} rad",
            worst[0], worst[1]
        );
        // Thrust equals weight to rounding (ω² = mg/4K_f then K_f·ω²: relative error ~1e-16, an
        // acceleration ~1e-15 m/s², 5e-14 m after 10 s) and the four moments cancel exactly by
        // symmetry: 1e-9 m and 1e-9 rad leave six orders of margin and still catch any real
        // force imbalance (1e-6 of the weight gives 5e-4 m).
        assert!(worst[0] < 1e-9, "{kind}: drift {}", worst[0]);
        assert!(worst[1] < 1e-9, "{kind}: tilt {}", worst[1]);
        assert!((plant.state().time - 10.0).abs() < 1e-9);
    }
}

/// Rotor speeds with the squared speeds moved by ±δ·ω_h² on (raise, lower): total thrust kept.
fn differential(w_h: f64, raise: &[usize], lower: &[usize], delta: f64) -> [f64; 4] {
    let mut sq = [w_h * w_h; 4];
    for &i in raise {
        sq[i - 1] *= 1.0 + delta;
    }
    for &i in lower {
        sq[i - 1] *= 1.0 - delta;
    }
    sq.map(f64::sqrt)
}

#[test]
fn signs_of_roll_pitch_yaw_torques() {
    let config = PlantConfig::default();
    let p = config.params;
    let w_h = hover_speed(&config);
    let delta = 0.01;
    let (l, kf, km) = (p.arm_length, p.thrust_coefficient, p.drag_coefficient);
    let dsq = delta * w_h * w_h;
    // (rotors raised, rotors lowered, Euler angle index, expected torque from eq. (6), inertia)
    let cases = [
        ("roll", [4], [2], 0, l * kf * 2.0 * dsq, p.inertia_x),
        ("pitch", [1], [3], 1, l * kf * 2.0 * dsq, p.inertia_y),
    ];
    let t_end = 0.2;
    for kind in PlantKind::ALL {
        for (name, raise, lower, axis, torque, inertia) in cases {
            let mut plant = build_plant(kind, &config, &InitialState::default()).unwrap();
            plant.set_rotor_commands(&differential(w_h, &raise, &lower, delta));
            for _ in 0..200 {
                plant.step(1e-3);
            }
            let angle = plant.state().euler[axis];
            let expected = 0.5 * torque / inertia * t_end * t_end;
            println!("{kind}: {name} torque {torque:.3e} N·m → angle {angle:.5} rad after 0.2 s (½τt²/I = {expected:.5})");
            // Positive torque, positive angle; and the size of ½·τ/I·t² within 2 %: the angle
            // stays below 0.1 rad, so the Euler-rate/body-rate difference and the small rotor
            // gyroscopic coupling change it by far less than that.
            assert!(angle > 0.0, "{kind}: {name} angle {angle}");
            assert!(
                (angle / expected - 1.0).abs() < 0.02,
                "{kind}: {name} {angle} vs {expected}"
            );
        }
        // Yaw: rotors 2 and 4 (clockwise, reaction +z) faster, 1 and 3 slower.
        let mut plant = build_plant(kind, &config, &InitialState::default()).unwrap();
        plant.set_rotor_commands(&differential(w_h, &[2, 4], &[1, 3], delta));
        for _ in 0..200 {
            plant.step(1e-3);
        }
        let psi = plant.state().euler[2];
        let expected = 0.5 * (4.0 * km * dsq) / p.inertia_z * t_end * t_end;
        println!("{kind}: yaw from rotors 2 and 4 → ψ {psi:.5} rad (expected {expected:.5})");
        // Same argument, pure yaw (no tilt at all): 0.1 %.
        assert!(
            psi > 0.0 && (psi / expected - 1.0).abs() < 1e-3,
            "{kind}: ψ {psi} vs {expected}"
        );
    }
}

/// An open-loop rotor-speed profile exercising every axis: hover plus a different sinusoid in the
/// squared speed of each rotor, sampled at the 1 kHz communication step.
fn profile(w_h: f64, t: f64) -> [f64; 4] {
    let sq = w_h * w_h;
    let tau = std::f64::consts::TAU;
    [
        (sq * (1.0 + 0.010 * (tau * 1.0 * t).sin() + 0.002 * (0.7 * t).sin())).sqrt(),
        (sq * (1.0 + 0.008 * (tau * 0.8 * t + 0.5).sin() + 0.002 * (0.7 * t).sin())).sqrt(),
        (sq * (1.0 - 0.010 * (tau * 1.0 * t).sin()
            + 0.002 * (0.7 * t).sin()
            + 0.004 * (tau * 0.5 * t).sin()))
        .sqrt(),
        (sq * (1.0 - 0.008 * (tau * 0.8 * t + 0.5).sin() + 0.002 * (0.7 * t).sin())).sqrt(),
    ]
}

struct Gap {
    angle: f64,
    z: f64,
    xy: f64,
    max_angle: f64,
}

fn compare(config: &PlantConfig, seconds: f64) -> Gap {
    let initial = InitialState::default();
    let mut rapier = build_plant(PlantKind::Rapier, config, &initial).unwrap();
    let mut ode = build_plant(PlantKind::Ode, config, &initial).unwrap();
    let w_h = hover_speed(config);
    let dt = 1e-3;
    let mut gap = Gap {
        angle: 0.0,
        z: 0.0,
        xy: 0.0,
        max_angle: 0.0,
    };
    for k in 0..(seconds / dt).round() as usize {
        let cmd = profile(w_h, k as f64 * dt);
        rapier.set_rotor_commands(&cmd);
        ode.set_rotor_commands(&cmd);
        rapier.step(dt);
        ode.step(dt);
        let (a, b) = (rapier.state(), ode.state());
        for i in 0..3 {
            gap.angle = gap.angle.max((a.euler[i] - b.euler[i]).abs());
            gap.max_angle = gap.max_angle.max(b.euler[i].abs());
        }
        gap.z = gap.z.max((a.position[2] - b.position[2]).abs());
        gap.xy = gap
            .xy
            .max((a.position[0] - b.position[0]).hypot(a.position[1] - b.position[1]));
    }
    gap
}

#[test]
fn rapier_matches_rk4_plant_open_loop() {
    let first_order = PlantConfig {
        motor: quadrotor_plant::MotorModel::first_order(0.02),
        yaw_damping: 1e-3,
        ..PlantConfig::default()
    };
    for (name, config) in [
        ("ideal motors", PlantConfig::default()),
        ("first-order motors, yaw damping", first_order),
    ] {
        let g1 = compare(&config, 5.0);
        let g4 = compare(
            &PlantConfig {
                substeps: 4,
                ..config.clone()
            },
            5.0,
        );
        for (n, g) in [(1, &g1), (4, &g4)] {
            println!(
                "{name}, 5 s open loop, dt 1 ms, substeps {n}: max |Δangle| {:.2e} rad, max |Δz| {:.2e} m, \
                 max |Δxy| {:.2e} m (angles reach {:.2} rad)",
                g.angle, g.z, g.xy, g.max_angle
            );
        }
        // The profile really moves the vehicle (otherwise agreement would prove nothing).
        assert!(g1.max_angle > 0.1, "{}", g1.max_angle);
        // Both integrators are consistent, rapier's (leapfrog with the RK4 rate correction)
        // second order, so the gap is ~h² × the motion's higher derivatives: ~1e-7 here at
        // 1 ms. The brief aims at 1e-3 rad and 1e-3 m; the bounds are 1e-5 (rad, m), tight
        // enough to catch any first-order slip (which gives ~1e-3, the uncorrected figure).
        assert!(g1.angle < 1e-5, "{name}: Δangle {}", g1.angle);
        assert!(g1.z < 1e-5, "{name}: Δz {}", g1.z);
        // Second order: 4 substeps close the gap about 16× (accepted 10..25).
        let r = g1.angle / g4.angle;
        assert!(
            (10.0..25.0).contains(&r),
            "{name}: angle convergence ratio {r}"
        );
    }
}

/// Throughput of the plants alone, open loop at 1 kHz (the closed-loop targets are 200× real
/// time for rapier and 2000× for RK4, controller included). Timing only, so not run by default:
/// `cargo test --release -p rapier-plant --test plant_dynamics throughput -- --ignored --nocapture`.
#[test]
#[ignore]
fn throughput() {
    let config = PlantConfig::default();
    let w_h = hover_speed(&config);
    for kind in PlantKind::ALL {
        let mut plant = build_plant(kind, &config, &InitialState::default()).unwrap();
        let steps = 100_000;
        let start = std::time::Instant::now();
        for k in 0..steps {
            plant.set_rotor_commands(&profile(w_h, k as f64 * 1e-3));
            plant.step(1e-3);
        }
        let secs = start.elapsed().as_secs_f64();
        println!(
            "{kind}: {:.2} µs per 1 ms step, {:.0}× real time",
            secs / steps as f64 * 1e6,
            steps as f64 * 1e-3 / secs
        );
        assert!(plant.state().position.iter().all(|x| x.is_finite()));
    }
}
