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

        $crate::__c_functions! { "3.0", $model;
            fn fmi3SetDebugLogging(
                instance: fmi3Instance, logging_on: fmi3Boolean, n_categories: usize,
                categories: *const fmi3String,
            ) -> fmi3Status => __fmi3::set_debug_logging;
            fn fmi3InstantiateModelExchange(
                instance_name: fmi3String, _instantiation_token: fmi3String,
                _resource_path: fmi3String, _visible: fmi3Boolean, _logging_on: fmi3Boolean,
                instance_environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback,
            ) -> fmi3Instance = __fmi3::instantiate_other::<$model>("fmi3InstantiateModelExchange", instance_name, instance_environment, log_message);
            #[allow(clippy::too_many_arguments)]
            fn fmi3InstantiateCoSimulation(
                instance_name: fmi3String, instantiation_token: fmi3String, resource_path: fmi3String,
                visible: fmi3Boolean, logging_on: fmi3Boolean, event_mode_used: fmi3Boolean,
                early_return_allowed: fmi3Boolean,
                required_intermediate_variables: *const fmi3ValueReference,
                n_required_intermediate_variables: usize,
                instance_environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback,
                intermediate_update: fmi3IntermediateUpdateCallback,
            ) -> fmi3Instance => __fmi3::instantiate_co_simulation;
            #[allow(clippy::too_many_arguments)]
            fn fmi3InstantiateScheduledExecution(
                instance_name: fmi3String, _instantiation_token: fmi3String,
                _resource_path: fmi3String, _visible: fmi3Boolean, _logging_on: fmi3Boolean,
                instance_environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback,
                _clock_update: fmi3ClockUpdateCallback, _lock_preemption: fmi3LockPreemptionCallback,
                _unlock_preemption: fmi3UnlockPreemptionCallback,
            ) -> fmi3Instance = __fmi3::instantiate_other::<$model>("fmi3InstantiateScheduledExecution", instance_name, instance_environment, log_message);
            fn fmi3FreeInstance(instance: fmi3Instance) => __fmi3::free_instance;
            fn fmi3EnterInitializationMode(
                instance: fmi3Instance, tolerance_defined: fmi3Boolean, tolerance: fmi3Float64,
                start_time: fmi3Float64, stop_time_defined: fmi3Boolean, stop_time: fmi3Float64,
            ) -> fmi3Status => __fmi3::enter_initialization_mode;
            fn fmi3ExitInitializationMode(
                instance: fmi3Instance,
            ) -> fmi3Status => __fmi3::exit_initialization_mode;
            fn fmi3EnterEventMode(
                instance: fmi3Instance,
            ) -> fmi3Status => unsupported("the model description declares hasEventMode=\"false\"");
            fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status => __fmi3::terminate;
            fn fmi3Reset(instance: fmi3Instance) -> fmi3Status => __fmi3::reset;
            fn fmi3GetBinary(
                instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
                _value_sizes: *mut usize, _values: *mut fmi3Binary, _n_values: usize,
            ) -> fmi3Status => absent_type(false, "Binary");
            fn fmi3SetBinary(
                instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
                _value_sizes: *const usize, _values: *const fmi3Binary, _n_values: usize,
            ) -> fmi3Status => absent_type(true, "Binary");
            fn fmi3GetClock(
                instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
                _values: *mut fmi3Clock,
            ) -> fmi3Status => absent_type(false, "Clock");
            fn fmi3SetClock(
                instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
                _values: *const fmi3Clock,
            ) -> fmi3Status => absent_type(true, "Clock");
            fn fmi3GetNumberOfVariableDependencies(
                instance: fmi3Instance, _vr: fmi3ValueReference, _n_dependencies: *mut usize,
            ) -> fmi3Status => unsupported("the model description declares providesPerElementDependencies=\"false\" (the dependencies are in <ModelStructure>)");
            fn fmi3GetVariableDependencies(
                instance: fmi3Instance, _dependent: fmi3ValueReference,
                _element_indices_of_dependent: *mut usize, _independents: *mut fmi3ValueReference,
                _element_indices_of_independents: *mut usize,
                _dependency_kinds: *mut fmi3DependencyKind, _n_dependencies: usize,
            ) -> fmi3Status => unsupported("the model description declares providesPerElementDependencies=\"false\" (the dependencies are in <ModelStructure>)");
            fn fmi3GetFMUState(
                instance: fmi3Instance, state: *mut fmi3FMUState,
            ) -> fmi3Status => __fmi3::get_fmu_state;
            fn fmi3SetFMUState(
                instance: fmi3Instance, state: fmi3FMUState,
            ) -> fmi3Status => __fmi3::set_fmu_state;
            fn fmi3FreeFMUState(
                instance: fmi3Instance, state: *mut fmi3FMUState,
            ) -> fmi3Status => __fmi3::free_fmu_state;
            fn fmi3SerializedFMUStateSize(
                instance: fmi3Instance, state: fmi3FMUState, size: *mut usize,
            ) -> fmi3Status => __fmi3::serialized_fmu_state_size;
            fn fmi3SerializeFMUState(
                instance: fmi3Instance, state: fmi3FMUState, serialized_state: *mut fmi3Byte,
                size: usize,
            ) -> fmi3Status => __fmi3::serialize_fmu_state;
            fn fmi3DeserializeFMUState(
                instance: fmi3Instance, serialized_state: *const fmi3Byte, size: usize,
                state: *mut fmi3FMUState,
            ) -> fmi3Status => __fmi3::deserialize_fmu_state;
            #[allow(clippy::too_many_arguments)]
            fn fmi3GetDirectionalDerivative(
                instance: fmi3Instance, _unknowns: *const fmi3ValueReference, _n_unknowns: usize,
                _knowns: *const fmi3ValueReference, _n_knowns: usize, _seed: *const fmi3Float64,
                _n_seed: usize, _sensitivity: *mut fmi3Float64, _n_sensitivity: usize,
            ) -> fmi3Status => unsupported("the model description declares providesDirectionalDerivatives=\"false\"");
            #[allow(clippy::too_many_arguments)]
            fn fmi3GetAdjointDerivative(
                instance: fmi3Instance, _unknowns: *const fmi3ValueReference, _n_unknowns: usize,
                _knowns: *const fmi3ValueReference, _n_knowns: usize, _seed: *const fmi3Float64,
                _n_seed: usize, _sensitivity: *mut fmi3Float64, _n_sensitivity: usize,
            ) -> fmi3Status => unsupported("the model description declares providesAdjointDerivatives=\"false\"");
            fn fmi3EnterConfigurationMode(
                instance: fmi3Instance,
            ) -> fmi3Status => unsupported("this FMU has no structural parameters (no configuration mode)");
            fn fmi3ExitConfigurationMode(
                instance: fmi3Instance,
            ) -> fmi3Status => unsupported("this FMU has no structural parameters (no configuration mode)");
            fn fmi3GetIntervalDecimal(
                instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
                _intervals: *mut fmi3Float64, _qualifiers: *mut fmi3IntervalQualifier,
            ) -> fmi3Status => unsupported("this FMU has no clocks");
            fn fmi3GetIntervalFraction(
                instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
                _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64,
                _qualifiers: *mut fmi3IntervalQualifier,
            ) -> fmi3Status => unsupported("this FMU has no clocks");
            fn fmi3GetShiftDecimal(
                instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
                _shifts: *mut fmi3Float64,
            ) -> fmi3Status => unsupported("this FMU has no clocks");
            fn fmi3GetShiftFraction(
                instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
                _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64,
            ) -> fmi3Status => unsupported("this FMU has no clocks");
            fn fmi3SetIntervalDecimal(
                instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
                _intervals: *const fmi3Float64,
            ) -> fmi3Status => unsupported("this FMU has no clocks");
            fn fmi3SetIntervalFraction(
                instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
                _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64,
            ) -> fmi3Status => unsupported("this FMU has no clocks");
            fn fmi3SetShiftDecimal(
                instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
                _shifts: *const fmi3Float64,
            ) -> fmi3Status => unsupported("this FMU has no clocks");
            fn fmi3SetShiftFraction(
                instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
                _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64,
            ) -> fmi3Status => unsupported("this FMU has no clocks");
            fn fmi3EvaluateDiscreteStates(
                instance: fmi3Instance,
            ) -> fmi3Status => unsupported("the model description declares providesEvaluateDiscreteStates=\"false\"");
            fn fmi3UpdateDiscreteStates(
                instance: fmi3Instance, _discrete_states_need_update: *mut fmi3Boolean,
                _terminate_simulation: *mut fmi3Boolean,
                _nominals_of_continuous_states_changed: *mut fmi3Boolean,
                _values_of_continuous_states_changed: *mut fmi3Boolean,
                _next_event_time_defined: *mut fmi3Boolean, _next_event_time: *mut fmi3Float64,
            ) -> fmi3Status => unsupported("the model description declares hasEventMode=\"false\"");
            fn fmi3EnterContinuousTimeMode(
                instance: fmi3Instance,
            ) -> fmi3Status => unsupported("Model Exchange: this FMU implements Co-Simulation only");
            fn fmi3CompletedIntegratorStep(
                instance: fmi3Instance, _no_set_fmu_state_prior_to_current_point: fmi3Boolean,
                _enter_event_mode: *mut fmi3Boolean, _terminate_simulation: *mut fmi3Boolean,
            ) -> fmi3Status => unsupported("Model Exchange: this FMU implements Co-Simulation only");
            fn fmi3SetTime(
                instance: fmi3Instance, _time: fmi3Float64,
            ) -> fmi3Status => unsupported("Model Exchange: this FMU implements Co-Simulation only");
            fn fmi3SetContinuousStates(
                instance: fmi3Instance, _continuous_states: *const fmi3Float64,
                _n_continuous_states: usize,
            ) -> fmi3Status => unsupported("Model Exchange: this FMU implements Co-Simulation only");
            fn fmi3GetContinuousStateDerivatives(
                instance: fmi3Instance, _derivatives: *mut fmi3Float64, _n_continuous_states: usize,
            ) -> fmi3Status => unsupported("Model Exchange: this FMU implements Co-Simulation only");
            fn fmi3GetEventIndicators(
                instance: fmi3Instance, _event_indicators: *mut fmi3Float64,
                _n_event_indicators: usize,
            ) -> fmi3Status => unsupported("Model Exchange: this FMU implements Co-Simulation only");
            fn fmi3GetContinuousStates(
                instance: fmi3Instance, _continuous_states: *mut fmi3Float64,
                _n_continuous_states: usize,
            ) -> fmi3Status => unsupported("Model Exchange: this FMU implements Co-Simulation only");
            fn fmi3GetNominalsOfContinuousStates(
                instance: fmi3Instance, _nominals: *mut fmi3Float64, _n_continuous_states: usize,
            ) -> fmi3Status => unsupported("Model Exchange: this FMU implements Co-Simulation only");
            fn fmi3GetNumberOfEventIndicators(
                instance: fmi3Instance, _n_event_indicators: *mut usize,
            ) -> fmi3Status => unsupported("Model Exchange: this FMU implements Co-Simulation only");
            fn fmi3GetNumberOfContinuousStates(
                instance: fmi3Instance, _n_continuous_states: *mut usize,
            ) -> fmi3Status => unsupported("Model Exchange: this FMU implements Co-Simulation only");
            fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status => __fmi3::enter_step_mode;
            fn fmi3GetOutputDerivatives(
                instance: fmi3Instance, vr: *const fmi3ValueReference, n_vr: usize,
                _orders: *const fmi3Int32, _values: *mut fmi3Float64, _n_values: usize,
            ) -> fmi3Status => unsupported("the model description declares maxOutputDerivativeOrder=\"0\"");
            #[allow(clippy::too_many_arguments)]
            fn fmi3DoStep(
                instance: fmi3Instance, current_communication_point: fmi3Float64,
                communication_step_size: fmi3Float64,
                no_set_fmu_state_prior_to_current_point: fmi3Boolean,
                event_handling_needed: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean,
                early_return: *mut fmi3Boolean, last_successful_time: *mut fmi3Float64,
            ) -> fmi3Status => __fmi3::do_step;
            fn fmi3ActivateModelPartition(
                instance: fmi3Instance, _clock_reference: fmi3ValueReference,
                _activation_time: fmi3Float64,
            ) -> fmi3Status => unsupported("Scheduled Execution: this FMU implements Co-Simulation only");
        }

        $crate::__fmi3_values! { $model;
            fmi3GetFloat64 / fmi3SetFloat64: fmi3Float64 => get_float64 / set_float64;
            fmi3GetInt32 / fmi3SetInt32: fmi3Int32 => get_int32 / set_int32;
            fmi3GetBoolean / fmi3SetBoolean: fmi3Boolean => get_boolean / set_boolean;
        }

        $crate::__fmi3_absent_values! { $model;
            fmi3GetFloat32 / fmi3SetFloat32: fmi3Float32, "Float32";
            fmi3GetInt8 / fmi3SetInt8: fmi3Int8, "Int8";
            fmi3GetUInt8 / fmi3SetUInt8: fmi3UInt8, "UInt8";
            fmi3GetInt16 / fmi3SetInt16: fmi3Int16, "Int16";
            fmi3GetUInt16 / fmi3SetUInt16: fmi3UInt16, "UInt16";
            fmi3GetUInt32 / fmi3SetUInt32: fmi3UInt32, "UInt32";
            fmi3GetInt64 / fmi3SetInt64: fmi3Int64, "Int64";
            fmi3GetUInt64 / fmi3SetUInt64: fmi3UInt64, "UInt64";
            fmi3GetString / fmi3SetString: fmi3String, "String";
        }
    };
}

