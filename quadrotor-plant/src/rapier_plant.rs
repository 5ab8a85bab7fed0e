//! The standalone rapier plant: a world of its own holding one [`QuadrotorBody`] and, optionally,
//! a ground plane whose touch ends the flight.

use rapier3d_f64::prelude::{
    ColliderBuilder, ColliderHandle, IntegrationParameters, PhysicsWorld, RigidBodyBuilder,
    SharedShape, Vector,
};

use crate::config::{InitialState, PlantConfig, PlantError};
use crate::plant::{Plant, PlantState};
use crate::vehicle::QuadrotorBody;

/// Extra distance to the ground, beyond what one step can cover, at which the airframe colliders
/// are enabled again (and, as hysteresis, kept enabled), m. See
/// [`RapierPlant::update_contact_detection`].
const CONTACT_MARGIN: f64 = 0.05;

/// Ground contact for crash detection.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ground {
    pub(crate) collider: ColliderHandle,
    pub(crate) airframe: [ColliderHandle; 2],
}

/// rapier3d (f64) quadrotor plant.
///
/// Cost: each substep of [`Plant::step`] is one rapier pipeline step, ≈ 14 k instructions while
/// the ground is out of reach, nearly all of it rapier's fixed work per step for one awake body
/// (solver set-up over its persistent colour buckets, the solver's stage machine, broad phase),
/// with no public switch; the body's own forces and integration are ≈ 2 k. docs/performance.md
/// has the breakdown.
///
/// Cloneable: the world's bodies, colliders, islands and broad/narrow phases are all of its
/// state, its pipelines only workspace, so a clone continues exactly as the original would. An
/// FMU state carries [`crate::RapierDynamics`] instead and rebuilds the world (restore.rs).
pub struct RapierPlant {
    pub(crate) world: PhysicsWorld,
    pub(crate) body: QuadrotorBody,
    substeps: usize,
    pub(crate) ground: Option<Ground>,
    pub(crate) crashed_at: Option<f64>,
}

impl Clone for RapierPlant {
    /// A copy of the state; the pipelines (workspace only, skipped by rapier's serde as well)
    /// start afresh, which does not change the continuation.
    fn clone(&self) -> Self {
        let w = &self.world;
        let world = PhysicsWorld {
            gravity: w.gravity,
            integration_parameters: w.integration_parameters,
            islands: w.islands.clone(),
            broad_phase: w.broad_phase.clone(),
            narrow_phase: w.narrow_phase.clone(),
            bodies: w.bodies.clone(),
            colliders: w.colliders.clone(),
            impulse_joints: w.impulse_joints.clone(),
            multibody_joints: w.multibody_joints.clone(),
            soft_bodies: w.soft_bodies.clone(),
            ccd_solver: w.ccd_solver.clone(),
            ..PhysicsWorld::default()
        };
        RapierPlant {
            world,
            body: self.body.clone(),
            substeps: self.substeps,
            ground: self.ground,
            crashed_at: self.crashed_at,
        }
    }
}

impl RapierPlant {
    /// The true state, or `None` when the world does not hold the plant's body (only possible
    /// for a plant deserialized from foreign bytes).
    pub fn checked_state(&self) -> Option<PlantState> {
        self.body.state(&self.world.bodies)
    }

