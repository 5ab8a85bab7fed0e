//! Executes FMI 3.0 call sequences against an FMU's `binaries/x86_64-linux` library and reports
//! every call as a [`Record`], as [`crate::exec`] does for FMI 2.0: FMU states are freed
//! through their instance before it goes (housekeeping records with `cleanup`), so the oracle
//! sees every call the FMU received.

use std::ffi::{c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::ptr::{null, null_mut};

use fmi_sys::fmi3::*;

use super::{Call3, Guid, Sequence3, Time, Var, SLOTS};
use crate::calls::{Real, Record};
use crate::exec::mutate;
use crate::fmu::{count_message, messages_logged, unpack};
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
        let (dir, temp) = if path.is_dir() {
            (path.to_path_buf(), None)
        } else {
            let temp = tempfile::Builder::new()
                .prefix("fmi-fuzz3-")
                .tempdir()
                .map_err(|e| format!("cannot create a temporary directory: {e}"))?;
            unpack(path, temp.path())?;
            (temp.path().to_path_buf(), Some(temp))
        };
        let md_path = dir.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&md_path)
            .map_err(|e| format!("cannot read {}: {e}", md_path.display()))?;
        let md = ModelDescription::parse(&xml)?;
        let binary = dir
            .join("binaries/x86_64-linux")
            .join(format!("{}.so", md.model_identifier));
        // SAFETY: loading an FMU runs its initialisers; that is what an importer does.
        let api = unsafe { Fmi3Binding::new(&binary) }
            .map_err(|e| format!("cannot load {}: {e}", binary.display()))?;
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
            return Err(format!("{} does not export {f}", binary.display()));
        }
        let uri = format!("file://{}/", dir.join("resources").display());
        Ok(Fmu3 {
            api,
            md,
            resource_uri: CString::new(uri).map_err(|_| "FMU path contains NUL".to_string())?,
            dir,
            _temp: temp,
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

struct Instance {
    ptr: fmi3Instance,
    start: f64,
    clock: f64,
}

#[derive(Clone, Copy)]
struct State {
    ptr: fmi3FMUState,
    owner: usize,
    clock: f64,
}

/// Runs FMI 3.0 sequences; every sequence starts from empty slots and ends with them emptied.
pub struct Executor3<'a> {
    fmu: &'a Fmu3,
    instances: [Option<Instance>; SLOTS],
    states: [Option<State>; SLOTS],
    blobs: [Option<(Vec<u8>, f64)>; SLOTS],
}

fn good(status: fmi3Status) -> bool {
    status == fmi3Status_fmi3OK || status == fmi3Status_fmi3Warning
}

impl<'a> Executor3<'a> {
    /// An executor with empty slots.
    pub fn new(fmu: &'a Fmu3) -> Self {
        Executor3 {
            fmu,
            instances: Default::default(),
            states: [None; SLOTS],
            blobs: Default::default(),
        }
    }

    fn instance(&self, c: usize) -> fmi3Instance {
        self.instances[c].as_ref().map_or(null_mut(), |i| i.ptr)
    }

    fn vrs(&self, vars: &[Var]) -> Vec<fmi3ValueReference> {
        vars.iter()
            .map(|v| match v {
                Var::Vr(r) => *r,
                Var::Name(n) => self.fmu.md.by_name(n).map_or(u32::MAX, |v| v.vr),
            })
            .collect()
    }

    /// Frees the states instance `c` created (through it), then the instance.
    fn free_instance(&mut self, c: usize, seq: usize, index: usize, emit: &mut dyn FnMut(Record)) {
        let ptr = self.instance(c);
        for s in 0..SLOTS {
            let Some(mut st) = self.states[s].filter(|st| st.owner == c) else {
                continue;
            };
            let before = messages_logged();
            // SAFETY: a live instance and a state it created.
            let status = unsafe { self.fmu.api.fmi3FreeFMUState(ptr, &mut st.ptr) };
            self.states[s] = None;
            emit(Record {
                seq,
                index,
                function: "fmi3FreeFMUState".into(),
                status: Some(status),
                messages: messages_logged() - before,
                cleanup: true,
                c: Some(c),
                s: Some(s),
                ..Record::default()
            });
        }
        // SAFETY: a live instance, freed once (the slot is emptied).
        unsafe { self.fmu.api.fmi3FreeInstance(ptr) };
        self.instances[c] = None;
        emit(Record {
            seq,
            index,
            function: "fmi3FreeInstance".into(),
            cleanup: true,
            c: Some(c),
            ..Record::default()
        });
    }

    /// Runs `sequence` (number `seq` of the run), emitting one record per call and a last one
    /// with `done` set.
    pub fn run(&mut self, seq: usize, sequence: &Sequence3, emit: &mut dyn FnMut(Record)) {
        for (index, call) in sequence.calls.iter().enumerate() {
            self.call(seq, index, call, emit);
        }
        let end = sequence.calls.len();
        for c in 0..SLOTS {
            if self.instances[c].is_some() {
                self.free_instance(c, seq, end, emit);
            }
        }
        self.blobs = Default::default();
        emit(Record {
            seq,
            index: end,
            done: true,
            ..Record::default()
        });
    }

    fn call(&mut self, seq: usize, index: usize, call: &Call3, emit: &mut dyn FnMut(Record)) {
        let api = &self.fmu.api;
        let mut rec = Record {
            seq,
            index,
            function: call.function().into(),
            ..Record::default()
        };
        let before = messages_logged();
        let inst = call.instance().map_or(null_mut(), |c| self.instance(c));
        // SAFETY (all calls below): arrays have the length passed with them; pointers are NULL
        // or point to live objects of the right type; instances and states are NULL or live.
        let status: Option<fmi3Status> = unsafe {
            match call {
                Call3::GetVersion => {
                    let p = api.fmi3GetVersion();
                    rec.text =
                        (!p.is_null()).then(|| CStr::from_ptr(p).to_string_lossy().into_owned());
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
                        self.instances[*c] = Some(Instance {
                            ptr,
                            start: 0.0,
                            clock: 0.0,
                        });
                    }
                    None
                }
                Call3::FreeInstance { c } => {
                    if self.instances[*c].is_some() {
                        // The states go first, through their instance (housekeeping).
                        let ptr = self.instance(*c);
                        for s in 0..SLOTS {
                            if let Some(mut st) = self.states[s].filter(|st| st.owner == *c) {
                                let b = messages_logged();
                                let status = api.fmi3FreeFMUState(ptr, &mut st.ptr);
                                self.states[s] = None;
                                emit(Record {
                                    seq,
                                    index,
                                    function: "fmi3FreeFMUState".into(),
                                    status: Some(status),
                                    messages: messages_logged() - b,
                                    cleanup: true,
                                    c: Some(*c),
                                    s: Some(s),
                                    ..Record::default()
                                });
                            }
                        }
                    }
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
                    if good(st) {
                        if let Some(i) = self.instances[*c].as_mut() {
                            i.start = start.0;
                            i.clock = start.0;
                        }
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
                        i.start = 0.0;
                        i.clock = 0.0;
                    }
                    Some(st)
                }
                Call3::GetFloat64 { vars, .. } => {
                    let vr = self.vrs(vars);
                    let mut v = vec![f64::NAN; vr.len()];
                    let st =
                        api.fmi3GetFloat64(inst, vr.as_ptr(), vr.len(), v.as_mut_ptr(), v.len());
                    if good(st) {
                        rec.reals = v.into_iter().map(Real).collect();
                    }
                    Some(st)
                }
                Call3::SetFloat64 { vars, values, .. } => {
                    let vr = self.vrs(vars);
                    let v: Vec<f64> = values.iter().map(|r| r.0).collect();
                    Some(api.fmi3SetFloat64(inst, vr.as_ptr(), vr.len(), v.as_ptr(), v.len()))
                }
                Call3::GetInt32 { vars, .. } => {
                    let vr = self.vrs(vars);
                    let mut v = vec![0i32; vr.len()];
                    let st = api.fmi3GetInt32(inst, vr.as_ptr(), vr.len(), v.as_mut_ptr(), v.len());
                    if good(st) {
                        rec.ints = v.into_iter().map(i64::from).collect();
                    }
                    Some(st)
                }
                Call3::SetInt32 { vars, values, .. } => {
                    let vr = self.vrs(vars);
                    Some(api.fmi3SetInt32(
                        inst,
                        vr.as_ptr(),
                        vr.len(),
                        values.as_ptr(),
                        values.len(),
                    ))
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
                    let vr = self.vrs(vars);
                    Some(api.fmi3SetBoolean(
                        inst,
                        vr.as_ptr(),
                        vr.len(),
                        values.as_ptr(),
                        values.len(),
                    ))
                }
                Call3::GetFMUState { c, s } => {
                    let mut ptr = self.states[*s]
                        .filter(|st| st.owner == *c)
                        .map_or(null_mut(), |st| st.ptr);
                    let st = api.fmi3GetFMUState(inst, &mut ptr);
                    if good(st) && !ptr.is_null() {
                        if let Some(old) = self.states[*s].filter(|old| old.owner != *c) {
                            // The slot held another instance's state: freed through its owner.
                            let mut p = old.ptr;
                            let owner = self.instance(old.owner);
                            let b = messages_logged();
                            let status = api.fmi3FreeFMUState(owner, &mut p);
                            emit(Record {
                                seq,
                                index,
                                function: "fmi3FreeFMUState".into(),
                                status: Some(status),
                                messages: messages_logged() - b,
                                cleanup: true,
                                c: Some(old.owner),
                                s: Some(*s),
                                ..Record::default()
                            });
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
                        if let Some(old) = self.states[*s] {
                            let mut p = old.ptr;
                            let owner = self.instance(old.owner);
                            let status = api.fmi3FreeFMUState(owner, &mut p);
                            emit(Record {
                                seq,
                                index,
                                function: "fmi3FreeFMUState".into(),
                                status: Some(status),
                                cleanup: true,
                                c: Some(old.owner),
                                s: Some(*s),
                                ..Record::default()
                            });
                        }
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
