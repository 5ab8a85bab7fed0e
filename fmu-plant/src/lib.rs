//! `QuadrotorPlant.fmu`: the plant library [`quadrotor_plant`] (the co-simulation host's own
//! rapier3d or RK4 plant, rotors, faults, sensor noise) exported as an FMI 2.0 Co-Simulation
//! FMU through the generic layer [`fmi2_export`], so any FMI tool can close the loop around
//! `FtStaController.fmu`.
//!
//! [`model`] is THE variable table (value reference = row index) and its mapping onto the
//! library. The C functions of both FMI versions are the crate `fmu-plant-cdylib`
//! (fmu-plant/cdylib/), so the host's SSP writer links the table and no exported symbol. See
//! docs/ssp.md for the SSP of the closed loop.
#![warn(missing_docs)]
#![doc = include_str!("../../docs/workspace.md")]

pub mod model;

pub use model::{
    fault_kind_code, motor_kind, PlantParameters, QuadrotorPlantModel, FAULT_SLOTS, UNITS,
    VARIABLES,
};
