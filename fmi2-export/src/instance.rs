//! One FMU instance and the FMI 2.0 Co-Simulation functions, generic over the [`Model`].
//!
//! Every function (1) refuses a NULL or foreign component, (2) catches panics so nothing unwinds
//! into the importer (a panic makes the instance `fatal`), (3) checks the call against the state
//! machine of FMI 2.0.4 §4.2.4 ("illegal call sequence", `fmi2Error`), (4) checks its
//! arguments. A call that returns `fmi2Error` puts the instance into the `error` state, from
//! which only `fmi2Get*` (diagnostics), the FMU-state functions, `fmi2SetDebugLogging`,
//! `fmi2Reset` and `fmi2FreeInstance` are accepted. `fmi2Discard` (a non-finite input, or
//! status information this FMU cannot give) leaves the instance as it was.
//!
//! Nothing on the `fmi2SetReal` / `fmi2DoStep` / `fmi2GetReal` path allocates unless a message
//! is logged.

// The FMI constants keep the standard's spelling, also in patterns.
#![allow(non_upper_case_globals)]

use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::abi::*;
use super::logging::{Logger, CALLS};
use super::variables::{Causality, Value, VarType, Variability, Variable};
use super::Model;

/// Marks a live instance, so a stale or foreign pointer is refused rather than used.
pub(crate) const INSTANCE_MAGIC: u64 = 0x4654_5354_4132_494e;

/// The states of FMI 2.0.4 §4.2.4 for Co-Simulation (stepInProgress never occurs: steps are
/// synchronous).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum MachineState {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated = 0,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode = 1,
    /// Ready for `fmi2DoStep`.
    StepComplete = 2,
    /// A step returned `fmi2Discard` (not produced by this wrapper, kept for the masks).
    StepFailed = 3,
    /// A step was cancelled (not produced by this wrapper, kept for the masks).
    StepCanceled = 4,
    /// After `fmi2Terminate`.
    Terminated = 5,
    /// A call returned `fmi2Error`.
    Error = 6,
    /// A call returned `fmi2Fatal`.
    Fatal = 7,
}

impl MachineState {
    /// Name used in messages (the standard's spelling).
    pub fn name(self) -> &'static str {
        match self {
            MachineState::Instantiated => "instantiated",
            MachineState::InitializationMode => "initializationMode",
            MachineState::StepComplete => "stepComplete",
            MachineState::StepFailed => "stepFailed",
            MachineState::StepCanceled => "stepCanceled",
            MachineState::Terminated => "terminated",
            MachineState::Error => "error",
            MachineState::Fatal => "fatal",
        }
    }

    /// From its `repr(u8)` code.
    pub fn from_code(code: u8) -> Option<Self> {
        use MachineState::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
            Fatal,
        ]
        .get(code as usize)
        .copied()
    }

    fn bit(self) -> u16 {
        1 << self as u8
    }
}

/// Sets of states in which a function may be called.
pub(crate) mod mask {
    use super::MachineState::*;
    const fn b(s: super::MachineState) -> u16 {
        1 << s as u8
    }
    pub const ANY_BUT_FATAL: u16 = b(Instantiated)
        | b(InitializationMode)
        | b(StepComplete)
        | b(StepFailed)
        | b(StepCanceled)
        | b(Terminated)
        | b(Error);
    pub const INSTANTIATED: u16 = b(Instantiated);
    pub const INITIALIZATION: u16 = b(InitializationMode);
    pub const TERMINATE: u16 = b(StepComplete) | b(StepFailed);
    pub const GET: u16 = b(InitializationMode)
        | b(StepComplete)
        | b(StepFailed)
        | b(StepCanceled)
        | b(Terminated)
        | b(Error);
    pub const SET: u16 = b(Instantiated) | b(InitializationMode) | b(StepComplete);
    pub const SET_INPUT_DERIVATIVES: u16 = SET;
    pub const GET_OUTPUT_DERIVATIVES: u16 =
        b(StepComplete) | b(StepFailed) | b(StepCanceled) | b(Terminated) | b(Error);
    pub const DO_STEP: u16 = b(StepComplete);
    /// Only while an asynchronous step is pending, which never happens here.
    pub const CANCEL_STEP: u16 = 0;
    pub const GET_STATUS: u16 = b(StepComplete) | b(StepFailed) | b(Terminated);
}

/// An FMU instance: the importer's callbacks, the state machine, the time and the model.
pub struct Instance<M: Model> {
    magic: u64,
    pub(crate) logger: Logger,
    pub(crate) machine: MachineState,
    pub(crate) start_time: f64,
    pub(crate) time: f64,
    pub(crate) model: M,
}

