//! Executes call sequences against a loaded FMU and reports every call as a [`Record`].
//!
//! The executor owns the slots of [`crate::calls`]. It keeps the memory the standard asks the
//! importer to keep (the callback struct stays alive as long as its instance) and cleans up so a
//! replay under valgrind shows only the FMU's own leaks: before an instance is freed (by the
//! sequence, by re-instantiating its slot or at the end) the FMU states it created are freed
//! through it, and those housekeeping calls are reported too (`cleanup`), so the oracle sees
//! every call the FMU received.

use std::ffi::{c_char, CStr, CString};
use std::ptr::{null, null_mut};

use fmi_sys::fmi2::*;

use crate::calls::{Call, Callbacks, Guid, Mutation, Real, Record, Sequence, Time, Var, SLOTS};
use crate::fmu::{messages_logged, Fmu};
use crate::model_data::{self, StateLayout};

/// Status of a call (the C enum).
pub type Status = fmi2Status;

struct InstanceSlot {
    component: fmi2Component,
    // Kept alive for the instance's lifetime: the FMU may keep the pointer.
    _callbacks: Box<fmi2CallbackFunctions>,
    _name: CString,
    start: f64,
    clock: f64,
}

#[derive(Clone, Copy)]
struct StateSlot {
    state: fmi2FMUstate,
    owner: usize,
    start: f64,
    clock: f64,
}

struct Blob {
    bytes: Vec<u8>,
    start: f64,
    clock: f64,
}

/// Runs sequences; every sequence starts from empty slots and ends with them emptied.
pub struct Executor<'a> {
    fmu: &'a Fmu,
    instances: [Option<InstanceSlot>; SLOTS],
    states: [Option<StateSlot>; SLOTS],
    blobs: [Option<Blob>; SLOTS],
}

fn ok(status: Status) -> bool {
    status == fmi2Status_fmi2OK || status == fmi2Status_fmi2Warning
}

