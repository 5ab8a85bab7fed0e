//! FMI 3.0 Co-Simulation import: the model description ([`description`]), the functions the
//! host calls ([`ffi`]) and the logger callback. The loaded FMU and its instances are
//! version-neutral ([`crate::Fmu`], [`crate::Instance`]): they call these functions for an
//! FMI 3.0 archive and the FMI 2.0 ones for an FMI 2.0 archive.

pub mod description;
pub mod ffi;

use std::ffi::{c_char, c_void, CStr};
use std::sync::Arc;

use crate::fmi2::logger::{LogRecord, LogRouter};

/// The `binaries/` folder FMI 3.0 gives this platform (the standard's `<arch>-<sys>` tuple,
/// FMI 3.0 §2.5.1.1).
pub fn platform_folder() -> Option<&'static str> {
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        Some("x86_64-linux")
    } else if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
        Some("aarch64-linux")
    } else if cfg!(all(target_os = "linux", target_arch = "x86")) {
        Some("x86-linux")
    } else if cfg!(all(target_os = "macos", target_arch = "x86_64")) {
        Some("x86_64-darwin")
    } else if cfg!(all(target_os = "macos", target_arch = "aarch64")) {
        Some("aarch64-darwin")
    } else if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
        Some("x86_64-windows")
    } else {
        None
    }
}

/// What an FMI 3.0 instance's `instanceEnvironment` points to: FMI 3.0's logger gets no instance
/// name, so the host keeps it beside the router.
#[derive(Debug)]
pub(crate) struct Environment {
    pub(crate) router: Arc<LogRouter>,
    pub(crate) instance: String,
}

/// The `fmi3LogMessageCallback` the host hands to the FMU: records the message, with the
/// instance's name, in the instance's [`LogRouter`].
///
/// # Safety
/// `environment` is NULL or a live [`Environment`]; the strings are NULL or NUL-terminated.
pub(crate) unsafe extern "C" fn log_message(
    environment: ffi::Fmi3InstanceEnvironment,
    status: ffi::Fmi3Status,
    category: ffi::Fmi3String,
    message: ffi::Fmi3String,
) {
    // A panic must not unwind into the FMU's C frames.
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: per this function's contract.
        let text = |p: *const c_char| {
            (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
        };
        let env = environment as *const Environment;
        // SAFETY: the host passes a pointer to an Environment that outlives the instance.
        let env: Option<&Environment> = unsafe { env.as_ref() };
        let record = LogRecord {
            instance: env.map_or_else(|| "(null)".into(), |e| e.instance.clone()),
            status,
            category: text(category),
            message: text(message).unwrap_or_else(|| "(null)".into()),
        };
        match env {
            Some(e) => e.router.record(record),
            None => eprintln!("fmu: {record}"),
        }
    });
}

/// `environment` as the C side sees it.
pub(crate) fn environment_pointer(env: &Environment) -> *mut c_void {
    env as *const Environment as *mut c_void
}
