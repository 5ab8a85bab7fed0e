//! Rigid-body quadrotor plant (rapier3d, f64, and an RK4 twin): the vehicle as forces on a
//! rapier body, motors, faults and sensors. No application dependencies: a rapier user gets the
//! quadrotor body without the co-simulation host.
//!
//! # The plants
//!
//! Two integrators behind [`Plant`], built by [`build_plant`] from a [`PlantConfig`] (the TRUE
//! vehicle, motors, faults, disturbance, yaw damping, ground, substeps) and an [`InitialState`];
//! the rotors start at the true vehicle's hover speed. Both share the rotor layer
//! ([`RotorBank`]: limits [0, Ω_max], ideal or first-order motors, the fault schedule) and take
//! the rotor layout from `quadrotor_model::RotorGeometry::from_params`, the definition the
//! controller's mixer comes from.
//!
//! - [`RapierPlant`]: one rapier3d-f64 dynamic body ([`QuadrotorBody`], usable in anyone's
//!   rapier world) with each thrust applied at its rotor's mount point.
//! - [`OdePlant`]: the Newton–Euler equations (quaternion kinematics) with fixed-step RK4.
//!
//! ## Accuracy of the rapier plant (measured)
//!
//! rapier's step is symplectic Euler with an explicit gyroscopic term: first order. Read with
//! velocities at half steps the same update is leapfrog, second order, and that is how
//! [`QuadrotorBody::apply_rotor_forces`] drives it: rapier's stored velocities are kept at the
//! half step, the body rates come from two RK4 half steps of Euler's equations (rapier's own
//! gyroscopic step is disabled), and the stored rate is scaled so that rapier's linearised
//! quaternion update turns the body by exactly |ω|·h. Figures at h = 1 ms, one substep, against
//! an independent RK4 reference (`cargo test -p quadrotor-plant --test plant_spin_accuracy
//! --test plant_dynamics -- --nocapture`):
//!
//! | case | rapier's own step | this plant |
//! | --- | --- | --- |
//! | torque-free tumble, ω₀ = (3, 1, 5) rad/s, 5 s: max energy drift | 6.4e-3 | 2e-14 |
//! | same: final attitude error | 5.1e-2 rad | 4.1e-6 rad |
//! | same: max world angular-momentum drift, relative | 2.0e-3 | 1.9e-6 |
//! | yaw spin 50 rad/s (+0.05 rad/s wobble), 2 s: final attitude error | 2.1e-2 rad (predicted by (ωh)²/12) | 1.7e-7 rad |
//! | open-loop rotor profile, 5 s, angles to 1.3 rad: rapier vs [`OdePlant`], max Δangle / Δz | ~3e-4 rad / 7e-3 m (first order, before the half-step scheme) | 4.2e-8 rad / 5.8e-7 m |
//!
//! All of these converge at second order (×16 with 4 substeps, checked by the tests). Bounds
//! asserted: rapier vs RK4 plant 1e-5 rad and 1e-5 m over 5 s of open loop; tumble attitude
//! 5e-5 rad; energy 1e-7. The accuracy assumes one rapier solver iteration per step (set by
//! [`RapierPlant`]) and world gravity (0, 0, −g); contacts (the ground) are carried to first
//! order, which is enough for a crash signal. rapier's 45°-per-step angular speed cap is off
//! (`allow_fast_rotation`), its 400 m/s linear cap is lifted, and the body never sleeps.
//!
//! Faults ([`FaultKind`]): `thrust` scales thrust and drag torque by k with the speed as
//! commanded; `speed` makes the rotor spin at √k·command (thrust effectiveness k, visible in the
//! measured speed); `stuck` freezes the speed it has at the fault time; `loss` is k = 0 and
//! speed 0. [`PlantState::rotor_speeds`] is the speed the rotor really has;
//! [`PlantState::rotor_effectiveness`] is thrust obtained over thrust commanded (k; 0 for a lost
//! rotor; 1 for a stuck one). Motors ([`MotorModel`]): ideal (the paper) or first-order with
//! separate up/down time constants and an optional slew limit, integrated exactly inside each
//! substep; with a first-order motor the rotors' spin-up reaction torque −J_R·Σ c_i·ω̇_i acts on
//! the airframe about body z ([`RotorWrench::spin_up_torque`], the exact mean over the substep).
//! A computation delay of whole communication steps
//! ([`PlantConfig::computation_delay_steps`]) is applied by the co-simulation host. Not
//! modelled: blade flapping.
#![doc = include_str!("../../docs/workspace.md")]

pub mod config;
pub mod envelope;
pub mod ode_plant;
pub mod plant;
pub mod rapier_plant;
pub mod rotors;
pub mod sensors;
pub mod vehicle;

pub use config::{
    Disturbance, DisturbanceProfile, FaultEvent, FaultKind, InitialState, MotorModel, PlantConfig,
    PlantError, PlantKind, SensorNoise,
};
pub use ode_plant::OdePlant;
pub use plant::{Plant, PlantState};
pub use rapier_plant::RapierPlant;
pub use rotors::{RotorBank, RotorCondition, RotorWrench};
pub use sensors::SensorModel;
pub use vehicle::{euler_from_quaternion, quaternion_from_euler, QuadrotorBody};

/// Builds the plant of `kind` for the true vehicle and options of `config`, starting from
/// `initial` with the rotors at the true vehicle's hover speed.
pub fn build_plant(
    kind: PlantKind,
    config: &PlantConfig,
    initial: &InitialState,
) -> Result<Box<dyn Plant + Send>, PlantError> {
    Ok(match kind {
        PlantKind::Rapier => Box::new(RapierPlant::new(config, initial)?),
        PlantKind::Ode => Box::new(OdePlant::new(config, initial)?),
    })
}
