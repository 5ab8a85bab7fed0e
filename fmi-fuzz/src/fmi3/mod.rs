//! FMI 3.0 Co-Simulation: the call format ([`Call3`], [`Sequence3`]), the executor
//! ([`exec`], against the `.so` through `fmi-sys`'s bindings of the official FMI 3.0 headers),
//! the oracle ([`oracle`], the FMI 3.0 CS state machine without event mode, early return or
//! configuration mode) and the generator ([`gen`]).
//!
//! What does not depend on the version is the FMI 2 side's: the slots ([`SLOTS`]), values
//! ([`Real`], [`Var`], [`Time`], [`Guid`]), the state mutations ([`Mutation`], applied by
//! [`crate::exec::mutate`]: the state frame is shared by both layers), the report line
//! ([`crate::calls::Record`]), the model description ([`crate::md`], which reads both versions)
//! and the runner binary (`fmi-fuzz-run --fmi3`).
//!
//! ```json
//! {"name": "hover-step", "calls": [
//!   {"fn": "Instantiate", "c": 0},
//!   {"fn": "EnterInitializationMode", "c": 0},
//!   {"fn": "ExitInitializationMode", "c": 0},
//!   {"fn": "SetFloat64", "c": 0, "vars": ["z"], "values": [1.0]},
//!   {"fn": "DoStep", "c": 0, "h": 0.001},
//!   {"fn": "GetFloat64", "c": 0, "vars": ["omega_cmd[1]"]}
//! ]}
//! ```

#[cfg(feature = "official-headers")]
pub mod exec;
pub mod gen;
pub mod oracle;

use serde::{Deserialize, Serialize};

pub use crate::calls::{Guid, Mutation, Real, Time, Var, SLOTS};