/// Why a call was refused: the status to return and the message to log.
pub(crate) struct Refusal {
    pub status: fmi2Status,
    pub message: String,
}

impl Refusal {
    pub fn error(message: impl Into<String>) -> Self {
        Refusal {
            status: fmi2Error,
            message: message.into(),
        }
    }
    pub fn discard(message: impl Into<String>) -> Self {
        Refusal {
            status: fmi2Discard,
            message: message.into(),
        }
    }
}

pub(crate) type CallResult = Result<fmi2Status, Refusal>;

/// The text of a panic payload.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// The instance behind `c`, or None for NULL or a pointer that does not hold a live instance.
///
/// # Safety
/// `c` must be NULL or a pointer returned by [`instantiate`] for the same `M`.
unsafe fn instance_mut<'a, M: Model>(c: fmi2Component) -> Option<&'a mut Instance<M>> {
    let p = c as *mut Instance<M>;
    if p.is_null() {
        return None;
    }
    // SAFETY: per the contract above; the magic catches most stale pointers.
    let inst = unsafe { &mut *p };
    (inst.magic == INSTANCE_MAGIC).then_some(inst)
}

/// Runs `body` for the instance `c` with the checks common to every function.
///
/// # Safety
/// `c` as for [`instance_mut`]; `body` must uphold the safety of the pointers it reads.
pub(crate) unsafe fn call<M: Model>(
    c: fmi2Component,
    function: &'static str,
    allowed: u16,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    let Some(inst) = (unsafe { instance_mut::<M>(c) }) else {
        return fmi2Error;
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        if inst.logger.enabled(CALLS) {
            inst.logger
                .log(fmi2OK, CALLS, &format!("{function}({})", args()));
        }
        if inst.machine.bit() & allowed == 0 {
            return Err(Refusal::error(format!(
                "illegal call sequence: {function} is not allowed in state {}",
                inst.machine.name()
            )));
        }
        body(inst)
    }));
    match outcome {
        Ok(Ok(status)) => status,
        Ok(Err(refusal)) => {
            // The message is logged whatever happens to the state, so catch a panic in a
            // logger as well: nothing may unwind into the importer.
            let _ = catch_unwind(AssertUnwindSafe(|| {
                inst.logger
                    .log_status(refusal.status, &format!("{function}: {}", refusal.message))
            }));
            if refusal.status == fmi2Error && inst.machine != MachineState::Fatal {
                inst.machine = MachineState::Error;
            }
            refusal.status
        }
        Err(payload) => {
            inst.machine = MachineState::Fatal;
            let text = panic_text(payload.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| {
                inst.logger.log_status(
                    fmi2Fatal,
                    &format!("{function}: internal error, the instance is unusable: {text}"),
                )
            }));
            fmi2Fatal
        }
    }
}

/// A C string for messages ("NULL" for a null pointer).
///
/// # Safety
/// `s` is NULL or NUL-terminated.
pub(crate) unsafe fn text(s: *const c_char) -> String {
    if s.is_null() {
        "NULL".to_string()
    } else {
        // SAFETY: per the contract.
        unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned()
    }
}

/// The row of value reference `vr`, checked to be of type `ty`.
fn variable<M: Model>(
    vr: fmi2ValueReference,
    ty: VarType,
) -> Result<&'static Variable<M>, Refusal> {
    let table = M::variables();
    let Some(var) = table.get(vr as usize) else {
        return Err(Refusal::error(format!(
            "unknown value reference {vr}: allowed 0..={}",
            table.len() - 1
        )));
    };
    let actual = var.value.var_type();
    if actual != ty {
        return Err(Refusal::error(format!(
            "value reference {vr} is `{}` of type {}, not {}",
            var.name,
            actual.as_str(),
            ty.as_str()
        )));
    }
    Ok(var)
}

/// Refuses setting `var` in `state` as the standard does (§4.2.4 for CS).
fn check_settable<M: Model>(var: &Variable<M>, state: MachineState) -> Result<(), Refusal> {
    use MachineState::*;
    let allowed = match (var.causality, var.variability) {
        (Causality::Output, _) => {
            return Err(Refusal::error(format!(
                "`{}` is an output and cannot be set",
                var.name
            )))
        }
        (Causality::Parameter, Variability::Fixed) => {
            matches!(state, Instantiated | InitializationMode)
        }
        _ => matches!(state, Instantiated | InitializationMode | StepComplete),
    };
    if allowed {
        Ok(())
    } else {
        Err(Refusal::error(format!(
            "`{}` ({} {}) cannot be set in state {}: fixed parameters may be set only before fmi2ExitInitializationMode",
            var.name,
            var.variability.as_str(),
            var.causality.as_str(),
            state.name()
        )))
    }
}

