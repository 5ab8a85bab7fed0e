//! The FMI 2.0 Co-Simulation functions, generic over the [`Model`]: each translates its C
//! arguments and runs inside the version-free guard [`call`](crate::call::call) (see there for
//! the checks every function makes).
//!
//! Nothing on the `fmi2SetReal` / `fmi2DoStep` / `fmi2GetReal` path allocates unless a message
//! is logged.

// The FMI constants keep the standard's spelling, also in patterns.
#![allow(non_upper_case_globals)]

use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::abi::*;
use crate::call::{
    arrays, call, call_as, check_set, is_live, log_through, text, variable, CallResult, Instance,
    Refusal, Version,
};
use crate::logging::{Logger, CALLS};
use crate::machine::{mask, MachineState};
use crate::variables::{Value, VarType};
use crate::Model;

pub use crate::dispatch::{check_real_blocks, check_real_blocks_match_rows};

/// `fmi2Instantiate`.
///
/// # Safety
/// Strings NULL or NUL-terminated; `functions` NULL or valid.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let result = catch_unwind(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: checked non-NULL; the importer keeps it valid for this call.
        let f = unsafe { *functions };
        let name = if instance_name.is_null() {
            CString::default()
        } else {
            // SAFETY: NUL-terminated per the contract.
            unsafe { CStr::from_ptr(instance_name) }.to_owned()
        };
        let logger = Logger::new(
            f.logger,
            f.componentEnvironment,
            name.clone(),
            logging_on != 0,
        );
        let refuse = |message: String| {
            logger.log_status(fmi2Error, &format!("fmi2Instantiate: {message}"));
            std::ptr::null_mut()
        };
        if f.logger.is_none() {
            return std::ptr::null_mut();
        }
        // allocateMemory and freeMemory may be NULL: the model description declares
        // canNotUseMemoryManagementFunctions="true", and then FMI 2.0.4 §2.1.5 has the FMU
        // ignore them (it never calls them).
        if name.is_empty() {
            return refuse("instanceName must be a non-empty string".into());
        }
        if fmu_type != fmi2CoSimulation {
            return refuse(format!(
                "fmuType {fmu_type} is not supported: this FMU implements Co-Simulation only (fmi2CoSimulation = 1)"
            ));
        }
        // SAFETY: NULL or NUL-terminated per the contract.
        let given = unsafe { text(guid) };
        if guid.is_null() || given != M::GUID {
            return refuse(format!(
                "GUID mismatch: got \"{given}\", this binary is \"{}\"",
                M::GUID
            ));
        }
        let inst = Box::new(Instance::<M>::new(Version::Fmi2, logger));
        Box::into_raw(inst) as fmi2Component
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance` (accepted in every state, fatal included, so nothing leaks). Frees the
/// FMU states of this instance the importer did not free.
///
/// # Safety
/// `c` NULL or from [`instantiate`]; not used afterwards.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    // SAFETY: forwarded contract.
    unsafe { free_instance_as::<M>(Version::Fmi2, c) }
}

/// `fmi2FreeInstance` / `fmi3FreeInstance` for an instance of `version`.
///
/// # Safety
/// As for [`free_instance`].
pub(crate) unsafe fn free_instance_as<M: Model>(version: Version, c: fmi2Component) {
    let p = c as *mut Instance<M>;
    // SAFETY: per the contract.
    if !unsafe { is_live(p, version) } {
        return;
    }
    // SAFETY: live; a call from the logger of a running call of this instance is refused
    // (freeing the instance under that call would leave it with a dangling pointer).
    if unsafe { &(*p).busy }.replace(true) {
        return;
    }
    // SAFETY: live, no `&mut` alive.
    unsafe {
        log_through(p, |logger| {
            if logger.enabled(CALLS) {
                logger.log(
                    fmi2OK,
                    CALLS,
                    &format!("{}FreeInstance()", version.prefix()),
                );
            }
        })
    };
    // SAFETY: allocated by Box in `instantiate`; the magic is cleared first so a second free
    // of a pointer the allocator has not reused yet is refused.
    unsafe { std::ptr::addr_of_mut!((*p).magic).write(0) };
    let boxed = unsafe { Box::from_raw(p) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// `categories` NULL or `n` valid strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        set_debug_logging_as::<M>(
            (Version::Fmi2, "fmi2SetDebugLogging"),
            c,
            logging_on != 0,
            n,
            categories,
        )
    }
}

/// `fmi2SetDebugLogging` / `fmi3SetDebugLogging`.
///
/// # Safety
/// `categories` NULL or `n` valid strings.
pub(crate) unsafe fn set_debug_logging_as<M: Model>(
    (version, function): (Version, &'static str),
    c: fmi2Component,
    logging_on: bool,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call_as::<M>(
            version,
            c,
            function,
            mask::ANY_BUT_FATAL,
            || format!("loggingOn={logging_on}, nCategories={n}"),
            |inst| {
                if n > 0 && categories.is_null() {
                    return Err(Refusal::error(format!(
                        "categories[] is NULL with nCategories = {n}"
                    )));
                }
                let list: &[fmi2String] = if n == 0 {
                    &[]
                } else {
                    std::slice::from_raw_parts(categories, n)
                };
                let mut names = Vec::with_capacity(n);
                for (i, &p) in list.iter().enumerate() {
                    if p.is_null() {
                        return Err(Refusal::error(format!("categories[{i}] is NULL")));
                    }
                    names.push(CStr::from_ptr(p));
                }
                inst.logger
                    .set_debug_logging(logging_on, &names)
                    .map_err(Refusal::error)?;
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2SetupExperiment`: the start time, and the stop time no step may pass when it is
/// defined. A defined tolerance must be positive and finite (the model has no error control to
/// use it for).
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2SetupExperiment",
            mask::INSTANTIATED,
            || {
                format!("toleranceDefined={tolerance_defined}, tolerance={tolerance}, startTime={start_time}, stopTimeDefined={stop_time_defined}, stopTime={stop_time}")
            },
            |inst| {
                setup(
                    inst,
                    tolerance_defined != 0,
                    tolerance,
                    start_time,
                    (stop_time_defined != 0).then_some(stop_time),
                )?;
                Ok(fmi2OK)
            },
        )
    }
}

