//! The standalone rapier plant: a world of its own holding one [`QuadrotorBody`] and, optionally,
//! a ground plane whose touch ends the flight.

use rapier3d_f64::prelude::{
    ColliderBuilder, ColliderHandle, IntegrationParameters, PhysicsWorld, RigidBodyBuilder,
    SharedShape, Vector,
};

use crate::config::{InitialState, PlantConfig, PlantError};
use crate::plant::{Plant, PlantState};
use crate::vehicle::QuadrotorBody;

/// Ground contact for crash detection.
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
struct Ground {
    collider: ColliderHandle,
    airframe: [ColliderHandle; 2],
}

/// rapier3d (f64) quadrotor plant.
///
/// Serializable (rapier's `serde-serialize`): the world's bodies, colliders, islands and
/// broad/narrow phases are all of its state, its pipelines only workspace, so a deserialized (or
/// cloned) plant continues exactly as the original would.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct RapierPlant {
    world: PhysicsWorld,
    body: QuadrotorBody,
    substeps: usize,
    ground: Option<Ground>,
    crashed_at: Option<f64>,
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
