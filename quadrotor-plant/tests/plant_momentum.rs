//! Total angular momentum of airframe plus rotors, R·(I·ω + J_R·Σ c_i·ω_i·e_z) in the world
//! frame, is conserved when nothing outside the vehicle exerts a torque: tumbling airframe,
//! rotors spinning and accelerating in both directions (first-order motors with different up and
//! down time constants and a slew limit), both plants. The rotors exchange momentum with the
//! airframe only through the spin-up reaction torque −J_R·Σ c_i·ω̇_i and the gyroscopic term
//! −ω × (h·e_z); dropping either breaks the balance by the rotor momentum exchanged (printed).

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use quadrotor_model::RotorGeometry;
use quadrotor_plant::{build_plant, InitialState, MotorModel, PlantConfig, PlantKind};

/// World-frame angular momentum about the centre of mass and the rotors' share J_R·Σ c_i·ω_i.
fn world_momentum(
    config: &PlantConfig,
    q: [f64; 4],
    w: [f64; 3],
    speeds: [f64; 4],
) -> (Vector3<f64>, f64) {
    let p = &config.params;
    let geometry = RotorGeometry::from_params(p);
    let h = p.rotor_inertia
        * geometry
            .rotors
            .iter()
            .zip(speeds)
            .map(|(r, s)| r.spin.sign() * s)
            .sum::<f64>();
    let body = Vector3::new(
        p.inertia_x * w[0],
        p.inertia_y * w[1],
        p.inertia_z * w[2] + h,
    );
    let rotation = UnitQuaternion::new_normalize(Quaternion::new(q[0], q[1], q[2], q[3]));
    (rotation * body, h)
}

/// Largest |L(t) − L(0)| over 2 s and the largest |rotor momentum| seen, kg·m²/s.
fn drift(kind: PlantKind, substeps: usize) -> (f64, f64) {
    let mut config = PlantConfig::default();
    // No external torque: thrust and drag negligible (the coefficients must be positive; 1e-20
    // gives torques below 1e-14 N·m), gravity acts at the centre of mass, no yaw damping, no
    // ground. A rotor inertia 50× Table 1 makes the exchange large (see the printed figure).
    config.params.thrust_coefficient = 1e-20;
    config.params.drag_coefficient = 1e-20;
    config.params.rotor_inertia = 1e-3;
    config.motor = MotorModel::FirstOrder {
        time_constant: 0.02,
        time_constant_down: Some(0.04),
        slew_limit: Some(2e4),
    };
    config.substeps = substeps;
    let initial = InitialState {
        position: [0.0, 0.0, 10.0],
        body_rates: [0.3, -0.2, 0.5],
        ..InitialState::default()
    };
    let mut plant = build_plant(kind, &config, &initial).unwrap();
    let s0 = plant.state();
    let (l0, _) = world_momentum(&config, s0.quaternion, s0.body_rates, s0.rotor_speeds);
    let (mut worst, mut rotor_max) = (0.0f64, 0.0f64);
    for step in 0..2000 {
        // A new pattern every 50 ms: single-rotor and yaw-mode changes of 400 rad/s, partly
        // slew-limited (2e4 rad/s² ramps 400 rad/s in 20 ms), up and down.
        let phase = step / 50;
        let cmd: [f64; 4] =
            std::array::from_fn(|i| 300.0 + 400.0 * ((phase + i * (phase % 3)) % 2) as f64);
        plant.set_rotor_commands(&cmd);
        plant.step(1e-3);
        let s = plant.state();
        let (l, h) = world_momentum(&config, s.quaternion, s.body_rates, s.rotor_speeds);
        worst = worst.max((l - l0).norm());
        rotor_max = rotor_max.max(h.abs());
    }
    println!(
        "{kind}, {substeps} substep(s): |L(0)| = {:.3e}, max |rotor momentum| = {rotor_max:.3e}, \
         max |L(t) − L(0)| = {worst:.3e} kg·m²/s",
        l0.norm()
    );
    (worst, rotor_max)
}

#[test]
fn angular_momentum_is_conserved_with_accelerating_rotors() {
    for kind in PlantKind::ALL {
        let (coarse, rotor_max) = drift(kind, 1);
        let (fine, _) = drift(kind, 4);
        // Measured 4.7e-6 (rapier) and 4.4e-6 (RK4) at 1 ms against a rotor momentum of 0.69
        // kg·m²/s moving in and out of the airframe: 1e-5 is twice that, and a missing or
        // wrongly signed spin-up or gyroscopic term leaves an error of the order of the rotor
        // momentum, 1e5 times larger.
        assert!(coarse < 1e-5, "{kind}: drift {coarse:.3e}");
        assert!(
            rotor_max > 0.1,
            "{kind}: the rotors exchanged too little momentum"
        );
        // The remaining drift is the integrators' (rotor speed held at its substep mean in the
        // gyroscopic term): second order, 16× smaller at 4 substeps (measured 16.0 and 15.8);
        // at least 10× separates it from a first-order error (4×).
        assert!(coarse / fine > 10.0, "{kind}: {coarse:.3e} → {fine:.3e}");
    }
}
