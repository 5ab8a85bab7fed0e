//! The FMI 2.0 C types and the table of the 34 functions a Co-Simulation FMU exports, resolved
//! from the shared library by name.
//!
//! Written from the FMI 2.0.4 standard's `fmi2TypesPlatform.h` / `fmi2FunctionTypes.h` rather
//! than generated with bindgen: the host needs a few typedefs and 34 signatures, and avoiding
//! bindgen keeps libclang out of the host's build.

use std::ffi::{c_char, c_int, c_void};

use libloading::Library;

/// `fmi2Component`: the FMU's instance handle.
pub type Fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the host's pointer handed back in callbacks.
pub type Fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: an opaque saved state.
pub type Fmi2FmuState = *mut c_void;
/// `fmi2ValueReference`.
pub type Fmi2ValueReference = u32;
/// `fmi2Real`.
pub type Fmi2Real = f64;
/// `fmi2Integer`.
pub type Fmi2Integer = c_int;
/// `fmi2Boolean` (an `int`: 0 false, 1 true).
pub type Fmi2Boolean = c_int;
/// `fmi2String`.
pub type Fmi2String = *const c_char;
/// `fmi2Byte`.
pub type Fmi2Byte = c_char;
/// `fmi2Status` (a C enum, int-sized).
pub type Fmi2Status = c_int;
/// `fmi2Type` (a C enum): 0 Model Exchange, 1 Co-Simulation.
pub type Fmi2Type = c_int;
/// `fmi2StatusKind` (a C enum).
pub type Fmi2StatusKind = c_int;

/// `fmi2True`.
pub const FMI2_TRUE: Fmi2Boolean = 1;
/// `fmi2False`.
pub const FMI2_FALSE: Fmi2Boolean = 0;
/// `fmi2CoSimulation`.
pub const FMI2_COSIMULATION: Fmi2Type = 1;

/// The `fmi2Status` values.
pub mod status {
    use super::Fmi2Status;
    /// `fmi2OK`.
    pub const OK: Fmi2Status = 0;
    /// `fmi2Warning`.
    pub const WARNING: Fmi2Status = 1;
    /// `fmi2Discard`.
    pub const DISCARD: Fmi2Status = 2;
    /// `fmi2Error`.
    pub const ERROR: Fmi2Status = 3;
    /// `fmi2Fatal`.
    pub const FATAL: Fmi2Status = 4;
    /// `fmi2Pending`.
    pub const PENDING: Fmi2Status = 5;

    /// The status's name as the standard spells it.
    pub fn name(s: Fmi2Status) -> &'static str {
        match s {
            OK => "fmi2OK",
            WARNING => "fmi2Warning",
            DISCARD => "fmi2Discard",
            ERROR => "fmi2Error",
            FATAL => "fmi2Fatal",
            PENDING => "fmi2Pending",
            _ => "unknown fmi2Status",
        }
    }
}

/// `fmi2CallbackLogger`: C-variadic (`message` is a printf format).
pub type Fmi2CallbackLogger = unsafe extern "C" fn(
    Fmi2ComponentEnvironment,
    Fmi2String,
    Fmi2Status,
    Fmi2String,
    Fmi2String,
    ...
);
/// `fmi2CallbackAllocateMemory`.
pub type Fmi2CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
/// `fmi2CallbackFreeMemory`.
pub type Fmi2CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
/// `fmi2StepFinished`.
pub type Fmi2StepFinished = unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status);

/// `fmi2CallbackFunctions`, laid out as the C struct.
#[repr(C)]
pub struct Fmi2CallbackFunctions {
    /// Logger (required).
    pub logger: Option<Fmi2CallbackLogger>,
    /// Memory allocation (required in FMI 2.0).
    pub allocate_memory: Option<Fmi2CallbackAllocateMemory>,
    /// Memory release.
    pub free_memory: Option<Fmi2CallbackFreeMemory>,
    /// Only for asynchronous doStep; this host passes NULL.
    pub step_finished: Option<Fmi2StepFinished>,
    /// Handed back as the first argument of every callback.
    pub component_environment: Fmi2ComponentEnvironment,
}

/// A table of C functions resolved from a shared library by name: the struct `$table` with one
/// field per function, its `COUNT` and `resolve` (FMI 2.0 here, FMI 3.0 in `crate::fmi3::ffi`).
macro_rules! fmi_functions {
    ($table:ident, $what:literal; $( $field:ident : $cname:literal => fn($($arg:ty),*) $(-> $ret:ty)? ;)*) => {
        #[doc = concat!("The ", $what, " functions of a Co-Simulation FMU, resolved from its shared library.")]
        #[derive(Clone, Copy)]
        pub struct $table {
            $(
                #[doc = concat!("`", $cname, "`.")]
                pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,
            )*
        }

        impl $table {
            /// Number of functions in the table.
            pub const COUNT: usize = [$($cname),*].len();

            /// Resolves every function by its standard name; the error lists all missing names.
            ///
            /// # Safety
            /// `lib` must be an FMU binary whose exported symbols have the standard
            /// signatures; the returned pointers are valid only while `lib` stays loaded.
            pub unsafe fn resolve(lib: &Library) -> Result<Self, Vec<&'static str>> {
                let mut missing = Vec::new();
                $(
                    // SAFETY: the signature is the one the standard gives this symbol; the
                    // caller keeps `lib` loaded while the table is used.
                    let $field = unsafe {
                        lib.get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(
                            concat!($cname, "\0").as_bytes(),
                        )
                    }
                    .map(|s| *s)
                    .map_err(|_| missing.push($cname))
                    .ok();
                )*
                if !missing.is_empty() {
                    return Err(missing);
                }
                Ok($table { $( $field: $field.expect("checked above"), )* })
            }
        }
    };
}

