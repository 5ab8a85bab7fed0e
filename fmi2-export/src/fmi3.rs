//! The FMI 3.0 Co-Simulation functions, generic over the [`Model`], over the same variable table,
//! state machine, bulk path and FMU states as the FMI 2.0 layer ([`instance`](crate::instance)).
//!
//! The table's Real, Integer and Boolean rows are FMI 3's `Float64`, `Int32` and `Boolean`
//! variables with the same value references, names, units and causalities. FMI 3 asks for one
//! independent variable: `time` at [`TIME_VALUE_REFERENCE`], read-only, the instance's time.
//!
//! Co-Simulation without event mode, early return or intermediate updates: after
//! `fmi3ExitInitializationMode` the instance is in step mode, `fmi3DoStep` always completes the
//! whole step (`eventHandlingNeeded`, `terminateSimulation` and `earlyReturn` false,
//! `lastSuccessfulTime` the end of the step). The functions of the other interface types and of
//! the unsupported features return `fmi3Error` naming the capability flag that says so.

// The FMI constants keep the standard's spelling, also in patterns.
#![allow(non_upper_case_globals)]

use std::ffi::{CStr, CString};
use std::panic::catch_unwind;

use crate::abi::fmi2OK;
use crate::abi3::*;
use crate::call::{arrays, call_as, check_set, text, variable, Instance, Refusal, Version};
use crate::instance::{
    check_n_values, do_step_as, free_instance_as, get_real_as, set_debug_logging_as, set_real_as,
    setup, StepOutputs,
};
use crate::logging::Logger;
use crate::machine::{mask, MachineState};
use crate::variables::{Value, VarType};
use crate::Model;

pub use crate::call::TIME_VALUE_REFERENCE;

const V3: Version = Version::Fmi3;

/// `fmi3InstantiateCoSimulation`: a new instance, or NULL with the reason logged (when a
/// `logMessage` is given).
///
/// # Safety
/// Strings NULL or NUL-terminated; the callbacks NULL or valid for the instance's lifetime.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    instantiation_token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required_intermediate_variables: *const fmi3ValueReference,
    n_required_intermediate_variables: usize,
    instance_environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let result = catch_unwind(|| {
        let name = if instance_name.is_null() {
            CString::default()
        } else {
            // SAFETY: NUL-terminated per the contract.
            unsafe { CStr::from_ptr(instance_name) }.to_owned()
        };
        let logger = Logger::new_fmi3(log_message, instance_environment, name.clone(), logging_on);
        let refuse = |message: String| {
            logger.log_status(
                fmi3Error,
                &format!("fmi3InstantiateCoSimulation: {message}"),
            );
            std::ptr::null_mut()
        };
        if name.is_empty() {
            return refuse("instanceName must be a non-empty string".into());
        }
        // SAFETY: NULL or NUL-terminated per the contract.
        let given = unsafe { text(instantiation_token) };
        if instantiation_token.is_null() || given != M::GUID {
            return refuse(format!(
                "instantiationToken mismatch: got \"{given}\", this binary is \"{}\"",
                M::GUID
            ));
        }
        if event_mode_used {
            return refuse(
                "eventModeUsed = true is not supported: the model description declares hasEventMode=\"false\""
                    .into(),
            );
        }
        if n_required_intermediate_variables > 0 {
            return refuse(format!(
                "nRequiredIntermediateVariables = {n_required_intermediate_variables} is out of range: allowed 0 (providesIntermediateUpdate=\"false\")"
            ));
        }
        let inst = Box::new(Instance::<M>::new(V3, logger));
        Box::into_raw(inst) as fmi3Instance
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi3InstantiateModelExchange` / `fmi3InstantiateScheduledExecution`: not provided (the
/// description declares Co-Simulation only), so NULL with the reason logged.
///
/// # Safety
/// `instance_name` NULL or NUL-terminated; `log_message` NULL or valid.
pub unsafe fn instantiate_other<M: Model>(
    function: &'static str,
    instance_name: fmi3String,
    instance_environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = catch_unwind(|| {
        // SAFETY: NULL or NUL-terminated per the contract.
        let name = CString::new(unsafe { text(instance_name) }).unwrap_or_default();
        Logger::new_fmi3(log_message, instance_environment, name, false).log_status(
            fmi3Error,
            &format!("{function}: not supported: this FMU implements Co-Simulation only"),
        );
    });
    std::ptr::null_mut()
}

/// `fmi3FreeInstance` (accepted in every state; frees the FMU states the importer did not).
///
/// # Safety
/// `c` NULL or from [`instantiate_co_simulation`]; not used afterwards.
pub unsafe fn free_instance<M: Model>(c: fmi3Instance) {
    unsafe { free_instance_as::<M>(V3, c) }
}

/// `fmi3SetDebugLogging`.
///
/// # Safety
/// `categories` NULL or `n` valid strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    unsafe { set_debug_logging_as::<M>((V3, "fmi3SetDebugLogging"), c, logging_on, n, categories) }
}

/// `fmi3EnterInitializationMode`: the experiment (FMI 2's `fmi2SetupExperiment`) and the
/// switch to initialization mode in one call.
///
/// # Safety
/// `c` as for [`call_as`].
pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    unsafe {
        call_as::<M>(
            V3,
            c,
            "fmi3EnterInitializationMode",
            mask::INSTANTIATED,
            || {
                format!("toleranceDefined={tolerance_defined}, tolerance={tolerance}, startTime={start_time}, stopTimeDefined={stop_time_defined}, stopTime={stop_time}")
            },
            |inst| {
                setup(
                    inst,
                    tolerance_defined,
                    tolerance,
                    start_time,
                    stop_time_defined.then_some(stop_time),
                )?;
                inst.machine = MachineState::InitializationMode;
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi3ExitInitializationMode`: validates the whole configuration; then step mode
/// ([`Instance::leave_initialization`], as in FMI 2).
///
/// # Safety
/// `c` as for [`call_as`].
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    let name = "fmi3ExitInitializationMode";
    unsafe {
        call_as::<M>(
            V3,
            c,
            name,
            mask::INITIALIZATION,
            String::new,
            Instance::leave_initialization,
        )
    }
}

/// `fmi3Terminate`.
///
/// # Safety
/// `c` as for [`call_as`].
pub unsafe fn terminate<M: Model>(c: fmi3Instance) -> fmi3Status {
    let name = "fmi3Terminate";
    unsafe {
        call_as::<M>(
            V3,
            c,
            name,
            mask::TERMINATE,
            String::new,
            Instance::terminate,
        )
    }
}

/// `fmi3Reset`: start values, time zero, internal state at rest, state `instantiated`.
///
/// # Safety
/// `c` as for [`call_as`].
pub unsafe fn reset<M: Model>(c: fmi3Instance) -> fmi3Status {
    unsafe {
        call_as::<M>(
            V3,
            c,
            "fmi3Reset",
            mask::ANY_BUT_FATAL,
            String::new,
            Instance::reset_call,
        )
    }
}

/// `fmi3GetFloat64`: the table's Real rows through the bulk path, and `time`.
///
/// # Safety
/// `vr` NULL or `nvr` elements; `values` NULL or `n_values` elements.
pub unsafe fn get_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        get_real_as::<M>(
            (V3, "fmi3GetFloat64"),
            c,
            vr,
            nvr,
            values,
            (Some(n_values), Some(TIME_VALUE_REFERENCE)),
        )
    }
}

