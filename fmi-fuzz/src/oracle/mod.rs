//! An independent model of FMI 2.0.4 Co-Simulation (§4.2.4, the table of the functions that
//! may be called in each state; §2.1.3 on the meaning of the statuses), written from the
//! standard and the model description, not from the FMU's code.
//!
//! For every call the oracle computes the set of statuses the standard allows in the current
//! state with these arguments, checks the one returned, then moves its own state machine with
//! the returned status. Rules (A = {OK, Warning}, R = {Discard, Error}):
//!
//! - a function the table does not allow in the current state, or a NULL component: {Error};
//! - an argument the standard or the model description rules out (unknown or mistyped value
//!   reference, an output or a fixed parameter set after initialization, a value outside
//!   `min`/`max` or NaN, a non-positive step, a communication point other than the end of the
//!   previous step, a NULL array, a corrupted or truncated serialized state, a function whose
//!   capability flag is false): R;
//! - a legal call with arguments nobody can object to: A; where the arguments are legal but
//!   extreme (huge inputs, retuned parameters, ±inf on an unbounded input…) the computation
//!   may legitimately refuse: A ∪ R;
//! - never fmi2Fatal, never fmi2Pending (`canRunAsynchronuously` is false).
//!
//! After fmi2Error the instance is in state `error`; fmi2Discard leaves it where it was except
//! that a discarded `fmi2DoStep` leads to `stepFailed`. Besides statuses it checks: Reals read
//! with OK are finite and inputs/parameters read back as last set (or their start value);
//! Booleans are 0 or 1; `fmi2LastSuccessfulTime` is the end of the last step; a refusal by a
//! live instance with a logger is explained by at least one logged message; the platform and
//! version strings are `default` and `2.0`; every call of the sequence was executed.

use std::collections::{BTreeMap, BTreeSet};

use crate::calls::{Call, Callbacks, Guid, Mutation, Record, Sequence, Time, Var, SLOTS};
use crate::md::{ModelDescription, VarType};

mod values;

// The status codes, the same in FMI 2.0 and 3.0 (3.0 drops Pending).
pub(crate) const OK: u32 = 0;
pub(crate) const WARNING: u32 = 1;
pub(crate) const DISCARD: u32 = 2;
pub(crate) const ERROR: u32 = 3;
pub(crate) const FATAL: u32 = 4;

/// Status sets as bit masks: accepted, refused, error only.
pub(crate) const A: u8 = 1 << OK | 1 << WARNING;
pub(crate) const R: u8 = 1 << DISCARD | 1 << ERROR;
pub(crate) const E: u8 = 1 << ERROR;

fn status_name(s: u32) -> &'static str {
    [
        "fmi2OK",
        "fmi2Warning",
        "fmi2Discard",
        "fmi2Error",
        "fmi2Fatal",
        "fmi2Pending",
    ]
    .get(s as usize)
    .copied()
    .unwrap_or("(not an fmi2Status)")
}

fn set_names(mask: u8) -> String {
    (0..6)
        .filter(|s| mask & (1 << s) != 0)
        .map(status_name)
        .collect::<Vec<_>>()
        .join("|")
}

/// The Co-Simulation states (stepInProgress and stepCanceled need asynchronous steps, which
/// the model description rules out).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// After fmi2Instantiate / fmi2Reset.
    Instantiated,
    /// Between Enter- and ExitInitializationMode.
    InitializationMode,
    /// Ready for a step.
    StepComplete,
    /// A step was discarded.
    StepFailed,
    /// After fmi2Terminate.
    Terminated,
    /// After fmi2Error.
    Error,
    /// After fmi2Fatal.
    Fatal,
}

use State::*;

