//! The 34 C functions of an FMI 2.0 Co-Simulation FMU, for one [`Model`](super::Model).
//!
//! `fmi2_export_cs!(MyModel);` expands, where it is invoked, to `#[no_mangle]` functions that
//! each forward to the generic implementation in [`instance`](super::instance) or
//! [`state`](super::state). Invoke it once per binary (the symbols are global).

/// Emits the 34 FMI 2.0 Co-Simulation functions for the model type `$model`.
#[macro_export]
macro_rules! fmi2_export_cs {
    ($model:ty) => {
        use $crate::abi::*;
        use $crate::{fmu_state as __state, instance as __inst};

        /// `fmi2GetTypesPlatform`.
        #[no_mangle]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const std::ffi::c_char {
            TYPES_PLATFORM.as_ptr()
        }

        /// `fmi2GetVersion`.
        #[no_mangle]
        pub extern "C" fn fmi2GetVersion() -> *const std::ffi::c_char {
            VERSION.as_ptr()
        }

        $crate::__c_functions! { "2.0", $model;
            fn fmi2SetDebugLogging(
                c: fmi2Component, logging_on: fmi2Boolean, n_categories: usize,
                categories: *const fmi2String,
            ) -> fmi2Status => __inst::set_debug_logging;
            fn fmi2Instantiate(
                instance_name: fmi2String, fmu_type: fmi2Type, guid: fmi2String,
                resource_location: fmi2String, functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean, logging_on: fmi2Boolean,
            ) -> fmi2Component => __inst::instantiate;
            fn fmi2FreeInstance(c: fmi2Component) => __inst::free_instance;
            fn fmi2SetupExperiment(
                c: fmi2Component, tolerance_defined: fmi2Boolean, tolerance: fmi2Real,
                start_time: fmi2Real, stop_time_defined: fmi2Boolean, stop_time: fmi2Real,
            ) -> fmi2Status => __inst::setup_experiment;
            fn fmi2EnterInitializationMode(
                c: fmi2Component,
            ) -> fmi2Status => __inst::enter_initialization_mode;
            fn fmi2ExitInitializationMode(
                c: fmi2Component,
            ) -> fmi2Status => __inst::exit_initialization_mode;
            fn fmi2Terminate(c: fmi2Component) -> fmi2Status => __inst::terminate;
            fn fmi2Reset(c: fmi2Component) -> fmi2Status => __inst::reset;
            fn fmi2GetFMUstate(
                c: fmi2Component, state: *mut fmi2FMUstate,
            ) -> fmi2Status => __state::get_fmu_state;
            fn fmi2SetFMUstate(
                c: fmi2Component, state: fmi2FMUstate,
            ) -> fmi2Status => __state::set_fmu_state;
            fn fmi2FreeFMUstate(
                c: fmi2Component, state: *mut fmi2FMUstate,
            ) -> fmi2Status => __state::free_fmu_state;
            fn fmi2SerializedFMUstateSize(
                c: fmi2Component, state: fmi2FMUstate, size: *mut usize,
            ) -> fmi2Status => __state::serialized_fmu_state_size;
            fn fmi2SerializeFMUstate(
                c: fmi2Component, state: fmi2FMUstate, serialized_state: *mut fmi2Byte, size: usize,
            ) -> fmi2Status => __state::serialize_fmu_state;
            fn fmi2DeSerializeFMUstate(
                c: fmi2Component, serialized_state: *const fmi2Byte, size: usize,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status => __state::deserialize_fmu_state;
            /// (not provided: `fmi2Error`)
            fn fmi2GetDirectionalDerivative(
                c: fmi2Component, _v_unknown_ref: *const fmi2ValueReference, _n_unknown: usize,
                _v_known_ref: *const fmi2ValueReference, _n_known: usize, _dv_known: *const fmi2Real,
                _dv_unknown: *mut fmi2Real,
            ) -> fmi2Status = __inst::get_directional_derivative::<$model>(c);
            /// (not supported: `fmi2Error`)
            fn fmi2SetRealInputDerivatives(
                c: fmi2Component, _vr: *const fmi2ValueReference, _nvr: usize,
                _order: *const fmi2Integer, _value: *const fmi2Real,
            ) -> fmi2Status = __inst::set_real_input_derivatives::<$model>(c);
            /// (not supported: `fmi2Error`)
            fn fmi2GetRealOutputDerivatives(
                c: fmi2Component, _vr: *const fmi2ValueReference, _nvr: usize,
                _order: *const fmi2Integer, _value: *mut fmi2Real,
            ) -> fmi2Status = __inst::get_real_output_derivatives::<$model>(c);
            fn fmi2DoStep(
                c: fmi2Component, current_communication_point: fmi2Real,
                communication_step_size: fmi2Real,
                no_set_fmu_state_prior_to_current_point: fmi2Boolean,
            ) -> fmi2Status => __inst::do_step;
            /// (no step is ever pending: illegal call sequence)
            fn fmi2CancelStep(c: fmi2Component) -> fmi2Status => __inst::cancel_step;
        }

        $crate::__fmi2_values! { $model;
            fmi2GetReal / fmi2SetReal: fmi2Real => get_real / set_real;
            fmi2GetInteger / fmi2SetInteger: fmi2Integer => get_integer / set_integer;
            fmi2GetBoolean / fmi2SetBoolean: fmi2Boolean => get_boolean / set_boolean;
            fmi2GetString / fmi2SetString: fmi2String => get_string / set_string;
        }

        $crate::__fmi2_statuses! { $model;
            fmi2GetStatus: fmi2Status => get_status;
            fmi2GetRealStatus: fmi2Real => get_real_status;
            fmi2GetIntegerStatus: fmi2Integer => get_integer_status;
            fmi2GetBooleanStatus: fmi2Boolean => get_boolean_status;
            fmi2GetStringStatus: fmi2String => get_string_status;
        }
    };
}

