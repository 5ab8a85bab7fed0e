//! The FMI 2.0 C types, declared by hand from `fmi2TypesPlatform.h` and `fmi2FunctionTypes.h`
//! (standard 32/64-bit platform). No bindgen here, so the FMU builds with a bare Rust
//! toolchain; `tests/fmi_abi.rs` proves every exported signature against the official headers.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use std::ffi::{c_char, c_int, c_uint, c_void};

/// Pointer to an FMU instance.
pub type fmi2Component = *mut c_void;
/// Pointer to the importer's environment, passed back to the callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// Pointer to a saved FMU state.
pub type fmi2FMUstate = *mut c_void;
/// Value reference of a variable.
pub type fmi2ValueReference = c_uint;
/// Real value.
pub type fmi2Real = f64;
/// Integer value.
pub type fmi2Integer = c_int;
/// Boolean value (`fmi2True` / `fmi2False`).
pub type fmi2Boolean = c_int;
/// Character of a string.
pub type fmi2Char = c_char;
/// NUL-terminated string.
pub type fmi2String = *const fmi2Char;
/// Byte of a serialized FMU state.
pub type fmi2Byte = c_char;

/// `fmi2True`.
pub const fmi2True: fmi2Boolean = 1;
/// `fmi2False`.
pub const fmi2False: fmi2Boolean = 0;

/// Return status of the FMI functions (a C enum: unsigned int on the supported platforms).
pub type fmi2Status = c_uint;
/// All well.
pub const fmi2OK: fmi2Status = 0;
/// Things are not quite right, but the computation can continue.
pub const fmi2Warning: fmi2Status = 1;
/// The call was refused; the instance is as before the call.
pub const fmi2Discard: fmi2Status = 2;
/// The instance cannot continue (until reset or restored).
pub const fmi2Error: fmi2Status = 3;
/// The instance is irreparably corrupted.
pub const fmi2Fatal: fmi2Status = 4;
/// An asynchronous step is still running (never returned here).
pub const fmi2Pending: fmi2Status = 5;

/// Interface type requested at instantiation.
pub type fmi2Type = c_uint;
/// Model Exchange.
pub const fmi2ModelExchange: fmi2Type = 0;
/// Co-Simulation.
pub const fmi2CoSimulation: fmi2Type = 1;

/// Kind of status asked for by `fmi2Get*Status`.
pub type fmi2StatusKind = c_uint;
/// Status of an asynchronous `fmi2DoStep`.
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
/// Description of a pending asynchronous step.
pub const fmi2PendingStatus: fmi2StatusKind = 1;
/// Time of the last successful step.
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
/// Whether the slave asks to end the simulation.
pub const fmi2Terminated: fmi2StatusKind = 3;

/// The importer's logger function: `printf`-like, variadic.
pub type fmi2LoggerFunction = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);
/// The importer's logger (NULL: none).
pub type fmi2CallbackLogger = Option<fmi2LoggerFunction>;

/// A logger a Rust host can define (stable Rust defines no C-variadic function): the one call
/// shape this layer uses, `logger(env, instance, status, category, "%s", message)`, with the
/// message as a sixth fixed argument.
pub type fmi2FixedLogger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    *const c_char,
);

/// A logger that drops every message, for hosts that read statuses only (FMI 2.0 requires a
/// logger even with logging off).
pub extern "C" fn fmi2SilentLogger(
    _: fmi2ComponentEnvironment,
    _: fmi2String,
    _: fmi2Status,
    _: fmi2String,
    _: fmi2String,
    _: *const c_char,
) {
}

/// `logger` as the FMI callback, for the Rust hosts of the tests and benches.
///
/// # Safety
/// Sound only on ABIs where a variadic callee reads its first variadic argument from the
/// register or slot of the next fixed one (SysV x86-64 and AAPCS64, as on Linux), and only for
/// an FMU that calls the logger with exactly one `char*` after the format, as this layer does.
pub unsafe fn fixed_logger_as_callback(logger: fmi2FixedLogger) -> fmi2CallbackLogger {
    // SAFETY: the caller's (see above): both types take the same arguments in the same places.
    Some(unsafe { std::mem::transmute::<fmi2FixedLogger, fmi2LoggerFunction>(logger) })
}

/// The importer's `calloc`.
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// The importer's `free`.
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// Callback for asynchronous steps (unused: steps are synchronous).
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// Callbacks handed over by `fmi2Instantiate`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// Logger (required).
    pub logger: fmi2CallbackLogger,
    /// Memory allocation (required by the standard; this FMU uses its own allocator).
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Memory release (required by the standard; this FMU uses its own allocator).
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Asynchronous step notification (optional).
    pub stepFinished: fmi2StepFinished,
    /// Passed back as the first argument of the logger.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// `fmi2TypesPlatform` as returned by `fmi2GetTypesPlatform`.
pub const TYPES_PLATFORM: &std::ffi::CStr = c"default";
/// `fmi2Version` as returned by `fmi2GetVersion`.
pub const VERSION: &std::ffi::CStr = c"2.0";