/// Whether the table of §4.2.4 allows `function` in `state`.
pub fn allowed_in(function: &str, state: State) -> bool {
    let all_but_fatal = state != Fatal;
    match function {
        "fmi2GetTypesPlatform" | "fmi2GetVersion" => true,
        "fmi2SetDebugLogging" | "fmi2Reset" | "fmi2FreeInstance" => all_but_fatal,
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => state == Instantiated,
        "fmi2ExitInitializationMode" => state == InitializationMode,
        "fmi2Terminate" => matches!(state, StepComplete | StepFailed),
        "fmi2GetReal"
        | "fmi2GetInteger"
        | "fmi2GetBoolean"
        | "fmi2GetString"
        | "fmi2GetDirectionalDerivative" => {
            matches!(
                state,
                InitializationMode | StepComplete | StepFailed | Terminated | Error
            )
        }
        "fmi2SetReal"
        | "fmi2SetInteger"
        | "fmi2SetBoolean"
        | "fmi2SetString"
        | "fmi2SetRealInputDerivatives" => {
            matches!(state, Instantiated | InitializationMode | StepComplete)
        }
        "fmi2GetFMUstate"
        | "fmi2SetFMUstate"
        | "fmi2FreeFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate" => all_but_fatal,
        "fmi2GetRealOutputDerivatives" => {
            matches!(state, StepComplete | StepFailed | Terminated | Error)
        }
        "fmi2DoStep" => state == StepComplete,
        // Only while a step is in progress, which never happens without asynchronous steps.
        "fmi2CancelStep" => false,
        "fmi2GetStatus"
        | "fmi2GetRealStatus"
        | "fmi2GetIntegerStatus"
        | "fmi2GetBooleanStatus"
        | "fmi2GetStringStatus" => {
            matches!(state, StepComplete | StepFailed | Terminated)
        }
        _ => false,
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Stored {
    Real(f64),
    Int(i64),
}

#[derive(Debug, Clone)]
struct Inst {
    state: State,
    clock: f64,
    start: f64,
    /// `stopTime` when defined: a step may not end after it.
    stop: Option<f64>,
    /// Inputs beyond |1| or parameters away from their start values: the model may refuse.
    wild: bool,
    has_logger: bool,
    values: BTreeMap<(VarType, u32), Stored>,
}

#[derive(Debug, Clone)]
struct Snap {
    inst: Inst,
    owner: usize,
}

/// What a checked sequence gave.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// Calls the FMU received (housekeeping included).
    pub calls: usize,
    /// Count of each returned status, fmi2OK..fmi2Pending.
    pub statuses: [usize; 6],
    /// Kinds of bad input and abuse that occurred.
    pub kinds: BTreeSet<&'static str>,
    /// Functions that were called.
    pub functions: BTreeSet<String>,
}

impl Summary {
    /// One line for a test's output: calls, statuses, functions and kinds.
    pub fn describe(&self) -> String {
        let [ok, warning, discard, error, fatal, ..] = self.statuses;
        format!(
            "{} calls; statuses OK {ok} / Warning {warning} / Discard {discard} / Error {error} / \
             Fatal {fatal}; {} functions; kinds: {}",
            self.calls,
            self.functions.len(),
            self.kinds.iter().copied().collect::<Vec<_>>().join(", ")
        )
    }

    /// Adds `other`'s counts and sets to these (the summary of several sequences).
    pub fn absorb(&mut self, other: Summary) {
        self.calls += other.calls;
        for (n, m) in self.statuses.iter_mut().zip(other.statuses) {
            *n += m;
        }
        self.kinds.extend(other.kinds);
        self.functions.extend(other.functions);
    }
}

/// The oracle for one sequence.
pub struct Oracle<'a> {
    md: &'a ModelDescription,
    inst: [Option<Inst>; SLOTS],
    states: [Option<Snap>; SLOTS],
    blobs: [Option<Inst>; SLOTS],
    summary: Summary,
}

fn family(t: VarType) -> VarType {
    if t == VarType::Enumeration {
        VarType::Integer
    } else {
        t
    }
}

/// Largest |input| the model must accept without refusing (the generator's ordinary range).
const TAME_INPUT: f64 = 1.0;
/// Step sizes (s) the model must accept without refusing.
const TAME_STEP: (f64, f64) = (1e-6, 0.1);

impl<'a> Oracle<'a> {
    /// A fresh oracle (no instances).
    pub fn new(md: &'a ModelDescription) -> Self {
        Oracle {
            md,
            inst: Default::default(),
            states: Default::default(),
            blobs: Default::default(),
            summary: Summary::default(),
        }
    }

    fn fresh_values(&self) -> BTreeMap<(VarType, u32), Stored> {
        let mut m = BTreeMap::new();
        for v in &self.md.variables {
            if v.causality != "input" && v.causality != "parameter" {
                continue;
            }
            let Some(x) = v.start_number() else { continue };
            let stored = match family(v.ty) {
                VarType::Real => Stored::Real(x),
                VarType::Integer | VarType::Boolean => Stored::Int(x as i64),
                _ => continue,
            };
            m.insert((family(v.ty), v.vr), stored);
        }
        m
    }

