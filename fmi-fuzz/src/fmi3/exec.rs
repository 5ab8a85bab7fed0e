//! Executes FMI 3.0 call sequences against an FMU's `binaries/x86_64-linux` library and reports
//! every call as a [`Record`], as [`crate::exec`] does for FMI 2.0: FMU states are freed
//! through their instance before it goes (housekeeping records with `cleanup`), so the oracle
//! sees every call the FMU received.

use std::ffi::{c_void, CString};
use std::path::{Path, PathBuf};
use std::ptr::{null, null_mut};

use fmi_sys::fmi3::Fmi3Binding as B;
use fmi_sys::fmi3::*;

use super::{Call3, Guid, Sequence3, Time, Var, SLOTS};
use crate::calls::{Real, Record};
use crate::exec::{c_text, mutate, run_sequence, CallExecutor};
use crate::fmu::{count_message, messages_logged, unpacked, Unpacked};
use crate::md::ModelDescription;

/// An FMI 3.0 FMU ready to call.
pub struct Fmu3 {
    /// The FMI 3.0 functions (those the executor calls checked present at load).
    pub api: Fmi3Binding,
    /// The model description.
    pub md: ModelDescription,
    /// The unpacked directory.
    pub dir: PathBuf,
    /// `file://` URI of the `resources` folder.
    resource_uri: CString,
    _temp: Option<tempfile::TempDir>,
}

/// Where `target/fmu/<model_identifier>-fmi3.fmu` of this workspace is.
pub fn fmu3_path_of(model_identifier: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../target/fmu")
        .join(format!("{model_identifier}-fmi3.fmu"))
        .components()
        .collect()
}

impl Fmu3 {
    /// Opens an `.fmu` (unpacked into a temporary directory) or an unpacked FMU directory.
    pub fn open(path: &Path) -> Result<Fmu3, String> {
        let fmu: Unpacked = unpacked(path, "x86_64-linux")?;
        let binary = fmu.binary.display();
        // SAFETY: loading an FMU runs its initialisers, as any importer does.
        let api = unsafe { Fmi3Binding::new(&fmu.binary) }
            .map_err(|e| format!("cannot load {binary}: {e}"))?;
        let present = [
            ("fmi3GetVersion", api.fmi3GetVersion.is_ok()),
            (
                "fmi3InstantiateCoSimulation",
                api.fmi3InstantiateCoSimulation.is_ok(),
            ),
            ("fmi3DoStep", api.fmi3DoStep.is_ok()),
            (
                "fmi3DeserializeFMUState",
                api.fmi3DeserializeFMUState.is_ok(),
            ),
        ];
        if let Some((f, _)) = present.iter().find(|(_, ok)| !ok) {
            return Err(format!("{binary} does not export {f}"));
        }
        let uri = format!("file://{}/", fmu.dir.join("resources").display());
        Ok(Fmu3 {
            api,
            md: fmu.md,
            resource_uri: CString::new(uri).map_err(|_| "FMU path contains NUL".to_string())?,
            dir: fmu.dir,
            _temp: fmu.temp,
        })
    }
}

unsafe extern "C" fn log_message(
    _env: fmi3InstanceEnvironment,
    _status: fmi3Status,
    _category: fmi3String,
    _message: fmi3String,
) {
    count_message();
}

/// Runs FMI 3.0 sequences; every sequence starts from empty slots and ends with them emptied.
pub struct Executor3<'a> {
    fmu: &'a Fmu3,
    instances: [Option<Instance>; SLOTS],
    states: [Option<State>; SLOTS],
    blobs: [Option<(Vec<u8>, f64)>; SLOTS],
}

struct Instance {
    ptr: fmi3Instance,
    /// The end of the last step as the runner tracked it (`Time::Next`).
    clock: f64,
}

#[derive(Clone, Copy)]
struct State {
    ptr: fmi3FMUState,
    owner: usize,
    clock: f64,
}