/// The text of a C string the FMU returned (None for NULL).
///
/// # Safety
/// `p` NULL or a NUL-terminated string.
pub(crate) unsafe fn c_text(p: *const c_char) -> Option<String> {
    // SAFETY: as the caller promises.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

/// Deterministic bytes for [`Mutation::Random`] (splitmix64).
fn random_bytes(seed: u64, len: usize) -> Vec<u8> {
    let mut x = seed;
    (0..len)
        .map(|_| {
            x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            (z ^ (z >> 31)) as u8
        })
        .collect()
}

/// The bytes handed to `fmi2DeSerializeFMUstate` for `blob` after `mutation`.
pub fn mutate(blob: &[u8], mutation: &Mutation) -> Vec<u8> {
    match *mutation {
        Mutation::None => blob.to_vec(),
        Mutation::Truncate(n) => blob[..n.min(blob.len().saturating_sub(1))].to_vec(),
        Mutation::Flip { at, xor } => {
            let mut b = blob.to_vec();
            if !b.is_empty() {
                let i = at % b.len();
                b[i] ^= if xor == 0 { 0xff } else { xor };
            }
            b
        }
        Mutation::Pad(n) => {
            let mut b = blob.to_vec();
            b.resize(blob.len() + n.max(1), 0);
            b
        }
        Mutation::Empty => Vec::new(),
        Mutation::Random { seed, len } => random_bytes(seed, len.min(1 << 16)),
        Mutation::ShortPayload(n) => craft(blob, |payload| {
            let keep = n.min(payload.len().saturating_sub(1));
            payload.truncate(keep);
        }),
        Mutation::PayloadLength(n) => {
            let Some(layout) = StateLayout::of(blob) else {
                return blob.to_vec();
            };
            let mut b = blob.to_vec();
            let true_len = layout.payload.len() as u64;
            let n = if n == true_len { n ^ 1 } else { n };
            b[layout.length_at..layout.length_at + 8].copy_from_slice(&n.to_le_bytes());
            recompute_crc(&mut b);
            b
        }
        Mutation::MachineCode(n) => craft(blob, |payload| {
            if let Some(first) = payload.first_mut() {
                *first = 7 + n % 249;
            }
        }),
        Mutation::NanTime => craft(blob, |payload| {
            if payload.len() >= 17 {
                payload[9..17].copy_from_slice(&f64::NAN.to_le_bytes());
            }
        }),
        Mutation::ModelByte { at, xor } => craft(blob, |payload| model_byte(payload, at, xor)),
        Mutation::ModelValue { at, value } => craft(blob, |payload| {
            match model_data::decode(payload) {
                Some(mut v) => {
                    let mut k = at % model_data::leaf_count(&v);
                    model_data::replace_leaf(&mut v, &mut k, value);
                    model_data::encode_into(payload, &v);
                }
                // Not CBOR: the byte-level damage is what is left to try. The mask depends on
                // `at` so that the fallback does not flip the same bits every time.
                None => model_byte(payload, at, (at as u8).rotate_left(3) | 1),
            }
        }),
        Mutation::ModelPath { ref path, value } => craft(blob, |payload| {
            // A stale hand-written entry must not pass as a no-op: the runner stops, naming it.
            let Some(mut v) = model_data::decode(payload) else {
                panic!("mutation model_path `{path}`: the model data is not one CBOR item");
            };
            if let Err(e) = model_data::set_path(&mut v, path, value) {
                panic!("mutation model_path: {e}");
            }
            model_data::encode_into(payload, &v);
        }),
    }
}

/// XORs one byte of the model data (past the fixed fields) with `xor` (0 = 0xff).
fn model_byte(payload: &mut [u8], at: usize, xor: u8) {
    let fixed = model_data::FIXED_PAYLOAD_BYTES;
    if payload.len() > fixed {
        let i = fixed + at % (payload.len() - fixed);
        payload[i] ^= if xor == 0 { 0xff } else { xor };
    }
}

/// Replaces the trailing CRC-32 with that of everything before it.
fn recompute_crc(b: &mut [u8]) {
    let end = b.len() - 4;
    let crc = crc32fast::hash(&b[..end]);
    b[end..].copy_from_slice(&crc.to_le_bytes());
}

/// The blob with its payload changed by `f`, the length field and the CRC made to match.
fn craft(blob: &[u8], f: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let Some(layout) = StateLayout::of(blob) else {
        return blob.to_vec();
    };
    let mut payload = layout.payload.to_vec();
    f(&mut payload);
    let mut b = blob[..layout.length_at].to_vec();
    b.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    b.extend_from_slice(&payload);
    b.extend_from_slice(&[0; 4]);
    recompute_crc(&mut b);
    b
}

/// The version-specific half of an executor; [`run_sequence`] is the shared half.
pub trait CallExecutor {
    /// One call of the sequence format.
    type Call;
    /// Executes call `index` of sequence `seq`, emitting its record (and any housekeeping).
    fn execute(
        &mut self,
        seq: usize,
        index: usize,
        call: &Self::Call,
        emit: &mut dyn FnMut(Record),
    );
    /// Frees every instance left (its states first, reported as housekeeping of call `end`)
    /// and forgets the blobs.
    fn clear(&mut self, seq: usize, end: usize, emit: &mut dyn FnMut(Record));
}

/// Runs the calls of sequence `seq` on `x`, then empties every slot and emits the `done`
/// record.
pub fn run_sequence<X: CallExecutor>(
    x: &mut X,
    seq: usize,
    calls: &[X::Call],
    emit: &mut dyn FnMut(Record),
) {
    for (index, call) in calls.iter().enumerate() {
        x.execute(seq, index, call, emit);
    }
    x.clear(seq, calls.len(), emit);
    emit(Record::done(seq, calls.len()));
}

impl CallExecutor for Executor<'_> {
    type Call = Call;

    fn execute(&mut self, seq: usize, index: usize, call: &Call, emit: &mut dyn FnMut(Record)) {
        self.call(seq, index, call, emit);
    }

    fn clear(&mut self, seq: usize, end: usize, emit: &mut dyn FnMut(Record)) {
        for c in 0..SLOTS {
            if self.instances[c].is_some() {
                self.free_instance(c, seq, end, true, emit);
            }
        }
        // States whose owner is gone cannot be freed through it; none should be left.
        self.blobs = Default::default();
    }
}

impl<'a> Executor<'a> {
    /// An executor with empty slots.
    pub fn new(fmu: &'a Fmu) -> Self {
        Executor {
            fmu,
            instances: Default::default(),
            states: [None; SLOTS],
            blobs: Default::default(),
        }
    }

    fn component(&self, c: usize) -> fmi2Component {
        self.instances[c]
            .as_ref()
            .map_or(null_mut(), |i| i.component)
    }

