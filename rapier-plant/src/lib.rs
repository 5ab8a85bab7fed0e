//! Rigid-body quadrotor plant (rapier3d, f64) and the co-simulation host that closes the loop
//! around `FtStaController.fmu`.

pub mod plant;

pub use plant::{Plant, PlantState};
