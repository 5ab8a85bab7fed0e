//! The second plant, independent of rapier: Newton–Euler equations of a rigid body with full
//! rotation kinematics (unit quaternion, no small-angle model), integrated by fixed-step
//! classical RK4 in plain Rust.
//!
//! State: position p and velocity v (world, z up), attitude quaternion q (body → world), body
//! rates ω. Equations, with the rotor speeds held over each substep:
//! ṗ = v;  m·v̇ = R(q)·(0, 0, ΣT_i) + F_dist − m·g·e_z;  q̇ = ½·q ⊗ (0, ω);
//! I·ω̇ = τ_rotors + τ_dist − ω × Iω − ω × (h·e_z) − c·r·e_z, where τ_rotors includes the
//! spin-up reaction −J_R·Σ c_i·ω̇_i·e_z of motors with a rate (the mean over the substep).

use nalgebra::{Quaternion, Vector3};
use quadrotor_model::VehicleParams;

use crate::config::{Disturbance, InitialState, PlantConfig, PlantError};
use crate::plant::{Plant, PlantState};
use crate::rotors::RotorBank;
use crate::vehicle::{
    airframe_lowest_z, euler_from_quaternion, hover_speeds, quaternion_from_euler,
    RotationalDynamics, ARM_HALF_THICKNESS,
};

/// The integrated state.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
struct RigidState {
    p: Vector3<f64>,
    v: Vector3<f64>,
    /// Not kept unit inside a communication step (RK4 stages and substeps); normalised once
    /// at its end.
    q: Quaternion<f64>,
    w: Vector3<f64>,
}

impl RigidState {
    fn add_scaled(&self, d: &RigidState, s: f64) -> RigidState {
        RigidState {
            p: self.p + d.p * s,
            v: self.v + d.v * s,
            q: self.q + d.q * s,
            w: self.w + d.w * s,
        }
    }
}

/// The rotation of `v` by the unit quaternion q/|q|, for any non-zero `q`: R(q)·v/|q|² with
/// R(q) the quadratic (homogeneous) rotation matrix of q. (The plant uses its special case
/// [`rotate_thrust_homogeneous`]; this general form is what the tests hold it to.)
#[cfg(test)]
fn rotate_homogeneous(q: &Quaternion<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let (ww, xx, yy, zz) = (w * w, x * x, y * y, z * z);
    let inv = 1.0 / (ww + xx + yy + zz);
    let (xy, xz, yz, wx, wy, wz) = (x * y, x * z, y * z, w * x, w * y, w * z);
    Vector3::new(
        (ww + xx - yy - zz) * v.x + 2.0 * (xy - wz) * v.y + 2.0 * (xz + wy) * v.z,
        2.0 * (xy + wz) * v.x + (ww - xx + yy - zz) * v.y + 2.0 * (yz - wx) * v.z,
        2.0 * (xz - wy) * v.x + 2.0 * (yz + wx) * v.y + (ww - xx - yy + zz) * v.z,
    ) * inv
}

/// [`rotate_homogeneous`] of (0, 0, `f`), the rotor force: the third column of R(q)/|q|²
/// times `f`. The same roundings as the general form, whose other two columns are multiplied
/// by zero and add exact zeros, so the same bits, in a third of the work.
fn rotate_thrust_homogeneous(q: &Quaternion<f64>, f: f64) -> Vector3<f64> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let (ww, xx, yy, zz) = (w * w, x * x, y * y, z * z);
    let inv = 1.0 / (ww + xx + yy + zz);
    Vector3::new(
        2.0 * (x * z + w * y) * f,
        2.0 * (y * z - w * x) * f,
        (ww - xx - yy + zz) * f,
    ) * inv
}

/// [`airframe_lowest_z`] for any non-zero quaternion `q` (rotation q/|q|): only the third row
/// of the rotation is needed, R_3j/|q|², without the square root of a normalisation.
fn lowest_z_homogeneous(z: f64, q: &Quaternion<f64>, arm_length: f64) -> f64 {
    let (w, x, y, k) = (q.w, q.i, q.j, q.k);
    let (ww, xx, yy, kk) = (w * w, x * x, y * y, k * k);
    let inv = 1.0 / (ww + xx + yy + kk);
    let r3 = [
        (2.0 * (x * k - w * y) * inv).abs(),
        (2.0 * (y * k + w * x) * inv).abs(),
        ((ww - xx - yy + kk) * inv).abs(),
    ];
    let t = ARM_HALF_THICKNESS;
    let reach = |e: [f64; 3]| r3[0] * e[0] + r3[1] * e[1] + r3[2] * e[2];
    z - reach([arm_length, t, t]).max(reach([t, arm_length, t]))
}

