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

use std::cell::Cell;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::abi::*;
use super::logging::{Logger, CALLS};
use super::state::StateRegistry;
use super::variables::{Causality, RealRange, Value, VarType, Variability, Variable};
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
    /// A call of this instance is running. The importer's logger runs inside calls and may call
    /// back into the FMU: such a nested call is refused before it touches the instance, so no
    /// second `&mut Instance` can ever exist (see [`call`]).
    busy: Cell<bool>,
    pub(crate) logger: Logger,
    pub(crate) machine: MachineState,
    pub(crate) start_time: f64,
    pub(crate) time: f64,
    /// `stopTime` of `fmi2SetupExperiment` when defined: no step may end after it.
    pub(crate) stop_time: Option<f64>,
    pub(crate) model: M,
    /// The Real rows of the table, precomputed for the bulk `fmi2SetReal` / `fmi2GetReal`.
    reals: RealDispatch<M>,
    /// The FMU states this instance handed out and not yet freed; freed with the instance.
    pub(crate) states: StateRegistry<M>,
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

/// Whether `p` is non-NULL and holds a live instance, read through the raw pointer (no
/// reference is made).
///
/// # Safety
/// `p` must be NULL or a pointer returned by [`instantiate`] for the same `M` and not yet freed.
/// The magic number is a diagnostic for an importer that breaks this contract (FMI 2.0.4 §2.1.5
/// forbids using a freed component), not a guarantee: reading a freed allocation is itself
/// undefined behaviour.
unsafe fn is_live<M: Model>(p: *mut Instance<M>) -> bool {
    // SAFETY: per the contract.
    !p.is_null() && unsafe { std::ptr::addr_of!((*p).magic).read() } == INSTANCE_MAGIC
}

/// Logs through the instance's logger with only a shared reference to the logger alive, and
/// catches a panic of the importer's code (nothing may unwind into the importer).
///
/// # Safety
/// `p` is live and no `&mut Instance` exists during the call.
unsafe fn log_through<M: Model>(p: *mut Instance<M>, f: impl FnOnce(&Logger)) {
    // SAFETY: per the contract; the reference ends with this function.
    let logger = unsafe { &(*p).logger };
    let _ = catch_unwind(AssertUnwindSafe(|| f(logger)));
}

/// Runs `body` for the instance `c` with the checks common to every function.
///
/// The importer's logger is the only foreign code that runs during a call, and it runs only
/// while no `&mut Instance` is alive (before and after `body`). A call it makes back into this
/// instance finds `busy` set and is refused with `fmi2Error` without touching anything (and
/// without logging, which would call the logger again); calls of other instances are fine.
///
/// # Safety
/// `c` as for [`is_live`]; `body` must uphold the safety of the pointers it reads.
pub(crate) unsafe fn call<M: Model>(
    c: fmi2Component,
    function: &'static str,
    allowed: u16,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    let p = c as *mut Instance<M>;
    // SAFETY: forwarded contract.
    if !unsafe { is_live(p) } {
        return fmi2Error;
    }
    // SAFETY: live; only shared references to `busy` are made while the importer's code runs.
    if unsafe { &(*p).busy }.replace(true) {
        return fmi2Error;
    }
    // SAFETY: live, no `&mut` alive. Whether calls are logged is a flag of ours (no foreign
    // code runs to read it), so the guarded logging is entered only when it logs.
    if unsafe { &(*p).logger }.enabled(CALLS) {
        // SAFETY: as above.
        unsafe {
            log_through(p, |logger| {
                logger.log(fmi2OK, CALLS, &format!("{function}({})", args()));
            })
        };
    }
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: live; the only reference to the instance until this closure returns (a
        // nested call was refused above, the logger does not run in here).
        let inst = unsafe { &mut *p };
        let result = if inst.machine.bit() & allowed == 0 {
            Err(Refusal::error(format!(
                "illegal call sequence: {function} is not allowed in state {}",
                inst.machine.name()
            )))
        } else {
            body(inst)
        };
        if let Err(refusal) = &result {
            if refusal.status == fmi2Error && inst.machine != MachineState::Fatal {
                inst.machine = MachineState::Error;
            }
        }
        result
    }));
    let status = match outcome {
        Ok(Ok(status)) => status,
        Ok(Err(refusal)) => {
            // SAFETY: live, the `&mut` of the body has ended.
            unsafe {
                log_through(p, |logger| {
                    logger.log_status(refusal.status, &format!("{function}: {}", refusal.message))
                })
            };
            refusal.status
        }
        Err(payload) => {
            // SAFETY: live; written through the raw pointer, the body's reference is gone.
            unsafe { std::ptr::addr_of_mut!((*p).machine).write(MachineState::Fatal) };
            let text = panic_text(payload.as_ref());
            // SAFETY: as above.
            unsafe {
                log_through(p, |logger| {
                    logger.log_status(
                        fmi2Fatal,
                        &format!("{function}: internal error, the instance is unusable: {text}"),
                    )
                })
            };
            fmi2Fatal
        }
    };
    // SAFETY: live (a nested fmi2FreeInstance was refused while `busy` was set).
    unsafe { &(*p).busy }.set(false);
    status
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
        let inst = Box::new(Instance {
            magic: INSTANCE_MAGIC,
            busy: Cell::new(false),
            logger,
            machine: MachineState::Instantiated,
            start_time: 0.0,
            time: 0.0,
            stop_time: None,
            model: M::new(),
            reals: RealDispatch::build(),
            states: StateRegistry::default(),
        });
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
    let p = c as *mut Instance<M>;
    // SAFETY: per the contract.
    if !unsafe { is_live(p) } {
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
                logger.log(fmi2OK, CALLS, "fmi2FreeInstance()");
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
                if tolerance_defined != 0 && !(tolerance.is_finite() && tolerance > 0.0) {
                    return Err(Refusal::error(format!(
                        "tolerance = {tolerance} is out of range: allowed (0, inf), finite"
                    )));
                }
                inst.start_time = start_time;
                inst.time = start_time;
                inst.stop_time = (stop_time_defined != 0).then_some(stop_time);
                inst.model.set_start_time(start_time);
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
            inst.stop_time = None;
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

/// When a Real variable may be set, from its causality and variability (FMI 2.0.4 §4.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RealRule {
    /// Not a Real variable, or an output: the full check names the problem.
    Refused,
    /// Input or tunable parameter: in every state `mask::SET` admits.
    AnySetState,
    /// Fixed parameter: only before `fmi2ExitInitializationMode`.
    BeforeStepping,
}

