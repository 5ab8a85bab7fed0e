//! The quadrotor as forces on a rapier rigid body, usable inside anyone's rapier world, plus the
//! rotation helpers (ZYX Euler angles of eq. (1)) and the body-frame rotational dynamics shared by
//! the plants.
//!
//! A rapier user adds the vehicle to their own [`RigidBodySet`] with [`QuadrotorBody::insert`]
//! and, before each of their own pipeline steps of length `dt`, calls
//! [`QuadrotorBody::apply_rotor_forces`]. Gravity is the world's: set it to `(0, 0, −g)` (world z
//! up). The standalone [`crate::RapierPlant`] is one such user.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
pub use quadrotor_model::attitude::{euler_from_quaternion, quaternion_from_euler};
use quadrotor_model::RotorGeometry;
use rapier3d_f64::prelude::{
    ColliderBuilder, ColliderHandle, ColliderSet, MassProperties, RigidBodyBuilder,
    RigidBodyHandle, RigidBodySet, Rotation, Vector,
};

use crate::config::{Disturbance, InitialState, PlantConfig, PlantError};
use crate::plant::PlantState;
use crate::rotors::{RotorBank, RotorWrench};

/// The ω-dependent part of the airframe's rotational dynamics, body frame: principal inertia,
/// rotor gyroscopic coupling and yaw damping.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RotationalDynamics {
    /// Principal inertia (I_x, I_y, I_z), kg·m².
    pub inertia: Vector3<f64>,
    /// Yaw damping c, N·m·s/rad.
    pub yaw_damping: f64,
}

impl RotationalDynamics {
    /// Body angular acceleration ω̇ = I⁻¹(τ − ω × Iω − ω × (h·e_z) − c·r·e_z) for body rates
    /// `omega`, rotor-independent body torque `tau` (N·m) and net rotor momentum `h` (kg·m²/s).
    #[inline]
    pub fn angular_acceleration(
        &self,
        omega: &Vector3<f64>,
        tau: &Vector3<f64>,
        h: f64,
    ) -> Vector3<f64> {
        let i = &self.inertia;
        let iw = i.component_mul(omega);
        // ω × (0, 0, h) = (h·q, −h·p, 0)
        let rotor_gyro = Vector3::new(h * omega.y, -h * omega.x, 0.0);
        let damping = Vector3::new(0.0, 0.0, self.yaw_damping * omega.z);
        (tau - omega.cross(&iw) - rotor_gyro - damping).component_div(i)
    }

    /// Body rates after `dt` under body torque `tau` and rotor momentum `h` held constant, by one
    /// classical RK4 step of [`Self::angular_acceleration`].
    #[inline]
    pub fn rk4_rates(
        &self,
        omega: &Vector3<f64>,
        tau: &Vector3<f64>,
        h: f64,
        dt: f64,
    ) -> Vector3<f64> {
        let k1 = self.angular_acceleration(omega, tau, h);
        let k2 = self.angular_acceleration(&(omega + k1 * (0.5 * dt)), tau, h);
        let k3 = self.angular_acceleration(&(omega + k2 * (0.5 * dt)), tau, h);
        let k4 = self.angular_acceleration(&(omega + k3 * dt), tau, h);
        omega + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0)
    }
}

pub(crate) fn to_glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

pub(crate) fn from_glam(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

pub(crate) fn rotation_to_na(q: &Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(q.w, q.x, q.y, q.z))
}

/// Half the thickness (and width) of the airframe's arms, m: the airframe is two boxes,
/// 2·arm_length × 2 cm × 2 cm, crossed along body x and y.
pub const ARM_HALF_THICKNESS: f64 = 0.01;

/// Lowest world z of the airframe boxes (see [`ARM_HALF_THICKNESS`]) for a centre of mass at
/// height `z` (m) and attitude `q` (`[w, x, y, z]`), m.
pub fn airframe_lowest_z(z: f64, q: [f64; 4], arm_length: f64) -> f64 {
    let r = rotation_matrix(q);
    let t = ARM_HALF_THICKNESS;
    // A box with half extents e reaches down by Σ_j |R_3j|·e_j.
    let reach = |e: [f64; 3]| (0..3).map(|j| r[(2, j)].abs() * e[j]).sum::<f64>();
    z - reach([arm_length, t, t]).max(reach([t, arm_length, t]))
}

/// The hover speed of the true vehicle, rad/s, for all four rotors.
pub fn hover_speeds(config: &PlantConfig) -> [f64; 4] {
    [config.params.hover_speed_squared().sqrt(); 4]
}

