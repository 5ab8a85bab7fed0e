//! FMU states: `fmi2GetFMUstate` / `fmi2SetFMUstate` / `fmi2FreeFMUstate` and their
//! serialization.
//!
//! A state is a copy of everything that determines the continuation: the state machine, the
//! start time, the time, and the whole model (inputs, parameters, outputs, internal state).
//! The debug-logging settings are the importer's, not the run's, and are not part of it.
//!
//! Serialized form (little-endian, no pointers):
//!
//! | bytes | content |
//! | --- | --- |
//! | 8 | magic `FMI2STAT` |
//! | 4 | format version (u32) |
//! | 2 + n | GUID length (u16) and GUID: a state of another FMU is refused |
//! | 8 | payload length (u64) |
//! | payload | machine state (u8), start time (f64), time (f64), the model's own bytes |
//! | 4 | CRC-32 of everything before it |

use std::panic::{catch_unwind, AssertUnwindSafe};

use super::abi::*;
use super::instance::{call, mask, Instance, MachineState, Refusal};
use super::Model;

/// First bytes of a serialized state.
pub const STATE_MAGIC: &[u8; 8] = b"FMI2STAT";
/// Version of the serialized layout; bump it when the layout changes.
pub const STATE_FORMAT_VERSION: u32 = 1;

const SNAPSHOT_MAGIC: u64 = 0x4654_5354_4132_534e;

/// A saved state, handed to the importer as `fmi2FMUstate`.
#[derive(Clone)]
pub struct Snapshot<M: Model> {
    magic: u64,
    machine: MachineState,
    start_time: f64,
    time: f64,
    model: M,
}

impl<M: Model> Snapshot<M> {
    fn of(inst: &Instance<M>) -> Self {
        Snapshot {
            magic: SNAPSHOT_MAGIC,
            machine: inst.machine,
            start_time: inst.start_time,
            time: inst.time,
            model: inst.model.clone(),
        }
    }

    /// The serialized form described in the module docs.
    pub fn serialize(&self) -> Vec<u8> {
        let mut payload = Vec::with_capacity(1024);
        payload.push(self.machine as u8);
        payload.extend_from_slice(&self.start_time.to_le_bytes());
        payload.extend_from_slice(&self.time.to_le_bytes());
        self.model.save(&mut payload);

        let guid = M::GUID.as_bytes();
        let mut out = Vec::with_capacity(payload.len() + guid.len() + 32);
        out.extend_from_slice(STATE_MAGIC);
        out.extend_from_slice(&STATE_FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(guid.len() as u16).to_le_bytes());
        out.extend_from_slice(guid);
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    /// Parses [`Snapshot::serialize`]'s output, refusing anything truncated, corrupted, of
    /// another version or of another FMU.
    pub fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        let mut r = Reader { bytes, pos: 0 };
        if r.take(8)? != STATE_MAGIC {
            return Err("not a serialized FMU state of this wrapper (bad magic)".into());
        }
        let version = u32::from_le_bytes(r.array()?);
        if version != STATE_FORMAT_VERSION {
            return Err(format!(
                "serialized state format version {version} is not supported: allowed {STATE_FORMAT_VERSION}"
            ));
        }
        let guid_len = u16::from_le_bytes(r.array()?) as usize;
        let guid = r.take(guid_len)?;
        let payload_len = u64::from_le_bytes(r.array()?);
        let expected_total = r.pos as u64 + payload_len + 4;
        if bytes.len() as u64 != expected_total {
            return Err(format!(
                "serialized state has {} bytes, its header announces {expected_total} (truncated or padded)",
                bytes.len()
            ));
        }
        let body_end = bytes.len() - 4;
        let crc = u32::from_le_bytes(bytes[body_end..].try_into().expect("4 bytes"));
        if crc32fast::hash(&bytes[..body_end]) != crc {
            return Err("serialized state is corrupted (checksum mismatch)".into());
        }
        if guid != M::GUID.as_bytes() {
            return Err(format!(
                "serialized state belongs to FMU \"{}\", this is \"{}\"",
                String::from_utf8_lossy(guid),
                M::GUID
            ));
        }
        let code = r.take(1)?[0];
        let machine = MachineState::from_code(code)
            .filter(|m| *m != MachineState::Fatal)
            .ok_or_else(|| format!("serialized state has an invalid machine state {code}"))?;
        let start_time = f64::from_le_bytes(r.array()?);
        let time = f64::from_le_bytes(r.array()?);
        if !(start_time.is_finite() && time.is_finite()) {
            return Err("serialized state has a non-finite time".into());
        }
        let model = M::load(&bytes[r.pos..body_end])?;
        Ok(Snapshot {
            magic: SNAPSHOT_MAGIC,
            machine,
            start_time,
            time,
            model,
        })
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.bytes.len());
        let Some(end) = end else {
            return Err(format!(
                "serialized state is truncated: {} bytes, needed more than {}",
                self.bytes.len(),
                self.pos
            ));
        };
        let s = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        Ok(self.take(N)?.try_into().expect("length checked"))
    }
}

