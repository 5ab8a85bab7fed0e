//! `FtStaController.fmu`: the fault-tolerant super-twisting controller of [`ftsta_control`]
//! exported as an FMI 2.0 Co-Simulation FMU through the generic layer [`fmi2_export`].
//!
//! This crate is the FMU and nothing else: [`model`] is THE variable table (value reference =
//! row index) and its mapping onto [`ftsta_control::FlightController`]; [`codes`] holds the
//! FMU's integer codes for the method's enums; [`exports`] are the 34 C functions. The method
//! itself is documented in [`ftsta_control`].
#![warn(missing_docs)]
#![doc = include_str!("../../docs/workspace.md")]

pub mod codes;
mod finite;
pub mod model;

pub use model::FtStaController;

/// The 34 FMI 2.0 Co-Simulation functions of `FtStaController.so`.
pub mod exports {
    fmi2_export::fmi2_export_cs!(crate::model::FtStaController);
}

/// The FMI 3.0 Co-Simulation functions of `FtStaController`'s library (the same binary serves the FMI 2.0
/// and the FMI 3.0 archive: the symbols differ by prefix).
pub mod exports3 {
    fmi2_export::fmi3_export_cs!(crate::model::FtStaController);
}
