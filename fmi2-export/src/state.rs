//! FMU states: `fmi2GetFMUstate` / `fmi2SetFMUstate` / `fmi2FreeFMUstate` and their
//! serialization.
//!
//! A state is a copy of everything that determines the continuation: the state machine, the
//! start and stop times, the time, and the whole model (inputs, parameters, outputs, internal
//! state). The debug-logging settings are the importer's, not the run's, and are not part of it.
//!
//! # Ownership
//!
//! A state belongs to the instance that created it (FMI 2.0.4 §2.1.8: the functions take the
//! instance and its state). The `fmi2FMUstate` handed to the importer is an opaque token, never
//! dereferenced: each instance keeps a registry of the tokens it issued, and every function
//! looks the token up there. So a state freed twice, a state of another instance, a state of a
//! freed instance or any other pointer is refused with `fmi2Error` naming the problem, without
//! reading memory through it. Tokens are never reused within a process. `fmi2FreeInstance`
//! frees the states the importer did not free. A state moves to another instance only through
//! `fmi2SerializeFMUstate` and `fmi2DeSerializeFMUstate`.
//!
//! Serialized form (little-endian, no pointers):
//!
//! | bytes | content |
//! | --- | --- |
//! | 8 | magic `FMI2STAT` |
//! | 4 | format version (u32) |
//! | 2 + n | GUID length (u16) and GUID: a state of another FMU is refused |
//! | 8 | payload length (u64) |
//! | payload | machine state (u8), start time (f64), time (f64), stop time defined (u8) and stop time (f64), the model's own bytes |
//! | 4 | CRC-32 of everything before it |
//!
//! Every length is checked with checked arithmetic against the bytes received, the payload is
//! parsed from its own slice, and the restored values are checked against the variable table's
//! ranges ([`check_table_ranges`]), so a blob crafted with a correct CRC is refused like a
//! damaged one: `fmi2Error`, nothing changed.

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::abi::fmi2FMUstate;
use crate::machine::MachineState;
use crate::variables::Value;
use crate::Model;

/// First bytes of a serialized state.
pub const STATE_MAGIC: &[u8; 8] = b"FMI2STAT";
/// Version of the serialized layout; bump it when the layout changes.
pub const STATE_FORMAT_VERSION: u32 = 2;

/// Bytes of the payload's fixed fields: machine state, start time, time, stop flag, stop time.
pub const FIXED_PAYLOAD_BYTES: usize = 1 + 8 + 8 + 1 + 8;

/// A saved state, kept in its instance's [`StateRegistry`].
#[derive(Clone)]
pub struct Snapshot<M: Model> {
    pub(crate) machine: MachineState,
    pub(crate) start_time: f64,
    pub(crate) time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) model: M,
}

/// The states an instance issued, by token.
pub(crate) struct StateRegistry<M: Model> {
    entries: Vec<(usize, Box<Snapshot<M>>)>,
}

impl<M: Model> Default for StateRegistry<M> {
    fn default() -> Self {
        StateRegistry {
            entries: Vec::new(),
        }
    }
}

/// Next token to issue: process-wide, so a token of one instance is never one of another, and
/// never reused (2^60 states at 16 per step on 64-bit platforms). Never 0, which is NULL.
static NEXT_TOKEN: AtomicUsize = AtomicUsize::new(0x5354_0000);

impl<M: Model> StateRegistry<M> {
    /// Registers `snapshot` and returns its token.
    pub(crate) fn insert(&mut self, snapshot: Snapshot<M>) -> fmi2FMUstate {
        let token = NEXT_TOKEN.fetch_add(16, Ordering::Relaxed);
        self.entries.push((token, Box::new(snapshot)));
        token as fmi2FMUstate
    }

    fn position(&self, state: fmi2FMUstate) -> Result<usize, String> {
        if state.is_null() {
            return Err("FMUstate is NULL".into());
        }
        self.entries
            .iter()
            .position(|(t, _)| *t == state as usize)
            .ok_or_else(|| {
                format!(
                    "FMUstate {state:p} is not a live state of this instance: already freed, \
                     of another instance (move states between instances by serializing and \
                     deserializing them), or not a state at all"
                )
            })
    }

    /// The snapshot behind `state`, refused unless this registry issued it and it is live.
    pub(crate) fn get_mut(&mut self, state: fmi2FMUstate) -> Result<&mut Snapshot<M>, String> {
        let i = self.position(state)?;
        Ok(&mut self.entries[i].1)
    }