/// `fmi3SetFloat64`: all values checked (type, causality and variability against the state,
/// range) before any is applied.
///
/// # Safety
/// `vr` NULL or `nvr` elements; `values` NULL or `n_values` elements.
pub unsafe fn set_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    unsafe { set_real_as::<M>((V3, "fmi3SetFloat64"), c, vr, nvr, values, Some(n_values)) }
}

/// `fmi3GetInt32`.
///
/// # Safety
/// `vr` NULL or `nvr` elements; `values` NULL or `n_values` elements.
pub unsafe fn get_int32<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        call_as::<M>(
            V3,
            c,
            "fmi3GetInt32",
            mask::GET,
            || format!("nValueReferences={nvr}"),
            |inst| {
                check_n_values(nvr, Some(n_values))?;
                let (vrs, out) = arrays(vr, nvr, values as *const fmi3Int32)?;
                let out = out as *mut fmi3Int32;
                if nvr > 0 {
                    inst.model.update_outputs().map_err(Refusal::error)?;
                }
                for (i, &r) in vrs.iter().enumerate() {
                    let Value::Integer { get, .. } = &variable::<M>(r, VarType::Integer)?.value
                    else {
                        unreachable!("type checked by `variable`")
                    };
                    *out.add(i) = get(&inst.model);
                }
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi3SetInt32`: all values checked before any is applied.
///
/// # Safety
/// `vr` NULL or `nvr` elements; `values` NULL or `n_values` elements.
pub unsafe fn set_int32<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        call_as::<M>(
            V3,
            c,
            "fmi3SetInt32",
            mask::SET,
            || format!("nValueReferences={nvr}"),
            |inst| {
                check_n_values(nvr, Some(n_values))?;
                let (vrs, values) = arrays(vr, nvr, values)?;
                for (i, &r) in vrs.iter().enumerate() {
                    let v = *values.add(i);
                    check_set::<M>((inst.version, inst.machine), r, VarType::Integer, |val| {
                        match val {
                            Value::Integer { range, .. } if !range.contains(v) => {
                                Some(format!("{v}"))
                            }
                            _ => None,
                        }
                    })?;
                }
                for (i, &r) in vrs.iter().enumerate() {
                    if let Value::Integer { set: Some(set), .. } = &M::variables()[r as usize].value
                    {
                        set(&mut inst.model, *values.add(i));
                    }
                }
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi3GetBoolean`.
///
/// # Safety
/// `vr` NULL or `nvr` elements; `values` NULL or `n_values` elements.
pub unsafe fn get_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        call_as::<M>(
            V3,
            c,
            "fmi3GetBoolean",
            mask::GET,
            || format!("nValueReferences={nvr}"),
            |inst| {
                check_n_values(nvr, Some(n_values))?;
                let (vrs, out) = arrays(vr, nvr, values as *const fmi3Boolean)?;
                let out = out as *mut fmi3Boolean;
                if nvr > 0 {
                    inst.model.update_outputs().map_err(Refusal::error)?;
                }
                for (i, &r) in vrs.iter().enumerate() {
                    let Value::Boolean { get, .. } = &variable::<M>(r, VarType::Boolean)?.value
                    else {
                        unreachable!("type checked by `variable`")
                    };
                    *out.add(i) = get(&inst.model);
                }
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi3SetBoolean`: all values checked before any is applied; each byte must be 0 or 1 (it
/// is read as a byte, so another value is refused rather than undefined behaviour).
///
/// # Safety
/// `vr` NULL or `nvr` elements; `values` NULL or `n_values` elements.
pub unsafe fn set_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    let bytes = values as *const u8;
    unsafe {
        call_as::<M>(
            V3,
            c,
            "fmi3SetBoolean",
            mask::SET,
            || format!("nValueReferences={nvr}"),
            |inst| {
                check_n_values(nvr, Some(n_values))?;
                let (vrs, bytes) = arrays(vr, nvr, bytes)?;
                for (i, &r) in vrs.iter().enumerate() {
                    let v = *bytes.add(i);
                    check_set::<M>((inst.version, inst.machine), r, VarType::Boolean, |_| {
                        (v > 1).then(|| format!("{v} (as a byte)"))
                    })?;
                }
                for (i, &r) in vrs.iter().enumerate() {
                    if let Value::Boolean { set: Some(set), .. } = &M::variables()[r as usize].value
                    {
                        set(&mut inst.model, *bytes.add(i) == 1);
                    }
                }
                Ok(fmi2OK)
            },
        )
    }
}

/// The getters and setters of the FMI 3 types the table has no variable of (Float32, the
/// other integer widths, String, Binary, Clock): an empty call is fine, any value reference is
/// refused with its name and type. `setter`: the state rules of a setter, else of a getter.
///
/// # Safety
/// `vr` NULL or `nvr` elements.
pub unsafe fn absent_type<M: Model>(
    c: fmi3Instance,
    function: &'static str,
    setter: bool,
    (vr, nvr): (*const fmi3ValueReference, usize),
    type_name: &'static str,
) -> fmi3Status {
    let allowed = if setter { mask::SET } else { mask::GET };
    unsafe {
        call_as::<M>(
            V3,
            c,
            function,
            allowed,
            || format!("nValueReferences={nvr}"),
            |_| {
                let (vrs, _) = arrays(vr, nvr, vr)?;
                let Some(&r) = vrs.first() else {
                    return Ok(fmi2OK);
                };
                let table = M::variables();
                Err(Refusal::error(match table.get(r as usize) {
                Some(var) => format!(
                    "value reference {r} is `{}` of type {}, not {type_name}: this FMU has Float64, Int32 and Boolean variables only",
                    var.name,
                    fmi3_type_name(var.value.var_type())
                ),
                None if r == TIME_VALUE_REFERENCE => format!(
                    "value reference {r} is `time` of type Float64, not {type_name}"
                ),
                None => format!(
                    "unknown value reference {r}: allowed 0..={} and {TIME_VALUE_REFERENCE} (time)",
                    table.len() - 1
                ),
            }))
            },
        )
    }
}

/// The FMI 3 name of a table type.
pub fn fmi3_type_name(ty: VarType) -> &'static str {
    match ty {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

/// A function this FMU does not provide: `fmi3Error` with `reason` (the capability flag of the
/// model description that says so), in any state but fatal.
///
/// # Safety
/// `c` as for [`call_as`].
pub unsafe fn unsupported<M: Model>(
    c: fmi3Instance,
    function: &'static str,
    reason: &'static str,
) -> fmi3Status {
    unsafe {
        call_as::<M>(V3, c, function, mask::ANY_BUT_FATAL, String::new, |_| {
            Err(Refusal::error(format!("not supported: {reason}")))
        })
    }
}

/// `fmi3EnterStepMode`: only after event mode, which this FMU has not (`hasEventMode="false"`):
/// after `fmi3ExitInitializationMode` the instance is in step mode already.
///
/// # Safety
/// `c` as for [`call_as`].
pub unsafe fn enter_step_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    unsafe { call_as::<M>(V3, c, "fmi3EnterStepMode", 0, String::new, |_| Ok(fmi2OK)) }
}

/// `fmi3DoStep`: one synchronous step from `t` to `t + h`, always complete.
///
/// # Safety
/// `c` as for [`call_as`]; the out-arguments NULL or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    no_set_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    unsafe {
        do_step_as::<M>(
            (V3, "fmi3DoStep"),
            c,
            t,
            h,
            no_set_prior as i32,
            Some(StepOutputs {
                event_handling_needed,
                terminate_simulation,
                early_return,
                last_successful_time,
            }),
        )
    }
}

crate::fmu_state::fmu_state_functions!(
    V3, fmi3Instance, fmi3Status, fmi3FMUState, fmi3Byte;
    "fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState", "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState", "fmi3DeserializeFMUState"
);