/// One FMI 3.0 call on numbered slots (`c` instance, `s` FMU state, `b` serialized bytes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "fn", deny_unknown_fields)]
pub enum Call3 {
    /// `fmi3GetVersion`.
    GetVersion,
    /// `fmi3InstantiateCoSimulation` (no event mode, no early return) into slot `c`.
    Instantiate {
        /// Instance slot.
        c: usize,
        /// Instantiation token.
        #[serde(default)]
        token: Guid,
        /// A logger is passed.
        #[serde(default = "yes")]
        logger: bool,
    },
    /// `fmi3FreeInstance` (slot emptied).
    FreeInstance {
        /// Instance slot.
        c: usize,
    },
    /// `fmi3SetDebugLogging` with the given categories.
    SetDebugLogging {
        /// Instance slot.
        c: usize,
        /// Category names.
        #[serde(default)]
        categories: Vec<String>,
    },
    /// `fmi3EnterConfigurationMode`.
    EnterConfigurationMode {
        /// Instance slot.
        c: usize,
    },
    /// `fmi3ExitConfigurationMode`.
    ExitConfigurationMode {
        /// Instance slot.
        c: usize,
    },
    /// `fmi3EnterInitializationMode` (no tolerance).
    EnterInitializationMode {
        /// Instance slot.
        c: usize,
        /// `startTime`, s.
        #[serde(default = "zero")]
        start: Real,
        /// `stopTime` if defined, s.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        stop: Option<Real>,
    },
    /// `fmi3ExitInitializationMode`.
    ExitInitializationMode {
        /// Instance slot.
        c: usize,
    },
    /// `fmi3EnterStepMode` (legal only after event mode, which these FMUs have not).
    EnterStepMode {
        /// Instance slot.
        c: usize,
    },
    /// `fmi3DoStep`.
    DoStep {
        /// Instance slot.
        c: usize,
        /// `communicationStepSize`, s.
        h: Real,
        /// `currentCommunicationPoint`.
        #[serde(default)]
        t: Time,
    },
    /// `fmi3Terminate`.
    Terminate {
        /// Instance slot.
        c: usize,
    },
    /// `fmi3Reset`.
    Reset {
        /// Instance slot.
        c: usize,
    },
    /// `fmi3GetFloat64`.
    GetFloat64 {
        /// Instance slot.
        c: usize,
        /// Variables.
        vars: Vec<Var>,
    },
    /// `fmi3SetFloat64`.
    SetFloat64 {
        /// Instance slot.
        c: usize,
        /// Variables.
        vars: Vec<Var>,
        /// One value per variable.
        values: Vec<Real>,
    },
    /// `fmi3GetInt32`.
    GetInt32 {
        /// Instance slot.
        c: usize,
        /// Variables.
        vars: Vec<Var>,
    },
    /// `fmi3SetInt32`.
    SetInt32 {
        /// Instance slot.
        c: usize,
        /// Variables.
        vars: Vec<Var>,
        /// One value per variable.
        values: Vec<i32>,
    },
    /// `fmi3GetBoolean` (read as bytes, so a value other than 0 or 1 is seen).
    GetBoolean {
        /// Instance slot.
        c: usize,
        /// Variables.
        vars: Vec<Var>,
    },
    /// `fmi3SetBoolean`.
    SetBoolean {
        /// Instance slot.
        c: usize,
        /// Variables.
        vars: Vec<Var>,
        /// One value per variable.
        values: Vec<bool>,
    },
    /// `fmi3GetFMUState` into state slot `s` (a filled slot is updated in place, as the
    /// standard allows).
    GetFMUState {
        /// Instance slot.
        c: usize,
        /// State slot.
        s: usize,
    },
    /// `fmi3SetFMUState` from slot `s` (NULL if empty).
    SetFMUState {
        /// Instance slot.
        c: usize,
        /// State slot.
        s: usize,
    },
    /// `fmi3FreeFMUState` of slot `s`.
    FreeFMUState {
        /// Instance slot.
        c: usize,
        /// State slot.
        s: usize,
    },
    /// `fmi3SerializedFMUStateSize` then `fmi3SerializeFMUState` of slot `s` into blob `b`
    /// (reported as one record: the size call's status if it failed, else the serialization's).
    SerializeFMUState {
        /// Instance slot.
        c: usize,
        /// State slot.
        s: usize,
        /// Blob slot.
        b: usize,
    },
    /// `fmi3DeserializeFMUState` of blob `b` (after `mutation`) into state slot `s`.
    DeserializeFMUState {
        /// Instance slot.
        c: usize,
        /// Blob slot (an empty one is passed as a zero-length buffer).
        b: usize,
        /// State slot.
        s: usize,
        /// Damage done to the bytes first.
        #[serde(default, skip_serializing_if = "is_none_mutation")]
        mutation: Mutation,
    },
}

fn yes() -> bool {
    true
}

fn zero() -> Real {
    Real(0.0)
}

fn is_none_mutation(m: &Mutation) -> bool {
    *m == Mutation::None
}