/// Newton–Euler RK4 quadrotor plant.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct OdePlant {
    params: VehicleParams,
    rotors: RotorBank,
    dynamics: RotationalDynamics,
    disturbance: Option<Disturbance>,
    substeps: usize,
    state: RigidState,
    time: f64,
    /// Ground height when the ground is enabled, m.
    ground: Option<f64>,
    crashed_at: Option<f64>,
}

/// Inputs held over one substep.
struct Held {
    /// Total rotor thrust along body +z, N.
    thrust: f64,
    force_world: Vector3<f64>,
    tau_body: Vector3<f64>,
    rotor_momentum: f64,
}

impl OdePlant {
    /// A plant with validated `config`, starting from `initial` in hover.
    pub fn new(config: &PlantConfig, initial: &InitialState) -> Result<Self, PlantError> {
        config.validate()?;
        initial.validate()?;
        let p = &config.params;
        let q0 = quaternion_from_euler(initial.euler);
        let ground = config.ground.then_some(config.ground_height);
        if let Some(g) = ground {
            let lowest = airframe_lowest_z(initial.position[2], q0, p.arm_length);
            if lowest <= g {
                return Err(PlantError::Invalid {
                    field: "initial_state.position[2]".to_string(),
                    value: initial.position[2].to_string(),
                    allowed: format!(
                        "an airframe clear of the ground (lowest point {lowest} m must be above \
                         ground_height = {g} m) when ground = true"
                    ),
                });
            }
        }
        let [w, x, y, z] = q0;
        Ok(OdePlant {
            ground,
            crashed_at: None,
            params: *p,
            rotors: RotorBank::new(config, hover_speeds(config)),
            dynamics: RotationalDynamics {
                inertia: Vector3::new(p.inertia_x, p.inertia_y, p.inertia_z),
                yaw_damping: config.yaw_damping,
            },
            disturbance: config.disturbance,
            substeps: config.substeps,
            state: RigidState {
                p: Vector3::from(initial.position),
                v: Vector3::from(initial.velocity),
                q: Quaternion::new(w, x, y, z),
                w: Vector3::from(initial.body_rates),
            },
            time: 0.0,
        })
    }

    fn derivative(&self, s: &RigidState, u: &Held) -> RigidState {
        // R(q)·v for a quaternion that is not unit inside the step: the homogeneous form
        // R(q)/|q|² is the rotation of q/|q| without a square root (the state is normalised
        // once per step, after it).
        let accel = (rotate_thrust_homogeneous(&s.q, u.thrust) + u.force_world) / self.params.mass
            - Vector3::new(0.0, 0.0, self.params.gravity);
        let omega_quat = Quaternion::new(0.0, s.w.x, s.w.y, s.w.z);
        RigidState {
            p: s.v,
            v: accel,
            q: s.q * omega_quat * 0.5,
            w: self
                .dynamics
                .angular_acceleration(&s.w, &u.tau_body, u.rotor_momentum),
        }
    }

    fn substep(&mut self, h: f64) {
        let t = self.time;
        let wrench = self.rotors.advance(t, h);
        let (df, dt) = match &self.disturbance {
            Some(d) => d.at(t),
            None => ([0.0; 3], [0.0; 3]),
        };
        let held = Held {
            thrust: wrench.force_body()[2],
            force_world: Vector3::from(df),
            tau_body: Vector3::from(wrench.torque_body(self.rotors.geometry())) + Vector3::from(dt),
            rotor_momentum: wrench.rotor_momentum,
        };
        let s = self.state;
        let k1 = self.derivative(&s, &held);
        let k2 = self.derivative(&s.add_scaled(&k1, 0.5 * h), &held);
        let k3 = self.derivative(&s.add_scaled(&k2, 0.5 * h), &held);
        let k4 = self.derivative(&s.add_scaled(&k3, h), &held);
        let next = s
            .add_scaled(&k1, h / 6.0)
            .add_scaled(&k2, h / 3.0)
            .add_scaled(&k3, h / 3.0)
            .add_scaled(&k4, h / 6.0);
        self.state = next;
        self.time += h;
        if let (Some(g), None) = (self.ground, self.crashed_at) {
            if lowest_z_homogeneous(next.p.z, &next.q, self.params.arm_length) <= g {
                self.crashed_at = Some(self.time);
            }
        }
    }
}