/// The FMI 3.0 get/set pair of each value type the FMU serves: `(instance, vr, n_vr, values,
/// n_values)` forwarded to [`fmi3`](super::fmi3).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_values {
    ($model:ty; $($get:ident / $set:ident: $t:ty => $get_fn:ident / $set_fn:ident;)*) => {
        $crate::__c_functions! { "3.0", $model; $(
            fn $get(
                instance: $crate::abi3::fmi3Instance, vr: *const $crate::abi3::fmi3ValueReference,
                n_vr: usize, values: *mut $t, n_values: usize,
            ) -> $crate::abi3::fmi3Status
                = $crate::fmi3::$get_fn::<$model>(instance, vr, n_vr, values, n_values);
            fn $set(
                instance: $crate::abi3::fmi3Instance, vr: *const $crate::abi3::fmi3ValueReference,
                n_vr: usize, values: *const $t, n_values: usize,
            ) -> $crate::abi3::fmi3Status
                = $crate::fmi3::$set_fn::<$model>(instance, vr, n_vr, values, n_values);
        )* }
    };
}

/// The FMI 3.0 get/set pair of each value type no variable has: [`fmi3::absent_type`]
/// (super::fmi3::absent_type) answers, naming the type.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_absent_values {
    ($model:ty; $($get:ident / $set:ident: $t:ty, $type_name:literal;)*) => {
        $crate::__c_functions! { "3.0", $model; $(
            fn $get(
                instance: $crate::abi3::fmi3Instance, vr: *const $crate::abi3::fmi3ValueReference,
                n_vr: usize, _values: *mut $t, _n_values: usize,
            ) -> $crate::abi3::fmi3Status => absent_type(false, $type_name);
            fn $set(
                instance: $crate::abi3::fmi3Instance, vr: *const $crate::abi3::fmi3ValueReference,
                n_vr: usize, _values: *const $t, _n_values: usize,
            ) -> $crate::abi3::fmi3Status => absent_type(true, $type_name);
        )* }
    };
}
