//! The FMI 3.0 C types, declared by hand from `fmi3PlatformTypes.h` and `fmi3FunctionTypes.h`
//! (no bindgen, so the FMU builds with a bare Rust toolchain; the FMU crates' `fmi3_abi` test
//! proves every exported signature against the official headers, opt-in).
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use std::ffi::{c_char, c_uint, c_void};

/// Pointer to an FMU instance.
pub type fmi3Instance = *mut c_void;
/// Pointer to the importer's environment, passed back to the callbacks.
pub type fmi3InstanceEnvironment = *mut c_void;
/// Pointer to a saved FMU state.
pub type fmi3FMUState = *mut c_void;
/// Value reference of a variable (`uint32_t`).
pub type fmi3ValueReference = u32;
/// 32-bit float.
pub type fmi3Float32 = f32;
/// 64-bit float.
pub type fmi3Float64 = f64;
/// 8-bit signed integer.
pub type fmi3Int8 = i8;
/// 8-bit unsigned integer.
pub type fmi3UInt8 = u8;
/// 16-bit signed integer.
pub type fmi3Int16 = i16;
/// 16-bit unsigned integer.
pub type fmi3UInt16 = u16;
/// 32-bit signed integer.
pub type fmi3Int32 = i32;
/// 32-bit unsigned integer.
pub type fmi3UInt32 = u32;
/// 64-bit signed integer.
pub type fmi3Int64 = i64;
/// 64-bit unsigned integer.
pub type fmi3UInt64 = u64;
/// C99 `bool`: one byte holding 0 or 1 (Rust's `bool` has the same layout; values read from the
/// importer are checked as bytes first, since any other byte would be undefined behaviour).
pub type fmi3Boolean = bool;
/// Character of a string.
pub type fmi3Char = c_char;
/// NUL-terminated string.
pub type fmi3String = *const fmi3Char;
/// Byte of a serialized FMU state.
pub type fmi3Byte = u8;
/// Start of a binary value.
pub type fmi3Binary = *const fmi3Byte;
/// Clock value (a C99 `bool`).
pub type fmi3Clock = bool;

/// Return status of the FMI 3 functions (a C enum: unsigned int on the supported platforms).
/// The codes are FMI 2's, without `fmi2Pending`.
pub type fmi3Status = c_uint;
/// All well.
pub const fmi3OK: fmi3Status = 0;
/// Things are not quite right, but the computation can continue.
pub const fmi3Warning: fmi3Status = 1;
/// The call was refused; the instance is as before the call.
pub const fmi3Discard: fmi3Status = 2;
/// The instance cannot continue (until reset or restored).
pub const fmi3Error: fmi3Status = 3;
/// The instance is irreparably corrupted.
pub const fmi3Fatal: fmi3Status = 4;

/// Kind of a dependency (`fmi3DependencyKind`, a C enum).
pub type fmi3DependencyKind = c_uint;
/// Qualifier of a clock interval (`fmi3IntervalQualifier`, a C enum).
pub type fmi3IntervalQualifier = c_uint;

/// The importer's logger: a plain message, no format string.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
/// Intermediate updates during a step (never called: `providesIntermediateUpdate="false"`).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
/// Clock update of Scheduled Execution (not implemented).
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// Preemption lock of Scheduled Execution (not implemented).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// Preemption unlock of Scheduled Execution (not implemented).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// `fmi3Version` as returned by `fmi3GetVersion`.
pub const VERSION3: &std::ffi::CStr = c"3.0";
