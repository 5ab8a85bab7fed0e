//! `Reference.fmu`: the references of the quadrotor controller's four channels (constant, step,
//! sine, table) with their first two time derivatives, as an FMI 2.0 Co-Simulation FMU through
//! the generic layer [`fmi2_export`], so an SSP of the closed loop needs nothing outside FMI.
//!
//! [`model`] is THE variable table (value reference = row index) and the signal generator;
//! [`exports`] are the 34 C functions.
#![warn(missing_docs)]
#![doc = include_str!("../../docs/workspace.md")]

pub mod model;

pub use model::{
    kind, next_communication_point, ChannelConfig, ReferenceGenerator, Sample, CHANNELS,
    CHANNEL_NAMES, TABLE_POINTS, UNITS, VARIABLES,
};

/// The 34 FMI 2.0 Co-Simulation functions of `Reference.so`.
pub mod exports {
    fmi2_export::fmi2_export_cs!(crate::model::ReferenceGenerator);
}

/// The FMI 3.0 Co-Simulation functions of `Reference`'s library (the same binary serves the FMI 2.0
/// and the FMI 3.0 archive: the symbols differ by prefix).
pub mod exports3 {
    fmi2_export::fmi3_export_cs!(crate::model::ReferenceGenerator);
}