/// The quadrotor inside a rapier [`RigidBodySet`]: one dynamic body with the true mass and
/// principal inertia (colliders add no mass), never sleeping, fast rotation allowed, rapier's own
/// gyroscopic integration replaced by a more accurate one (see [`Self::apply_rotor_forces`]).
#[derive(Debug, Clone)]
pub struct QuadrotorBody {
    pub(crate) handle: RigidBodyHandle,
    pub(crate) rotors: RotorBank,
    dynamics: RotationalDynamics,
    disturbance: Option<Disturbance>,
    /// Time of the body's own clock (advanced by `apply_rotor_forces`), s.
    pub(crate) time: f64,
    /// Mass, kg, and gravity vector assumed for the world, m/s² (world frame).
    mass: f64,
    gravity: Vector3<f64>,
    /// Forces of the last step: rotor force (body frame) and disturbance (world frame), N, and
    /// the step length, s. rapier's stored velocity is at the half step (see
    /// `apply_rotor_forces`); the true one at the clock time adds the second half of the last
    /// step's acceleration, evaluated with the attitude at the end of the step.
    pub(crate) last_force_body: Vector3<f64>,
    pub(crate) last_force_world: Vector3<f64>,
    pub(crate) last_dt: f64,
    /// True body rates at the clock time minus rapier's stored ones, body frame, rad/s.
    pub(crate) half_kick_angular: Vector3<f64>,
}

impl QuadrotorBody {
    /// Validates `config` and `initial`, inserts the body into `bodies` and returns the handle
    /// holder. The rotors start at the true vehicle's hover speed (the vehicle starts in hover).
    pub fn insert(
        bodies: &mut RigidBodySet,
        config: &PlantConfig,
        initial: &InitialState,
    ) -> Result<Self, PlantError> {
        config.validate()?;
        initial.validate()?;
        let p = &config.params;
        let q = quaternion_from_euler(initial.euler);
        let rotation = Rotation::from_xyzw(q[1], q[2], q[3], q[0]).normalize();
        let omega_world = rotation * Vector::from_array(initial.body_rates);
        let inertia = Vector::new(p.inertia_x, p.inertia_y, p.inertia_z);
        let body = RigidBodyBuilder::dynamic()
            .translation(Vector::from_array(initial.position))
            .rotation(rotation.to_scaled_axis())
            .linvel(Vector::from_array(initial.velocity))
            .angvel(omega_world)
            // Centre of mass at the body origin, principal axes = body axes.
            .additional_mass_properties(MassProperties::new(Vector::ZERO, p.mass, inertia))
            .can_sleep(false)
            // rapier caps |ω| at 45° per step otherwise (785 rad/s at 1 kHz, far less at 60 Hz).
            .allow_fast_rotation(true)
            // Replaced by the RK4 correction of `apply_rotor_forces`.
            .gyroscopic_forces_enabled(false)
            .linear_damping(0.0)
            .angular_damping(0.0)
            .build();
        let handle = bodies.insert(body);
        Ok(QuadrotorBody {
            handle,
            rotors: RotorBank::new(config, hover_speeds(config)),
            dynamics: RotationalDynamics {
                inertia: Vector3::new(p.inertia_x, p.inertia_y, p.inertia_z),
                yaw_damping: config.yaw_damping,
            },
            disturbance: config.disturbance,
            time: 0.0,
            mass: p.mass,
            gravity: Vector3::new(0.0, 0.0, -p.gravity),
            last_force_body: Vector3::zeros(),
            last_force_world: Vector3::zeros(),
            last_dt: 0.0,
            half_kick_angular: Vector3::zeros(),
        })
    }

    /// Attaches massless airframe colliders (the two arms of the "+", 2 cm thick) so the vehicle
    /// can touch things; returns their handles.
    pub fn attach_airframe_colliders(
        &self,
        colliders: &mut ColliderSet,
        bodies: &mut RigidBodySet,
    ) -> [ColliderHandle; 2] {
        let l = self.rotors.geometry().rotors[0].position[0].abs();
        let half = ARM_HALF_THICKNESS;
        let arm_x = ColliderBuilder::cuboid(l, half, half).density(0.0).build();
        let arm_y = ColliderBuilder::cuboid(half, l, half).density(0.0).build();
        [
            colliders.insert_with_parent(arm_x, self.handle, bodies),
            colliders.insert_with_parent(arm_y, self.handle, bodies),
        ]
    }

    /// The body's handle in the set it was inserted into.
    pub fn handle(&self) -> RigidBodyHandle {
        self.handle
    }

    /// The rotor layout (from [`RotorGeometry::from_params`]).
    pub fn geometry(&self) -> &RotorGeometry {
        self.rotors.geometry()
    }