    fn vrs(&self, vars: &[Var]) -> Vec<fmi2ValueReference> {
        vars.iter().map(|v| v.vr_in(&self.fmu.md)).collect()
    }

    /// Frees the states created by instance `c` through it, reporting each call.
    fn free_states_of(&mut self, c: usize, seq: usize, index: usize, emit: &mut dyn FnMut(Record)) {
        let api = &self.fmu.api;
        let component = self.component(c);
        for s in 0..SLOTS {
            let Some(slot) = self.states[s] else { continue };
            if slot.owner != c {
                continue;
            }
            let mut state = slot.state;
            let before = messages_logged();
            // SAFETY: a state this instance returned, not freed yet.
            let status = unsafe { api.fmi2FreeFMUstate(component, &mut state) };
            let messages = messages_logged() - before;
            emit(Record {
                null_component: component.is_null(),
                ..Record::cleanup(
                    (seq, index),
                    "fmi2FreeFMUstate",
                    Some(status),
                    messages,
                    c,
                    Some(s),
                )
            });
            // Whatever it answered, the slot is not used again (no double free).
            self.states[s] = None;
        }
    }

    fn free_instance(
        &mut self,
        c: usize,
        seq: usize,
        index: usize,
        cleanup: bool,
        emit: &mut dyn FnMut(Record),
    ) {
        self.free_states_of(c, seq, index, emit);
        let component = self.component(c);
        let before = messages_logged();
        // SAFETY: NULL or a live instance; the slot is emptied right after.
        unsafe { self.fmu.api.fmi2FreeInstance(component) };
        emit(Record {
            seq,
            index,
            function: "fmi2FreeInstance".into(),
            null_component: component.is_null(),
            messages: messages_logged() - before,
            cleanup,
            c: Some(c),
            ..Record::default()
        });
        self.instances[c] = None;
    }

    /// Runs `sequence` (number `seq` of the run), handing each record to `emit`; ends with
    /// every slot emptied and a `done` record.
    pub fn run(&mut self, seq: usize, sequence: &Sequence, emit: &mut dyn FnMut(Record)) {
        run_sequence(self, seq, &sequence.calls, emit);
    }