/// One value reference as the bulk Real path needs it: the variable table resolved once per
/// instance into a dense array (no enum match, no row of names and descriptions to walk).
struct RealEntry<M> {
    rule: RealRule,
    /// Index into [`RealDispatch::blocks`] of the block holding this variable, or [`NO_BLOCK`].
    block: u32,
    set: Option<fn(&mut M, f64)>,
    get: Option<fn(&M) -> f64>,
}

impl<M> Clone for RealEntry<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for RealEntry<M> {}

/// [`RealEntry::block`] of a variable in no block.
const NO_BLOCK: u32 = u32::MAX;

/// A [`RealBlock`](crate::RealBlock) of the model that passed the checks of [`RealDispatch::build`]: inside the
/// table, Real rows only, one setting rule for all of them, overlapping no earlier block.
struct BlockEntry<M> {
    first: u32,
    len: u32,
    values: fn(&M) -> &[f64],
    values_mut: Option<fn(&mut M) -> &mut [f64]>,
    changed: fn(&mut M),
}

impl<M> Clone for BlockEntry<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for BlockEntry<M> {}

/// Runs recorded by [`RealDispatch::check`]: enough for the calls a host makes per step (one
/// run per block); a call with more runs is walked twice.
const MAX_RUNS: usize = 8;

/// The runs of one `fmi2SetReal` call: (start in `vr[]`, length), the first [`MAX_RUNS`] of
/// `count`.
struct Runs {
    count: usize,
    runs: [(usize, usize); MAX_RUNS],
}

/// The Real dispatch of a model, by value reference.
pub(crate) struct RealDispatch<M> {
    entries: Box<[RealEntry<M>]>,
    /// Per value reference, the smallest and largest value allowed: open ends moved to the next
    /// float inwards, infinite ends to ±`f64::MAX`, so `lo ≤ v ≤ hi` is exactly
    /// [`RealRange::contains`] (finiteness included; NaN fails both comparisons). Non-Real rows
    /// get an empty interval. Kept apart from the entries so a run of values is checked against
    /// two plain slices (a loop the compiler vectorises).
    lo: Box<[f64]>,
    hi: Box<[f64]>,
    blocks: Box<[BlockEntry<M>]>,
}

/// `lo`, `hi` of [`RealDispatch`] for `range`.
fn closed_bounds(range: &RealRange) -> (f64, f64) {
    let lo = if range.min_open {
        range.min.next_up()
    } else {
        range.min
    };
    let hi = if range.max_open {
        range.max.next_down()
    } else {
        range.max
    };
    (lo.max(-f64::MAX), hi.min(f64::MAX))
}

fn real_rule<M>(var: &Variable<M>) -> RealRule {
    match (&var.value, var.causality, var.variability) {
        (Value::Real { .. }, Causality::Output, _) => RealRule::Refused,
        (Value::Real { .. }, Causality::Parameter, Variability::Fixed) => RealRule::BeforeStepping,
        (Value::Real { .. }, _, _) => RealRule::AnySetState,
        _ => RealRule::Refused,
    }
}

