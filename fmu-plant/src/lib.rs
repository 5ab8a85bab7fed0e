//! `QuadrotorPlant.fmu`: the plant library [`quadrotor_plant`] (the co-simulation host's own
//! rapier3d or RK4 plant, rotors, faults, sensor noise) exported as an FMI 2.0 Co-Simulation
//! FMU through the generic layer [`fmi2_export`], so any FMI tool can close the loop around
//! `FtStaController.fmu`.
//!
//! [`model`] is THE variable table (value reference = row index) and its mapping onto the
//! library; [`exports`] are the 34 C functions. See docs/ssp.md for the SSP of the closed loop.
#![warn(missing_docs)]
#![doc = include_str!("../../docs/workspace.md")]

pub mod model;

pub use model::{PlantParameters, QuadrotorPlantModel, FAULT_SLOTS, UNITS, VARIABLES};

/// The 34 FMI 2.0 Co-Simulation functions of `QuadrotorPlant.so`.
pub mod exports {
    fmi2_export::fmi2_export_cs!(crate::model::QuadrotorPlantModel);
}

/// The FMI 3.0 Co-Simulation functions of `QuadrotorPlant`'s library (the same binary serves the FMI 2.0
/// and the FMI 3.0 archive: the symbols differ by prefix).
pub mod exports3 {
    fmi2_export::fmi3_export_cs!(crate::model::QuadrotorPlantModel);
}
