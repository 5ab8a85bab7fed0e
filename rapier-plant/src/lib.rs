//! Rigid-body quadrotor plant (rapier3d, f64) and the co-simulation host that closes the loop
//! around `FtStaController.fmu`.

pub mod config;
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

// Co-simulation host.
pub mod cosim;
pub mod fmu;
pub mod metrics;
pub mod output;
pub mod plot;
pub mod scenario;