    fn kind(&mut self, k: &'static str) {
        self.summary.kinds.insert(k);
    }

    fn vr_of(&self, v: &Var) -> u32 {
        match v {
            Var::Vr(r) => *r,
            Var::Name(n) => self.md.by_name(n).map_or(u32::MAX, |v| v.vr),
        }
    }

    /// Checks a whole run of `seq` (the runner's records for it).
    pub fn check(
        md: &'a ModelDescription,
        seq: &Sequence,
        records: &[Record],
    ) -> Result<Summary, String> {
        let mut o = Oracle::new(md);
        let mut next_index = 0usize;
        let mut done = false;
        for rec in records {
            let where_ = |why: String| rec.locate(&seq.name, why);
            if rec.done {
                if rec.index != seq.calls.len() || next_index != seq.calls.len() {
                    return Err(where_(format!(
                        "sequence ended after {next_index} of {} calls",
                        seq.calls.len()
                    )));
                }
                done = true;
                break;
            }
            if rec.cleanup {
                o.housekeeping(rec).map_err(where_)?;
                continue;
            }
            if rec.index != next_index {
                return Err(where_(format!("expected a record for call {next_index}")));
            }
            let call = &seq.calls[rec.index];
            if call.function() != rec.function {
                return Err(where_(format!(
                    "record is for {}, call is {}",
                    rec.function,
                    call.function()
                )));
            }
            o.summary.functions.insert(rec.function.clone());
            o.step(call, rec).map_err(where_)?;
            next_index += 1;
        }
        if !done {
            return Err(format!(
                "sequence `{}`: the runner stopped after {next_index} of {} calls (crash?)",
                seq.name,
                seq.calls.len()
            ));
        }
        Ok(o.summary)
    }

    fn count(&mut self, status: Option<u32>) {
        self.summary.calls += 1;
        if let Some(s) = status {
            if let Some(n) = self.summary.statuses.get_mut(s as usize) {
                *n += 1;
            }
        }
    }

    fn housekeeping(&mut self, rec: &Record) -> Result<(), String> {
        self.count(rec.status);
        self.summary.functions.insert(rec.function.clone());
        let c = rec.c.ok_or("housekeeping record without instance slot")?;
        match rec.function.as_str() {
            "fmi2FreeFMUstate" => {
                let s = rec.s.ok_or("housekeeping free without state slot")?;
                let expect = match &self.inst[c] {
                    Some(i) if i.state != Fatal => A,
                    _ => E,
                };
                self.verify(
                    c,
                    "fmi2FreeFMUstate",
                    expect,
                    rec,
                    "free a live state through its instance",
                )?;
                self.states[s] = None;
                self.transition_on_error(c, rec.status);
            }
            "fmi2FreeInstance" => {
                self.inst[c] = None;
            }
            "fmi2SerializedFMUstateSize" => {
                let s = rec.s.ok_or("housekeeping size without state slot")?;
                let (expect, why) = self.size_expect(c, s, false);
                self.verify(c, "fmi2SerializedFMUstateSize", expect, rec, why)?;
                if let (Some(0), Some(st)) = (rec.size, rec.status) {
                    if st == OK {
                        return Err("serialized size 0 for a live state".into());
                    }
                }
                self.transition_on_error(c, rec.status);
            }
            other => return Err(format!("unexpected housekeeping call {other}")),
        }
        Ok(())
    }

    fn transition_on_error(&mut self, c: usize, status: Option<u32>) {
        if let Some(i) = self.inst[c].as_mut() {
            match status {
                Some(ERROR) if i.state != Fatal => i.state = Error,
                Some(FATAL) => i.state = Fatal,
                _ => {}
            }
        }
    }