impl<M: Model> RealDispatch<M> {
    fn build() -> Self {
        let table = M::variables();
        let mut entries: Vec<RealEntry<M>> = Vec::with_capacity(table.len());
        let mut lo = Vec::with_capacity(table.len());
        let mut hi = Vec::with_capacity(table.len());
        for var in table {
            let (entry, bounds) = match &var.value {
                Value::Real {
                    range, get, set, ..
                } => (
                    RealEntry {
                        rule: real_rule(var),
                        block: NO_BLOCK,
                        set: *set,
                        get: Some(*get),
                    },
                    closed_bounds(range),
                ),
                _ => (
                    RealEntry {
                        rule: RealRule::Refused,
                        block: NO_BLOCK,
                        set: None,
                        get: None,
                    },
                    (f64::INFINITY, f64::NEG_INFINITY),
                ),
            };
            entries.push(entry);
            lo.push(bounds.0);
            hi.push(bounds.1);
        }
        let mut blocks = Vec::new();
        for b in M::real_blocks() {
            let rows = (b.first as usize)..(b.first as usize).saturating_add(b.len as usize);
            // A block that breaks the rules is not used: its values go through the rows'
            // accessors, which are always right.
            let Some(vars) = table.get(rows.clone()) else {
                continue;
            };
            let Some(first) = vars.first() else {
                continue;
            };
            let rule = real_rule(first);
            let uniform = vars.iter().all(|v| {
                matches!(v.value, Value::Real { .. }) && real_rule(v) == rule && {
                    // A settable block must have somewhere to write, an output block must not.
                    (rule == RealRule::Refused) == b.values_mut.is_none()
                }
            });
            let free = entries[rows.clone()].iter().all(|e| e.block == NO_BLOCK);
            if !(uniform && free) || blocks.len() >= NO_BLOCK as usize {
                continue;
            }
            let index = blocks.len() as u32;
            for e in &mut entries[rows] {
                e.block = index;
            }
            blocks.push(BlockEntry {
                first: b.first,
                len: b.len,
                values: b.values,
                values_mut: b.values_mut,
                changed: b.changed,
            });
        }
        RealDispatch {
            entries: entries.into(),
            lo: lo.into(),
            hi: hi.into(),
            blocks: blocks.into(),
        }
    }

    /// The length of the run of `vrs` starting at its first element that the bulk path takes in
    /// one piece: the ascending, contiguous value references from `vrs[0]` that stay inside
    /// `vrs[0]`'s block; 1 outside blocks. `vrs` is non-empty and `vrs[0]` a valid reference.
    #[inline(always)]
    fn run_len(&self, vrs: &[fmi2ValueReference]) -> usize {
        let r = vrs[0];
        let block = self.entries[r as usize].block;
        let Some(b) = self.blocks.get(block as usize) else {
            return 1;
        };
        let max = ((b.first + b.len - r) as usize).min(vrs.len());
        // The common case, the whole rest of the block in order, in one branch-free pass (the
        // compiler vectorises it); only a broken run is measured value by value.
        let whole = vrs[..max]
            .iter()
            .zip(r..)
            .fold(true, |ok, (&v, expected)| ok & (v == expected));
        if whole {
            return max;
        }
        let mut k = 1;
        while k < max && vrs[k] == r + k as u32 {
            k += 1;
        }
        k
    }

    /// Whether setting `values` at `vrs` passes every check of [`check_set`] in a state that
    /// `mask::SET` admits (`before_stepping`: instantiated or initialization mode).
    #[cfg(test)]
    fn settable(&self, vrs: &[fmi2ValueReference], values: &[f64], before_stepping: bool) -> bool {
        self.check(vrs, values, before_stepping).is_some()
    }

    /// [`RealDispatch::settable`], returning the runs it walked (for
    /// [`RealDispatch::apply_runs`], so the apply pass does not look for them again), `None`
    /// if a value is refused.
    fn check(
        &self,
        vrs: &[fmi2ValueReference],
        values: &[f64],
        before_stepping: bool,
    ) -> Option<Runs> {
        let n = vrs.len().min(values.len());
        let mut runs = Runs {
            count: 0,
            runs: [(0, 0); MAX_RUNS],
        };
        let mut i = 0;
        while i < n {
            let r = vrs[i] as usize;
            let e = self.entries.get(r)?;
            let state_ok = match e.rule {
                RealRule::AnySetState => true,
                RealRule::BeforeStepping => before_stepping,
                RealRule::Refused => false,
            };
            // One rule for a whole block, so the run's first entry speaks for the run.
            let k = self.run_len(&vrs[i..n]);
            let in_range = values[i..i + k]
                .iter()
                .zip(&self.lo[r..r + k])
                .zip(&self.hi[r..r + k])
                .fold(true, |ok, ((&v, &lo), &hi)| ok & (v >= lo) & (v <= hi));
            if !(state_ok && in_range) {
                return None;
            }
            if let Some(slot) = runs.runs.get_mut(runs.count) {
                *slot = (i, k);
            }
            runs.count += 1;
            i += k;
        }
        Some(runs)
    }

    /// Applies values that [`RealDispatch::check`] accepted, along the runs it found.
    fn apply_runs(&self, model: &mut M, vrs: &[fmi2ValueReference], values: &[f64], runs: &Runs) {
        match runs.runs.get(..runs.count) {
            Some(found) => {
                for &(i, k) in found {
                    self.apply_run(model, vrs[i], &values[i..i + k]);
                }
            }
            // More runs than recorded: walk them again.
            None => self.apply(model, vrs, values),
        }
    }

    /// Applies values that [`RealDispatch::check`] accepted: a run inside a block as one copy
    /// (then the block's `changed`), anything else through the rows' setters.
    fn apply(&self, model: &mut M, vrs: &[fmi2ValueReference], values: &[f64]) {
        let n = vrs.len().min(values.len());
        let mut i = 0;
        while i < n {
            let k = self.run_len(&vrs[i..n]);
            self.apply_run(model, vrs[i], &values[i..i + k]);
            i += k;
        }
    }