    /// Removes `state` and returns its snapshot.
    pub(crate) fn remove(&mut self, state: fmi2FMUstate) -> Result<Box<Snapshot<M>>, String> {
        let i = self.position(state)?;
        Ok(self.entries.swap_remove(i).1)
    }
}

/// Checks every Real and Integer value of `model` against its row of the variable table, as
/// the setters do: a restored state holds nothing a setter would have refused, whatever the
/// model's own checks cover. Boolean values have no range.
pub fn check_table_ranges<M: Model>(model: &M) -> Result<(), String> {
    for var in M::variables() {
        match &var.value {
            Value::Real { range, get, .. } => {
                let v = get(model);
                if !range.contains(v) {
                    return Err(format!(
                        "serialized state holds `{}` = {v}, out of range: allowed {range}",
                        var.name
                    ));
                }
            }
            Value::Integer { range, get, .. } => {
                let v = get(model);
                if !range.contains(v) {
                    return Err(format!(
                        "serialized state holds `{}` = {v}, out of range: allowed {range}",
                        var.name
                    ));
                }
            }
            Value::Boolean { .. } => {}
        }
    }
    Ok(())
}

impl<M: Model> Snapshot<M> {
    /// The serialized form described in the module docs.
    pub fn serialize(&self) -> Vec<u8> {
        let mut payload = Vec::with_capacity(1024);
        payload.push(self.machine as u8);
        payload.extend_from_slice(&self.start_time.to_le_bytes());
        payload.extend_from_slice(&self.time.to_le_bytes());
        payload.push(self.stop_time.is_some() as u8);
        payload.extend_from_slice(&self.stop_time.unwrap_or(0.0).to_le_bytes());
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
        let header_end = r.pos;
        // Checked arithmetic: a crafted length near u64::MAX must be refused, not overflow.
        let expected_total = usize::try_from(payload_len)
            .ok()
            .and_then(|n| header_end.checked_add(n))
            .and_then(|n| n.checked_add(4));
        if expected_total != Some(bytes.len()) {
            return Err(format!(
                "serialized state has {} bytes, its header announces a payload of {payload_len} bytes after {header_end} header bytes and before 4 checksum bytes (truncated, padded or crafted)",
                bytes.len()
            ));
        }
        let body_end = bytes.len() - 4;
        let mut crc_bytes = [0u8; 4];
        crc_bytes.copy_from_slice(&bytes[body_end..]);
        if crc32fast::hash(&bytes[..body_end]) != u32::from_le_bytes(crc_bytes) {
            return Err("serialized state is corrupted (checksum mismatch)".into());
        }
        if guid != M::GUID.as_bytes() {
            return Err(format!(
                "serialized state belongs to FMU \"{}\", this is \"{}\"",
                String::from_utf8_lossy(guid),
                M::GUID
            ));
        }
        // From here on only the payload's own slice is read.
        let payload = &bytes[header_end..body_end];
        if payload.len() < FIXED_PAYLOAD_BYTES {
            return Err(format!(
                "serialized state payload has {} bytes, fewer than the {FIXED_PAYLOAD_BYTES} bytes of its fixed fields",
                payload.len()
            ));
        }
        let mut p = Reader {
            bytes: payload,
            pos: 0,
        };
        let code = p.take(1)?[0];
        let machine = MachineState::from_code(code)
            .filter(|m| *m != MachineState::Fatal)
            .ok_or_else(|| format!("serialized state has an invalid machine state {code}"))?;
        let start_time = f64::from_le_bytes(p.array()?);
        let time = f64::from_le_bytes(p.array()?);
        if !(start_time.is_finite() && time.is_finite()) {
            return Err("serialized state has a non-finite time".into());
        }
        let stop_flag = p.take(1)?[0];
        let stop = f64::from_le_bytes(p.array()?);
        let stop_time = match stop_flag {
            0 => None,
            1 if stop.is_finite() && stop >= start_time => Some(stop),
            1 => {
                return Err(format!(
                    "serialized state has stopTime = {stop}: allowed [startTime = {start_time}, inf), finite"
                ))
            }
            _ => {
                return Err(format!(
                    "serialized state has an invalid stop-time flag {stop_flag}: allowed 0 or 1"
                ))
            }
        };
        let model = M::load(&payload[p.pos..])?;
        check_table_ranges(&model)?;
        model.check_clock(start_time, time)?;
        Ok(Snapshot {
            machine,
            start_time,
            time,
            stop_time,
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