    fn call(&mut self, seq: usize, index: usize, call: &Call, emit: &mut dyn FnMut(Record)) {
        let fmu = self.fmu;
        let api = &fmu.api;
        let mut rec = Record::of_call(seq, index, call.function());
        let before = messages_logged();
        let c_of = |c: &usize| self.component(*c);
        // SAFETY (all calls below): arrays have the length passed with them; pointers are NULL
        // or point to live objects of the right type; components and states are NULL or live.
        let status: Option<Status> = unsafe {
            match call {
                Call::GetTypesPlatform => {
                    rec.text = c_text(api.fmi2GetTypesPlatform());
                    None
                }
                Call::GetVersion => {
                    rec.text = c_text(api.fmi2GetVersion());
                    None
                }
                Call::Instantiate {
                    c,
                    name,
                    guid,
                    fmu_type,
                    callbacks,
                    logging_on,
                } => {
                    if self.instances[*c].is_some() {
                        self.free_instance(*c, seq, index, true, emit);
                    }
                    let name = CString::new(name.clone().unwrap_or_else(|| format!("fuzz{c}")))
                        .unwrap_or_default();
                    let guid_c = match guid {
                        Guid::Valid => Some(CString::new(fmu.md.guid.clone()).unwrap_or_default()),
                        Guid::Null => None,
                        Guid::Text(t) => Some(CString::new(t.clone()).unwrap_or_default()),
                    };
                    let mut functions = Box::new(fmi2CallbackFunctions {
                        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
                        allocateMemory: Some(libc::calloc),
                        freeMemory: Some(libc::free),
                        stepFinished: None,
                        componentEnvironment: null_mut(),
                    });
                    match callbacks {
                        Callbacks::Full | Callbacks::Null => {}
                        Callbacks::NoLogger => functions.logger = None,
                        Callbacks::NoMemory => {
                            functions.allocateMemory = None;
                            functions.freeMemory = None;
                        }
                    }
                    let fptr: *const fmi2CallbackFunctions = if *callbacks == Callbacks::Null {
                        null()
                    } else {
                        &*functions
                    };
                    let component = api.fmi2Instantiate(
                        name.as_ptr(),
                        *fmu_type,
                        guid_c.as_ref().map_or(null(), |g| g.as_ptr()),
                        fmu.resource_uri.as_ptr(),
                        fptr,
                        0,
                        *logging_on as fmi2Boolean,
                    );
                    rec.created = Some(!component.is_null());
                    if !component.is_null() {
                        self.instances[*c] = Some(InstanceSlot {
                            component,
                            _callbacks: functions,
                            _name: name,
                            start: 0.0,
                            clock: 0.0,
                        });
                    }
                    None
                }
                Call::FreeInstance { c } => {
                    self.free_instance(*c, seq, index, false, emit);
                    return;
                }
                Call::SetDebugLogging {
                    c,
                    on,
                    categories,
                    null_array,
                } => {
                    let owned: Vec<CString> = categories
                        .iter()
                        .map(|s| CString::new(s.clone()).unwrap_or_default())
                        .collect();
                    let ptrs: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
                    Some(api.fmi2SetDebugLogging(
                        c_of(c),
                        *on as fmi2Boolean,
                        ptrs.len(),
                        if *null_array { null() } else { ptrs.as_ptr() },
                    ))
                }
                Call::SetupExperiment {
                    c,
                    tolerance,
                    start,
                    stop,
                } => {
                    let s = api.fmi2SetupExperiment(
                        c_of(c),
                        tolerance.is_some() as fmi2Boolean,
                        tolerance.map_or(0.0, |t| t.0),
                        start.0,
                        stop.is_some() as fmi2Boolean,
                        stop.map_or(0.0, |t| t.0),
                    );
                    if ok(s) {
                        if let Some(i) = self.instances[*c].as_mut() {
                            i.start = start.0;
                            i.clock = start.0;
                        }
                    }
                    Some(s)
                }
                Call::EnterInitializationMode { c } => {
                    Some(api.fmi2EnterInitializationMode(c_of(c)))
                }
                Call::ExitInitializationMode { c } => {
                    let s = api.fmi2ExitInitializationMode(c_of(c));
                    if ok(s) {
                        if let Some(i) = self.instances[*c].as_mut() {
                            i.clock = i.start;
                        }
                    }
                    Some(s)
                }
                Call::Terminate { c } => Some(api.fmi2Terminate(c_of(c))),
                Call::Reset { c } => {
                    let s = api.fmi2Reset(c_of(c));
                    if ok(s) {
                        if let Some(i) = self.instances[*c].as_mut() {
                            i.start = 0.0;
                            i.clock = 0.0;
                        }
                    }
                    Some(s)
                }
                Call::GetReal {
                    c,
                    vars,
                    null_arrays,
                } => {
                    let (s, out) = get_into(
                        &self.vrs(vars),
                        f64::from_bits(0x7ff8_dead_beef_0001),
                        *null_arrays,
                        |vr, n, out| api.fmi2GetReal(c_of(c), vr, n, out),
                    );
                    if let Some(out) = out {
                        rec.reals = out.into_iter().map(Real).collect();
                    }
                    Some(s)
                }
                Call::GetInteger {
                    c,
                    vars,
                    null_arrays,
                } => {
                    let (s, out) =
                        get_into(&self.vrs(vars), i32::MIN, *null_arrays, |vr, n, out| {
                            api.fmi2GetInteger(c_of(c), vr, n, out)
                        });
                    if let Some(out) = out {
                        rec.ints = out.into_iter().map(i64::from).collect();
                    }
                    Some(s)
                }
                Call::GetBoolean {
                    c,
                    vars,
                    null_arrays,
                } => {
                    let (s, out) = get_into(&self.vrs(vars), -7, *null_arrays, |vr, n, out| {
                        api.fmi2GetBoolean(c_of(c), vr, n, out)
                    });
                    if let Some(out) = out {
                        rec.ints = out.into_iter().map(i64::from).collect();
                    }
                    Some(s)
                }
                Call::GetString {
                    c,
                    vars,
                    null_arrays,
                } => {
                    let (s, _) = get_into(&self.vrs(vars), null(), *null_arrays, |vr, n, out| {
                        api.fmi2GetString(c_of(c), vr, n, out)
                    });
                    Some(s)
                }
                Call::SetReal {
                    c,
                    vars,
                    values,
                    null_arrays,
                } => {
                    let v = values.iter().map(|r| r.0);
                    Some(set_cycled(
                        &self.vrs(vars),
                        v,
                        0.0,
                        *null_arrays,
                        |vr, n, v| api.fmi2SetReal(c_of(c), vr, n, v),
                    ))
                }
                Call::SetInteger {
                    c,
                    vars,
                    values,
                    null_arrays,
                } => {
                    let v = values.iter().copied();
                    Some(set_cycled(
                        &self.vrs(vars),
                        v,
                        0,
                        *null_arrays,
                        |vr, n, v| api.fmi2SetInteger(c_of(c), vr, n, v),
                    ))
                }
                Call::SetBoolean {
                    c,
                    vars,
                    values,
                    null_arrays,
                } => {
                    let v = values.iter().copied();
                    Some(set_cycled(
                        &self.vrs(vars),
                        v,
                        0,
                        *null_arrays,
                        |vr, n, v| api.fmi2SetBoolean(c_of(c), vr, n, v),
                    ))
                }
                Call::SetString {
                    c,
                    vars,
                    values,
                    null_arrays,
                } => {
                    let owned: Vec<Option<CString>> = values
                        .iter()
                        .map(|s| {
                            s.as_ref()
                                .map(|s| CString::new(s.clone()).unwrap_or_default())
                        })
                        .collect();
                    let v = owned
                        .iter()
                        .map(|s| s.as_ref().map_or(null(), |s| s.as_ptr()));
                    Some(set_cycled(
                        &self.vrs(vars),
                        v,
                        null(),
                        *null_arrays,
                        |vr, n, v| api.fmi2SetString(c_of(c), vr, n, v),
                    ))
                }
                Call::GetFMUstate { c, s, null_pointer } => {
                    let mut state = self.states[*s].map_or(null_mut(), |x| x.state);
                    let st = if *null_pointer {
                        api.fmi2GetFMUstate(c_of(c), null_mut())
                    } else {
                        api.fmi2GetFMUstate(c_of(c), &mut state)
                    };
                    if ok(st) && !*null_pointer && !state.is_null() {
                        let (start, clock) = self.instances[*c]
                            .as_ref()
                            .map_or((0.0, 0.0), |i| (i.start, i.clock));
                        let owner = self.states[*s].map_or(*c, |x| x.owner);
                        self.states[*s] = Some(StateSlot {
                            state,
                            owner,
                            start,
                            clock,
                        });
                    }
                    Some(st)
                }
                Call::SetFMUstate { c, s } => {
                    let slot = self.states[*s];
                    let st = api.fmi2SetFMUstate(c_of(c), slot.map_or(null_mut(), |x| x.state));
                    if ok(st) {
                        if let (Some(i), Some(x)) = (self.instances[*c].as_mut(), slot) {
                            i.start = x.start;
                            i.clock = x.clock;
                        }
                    }
                    Some(st)
                }
                Call::FreeFMUstate { c, s, null_pointer } => {
                    let mut state = self.states[*s].map_or(null_mut(), |x| x.state);
                    let st = if *null_pointer {
                        api.fmi2FreeFMUstate(c_of(c), null_mut())
                    } else {
                        api.fmi2FreeFMUstate(c_of(c), &mut state)
                    };
                    // Freed (whether or not *state was set to NULL): never used again.
                    if ok(st) && !*null_pointer {
                        self.states[*s] = None;
                    }
                    Some(st)
                }
                Call::SerializedFMUstateSize { c, s, null_size } => {
                    let mut size = usize::MAX;
                    let state = self.states[*s].map_or(null_mut(), |x| x.state);
                    let st = if *null_size {
                        api.fmi2SerializedFMUstateSize(c_of(c), state, null_mut())
                    } else {
                        api.fmi2SerializedFMUstateSize(c_of(c), state, &mut size)
                    };
                    if ok(st) && !*null_size {
                        rec.size = Some(size);
                    }
                    Some(st)
                }
                Call::SerializeFMUstate {
                    c,
                    s,
                    b,
                    shrink,
                    null_buffer,
                } => {
                    let state = self.states[*s].map_or(null_mut(), |x| x.state);
                    let mut size = 0usize;
                    let before_size = messages_logged();
                    let size_status = api.fmi2SerializedFMUstateSize(c_of(c), state, &mut size);
                    emit(Record {
                        seq,
                        index,
                        function: "fmi2SerializedFMUstateSize".into(),
                        status: Some(size_status),
                        null_component: c_of(c).is_null(),
                        size: ok(size_status).then_some(size),
                        messages: messages_logged() - before_size,
                        cleanup: true,
                        c: Some(*c),
                        s: Some(*s),
                        ..Record::default()
                    });
                    let wanted = if ok(size_status) {
                        size.min(1 << 24)
                    } else {
                        0
                    };
                    let len = wanted.saturating_sub(*shrink);
                    // One spare byte so a zero-length buffer is still a valid pointer.
                    let mut buffer = vec![0u8; len + 1];
                    let st = api.fmi2SerializeFMUstate(
                        c_of(c),
                        state,
                        if *null_buffer {
                            null_mut()
                        } else {
                            buffer.as_mut_ptr() as *mut fmi2Byte
                        },
                        len,
                    );
                    rec.size = Some(len);
                    if ok(st) && !*null_buffer {
                        buffer.truncate(len);
                        let (start, clock) =
                            self.states[*s].map_or((0.0, 0.0), |x| (x.start, x.clock));
                        self.blobs[*b] = Some(Blob {
                            bytes: buffer,
                            start,
                            clock,
                        });
                    }
                    Some(st)
                }
                Call::DeSerializeFMUstate {
                    c,
                    b,
                    s,
                    mutation,
                    null_buffer,
                } => {
                    let bytes = self.blobs[*b]
                        .as_ref()
                        .map_or_else(Vec::new, |blob| mutate(&blob.bytes, mutation));
                    let mut buffer = bytes.clone();
                    buffer.push(0);
                    let mut state = self.states[*s].map_or(null_mut(), |x| x.state);
                    let st = api.fmi2DeSerializeFMUstate(
                        c_of(c),
                        if *null_buffer {
                            null()
                        } else {
                            buffer.as_ptr() as *const fmi2Byte
                        },
                        bytes.len(),
                        &mut state,
                    );
                    rec.size = Some(bytes.len());
                    if ok(st) && !state.is_null() {
                        let (start, clock) = self.blobs[*b]
                            .as_ref()
                            .map_or((0.0, 0.0), |x| (x.start, x.clock));
                        let owner = self.states[*s].map_or(*c, |x| x.owner);
                        self.states[*s] = Some(StateSlot {
                            state,
                            owner,
                            start,
                            clock,
                        });
                    }
                    Some(st)
                }
                Call::GetDirectionalDerivative {
                    c,
                    unknowns,
                    knowns,
                } => {
                    let u = self.vrs(unknowns);
                    let k = self.vrs(knowns);
                    let seed = vec![1.0; k.len()];
                    let mut out = vec![0.0; u.len()];
                    Some(api.fmi2GetDirectionalDerivative(
                        c_of(c),
                        u.as_ptr(),
                        u.len(),
                        k.as_ptr(),
                        k.len(),
                        seed.as_ptr(),
                        out.as_mut_ptr(),
                    ))
                }
                Call::SetRealInputDerivatives {
                    c,
                    vars,
                    orders,
                    values,
                } => {
                    let vr = self.vrs(vars);
                    let o = cycle(orders.iter().copied(), vr.len(), 1);
                    let v = cycle(values.iter().map(|r| r.0), vr.len(), 0.0);
                    Some(api.fmi2SetRealInputDerivatives(
                        c_of(c),
                        vr.as_ptr(),
                        vr.len(),
                        o.as_ptr(),
                        v.as_ptr(),
                    ))
                }
                Call::GetRealOutputDerivatives { c, vars, orders } => {
                    let vr = self.vrs(vars);
                    let o = cycle(orders.iter().copied(), vr.len(), 1);
                    let mut out = vec![0.0; vr.len()];
                    Some(api.fmi2GetRealOutputDerivatives(
                        c_of(c),
                        vr.as_ptr(),
                        vr.len(),
                        o.as_ptr(),
                        out.as_mut_ptr(),
                    ))
                }
                Call::DoStep {
                    c,
                    t,
                    h,
                    no_set_prior,
                } => {
                    let clock = self.instances[*c].as_ref().map_or(0.0, |i| i.clock);
                    let t = match t {
                        Time::Next => clock,
                        Time::NextPlus(d) => clock + d.0,
                        Time::At(v) => v.0,
                    };
                    rec.t = Some(Real(t));
                    let st = api.fmi2DoStep(c_of(c), t, h.0, *no_set_prior as fmi2Boolean);
                    if ok(st) {
                        if let Some(i) = self.instances[*c].as_mut() {
                            i.clock = t + h.0;
                        }
                    }
                    Some(st)
                }
                Call::CancelStep { c } => Some(api.fmi2CancelStep(c_of(c))),
                Call::GetStatus {
                    c,
                    kind,
                    null_value,
                } => {
                    let mut v: fmi2Status = 77;
                    let st = api.fmi2GetStatus(
                        c_of(c),
                        *kind,
                        if *null_value { null_mut() } else { &mut v },
                    );
                    if ok(st) && !*null_value {
                        rec.ints = vec![v as i64];
                    }
                    Some(st)
                }
                Call::GetRealStatus {
                    c,
                    kind,
                    null_value,
                } => {
                    let mut v = f64::from_bits(0x7ff8_dead_beef_0002);
                    let st = api.fmi2GetRealStatus(
                        c_of(c),
                        *kind,
                        if *null_value { null_mut() } else { &mut v },
                    );
                    if ok(st) && !*null_value {
                        rec.reals = vec![Real(v)];
                    }
                    Some(st)
                }
                Call::GetIntegerStatus {
                    c,
                    kind,
                    null_value,
                } => {
                    let mut v: fmi2Integer = i32::MIN;
                    let st = api.fmi2GetIntegerStatus(
                        c_of(c),
                        *kind,
                        if *null_value { null_mut() } else { &mut v },
                    );
                    if ok(st) && !*null_value {
                        rec.ints = vec![v as i64];
                    }
                    Some(st)
                }
                Call::GetBooleanStatus {
                    c,
                    kind,
                    null_value,
                } => {
                    let mut v: fmi2Boolean = -7;
                    let st = api.fmi2GetBooleanStatus(
                        c_of(c),
                        *kind,
                        if *null_value { null_mut() } else { &mut v },
                    );
                    if ok(st) && !*null_value {
                        rec.ints = vec![v as i64];
                    }
                    Some(st)
                }
                Call::GetStringStatus {
                    c,
                    kind,
                    null_value,
                } => {
                    let mut v: fmi2String = null();
                    Some(api.fmi2GetStringStatus(
                        c_of(c),
                        *kind,
                        if *null_value { null_mut() } else { &mut v },
                    ))
                }
            }
        };
        rec.status = status;
        rec.null_component = match call {
            Call::GetTypesPlatform | Call::GetVersion | Call::Instantiate { .. } => false,
            _ => call
                .slots()
                .first()
                .is_some_and(|&(_, c)| self.instances[c].is_none() || rec.null_component),
        };
        rec.messages = messages_logged() - before;
        emit(rec);
    }
}