/// `vr[]` and `value[]` as slices, refusing NULL arrays with `nvr > 0`.
///
/// # Safety
/// Non-NULL pointers must point to `nvr` elements.
unsafe fn arrays<'a, T>(
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
) -> Result<(&'a [fmi2ValueReference], *const T), Refusal> {
    if nvr == 0 {
        return Ok((&[], value));
    }
    if vr.is_null() {
        return Err(Refusal::error(format!("vr[] is NULL with nvr = {nvr}")));
    }
    if value.is_null() {
        return Err(Refusal::error(format!("value[] is NULL with nvr = {nvr}")));
    }
    // SAFETY: per the contract.
    Ok((unsafe { std::slice::from_raw_parts(vr, nvr) }, value))
}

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
        if f.allocateMemory.is_none() || f.freeMemory.is_none() {
            return refuse(
                "the callback functions allocateMemory and freeMemory must not be NULL".into(),
            );
        }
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
        let inst = Box::new(Instance {
            magic: INSTANCE_MAGIC,
            logger,
            machine: MachineState::Instantiated,
            start_time: 0.0,
            time: 0.0,
            model: M::new(),
        });
        Box::into_raw(inst) as fmi2Component
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance` (accepted in every state, fatal included, so nothing leaks).
///
/// # Safety
/// `c` NULL or from [`instantiate`]; not used afterwards.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    // SAFETY: per the contract.
    let Some(inst) = (unsafe { instance_mut::<M>(c) }) else {
        return;
    };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if inst.logger.enabled(CALLS) {
            inst.logger.log(fmi2OK, CALLS, "fmi2FreeInstance()");
        }
    }));
    inst.magic = 0;
    // SAFETY: allocated by Box in `instantiate`, magic cleared so a second free is refused.
    let boxed = unsafe { Box::from_raw(c as *mut Instance<M>) };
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
        call::<M>(
            c,
            "fmi2SetDebugLogging",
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
                    .set_debug_logging(logging_on != 0, &names)
                    .map_err(Refusal::error)?;
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2SetupExperiment`: the start time; tolerance and stop time are accepted and not needed.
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
                if !start_time.is_finite() {
                    return Err(Refusal::error(format!(
                        "startTime = {start_time} is out of range: allowed (-inf, inf), finite"
                    )));
                }
                if stop_time_defined != 0 && !(stop_time.is_finite() && stop_time >= start_time) {
                    return Err(Refusal::error(format!(
                        "stopTime = {stop_time} is out of range: allowed [startTime = {start_time}, inf), finite"
                    )));
                }
                inst.start_time = start_time;
                inst.time = start_time;
                Ok(fmi2OK)
            },
        )
    }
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

/// `fmi2ExitInitializationMode`: validates the whole configuration.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2ExitInitializationMode",
            mask::INITIALIZATION,
            String::new,
            |inst| {
                inst.model.exit_initialization().map_err(Refusal::error)?;
                inst.time = inst.start_time;
                inst.machine = MachineState::StepComplete;
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2Terminate", mask::TERMINATE, String::new, |inst| {
            inst.machine = MachineState::Terminated;
            Ok(fmi2OK)
        })
    }
}

/// `fmi2Reset`: start values, time zero, internal state at rest, state `instantiated`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2Reset", mask::ANY_BUT_FATAL, String::new, |inst| {
            inst.model = M::new();
            inst.start_time = 0.0;
            inst.time = 0.0;
            inst.machine = MachineState::Instantiated;
            Ok(fmi2OK)
        })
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
    /// `fmi2GetReal`.
    get_real, "fmi2GetReal", fmi2Real, Real, |get, m| get(m));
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

/// Checks one value about to be set: type, settable in this state, allowed range.
fn check_set<M: Model>(
    state: MachineState,
    r: fmi2ValueReference,
    ty: VarType,
    in_range: impl FnOnce(&Value<M>) -> Option<String>,
) -> Result<&'static Variable<M>, Refusal> {
    let var = variable::<M>(r, ty)?;
    check_settable(var, state)?;
    if let Some(shown) = in_range(&var.value) {
        let message = format!(
            "`{}` = {shown} is out of range: allowed {}; nothing of this call was applied",
            var.name,
            var.value.allowed()
        );
        // An input sample outside its domain is the master's to handle (the run can go on with
        // the previous sample); a parameter outside its range makes the experiment invalid.
        return Err(if var.causality == Causality::Input {
            Refusal::discard(message)
        } else {
            Refusal::error(message)
        });
    }
    Ok(var)
}