/// A `fmi3Set<Type>` of the binding.
type Setter<T> = unsafe fn(
    &Fmi3Binding,
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const T,
    usize,
) -> fmi3Status;

/// A `fmi3Get<Type>` of the binding.
type Getter<T> = unsafe fn(
    &Fmi3Binding,
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut T,
    usize,
) -> fmi3Status;

/// Calls `set` with one value per reference.
///
/// # Safety
/// `inst` NULL or live.
unsafe fn set_values<T>(
    api: &Fmi3Binding,
    set: Setter<T>,
    inst: fmi3Instance,
    vr: &[u32],
    values: &[T],
) -> fmi3Status {
    // SAFETY: both arrays have the length passed with them.
    unsafe {
        set(
            api,
            inst,
            vr.as_ptr(),
            vr.len(),
            values.as_ptr(),
            values.len(),
        )
    }
}

/// Calls `get` into a buffer of one `fill` per reference; the values when it succeeded.
///
/// # Safety
/// `inst` NULL or live.
unsafe fn get_values<T: Copy>(
    api: &Fmi3Binding,
    get: Getter<T>,
    inst: fmi3Instance,
    vr: &[u32],
    fill: T,
) -> (fmi3Status, Option<Vec<T>>) {
    let mut v = vec![fill; vr.len()];
    // SAFETY: both arrays have the length passed with them.
    let st = unsafe { get(api, inst, vr.as_ptr(), vr.len(), v.as_mut_ptr(), v.len()) };
    (st, good(st).then_some(v))
}

fn good(status: fmi3Status) -> bool {
    status == fmi3Status_fmi3OK || status == fmi3Status_fmi3Warning
}

impl CallExecutor for Executor3<'_> {
    type Call = Call3;

    fn execute(&mut self, seq: usize, index: usize, call: &Call3, emit: &mut dyn FnMut(Record)) {
        self.call(seq, index, call, emit);
    }

    fn clear(&mut self, seq: usize, end: usize, emit: &mut dyn FnMut(Record)) {
        let live: Vec<usize> = (0..SLOTS)
            .filter(|&c| self.instances[c].is_some())
            .collect();
        for c in live {
            self.free_instance(c, seq, end, emit);
        }
        self.blobs = Default::default();
    }
}

impl<'a> Executor3<'a> {
    /// Empty slots, ready for the first sequence.
    pub fn new(fmu: &'a Fmu3) -> Self {
        let (instances, states, blobs) = Default::default();
        Executor3 {
            instances,
            states,
            blobs,
            fmu,
        }
    }

    fn instance(&self, c: usize) -> fmi3Instance {
        self.instances[c].as_ref().map_or(null_mut(), |i| i.ptr)
    }

    fn vrs(&self, vars: &[Var]) -> Vec<fmi3ValueReference> {
        vars.iter().map(|v| v.vr_in(&self.fmu.md)).collect()
    }

    /// `set` of `values` to `vars` on `inst` (NULL or live).
    unsafe fn put<T>(
        &self,
        set: Setter<T>,
        inst: fmi3Instance,
        vars: &[Var],
        values: &[T],
    ) -> fmi3Status {
        unsafe { set_values(&self.fmu.api, set, inst, &self.vrs(vars), values) }
    }

    /// `get` of `vars` on `inst` (NULL or live), the buffer prefilled with `fill`.
    unsafe fn take<T: Copy>(
        &self,
        get: Getter<T>,
        inst: fmi3Instance,
        vars: &[Var],
        fill: T,
    ) -> (fmi3Status, Vec<T>) {
        let (st, v) = unsafe { get_values(&self.fmu.api, get, inst, &self.vrs(vars), fill) };
        (st, v.unwrap_or_default())
    }

