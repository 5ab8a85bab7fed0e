//! The version-free core of every FMI call: the instance (the importer's logger, the state
//! machine, the time and the model), the guard every function runs in ([`call`]: live-instance
//! check, re-entrancy refusal, panic catching, state-machine check, logging of refusals) and the
//! checks of value references and values against the variable table.
//!
//! Every function (1) refuses a NULL or foreign component, (2) catches panics so nothing unwinds
//! into the importer (a panic makes the instance `fatal`), (3) checks the call against the state
//! machine ("illegal call sequence", error status), (4) checks its arguments. A call that returns
//! an error puts the instance into the `error` state, from which only the getters (diagnostics),
//! the FMU-state functions, the debug-logging switch, reset and free are accepted. A discard (a
//! non-finite input, or status information this FMU cannot give) leaves the instance as it was.

// The FMI constants keep the standard's spelling, also in patterns.
#![allow(non_upper_case_globals)]

use std::cell::Cell;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::abi::*;
use crate::dispatch::RealDispatch;
use crate::logging::{Logger, CALLS};
use crate::machine::MachineState;
use crate::state::{Snapshot, StateRegistry};
use crate::variables::{Causality, Value, VarType, Variability, Variable};
use crate::Model;

/// Marks a live FMI 2 instance, so a stale or foreign pointer is refused rather than used.
pub(crate) const INSTANCE_MAGIC: u64 = 0x4654_5354_4132_494e;
/// Marks a live FMI 3 instance: an FMI 3 instance handed to an FMI 2 function (or the reverse)
/// is refused like a foreign pointer.
pub(crate) const INSTANCE_MAGIC_FMI3: u64 = 0x4654_5354_4133_494e;

/// Value reference of FMI 3's independent variable `time` (FMI 3 requires exactly one): far
/// above any table's rows (value reference = row index), and within `int32` for importers that
/// keep value references signed.
pub const TIME_VALUE_REFERENCE: u32 = 1_000_000;

/// The FMI version an instance was created through; it names functions and states in messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    /// FMI 2.0 Co-Simulation (`fmi2Instantiate`).
    Fmi2,
    /// FMI 3.0 Co-Simulation (`fmi3InstantiateCoSimulation`).
    Fmi3,
}

impl Version {
    /// The magic number of a live instance of this version.
    pub(crate) fn magic(self) -> u64 {
        match self {
            Version::Fmi2 => INSTANCE_MAGIC,
            Version::Fmi3 => INSTANCE_MAGIC_FMI3,
        }
    }

    /// The function prefix, `fmi2` or `fmi3`.
    pub fn prefix(self) -> &'static str {
        match self {
            Version::Fmi2 => "fmi2",
            Version::Fmi3 => "fmi3",
        }
    }

    /// The standard's name of `state` in this version (FMI 3 calls `stepComplete` `stepMode`).
    pub fn state_name(self, state: MachineState) -> &'static str {
        match (self, state) {
            (Version::Fmi3, MachineState::StepComplete) => "stepMode",
            _ => state.name(),
        }
    }
}

/// An FMU instance: the importer's callbacks, the state machine, the time and the model.
pub struct Instance<M: Model> {
    pub(crate) magic: u64,
    /// The API this instance was created through.
    pub(crate) version: Version,
    /// A call of this instance is running. The importer's logger runs inside calls and may call
    /// back into the FMU: such a nested call is refused before it touches the instance, so no
    /// second `&mut Instance` can ever exist (see [`call`]).
    pub(crate) busy: Cell<bool>,
    pub(crate) logger: Logger,
    pub(crate) machine: MachineState,
    pub(crate) start_time: f64,
    pub(crate) time: f64,
    /// `stopTime` of `fmi2SetupExperiment` when defined: no step may end after it.
    pub(crate) stop_time: Option<f64>,
    pub(crate) model: M,
    /// The Real rows of the table, precomputed for the bulk `fmi2SetReal` / `fmi2GetReal`.
    pub(crate) reals: RealDispatch<M>,
    /// The FMU states this instance handed out and not yet freed; freed with the instance.
    pub(crate) states: StateRegistry<M>,
}

