//! The FMI 3.0 C types and the Co-Simulation functions this host calls, resolved from the shared
//! library by name.
//!
//! Written from the FMI 3.0 standard's `fmi3PlatformTypes.h` / `fmi3FunctionTypes.h`, as the
//! FMI 2.0 table is. Two differences from FMI 2.0 matter at the ABI: `fmi3Boolean` is C's
//! `bool` (one byte), not an `int`, and every array getter and setter takes the number of
//! values besides the number of value references.

use std::ffi::{c_char, c_void};

use libloading::Library;

use crate::fmi2::ffi::fmi_functions;

/// `fmi3Instance`: the FMU's instance handle.
pub type Fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`: the host's pointer handed back in callbacks.
pub type Fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`: an opaque saved state.
pub type Fmi3FmuState = *mut c_void;
/// `fmi3ValueReference`.
pub type Fmi3ValueReference = u32;
/// `fmi3Float64`.
pub type Fmi3Float64 = f64;
/// `fmi3Int32`.
pub type Fmi3Int32 = i32;
/// `fmi3Boolean` (C99 `bool`).
pub type Fmi3Boolean = bool;
/// `fmi3String`.
pub type Fmi3String = *const c_char;
/// `fmi3Byte`.
pub type Fmi3Byte = u8;
/// `fmi3Status` (a C enum, int-sized; the same values as `fmi2Status` up to `fmi3Fatal`).
pub type Fmi3Status = std::ffi::c_int;

/// `fmi3LogMessageCallback`: not variadic, the message arrives formatted.
pub type Fmi3LogMessageCallback =
    unsafe extern "C" fn(Fmi3InstanceEnvironment, Fmi3Status, Fmi3String, Fmi3String);
/// `fmi3IntermediateUpdateCallback` (this host passes NULL: no intermediate update).
pub type Fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        Fmi3InstanceEnvironment,
        Fmi3Float64,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Float64,
    ),
>;

fmi_functions! {
    Fmi3Functions, "FMI 3.0 Co-Simulation";
    get_version: "fmi3GetVersion" => fn() -> *const c_char;
    set_debug_logging: "fmi3SetDebugLogging" => fn(Fmi3Instance, Fmi3Boolean, usize, *const Fmi3String) -> Fmi3Status;
    instantiate_co_simulation: "fmi3InstantiateCoSimulation" => fn(Fmi3String, Fmi3String, Fmi3String, Fmi3Boolean, Fmi3Boolean, Fmi3Boolean, Fmi3Boolean, *const Fmi3ValueReference, usize, Fmi3InstanceEnvironment, Option<Fmi3LogMessageCallback>, Fmi3IntermediateUpdateCallback) -> Fmi3Instance;
    free_instance: "fmi3FreeInstance" => fn(Fmi3Instance);
    enter_initialization_mode: "fmi3EnterInitializationMode" => fn(Fmi3Instance, Fmi3Boolean, Fmi3Float64, Fmi3Float64, Fmi3Boolean, Fmi3Float64) -> Fmi3Status;
    exit_initialization_mode: "fmi3ExitInitializationMode" => fn(Fmi3Instance) -> Fmi3Status;
    terminate: "fmi3Terminate" => fn(Fmi3Instance) -> Fmi3Status;
    reset: "fmi3Reset" => fn(Fmi3Instance) -> Fmi3Status;
    get_float64: "fmi3GetFloat64" => fn(Fmi3Instance, *const Fmi3ValueReference, usize, *mut Fmi3Float64, usize) -> Fmi3Status;
    set_float64: "fmi3SetFloat64" => fn(Fmi3Instance, *const Fmi3ValueReference, usize, *const Fmi3Float64, usize) -> Fmi3Status;
    get_int32: "fmi3GetInt32" => fn(Fmi3Instance, *const Fmi3ValueReference, usize, *mut Fmi3Int32, usize) -> Fmi3Status;
    set_int32: "fmi3SetInt32" => fn(Fmi3Instance, *const Fmi3ValueReference, usize, *const Fmi3Int32, usize) -> Fmi3Status;
    get_boolean: "fmi3GetBoolean" => fn(Fmi3Instance, *const Fmi3ValueReference, usize, *mut Fmi3Boolean, usize) -> Fmi3Status;
    set_boolean: "fmi3SetBoolean" => fn(Fmi3Instance, *const Fmi3ValueReference, usize, *const Fmi3Boolean, usize) -> Fmi3Status;
    get_fmu_state: "fmi3GetFMUState" => fn(Fmi3Instance, *mut Fmi3FmuState) -> Fmi3Status;
    set_fmu_state: "fmi3SetFMUState" => fn(Fmi3Instance, Fmi3FmuState) -> Fmi3Status;
    free_fmu_state: "fmi3FreeFMUState" => fn(Fmi3Instance, *mut Fmi3FmuState) -> Fmi3Status;
    serialized_fmu_state_size: "fmi3SerializedFMUStateSize" => fn(Fmi3Instance, Fmi3FmuState, *mut usize) -> Fmi3Status;
    serialize_fmu_state: "fmi3SerializeFMUState" => fn(Fmi3Instance, Fmi3FmuState, *mut Fmi3Byte, usize) -> Fmi3Status;
    deserialize_fmu_state: "fmi3DeserializeFMUState" => fn(Fmi3Instance, *const Fmi3Byte, usize, *mut Fmi3FmuState) -> Fmi3Status;
    do_step: "fmi3DoStep" => fn(Fmi3Instance, Fmi3Float64, Fmi3Float64, Fmi3Boolean, *mut Fmi3Boolean, *mut Fmi3Boolean, *mut Fmi3Boolean, *mut Fmi3Float64) -> Fmi3Status;
}