    /// Frees state slot `s` through the instance that created it (a housekeeping call,
    /// reported) and empties the slot.
    fn free_state(&mut self, s: usize, at: (usize, usize), emit: &mut dyn FnMut(Record)) {
        let Some(mut st) = self.states[s].take() else {
            return;
        };
        let before = messages_logged();
        // SAFETY: a live instance (its states are freed before it is) and a state it created.
        let status = unsafe {
            self.fmu
                .api
                .fmi3FreeFMUState(self.instance(st.owner), &mut st.ptr)
        };
        let messages = messages_logged() - before;
        emit(Record::cleanup(
            at,
            "fmi3FreeFMUState",
            Some(status),
            messages,
            st.owner,
            Some(s),
        ));
    }

    /// Frees the states instance `c` created, through it.
    fn free_states_of(&mut self, c: usize, at: (usize, usize), emit: &mut dyn FnMut(Record)) {
        for s in 0..SLOTS {
            if self.states[s].is_some_and(|st| st.owner == c) {
                self.free_state(s, at, emit);
            }
        }
    }

    /// Frees the states instance `c` created (through it), then the instance.
    fn free_instance(&mut self, c: usize, seq: usize, index: usize, emit: &mut dyn FnMut(Record)) {
        self.free_states_of(c, (seq, index), emit);
        // SAFETY: a live instance, freed once (the slot is emptied).
        unsafe { self.fmu.api.fmi3FreeInstance(self.instance(c)) };
        self.instances[c] = None;
        emit(Record::cleanup(
            (seq, index),
            "fmi3FreeInstance",
            None,
            0,
            c,
            None,
        ));
    }

    /// Runs `sequence` (number `seq` of the run), emitting one record per call and a last one
    /// with `done` set.
    pub fn run(&mut self, seq: usize, sequence: &Sequence3, emit: &mut dyn FnMut(Record)) {
        run_sequence(self, seq, &sequence.calls, emit);
    }

