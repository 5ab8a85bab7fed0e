//! An independent model of FMI 3.0 Co-Simulation for FMUs without event mode, early return,
//! intermediate update or structural parameters (FMI 3.0 §4.2, the CS state machine; §2.2.3
//! on the statuses; §2.4.7 on which variables may be set in which state), written from the
//! standard and the model description, not from the FMU's code.
//!
//! States: Instantiated, Initialization Mode, Step Mode, Step Discarded (a step returned
//! fmi3Discard), Terminated, Error and Fatal. Configuration Mode exists only with structural
//! parameters and Event Mode only with `hasEventMode="true"`: the model descriptions declare
//! neither, so `fmi3EnterConfigurationMode`, `fmi3ExitConfigurationMode` and
//! `fmi3EnterStepMode` are illegal everywhere. For each call the oracle computes the statuses
//! the standard allows (A = {OK, Warning}, R = {Discard, Error}, E = {Error}):
//!
//! - a function not allowed in the current state, or a NULL instance: E;
//! - an argument the standard or the model description rules out (unknown or mistyped value
//!   reference; an output, local, independent or calculated parameter set; a fixed parameter
//!   set in Step Mode; a value outside `min`/`max` or NaN; a non-positive or non-finite step; a
//!   communication point other than the end of the last step; a step past `stopTime`; a NULL
//!   FMU state; damaged serialized bytes): R;
//! - legal arguments: A; legal but extreme (inputs beyond |1|, parameters away from their
//!   start, ±inf on an unbounded input, steps above 0.1 s) may be refused: A ∪ R;
//! - never fmi3Fatal.
//!
//! After fmi3Error the instance is in Error (left by `fmi3Reset`, `fmi3SetFMUState` or
//! `fmi3FreeInstance`); a discarded `fmi3DoStep` leads to Step Discarded. It also checks: every
//! Float64 read with OK is finite; inputs and parameters read back as last set; Booleans are
//! the bytes 0 or 1; an OK `fmi3DoStep` sets `earlyReturn` and `eventHandlingNeeded` false,
//! `terminateSimulation` to a C99 bool and `lastSuccessfulTime` to the end of the step; a
//! refusal by an instance with a logger is explained by a logged message; the version string is
//! `3.0`; every call of the sequence was executed.

use std::collections::BTreeMap;

use super::{Call3, Guid, Mutation, Sequence3, Var, SLOTS};
use crate::calls::Record;
use crate::md::{ModelDescription, VarType, Variable};
use crate::oracle::{Summary, A, DISCARD, E, ERROR, FATAL, OK, R, WARNING};

/// Largest |input| the model must take without refusing.
const TAME_INPUT: f64 = 1.0;
/// Largest step (s) the model must take without refusing.
const TAME_STEP: f64 = 0.1;
/// Relative rounding allowed on the communication point and on the end of a step against
/// `stopTime` (the FMUs' documented tolerance; far above the rounding of a sum of a million
/// steps, far below any real step).
const ROUNDING: f64 = 1e-9;

fn names(mask: u8) -> String {
    let all = [
        "fmi3OK",
        "fmi3Warning",
        "fmi3Discard",
        "fmi3Error",
        "fmi3Fatal",
    ];
    (0..5)
        .filter(|s| mask & (1 << s) != 0)
        .map(|s| all[s])
        .collect::<Vec<_>>()
        .join("|")
}

/// The states of FMI 3.0 Co-Simulation these FMUs can be in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State3 {
    /// After instantiation or `fmi3Reset`.
    Instantiated,
    /// Between `fmi3EnterInitializationMode` and `fmi3ExitInitializationMode`.
    InitializationMode,
    /// Ready for `fmi3DoStep`.
    StepMode,
    /// A step returned fmi3Discard.
    StepDiscarded,
    /// After `fmi3Terminate`.
    Terminated,
    /// After fmi3Error.
    Error,
    /// After fmi3Fatal.
    Fatal,
}