    /// A plant with validated `config`, starting from `initial` in hover.
    pub fn new(config: &PlantConfig, initial: &InitialState) -> Result<Self, PlantError> {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -config.params.gravity);
        world.integration_parameters = IntegrationParameters {
            // One solver substep: there are no joints, and contacts only matter as the crash
            // signal. The velocity after a step is then exactly the RK4 target of the
            // gyroscopic correction (see `QuadrotorBody::apply_rotor_forces`).
            num_solver_iterations: 1,
            // The default 400 m/s clamp is far away, but a plant should not clamp at all.
            normalized_max_linear_velocity: f64::MAX,
            ..IntegrationParameters::default()
        };
        let body = QuadrotorBody::insert(&mut world.bodies, config, initial)?;
        let ground = if config.ground {
            let q = crate::vehicle::quaternion_from_euler(initial.euler);
            let lowest =
                crate::vehicle::airframe_lowest_z(initial.position[2], q, config.params.arm_length);
            if lowest <= config.ground_height {
                return Err(PlantError::Invalid {
                    field: "initial_state.position[2]".to_string(),
                    value: initial.position[2].to_string(),
                    allowed: format!(
                        "an airframe clear of the ground (lowest point {lowest} m must be above \
                         ground_height = {} m) when ground = true",
                        config.ground_height
                    ),
                });
            }
            let airframe = body.attach_airframe_colliders(&mut world.colliders, &mut world.bodies);
            let fixed = world
                .bodies
                .insert(RigidBodyBuilder::fixed().translation(Vector::new(
                    0.0,
                    0.0,
                    config.ground_height,
                )));
            let plane = ColliderBuilder::new(SharedShape::halfspace(Vector::Z)).build();
            let collider = world
                .colliders
                .insert_with_parent(plane, fixed, &mut world.bodies);
            Some(Ground { collider, airframe })
        } else {
            None
        };
        Ok(RapierPlant {
            world,
            body,
            substeps: config.substeps,
            ground,
            crashed_at: None,
        })
    }

    /// The quadrotor inside the world.
    pub fn body(&self) -> &QuadrotorBody {
        &self.body
    }

    /// Enables the airframe colliders, rapier's CCD and the solver's constraint passes only while
    /// the ground is within reach of the coming step of length `dt` (s); far from it they are
    /// off.
    ///
    /// Why that does not change the motion: rapier acts on a contact only through manifold points,
    /// which it generates at the start of a step for colliders closer than its prediction
    /// distance, and through the CCD sweep of the step's motion. While the airframe's lowest
    /// point is farther from the ground than twice (prediction distance + the step's motion
    /// bound) plus [`CONTACT_MARGIN`], neither can produce anything, and without contacts (and
    /// joints) the constraint passes have nothing to solve: all of it is pure cost (about 40 % of
    /// a step). They come back a margin ahead, so the pair and its (still empty) manifolds exist
    /// again before any point can appear, and a touch (distance ≤ 0) is always seen with the
    /// colliders enabled.
    fn update_contact_detection(&mut self, dt: f64) {
        let Some(g) = self.ground else {
            return;
        };
        let Some((lowest, motion)) = self.body.airframe_motion_bound(&self.world.bodies, dt) else {
            return;
        };
        let Some(ground_z) = self
            .world
            .colliders
            .get(g.collider)
            .map(|c| c.translation().z)
        else {
            return;
        };
        let enabled = self
            .world
            .colliders
            .get(g.airframe[0])
            .is_some_and(|c| c.is_enabled());
        let prediction = self.world.integration_parameters.prediction_distance();
        // Hysteresis: a vehicle hovering near the threshold does not toggle every step.
        let hysteresis = if enabled { CONTACT_MARGIN } else { 0.0 };
        let near = lowest - ground_z <= 2.0 * (prediction + motion) + CONTACT_MARGIN + hysteresis;
        // A non-finite state compares false: treat it as near (full rapier step, as before).
        let near = near || !(lowest.is_finite() && motion.is_finite());
        if near == enabled {
            return;
        }
        self.set_contact_detection(near);
    }

    /// Enables or disables the airframe colliders and the solver's contact passes (see
    /// [`Self::update_contact_detection`]); nothing without a ground.
    pub(crate) fn set_contact_detection(&mut self, near: bool) {
        let Some(g) = self.ground else {
            return;
        };
        for a in g.airframe {
            if let Some(c) = self.world.colliders.get_mut(a) {
                c.set_enabled(near);
            }
        }
        // The solver's constraint passes (biased PGS, stabilization) have nothing to solve
        // without contacts (there are no joints): skipped while far, as the CCD.
        let full = IntegrationParameters::default();
        let p = &mut self.world.integration_parameters;
        (
            p.max_ccd_substeps,
            p.num_internal_pgs_iterations,
            p.num_internal_stabilization_iterations,
        ) = if near {
            (
                full.max_ccd_substeps,
                full.num_internal_pgs_iterations,
                full.num_internal_stabilization_iterations,
            )
        } else {
            (0, 0, 0)
        };
    }

    fn touching_ground(&self) -> bool {
        let Some(g) = &self.ground else {
            return false;
        };
        g.airframe.iter().any(|&a| {
            self.world
                .narrow_phase
                .contact_pair(g.collider, a)
                .and_then(|pair| pair.find_deepest_contact())
                .is_some_and(|(_, c)| c.dist <= 0.0)
        })
    }
}

impl Plant for RapierPlant {
    fn set_rotor_commands(&mut self, omega_cmd: &[f64; 4]) {
        self.body.set_rotor_commands(omega_cmd);
    }

    fn step(&mut self, dt: f64) {
        if !(dt.is_finite() && dt > 0.0) {
            return;
        }
        let h = dt / self.substeps as f64;
        self.world.integration_parameters.dt = h;
        for _ in 0..self.substeps {
            self.body.apply_rotor_forces(&mut self.world.bodies, h);
            self.update_contact_detection(h);
            self.world.step();
            // rapier finds contacts at the start of its step, for the pose the step began with.
            if self.crashed_at.is_none() && self.touching_ground() {
                self.crashed_at = Some(self.body.time() - h);
            }
        }
    }

    fn state(&self) -> PlantState {
        self.body
            .state(&self.world.bodies)
            .expect("the plant's own body is never removed")
    }

    fn crashed_at(&self) -> Option<f64> {
        self.crashed_at
    }
}