/// The experiment of `fmi2SetupExperiment` / `fmi3EnterInitializationMode`: the start time, and
/// the stop time no step may pass when it is defined. A defined tolerance must be positive and
/// finite (the model has no error control to use it for).
pub(crate) fn setup<M: Model>(
    inst: &mut Instance<M>,
    tolerance_defined: bool,
    tolerance: f64,
    start_time: f64,
    stop_time: Option<f64>,
) -> Result<(), Refusal> {
    if !start_time.is_finite() {
        return Err(Refusal::error(format!(
            "startTime = {start_time} is out of range: allowed (-inf, inf), finite"
        )));
    }
    if let Some(stop_time) = stop_time.filter(|s| !(s.is_finite() && *s >= start_time)) {
        return Err(Refusal::error(format!(
            "stopTime = {stop_time} is out of range: allowed [startTime = {start_time}, inf), finite"
        )));
    }
    if tolerance_defined && !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(Refusal::error(format!(
            "tolerance = {tolerance} is out of range: allowed (0, inf), finite"
        )));
    }
    inst.start_time = start_time;
    inst.time = start_time;
    inst.stop_time = stop_time;
    inst.model.set_start_time(start_time);
    Ok(())
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2EnterInitializationMode",
            mask::INSTANTIATED,
            String::new,
            |inst| {
                inst.machine = MachineState::InitializationMode;
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2ExitInitializationMode`: validates the whole configuration
/// ([`Instance::leave_initialization`]).
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    let name = "fmi2ExitInitializationMode";
    unsafe {
        call::<M>(
            c,
            name,
            mask::INITIALIZATION,
            String::new,
            Instance::leave_initialization,
        )
    }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2Terminate",
            mask::TERMINATE,
            String::new,
            Instance::terminate,
        )
    }
}

/// `fmi2Reset`: start values, time zero, internal state at rest, state `instantiated`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2Reset",
            mask::ANY_BUT_FATAL,
            String::new,
            Instance::reset_call,
        )
    }
}

macro_rules! getter {
    ($(#[$doc:meta])* $fn_name:ident, $fmi:literal, $c_ty:ty, $var_ty:ident, |$get:ident, $m:ident| $read:expr) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `vr` and `value` NULL or pointing to `nvr` elements.
        pub unsafe fn $fn_name<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $c_ty,
        ) -> fmi2Status {
            unsafe {
                call::<M>(c, $fmi, mask::GET, || format!("nvr={nvr}"), |inst| {
                    let (vrs, out) = arrays(vr, nvr, value as *const $c_ty)?;
                    let out = out as *mut $c_ty;
                    if nvr > 0 {
                        inst.model.update_outputs().map_err(Refusal::error)?;
                    }
                    for (i, &r) in vrs.iter().enumerate() {
                        let var = variable::<M>(r, VarType::$var_ty)?;
                        let v = match &var.value {
                            Value::$var_ty { get: $get, .. } => {
                                let $m = &inst.model;
                                $read
                            }
                            _ => unreachable!("type checked by `variable`"),
                        };
                        *out.add(i) = v;
                    }
                    Ok(fmi2OK)
                })
            }
        }
    };
}

getter!(
    /// `fmi2GetInteger`.
    get_integer, "fmi2GetInteger", fmi2Integer, Integer, |get, m| get(m));
getter!(
    /// `fmi2GetBoolean`.
    get_boolean, "fmi2GetBoolean", fmi2Boolean, Boolean, |get, m| if get(m) { fmi2True } else { fmi2False });

/// `fmi2GetString` (the model has no String variable: any value reference is refused).
///
/// # Safety
/// `vr` and `value` NULL or pointing to `nvr` elements.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2GetString",
            mask::GET,
            || format!("nvr={nvr}"),
            |_| {
                let (vrs, _) = arrays(vr, nvr, value as *const fmi2String)?;
                for &r in vrs {
                    variable::<M>(r, VarType::String)?;
                }
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2SetReal`: all values are checked before any is applied.
///
/// A call made of ascending, contiguous runs each inside a settable [`RealBlock`](crate::RealBlock)
/// (a host's per-step call) is checked and stored in one fused pass (`set_whole_block`); any
/// other call, and any such call it does not accept, takes the general path below.
///
/// One validation pass over the arrays against the precomputed dispatch (a contiguous run of
/// value references inside a [`RealBlock`](crate::RealBlock) checked as one slice against the precomputed bounds),
/// then one pass that applies them (such a run as one copy). Only when the validation pass
/// finds a value it does not accept does the full check run from the start, in order, so the
/// refusal and its message are those of [`check_set`] for the first offending value; nothing
/// is applied then.
///
/// # Safety
/// `vr` and `value` NULL or pointing to `nvr` elements.
pub(crate) unsafe fn set_real_as<M: Model>(
    (version, function): (Version, &'static str),
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
    n_values: Option<usize>,
) -> fmi2Status {
    unsafe {
        call_as::<M>(
            version,
            c,
            function,
            mask::SET,
            || format!("nvr={nvr}"),
            |inst| {
                check_n_values(nvr, n_values)?;
                let (vrs, values) = arrays(vr, nvr, value)?;
                if version == Version::Fmi3 && vrs.contains(&crate::call::TIME_VALUE_REFERENCE) {
                    return Err(Refusal::error(format!(
                        "`time` (value reference {}) is the independent variable and cannot be set",
                        crate::call::TIME_VALUE_REFERENCE
                    )));
                }
                let values: &[fmi2Real] = if nvr == 0 {
                    &[]
                } else {
                    std::slice::from_raw_parts(values, nvr)
                };
                let before_stepping = matches!(
                    inst.machine,
                    MachineState::Instantiated | MachineState::InitializationMode
                );
                if inst
                    .reals
                    .set_whole_block(&mut inst.model, vrs, values, before_stepping)
                {
                    return Ok(fmi2OK);
                }
                let dispatch = &inst.reals;
                let Some(runs) = dispatch.check(vrs, values, before_stepping) else {
                    for (&r, &v) in vrs.iter().zip(values) {
                        check_set::<M>((inst.version, inst.machine), r, VarType::Real, |val| {
                            match val {
                                Value::Real { range, .. } if !range.contains(v) => {
                                    Some(format!("{v}"))
                                }
                                _ => None,
                            }
                        })?;
                    }
                    // The fast check and the full one disagree: a bug of this layer, not of
                    // the importer. Refuse rather than apply an unchecked value.
                    return Err(Refusal::error(
                        format!("internal error: the value check of {function} is inconsistent; nothing of this call was applied"),
                    ));
                };
                dispatch.apply_runs(&mut inst.model, vrs, values, &runs);
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2GetReal`: a call that is one contiguous run inside a block is one copy
/// (`get_whole_block`); otherwise one validation pass (every reference a Real variable), then one pass that
/// reads (a contiguous run inside a [`RealBlock`](crate::RealBlock) as one copy); a refused reference is named by
/// the same check as the other getters.
///
/// # Safety
/// `vr` and `value` NULL or pointing to `nvr` elements.
pub(crate) unsafe fn get_real_as<M: Model>(
    (version, function): (Version, &'static str),
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
    (n_values, time_vr): (Option<usize>, Option<fmi2ValueReference>),
) -> fmi2Status {
    unsafe {
        call_as::<M>(
            version,
            c,
            function,
            mask::GET,
            || format!("nvr={nvr}"),
            |inst| {
                check_n_values(nvr, n_values)?;
                let (vrs, out) = arrays(vr, nvr, value as *const fmi2Real)?;
                let out = out as *mut fmi2Real;
                if nvr == 0 {
                    return Ok(fmi2OK);
                }
                inst.model.update_outputs().map_err(Refusal::error)?;
                {
                    let out = std::slice::from_raw_parts_mut(out, nvr);
                    if inst.reals.get_whole_block(&inst.model, vrs, out) {
                        return Ok(fmi2OK);
                    }
                }
                if let Some(time_vr) = time_vr.filter(|t| vrs.contains(t)) {
                    let out = std::slice::from_raw_parts_mut(out, nvr);
                    for (o, &r) in out.iter_mut().zip(vrs) {
                        *o = if r == time_vr {
                            inst.time
                        } else {
                            match &variable::<M>(r, VarType::Real)?.value {
                                Value::Real { get, .. } => get(&inst.model),
                                _ => unreachable!("type checked by `variable`"),
                            }
                        };
                    }
                    return Ok(fmi2OK);
                }
                if !inst.reals.all_real(vrs) {
                    for &r in vrs {
                        variable::<M>(r, VarType::Real)?;
                    }
                    return Err(Refusal::error(format!(
                        "internal error: the reference check of {function} is inconsistent"
                    )));
                }
                let out = std::slice::from_raw_parts_mut(out, nvr);
                inst.reals.read(&inst.model, vrs, out);
                Ok(fmi2OK)
            },
        )
    }
}

/// The body of `fmi2SetInteger` / `fmi2SetBoolean`, generic over the C value type: every value
/// is checked (type, settable in this state, `refused` for its range) before any is applied with
/// `apply`.
///
/// # Safety
/// `vr` and `value` NULL or pointing to `nvr` elements.
unsafe fn set_checked<M: Model, C: Copy>(
    c: fmi2Component,
    function: &'static str,
    ty: VarType,
    (vr, nvr, value): (*const fmi2ValueReference, usize, *const C),
    refused: impl Fn(&Value<M>, C) -> Option<String>,
    apply: impl Fn(&Value<M>, &mut M, C),
) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            function,
            mask::SET,
            || format!("nvr={nvr}"),
            |inst| {
                let (vrs, values) = arrays(vr, nvr, value)?;
                for (i, &r) in vrs.iter().enumerate() {
                    let v = *values.add(i);
                    check_set::<M>((inst.version, inst.machine), r, ty, |val| refused(val, v))?;
                }
                for (i, &r) in vrs.iter().enumerate() {
                    apply(
                        &M::variables()[r as usize].value,
                        &mut inst.model,
                        *values.add(i),
                    );
                }
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2SetInteger`: all values are checked before any is applied.
///
/// # Safety
/// `vr` and `value` NULL or pointing to `nvr` elements.
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        set_checked::<M, fmi2Integer>(
            c,
            "fmi2SetInteger",
            VarType::Integer,
            (vr, nvr, value),
            |val, v| match val {
                Value::Integer { range, .. } if !range.contains(v) => Some(format!("{v}")),
                _ => None,
            },
            |val, model, v| {
                if let Value::Integer { set: Some(set), .. } = val {
                    set(model, v);
                }
            },
        )
    }
}

/// `fmi2SetBoolean`: all values are checked before any is applied; only 0 and 1 are booleans.
///
/// # Safety
/// `vr` and `value` NULL or pointing to `nvr` elements.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        set_checked::<M, fmi2Boolean>(
            c,
            "fmi2SetBoolean",
            VarType::Boolean,
            (vr, nvr, value),
            |_, v| (v != fmi2True && v != fmi2False).then(|| format!("{v}")),
            |val, model, v| {
                if let Value::Boolean { set: Some(set), .. } = val {
                    set(model, v == fmi2True);
                }
            },
        )
    }
}

/// `fmi2SetString` (the model has no String variable: any value reference is refused).
///
/// # Safety
/// `vr` and `value` NULL or pointing to `nvr` elements.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2SetString",
            mask::SET,
            || format!("nvr={nvr}"),
            |_| {
                let (vrs, _) = arrays(vr, nvr, value)?;
                for &r in vrs {
                    variable::<M>(r, VarType::String)?;
                }
                Ok(fmi2OK)
            },
        )
    }
}

