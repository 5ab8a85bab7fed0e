//! Logging through the importer's callback: always with the format `"%s"` so a `%` in a message
//! is printed, never interpreted; categories as declared in `<LogCategories>`.

// The FMI constants keep the standard's spelling, also in patterns.
#![allow(non_upper_case_globals)]

use std::ffi::{CStr, CString};

use super::abi::*;
use super::abi3::fmi3LogMessageCallback;

/// The importer's logging callback, of the API the instance was created through.
#[derive(Debug, Clone, Copy)]
enum Callback {
    /// FMI 2's variadic `fmi2CallbackLogger` (called with the format `"%s"`).
    Fmi2(fmi2CallbackLogger),
    /// FMI 3's `fmi3LogMessageCallback` (a plain message, no format).
    Fmi3(fmi3LogMessageCallback),
}

/// A log category of `<LogCategories>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Category {
    /// Name passed to the logger and to `fmi2SetDebugLogging`.
    pub name: &'static CStr,
    /// Description in `<LogCategories>`.
    pub description: &'static str,
}

/// Index of `logStatusWarning` in [`CATEGORIES`].
pub const WARNING: usize = 0;
/// Index of `logStatusDiscard`.
pub const DISCARD: usize = 1;
/// Index of `logStatusError`.
pub const ERROR: usize = 2;
/// Index of `logStatusFatal`.
pub const FATAL: usize = 3;
/// Index of `logCalls`.
pub const CALLS: usize = 4;

/// The categories, in the order of `<LogCategories>`.
pub const CATEGORIES: [Category; 5] = [
    Category {
        name: c"logStatusWarning",
        description: "Calls that returned fmi2Warning",
    },
    Category {
        name: c"logStatusDiscard",
        description: "Calls that returned fmi2Discard (always logged): a non-finite input refused, naming the variable and the value; the instance is unchanged",
    },
    Category {
        name: c"logStatusError",
        description: "Calls that returned fmi2Error (always logged, whatever fmi2SetDebugLogging says)",
    },
    Category {
        name: c"logStatusFatal",
        description: "Calls that returned fmi2Fatal (always logged)",
    },
    Category {
        name: c"logCalls",
        description: "Every FMI function call with its arguments",
    },
];

/// The importer's logger with the per-instance debug-logging settings.
#[derive(Debug, Clone)]
pub struct Logger {
    callback: Callback,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    logging_on: bool,
    enabled: [bool; CATEGORIES.len()],
}

impl Logger {
    /// A logger calling `callback` with `environment` and `instance_name`.
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: CString,
        logging_on: bool,
    ) -> Self {
        Logger {
            callback: Callback::Fmi2(callback),
            environment,
            instance_name,
            logging_on,
            // loggingOn of fmi2Instantiate switches every category; fmi2SetDebugLogging may then
            // pick single ones.
            enabled: [logging_on; CATEGORIES.len()],
        }
    }

    /// A logger calling FMI 3's `logMessage` with `environment` (the instance name is the
    /// importer's to add: FMI 3 does not pass it).
    pub fn new_fmi3(
        callback: fmi3LogMessageCallback,
        environment: fmi2ComponentEnvironment,
        instance_name: CString,
        logging_on: bool,
    ) -> Self {
        Logger {
            callback: Callback::Fmi3(callback),
            ..Logger::new(None, environment, instance_name, logging_on)
        }
    }

    /// The instance name.
    pub fn instance_name(&self) -> &CStr {
        &self.instance_name
    }

    /// `fmi2SetDebugLogging`: with no categories, switches all; otherwise switches the given
    /// ones. Returns the first unknown category name.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&CStr]) -> Result<(), String> {
        if categories.is_empty() {
            self.logging_on = on;
            self.enabled = [on; CATEGORIES.len()];
            return Ok(());
        }
        let mut indices = [usize::MAX; CATEGORIES.len()];
        for name in categories {
            let Some(i) = CATEGORIES.iter().position(|c| c.name == *name) else {
                let known: Vec<_> = CATEGORIES
                    .iter()
                    .map(|c| c.name.to_string_lossy())
                    .collect();
                return Err(format!(
                    "unknown log category \"{}\": allowed {}",
                    name.to_string_lossy(),
                    known.join(", ")
                ));
            };
            indices[i] = i;
        }
        for i in indices.into_iter().filter(|&i| i != usize::MAX) {
            self.enabled[i] = on;
        }
        if on {
            self.logging_on = true;
        }
        Ok(())
    }

    /// Whether messages of `category` reach the importer. Refusals (discard, error, fatal)
    /// always do: an importer must be told why a call failed whatever its debug settings.
    pub fn enabled(&self, category: usize) -> bool {
        matches!(category, DISCARD | ERROR | FATAL) || (self.logging_on && self.enabled[category])
    }

    /// Sends `message` with `status` in `category`, if enabled.
    pub fn log(&self, status: fmi2Status, category: usize, message: &str) {
        if !self.enabled(category) {
            return;
        }
        // An interior NUL would cut the message short: show it instead.
        let text = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
        match self.callback {
            // SAFETY: the importer's logger, called as the standard prescribes, with "%s" and
            // one NUL-terminated string so nothing in the message is taken as a conversion.
            Callback::Fmi2(Some(callback)) => unsafe {
                callback(
                    self.environment,
                    self.instance_name.as_ptr(),
                    status,
                    CATEGORIES[category].name.as_ptr(),
                    c"%s".as_ptr(),
                    text.as_ptr(),
                );
            },
            // SAFETY: the importer's logMessage with its four arguments; FMI 3 passes the
            // message as is (no format string).
            Callback::Fmi3(Some(callback)) => unsafe {
                callback(
                    self.environment,
                    status,
                    CATEGORIES[category].name.as_ptr(),
                    text.as_ptr(),
                );
            },
            Callback::Fmi2(None) | Callback::Fmi3(None) => {}
        }
    }

    /// Logs a refused call with the category matching `status`.
    pub fn log_status(&self, status: fmi2Status, message: &str) {
        let category = match status {
            fmi2Warning => WARNING,
            fmi2Discard => DISCARD,
            fmi2Fatal => FATAL,
            _ => ERROR,
        };
        self.log(status, category, message);
    }
}
