//! The second plant, independent of rapier: Newton–Euler equations of a rigid body with full
//! rotation kinematics (unit quaternion, no small-angle model), integrated by fixed-step
//! classical RK4 in plain Rust.
//!
//! State: position p and velocity v (world, z up), attitude quaternion q (body → world), body
//! rates ω. Equations, with the rotor speeds held over each substep:
//! ṗ = v;  m·v̇ = R(q)·(0, 0, ΣT_i) + F_dist − m·g·e_z;  q̇ = ½·q ⊗ (0, ω);
//! I·ω̇ = τ_rotors + τ_dist − ω × Iω − ω × (h·e_z) − c·r·e_z, where τ_rotors includes the
//! spin-up reaction −J_R·Σ c_i·ω̇_i·e_z of motors with a rate (the mean over the substep).

use ftsta_control::VehicleParams;
use nalgebra::{Quaternion, Vector3};

use crate::config::{Disturbance, InitialState, PlantConfig, PlantError};
use crate::plant::{Plant, PlantState};
use crate::rotors::RotorBank;
use crate::vehicle::{
    airframe_lowest_z, euler_from_quaternion, hover_speeds, quaternion_from_euler,
    RotationalDynamics,
};

/// The integrated state.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
struct RigidState {
    p: Vector3<f64>,
    v: Vector3<f64>,
    /// Not kept unit inside an RK4 step; normalised after each.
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
/// R(q) the quadratic (homogeneous) rotation matrix of q.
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
    force_body: Vector3<f64>,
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
        let accel = (rotate_homogeneous(&s.q, &u.force_body) + u.force_world) / self.params.mass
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
            force_body: Vector3::from(wrench.force_body()),
            force_world: Vector3::from(df),
            tau_body: Vector3::from(wrench.torque_body(self.rotors.geometry())) + Vector3::from(dt),
            rotor_momentum: wrench.rotor_momentum,
        };
        let s = self.state;
        let k1 = self.derivative(&s, &held);
        let k2 = self.derivative(&s.add_scaled(&k1, 0.5 * h), &held);
        let k3 = self.derivative(&s.add_scaled(&k2, 0.5 * h), &held);
        let k4 = self.derivative(&s.add_scaled(&k3, h), &held);
        let mut next = s
            .add_scaled(&k1, h / 6.0)
            .add_scaled(&k2, h / 3.0)
            .add_scaled(&k3, h / 3.0)
            .add_scaled(&k4, h / 6.0);
        next.q = next.q.normalize();
        self.state = next;
        self.time += h;
        if let (Some(g), None) = (self.ground, self.crashed_at) {
            let q = [next.q.w, next.q.i, next.q.j, next.q.k];
            if airframe_lowest_z(next.p.z, q, self.params.arm_length) <= g {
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
}