/// Whether `r` is a Real input and `v` within its range: the whole check of an input value in
/// a state that `mask::SET` admits.
#[inline]
fn is_input_in_range<M: Model>(table: &[Variable<M>], r: fmi2ValueReference, v: f64) -> bool {
    match table.get(r as usize) {
        Some(Variable {
            causality: Causality::Input,
            value: Value::Real { range, .. },
            ..
        }) => {
            // Most inputs allow any finite value: then the open/closed ends need no look.
            (range.min == f64::NEG_INFINITY && range.max == f64::INFINITY && v.is_finite())
                || range.contains(v)
        }
        _ => false,
    }
}

/// `fmi2SetReal`: all values are checked before any is applied.
///
/// # Safety
/// `vr` and `value` NULL or pointing to `nvr` elements.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2SetReal",
            mask::SET,
            || format!("nvr={nvr}"),
            |inst| {
                let (vrs, values) = arrays(vr, nvr, value)?;
                let values: &[fmi2Real] = if nvr == 0 {
                    &[]
                } else {
                    std::slice::from_raw_parts(values, nvr)
                };
                let table = M::variables();
                // The per-step case first: a Real input is settable in every state that
                // `mask::SET` admits, so only its range is left to check. From the first value
                // that is anything else on, the full check runs, which names the problem.
                let fast = vrs
                    .iter()
                    .zip(values)
                    .take_while(|&(&r, &v)| is_input_in_range(table, r, v))
                    .count();
                if fast < nvr {
                    for (&r, &v) in vrs[fast..].iter().zip(&values[fast..]) {
                        check_set::<M>(inst.machine, r, VarType::Real, |val| match val {
                            Value::Real { range, .. } if !range.contains(v) => Some(format!("{v}")),
                            _ => None,
                        })?;
                    }
                }
                for (&r, &v) in vrs.iter().zip(values) {
                    if let Value::Real { set: Some(set), .. } = &table[r as usize].value {
                        set(&mut inst.model, v);
                    }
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
        call::<M>(
            c,
            "fmi2SetInteger",
            mask::SET,
            || format!("nvr={nvr}"),
            |inst| {
                let (vrs, values) = arrays(vr, nvr, value)?;
                for (i, &r) in vrs.iter().enumerate() {
                    let v = *values.add(i);
                    check_set::<M>(inst.machine, r, VarType::Integer, |val| match val {
                        Value::Integer { range, .. } if !range.contains(v) => Some(format!("{v}")),
                        _ => None,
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
        call::<M>(
            c,
            "fmi2SetBoolean",
            mask::SET,
            || format!("nvr={nvr}"),
            |inst| {
                let (vrs, values) = arrays(vr, nvr, value)?;
                for (i, &r) in vrs.iter().enumerate() {
                    let v = *values.add(i);
                    check_set::<M>(inst.machine, r, VarType::Boolean, |_| {
                        (v != fmi2True && v != fmi2False).then(|| format!("{v}"))
                    })?;
                }
                for (i, &r) in vrs.iter().enumerate() {
                    if let Value::Boolean { set: Some(set), .. } = &M::variables()[r as usize].value
                    {
                        set(&mut inst.model, *values.add(i) == fmi2True);
                    }
                }
                Ok(fmi2OK)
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

/// Relative tolerance on `currentCommunicationPoint` against the end of the previous step:
/// far above the rounding of a sum of steps (1e6 steps of 0.01 s accumulate ~1e-10 relative),
/// far below any real step.
pub const COMMUNICATION_POINT_TOLERANCE: f64 = 1e-9;

/// `fmi2DoStep`: one synchronous step from `t` to `t + h`.
///
/// # Safety
/// `c` as for [`call`].
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    no_set_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2DoStep",
            mask::DO_STEP,
            || {
                format!("currentCommunicationPoint={t}, communicationStepSize={h}, noSetFMUStatePriorToCurrentPoint={no_set_prior}")
            },
            |inst| {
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
                inst.model.do_step(t, h).map_err(Refusal::error)?;
                // The importer's clock is the reference: no drift accumulates between the two.
                inst.time = t + h;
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
