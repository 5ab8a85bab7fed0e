//! Rotational accuracy of the rapier plant against an independent integration of Euler's
//! equations: torque-free asymmetric spin (energy, angular momentum, attitude) and a fast yaw
//! spin. The reference is written here, not taken from the crate: quaternion + body rates, RK4 at
//! a step 20× smaller than the plant's, which makes its own error negligible (RK4 error ∝ h⁴:
//! 20⁴ = 160 000× below an RK4 at the plant step).

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use quadrotor_plant::{InitialState, Plant, PlantConfig, PlantState, RapierPlant};

/// Torque-free rigid body: I·ω̇ = −ω × Iω, q̇ = ½ q ⊗ (0, ω). State (q, ω), RK4.
fn reference_spin(
    inertia: Vector3<f64>,
    w0: Vector3<f64>,
    q0: UnitQuaternion<f64>,
    t_end: f64,
    h: f64,
) -> (UnitQuaternion<f64>, Vector3<f64>) {
    let f = |q: &Quaternion<f64>, w: &Vector3<f64>| {
        let wdot = -(w.cross(&inertia.component_mul(w))).component_div(&inertia);
        let qdot = q * Quaternion::new(0.0, w.x, w.y, w.z) * 0.5;
        (qdot, wdot)
    };
    let mut q = *q0.quaternion();
    let mut w = w0;
    let n = (t_end / h).round() as usize;
    for _ in 0..n {
        let (q1, w1) = f(&q, &w);
        let (q2, w2) = f(&(q + q1 * (h / 2.0)), &(w + w1 * (h / 2.0)));
        let (q3, w3) = f(&(q + q2 * (h / 2.0)), &(w + w2 * (h / 2.0)));
        let (q4, w4) = f(&(q + q3 * h), &(w + w3 * h));
        q += (q1 + q2 * 2.0 + q3 * 2.0 + q4) * (h / 6.0);
        w += (w1 + w2 * 2.0 + w3 * 2.0 + w4) * (h / 6.0);
        q = q.normalize();
    }
    (UnitQuaternion::new_normalize(q), w)
}

/// The plant's attitude quaternion (w, x, y, z), body to world.
fn attitude(s: &PlantState) -> UnitQuaternion<f64> {
    let [w, x, y, z] = s.quaternion;
    UnitQuaternion::new_normalize(Quaternion::new(w, x, y, z))
}

/// Worst relative or angular errors (all 0 before the first step).
#[derive(Default)]
struct SpinError {
    energy_rel: f64,
    momentum_rel: f64,
    attitude_rad: f64,
    rates_rel: f64,
}

impl SpinError {
    /// Prints the errors of the run `what` describes.
    fn report(&self, what: &str) {
        println!(
            "{what}: max energy drift {:.2e}, max |dL|/|L| {:.2e}, final attitude error {:.2e} \
             rad, final rate error {:.2e}",
            self.energy_rel, self.momentum_rel, self.attitude_rad, self.rates_rel
        );
    }
}

/// Runs the rapier plant with the rotors off (no torque at all: zero rotor speed gives zero thrust,
/// drag and rotor momentum) from body rates `w0` for `t_end` at step `dt`.
fn rapier_spin(w0: [f64; 3], t_end: f64, dt: f64, substeps: usize) -> SpinError {
    let config = PlantConfig {
        substeps,
        ..PlantConfig::default()
    };
    let initial = InitialState {
        euler: [0.1, -0.2, 0.3],
        body_rates: w0,
        ..InitialState::default()
    };
    let mut plant = RapierPlant::new(&config, &initial).unwrap();
    plant.set_rotor_commands(&[0.0; 4]);
    let p = config.params;
    let inertia = Vector3::new(p.inertia_x, p.inertia_y, p.inertia_z);
    let s0 = plant.state();
    let q0 = attitude(&s0);
    let w0 = Vector3::from(s0.body_rates);
    let energy = |w: &Vector3<f64>| 0.5 * w.dot(&inertia.component_mul(w));
    let momentum = |q: &UnitQuaternion<f64>, w: &Vector3<f64>| q * inertia.component_mul(w);
    let (e0, l0) = (energy(&w0), momentum(&q0, &w0));
    let n = (t_end / dt).round() as usize;
    let mut worst = SpinError::default();
    for _ in 0..n {
        plant.step(dt);
        let s = plant.state();
        let q = attitude(&s);
        let w = Vector3::from(s.body_rates);
        worst.energy_rel = worst.energy_rel.max((energy(&w) - e0).abs() / e0);
        worst.momentum_rel = worst
            .momentum_rel
            .max((momentum(&q, &w) - l0).norm() / l0.norm());
    }
    let s = plant.state();
    let q = attitude(&s);
    let (q_ref, w_ref) =
        reference_spin(inertia, w0, q0, n as f64 * dt, dt / substeps as f64 / 20.0);
    worst.attitude_rad = q.angle_to(&q_ref);
    worst.rates_rel = (Vector3::from(s.body_rates) - w_ref).norm() / w_ref.norm();
    worst
}