    /// Applies `src` to the run of value references starting at `r` (a run as
    /// [`RealDispatch::run_len`] finds them).
    #[inline(always)]
    fn apply_run(&self, model: &mut M, r: fmi2ValueReference, src: &[f64]) {
        let k = src.len();
        let block = self.blocks.get(self.entries[r as usize].block as usize);
        let copied = match block {
            Some(b) => match b.values_mut {
                Some(values_mut) => {
                    let start = (r - b.first) as usize;
                    match values_mut(model).get_mut(start..start + k) {
                        Some(dst) => {
                            dst.copy_from_slice(src);
                            (b.changed)(model);
                            true
                        }
                        None => false,
                    }
                }
                None => false,
            },
            None => false,
        };
        if !copied {
            for (j, &v) in src.iter().enumerate() {
                if let Some(set) = self.entries[r as usize + j].set {
                    set(model, v);
                }
            }
        }
    }

    /// The block and place in it of a call whose value references are one ascending,
    /// contiguous run inside a single block (the call a host makes per step for a block), with
    /// the start of the run in the block; `None` for any other call (then the general path
    /// runs, which also names what is wrong).
    #[inline(always)]
    fn whole_block_run(&self, vrs: &[fmi2ValueReference]) -> Option<(&BlockEntry<M>, usize)> {
        let &r = vrs.first()?;
        let b = self
            .blocks
            .get(self.entries.get(r as usize)?.block as usize)?;
        let start = (r - b.first) as usize;
        if vrs.len() > b.len as usize - start {
            return None;
        }
        // Branch-free, so the compiler vectorises it.
        let contiguous = vrs
            .iter()
            .zip(r..)
            .fold(true, |ok, (&v, expected)| ok & (v == expected));
        contiguous.then_some((b, start))
    }

    /// The fused fast path of `fmi2SetReal` for a call made of at most [`MAX_RUNS`] runs, each
    /// ascending and contiguous inside one settable block (a host's per-step call, which may
    /// span several blocks): per run the setting rule once and the range of every value
    /// against the precomputed bounds; only when every run passes, one copy per run into the
    /// model's slice and that block's `changed`. `false` (nothing applied) for any other call
    /// or any refused value: then the general path runs and refuses with its own message.
    #[inline(always)]
    fn set_whole_block(
        &self,
        model: &mut M,
        vrs: &[fmi2ValueReference],
        values: &[f64],
        before_stepping: bool,
    ) -> bool {
        let n = vrs.len();
        if n != values.len() {
            return false;
        }
        // (start in the call, length, block, start in the block) of each run.
        let mut runs = [(0usize, 0usize, 0usize, 0usize); MAX_RUNS];
        let mut count = 0;
        let mut i = 0;
        while i < n {
            let Some(slot) = runs.get_mut(count) else {
                return false;
            };
            let r = vrs[i];
            let Some(e) = self.entries.get(r as usize) else {
                return false;
            };
            let Some(b) = self.blocks.get(e.block as usize) else {
                return false;
            };
            if b.values_mut.is_none() {
                return false;
            }
            let state_ok = match e.rule {
                RealRule::AnySetState => true,
                RealRule::BeforeStepping => before_stepping,
                RealRule::Refused => false,
            };
            // One rule for a whole block, so the run's first entry speaks for the run.
            let k = self.run_len(&vrs[i..]);
            let start = (r - b.first) as usize;
            let ru = r as usize;
            let in_range = values[i..i + k]
                .iter()
                .zip(&self.lo[ru..ru + k])
                .zip(&self.hi[ru..ru + k])
                .fold(true, |ok, ((&v, &lo), &hi)| ok & (v >= lo) & (v <= hi));
            // The slice must hold the run, checked before anything is stored.
            if !(state_ok && in_range && (b.values)(model).len() >= start + k) {
                return false;
            }
            *slot = (i, k, e.block as usize, start);
            count += 1;
            i += k;
        }
        for &(i, k, block, start) in &runs[..count] {
            let b = &self.blocks[block];
            if let Some(values_mut) = b.values_mut {
                values_mut(model)[start..start + k].copy_from_slice(&values[i..i + k]);
                (b.changed)(model);
            }
        }
        true
    }

    /// The fast path of `fmi2GetReal` for a call that is one run inside a block: one copy out
    /// of the model's slice. `false` (nothing written) for any other call.
    #[inline(always)]
    fn get_whole_block(&self, model: &M, vrs: &[fmi2ValueReference], out: &mut [f64]) -> bool {
        if vrs.len() != out.len() {
            return false;
        }
        let Some((b, start)) = self.whole_block_run(vrs) else {
            return false;
        };
        match (b.values)(model).get(start..start + vrs.len()) {
            Some(src) => {
                out.copy_from_slice(src);
                true
            }
            None => false,
        }
    }

    /// Whether every reference names a Real variable.
    fn all_real(&self, vrs: &[fmi2ValueReference]) -> bool {
        vrs.iter().all(|&r| {
            self.entries
                .get(r as usize)
                .is_some_and(|e| e.get.is_some())
        })
    }

    /// Reads the values of references that [`RealDispatch::all_real`] accepted.
    fn read(&self, model: &M, vrs: &[fmi2ValueReference], out: &mut [f64]) {
        let n = vrs.len().min(out.len());
        let mut i = 0;
        while i < n {
            let r = vrs[i];
            let k = self.run_len(&vrs[i..n]);
            let dst = &mut out[i..i + k];
            let block = self.blocks.get(self.entries[r as usize].block as usize);
            let src = block.and_then(|b| {
                let start = (r - b.first) as usize;
                (b.values)(model).get(start..start + k)
            });
            match src {
                Some(src) => dst.copy_from_slice(src),
                None => {
                    for (j, o) in dst.iter_mut().enumerate() {
                        if let Some(get) = self.entries[r as usize + j].get {
                            *o = get(model);
                        }
                    }
                }
            }
            i += k;
        }
    }
}