pub(crate) use fmi_functions;

fmi_functions! {
    Fmi2Functions, "34 FMI 2.0";
    get_types_platform: "fmi2GetTypesPlatform" => fn() -> *const c_char;
    get_version: "fmi2GetVersion" => fn() -> *const c_char;
    set_debug_logging: "fmi2SetDebugLogging" => fn(Fmi2Component, Fmi2Boolean, usize, *const Fmi2String) -> Fmi2Status;
    instantiate: "fmi2Instantiate" => fn(Fmi2String, Fmi2Type, Fmi2String, Fmi2String, *const Fmi2CallbackFunctions, Fmi2Boolean, Fmi2Boolean) -> Fmi2Component;
    free_instance: "fmi2FreeInstance" => fn(Fmi2Component);
    setup_experiment: "fmi2SetupExperiment" => fn(Fmi2Component, Fmi2Boolean, Fmi2Real, Fmi2Real, Fmi2Boolean, Fmi2Real) -> Fmi2Status;
    enter_initialization_mode: "fmi2EnterInitializationMode" => fn(Fmi2Component) -> Fmi2Status;
    exit_initialization_mode: "fmi2ExitInitializationMode" => fn(Fmi2Component) -> Fmi2Status;
    terminate: "fmi2Terminate" => fn(Fmi2Component) -> Fmi2Status;
    reset: "fmi2Reset" => fn(Fmi2Component) -> Fmi2Status;
    get_real: "fmi2GetReal" => fn(Fmi2Component, *const Fmi2ValueReference, usize, *mut Fmi2Real) -> Fmi2Status;
    get_integer: "fmi2GetInteger" => fn(Fmi2Component, *const Fmi2ValueReference, usize, *mut Fmi2Integer) -> Fmi2Status;
    get_boolean: "fmi2GetBoolean" => fn(Fmi2Component, *const Fmi2ValueReference, usize, *mut Fmi2Boolean) -> Fmi2Status;
    get_string: "fmi2GetString" => fn(Fmi2Component, *const Fmi2ValueReference, usize, *mut Fmi2String) -> Fmi2Status;
    set_real: "fmi2SetReal" => fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2Real) -> Fmi2Status;
    set_integer: "fmi2SetInteger" => fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2Integer) -> Fmi2Status;
    set_boolean: "fmi2SetBoolean" => fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2Boolean) -> Fmi2Status;
    set_string: "fmi2SetString" => fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2String) -> Fmi2Status;
    get_fmu_state: "fmi2GetFMUstate" => fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2Status;
    set_fmu_state: "fmi2SetFMUstate" => fn(Fmi2Component, Fmi2FmuState) -> Fmi2Status;
    free_fmu_state: "fmi2FreeFMUstate" => fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2Status;
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" => fn(Fmi2Component, Fmi2FmuState, *mut usize) -> Fmi2Status;
    serialize_fmu_state: "fmi2SerializeFMUstate" => fn(Fmi2Component, Fmi2FmuState, *mut Fmi2Byte, usize) -> Fmi2Status;
    deserialize_fmu_state: "fmi2DeSerializeFMUstate" => fn(Fmi2Component, *const Fmi2Byte, usize, *mut Fmi2FmuState) -> Fmi2Status;
    get_directional_derivative: "fmi2GetDirectionalDerivative" => fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2ValueReference, usize, *const Fmi2Real, *mut Fmi2Real) -> Fmi2Status;
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2Integer, *const Fmi2Real) -> Fmi2Status;
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => fn(Fmi2Component, *const Fmi2ValueReference, usize, *const Fmi2Integer, *mut Fmi2Real) -> Fmi2Status;
    do_step: "fmi2DoStep" => fn(Fmi2Component, Fmi2Real, Fmi2Real, Fmi2Boolean) -> Fmi2Status;
    cancel_step: "fmi2CancelStep" => fn(Fmi2Component) -> Fmi2Status;
    get_status: "fmi2GetStatus" => fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Status) -> Fmi2Status;
    get_real_status: "fmi2GetRealStatus" => fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Real) -> Fmi2Status;
    get_integer_status: "fmi2GetIntegerStatus" => fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Integer) -> Fmi2Status;
    get_boolean_status: "fmi2GetBooleanStatus" => fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Boolean) -> Fmi2Status;
    get_string_status: "fmi2GetStringStatus" => fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2String) -> Fmi2Status;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_the_standards_34_functions() {
        // FMI 2.0 §2.1 (25 common functions) + §4.2 (9 Co-Simulation functions).
        assert_eq!(Fmi2Functions::COUNT, 34);
    }
}
