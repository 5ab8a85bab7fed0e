//! FMI 2.0 Co-Simulation import: the model description ([`description`]), the 34 functions
//! ([`ffi`]) and the logger callback ([`logger`]). The loaded FMU and its instances are
//! version-neutral ([`crate::Fmu`], [`crate::Instance`]).

pub mod description;
pub mod ffi;
pub mod logger;

pub use description::{is_c_identifier, ModelInfo, VarType, VariableInfo};
pub use logger::{LogRecord, LogRouter};

/// The `binaries/` folder name FMI 2.0 gives this platform.
pub fn platform_folder() -> Option<&'static str> {
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        Some("linux64")
    } else if cfg!(all(target_os = "linux", target_arch = "x86")) {
        Some("linux32")
    } else if cfg!(all(target_os = "macos", target_arch = "x86_64")) {
        Some("darwin64")
    } else if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
        Some("win64")
    } else {
        None
    }
}
