//! FMU import, the counterpart of the export layer: unpacks an untrusted `.fmu` within size
//! limits ([`unpack`]), reads its model description, loads the one binary the description names
//! for this platform and drives Co-Simulation instances ([`Fmu`], [`Instance`]), FMI 2.0 and
//! FMI 3.0 alike. Knows no model: what a host connects by name is the host's business.
//!
//! What a version defines (its C types and functions, its model description) lives in [`fmi2`]
//! and [`fmi3`]; what does not depend on the version (unpacking, errors, the loaded FMU and its
//! instances) sits beside them.

pub mod error;
pub mod fmi2;
pub mod fmi3;
mod fmu;
pub mod unpack;

pub use error::FmuError;
pub use fmi2::{
    ffi, is_c_identifier, logger, platform_folder, LogRecord, LogRouter, ModelInfo, VarType,
    VariableInfo,
};
pub use fmu::{Fmu, Instance};
pub use unpack::{file_uri, UnpackLimits};