/// Checks that every [`RealBlock`](crate::RealBlock) of `M` holds, in `model` as it is now,
/// its rows' values: each slice `len` long and each element bit for bit what its row's getter
/// reads. For a model's tests, after the steps, loads and setters that write the blocks (a block
/// copied at the wrong place, or left behind by one of the model's writers, shows).
pub fn check_real_blocks_match_rows<M: Model>(model: &M) -> Result<(), String> {
    let table = M::variables();
    for b in M::real_blocks() {
        let values = (b.values)(model);
        if values.len() != b.len as usize {
            return Err(format!(
                "the block at value reference {} has {} values, not its len {}",
                b.first,
                values.len(),
                b.len
            ));
        }
        for (i, &slice) in values.iter().enumerate() {
            let var = &table[b.first as usize + i];
            let row = match &var.value {
                Value::Real { get, .. } => get(model),
                _ => f64::NAN,
            };
            if row.to_bits() != slice.to_bits() {
                return Err(format!(
                    "`{}`: the row reads {row}, its place in the block {slice}",
                    var.name
                ));
            }
        }
    }
    Ok(())
}

/// Checks that the [`RealBlock`](crate::RealBlock)s of `M` are usable and say the same as the rows: every block
/// inside the table, of Real rows with one setting rule, not overlapping another, its slice
/// `len` long; on a fresh model every element equal to its row's getter, and after setting each
/// settable row through its setter (to a value distinct from all others) the slice holding that
/// value at that place and the block's `changed` leaving the rows' values as they are. For a
/// model's tests: a block that fails is not used by the wrapper (its values go through the
/// rows), so it would cost speed, not correctness.
pub fn check_real_blocks<M: Model>() -> Result<(), String> {
    let table = M::variables();
    let dispatch = RealDispatch::<M>::build();
    let declared = M::real_blocks();
    if dispatch.blocks.len() != declared.len() {
        return Err(format!(
            "{} of the {} Real blocks are refused (outside the table, not all Real, mixed causality or variability, settable without values_mut or an output with it, or overlapping)",
            declared.len() - dispatch.blocks.len(),
            declared.len()
        ));
    }
    check_real_blocks_match_rows(&M::new())?;
    for b in declared {
        let name = |i: usize| table[b.first as usize + i].name;
        let mut model = M::new();
        let get = |m: &M, i: usize| match &table[b.first as usize + i].value {
            Value::Real { get, .. } => get(m),
            _ => f64::NAN,
        };
        let Some(values_mut) = b.values_mut else {
            continue;
        };
        for i in 0..b.len as usize {
            let Value::Real { set: Some(set), .. } = &table[b.first as usize + i].value else {
                return Err(format!(
                    "`{}` is in a settable block without a setter",
                    name(i)
                ));
            };
            // Distinct from every start value a table is likely to hold.
            let marker = 1234.5 + i as f64 / 64.0;
            set(&mut model, marker);
            let slice = (b.values)(&model);
            if slice[i] != marker || slice.iter().filter(|&&v| v == marker).count() != 1 {
                return Err(format!(
                    "setting `{}` through its row does not store it at place {i} of the block (alone)",
                    name(i)
                ));
            }
        }
        // Writes through the slice, then `changed`: the rows must read what was written.
        for (i, v) in values_mut(&mut model).iter_mut().enumerate() {
            *v = -4321.25 - i as f64 / 64.0;
        }
        (b.changed)(&mut model);
        for i in 0..b.len as usize {
            let expected = -4321.25 - i as f64 / 64.0;
            if get(&model, i) != expected {
                return Err(format!(
                    "`{}` reads {} after the block wrote {expected} and called changed",
                    name(i),
                    get(&model, i)
                ));
            }
        }
    }
    Ok(())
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
                let before_stepping = matches!(
                    inst.machine,
                    MachineState::Instantiated | MachineState::InitializationMode
                );
                let dispatch = &inst.reals;
                if dispatch.set_whole_block(&mut inst.model, vrs, values, before_stepping) {
                    return Ok(fmi2OK);
                }
                let Some(runs) = dispatch.check(vrs, values, before_stepping) else {
                    for (&r, &v) in vrs.iter().zip(values) {
                        check_set::<M>(inst.machine, r, VarType::Real, |val| match val {
                            Value::Real { range, .. } if !range.contains(v) => Some(format!("{v}")),
                            _ => None,
                        })?;
                    }
                    // The fast check and the full one disagree: a bug of this layer, not of
                    // the importer. Refuse rather than apply an unchecked value.
                    return Err(Refusal::error(
                        "internal error: the value check of fmi2SetReal is inconsistent; nothing of this call was applied",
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
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2GetReal",
            mask::GET,
            || format!("nvr={nvr}"),
            |inst| {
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
                if !inst.reals.all_real(vrs) {
                    for &r in vrs {
                        variable::<M>(r, VarType::Real)?;
                    }
                    return Err(Refusal::error(
                        "internal error: the reference check of fmi2GetReal is inconsistent",
                    ));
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
                    check_set::<M>(inst.machine, r, ty, |val| refused(val, v))?;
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

/// Relative tolerance on `currentCommunicationPoint` against the end of the previous step, and
/// on the end of a step against `stopTime`: far above the rounding of a sum of steps (1e6 steps
/// of 0.01 s accumulate ~1e-10 relative), far below any real step.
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
                            "the step would end at {end} s, after stopTime = {stop} s of fmi2SetupExperiment (allowed within {allowance:e} s)"
                        )));
                    }
                }
                inst.model.do_step(t, h).map_err(Refusal::error)?;
                // The importer's clock is the reference: no drift accumulates between the two.
                inst.time = end;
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

#[cfg(test)]
mod bulk_tests {
    //! The bulk Real path against the rows: a small model with blocks of inputs, tunable and
    //! fixed parameters and outputs beside rows in no block, driven with value-reference lists
    //! from a fixed pseudo-random sequence (runs, gaps, descending and repeated references, bad
    //! values). The reference is the rows alone: `RealRange::contains`, the causality rules of
    //! `check_settable` and the rows' setters and getters, one value at a time.
    use super::*;
    use crate::variables::{RealBlock, Unit};

    #[derive(Clone, Debug, PartialEq)]
    struct Toy {
        inputs: [f64; 4],
        loose: f64,
        params: [f64; 3],
        fixed: [f64; 2],
        out: [f64; 3],
        /// What `changed` of the input block mirrors, as a model's struct would.
        mirror: [f64; 4],
        stale: bool,
    }

    macro_rules! row {
        ($name:literal, $c:ident, $v:ident, $range:expr, $($f:tt)+) => {
            Variable::<Toy> {
                name: $name,
                description: "",
                causality: Causality::$c,
                variability: Variability::$v,
                value: Value::Real {
                    unit: "",
                    range: $range,
                    get: |m| m.$($f)+,
                    set: Some(|m, v| {
                        m.$($f)+ = v;
                        m.stale = true;
                    }),
                },
                initial_dependencies: &[],
            }
        };
    }

    static TABLE: &[Variable<Toy>] = &[
        // 0..3: input block; the setters keep the mirror too, as `changed` does.
        Variable {
            name: "in[1]",
            description: "",
            causality: Causality::Input,
            variability: Variability::Continuous,
            value: Value::Real {
                unit: "",
                range: RealRange::FINITE,
                get: |m| m.inputs[0],
                set: Some(|m, v| {
                    m.inputs[0] = v;
                    m.mirror[0] = v;
                    m.stale = true;
                }),
            },
            initial_dependencies: &[],
        },
        Variable {
            name: "in[2]",
            description: "",
            causality: Causality::Input,
            variability: Variability::Continuous,
            value: Value::Real {
                unit: "",
                range: RealRange::NON_NEGATIVE,
                get: |m| m.inputs[1],
                set: Some(|m, v| {
                    m.inputs[1] = v;
                    m.mirror[1] = v;
                    m.stale = true;
                }),
            },
            initial_dependencies: &[],
        },
        Variable {
            name: "in[3]",
            description: "",
            causality: Causality::Input,
            variability: Variability::Continuous,
            value: Value::Real {
                unit: "",
                range: RealRange::open(-1.0, 1.0),
                get: |m| m.inputs[2],
                set: Some(|m, v| {
                    m.inputs[2] = v;
                    m.mirror[2] = v;
                    m.stale = true;
                }),
            },
            initial_dependencies: &[],
        },
        Variable {
            name: "in[4]",
            description: "",
            causality: Causality::Input,
            variability: Variability::Continuous,
            value: Value::Real {
                unit: "",
                range: RealRange::closed(-2.0, 2.0),
                get: |m| m.inputs[3],
                set: Some(|m, v| {
                    m.inputs[3] = v;
                    m.mirror[3] = v;
                    m.stale = true;
                }),
            },
            initial_dependencies: &[],
        },
        // 4: an input in no block.
        row!("loose", Input, Continuous, RealRange::POSITIVE, loose),
        // 5..7: tunable parameters, a block.
        row!(
            "p[1]",
            Parameter,
            Tunable,
            RealRange::closed(0.0, 1.0),
            params[0]
        ),
        row!(
            "p[2]",
            Parameter,
            Tunable,
            RealRange::open(0.0, 10.0),
            params[1]
        ),
        row!("p[3]", Parameter, Tunable, RealRange::FINITE, params[2]),
        // 8: an Integer between the blocks.
        Variable {
            name: "n",
            description: "",
            causality: Causality::Parameter,
            variability: Variability::Tunable,
            value: Value::Integer {
                range: crate::variables::IntRange {
                    min: 0,
                    max: 3,
                    even: false,
                },
                get: |_| 0,
                set: Some(|_, _| {}),
            },
            initial_dependencies: &[],
        },
        // 9..10: fixed parameters, a block.
        row!("f[1]", Parameter, Fixed, RealRange::POSITIVE, fixed[0]),
        row!("f[2]", Parameter, Fixed, RealRange::FINITE, fixed[1]),
        // 11..13: outputs, a block.
        Variable {
            name: "o[1]",
            description: "",
            causality: Causality::Output,
            variability: Variability::Discrete,
            value: Value::Real {
                unit: "",
                range: RealRange::FINITE,
                get: |m| m.out[0],
                set: None,
            },
            initial_dependencies: &[],
        },
        Variable {
            name: "o[2]",
            description: "",
            causality: Causality::Output,
            variability: Variability::Discrete,
            value: Value::Real {
                unit: "",
                range: RealRange::FINITE,
                get: |m| m.out[1],
                set: None,
            },
            initial_dependencies: &[],
        },
        Variable {
            name: "o[3]",
            description: "",
            causality: Causality::Output,
            variability: Variability::Discrete,
            value: Value::Real {
                unit: "",
                range: RealRange::FINITE,
                get: |m| m.out[2],
                set: None,
            },
            initial_dependencies: &[],
        },
    ];

    static BLOCKS: &[RealBlock<Toy>] = &[
        RealBlock {
            first: 0,
            len: 4,
            values: |m| &m.inputs,
            values_mut: Some(|m| &mut m.inputs),
            changed: |m| {
                m.mirror = m.inputs;
                m.stale = true;
            },
        },
        RealBlock {
            first: 5,
            len: 3,
            values: |m| &m.params,
            values_mut: Some(|m| &mut m.params),
            changed: |m| m.stale = true,
        },
        RealBlock {
            first: 9,
            len: 2,
            values: |m| &m.fixed,
            values_mut: Some(|m| &mut m.fixed),
            changed: |m| m.stale = true,
        },
        RealBlock::outputs(11, 3, |m| &m.out),
    ];

    impl Model for Toy {
        const MODEL_IDENTIFIER: &'static str = "Toy";
        const MODEL_NAME: &'static str = "Toy";
        const GUID: &'static str = "{00000000-0000-0000-0000-000000000000}";
        const DESCRIPTION: &'static str = "";
        const VERSION: &'static str = "0";
        const AUTHOR: &'static str = "";
        const LICENSE: &'static str = "";
        const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 1.0, 0.1);
        fn variables() -> &'static [Variable<Self>] {
            TABLE
        }
        fn units() -> &'static [Unit] {
            &[]
        }
        fn new() -> Self {
            Toy {
                inputs: [0.0; 4],
                loose: 1.0,
                params: [0.5, 1.0, 0.0],
                fixed: [1.0, 0.0],
                out: [7.0, 8.0, 9.0],
                mirror: [0.0; 4],
                stale: false,
            }
        }
        fn update_outputs(&mut self) -> Result<(), String> {
            Ok(())
        }
        fn exit_initialization(&mut self) -> Result<(), String> {
            Ok(())
        }
        fn do_step(&mut self, _t: f64, _h: f64) -> Result<(), String> {
            Ok(())
        }
        fn save(&self, _out: &mut Vec<u8>) {}
        fn load(_bytes: &[u8]) -> Result<Self, String> {
            Err("not saved".into())
        }
        fn documentation_html() -> String {
            String::new()
        }
        fn real_blocks() -> &'static [RealBlock<Self>] {
            BLOCKS
        }
    }

    /// The rows' verdict on setting `vrs` = `values` in `state` (a state `mask::SET` admits):
    /// whether every value passes, one at a time.
    fn rows_accept(vrs: &[u32], values: &[f64], state: MachineState) -> bool {
        vrs.iter().zip(values).all(|(&r, &v)| {
            check_set::<Toy>(state, r, VarType::Real, |val| match val {
                Value::Real { range, .. } if !range.contains(v) => Some(String::new()),
                _ => None,
            })
            .is_ok()
        })
    }

    /// The rows applying `values` one at a time (the mirror kept by the setters).
    fn rows_apply(model: &mut Toy, vrs: &[u32], values: &[f64]) {
        for (&r, &v) in vrs.iter().zip(values) {
            if let Value::Real { set: Some(set), .. } = &TABLE[r as usize].value {
                set(model, v);
            }
        }
    }

    /// A fixed pseudo-random sequence (64-bit LCG, Knuth's constants).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> u64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            self.0 >> 33
        }
        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
    }

    /// Values around every bound of the table: inside, on, just outside, huge, ±inf, NaN.
    const PROBES: [f64; 14] = [
        0.0,
        -0.0,
        0.5,
        -0.5,
        1.0,
        -1.0,
        2.0,
        -2.0,
        10.0,
        1e300,
        -1e300,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];

    #[test]
    fn every_block_is_accepted_and_is_its_rows_storage() {
        check_real_blocks::<Toy>().unwrap();
        assert_eq!(RealDispatch::<Toy>::build().blocks.len(), BLOCKS.len());
    }

    #[test]
    fn bulk_set_and_get_agree_with_the_rows_one_value_at_a_time() {
        let dispatch = RealDispatch::<Toy>::build();
        let mut rng = Lcg(20_261_216);
        let n_rows = TABLE.len() as u64;
        let mut accepted = 0;
        let mut long_calls = 0;
        let (mut fast_sets, mut fast_reads) = (0, 0);
        for case in 0..20_000 {
            let n = 1 + rng.below(9) as usize;
            // Mostly runs from a random start (the case the bulk path is for), with jumps,
            // repeats, steps back and references beyond the table mixed in.
            let mut vrs = Vec::with_capacity(n);
            let mut r = rng.below(n_rows + 1) as u32;
            for _ in 0..n {
                vrs.push(r);
                r = match rng.below(8) {
                    0 => rng.below(n_rows + 2) as u32,
                    1 => r,
                    2 => r.saturating_sub(1),
                    _ => r + 1,
                };
            }
            // Good values most of the time, so that whole calls get through.
            let values: Vec<f64> = (0..n)
                .map(|_| {
                    if rng.below(4) == 0 {
                        PROBES[rng.below(PROBES.len() as u64) as usize]
                    } else {
                        0.25 + rng.below(100) as f64 / 200.0
                    }
                })
                .collect();
            for state in [
                MachineState::Instantiated,
                MachineState::InitializationMode,
                MachineState::StepComplete,
            ] {
                let before = matches!(
                    state,
                    MachineState::Instantiated | MachineState::InitializationMode
                );
                let expected = rows_accept(&vrs, &values, state);
                assert_eq!(
                    dispatch.settable(&vrs, &values, before),
                    expected,
                    "case {case}: {vrs:?} = {values:?} in {state:?}"
                );
                // The fused whole-block path: when it applies, the rows accept and it stores
                // what they store; when it does not, it has stored nothing.
                let mut fast = Toy::new();
                if dispatch.set_whole_block(&mut fast, &vrs, &values, before) {
                    fast_sets += 1;
                    assert!(expected, "case {case}: {vrs:?} = {values:?} in {state:?}");
                    let mut rows = Toy::new();
                    rows_apply(&mut rows, &vrs, &values);
                    assert_eq!(fast, rows, "case {case}: {vrs:?} = {values:?} fused");
                } else {
                    assert_eq!(fast, Toy::new(), "case {case}: {vrs:?} refused, yet stored");
                }
                if !expected {
                    continue;
                }
                accepted += 1;
                let mut bulk = Toy::new();
                let mut rows = Toy::new();
                dispatch.apply(&mut bulk, &vrs, &values);
                rows_apply(&mut rows, &vrs, &values);
                assert_eq!(bulk, rows, "case {case}: {vrs:?} = {values:?}");
                // Along the runs the check recorded (all of them, or too many and walked again).
                let runs = dispatch
                    .check(&vrs, &values, before)
                    .expect("accepted above");
                long_calls += usize::from(runs.count > MAX_RUNS);
                let mut along = Toy::new();
                dispatch.apply_runs(&mut along, &vrs, &values, &runs);
                assert_eq!(
                    along, rows,
                    "case {case}: {vrs:?} = {values:?} along the runs"
                );
            }
            // Reading: every reference a Real row, then the rows' getters.
            let all_real = vrs.iter().all(|&r| {
                TABLE
                    .get(r as usize)
                    .is_some_and(|v| matches!(v.value, Value::Real { .. }))
            });
            assert_eq!(dispatch.all_real(&vrs), all_real, "case {case}: {vrs:?}");
            let mut model = Toy::new();
            rows_apply(&mut model, &[0, 1, 5, 9, 10], &[0.1, 0.2, 0.3, 0.4, 0.5]);
            let mut fast_out = vec![f64::NAN; n];
            let fast_read = dispatch.get_whole_block(&model, &vrs, &mut fast_out);
            // The whole-block read only takes calls of Real rows.
            assert!(all_real || !fast_read, "case {case}: {vrs:?}");
            if all_real {
                let mut out = vec![f64::NAN; n];
                dispatch.read(&model, &vrs, &mut out);
                for (o, &r) in out.iter().zip(&vrs) {
                    let Value::Real { get, .. } = &TABLE[r as usize].value else {
                        unreachable!()
                    };
                    assert_eq!(o.to_bits(), get(&model).to_bits(), "case {case}: {vrs:?}");
                }
                if fast_read {
                    fast_reads += 1;
                    for (f, o) in fast_out.iter().zip(&out) {
                        assert_eq!(f.to_bits(), o.to_bits(), "case {case}: {vrs:?} fused read");
                    }
                }
            }
        }
        // The sequence must have exercised the accepting path, not only refusals.
        assert!(accepted > 5_000, "only {accepted} accepted calls");
        // And the fused whole-block paths, both ways.
        assert!(
            fast_sets > 1_000 && fast_reads > 1_000,
            "fused paths taken: {fast_sets} sets, {fast_reads} reads"
        );
        // Calls of up to 9 values mostly form fewer than MAX_RUNS runs; a few must not.
        assert!(
            long_calls > 0,
            "no accepted call had more than {MAX_RUNS} runs"
        );
    }

    #[test]
    fn closed_bounds_are_exactly_the_ranges() {
        let ranges = [
            RealRange::FINITE,
            RealRange::POSITIVE,
            RealRange::NON_NEGATIVE,
            RealRange::open(-1.0, 1.0),
            RealRange::closed(-2.0, 2.0),
            RealRange {
                min: f64::NEG_INFINITY,
                min_open: false,
                max: f64::INFINITY,
                max_open: false,
            },
        ];
        let mut probes: Vec<f64> = PROBES.to_vec();
        for x in [0.0f64, 1.0, -1.0, 2.0, -2.0, f64::MAX, -f64::MAX] {
            probes.extend([x.next_up(), x.next_down()]);
        }
        for range in ranges {
            let (lo, hi) = closed_bounds(&range);
            for &v in &probes {
                assert_eq!(v >= lo && v <= hi, range.contains(v), "{range} at {v:e}");
            }
        }
    }
}
