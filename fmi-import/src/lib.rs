//! FMU import, the counterpart of the export layer: unpacks an untrusted `.fmu` within size
//! limits ([`unpack`]), reads its model description, loads the one binary the description names
//! for this platform and drives Co-Simulation instances ([`fmi2`]). Knows no model: what a host
//! connects by name is the host's business.
//!
//! FMI 2.0 lives in [`fmi2`]; what does not depend on the version (unpacking, errors) sits
//! beside it, so a second version is a sibling module.

pub mod error;
pub mod fmi2;
pub mod unpack;

pub use error::FmuError;
pub use fmi2::{
    ffi, is_c_identifier, logger, platform_folder, Fmu, Instance, LogRecord, LogRouter, ModelInfo,
    VarType, VariableInfo,
};
pub use unpack::{file_uri, UnpackLimits};