/// The out-arguments of `fmi3DoStep`: `eventHandlingNeeded`, `terminateSimulation`,
/// `earlyReturn`, `lastSuccessfulTime`.
pub(crate) struct StepOutputs {
    pub event_handling_needed: *mut bool,
    pub terminate_simulation: *mut bool,
    pub early_return: *mut bool,
    pub last_successful_time: *mut f64,
}

impl StepOutputs {
    /// Refuses a NULL out-argument, naming it.
    fn check(&self) -> Result<(), Refusal> {
        for (null, name) in [
            (self.event_handling_needed.is_null(), "eventHandlingNeeded"),
            (self.terminate_simulation.is_null(), "terminateSimulation"),
            (self.early_return.is_null(), "earlyReturn"),
            (self.last_successful_time.is_null(), "lastSuccessfulTime"),
        ] {
            if null {
                return Err(Refusal::error(format!("{name} is NULL")));
            }
        }
        Ok(())
    }

    /// After a complete step to `end`: no event, no request to stop, no early return.
    ///
    /// # Safety
    /// The pointers passed [`StepOutputs::check`] and are writable.
    unsafe fn write(&self, end: f64) {
        unsafe {
            *self.event_handling_needed = false;
            *self.terminate_simulation = false;
            *self.early_return = false;
            *self.last_successful_time = end;
        }
    }
}