impl Call3 {
    /// The C function name.
    pub fn function(&self) -> &'static str {
        match self {
            Call3::GetVersion => "fmi3GetVersion",
            Call3::Instantiate { .. } => "fmi3InstantiateCoSimulation",
            Call3::FreeInstance { .. } => "fmi3FreeInstance",
            Call3::SetDebugLogging { .. } => "fmi3SetDebugLogging",
            Call3::EnterConfigurationMode { .. } => "fmi3EnterConfigurationMode",
            Call3::ExitConfigurationMode { .. } => "fmi3ExitConfigurationMode",
            Call3::EnterInitializationMode { .. } => "fmi3EnterInitializationMode",
            Call3::ExitInitializationMode { .. } => "fmi3ExitInitializationMode",
            Call3::EnterStepMode { .. } => "fmi3EnterStepMode",
            Call3::DoStep { .. } => "fmi3DoStep",
            Call3::Terminate { .. } => "fmi3Terminate",
            Call3::Reset { .. } => "fmi3Reset",
            Call3::GetFloat64 { .. } => "fmi3GetFloat64",
            Call3::SetFloat64 { .. } => "fmi3SetFloat64",
            Call3::GetInt32 { .. } => "fmi3GetInt32",
            Call3::SetInt32 { .. } => "fmi3SetInt32",
            Call3::GetBoolean { .. } => "fmi3GetBoolean",
            Call3::SetBoolean { .. } => "fmi3SetBoolean",
            Call3::GetFMUState { .. } => "fmi3GetFMUState",
            Call3::SetFMUState { .. } => "fmi3SetFMUState",
            Call3::FreeFMUState { .. } => "fmi3FreeFMUState",
            Call3::SerializeFMUState { .. } => "fmi3SerializeFMUState",
            Call3::DeserializeFMUState { .. } => "fmi3DeserializeFMUState",
        }
    }

    /// The instance slot, for every call but `fmi3GetVersion`.
    pub fn instance(&self) -> Option<usize> {
        match *self {
            Call3::GetVersion => None,
            Call3::Instantiate { c, .. }
            | Call3::FreeInstance { c }
            | Call3::SetDebugLogging { c, .. }
            | Call3::EnterConfigurationMode { c }
            | Call3::ExitConfigurationMode { c }
            | Call3::EnterInitializationMode { c, .. }
            | Call3::ExitInitializationMode { c }
            | Call3::EnterStepMode { c }
            | Call3::DoStep { c, .. }
            | Call3::Terminate { c }
            | Call3::Reset { c }
            | Call3::GetFloat64 { c, .. }
            | Call3::SetFloat64 { c, .. }
            | Call3::GetInt32 { c, .. }
            | Call3::SetInt32 { c, .. }
            | Call3::GetBoolean { c, .. }
            | Call3::SetBoolean { c, .. }
            | Call3::GetFMUState { c, .. }
            | Call3::SetFMUState { c, .. }
            | Call3::FreeFMUState { c, .. }
            | Call3::SerializeFMUState { c, .. }
            | Call3::DeserializeFMUState { c, .. } => Some(c),
        }
    }

    fn slots_in_range(&self) -> bool {
        let (s, b) = match *self {
            Call3::GetFMUState { s, .. }
            | Call3::SetFMUState { s, .. }
            | Call3::FreeFMUState { s, .. } => (s, 0),
            Call3::SerializeFMUState { s, b, .. } | Call3::DeserializeFMUState { s, b, .. } => {
                (s, b)
            }
            _ => (0, 0),
        };
        self.instance().unwrap_or(0) < SLOTS && s < SLOTS && b < SLOTS
    }

    fn lengths_match(&self) -> bool {
        match self {
            Call3::SetFloat64 { vars, values, .. } => vars.len() == values.len(),
            Call3::SetInt32 { vars, values, .. } => vars.len() == values.len(),
            Call3::SetBoolean { vars, values, .. } => vars.len() == values.len(),
            _ => true,
        }
    }
}

/// A named FMI 3.0 call sequence (one corpus file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sequence3 {
    /// Name (the file name when empty).
    #[serde(default)]
    pub name: String,
    /// What the sequence exercises and why (corpus files).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The calls, in order.
    pub calls: Vec<Call3>,
}

impl Sequence3 {
    /// Refuses slots beyond [`SLOTS`] and setters whose value count differs from their
    /// variable count, naming the call.
    pub fn check(&self) -> Result<(), String> {
        for (i, c) in self.calls.iter().enumerate() {
            if !c.slots_in_range() {
                return Err(format!(
                    "sequence `{}` call {i} ({}): slot out of range, allowed 0..{SLOTS}",
                    self.name,
                    c.function()
                ));
            }
            if !c.lengths_match() {
                return Err(format!(
                    "sequence `{}` call {i} ({}): `values` must have one entry per `vars`",
                    self.name,
                    c.function()
                ));
            }
        }
        Ok(())
    }
}
