//! The C functions of an FMI 3.0 Co-Simulation FMU, for one [`Model`](super::Model).
//!
//! `fmi3_export_cs!(MyModel);` expands, where it is invoked, to `#[no_mangle]` functions that
//! each forward to the generic implementation in [`fmi3`](super::fmi3): every function of
//! `fmi3Functions.h`, so an importer that resolves them all at load time finds them; those of
//! Model Exchange, Scheduled Execution, event mode, clocks and derivatives return `fmi3Error`
//! naming the capability flag that says so. The FMI 3 and FMI 2 symbols differ by prefix, so
//! one binary may carry both (`fmi2_export_cs!` beside this): the FMU crates do, and each
//! archive declares one version. Invoke it once per binary (the symbols are global).

/// Emits the FMI 3.0 functions for the model type `$model`.
#[macro_export]
macro_rules! fmi3_export_cs {
    ($model:ty) => {
        use $crate::abi3::*;
        use $crate::fmi3 as __fmi3;

        /// `fmi3GetVersion`.
        #[no_mangle]
        pub extern "C" fn fmi3GetVersion() -> *const std::ffi::c_char {
            VERSION3.as_ptr()
        }

        /// `fmi3SetDebugLogging`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetDebugLogging(
            instance: fmi3Instance, logging_on: fmi3Boolean, n_categories: usize,
            categories: *const fmi3String,
        ) -> fmi3Status {
            unsafe { __fmi3::set_debug_logging::<$model>(instance, logging_on, n_categories, categories) }
        }

        /// `fmi3InstantiateModelExchange`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3InstantiateModelExchange(
            instance_name: fmi3String, _instantiation_token: fmi3String,
            _resource_path: fmi3String, _visible: fmi3Boolean, _logging_on: fmi3Boolean,
            instance_environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback,
        ) -> fmi3Instance {
            unsafe { __fmi3::instantiate_other::<$model>("fmi3InstantiateModelExchange", instance_name, instance_environment, log_message) }
        }

        /// `fmi3InstantiateCoSimulation`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
            instance_name: fmi3String, instantiation_token: fmi3String, resource_path: fmi3String,
            visible: fmi3Boolean, logging_on: fmi3Boolean, event_mode_used: fmi3Boolean,
            early_return_allowed: fmi3Boolean,
            required_intermediate_variables: *const fmi3ValueReference,
            n_required_intermediate_variables: usize,
            instance_environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback,
            intermediate_update: fmi3IntermediateUpdateCallback,
        ) -> fmi3Instance {
            unsafe { __fmi3::instantiate_co_simulation::<$model>(
                    instance_name,
                    instantiation_token,
                    resource_path,
                    visible,
                    logging_on,
                    event_mode_used,
                    early_return_allowed,
                    required_intermediate_variables,
                    n_required_intermediate_variables,
                    instance_environment,
                    log_message,
                    intermediate_update,
                ) }
        }

        /// `fmi3InstantiateScheduledExecution`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
            instance_name: fmi3String, _instantiation_token: fmi3String,
            _resource_path: fmi3String, _visible: fmi3Boolean, _logging_on: fmi3Boolean,
            instance_environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback,
            _clock_update: fmi3ClockUpdateCallback, _lock_preemption: fmi3LockPreemptionCallback,
            _unlock_preemption: fmi3UnlockPreemptionCallback,
        ) -> fmi3Instance {
            unsafe { __fmi3::instantiate_other::<$model>("fmi3InstantiateScheduledExecution", instance_name, instance_environment, log_message) }
        }

        /// `fmi3FreeInstance`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance        ) {
            unsafe { __fmi3::free_instance::<$model>(instance) }
        }

        /// `fmi3EnterInitializationMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3EnterInitializationMode(
            instance: fmi3Instance, tolerance_defined: fmi3Boolean, tolerance: fmi3Float64,
            start_time: fmi3Float64, stop_time_defined: fmi3Boolean, stop_time: fmi3Float64,
        ) -> fmi3Status {
            unsafe { __fmi3::enter_initialization_mode::<$model>(instance, tolerance_defined, tolerance, start_time, stop_time_defined, stop_time) }
        }

        /// `fmi3ExitInitializationMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3ExitInitializationMode(
            instance: fmi3Instance,
        ) -> fmi3Status {
            unsafe { __fmi3::exit_initialization_mode::<$model>(instance) }
        }

        /// `fmi3EnterEventMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3EnterEventMode", "the model description declares hasEventMode=\"false\"") }
        }

        /// `fmi3Terminate`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance        ) -> fmi3Status {
            unsafe { __fmi3::terminate::<$model>(instance) }
        }

        /// `fmi3Reset`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance        ) -> fmi3Status {
            unsafe { __fmi3::reset::<$model>(instance) }
        }

        /// `fmi3GetFloat64`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetFloat64(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            values: *mut fmi3Float64, n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::get_float64::<$model>(instance, vr, n_vr, values, n_values) }
        }

        /// `fmi3SetFloat64`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetFloat64(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            values: *const fmi3Float64, n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::set_float64::<$model>(instance, vr, n_vr, values, n_values) }
        }

        /// `fmi3GetInt32`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetInt32(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            values: *mut fmi3Int32, n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::get_int32::<$model>(instance, vr, n_vr, values, n_values) }
        }

        /// `fmi3SetInt32`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetInt32(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            values: *const fmi3Int32, n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::set_int32::<$model>(instance, vr, n_vr, values, n_values) }
        }

        /// `fmi3GetBoolean`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetBoolean(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            values: *mut fmi3Boolean, n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::get_boolean::<$model>(instance, vr, n_vr, values, n_values) }
        }

        /// `fmi3SetBoolean`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetBoolean(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            values: *const fmi3Boolean, n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::set_boolean::<$model>(instance, vr, n_vr, values, n_values) }
        }

        /// `fmi3GetFloat32`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetFloat32(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *mut fmi3Float32, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3GetFloat32", false, (vr, n_vr), "Float32") }
        }

        /// `fmi3SetFloat32`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetFloat32(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *const fmi3Float32, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3SetFloat32", true, (vr, n_vr), "Float32") }
        }

        /// `fmi3GetInt8`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetInt8(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *mut fmi3Int8, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3GetInt8", false, (vr, n_vr), "Int8") }
        }

        /// `fmi3SetInt8`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetInt8(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *const fmi3Int8, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3SetInt8", true, (vr, n_vr), "Int8") }
        }

        /// `fmi3GetUInt8`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetUInt8(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *mut fmi3UInt8, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3GetUInt8", false, (vr, n_vr), "UInt8") }
        }

        /// `fmi3SetUInt8`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetUInt8(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *const fmi3UInt8, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3SetUInt8", true, (vr, n_vr), "UInt8") }
        }

        /// `fmi3GetInt16`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetInt16(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *mut fmi3Int16, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3GetInt16", false, (vr, n_vr), "Int16") }
        }

        /// `fmi3SetInt16`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetInt16(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *const fmi3Int16, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3SetInt16", true, (vr, n_vr), "Int16") }
        }

        /// `fmi3GetUInt16`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetUInt16(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *mut fmi3UInt16, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3GetUInt16", false, (vr, n_vr), "UInt16") }
        }

        /// `fmi3SetUInt16`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetUInt16(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *const fmi3UInt16, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3SetUInt16", true, (vr, n_vr), "UInt16") }
        }

        /// `fmi3GetUInt32`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetUInt32(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *mut fmi3UInt32, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3GetUInt32", false, (vr, n_vr), "UInt32") }
        }

        /// `fmi3SetUInt32`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetUInt32(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *const fmi3UInt32, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3SetUInt32", true, (vr, n_vr), "UInt32") }
        }

        /// `fmi3GetInt64`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetInt64(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *mut fmi3Int64, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3GetInt64", false, (vr, n_vr), "Int64") }
        }

        /// `fmi3SetInt64`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetInt64(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *const fmi3Int64, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3SetInt64", true, (vr, n_vr), "Int64") }
        }

        /// `fmi3GetUInt64`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetUInt64(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *mut fmi3UInt64, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3GetUInt64", false, (vr, n_vr), "UInt64") }
        }

        /// `fmi3SetUInt64`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetUInt64(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *const fmi3UInt64, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3SetUInt64", true, (vr, n_vr), "UInt64") }
        }

        /// `fmi3GetString`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetString(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *mut fmi3String, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3GetString", false, (vr, n_vr), "String") }
        }

        /// `fmi3SetString`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetString(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *const fmi3String, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3SetString", true, (vr, n_vr), "String") }
        }

        /// `fmi3GetBinary`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetBinary(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _value_sizes: *mut usize, _values: *mut fmi3Binary, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3GetBinary", false, (vr, n_vr), "Binary") }
        }

        /// `fmi3SetBinary`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetBinary(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _value_sizes: *const usize, _values: *const fmi3Binary, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3SetBinary", true, (vr, n_vr), "Binary") }
        }

        /// `fmi3GetClock`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetClock(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *mut fmi3Clock,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3GetClock", false, (vr, n_vr), "Clock") }
        }

        /// `fmi3SetClock`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetClock(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _values: *const fmi3Clock,
        ) -> fmi3Status {
            unsafe { __fmi3::absent_type::<$model>(instance, "fmi3SetClock", true, (vr, n_vr), "Clock") }
        }

        /// `fmi3GetNumberOfVariableDependencies`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
            instance: fmi3Instance, _vr: fmi3ValueReference, _n_dependencies: *mut usize,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetNumberOfVariableDependencies", "the model description declares providesPerElementDependencies=\"false\" (the dependencies are in <ModelStructure>)") }
        }

        /// `fmi3GetVariableDependencies`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetVariableDependencies(
            instance: fmi3Instance, _dependent: fmi3ValueReference,
            _element_indices_of_dependent: *mut usize, _independents: *mut fmi3ValueReference,
            _element_indices_of_independents: *mut usize,
            _dependency_kinds: *mut fmi3DependencyKind, _n_dependencies: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetVariableDependencies", "the model description declares providesPerElementDependencies=\"false\" (the dependencies are in <ModelStructure>)") }
        }

        /// `fmi3GetFMUState`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetFMUState(
            instance: fmi3Instance, state: *mut fmi3FMUState,
        ) -> fmi3Status {
            unsafe { __fmi3::get_fmu_state::<$model>(instance, state) }
        }

        /// `fmi3SetFMUState`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetFMUState(
            instance: fmi3Instance, state: fmi3FMUState,
        ) -> fmi3Status {
            unsafe { __fmi3::set_fmu_state::<$model>(instance, state) }
        }

        /// `fmi3FreeFMUState`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3FreeFMUState(
            instance: fmi3Instance, state: *mut fmi3FMUState,
        ) -> fmi3Status {
            unsafe { __fmi3::free_fmu_state::<$model>(instance, state) }
        }

        /// `fmi3SerializedFMUStateSize`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
            instance: fmi3Instance, state: fmi3FMUState, size: *mut usize,
        ) -> fmi3Status {
            unsafe { __fmi3::serialized_fmu_state_size::<$model>(instance, state, size) }
        }

        /// `fmi3SerializeFMUState`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SerializeFMUState(
            instance: fmi3Instance, state: fmi3FMUState, serialized_state: *mut fmi3Byte,
            size: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::serialize_fmu_state::<$model>(instance, state, serialized_state, size) }
        }

        /// `fmi3DeserializeFMUState`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3DeserializeFMUState(
            instance: fmi3Instance, serialized_state: *const fmi3Byte, size: usize,
            state: *mut fmi3FMUState,
        ) -> fmi3Status {
            unsafe { __fmi3::deserialize_fmu_state::<$model>(instance, serialized_state, size, state) }
        }

        /// `fmi3GetDirectionalDerivative`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
            instance: fmi3Instance, _unknowns: *const fmi3ValueReference, _n_unknowns: usize,
            _knowns: *const fmi3ValueReference, _n_knowns: usize, _seed: *const fmi3Float64,
            _n_seed: usize, _sensitivity: *mut fmi3Float64, _n_sensitivity: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetDirectionalDerivative", "the model description declares providesDirectionalDerivatives=\"false\"") }
        }

        /// `fmi3GetAdjointDerivative`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetAdjointDerivative(
            instance: fmi3Instance, _unknowns: *const fmi3ValueReference, _n_unknowns: usize,
            _knowns: *const fmi3ValueReference, _n_knowns: usize, _seed: *const fmi3Float64,
            _n_seed: usize, _sensitivity: *mut fmi3Float64, _n_sensitivity: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetAdjointDerivative", "the model description declares providesAdjointDerivatives=\"false\"") }
        }

        /// `fmi3EnterConfigurationMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3EnterConfigurationMode(
            instance: fmi3Instance,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3EnterConfigurationMode", "this FMU has no structural parameters (no configuration mode)") }
        }

        /// `fmi3ExitConfigurationMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3ExitConfigurationMode(
            instance: fmi3Instance,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3ExitConfigurationMode", "this FMU has no structural parameters (no configuration mode)") }
        }

        /// `fmi3GetIntervalDecimal`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetIntervalDecimal(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _intervals: *mut fmi3Float64, _qualifiers: *mut fmi3IntervalQualifier,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetIntervalDecimal", "this FMU has no clocks") }
        }

        /// `fmi3GetIntervalFraction`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetIntervalFraction(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64,
            _qualifiers: *mut fmi3IntervalQualifier,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetIntervalFraction", "this FMU has no clocks") }
        }

        /// `fmi3GetShiftDecimal`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetShiftDecimal(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _shifts: *mut fmi3Float64,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetShiftDecimal", "this FMU has no clocks") }
        }

        /// `fmi3GetShiftFraction`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetShiftFraction(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetShiftFraction", "this FMU has no clocks") }
        }

        /// `fmi3SetIntervalDecimal`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetIntervalDecimal(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _intervals: *const fmi3Float64,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3SetIntervalDecimal", "this FMU has no clocks") }
        }

        /// `fmi3SetIntervalFraction`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetIntervalFraction(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3SetIntervalFraction", "this FMU has no clocks") }
        }

        /// `fmi3SetShiftDecimal`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetShiftDecimal(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _shifts: *const fmi3Float64,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3SetShiftDecimal", "this FMU has no clocks") }
        }

        /// `fmi3SetShiftFraction`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetShiftFraction(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3SetShiftFraction", "this FMU has no clocks") }
        }

        /// `fmi3EvaluateDiscreteStates`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(
            instance: fmi3Instance,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3EvaluateDiscreteStates", "the model description declares providesEvaluateDiscreteStates=\"false\"") }
        }

        /// `fmi3UpdateDiscreteStates`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
            instance: fmi3Instance, _discrete_states_need_update: *mut fmi3Boolean,
            _terminate_simulation: *mut fmi3Boolean,
            _nominals_of_continuous_states_changed: *mut fmi3Boolean,
            _values_of_continuous_states_changed: *mut fmi3Boolean,
            _next_event_time_defined: *mut fmi3Boolean, _next_event_time: *mut fmi3Float64,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3UpdateDiscreteStates", "the model description declares hasEventMode=\"false\"") }
        }

        /// `fmi3EnterContinuousTimeMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(
            instance: fmi3Instance,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3EnterContinuousTimeMode", "Model Exchange: this FMU implements Co-Simulation only") }
        }

        /// `fmi3CompletedIntegratorStep`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
            instance: fmi3Instance, _no_set_fmu_state_prior_to_current_point: fmi3Boolean,
            _enter_event_mode: *mut fmi3Boolean, _terminate_simulation: *mut fmi3Boolean,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3CompletedIntegratorStep", "Model Exchange: this FMU implements Co-Simulation only") }
        }

        /// `fmi3SetTime`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetTime(
            instance: fmi3Instance, _time: fmi3Float64,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3SetTime", "Model Exchange: this FMU implements Co-Simulation only") }
        }

        /// `fmi3SetContinuousStates`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3SetContinuousStates(
            instance: fmi3Instance, _continuous_states: *const fmi3Float64,
            _n_continuous_states: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3SetContinuousStates", "Model Exchange: this FMU implements Co-Simulation only") }
        }

        /// `fmi3GetContinuousStateDerivatives`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
            instance: fmi3Instance, _derivatives: *mut fmi3Float64, _n_continuous_states: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetContinuousStateDerivatives", "Model Exchange: this FMU implements Co-Simulation only") }
        }

        /// `fmi3GetEventIndicators`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetEventIndicators(
            instance: fmi3Instance, _event_indicators: *mut fmi3Float64,
            _n_event_indicators: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetEventIndicators", "Model Exchange: this FMU implements Co-Simulation only") }
        }

        /// `fmi3GetContinuousStates`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetContinuousStates(
            instance: fmi3Instance, _continuous_states: *mut fmi3Float64,
            _n_continuous_states: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetContinuousStates", "Model Exchange: this FMU implements Co-Simulation only") }
        }

        /// `fmi3GetNominalsOfContinuousStates`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
            instance: fmi3Instance, _nominals: *mut fmi3Float64, _n_continuous_states: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetNominalsOfContinuousStates", "Model Exchange: this FMU implements Co-Simulation only") }
        }

        /// `fmi3GetNumberOfEventIndicators`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
            instance: fmi3Instance, _n_event_indicators: *mut usize,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetNumberOfEventIndicators", "Model Exchange: this FMU implements Co-Simulation only") }
        }

        /// `fmi3GetNumberOfContinuousStates`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
            instance: fmi3Instance, _n_continuous_states: *mut usize,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetNumberOfContinuousStates", "Model Exchange: this FMU implements Co-Simulation only") }
        }

        /// `fmi3EnterStepMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance        ) -> fmi3Status {
            unsafe { __fmi3::enter_step_mode::<$model>(instance) }
        }

        /// `fmi3GetOutputDerivatives`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3GetOutputDerivatives(
            instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
            _orders: *const fmi3Int32, _values: *mut fmi3Float64, _n_values: usize,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3GetOutputDerivatives", "the model description declares maxOutputDerivativeOrder=\"0\"") }
        }

        /// `fmi3DoStep`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3DoStep(
            instance: fmi3Instance, current_communication_point: fmi3Float64,
            communication_step_size: fmi3Float64,
            no_set_fmu_state_prior_to_current_point: fmi3Boolean,
            event_handling_needed: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean,
            early_return: *mut fmi3Boolean, last_successful_time: *mut fmi3Float64,
        ) -> fmi3Status {
            unsafe { __fmi3::do_step::<$model>(
                    instance,
                    current_communication_point,
                    communication_step_size,
                    no_set_fmu_state_prior_to_current_point,
                    event_handling_needed,
                    terminate_simulation,
                    early_return,
                    last_successful_time,
                ) }
        }

        /// `fmi3ActivateModelPartition`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3ActivateModelPartition(
            instance: fmi3Instance, _clock_reference: fmi3ValueReference,
            _activation_time: fmi3Float64,
        ) -> fmi3Status {
            unsafe { __fmi3::unsupported::<$model>(instance, "fmi3ActivateModelPartition", "Scheduled Execution: this FMU implements Co-Simulation only") }
        }
    };
}