/// Refuses `nValues` of an FMI 3 array function that is not `nvr` (every variable here is a
/// scalar); FMI 2 has no `nValues` (`None`).
#[inline(always)]
pub(crate) fn check_n_values(nvr: usize, n_values: Option<usize>) -> Result<(), Refusal> {
    match n_values {
        Some(n) if n != nvr => Err(Refusal::error(format!(
            "nValues = {n} is out of range: allowed nValueReferences = {nvr} (every variable of this FMU is a scalar)"
        ))),
        _ => Ok(()),
    }
}

/// Relative tolerance on `currentCommunicationPoint` against the end of the previous step, and
/// on the end of a step against `stopTime`: far above the rounding of a sum of steps (1e6 steps
/// of 0.01 s accumulate ~1e-10 relative), far below any real step.
pub const COMMUNICATION_POINT_TOLERANCE: f64 = 1e-9;

/// `fmi2DoStep`: one synchronous step from `t` to `t + h`.
///
/// # Safety
/// `c` as for [`call`].
pub(crate) unsafe fn do_step_as<M: Model>(
    (version, function): (Version, &'static str),
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    no_set_prior: fmi2Boolean,
    outputs: Option<StepOutputs>,
) -> fmi2Status {
    unsafe {
        call_as::<M>(
            version,
            c,
            function,
            mask::DO_STEP,
            || {
                format!("currentCommunicationPoint={t}, communicationStepSize={h}, noSetFMUStatePriorToCurrentPoint={no_set_prior}")
            },
            |inst| {
                if let Some(o) = &outputs {
                    o.check()?;
                }
                if !(h.is_finite() && h > 0.0) {
                    return Err(Refusal::error(format!(
                        "communicationStepSize = {h} is out of range: allowed (0, inf)"
                    )));
                }
                let tolerance = COMMUNICATION_POINT_TOLERANCE * inst.time.abs().max(1.0);
                if !t.is_finite() || (t - inst.time).abs() > tolerance {
                    return Err(Refusal::error(format!(
                        "currentCommunicationPoint = {t} is not the end of the previous step, {} (allowed within {tolerance:e})",
                        inst.time
                    )));
                }
                let end = t + h;
                if !end.is_finite() {
                    return Err(Refusal::error(format!(
                        "currentCommunicationPoint + communicationStepSize = {t} + {h} overflows to {end}: allowed a finite end time"
                    )));
                }
                if let Some(stop) = inst.stop_time {
                    let allowance = COMMUNICATION_POINT_TOLERANCE * stop.abs().max(1.0);
                    if end > stop + allowance {
                        return Err(Refusal::error(format!(
                            "the step would end at {end} s, after stopTime = {stop} s of {} (allowed within {allowance:e} s)",
                            match version {
                                Version::Fmi2 => "fmi2SetupExperiment",
                                Version::Fmi3 => "fmi3EnterInitializationMode",
                            }
                        )));
                    }
                }
                inst.model.do_step(t, h).map_err(Refusal::error)?;
                // The importer's clock is the reference: no drift accumulates between the two.
                inst.time = end;
                if let Some(o) = &outputs {
                    o.write(end);
                }
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2CancelStep`: only valid while a step is pending; steps here are synchronous, so never.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2CancelStep", mask::CANCEL_STEP, String::new, |_| {
            Ok(fmi2OK)
        })
    }
}

fn status_kind_name(kind: fmi2StatusKind) -> Result<&'static str, Refusal> {
    match kind {
        fmi2DoStepStatus => Ok("fmi2DoStepStatus"),
        fmi2PendingStatus => Ok("fmi2PendingStatus"),
        fmi2LastSuccessfulTime => Ok("fmi2LastSuccessfulTime"),
        fmi2Terminated => Ok("fmi2Terminated"),
        _ => Err(Refusal::error(format!(
            "status kind {kind} is out of range: allowed 0..=3"
        ))),
    }
}

fn status_not_available(kind: fmi2StatusKind, function: &str) -> CallResult {
    let name = status_kind_name(kind)?;
    Err(Refusal::discard(format!(
        "{name} is not available through {function}: steps are synchronous (no fmi2Pending), \
         fmi2LastSuccessfulTime is a Real status and fmi2Terminated a Boolean status"
    )))
}

macro_rules! status_getter {
    ($(#[$doc:meta])* $fn_name:ident, $fmi:literal, $c_ty:ty, |$inst:ident, $kind:ident| $body:expr) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `value` NULL or valid.
        pub unsafe fn $fn_name<M: Model>(
            c: fmi2Component,
            $kind: fmi2StatusKind,
            value: *mut $c_ty,
        ) -> fmi2Status {
            unsafe {
                call::<M>(c, $fmi, mask::GET_STATUS, || format!("s={}", $kind), |$inst| {
                    if value.is_null() {
                        return Err(Refusal::error("value is NULL"));
                    }
                    let v: Result<$c_ty, Refusal> = $body;
                    *value = v?;
                    Ok(fmi2OK)
                })
            }
        }
    };
}

status_getter!(
/// `fmi2GetStatus`: no asynchronous step exists, so `fmi2Discard`.
get_status, "fmi2GetStatus", fmi2Status, |_inst, kind| {
    status_not_available(kind, "fmi2GetStatus").map(|_| fmi2OK)
});
status_getter!(
/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` is the end of the last step.
get_real_status, "fmi2GetRealStatus", fmi2Real, |inst, kind| {
    if kind == fmi2LastSuccessfulTime {
        Ok(inst.time)
    } else {
        status_not_available(kind, "fmi2GetRealStatus").map(|_| 0.0)
    }
});
status_getter!(
/// `fmi2GetIntegerStatus`: FMI 2.0 defines no Integer status, so `fmi2Discard`.
get_integer_status, "fmi2GetIntegerStatus", fmi2Integer, |_inst, kind| {
    status_not_available(kind, "fmi2GetIntegerStatus").map(|_| 0)
});
status_getter!(
/// `fmi2GetBooleanStatus`: `fmi2Terminated` is always false (the slave never asks to stop).
get_boolean_status, "fmi2GetBooleanStatus", fmi2Boolean, |_inst, kind| {
    if kind == fmi2Terminated {
        Ok(fmi2False)
    } else {
        status_not_available(kind, "fmi2GetBooleanStatus").map(|_| fmi2False)
    }
});
status_getter!(
/// `fmi2GetStringStatus`: no step is ever pending, so `fmi2Discard`.
get_string_status, "fmi2GetStringStatus", fmi2String, |_inst, kind| {
    status_not_available(kind, "fmi2GetStringStatus").map(|_| std::ptr::null())
});

/// `fmi2GetDirectionalDerivative`: not provided (`providesDirectionalDerivative="false"`).
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn get_directional_derivative<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2GetDirectionalDerivative",
            mask::GET,
            String::new,
            |_| {
                Err(Refusal::error(
                "not supported: the model description declares providesDirectionalDerivative=\"false\"",
            ))
            },
        )
    }
}

/// `fmi2SetRealInputDerivatives`: not supported (`canInterpolateInputs="false"`).
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn set_real_input_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2SetRealInputDerivatives",
            mask::SET_INPUT_DERIVATIVES,
            String::new,
            |_| {
                Err(Refusal::error(
                "not supported: the model description declares canInterpolateInputs=\"false\" (inputs are sampled, not interpolated)",
            ))
            },
        )
    }
}

/// `fmi2GetRealOutputDerivatives`: not supported (`maxOutputDerivativeOrder="0"`).
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn get_real_output_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2GetRealOutputDerivatives",
            mask::GET_OUTPUT_DERIVATIVES,
            String::new,
            |_| {
                Err(Refusal::error(
                    "not supported: the model description declares maxOutputDerivativeOrder=\"0\"",
                ))
            },
        )
    }
}

/// `fmi2SetReal`.
///
/// # Safety
/// As for the FMI 2.0 function: arrays NULL or of the announced lengths.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe { set_real_as::<M>((Version::Fmi2, "fmi2SetReal"), c, vr, nvr, value, None) }
}

/// `fmi2GetReal`.
///
/// # Safety
/// As for the FMI 2.0 function: arrays NULL or of the announced lengths.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        get_real_as::<M>(
            (Version::Fmi2, "fmi2GetReal"),
            c,
            vr,
            nvr,
            value,
            (None, None),
        )
    }
}

/// `fmi2DoStep`.
///
/// # Safety
/// As for the FMI 2.0 function: arrays NULL or of the announced lengths.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    no_set_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe { do_step_as::<M>((Version::Fmi2, "fmi2DoStep"), c, t, h, no_set_prior, None) }
}