use State3::*;

/// Whether FMI 3.0 allows `function` in `state` (Co-Simulation without event mode).
pub fn allowed_in(function: &str, state: State3) -> bool {
    let live = state != Fatal;
    match function {
        "fmi3SetDebugLogging" | "fmi3Reset" | "fmi3FreeInstance" => live,
        "fmi3EnterInitializationMode" => state == Instantiated,
        "fmi3ExitInitializationMode" => state == InitializationMode,
        "fmi3DoStep" => state == StepMode,
        "fmi3Terminate" => matches!(state, StepMode | StepDiscarded),
        "fmi3GetFloat64" | "fmi3GetInt32" | "fmi3GetBoolean" => matches!(
            state,
            InitializationMode | StepMode | StepDiscarded | Terminated | Error
        ),
        "fmi3SetFloat64" | "fmi3SetInt32" | "fmi3SetBoolean" => {
            matches!(state, Instantiated | InitializationMode | StepMode)
        }
        "fmi3GetFMUState"
        | "fmi3SetFMUState"
        | "fmi3FreeFMUState"
        | "fmi3SerializeFMUState"
        | "fmi3DeserializeFMUState" => live,
        // Configuration Mode needs structural parameters, Step Mode is entered from Event
        // Mode: neither exists here.
        _ => false,
    }
}

#[derive(Debug, Clone)]
struct Inst {
    state: State3,
    clock: f64,
    stop: Option<f64>,
    wild: bool,
    logger: bool,
    /// Inputs and parameters as last set (None: unknown after an admitted damaged state).
    values: Option<BTreeMap<(VarType, u32), f64>>,
}

/// The oracle for one FMI 3.0 sequence.
pub struct Oracle3<'a> {
    md: &'a ModelDescription,
    inst: [Option<Inst>; SLOTS],
    states: [Option<(Inst, usize)>; SLOTS],
    blobs: [Option<Inst>; SLOTS],
    summary: Summary,
}

impl<'a> Oracle3<'a> {
    fn fresh(&self, logger: bool) -> Inst {
        let values = self
            .md
            .variables
            .iter()
            .filter(|v| v.causality == "input" || v.causality == "parameter")
            .filter_map(|v| Some(((v.ty, v.vr), v.start_number()?)))
            .collect();
        Inst {
            state: Instantiated,
            clock: 0.0,
            stop: None,
            wild: false,
            logger,
            values: Some(values),
        }
    }

    fn kind(&mut self, k: &'static str) {
        self.summary.kinds.insert(k);
    }