    /// The rotors (speeds, conditions).
    pub fn rotors(&self) -> &RotorBank {
        &self.rotors
    }

    /// Time of the body's clock, s: the sum of the `dt` given to `apply_rotor_forces`.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Sets the rotor speed commands (rad/s), limited to [0, Ω_max], held until changed.
    pub fn set_rotor_commands(&mut self, omega_cmd: &[f64; 4]) {
        self.rotors.set_commands(omega_cmd);
    }

    /// Prepares the body for the caller's next pipeline step of length `dt` (s): advances the
    /// rotors (motor model, faults), resets the body's user forces and torques (rapier
    /// accumulates them; add your own after this call), applies each rotor's thrust at its mount
    /// point, the drag reactions, the disturbance, and corrections that make rapier's step
    /// second-order accurate. Advances the body's clock by `dt`.
    ///
    /// rapier's integrator is symplectic Euler: new velocity from the forces, then the pose moved
    /// with that new velocity. Read with velocities at half steps, that is the leapfrog (velocity
    /// Verlet) scheme, second order; read with velocities at full steps it is first order. So
    /// the body keeps rapier's velocities at the half step: the forces applied here move the
    /// stored velocity to v(t + dt/2) = v(t) + a·dt/2 (rapier then moves the pose with it), and
    /// [`Self::state`] reports v(t + dt) = stored + a·dt/2. The rotation uses the same idea with
    /// Euler's equations (rotor gyroscopic torque and yaw damping included) integrated by two
    /// RK4 half steps in place of rapier's explicit gyroscopic step (disabled), and the stored
    /// rate is scaled by tan(|ω|dt/2)/(|ω|dt/2) so that rapier's linearised quaternion update
    /// turns the body by exactly |ω|·dt.
    ///
    /// Assumptions for that accuracy: `dt` is the world's `integration_parameters.dt`, one
    /// solver iteration (`num_solver_iterations = 1`; with more the result stays first-order
    /// correct), world gravity `(0, 0, −params.gravity)`, and nothing else pushing the body
    /// (a contact or a user force changes the stored velocity and is carried along, to first
    /// order). A missing body (removed by the caller) is ignored.
    pub fn apply_rotor_forces(&mut self, bodies: &mut RigidBodySet, dt: f64) {
        let t = self.time;
        let wrench = self.rotors.advance(t, dt);
        self.time += dt;
        let Some(rb) = bodies.get_mut(self.handle) else {
            return;
        };
        rb.reset_forces(false);
        rb.reset_torques(false);
        let rotation = rotation_to_na(rb.rotation());
        let com = from_glam(rb.center_of_mass());
        let v_stored = from_glam(rb.linvel());
        let w_stored = rotation.inverse_transform_vector(&from_glam(rb.angvel()));
        let v_now = v_stored + self.half_kick_linear(&rotation);
        let w_now = w_stored + self.half_kick_angular;

        let (dist_force, dist_torque) = match &self.disturbance {
            Some(d) => d.at(t),
            None => ([0.0; 3], [0.0; 3]),
        };

        // Translation. Thrusts at the mount points (rapier derives their moments from the world
        // points); a force at the centre of mass brings the total to what leapfrog needs.
        let mut thrust_world = Vector3::zeros();
        for (rotor, thrust) in self.rotors.geometry().rotors.iter().zip(wrench.thrust) {
            let point = com + rotation * Vector3::from(rotor.position);
            let force = rotation * Vector3::new(0.0, 0.0, thrust);
            thrust_world += force;
            rb.add_force_at_point(to_glam(&force), to_glam(&point), false);
        }
        let force_body = Vector3::from(wrench.force_body());
        let accel = (thrust_world + Vector3::from(dist_force)) / self.mass + self.gravity;
        let v_mid = v_now + accel * (0.5 * dt);
        // rapier adds (F/m + g)·dt to the stored velocity.
        let force_total = ((v_mid - v_stored) / dt - self.gravity) * self.mass;
        rb.add_force(to_glam(&(force_total - thrust_world)), false);
        self.last_force_body = force_body;
        self.last_force_world = Vector3::from(dist_force);
        self.last_dt = dt;

        // Rotation. Body torque that does not depend on ω: thrust moments, drag reactions,
        // disturbance; the ω-dependent terms are inside the RK4.
        let tau_body =
            Vector3::from(wrench.torque_body(self.geometry())) + Vector3::from(dist_torque);
        let h = wrench.rotor_momentum;
        let w_mid = self.dynamics.rk4_rates(&w_now, &tau_body, h, 0.5 * dt);
        let w_end = self.dynamics.rk4_rates(&w_mid, &tau_body, h, 0.5 * dt);
        // rapier turns by 2·atan(|ω|·dt/2) per step (normalised first-order quaternion update).
        let half_angle = 0.5 * w_mid.norm() * dt;
        let scale = if half_angle > 1e-8 {
            half_angle.tan() / half_angle
        } else {
            1.0
        };
        let w_target = w_mid * scale;
        // rapier applies Δω_world = I_world⁻¹·τ_world·dt with I_world = R·I·Rᵀ, so this world
        // torque moves the stored body rates to w_target; minus the thrust moments applied
        // through the points already.
        let tau_total = self.dynamics.inertia.component_mul(&(w_target - w_stored)) / dt;
        let tau_points = Vector3::from(thrust_moments(self.geometry(), &wrench));
        rb.add_torque(to_glam(&(rotation * (tau_total - tau_points))), false);
        self.half_kick_angular = w_end - w_target;
    }