/// `n` values from `values` repeated, or `fill` if there are none.
/// A typed setter's call with `values` cycled to the count of `vr`, or with both arrays NULL.
fn set_cycled<T: Copy>(
    vr: &[fmi2ValueReference],
    values: impl Iterator<Item = T> + Clone,
    fill: T,
    null_arrays: bool,
    set: impl FnOnce(*const fmi2ValueReference, usize, *const T) -> Status,
) -> Status {
    let v = cycle(values, vr.len(), fill);
    if null_arrays {
        set(null(), vr.len(), null())
    } else {
        set(vr.as_ptr(), vr.len(), v.as_ptr())
    }
}

/// A typed getter's call into an array prefilled with `fill`, or with both arrays NULL; the
/// values read when the call returned OK into real arrays.
fn get_into<T: Copy>(
    vr: &[fmi2ValueReference],
    fill: T,
    null_arrays: bool,
    get: impl FnOnce(*const fmi2ValueReference, usize, *mut T) -> Status,
) -> (Status, Option<Vec<T>>) {
    let mut out = vec![fill; vr.len()];
    let status = if null_arrays {
        get(null(), vr.len(), null_mut())
    } else {
        get(vr.as_ptr(), vr.len(), out.as_mut_ptr())
    };
    (status, (ok(status) && !null_arrays).then_some(out))
}

fn cycle<T: Copy>(values: impl Iterator<Item = T> + Clone, n: usize, fill: T) -> Vec<T> {
    let v: Vec<T> = values.collect();
    if v.is_empty() {
        vec![fill; n]
    } else {
        v.iter().cycle().take(n).copied().collect()
    }
}
