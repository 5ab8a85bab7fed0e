//! What can go wrong importing or driving an FMU.

use std::path::PathBuf;

use crate::fmi2::ffi::{self, Fmi2Status};

/// Everything that can go wrong importing or driving an FMU; each message says what to do.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    /// The file is missing or unreadable.
    #[error("cannot read FMU `{path}`: {source}")]
    Io {
        /// The path given.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not a zip archive.
    #[error("`{path}` is not an FMU: not a zip archive ({reason})")]
    NotAZip {
        /// The path given.
        path: PathBuf,
        /// What the zip reader said.
        reason: String,
    },
    /// The archive has no `modelDescription.xml` at its root.
    #[error("`{path}` is not an FMU: no modelDescription.xml at the archive root")]
    NoModelDescription {
        /// The path given.
        path: PathBuf,
    },
    /// `modelDescription.xml` could not be parsed or is not FMI 2.0 Co-Simulation.
    #[error("invalid modelDescription.xml: {0}")]
    BadModelDescription(String),
    /// No binary for this platform in the archive.
    #[error("the FMU has no binary for this platform: expected `{expected}` in the archive (found: {found})")]
    NoBinary {
        /// The archive path expected.
        expected: String,
        /// The binaries present, comma-separated, or "none".
        found: String,
    },
    /// The shared library could not be loaded.
    #[error("cannot load the FMU binary `{path}`: {reason}")]
    Load {
        /// Unpacked path of the binary.
        path: PathBuf,
        /// What the dynamic loader said.
        reason: String,
    },
    /// Some of the 34 FMI 2.0 functions are not exported.
    #[error("the FMU binary does not export the FMI 2.0 function(s): {}", .0.join(", "))]
    MissingFunctions(Vec<&'static str>),
    /// Contract variables absent from the model description.
    #[error("the FMU lacks the variable(s) the host connects by name: {}", .0.join(", "))]
    MissingVariables(Vec<String>),
    /// A variable exists but with the wrong type or causality.
    #[error("FMU variable `{name}`: expected {expected}, found {found}")]
    WrongVariable {
        /// Variable name.
        name: String,
        /// What the host needs.
        expected: String,
        /// What the model description declares.
        found: String,
    },
    /// `fmi2Instantiate` or `fmi3InstantiateCoSimulation` returned NULL.
    #[error("{function} failed for `{instance}`{}", messages_suffix(.messages))]
    Instantiate {
        /// The FMI function.
        function: &'static str,
        /// Instance name.
        instance: String,
        /// FMU log messages at warning or worse.
        messages: String,
    },
    /// An FMI call returned fmi2Discard, fmi2Error, fmi2Fatal or fmi2Pending (or FMI 3.0's
    /// counterparts, which have the same values).
    #[error("{function} returned {}{}", status_name(function, *.status), messages_suffix(.messages))]
    Call {
        /// The FMI function.
        function: &'static str,
        /// The status returned.
        status: Fmi2Status,
        /// FMU log messages at warning or worse.
        messages: String,
    },
    /// An archive entry, or the whole unpacked FMU, is larger than the importer accepts.
    #[error("`{path}`: {what} unpacks to more than {limit} bytes, the limit {name} (a zip bomb, or raise the limit with `Fmu::load_with_limits`)")]
    TooLarge {
        /// The archive.
        path: PathBuf,
        /// The entry (or "the FMU" for the total).
        what: String,
        /// The limit, bytes.
        limit: u64,
        /// Which limit (`UnpackLimits::max_entry_bytes` or `max_total_bytes`).
        name: &'static str,
    },
    /// A call was not made because an earlier one returned fmi2Fatal.
    #[error("{function} not called: an earlier call returned fmi2Fatal (fmi3Fatal), after which the standard allows no call to the instance")]
    AfterFatal {
        /// The FMI function that was not called.
        function: &'static str,
    },
    /// A value given for a variable has the wrong type or is out of range.
    #[error("FMU variable `{name}`: {reason}")]
    BadValue {
        /// Variable name.
        name: String,
        /// What is wrong.
        reason: String,
    },
}

/// The status's name in the version of the function that returned it.
fn status_name(function: &str, status: Fmi2Status) -> String {
    let name = ffi::status::name(status);
    match function.strip_prefix("fmi3") {
        Some(_) => name.replacen("fmi2", "fmi3", 1),
        None => name.to_string(),
    }
}

pub(crate) fn messages_suffix(messages: &str) -> String {
    if messages.is_empty() {
        String::new()
    } else {
        format!("; FMU log:\n{messages}")
    }
}