    fn call(&mut self, seq: usize, index: usize, call: &Call3, emit: &mut dyn FnMut(Record)) {
        let inst = call.instance().map_or(null_mut(), |c| self.instance(c));
        let before = messages_logged();
        let mut rec = Record::of_call(seq, index, call.function());
        // A copy of the reference, so that `self` stays free for the housekeeping below.
        let fmu: &Fmu3 = self.fmu;
        let api = &fmu.api;
        // SAFETY (all calls below): arrays have the length passed with them; pointers are NULL
        // or point to live objects of the right type; instances and states are NULL or live.
        let status: Option<fmi3Status> = unsafe {
            match call {
                Call3::GetVersion => {
                    rec.text = c_text(api.fmi3GetVersion());
                    None
                }
                Call3::Instantiate { c, token, logger } => {
                    if self.instances[*c].is_some() {
                        self.free_instance(*c, seq, index, emit);
                    }
                    let name = CString::new(format!("fuzz{c}")).unwrap_or_default();
                    let token = match token {
                        Guid::Valid => {
                            Some(CString::new(self.fmu.md.guid.clone()).unwrap_or_default())
                        }
                        Guid::Null => None,
                        Guid::Text(t) => Some(CString::new(t.clone()).unwrap_or_default()),
                    };
                    let ptr = api.fmi3InstantiateCoSimulation(
                        name.as_ptr(),
                        token.as_ref().map_or(null(), |t| t.as_ptr()),
                        self.fmu.resource_uri.as_ptr(),
                        false,
                        false,
                        false,
                        false,
                        null(),
                        0,
                        null_mut::<c_void>(),
                        if *logger { Some(log_message) } else { None },
                        None,
                    );
                    rec.created = Some(!ptr.is_null());
                    if !ptr.is_null() {
                        self.instances[*c] = Some(Instance { ptr, clock: 0.0 });
                    }
                    None
                }
                Call3::FreeInstance { c } => {
                    // The states go first, through their instance (housekeeping).
                    self.free_states_of(*c, (seq, index), emit);
                    api.fmi3FreeInstance(inst);
                    self.instances[*c] = None;
                    None
                }
                Call3::SetDebugLogging { categories, .. } => {
                    let owned: Vec<CString> = categories
                        .iter()
                        .map(|k| CString::new(k.clone()).unwrap_or_default())
                        .collect();
                    let ptrs: Vec<fmi3String> = owned.iter().map(|k| k.as_ptr()).collect();
                    Some(api.fmi3SetDebugLogging(inst, true, ptrs.len(), ptrs.as_ptr()))
                }
                Call3::EnterConfigurationMode { .. } => Some(api.fmi3EnterConfigurationMode(inst)),
                Call3::ExitConfigurationMode { .. } => Some(api.fmi3ExitConfigurationMode(inst)),
                Call3::EnterInitializationMode { c, start, stop } => {
                    let st = api.fmi3EnterInitializationMode(
                        inst,
                        false,
                        0.0,
                        start.0,
                        stop.is_some(),
                        stop.map_or(0.0, |s| s.0),
                    );
                    if let (true, Some(i)) = (good(st), self.instances[*c].as_mut()) {
                        i.clock = start.0;
                    }
                    Some(st)
                }
                Call3::ExitInitializationMode { .. } => Some(api.fmi3ExitInitializationMode(inst)),
                Call3::EnterStepMode { .. } => Some(api.fmi3EnterStepMode(inst)),
                Call3::DoStep { c, h, t } => {
                    let clock = self.instances[*c].as_ref().map_or(0.0, |i| i.clock);
                    let t = match t {
                        Time::Next => clock,
                        Time::NextPlus(d) => clock + d.0,
                        Time::At(x) => x.0,
                    };
                    // Sentinels the FMU must overwrite: 2 is no C99 bool, NaN no time.
                    let mut flags = [2u8; 3];
                    let mut last = f64::NAN;
                    let st = api.fmi3DoStep(
                        inst,
                        t,
                        h.0,
                        false,
                        (&mut flags[0] as *mut u8).cast(),
                        (&mut flags[1] as *mut u8).cast(),
                        (&mut flags[2] as *mut u8).cast(),
                        &mut last,
                    );
                    rec.t = Some(Real(t));
                    if good(st) {
                        rec.ints = flags.iter().map(|&f| i64::from(f)).collect();
                        rec.reals = vec![Real(last)];
                        if let Some(i) = self.instances[*c].as_mut() {
                            i.clock = t + h.0;
                        }
                    }
                    Some(st)
                }
                Call3::Terminate { .. } => Some(api.fmi3Terminate(inst)),
                Call3::Reset { c } => {
                    let st = api.fmi3Reset(inst);
                    if let Some(i) = self.instances[*c].as_mut() {
                        i.clock = 0.0;
                    }
                    Some(st)
                }
                Call3::GetFloat64 { vars, .. } => {
                    let (st, v) = self.take(B::fmi3GetFloat64, inst, vars, f64::NAN);
                    rec.reals = v.into_iter().map(Real).collect();
                    Some(st)
                }
                Call3::SetFloat64 { vars, values, .. } => {
                    let v: Vec<f64> = values.iter().map(|r| r.0).collect();
                    Some(self.put(B::fmi3SetFloat64, inst, vars, &v))
                }
                Call3::GetInt32 { vars, .. } => {
                    let (st, v) = self.take(B::fmi3GetInt32, inst, vars, 0);
                    rec.ints = v.into_iter().map(i64::from).collect();
                    Some(st)
                }
                Call3::SetInt32 { vars, values, .. } => {
                    Some(self.put(B::fmi3SetInt32, inst, vars, values))
                }
                Call3::GetBoolean { vars, .. } => {
                    let vr = self.vrs(vars);
                    // Bytes, not bool: a value other than 0 or 1 must be visible, not UB.
                    let mut v = vec![2u8; vr.len()];
                    let st = api.fmi3GetBoolean(
                        inst,
                        vr.as_ptr(),
                        vr.len(),
                        v.as_mut_ptr().cast(),
                        v.len(),
                    );
                    if good(st) {
                        rec.ints = v.into_iter().map(i64::from).collect();
                    }
                    Some(st)
                }
                Call3::SetBoolean { vars, values, .. } => {
                    Some(self.put(B::fmi3SetBoolean, inst, vars, values))
                }
                Call3::GetFMUState { c, s } => {
                    let mut ptr = self.states[*s]
                        .filter(|st| st.owner == *c)
                        .map_or(null_mut(), |st| st.ptr);
                    let st = api.fmi3GetFMUState(inst, &mut ptr);
                    if good(st) && !ptr.is_null() {
                        if self.states[*s].is_some_and(|old| old.owner != *c) {
                            // The slot held another instance's state: freed through its owner.
                            self.free_state(*s, (seq, index), emit);
                        }
                        let clock = self.instances[*c].as_ref().map_or(0.0, |i| i.clock);
                        self.states[*s] = Some(State {
                            ptr,
                            owner: *c,
                            clock,
                        });
                    }
                    Some(st)
                }
                Call3::SetFMUState { c, s } => {
                    let ptr = self.states[*s].map_or(null_mut(), |st| st.ptr);
                    let st = api.fmi3SetFMUState(inst, ptr);
                    if good(st) {
                        if let (Some(i), Some(from)) =
                            (self.instances[*c].as_mut(), self.states[*s])
                        {
                            i.clock = from.clock;
                        }
                    }
                    Some(st)
                }
                Call3::FreeFMUState { c, s } => {
                    let mine = self.states[*s].filter(|st| st.owner == *c);
                    let mut ptr = mine.map_or(null_mut(), |st| st.ptr);
                    let st = api.fmi3FreeFMUState(inst, &mut ptr);
                    if mine.is_some() && good(st) {
                        self.states[*s] = None;
                    }
                    Some(st)
                }
                Call3::SerializeFMUState { s, b, .. } => {
                    let state = self.states[*s];
                    let ptr = state.map_or(null_mut(), |st| st.ptr);
                    let mut size = 0usize;
                    let st = api.fmi3SerializedFMUStateSize(inst, ptr, &mut size);
                    if !good(st) {
                        Some(st)
                    } else {
                        let mut bytes = vec![0u8; size];
                        let st = api.fmi3SerializeFMUState(inst, ptr, bytes.as_mut_ptr(), size);
                        rec.size = Some(size);
                        if good(st) {
                            self.blobs[*b] = Some((bytes, state.map_or(0.0, |st| st.clock)));
                        }
                        Some(st)
                    }
                }
                Call3::DeserializeFMUState { c, b, s, mutation } => {
                    let (bytes, clock) = match &self.blobs[*b] {
                        Some((bytes, clock)) => (mutate(bytes, mutation), *clock),
                        None => (Vec::new(), 0.0),
                    };
                    let mine = self.states[*s].filter(|st| st.owner == *c);
                    let mut ptr = mine.map_or(null_mut(), |st| st.ptr);
                    let st =
                        api.fmi3DeserializeFMUState(inst, bytes.as_ptr(), bytes.len(), &mut ptr);
                    rec.size = Some(bytes.len());
                    if good(st) && !ptr.is_null() && mine.is_none() {
                        self.free_state(*s, (seq, index), emit);
                    }
                    if good(st) && !ptr.is_null() {
                        self.states[*s] = Some(State {
                            ptr,
                            owner: *c,
                            clock,
                        });
                    }
                    Some(st)
                }
            }
        };
        rec.status = status;
        rec.null_component = call.instance().is_some()
            && inst.is_null()
            && !matches!(call, Call3::Instantiate { .. });
        rec.messages = messages_logged() - before;
        emit(rec);
    }
}