impl Plant for OdePlant {
    fn set_rotor_commands(&mut self, omega_cmd: &[f64; 4]) {
        self.rotors.set_commands(omega_cmd);
    }

    fn step(&mut self, dt: f64) {
        if !(dt.is_finite() && dt > 0.0) {
            return;
        }
        let h = dt / self.substeps as f64;
        for _ in 0..self.substeps {
            self.substep(h);
        }
        // Once per step: inside it the dynamics use the homogeneous rotation, exact for any
        // |q| (RK4 drifts |q| by O(h⁵) per substep).
        self.state.q = self.state.q.normalize();
    }

    fn state(&self) -> PlantState {
        let q = self.state.q;
        // One hemisphere (w ≥ 0), the same as any other unit quaternion of the rotation.
        let s = if q.w < 0.0 { -1.0 } else { 1.0 };
        let quaternion = [s * q.w, s * q.i, s * q.j, s * q.k];
        PlantState {
            time: self.time,
            position: self.state.p.into(),
            velocity: self.state.v.into(),
            quaternion,
            euler: euler_from_quaternion(quaternion),
            body_rates: self.state.w.into(),
            rotor_speeds: self.rotors.speeds(),
            rotor_effectiveness: self.rotors.effectiveness(),
        }
    }

    fn crashed_at(&self) -> Option<f64> {
        self.crashed_at
    }
}

#[cfg(test)]
mod rotation_tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    #[test]
    fn homogeneous_rotation_matches_the_normalised_quaternion() {
        // nalgebra's unit-quaternion rotation is the independent reference; scaled quaternions
        // (|q| from 0.5 to 2, far beyond the O(h²ω²) drift inside an RK4 step) must rotate
        // alike. 1e-14 relative is a few ulp of the products involved.
        let v = Vector3::new(0.3, -1.2, 4.5);
        for (k, scale) in [0.5, 0.999_999, 1.0, 1.000_003, 2.0].iter().enumerate() {
            let q = Quaternion::new(0.8, 0.1 * k as f64, -0.3, 0.2) * *scale;
            let reference = UnitQuaternion::new_normalize(q) * v;
            let ours = rotate_homogeneous(&q, &v);
            assert!(
                (ours - reference).norm() <= 1e-14 * v.norm(),
                "{scale}: {ours} vs {reference}"
            );
        }
    }

    #[test]
    fn thrust_rotation_is_the_general_rotation_bit_for_bit() {
        // The special case must give the same bits as the general form with (0, 0, f), so the
        // RK4 plant's trajectories did not change with it; and match nalgebra within 1e-14
        // relative (a few ulp).
        for (k, scale) in [0.5, 0.999_999, 1.0, 1.000_003, 2.0].iter().enumerate() {
            let q = Quaternion::new(0.8, 0.1 * k as f64, -0.3, 0.2 - 0.05 * k as f64) * *scale;
            for f in [0.0, 1e-3, 9.81, 37.5] {
                let general = rotate_homogeneous(&q, &Vector3::new(0.0, 0.0, f));
                let special = rotate_thrust_homogeneous(&q, f);
                for i in 0..3 {
                    assert_eq!(
                        general[i].to_bits() | (1 << 63),
                        special[i].to_bits() | (1 << 63),
                        "{scale}, {f}, component {i}: {general} vs {special}"
                    );
                }
                let reference = UnitQuaternion::new_normalize(q) * Vector3::new(0.0, 0.0, f);
                assert!((special - reference).norm() <= 1e-14 * f.max(1.0));
            }
        }
    }

    #[test]
    fn homogeneous_lowest_point_matches_the_normalised_one() {
        // `airframe_lowest_z` of q/|q| (nalgebra's normalisation and rotation matrix) is the
        // reference; 1e-14 m is a few ulp of the arm-length products.
        let arm = 0.25;
        for (k, scale) in [0.5, 0.999_999, 1.0, 1.000_003, 2.0].iter().enumerate() {
            let q = Quaternion::new(0.7, -0.2 * k as f64, 0.4, 0.1) * *scale;
            let u = q.normalize();
            let reference = airframe_lowest_z(1.5, [u.w, u.i, u.j, u.k], arm);
            let ours = lowest_z_homogeneous(1.5, &q, arm);
            assert!(
                (ours - reference).abs() <= 1e-14,
                "{scale}: {ours} vs {reference}"
            );
        }
    }
}