    fn variable(&self, ty: VarType, v: &Var) -> Option<&'a Variable> {
        let md = self.md;
        let found = match v {
            Var::Vr(r) => md.variables.iter().find(|x| x.vr == *r),
            Var::Name(n) => md.by_name(n),
        };
        found.filter(|x| x.ty == ty)
    }

    /// Checks the runner's records of one run of `seq`.
    pub fn check(
        md: &'a ModelDescription,
        seq: &Sequence3,
        records: &[Record],
    ) -> Result<Summary, String> {
        let mut o = Oracle3 {
            md,
            inst: Default::default(),
            states: Default::default(),
            blobs: Default::default(),
            summary: Summary::default(),
        };
        let mut next = 0usize;
        for rec in records {
            let at = |why: String| rec.locate(&seq.name, why);
            if rec.done {
                if next != seq.calls.len() {
                    return Err(at(format!(
                        "ended after {next} of {} calls",
                        seq.calls.len()
                    )));
                }
                return Ok(o.summary);
            }
            o.summary.calls += 1;
            if let Some(n) = rec
                .status
                .and_then(|s| o.summary.statuses.get_mut(s as usize))
            {
                *n += 1;
            }
            o.summary.functions.insert(rec.function.clone());
            if rec.cleanup {
                o.housekeeping(rec).map_err(at)?;
                continue;
            }
            let call = seq
                .calls
                .get(rec.index)
                .filter(|c| rec.index == next && c.function() == rec.function)
                .ok_or_else(|| at(format!("expected a record of call {next}")))?;
            o.step(call, rec).map_err(at)?;
            next += 1;
        }
        Err(format!(
            "sequence `{}`: the runner stopped after {next} of {} calls (crash?)",
            seq.name,
            seq.calls.len()
        ))
    }

    fn housekeeping(&mut self, rec: &Record) -> Result<(), String> {
        let c = rec.c.ok_or("housekeeping record without instance slot")?;
        match rec.function.as_str() {
            "fmi3FreeFMUState" => {
                let expect = match &self.inst[c] {
                    Some(i) if i.state != Fatal => A,
                    _ => E,
                };
                self.verify(c, expect, rec, "free a state through its live instance")?;
                if let Some(s) = rec.s {
                    self.states[s] = None;
                }
                Ok(())
            }
            "fmi3FreeInstance" => {
                self.inst[c] = None;
                Ok(())
            }
            other => Err(format!("unexpected housekeeping call {other}")),
        }
    }

    /// Checks `rec.status` against `expect`, the logging rule, and moves the instance to Error
    /// or Fatal as the status says.
    fn verify(&mut self, c: usize, expect: u8, rec: &Record, why: &str) -> Result<(), String> {
        let status = rec.status.ok_or("no status recorded")?;
        if status > FATAL || expect & (1 << status) == 0 {
            return Err(format!(
                "returned {}, expected {} ({why})",
                names(1 << status.min(7)),
                names(expect)
            ));
        }
        if let Some(i) = self.inst[c].as_mut() {
            if status >= DISCARD && i.logger && rec.messages == 0 {
                return Err(format!("refused ({why}) without logging why"));
            }
            if status == ERROR && i.state != Fatal {
                i.state = Error;
            }
        }
        Ok(())
    }

    fn step(&mut self, call: &Call3, rec: &Record) -> Result<(), String> {
        match call {
            Call3::GetVersion => {
                return match rec.text.as_deref() {
                    Some("3.0") => Ok(()),
                    other => Err(format!("returned {other:?}, fmi3Version is \"3.0\"")),
                }
            }
            Call3::Instantiate { c, token, logger } => {
                self.drop_instance(*c);
                let valid = *token == Guid::Valid;
                if !valid {
                    self.kind("wrong-token");
                }
                if rec.created != Some(valid) {
                    return Err(format!(
                        "instance created: {:?}, expected {valid} (instantiation token {token:?})",
                        rec.created
                    ));
                }
                if valid {
                    self.inst[*c] = Some(self.fresh(*logger));
                }
                return Ok(());
            }
            Call3::FreeInstance { c } => {
                if self.inst[*c].is_none() {
                    self.kind("free-null-instance");
                }
                self.drop_instance(*c);
                return Ok(());
            }
            _ => {}
        }
        let c = call.instance().expect("every other call has an instance");
        let function = call.function();
        let Some(inst) = self.inst[c].clone() else {
            self.kind("null-instance");
            return self.verify(c, E, rec, "NULL instance");
        };
        if !allowed_in(function, inst.state) {
            self.kind("illegal-order");
            let why = format!("not allowed in {:?}", inst.state);
            return self.verify(c, E, rec, &why);
        }
        let status = rec.status.unwrap_or(FATAL);
        let good = status == OK || status == WARNING;
        match call {
            Call3::SetDebugLogging { categories, .. } => {
                let known = categories
                    .iter()
                    .all(|k| self.md.log_categories.contains(k));
                if !known {
                    self.kind("unknown-log-category");
                }
                self.verify(c, if known { A } else { A | R }, rec, "log categories")?;
            }
            Call3::EnterInitializationMode { start, stop, .. } => {
                let bad =
                    !start.0.is_finite() || stop.is_some_and(|s| !s.0.is_finite() || s.0 < start.0);
                if bad {
                    self.kind("bad-experiment-times");
                }
                let e = if bad { R } else { A };
                self.verify(c, e, rec, "startTime finite, stopTime not before it")?;
                if good {
                    let i = self.inst[c].as_mut().expect("live");
                    i.state = InitializationMode;
                    i.clock = start.0;
                    i.stop = stop.map(|s| s.0);
                }
            }
            Call3::ExitInitializationMode { .. } => {
                let e = if inst.wild { A | R } else { A };
                self.verify(c, e, rec, "configuration check")?;
                if good {
                    self.inst[c].as_mut().expect("live").state = StepMode;
                }
            }
            Call3::DoStep { h, .. } => self.do_step(c, &inst, h.0, rec)?,
            Call3::Terminate { .. } => {
                self.verify(c, A, rec, "legal")?;
                if good {
                    self.inst[c].as_mut().expect("live").state = Terminated;
                }
            }
            Call3::Reset { .. } => {
                self.kind("reset");
                self.verify(c, A, rec, "legal")?;
                if good {
                    self.inst[c] = Some(self.fresh(inst.logger));
                }
            }
            Call3::GetFloat64 { vars, .. } => self.get(c, &inst, VarType::Real, vars, rec)?,
            Call3::GetInt32 { vars, .. } => self.get(c, &inst, VarType::Integer, vars, rec)?,
            Call3::GetBoolean { vars, .. } => self.get(c, &inst, VarType::Boolean, vars, rec)?,
            Call3::SetFloat64 { vars, values, .. } => {
                let v: Vec<f64> = values.iter().map(|r| r.0).collect();
                self.set(c, &inst, VarType::Real, vars, &v, rec)?
            }
            Call3::SetInt32 { vars, values, .. } => {
                let v: Vec<f64> = values.iter().map(|&x| f64::from(x)).collect();
                self.set(c, &inst, VarType::Integer, vars, &v, rec)?
            }
            Call3::SetBoolean { vars, values, .. } => {
                let v: Vec<f64> = values.iter().map(|&x| f64::from(u8::from(x))).collect();
                self.set(c, &inst, VarType::Boolean, vars, &v, rec)?
            }
            Call3::GetFMUState { s, .. } => {
                self.verify(c, A, rec, "canGetAndSetFMUState")?;
                if good {
                    self.states[*s] = Some((inst.clone(), c));
                }
            }
            Call3::SetFMUState { s, .. } => {
                let (e, why) = self.state_expect(c, *s);
                self.verify(c, e, rec, why)?;
                if good {
                    let (mut saved, _) = self.states[*s].clone().expect("checked");
                    saved.logger = inst.logger;
                    self.inst[c] = Some(saved);
                }
            }
            Call3::FreeFMUState { s, .. } => {
                // Freeing NULL is a no-op the standard allows.
                self.verify(c, A, rec, "free a state or NULL")?;
                if good && self.states[*s].as_ref().is_some_and(|(_, o)| *o == c) {
                    self.states[*s] = None;
                }
            }
            Call3::SerializeFMUState { s, b, .. } => {
                let (e, why) = self.state_expect(c, *s);
                self.verify(c, e, rec, why)?;
                if good {
                    if rec.size == Some(0) {
                        return Err("serialized state of 0 bytes".into());
                    }
                    self.blobs[*b] = self.states[*s].clone().map(|(i, _)| i);
                }
            }
            Call3::DeserializeFMUState { b, s, mutation, .. } => {
                let (e, known, why) = match (&self.blobs[*b], mutation) {
                    (None, _) => {
                        self.kind("empty-blob");
                        (R, false, "zero bytes")
                    }
                    (Some(_), Mutation::None) => (A, true, "bytes as serialized"),
                    (
                        Some(_),
                        Mutation::Truncate(_)
                        | Mutation::Flip { .. }
                        | Mutation::Pad(_)
                        | Mutation::Empty
                        | Mutation::Random { .. },
                    ) => {
                        self.kind("damaged-frame");
                        (R, false, "bytes damaged outside a valid frame")
                    }
                    (Some(_), _) => {
                        self.kind("damaged-model-data");
                        (A | R, false, "a valid frame around changed model data")
                    }
                };
                self.verify(c, e, rec, why)?;
                if good {
                    let mut saved = self.blobs[*b].clone().expect("checked");
                    if !known {
                        saved.values = None;
                    }
                    self.states[*s] = Some((saved, c));
                }
            }
            Call3::EnterConfigurationMode { .. }
            | Call3::ExitConfigurationMode { .. }
            | Call3::EnterStepMode { .. } => {
                unreachable!("allowed nowhere")
            }
            Call3::GetVersion | Call3::Instantiate { .. } | Call3::FreeInstance { .. } => {
                unreachable!("handled above")
            }
        }
        Ok(())
    }

    /// What instance `c` may answer when handed the FMU state of slot `s` (set or serialize).
    fn state_expect(&mut self, c: usize, s: usize) -> (u8, &'static str) {
        match &self.states[s] {
            None => {
                self.kind("null-fmu-state");
                (R, "NULL FMU state")
            }
            // A state belongs to the instance that made it (and is freed with it): another
            // instance may use it or refuse it.
            Some((_, owner)) if *owner != c => {
                self.kind("cross-instance-state");
                (A | R, "a state of another instance of the same FMU")
            }
            Some(_) => (A, "a state of this instance"),
        }
    }

    fn drop_instance(&mut self, c: usize) {
        self.inst[c] = None;
        for s in self.states.iter_mut() {
            if s.as_ref().is_some_and(|(_, o)| *o == c) {
                *s = None;
            }
        }
    }

    fn do_step(&mut self, c: usize, inst: &Inst, h: f64, rec: &Record) -> Result<(), String> {
        let t = rec.t.map_or(f64::NAN, |t| t.0);
        // Importers sum step sizes, so a point within rounding of the expected one may be
        // accepted; these FMUs document a relative 1e-9 for the point and for stopTime.
        let rounding = |x: f64| ROUNDING * x.abs().max(1.0);
        let near = (t - inst.clock).abs() <= rounding(inst.clock);
        let (e, why) = if !(h.is_finite() && h > 0.0) {
            self.kind("non-positive-or-non-finite-step");
            (R, "step size not positive and finite")
        } else if !near {
            self.kind("wrong-communication-point");
            (
                R,
                "currentCommunicationPoint is not the end of the last step",
            )
        } else if !(t + h).is_finite() {
            self.kind("step-end-overflow");
            (R, "the end of the step overflows")
        } else if inst.stop.is_some_and(|stop| t + h > stop + rounding(stop)) {
            self.kind("step-past-stop-time");
            (R, "the step ends after stopTime")
        } else if t != inst.clock {
            self.kind("rounded-communication-point");
            (
                A | R,
                "currentCommunicationPoint within rounding of the end of the last step",
            )
        } else if h > TAME_STEP || inst.wild {
            (A | R, "legal but large step or extreme inputs")
        } else {
            (A, "legal step")
        };
        self.verify(c, e, rec, why)?;
        match rec.status {
            Some(OK | WARNING) => {
                let [event, terminate, early] = rec.ints[..] else {
                    return Err(format!("output flags {:?}", rec.ints));
                };
                if event != 0 || early != 0 || !(terminate == 0 || terminate == 1) {
                    return Err(format!(
                        "eventHandlingNeeded={event}, terminateSimulation={terminate}, \
                         earlyReturn={early}: expected 0, a C99 bool, 0 (no event mode, no \
                         early return)"
                    ));
                }
                let last = rec.reals.first().map_or(f64::NAN, |r| r.0);
                if last != t + h {
                    return Err(format!(
                        "lastSuccessfulTime = {last}, the full step ends at {}",
                        t + h
                    ));
                }
                self.inst[c].as_mut().expect("live").clock = t + h;
            }
            Some(DISCARD) => self.inst[c].as_mut().expect("live").state = StepDiscarded,
            _ => {}
        }
        Ok(())
    }

    fn get(
        &mut self,
        c: usize,
        inst: &Inst,
        ty: VarType,
        vars: &[Var],
        rec: &Record,
    ) -> Result<(), String> {
        let found: Option<Vec<&Variable>> = vars.iter().map(|v| self.variable(ty, v)).collect();
        let (e, why) = match (&found, inst.state) {
            (None, _) => {
                self.kind("unknown-or-mistyped-vr");
                (R, "a reference no variable of this type has")
            }
            // The standard allows getters in Error for diagnosis only; refusing is fine.
            (Some(_), Error) => (A | E, "diagnostic read in Error"),
            (Some(_), _) => (A, "known variables"),
        };
        self.verify(c, e, rec, why)?;
        let (Some(found), Some(OK | WARNING)) = (found, rec.status) else {
            return Ok(());
        };
        let read: Vec<f64> = match ty {
            VarType::Real => rec.reals.iter().map(|r| r.0).collect(),
            _ => rec.ints.iter().map(|&x| x as f64).collect(),
        };
        if read.len() != found.len() {
            return Err(format!(
                "{} values read for {} variables",
                read.len(),
                found.len()
            ));
        }
        for (v, x) in found.iter().zip(read) {
            if !x.is_finite() {
                return Err(format!("`{}` = {x} read with OK", v.name));
            }
            if ty == VarType::Boolean && x != 0.0 && x != 1.0 {
                return Err(format!("`{}` = byte {x}, not a C99 bool", v.name));
            }
            let expected = inst.values.as_ref().and_then(|m| m.get(&(ty, v.vr)));
            if let Some(&want) = expected {
                if x != want {
                    return Err(format!("`{}` reads {x}, was set to {want}", v.name));
                }
            }
        }
        Ok(())
    }

    fn set(
        &mut self,
        c: usize,
        inst: &Inst,
        ty: VarType,
        vars: &[Var],
        values: &[f64],
        rec: &Record,
    ) -> Result<(), String> {
        let mut e = A;
        let mut why = "settable variables, values in range";
        let mut wild = false;
        for (v, &x) in vars.iter().zip(values) {
            let Some(var) = self.variable(ty, v) else {
                self.kind("unknown-or-mistyped-vr");
                (e, why) = (R, "a reference no variable of this type has");
                break;
            };
            let settable = match var.causality.as_str() {
                "input" => true,
                "parameter" => var.variability == "tunable" || inst.state != StepMode,
                _ => false,
            };
            if !settable {
                self.kind("set-not-settable");
                (e, why) = (
                    R,
                    "an output, local, independent or fixed-after-initialization variable",
                );
                break;
            }
            if x.is_nan() || var.min.is_some_and(|m| x < m) || var.max.is_some_and(|m| x > m) {
                self.kind(if x.is_nan() { "nan" } else { "out-of-range" });
                (e, why) = (R, "NaN or outside min/max");
                break;
            }
            let start = var.start_number();
            if (var.causality == "input" && x.abs() > TAME_INPUT)
                || (var.causality == "parameter" && start != Some(x))
            {
                if x.is_infinite() {
                    self.kind("inf");
                }
                wild = true;
                e = A | R;
                why = "legal but extreme values";
            }
        }
        self.verify(c, e, rec, why)?;
        if matches!(rec.status, Some(OK | WARNING)) {
            let keys: Vec<(VarType, u32)> = vars
                .iter()
                .filter_map(|v| self.variable(ty, v).map(|var| (ty, var.vr)))
                .collect();
            let i = self.inst[c].as_mut().expect("live");
            i.wild |= wild;
            if let Some(m) = i.values.as_mut() {
                m.extend(keys.into_iter().zip(values.iter().copied()));
            }
        }
        Ok(())
    }
}
