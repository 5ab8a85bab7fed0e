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
    // SAFETY: live, no `&mut` alive.
    unsafe {
        log_through(p, |logger| {
            if logger.enabled(CALLS) {
                logger.log(fmi2OK, CALLS, &format!("{function}({})", args()));
            }
        })
    };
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
    /// The range allows any finite value: no bound to compare.
    any_finite: bool,
    range: RealRange,
    set: Option<fn(&mut M, f64)>,
    get: Option<fn(&M) -> f64>,
}

impl<M> Clone for RealEntry<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for RealEntry<M> {}

/// The Real dispatch of a model, by value reference.
pub(crate) struct RealDispatch<M> {
    entries: Box<[RealEntry<M>]>,
}

impl<M: Model> RealDispatch<M> {
    fn build() -> Self {
        let entries = M::variables()
            .iter()
            .map(|var| match &var.value {
                Value::Real {
                    range, get, set, ..
                } => RealEntry {
                    rule: match (var.causality, var.variability) {
                        (Causality::Output, _) => RealRule::Refused,
                        (Causality::Parameter, Variability::Fixed) => RealRule::BeforeStepping,
                        _ => RealRule::AnySetState,
                    },
                    any_finite: range.min == f64::NEG_INFINITY && range.max == f64::INFINITY,
                    range: *range,
                    set: *set,
                    get: Some(*get),
                },
                _ => RealEntry {
                    rule: RealRule::Refused,
                    any_finite: false,
                    range: RealRange::FINITE,
                    set: None,
                    get: None,
                },
            })
            .collect();
        RealDispatch { entries }
    }

    /// Whether setting `v` at `r` passes every check of [`check_set`] in a state that
    /// `mask::SET` admits (`before_stepping`: instantiated or initialization mode).
    #[inline(always)]
    fn settable(&self, r: fmi2ValueReference, v: f64, before_stepping: bool) -> bool {
        let Some(e) = self.entries.get(r as usize) else {
            return false;
        };
        let state_ok = match e.rule {
            RealRule::AnySetState => true,
            RealRule::BeforeStepping => before_stepping,
            RealRule::Refused => false,
        };
        // Most inputs allow any finite value: then the open/closed ends need no look.
        state_ok && ((e.any_finite && v.is_finite()) || e.range.contains(v))
    }
}

/// `fmi2SetReal`: all values are checked before any is applied.
///
/// One validation pass over the arrays against the precomputed dispatch, then one pass that
/// applies them. Only when that pass finds a value it does not accept does the full check run
/// from the start, in order, so the refusal and its message are those of [`check_set`] for
/// the first offending value; nothing is applied then.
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
                let all_ok = vrs
                    .iter()
                    .zip(values)
                    .all(|(&r, &v)| dispatch.settable(r, v, before_stepping));
                if !all_ok {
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
                }
                let model = &mut inst.model;
                for (&r, &v) in vrs.iter().zip(values) {
                    if let Some(set) = dispatch.entries[r as usize].set {
                        set(model, v);
                    }
                }
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2GetReal`: one validation pass (every reference a Real variable), then one pass that
/// reads; a refused reference is named by the same check as the other getters.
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
                let entries = &inst.reals.entries;
                let all_real = vrs
                    .iter()
                    .all(|&r| entries.get(r as usize).is_some_and(|e| e.get.is_some()));
                if !all_real {
                    for &r in vrs {
                        variable::<M>(r, VarType::Real)?;
                    }
                    return Err(Refusal::error(
                        "internal error: the reference check of fmi2GetReal is inconsistent",
                    ));
                }
                let out = std::slice::from_raw_parts_mut(out, nvr);
                let model = &inst.model;
                for (o, &r) in out.iter_mut().zip(vrs) {
                    if let Some(get) = entries[r as usize].get {
                        *o = get(model);
                    }
                }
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