    /// Lowest world z of the airframe now, m, and a bound on how far any airframe point moves
    /// during the coming pipeline step of length `dt` (s) under the forces applied so far, m.
    /// `None` if the body is not in `bodies`.
    ///
    /// rapier's step sets the velocity to v + (F/m + g)·dt and ω + I⁻¹τ·dt and then moves the
    /// pose with them (translation v·dt, rotation by about |ω|·dt), so a point at most `reach`
    /// from the centre of mass moves by at most (|v| + |ω|·reach)·dt with the new velocities;
    /// |I⁻¹τ| ≤ |τ|/I_min bounds the angular change.
    pub(crate) fn airframe_motion_bound(
        &self,
        bodies: &RigidBodySet,
        dt: f64,
    ) -> Option<(f64, f64)> {
        let rb = bodies.get(self.handle)?;
        let l = self.geometry().rotors[0].position[0].abs();
        let r = rb.rotation();
        let lowest = airframe_lowest_z(rb.translation().z, [r.w, r.x, r.y, r.z], l);
        let accel = from_glam(rb.user_force()) / self.mass + self.gravity;
        let v = (from_glam(rb.linvel()) + accel * dt).norm();
        let i_min = self.dynamics.inertia.min();
        let w = from_glam(rb.angvel()).norm() + from_glam(rb.user_torque()).norm() / i_min * dt;
        let reach = (l * l + 2.0 * ARM_HALF_THICKNESS * ARM_HALF_THICKNESS).sqrt();
        Some((lowest, (v + w * reach) * dt))
    }

    /// Second half of the last step's velocity change, with the attitude `rotation` at its end.
    fn half_kick_linear(&self, rotation: &UnitQuaternion<f64>) -> Vector3<f64> {
        let accel =
            (rotation * self.last_force_body + self.last_force_world) / self.mass + self.gravity;
        accel * (0.5 * self.last_dt)
    }

    /// The kinematic state of the body now, with the rotor speeds and effectiveness, at the
    /// body's clock time (velocities at full steps: see [`Self::apply_rotor_forces`]). `None` if
    /// the body is not in `bodies`.
    pub fn state(&self, bodies: &RigidBodySet) -> Option<PlantState> {
        let rb = bodies.get(self.handle)?;
        let r = rb.rotation();
        let quaternion = [r.w, r.x, r.y, r.z];
        let rotation = rotation_to_na(r);
        let v = from_glam(rb.linvel()) + self.half_kick_linear(&rotation);
        let w = rotation.inverse_transform_vector(&from_glam(rb.angvel())) + self.half_kick_angular;
        Some(PlantState {
            time: self.time,
            position: rb.translation().to_array(),
            velocity: v.into(),
            quaternion,
            euler: euler_from_quaternion(quaternion),
            body_rates: w.into(),
            rotor_speeds: self.rotors.speeds(),
            rotor_effectiveness: self.rotors.effectiveness(),
        })
    }
}

/// Σ r_i × (0, 0, T_i), body frame, N·m.
fn thrust_moments(geometry: &RotorGeometry, wrench: &RotorWrench) -> [f64; 3] {
    let mut tau = [0.0; 3];
    for (rotor, t) in geometry.rotors.iter().zip(wrench.thrust) {
        tau[0] += rotor.position[1] * t;
        tau[1] -= rotor.position[0] * t;
    }
    tau
}

/// Rotation matrix of unit quaternion `[w, x, y, z]` (body → world).
pub fn rotation_matrix(q: [f64; 4]) -> Matrix3<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(q[0], q[1], q[2], q[3]))
        .to_rotation_matrix()
        .into_inner()
}
