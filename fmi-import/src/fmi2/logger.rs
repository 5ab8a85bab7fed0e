//! The host's FMI logger: routes every FMU message, with its instance name, status and category,
//! to a [`LogRouter`] that keeps the recent ones (for error reports) and optionally echoes them.
//!
//! `fmi2CallbackLogger` is C-variadic. The callback handed to the FMU is `ftsta_host_logger` in
//! `logger_shim.c` (built by `build.rs`), which formats the message with `vsnprintf` — so any
//! format the FMU uses is rendered exactly as C would — and then calls
//! [`ftsta_host_log_message`] here with the finished string. NULL instance names, categories and
//! messages are accepted and shown as `(null)`.

use std::collections::VecDeque;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::Mutex;

use super::ffi::{self, Fmi2CallbackLogger, Fmi2Status};

extern "C" {
    fn ftsta_host_logger(
        environment: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        format: *const c_char,
        ...
    );
}

/// The logger to put into `fmi2CallbackFunctions`.
pub fn callback() -> Fmi2CallbackLogger {
    ftsta_host_logger
}

/// One message from an FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRecord {
    /// Instance name the FMU gave (`(null)` if it passed NULL).
    pub instance: String,
    /// The message's `fmi2Status`.
    pub status: Fmi2Status,
    /// Log category, if the FMU gave one.
    pub category: Option<String>,
    /// The formatted message.
    pub message: String,
}

impl std::fmt::Display for LogRecord {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "[{}] {} ({}): {}",
            self.instance,
            ffi::status::name(self.status),
            self.category.as_deref().unwrap_or("no category"),
            self.message
        )
    }
}

/// Where FMU messages go: a bounded buffer of the most recent ones, and optionally stderr.
#[derive(Debug)]
pub struct LogRouter {
    /// Messages at or above this status are echoed to stderr; `None` echoes nothing.
    echo_from: Option<Fmi2Status>,
    recent: Mutex<VecDeque<LogRecord>>,
}

/// How many messages are kept: enough to explain a failure, bounded so a chatty FMU cannot
/// grow memory without limit over a long run.
const KEEP: usize = 256;

impl LogRouter {
    /// A router echoing messages with status ≥ `echo_from` to stderr (`None`: keep only).
    pub fn new(echo_from: Option<Fmi2Status>) -> Self {
        LogRouter {
            echo_from,
            recent: Mutex::new(VecDeque::new()),
        }
    }

    /// Takes in one message.
    pub fn record(&self, record: LogRecord) {
        if self.echo_from.is_some_and(|min| record.status >= min) {
            eprintln!("fmu: {record}");
        }
        let mut recent = self.recent.lock().unwrap_or_else(|e| e.into_inner());
        if recent.len() == KEEP {
            recent.pop_front();
        }
        recent.push_back(record);
    }

    /// The kept messages, oldest first.
    pub fn messages(&self) -> Vec<LogRecord> {
        let recent = self.recent.lock().unwrap_or_else(|e| e.into_inner());
        recent.iter().cloned().collect()
    }

    /// The kept messages with status warning or worse, formatted one per line.
    pub fn problems(&self) -> String {
        self.messages()
            .iter()
            .filter(|r| r.status >= ffi::status::WARNING)
            .map(|r| r.to_string())
            .collect::<Vec<_>>()
            .join("\n")
    }
}

/// Reads a C string that may be NULL or not UTF-8.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string valid for the call.
unsafe fn text(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-NULL and NUL-terminated per the caller.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

/// Called by the C shim with the formatted message. `environment` is the `LogRouter` the host
/// put into `componentEnvironment`, or NULL (then the message goes to stderr).
///
/// # Safety
/// `environment` is NULL or a live `LogRouter`; the strings are NULL or NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn ftsta_host_log_message(
    environment: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // A panic must not unwind into the FMU's C frames.
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: per this function's contract.
        let record = unsafe {
            LogRecord {
                instance: text(instance_name).unwrap_or_else(|| "(null)".into()),
                status,
                category: text(category),
                message: text(message).unwrap_or_else(|| "(null)".into()),
            }
        };
        if environment.is_null() {
            eprintln!("fmu: {record}");
        } else {
            // SAFETY: the host passes a pointer to a LogRouter that outlives the instance.
            let router = unsafe { &*(environment as *const LogRouter) };
            router.record(record);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_c_shim_formats_varargs_and_survives_null_category() {
        let router = LogRouter::new(None);
        let env = &router as *const LogRouter as *mut c_void;
        let long = "x".repeat(2000);
        let long_c = std::ffi::CString::new(long.clone()).unwrap();
        // SAFETY: valid router and NUL-terminated strings; the formats match their arguments.
        unsafe {
            ftsta_host_logger(
                env,
                c"inst".as_ptr(),
                ffi::status::WARNING,
                c"logStatusWarning".as_ptr(),
                c"value %d is %s".as_ptr(),
                42 as c_int,
                c"bad".as_ptr(),
            );
            ftsta_host_logger(
                env,
                c"inst".as_ptr(),
                ffi::status::ERROR,
                std::ptr::null(),
                c"%s".as_ptr(),
                long_c.as_ptr(),
            );
            ftsta_host_logger(
                env,
                std::ptr::null(),
                ffi::status::OK,
                std::ptr::null(),
                std::ptr::null(),
            );
        }
        let m = router.messages();
        assert_eq!(m.len(), 3);
        assert_eq!(m[0].message, "value 42 is bad");
        assert_eq!(m[0].category.as_deref(), Some("logStatusWarning"));
        assert_eq!(m[0].instance, "inst");
        // Longer than the shim's stack buffer: must arrive whole, not truncated.
        assert_eq!(m[1].message, long);
        assert_eq!(m[1].category, None);
        assert_eq!(m[2].instance, "(null)");
        assert_eq!(m[2].message, "(null)");
        assert!(router.problems().contains("fmi2Error (no category)"));
    }
}
