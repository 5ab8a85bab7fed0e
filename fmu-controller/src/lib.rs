//! `FtStaController.fmu`: the fault-tolerant super-twisting controller of [`ftsta_control`]
//! exported as an FMI 2.0 Co-Simulation FMU through the generic layer [`fmi2_export`].
//!
//! This crate is the FMU and nothing else: [`model`] is THE variable table (value reference =
//! row index) and its mapping onto [`ftsta_control::FlightController`]; [`codes`] holds the
//! FMU's integer codes for the method's enums. The C functions of both FMI versions are the
//! crate `fmu-controller-cdylib` (fmu-controller/cdylib/), so a crate that needs the table links
//! no exported symbol. The method itself is documented in [`ftsta_control`].
#![warn(missing_docs)]
#![doc = include_str!("../../docs/workspace.md")]

pub mod codes;
mod finite;
pub mod model;

pub use model::FtStaController;