/// The FMI 2.0 get/set pair of each value type: `(c, vr, nvr, value)` forwarded to
/// [`instance`](super::instance).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_values {
    ($model:ty; $($get:ident / $set:ident: $t:ty => $get_fn:ident / $set_fn:ident;)*) => {
        $crate::__c_functions! { "2.0", $model; $(
            fn $get(
                c: $crate::abi::fmi2Component, vr: *const $crate::abi::fmi2ValueReference,
                nvr: usize, value: *mut $t,
            ) -> $crate::abi::fmi2Status = $crate::instance::$get_fn::<$model>(c, vr, nvr, value);
            fn $set(
                c: $crate::abi::fmi2Component, vr: *const $crate::abi::fmi2ValueReference,
                nvr: usize, value: *const $t,
            ) -> $crate::abi::fmi2Status = $crate::instance::$set_fn::<$model>(c, vr, nvr, value);
        )* }
    };
}

/// The FMI 2.0 status getters: `(c, kind, value)` forwarded to [`instance`](super::instance).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_statuses {
    ($model:ty; $($name:ident: $t:ty => $fn:ident;)*) => {
        $crate::__c_functions! { "2.0", $model; $(
            fn $name(
                c: $crate::abi::fmi2Component, s: $crate::abi::fmi2StatusKind, value: *mut $t,
            ) -> $crate::abi::fmi2Status = $crate::instance::$fn::<$model>(c, s, value);
        )* }
    };
}

/// `#[no_mangle]` C functions of either FMI version, one entry each, documented with their C
/// name and the calling contract of `$version`:
///
/// - `fn name(args) -> ret => path;` passes every argument, in order, to `path::<$model>`;
/// - `fn name(args) -> ret = expr;` has `expr` as its body;
/// - `fn name(instance, ...) -> ret => unsupported("reason");` answers with
///   [`fmi3::unsupported`](super::fmi3::unsupported), naming the function;
/// - `fn name(instance, vr, n_vr, ...) -> ret => absent_type(is_set, "Type");` answers with
///   [`fmi3::absent_type`](super::fmi3::absent_type).
#[doc(hidden)]
#[macro_export]
macro_rules! __c_functions {
    (@fn $version:literal; [$($attr:tt)*] $name:ident($($arg:ident: $ty:ty),*) $(-> $ret:ty)? { $call:expr }) => {
        #[doc = concat!("`", stringify!($name), "`.")]
        $($attr)*
        #[doc = ""]
        #[doc = "# Safety"]
        #[doc = concat!("FMI ", $version, " calling contract.")]
        #[no_mangle]
        pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
            unsafe { $call }
        }
    };
    ($version:literal, $model:ty;) => {};
    ($version:literal, $model:ty; $(#[$attr:meta])* fn $name:ident($inst:ident: $ity:ty $(, $arg:ident: $ty:ty)* $(,)?) -> $ret:ty => unsupported($reason:literal); $($rest:tt)*) => {
        $crate::__c_functions!(@fn $version; [$(#[$attr])*] $name($inst: $ity $(, $arg: $ty)*) -> $ret {
            $crate::fmi3::unsupported::<$model>($inst, stringify!($name), $reason)
        });
        $crate::__c_functions!($version, $model; $($rest)*);
    };
    ($version:literal, $model:ty; $(#[$attr:meta])* fn $name:ident($inst:ident: $ity:ty, $vr:ident: $vty:ty, $n_vr:ident: $nty:ty $(, $arg:ident: $ty:ty)* $(,)?) -> $ret:ty => absent_type($is_set:literal, $type_name:literal); $($rest:tt)*) => {
        $crate::__c_functions!(@fn $version; [$(#[$attr])*] $name($inst: $ity, $vr: $vty, $n_vr: $nty $(, $arg: $ty)*) -> $ret {
            $crate::fmi3::absent_type::<$model>($inst, stringify!($name), $is_set, ($vr, $n_vr), $type_name)
        });
        $crate::__c_functions!($version, $model; $($rest)*);
    };
    ($version:literal, $model:ty; $(#[$attr:meta])* fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? => $($path:ident)::+; $($rest:tt)*) => {
        $crate::__c_functions!(@fn $version; [$(#[$attr])*] $name($($arg: $ty),*) $(-> $ret)? {
            $($path)::+::<$model>($($arg),*)
        });
        $crate::__c_functions!($version, $model; $($rest)*);
    };
    ($version:literal, $model:ty; $(#[$attr:meta])* fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? = $call:expr; $($rest:tt)*) => {
        $crate::__c_functions!(@fn $version; [$(#[$attr])*] $name($($arg: $ty),*) $(-> $ret)? { $call });
        $crate::__c_functions!($version, $model; $($rest)*);
    };
}