    fn step(&mut self, call: &Call, rec: &Record) -> Result<(), String> {
        self.count(rec.status);
        // Instance-less functions first.
        match call {
            Call::GetTypesPlatform => {
                return match rec.text.as_deref() {
                    Some("default") => Ok(()),
                    other => Err(format!(
                        "returned {other:?}, the standard's value is \"default\""
                    )),
                }
            }
            Call::GetVersion => {
                return match rec.text.as_deref() {
                    Some("2.0") => Ok(()),
                    other => Err(format!(
                        "returned {other:?}, the standard's value is \"2.0\""
                    )),
                }
            }
            Call::Instantiate {
                c,
                name,
                guid,
                fmu_type,
                callbacks,
                ..
            } => return self.instantiate(*c, name, guid, *fmu_type, *callbacks, rec),
            Call::FreeInstance { c } => {
                if self.inst[*c].is_none() {
                    self.kind("free-null-instance");
                }
                self.inst[*c] = None;
                return Ok(());
            }
            _ => {}
        }
        let c = call.slots()[0].1;
        let function = call.function();
        let Some(inst) = self.inst[c].clone() else {
            self.kind("null-component");
            return self.verify(c, function, E, rec, "NULL component");
        };
        if !allowed_in(function, inst.state) {
            self.kind("illegal-order");
            self.verify(
                c,
                function,
                E,
                rec,
                "not allowed in this state by the table of §4.2.4",
            )?;
            self.transition_on_error(c, rec.status);
            return Ok(());
        }
        let status = rec.status.unwrap_or(FATAL);
        let good = status == OK || status == WARNING;
        let caps = self.md.capabilities;
        match call {
            Call::SetDebugLogging {
                categories,
                null_array,
                ..
            } => {
                let known = categories
                    .iter()
                    .all(|k| self.md.log_categories.contains(k));
                let (e, why) = if *null_array && !categories.is_empty() {
                    self.kind("null-array");
                    (R, "NULL categories")
                } else if !known {
                    self.kind("unknown-log-category");
                    (A | R, "unknown category")
                } else {
                    (A, "known categories")
                };
                self.verify(c, function, e, rec, why)?;
            }
            Call::SetupExperiment {
                tolerance,
                start,
                stop,
                ..
            } => {
                let bad_start = !start.0.is_finite();
                let bad_stop = stop.is_some_and(|s| !s.0.is_finite() || s.0 < start.0);
                let odd_tol = tolerance.is_some_and(|t| !(t.0.is_finite() && t.0 > 0.0));
                let (e, why) = if bad_start || bad_stop {
                    self.kind("bad-experiment-times");
                    (R, "startTime not finite or stopTime before it")
                } else if odd_tol {
                    self.kind("bad-tolerance");
                    (R, "defined tolerance not positive and finite")
                } else {
                    (A, "valid experiment")
                };
                self.verify(c, function, e, rec, why)?;
                if good {
                    let i = self.inst[c].as_mut().expect("checked");
                    i.start = start.0;
                    i.clock = start.0;
                    i.stop = stop.map(|s| s.0);
                }
            }
            Call::EnterInitializationMode { .. } => {
                self.verify(c, function, A, rec, "legal")?;
                if good {
                    self.inst[c].as_mut().expect("checked").state = InitializationMode;
                }
            }
            Call::ExitInitializationMode { .. } => {
                let e = if inst.wild { A | R } else { A };
                self.verify(c, function, e, rec, "configuration check")?;
                if good {
                    let i = self.inst[c].as_mut().expect("checked");
                    i.state = StepComplete;
                    i.clock = i.start;
                }
            }
            Call::Terminate { .. } => {
                self.verify(c, function, A, rec, "legal")?;
                if good {
                    self.inst[c].as_mut().expect("checked").state = Terminated;
                }
            }
            Call::Reset { .. } => {
                self.kind("reset");
                self.verify(c, function, A, rec, "legal")?;
                if good {
                    let values = self.fresh_values();
                    let i = self.inst[c].as_mut().expect("checked");
                    i.state = Instantiated;
                    i.start = 0.0;
                    i.clock = 0.0;
                    i.stop = None;
                    i.wild = false;
                    i.values = values;
                }
            }
            Call::GetReal {
                vars, null_arrays, ..
            }
            | Call::GetInteger {
                vars, null_arrays, ..
            }
            | Call::GetBoolean {
                vars, null_arrays, ..
            }
            | Call::GetString {
                vars, null_arrays, ..
            } => {
                let ty = match call {
                    Call::GetReal { .. } => VarType::Real,
                    Call::GetInteger { .. } => VarType::Integer,
                    Call::GetBoolean { .. } => VarType::Boolean,
                    _ => VarType::String,
                };
                let vrs: Vec<u32> = vars.iter().map(|v| self.vr_of(v)).collect();
                let mut e = A;
                let mut why = "valid references";
                if *null_arrays && !vrs.is_empty() {
                    self.kind("null-array");
                    e = R;
                    why = "NULL arrays";
                } else {
                    for &vr in &vrs {
                        if self.md.by_vr(ty, vr).is_none() {
                            self.kind(if self.md.variables.iter().any(|v| v.vr == vr) {
                                "wrong-type-vr"
                            } else {
                                "unknown-vr"
                            });
                            e = R;
                            why = "unknown or mistyped value reference";
                        }
                    }
                    // Outputs not yet computed by a step are evaluated on read: extreme
                    // inputs may make that refuse, in any state.
                    if e == A && inst.wild {
                        e = A | R;
                    }
                }
                self.verify(c, function, e, rec, why)?;
                if good && e != R && !*null_arrays {
                    self.check_values(&inst, ty, &vrs, rec)?;
                }
            }
            Call::SetReal {
                vars,
                values,
                null_arrays,
                ..
            } => {
                let vs: Vec<Stored> = values.iter().map(|r| Stored::Real(r.0)).collect();
                self.set(c, &inst, VarType::Real, vars, &vs, *null_arrays, rec)?;
            }
            Call::SetInteger {
                vars,
                values,
                null_arrays,
                ..
            } => {
                let vs: Vec<Stored> = values.iter().map(|&n| Stored::Int(n as i64)).collect();
                self.set(c, &inst, VarType::Integer, vars, &vs, *null_arrays, rec)?;
            }
            Call::SetBoolean {
                vars,
                values,
                null_arrays,
                ..
            } => {
                let vs: Vec<Stored> = values.iter().map(|&n| Stored::Int(n as i64)).collect();
                self.set(c, &inst, VarType::Boolean, vars, &vs, *null_arrays, rec)?;
            }
            Call::SetString {
                vars, null_arrays, ..
            } => {
                let e = if vars.is_empty() {
                    A
                } else if *null_arrays {
                    self.kind("null-array");
                    R
                } else if vars
                    .iter()
                    .all(|v| self.md.by_vr(VarType::String, self.vr_of(v)).is_some())
                {
                    A
                } else {
                    self.kind("wrong-type-vr");
                    R
                };
                self.verify(c, function, e, rec, "String references")?;
            }
            Call::GetFMUstate {
                s, null_pointer, ..
            } => {
                let foreign = self.states[*s].as_ref().is_some_and(|x| x.owner != c);
                let (e, why) = if !caps.can_get_and_set_fmu_state {
                    (R, "canGetAndSetFMUstate is false")
                } else if *null_pointer {
                    self.kind("null-pointer");
                    (R, "NULL FMUstate pointer")
                } else if foreign {
                    self.kind("cross-instance-state");
                    (R, "overwrite a state of another instance")
                } else {
                    (A, "legal")
                };
                self.verify(c, function, e, rec, why)?;
                if good && !*null_pointer {
                    let owner = self.states[*s].as_ref().map_or(c, |x| x.owner);
                    self.states[*s] = Some(Snap {
                        inst: inst.clone(),
                        owner,
                    });
                }
            }
            Call::SetFMUstate { s, .. } => {
                let snap = self.states[*s].clone();
                let (e, why) = match &snap {
                    None => {
                        self.kind("null-fmu-state");
                        (R, "NULL FMUstate")
                    }
                    Some(x) if x.owner != c => {
                        self.kind("cross-instance-state");
                        (R, "state of another instance")
                    }
                    Some(_) => (A, "own state"),
                };
                self.verify(c, function, e, rec, why)?;
                if good {
                    if let Some(x) = snap {
                        let has_logger = inst.has_logger;
                        self.inst[c] = Some(Inst {
                            has_logger,
                            ..x.inst
                        });
                    }
                }
            }
            Call::FreeFMUstate {
                s, null_pointer, ..
            } => {
                let (e, why) = if *null_pointer {
                    self.kind("null-pointer");
                    (A | R, "NULL pointer to FMUstate")
                } else if self.states[*s].is_none() {
                    (A | R, "NULL FMUstate")
                } else if self.states[*s].as_ref().is_some_and(|x| x.owner != c) {
                    self.kind("cross-instance-state");
                    (R, "free a state of another instance")
                } else {
                    (A, "live state")
                };
                self.verify(c, function, e, rec, why)?;
                if good && !*null_pointer {
                    self.states[*s] = None;
                }
            }
            Call::SerializedFMUstateSize { s, null_size, .. } => {
                if *null_size {
                    self.kind("null-pointer");
                }
                let (e, why) = self.size_expect(c, *s, *null_size);
                self.verify(c, function, e, rec, why)?;
                if good && rec.size == Some(0) {
                    return Err("serialized size 0 for a live state".into());
                }
            }
            Call::SerializeFMUstate {
                s,
                b,
                shrink,
                null_buffer,
                ..
            } => {
                let (e, why) = if !caps.can_serialize_fmu_state {
                    (R, "canSerializeFMUstate is false")
                } else if self.states[*s].is_none() {
                    self.kind("null-fmu-state");
                    (R, "NULL FMUstate")
                } else if self.states[*s].as_ref().is_some_and(|x| x.owner != c) {
                    self.kind("cross-instance-state");
                    (R, "state of another instance")
                } else if *null_buffer {
                    self.kind("null-pointer");
                    (R, "NULL buffer")
                } else if *shrink > 0 {
                    self.kind("short-buffer");
                    (R, "buffer shorter than fmi2SerializedFMUstateSize")
                } else {
                    (A, "buffer of the reported size")
                };
                self.verify(c, function, e, rec, why)?;
                if good {
                    self.blobs[*b] = self.states[*s].as_ref().map(|x| x.inst.clone());
                }
            }
            Call::DeSerializeFMUstate {
                b,
                s,
                mutation,
                null_buffer,
                ..
            } => {
                let blob = self.blobs[*b].clone();
                let foreign = self.states[*s].as_ref().is_some_and(|x| x.owner != c);
                let (e, why) = if !caps.can_serialize_fmu_state {
                    (R, "canSerializeFMUstate is false")
                } else if *null_buffer {
                    self.kind("null-pointer");
                    (R, "NULL buffer")
                } else if blob.is_none() {
                    self.kind("empty-blob");
                    (R, "no bytes")
                } else {
                    match mutation {
                        Mutation::None => (A, "bytes as serialized"),
                        Mutation::Pad(_) => {
                            self.kind("padded-blob");
                            (A | R, "trailing bytes")
                        }
                        Mutation::Truncate(_) => {
                            self.kind("truncated-blob");
                            (R, "truncated")
                        }
                        Mutation::Flip { .. } => {
                            self.kind("corrupted-blob");
                            (R, "one byte changed (CRC-detectable)")
                        }
                        Mutation::Empty => {
                            self.kind("empty-blob");
                            (R, "zero bytes")
                        }
                        Mutation::Random { .. } => {
                            self.kind("random-blob");
                            (R, "random bytes")
                        }
                        Mutation::ShortPayload(_)
                        | Mutation::PayloadLength(_)
                        | Mutation::MachineCode(_)
                        | Mutation::NanTime => {
                            self.kind("crafted-blob");
                            (R, "crafted structure with a correct CRC")
                        }
                        Mutation::ModelByte { .. } => {
                            self.kind("damaged-model-data");
                            (A | R, "one byte of the model data changed, CRC recomputed")
                        }
                        Mutation::ModelValue { .. } | Mutation::ModelPath { .. } => {
                            self.kind("crafted-model-value");
                            (
                                A | R,
                                "one value of the model data replaced by an extreme one, CRC \
                                 recomputed (it may be one the loader admits)",
                            )
                        }
                    }
                };
                let (e, why) = if e != R && foreign {
                    self.kind("cross-instance-state");
                    (R, "overwrite a state of another instance")
                } else {
                    (e, why)
                };
                self.verify(c, function, e, rec, why)?;
                if good {
                    let Some(mut restored) = blob else {
                        return Err("accepted an empty buffer".into());
                    };
                    if matches!(
                        mutation,
                        Mutation::ModelByte { .. }
                            | Mutation::ModelValue { .. }
                            | Mutation::ModelPath { .. }
                    ) {
                        // An accepted damaged state may hold any value the model's loader
                        // admits: what follows may refuse, and no value is known any more.
                        restored.wild = true;
                        restored.values.clear();
                    }
                    let owner = self.states[*s].as_ref().map_or(c, |x| x.owner);
                    self.states[*s] = Some(Snap {
                        inst: restored,
                        owner,
                    });
                }
            }
            Call::GetDirectionalDerivative { .. } => {
                let e = if caps.provides_directional_derivative {
                    A | R
                } else {
                    R
                };
                self.kind("unsupported-function");
                self.verify(c, function, e, rec, "providesDirectionalDerivative")?;
            }
            Call::SetRealInputDerivatives { .. } => {
                let e = if caps.can_interpolate_inputs {
                    A | R
                } else {
                    R
                };
                self.kind("unsupported-function");
                self.verify(c, function, e, rec, "canInterpolateInputs")?;
            }
            Call::GetRealOutputDerivatives { .. } => {
                let e = if caps.max_output_derivative_order > 0 {
                    A | R
                } else {
                    R
                };
                self.kind("unsupported-function");
                self.verify(c, function, e, rec, "maxOutputDerivativeOrder")?;
            }
            Call::DoStep { t, h, .. } => {
                let used = rec.t.map_or(f64::NAN, |r| r.0);
                let h = h.0;
                let tol = 1e-9 * inst.clock.abs().max(1.0);
                if !(h.is_finite() && h > 0.0) {
                    self.kind("non-positive-or-non-finite-step");
                }
                if !matches!(t, Time::Next) && used != inst.clock {
                    self.kind("wrong-communication-point");
                }
                // The end of the step against stopTime, with the tolerance of the
                // communication point (FMI 2.0.4 fmi2SetupExperiment: no step past stopTime).
                let end = used + h;
                let past_stop = inst
                    .stop
                    .is_some_and(|stop| end > stop + 1e-9 * stop.abs().max(1.0));
                let in_tolerance = used == inst.clock || (used - inst.clock).abs() <= tol;
                let (e, why) = if !(h.is_finite() && h > 0.0) {
                    (R, "communicationStepSize not positive and finite")
                } else if in_tolerance && !end.is_finite() {
                    self.kind("step-end-overflow");
                    (R, "the end of the step overflows")
                } else if in_tolerance && past_stop {
                    self.kind("step-past-stop-time");
                    (R, "the step ends after stopTime")
                } else if used == inst.clock {
                    if inst.wild || !(TAME_STEP.0..=TAME_STEP.1).contains(&h) {
                        (
                            A | R,
                            "legal step with extreme inputs, parameters or step size",
                        )
                    } else {
                        (A, "legal step")
                    }
                } else if (used - inst.clock).abs() <= tol {
                    (
                        A | R,
                        "communication point within rounding of the expected one",
                    )
                } else {
                    (R, "communication point is not the end of the previous step")
                };
                self.verify(c, function, e, rec, why)?;
                let i = self.inst[c].as_mut().expect("checked");
                if good {
                    i.state = StepComplete;
                    i.clock = used + h;
                } else if status == DISCARD {
                    i.state = StepFailed;
                }
            }
            Call::CancelStep { .. } => unreachable!("never allowed"),
            Call::GetStatus {
                kind, null_value, ..
            }
            | Call::GetRealStatus {
                kind, null_value, ..
            }
            | Call::GetIntegerStatus {
                kind, null_value, ..
            }
            | Call::GetBooleanStatus {
                kind, null_value, ..
            }
            | Call::GetStringStatus {
                kind, null_value, ..
            } => {
                let applicable = matches!(
                    (call, kind),
                    (Call::GetRealStatus { .. }, 2) | (Call::GetBooleanStatus { .. }, 3)
                );
                let (e, why) = if *null_value {
                    self.kind("null-pointer");
                    (R, "NULL value pointer")
                } else if *kind > 3 {
                    self.kind("bad-status-kind");
                    (R, "not an fmi2StatusKind")
                } else if applicable {
                    (A | 1 << DISCARD, "status the slave can give")
                } else {
                    (A | R, "status about asynchronous steps, or of another type")
                };
                self.verify(c, function, e, rec, why)?;
                if good && !*null_value {
                    if let Call::GetRealStatus { kind: 2, .. } = call {
                        let v = rec.reals.first().map_or(f64::NAN, |r| r.0);
                        if v != inst.clock {
                            return Err(format!(
                                "fmi2LastSuccessfulTime = {v}, the last step ended at {}",
                                inst.clock
                            ));
                        }
                    }
                    if let Call::GetBooleanStatus { kind: 3, .. } = call {
                        if !matches!(rec.ints.first(), Some(0) | Some(1)) {
                            return Err(format!("fmi2Terminated = {:?}, not a boolean", rec.ints));
                        }
                    }
                }
            }
            Call::GetTypesPlatform
            | Call::GetVersion
            | Call::Instantiate { .. }
            | Call::FreeInstance { .. } => {
                unreachable!("handled above")
            }
        }
        self.transition_on_error(c, rec.status);
        Ok(())
    }
}