impl<M: Model> Instance<M> {
    /// A fresh instance of `version` in state `instantiated`, with the model at its start values.
    pub(crate) fn new(version: Version, logger: Logger) -> Self {
        Instance {
            magic: version.magic(),
            version,
            busy: Cell::new(false),
            logger,
            machine: MachineState::Instantiated,
            start_time: 0.0,
            time: 0.0,
            stop_time: None,
            model: M::new(),
            reals: RealDispatch::build(),
            states: StateRegistry::default(),
        }
    }

    /// What an FMU state holds of this instance.
    pub(crate) fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            machine: self.machine,
            start_time: self.start_time,
            time: self.time,
            stop_time: self.stop_time,
            model: self.model.clone(),
        }
    }

    /// Continues exactly from `snapshot`.
    pub(crate) fn restore(&mut self, snapshot: &Snapshot<M>) {
        self.machine = snapshot.machine;
        self.start_time = snapshot.start_time;
        self.time = snapshot.time;
        self.stop_time = snapshot.stop_time;
        self.model = snapshot.model.clone();
    }

    /// What leaving initialization mode does in either FMI version, once the call is
    /// accepted: the model validates its whole configuration, time starts at the start time,
    /// and the instance can step.
    pub(crate) fn leave_initialization(&mut self) -> CallResult {
        self.model.exit_initialization().map_err(Refusal::error)?;
        self.time = self.start_time;
        self.machine = MachineState::StepComplete;
        Ok(fmi2OK)
    }

    /// What terminating does in either FMI version: the instance accepts no further step.
    pub(crate) fn terminate(&mut self) -> CallResult {
        self.machine = MachineState::Terminated;
        Ok(fmi2OK)
    }

    /// A reset call in either FMI version ([`Instance::reset`]).
    pub(crate) fn reset_call(&mut self) -> CallResult {
        self.reset();
        Ok(fmi2OK)
    }

    /// Back to start values, time zero, internal state at rest, state `instantiated`.
    pub(crate) fn reset(&mut self) {
        self.model = M::new();
        self.start_time = 0.0;
        self.time = 0.0;
        self.stop_time = None;
        self.machine = MachineState::Instantiated;
    }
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
pub(crate) unsafe fn is_live<M: Model>(p: *mut Instance<M>, version: Version) -> bool {
    // SAFETY: per the contract.
    !p.is_null() && unsafe { std::ptr::addr_of!((*p).magic).read() } == version.magic()
}

/// Logs through the instance's logger with only a shared reference to the logger alive, and
/// catches a panic of the importer's code (nothing may unwind into the importer).
///
/// # Safety
/// `p` is live and no `&mut Instance` exists during the call.
pub(crate) unsafe fn log_through<M: Model>(p: *mut Instance<M>, f: impl FnOnce(&Logger)) {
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
    // SAFETY: forwarded contract.
    unsafe { call_as(Version::Fmi2, c, function, allowed, args, body) }
}

/// [`call`] for an instance of `version` (FMI 3's status codes are FMI 2's, without pending).
///
/// # Safety
/// As for [`call`].
pub(crate) unsafe fn call_as<M: Model>(
    version: Version,
    c: fmi2Component,
    function: &'static str,
    allowed: u16,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    let p = c as *mut Instance<M>;
    // SAFETY: forwarded contract.
    if !unsafe { is_live(p, version) } {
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
                inst.version.state_name(inst.machine)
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
pub(crate) fn variable<M: Model>(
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
fn check_settable<M: Model>(
    var: &Variable<M>,
    (version, state): (Version, MachineState),
) -> Result<(), Refusal> {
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
            "`{}` ({} {}) cannot be set in state {}: fixed parameters may be set only before {}ExitInitializationMode",
            var.name,
            var.variability.as_str(),
            var.causality.as_str(),
            version.state_name(state),
            version.prefix()
        )))
    }
}

/// `vr[]` and `value[]` as slices, refusing NULL arrays with `nvr > 0`.
///
/// # Safety
/// Non-NULL pointers must point to `nvr` elements.
pub(crate) unsafe fn arrays<'a, T>(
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

/// Checks one value about to be set: type, settable in this state, allowed range.
pub(crate) fn check_set<M: Model>(
    state: (Version, MachineState),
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