/// The snapshot behind an `fmi2FMUstate`, refusing NULL and foreign pointers.
///
/// # Safety
/// `state` NULL or from this module for the same `M`.
unsafe fn snapshot<'a, M: Model>(state: fmi2FMUstate) -> Result<&'a mut Snapshot<M>, Refusal> {
    let p = state as *mut Snapshot<M>;
    if p.is_null() {
        return Err(Refusal::error("FMUstate is NULL"));
    }
    // SAFETY: per the contract; the magic catches most stale pointers.
    let s = unsafe { &mut *p };
    if s.magic != SNAPSHOT_MAGIC {
        return Err(Refusal::error(
            "FMUstate is not a live state of this FMU (freed or foreign pointer)",
        ));
    }
    Ok(s)
}

/// `fmi2GetFMUstate`: a new state, or the given one overwritten.
///
/// # Safety
/// `state` NULL or valid; `*state` NULL or from this module.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2GetFMUstate",
            mask::ANY_BUT_FATAL,
            String::new,
            |inst| {
                if state.is_null() {
                    return Err(Refusal::error("FMUstate pointer is NULL"));
                }
                if (*state).is_null() {
                    *state = Box::into_raw(Box::new(Snapshot::of(inst))) as fmi2FMUstate;
                } else {
                    *snapshot::<M>(*state)? = Snapshot::of(inst);
                }
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2SetFMUstate`: the instance continues exactly from the saved state.
///
/// # Safety
/// `state` NULL or from this module.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2SetFMUstate",
            mask::ANY_BUT_FATAL,
            String::new,
            |inst| {
                let s = snapshot::<M>(state)?;
                inst.machine = s.machine;
                inst.start_time = s.start_time;
                inst.time = s.time;
                inst.model = s.model.clone();
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2FreeFMUstate`: frees the state and sets `*state` to NULL (a NULL `*state` is a no-op).
///
/// # Safety
/// `state` NULL or valid; `*state` NULL or from this module, not used afterwards.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2FreeFMUstate",
            mask::ANY_BUT_FATAL,
            String::new,
            |_| {
                if state.is_null() || (*state).is_null() {
                    return Ok(fmi2OK);
                }
                let s = snapshot::<M>(*state)?;
                s.magic = 0;
                let boxed = Box::from_raw(*state as *mut Snapshot<M>);
                *state = std::ptr::null_mut();
                let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `size` NULL or valid; `state` NULL or from this module.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2SerializedFMUstateSize",
            mask::ANY_BUT_FATAL,
            String::new,
            |_| {
                if size.is_null() {
                    return Err(Refusal::error("size is NULL"));
                }
                *size = snapshot::<M>(state)?.serialize().len();
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2SerializeFMUstate`: `size` must be at least `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `buffer` NULL or `size` writable bytes; `state` NULL or from this module.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    buffer: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2SerializeFMUstate",
            mask::ANY_BUT_FATAL,
            || format!("size={size}"),
            |_| {
                let bytes = snapshot::<M>(state)?.serialize();
                if buffer.is_null() {
                    return Err(Refusal::error("serializedState is NULL"));
                }
                if size < bytes.len() {
                    return Err(Refusal::error(format!(
                    "size = {size} is too small: the state needs {} bytes (fmi2SerializedFMUstateSize)",
                    bytes.len()
                )));
                }
                std::ptr::copy_nonoverlapping(bytes.as_ptr(), buffer as *mut u8, bytes.len());
                Ok(fmi2OK)
            },
        )
    }
}

/// `fmi2DeSerializeFMUstate`: a new state (or `*state` overwritten) from serialized bytes.
///
/// # Safety
/// `buffer` NULL or `size` readable bytes; `state` NULL or valid, `*state` NULL or from here.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    buffer: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2DeSerializeFMUstate",
            mask::ANY_BUT_FATAL,
            || format!("size={size}"),
            |_| {
                if buffer.is_null() {
                    return Err(Refusal::error("serializedState is NULL"));
                }
                if state.is_null() {
                    return Err(Refusal::error("FMUstate pointer is NULL"));
                }
                let bytes = std::slice::from_raw_parts(buffer as *const u8, size);
                let snap = Snapshot::<M>::deserialize(bytes).map_err(Refusal::error)?;
                if (*state).is_null() {
                    *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
                } else {
                    *snapshot::<M>(*state)? = snap;
                }
                Ok(fmi2OK)
            },
        )
    }
}
