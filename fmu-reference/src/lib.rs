//! `Reference.fmu`: the references of the quadrotor controller's four channels (constant, step,
//! sine, table) with their first two time derivatives, as an FMI 2.0 Co-Simulation FMU through
//! the generic layer [`fmi2_export`], so an SSP of the closed loop needs nothing outside FMI.
//!
//! [`model`] is THE variable table (value reference = row index) and the signal generator. The C
//! functions of both FMI versions are the crate `fmu-reference-cdylib` (fmu-reference/cdylib/),
//! so the host's SSP writer links the table and no exported symbol.
#![warn(missing_docs)]
#![doc = include_str!("../../docs/workspace.md")]

pub mod model;

pub use model::{
    kind, next_communication_point, ChannelConfig, ReferenceGenerator, Sample, CHANNELS,
    CHANNEL_NAMES, TABLE_POINTS, UNITS, VARIABLES,
};