#[test]
fn torque_free_asymmetric_spin() {
    let e1 = rapier_spin([3.0, 1.0, 5.0], 5.0, 1e-3, 1);
    let e4 = rapier_spin([3.0, 1.0, 5.0], 5.0, 1e-3, 4);
    for (n, e) in [(1, &e1), (4, &e4)] {
        e.report(&format!(
            "torque-free spin |w| = 5.9 rad/s, 5 s, dt 1 ms, substeps {n}"
        ));
    }
    // Body rates come from one RK4 step of Euler's equations per substep: local error
    // ~(|w|·h)^5 ≈ 7e-12 at h = 1 ms, so < 1e-7 after 5000 steps even if every error added up
    // (measured ~1e-12). Energy and body-frame rates depend on the rates alone.
    assert!(e1.energy_rel < 1e-7, "energy drift {}", e1.energy_rel);
    assert!(e1.rates_rel < 1e-7, "rate error {}", e1.rates_rel);
    // The attitude is rapier's pose update driven with half-step rates (leapfrog, second
    // order): error ~ h²·|ω|·|ω̇|·T/24 ≈ 1e-6·6·30·5/24 ≈ 4e-5 rad as an upper estimate
    // (measured 4e-6). Bound 5e-5 rad, and second-order convergence: 4 substeps ×16 better
    // (accepted 10..25).
    assert!(e1.attitude_rad < 5e-5, "attitude error {}", e1.attitude_rad);
    let ratio = e1.attitude_rad / e4.attitude_rad;
    assert!((10.0..25.0).contains(&ratio), "convergence ratio {ratio}");
    // World angular momentum is R·I·w: its error follows the attitude's.
    assert!(
        e1.momentum_rel < 2.0 * e1.attitude_rad + 1e-7,
        "{}",
        e1.momentum_rel
    );
}

#[test]
fn fast_yaw_spin() {
    let e1 = rapier_spin([0.05, 0.0, 50.0], 2.0, 1e-3, 1);
    let e4 = rapier_spin([0.05, 0.0, 50.0], 2.0, 1e-3, 4);
    for (n, e) in [(1, &e1), (4, &e4)] {
        e.report(&format!("yaw spin 50 rad/s, 2 s, dt 1 ms, substeps {n}"));
    }
    // Rates: as above, RK4 (measured ~1e-9).
    assert!(
        e1.energy_rel < 1e-7 && e1.rates_rel < 1e-7,
        "{} {}",
        e1.energy_rel,
        e1.rates_rel
    );
    // Uncorrected, rapier's linearised quaternion update would turn the body by 2·atan(|w|·h/2)
    // per step instead of |w|·h: (|w|·h)²/12 = 2.1e-4 relative, 2.1e-2 rad over these 2 s. The
    // plant pre-scales the stored rate for it; what is left is the wobble's second-order error.
    // Bound: 1/100 of the uncorrected error (measured ~1/100 000), second-order convergence.
    let uncorrected = 100.0 * (50.0f64 * 1e-3).powi(2) / 12.0;
    assert!(
        e1.attitude_rad < uncorrected / 100.0,
        "{} vs {uncorrected}",
        e1.attitude_rad
    );
    let ratio = e1.attitude_rad / e4.attitude_rad;
    assert!((10.0..25.0).contains(&ratio), "convergence ratio {ratio}");
}

/// rapier's own integration (its explicit, momentum-norm-preserving gyroscopic step), no
/// correction: the baseline the plant's RK4 correction replaces.
fn native_rapier_spin(w0: [f64; 3], t_end: f64, dt: f64, substeps: usize) -> SpinError {
    use rapier3d_f64::prelude::{MassProperties, PhysicsWorld, RigidBodyBuilder, Rotation, Vector};
    let p = PlantConfig::default().params;
    let inertia = Vector3::new(p.inertia_x, p.inertia_y, p.inertia_z);
    let q0 = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
    let w0 = Vector3::from(w0);
    let ww = q0 * w0;
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO;
    world.integration_parameters.dt = dt;
    world.integration_parameters.num_solver_iterations = substeps;
    let qg = Rotation::from_xyzw(q0.i, q0.j, q0.k, q0.w);
    let h = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .rotation(qg.to_scaled_axis())
            .angvel(Vector::new(ww.x, ww.y, ww.z))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                p.mass,
                Vector::new(p.inertia_x, p.inertia_y, p.inertia_z),
            ))
            .can_sleep(false)
            .allow_fast_rotation(true),
    );
    let energy = |w: &Vector3<f64>| 0.5 * w.dot(&inertia.component_mul(w));
    let (e0, l0) = (energy(&w0), q0 * inertia.component_mul(&w0));
    let n = (t_end / dt).round() as usize;
    let mut worst = SpinError::default();
    let read = |world: &PhysicsWorld| {
        let rb = &world.bodies[h];
        let r = rb.rotation();
        let q = UnitQuaternion::new_normalize(Quaternion::new(r.w, r.x, r.y, r.z));
        let av = rb.angvel();
        let w = q.inverse() * Vector3::new(av.x, av.y, av.z);
        (q, w)
    };
    for _ in 0..n {
        world.step();
        let (q, w) = read(&world);
        worst.energy_rel = worst.energy_rel.max((energy(&w) - e0).abs() / e0);
        worst.momentum_rel = worst
            .momentum_rel
            .max((q * inertia.component_mul(&w) - l0).norm() / l0.norm());
    }
    let (q, w) = read(&world);
    let (q_ref, w_ref) =
        reference_spin(inertia, w0, q0, n as f64 * dt, dt / substeps as f64 / 20.0);
    worst.attitude_rad = q.angle_to(&q_ref);
    worst.rates_rel = (w - w_ref).norm() / w_ref.norm();
    worst
}

#[test]
fn correction_beats_rapiers_own_gyroscopic_step() {
    let native = native_rapier_spin([3.0, 1.0, 5.0], 5.0, 1e-3, 1);
    let ours = rapier_spin([3.0, 1.0, 5.0], 5.0, 1e-3, 1);
    native.report("rapier's own gyroscopic step, same spin, substeps 1");
    // The reason for the correction: rapier's explicit step is first order in the rates. Any
    // factor above 10 is a real difference, not noise (measured ~1e11 on energy, ~1e4 on attitude).
    assert!(native.energy_rel > 1e3 * ours.energy_rel);
    assert!(native.attitude_rad > 10.0 * ours.attitude_rad);
}
