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

        /// `fmi2SetDebugLogging`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetDebugLogging(
            c: fmi2Component,
            logging_on: fmi2Boolean,
            n_categories: usize,
            categories: *const fmi2String,
        ) -> fmi2Status {
            unsafe { __inst::set_debug_logging::<$model>(c, logging_on, n_categories, categories) }
        }

        /// `fmi2Instantiate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Instantiate(
            instance_name: fmi2String,
            fmu_type: fmi2Type,
            guid: fmi2String,
            resource_location: fmi2String,
            functions: *const fmi2CallbackFunctions,
            visible: fmi2Boolean,
            logging_on: fmi2Boolean,
        ) -> fmi2Component {
            unsafe {
                __inst::instantiate::<$model>(
                    instance_name,
                    fmu_type,
                    guid,
                    resource_location,
                    functions,
                    visible,
                    logging_on,
                )
            }
        }

        /// `fmi2FreeInstance`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
            unsafe { __inst::free_instance::<$model>(c) }
        }

        /// `fmi2SetupExperiment`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetupExperiment(
            c: fmi2Component,
            tolerance_defined: fmi2Boolean,
            tolerance: fmi2Real,
            start_time: fmi2Real,
            stop_time_defined: fmi2Boolean,
            stop_time: fmi2Real,
        ) -> fmi2Status {
            unsafe {
                __inst::setup_experiment::<$model>(
                    c,
                    tolerance_defined,
                    tolerance,
                    start_time,
                    stop_time_defined,
                    stop_time,
                )
            }
        }

        /// `fmi2EnterInitializationMode`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
            unsafe { __inst::enter_initialization_mode::<$model>(c) }
        }

        /// `fmi2ExitInitializationMode`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
            unsafe { __inst::exit_initialization_mode::<$model>(c) }
        }

        /// `fmi2Terminate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
            unsafe { __inst::terminate::<$model>(c) }
        }

        /// `fmi2Reset`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
            unsafe { __inst::reset::<$model>(c) }
        }

        /// `fmi2GetReal`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetReal(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut fmi2Real,
        ) -> fmi2Status {
            unsafe { __inst::get_real::<$model>(c, vr, nvr, value) }
        }

        /// `fmi2GetInteger`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetInteger(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut fmi2Integer,
        ) -> fmi2Status {
            unsafe { __inst::get_integer::<$model>(c, vr, nvr, value) }
        }

        /// `fmi2GetBoolean`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetBoolean(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut fmi2Boolean,
        ) -> fmi2Status {
            unsafe { __inst::get_boolean::<$model>(c, vr, nvr, value) }
        }

        /// `fmi2GetString`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetString(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut fmi2String,
        ) -> fmi2Status {
            unsafe { __inst::get_string::<$model>(c, vr, nvr, value) }
        }

        /// `fmi2SetReal`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetReal(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const fmi2Real,
        ) -> fmi2Status {
            unsafe { __inst::set_real::<$model>(c, vr, nvr, value) }
        }

        /// `fmi2SetInteger`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetInteger(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const fmi2Integer,
        ) -> fmi2Status {
            unsafe { __inst::set_integer::<$model>(c, vr, nvr, value) }
        }

        /// `fmi2SetBoolean`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetBoolean(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const fmi2Boolean,
        ) -> fmi2Status {
            unsafe { __inst::set_boolean::<$model>(c, vr, nvr, value) }
        }

        /// `fmi2SetString`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetString(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const fmi2String,
        ) -> fmi2Status {
            unsafe { __inst::set_string::<$model>(c, vr, nvr, value) }
        }

        /// `fmi2GetFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetFMUstate(
            c: fmi2Component,
            state: *mut fmi2FMUstate,
        ) -> fmi2Status {
            unsafe { __state::get_fmu_state::<$model>(c, state) }
        }

        /// `fmi2SetFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetFMUstate(
            c: fmi2Component,
            state: fmi2FMUstate,
        ) -> fmi2Status {
            unsafe { __state::set_fmu_state::<$model>(c, state) }
        }

        /// `fmi2FreeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2FreeFMUstate(
            c: fmi2Component,
            state: *mut fmi2FMUstate,
        ) -> fmi2Status {
            unsafe { __state::free_fmu_state::<$model>(c, state) }
        }

        /// `fmi2SerializedFMUstateSize`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: fmi2Component,
            state: fmi2FMUstate,
            size: *mut usize,
        ) -> fmi2Status {
            unsafe { __state::serialized_fmu_state_size::<$model>(c, state, size) }
        }

        /// `fmi2SerializeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: fmi2Component,
            state: fmi2FMUstate,
            serialized_state: *mut fmi2Byte,
            size: usize,
        ) -> fmi2Status {
            unsafe { __state::serialize_fmu_state::<$model>(c, state, serialized_state, size) }
        }

        /// `fmi2DeSerializeFMUstate`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: fmi2Component,
            serialized_state: *const fmi2Byte,
            size: usize,
            state: *mut fmi2FMUstate,
        ) -> fmi2Status {
            unsafe { __state::deserialize_fmu_state::<$model>(c, serialized_state, size, state) }
        }

        /// `fmi2GetDirectionalDerivative` (not provided: `fmi2Error`).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
            c: fmi2Component,
            _v_unknown_ref: *const fmi2ValueReference,
            _n_unknown: usize,
            _v_known_ref: *const fmi2ValueReference,
            _n_known: usize,
            _dv_known: *const fmi2Real,
            _dv_unknown: *mut fmi2Real,
        ) -> fmi2Status {
            unsafe { __inst::get_directional_derivative::<$model>(c) }
        }

        /// `fmi2SetRealInputDerivatives` (not supported: `fmi2Error`).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
            c: fmi2Component,
            _vr: *const fmi2ValueReference,
            _nvr: usize,
            _order: *const fmi2Integer,
            _value: *const fmi2Real,
        ) -> fmi2Status {
            unsafe { __inst::set_real_input_derivatives::<$model>(c) }
        }

        /// `fmi2GetRealOutputDerivatives` (not supported: `fmi2Error`).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
            c: fmi2Component,
            _vr: *const fmi2ValueReference,
            _nvr: usize,
            _order: *const fmi2Integer,
            _value: *mut fmi2Real,
        ) -> fmi2Status {
            unsafe { __inst::get_real_output_derivatives::<$model>(c) }
        }

        /// `fmi2DoStep`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2DoStep(
            c: fmi2Component,
            current_communication_point: fmi2Real,
            communication_step_size: fmi2Real,
            no_set_fmu_state_prior_to_current_point: fmi2Boolean,
        ) -> fmi2Status {
            unsafe {
                __inst::do_step::<$model>(
                    c,
                    current_communication_point,
                    communication_step_size,
                    no_set_fmu_state_prior_to_current_point,
                )
            }
        }

        /// `fmi2CancelStep` (no step is ever pending: illegal call sequence).
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
            unsafe { __inst::cancel_step::<$model>(c) }
        }

        /// `fmi2GetStatus`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            value: *mut fmi2Status,
        ) -> fmi2Status {
            unsafe { __inst::get_status::<$model>(c, s, value) }
        }

        /// `fmi2GetRealStatus`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetRealStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            value: *mut fmi2Real,
        ) -> fmi2Status {
            unsafe { __inst::get_real_status::<$model>(c, s, value) }
        }

        /// `fmi2GetIntegerStatus`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetIntegerStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            value: *mut fmi2Integer,
        ) -> fmi2Status {
            unsafe { __inst::get_integer_status::<$model>(c, s, value) }
        }

        /// `fmi2GetBooleanStatus`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetBooleanStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            value: *mut fmi2Boolean,
        ) -> fmi2Status {
            unsafe { __inst::get_boolean_status::<$model>(c, s, value) }
        }

        /// `fmi2GetStringStatus`.
        ///
        /// # Safety
        /// FMI 2.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetStringStatus(
            c: fmi2Component,
            s: fmi2StatusKind,
            value: *mut fmi2String,
        ) -> fmi2Status {
            unsafe { __inst::get_string_status::<$model>(c, s, value) }
        }
    };
}
