//! The call-sequence format (JSON) the runner executes and the corpus is written in.
//!
//! A sequence is a list of FMI calls on a few numbered slots: instance slots `c`, FMU-state
//! slots `s` (an `fmi2FMUstate` pointer each, NULL until filled) and byte-blob slots `b`
//! (serialized states). An empty instance slot is passed as a NULL component; an empty state
//! slot as a NULL `fmi2FMUstate`. Variables are named (`"z"`) so that a corpus file survives a
//! renumbering of value references, or given as raw references (`7`, `4000000000`) to test
//! unknown and mistyped ones. Reals that JSON cannot hold are strings: `"nan"`, `"inf"`,
//! `"-inf"`.
//!
//! ```json
//! {"name": "hover-step", "calls": [
//!   {"fn": "Instantiate", "c": 0},
//!   {"fn": "EnterInitializationMode", "c": 0},
//!   {"fn": "ExitInitializationMode", "c": 0},
//!   {"fn": "SetReal", "c": 0, "vars": ["z", "ref.z"], "values": [1.0, "nan"]},
//!   {"fn": "DoStep", "c": 0, "h": 0.001},
//!   {"fn": "GetReal", "c": 0, "vars": ["omega_cmd[1]"]}
//! ]}
//! ```

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Number of instance, FMU-state and blob slots a sequence may use.
pub const SLOTS: usize = 4;

/// An f64 that also carries NaN and ±inf through JSON (as `"nan"`, `"inf"`, `"-inf"`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Real(pub f64);

impl Serialize for Real {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let v = self.0;
        if v.is_nan() {
            s.serialize_str("nan")
        } else if v == f64::INFINITY {
            s.serialize_str("inf")
        } else if v == f64::NEG_INFINITY {
            s.serialize_str("-inf")
        } else {
            s.serialize_f64(v)
        }
    }
}

impl<'de> Deserialize<'de> for Real {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            N(f64),
            S(String),
        }
        match Raw::deserialize(d)? {
            Raw::N(v) => Ok(Real(v)),
            Raw::S(s) => match s.as_str() {
                "nan" => Ok(Real(f64::NAN)),
                "inf" => Ok(Real(f64::INFINITY)),
                "-inf" => Ok(Real(f64::NEG_INFINITY)),
                other => other.parse().map(Real).map_err(|_| {
                    serde::de::Error::custom(format!(
                        "`{other}` is not a real: allowed a number, \"nan\", \"inf\", \"-inf\""
                    ))
                }),
            },
        }
    }
}

/// A variable: by name (looked up in the model description) or by raw value reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Var {
    /// Raw value reference, passed as is.
    Vr(u32),
    /// Name in `modelDescription.xml`.
    Name(String),
}

impl Var {
    /// Its value reference in `md`; an unknown name stands for a reference no variable has.
    pub fn vr_in(&self, md: &crate::md::ModelDescription) -> u32 {
        match self {
            Var::Vr(r) => *r,
            Var::Name(n) => md.by_name(n).map_or(u32::MAX, |v| v.vr),
        }
    }
}

/// The GUID passed to `fmi2Instantiate`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Guid {
    /// The model description's GUID.
    #[default]
    Valid,
    /// NULL.
    Null,
    /// This text.
    Text(String),
}

/// The `fmi2CallbackFunctions` passed to `fmi2Instantiate`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Callbacks {
    /// Logger, calloc, free.
    #[default]
    Full,
    /// No logger.
    NoLogger,
    /// No allocateMemory / freeMemory.
    NoMemory,
    /// A NULL `functions` pointer.
    Null,
}

/// The `currentCommunicationPoint` of a `fmi2DoStep`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Time {
    /// The end of the previous step as the runner tracked it (the legal value).
    #[default]
    Next,
    /// That plus an offset, s.
    NextPlus(Real),
    /// This value.
    At(Real),
}

/// A value a CBOR-aware mutation writes into the model data ([`Mutation::ModelValue`],
/// [`Mutation::ModelPath`]). The named ones take the type of the value they replace where both
/// exist (`MinusOne` is the float -1.0 in place of a float, the integer -1 in place of an
/// integer), so that they reach the loader's range checks rather than only its type checks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Extreme {
    /// Float NaN.
    Nan,
    /// Float +inf.
    Inf,
    /// Float -inf.
    NegInf,
    /// 1e308: finite, but any product with it overflows.
    Huge,
    /// -1 (a negative count, speed or limit).
    MinusOne,
    /// 0 (a zero count, divisor or limit).
    Zero,
    /// 2^63: beyond i64, a count no loop finishes.
    TwoPow63,
    /// A text of 64 KiB.
    LongString,
    /// 300 maps nested one in the other (deeper than any loader's recursion limit should be).
    DeepMap,
    /// This float.
    Float(Real),
    /// This integer.
    Int(i64),
}

/// What happens to a blob before `fmi2DeSerializeFMUstate`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mutation {
    /// The blob as serialized.
    #[default]
    None,
    /// Only its first `n` bytes (n below its length).
    Truncate(usize),
    /// One byte XORed with a non-zero mask, at `at` modulo the length.
    Flip {
        /// Byte position (modulo the blob length).
        at: usize,
        /// Non-zero XOR mask.
        xor: u8,
    },
    /// `n` zero bytes appended.
    Pad(usize),
    /// Zero bytes (size 0, non-NULL buffer).
    Empty,
    /// Structure-aware: the payload cut to its first `n` bytes (n below its length), the
    /// payload length field set to match and the CRC recomputed, so only the structure
    /// checks can refuse it.
    ShortPayload(usize),
    /// Structure-aware: the payload length field set to this value (not the true length),
    /// CRC recomputed.
    PayloadLength(u64),
    /// Structure-aware: the machine-state byte (first of the payload) set to `7 + n % 249`,
    /// no valid code, CRC recomputed.
    MachineCode(u8),
    /// Structure-aware: the time field (payload bytes 9..17) set to NaN, CRC recomputed.
    NanTime,
    /// Structure-aware: one byte of the model's own data (payload past the 26 bytes of machine
    /// state, start time, time and stop time) XORed with a non-zero mask, at `at` modulo its length, CRC recomputed, so
    /// the model's loader (e.g. the plant's rapier world) reads damaged bytes behind a valid
    /// frame. The result may still be a valid state (a changed mantissa bit).
    ModelByte {
        /// Byte position in the model data (modulo its length).
        at: usize,
        /// Non-zero XOR mask.
        xor: u8,
    },
    /// Structure-aware, CBOR-aware: the model data decoded as one CBOR item, its `at`-th leaf
    /// (modulo the leaf count; an empty array or map is a leaf too) replaced by `value`,
    /// re-encoded, payload length and CRC fixed. Model data that is not exactly one CBOR item
    /// (the controller's and the reference's) gets [`Mutation::ModelByte`] at `at` instead.
    ModelValue {
        /// Leaf number, depth first (modulo the leaf count).
        at: usize,
        /// What replaces it.
        value: Extreme,
    },
    /// Structure-aware, CBOR-aware: the value at the dotted `path` of the model data (map keys,
    /// array indices; an externally tagged enum is a map of one key) set to `value`; a last
    /// key that its map lacks is inserted (an unknown field). For hand-written corpus entries:
    /// a path that does not resolve, or model data that is not CBOR, stops the runner with a
    /// message naming the path, so a stale entry cannot pass as a no-op.
    ModelPath {
        /// Dotted path, e.g. `sim.plant.Rapier.rotors.speed.1`; one key names an entry of the
        /// top-level map.
        path: String,
        /// What is written there.
        value: Extreme,
    },
    /// `len` pseudo-random bytes from `seed` instead of the blob.
    Random {
        /// Seed of the bytes.
        seed: u64,
        /// Number of bytes.
        len: usize,
    },
}

fn is_false(b: &bool) -> bool {
    !*b
}
fn is_zero(n: &usize) -> bool {
    *n == 0
}
fn one() -> u32 {
    1
}
fn is_one(n: &u32) -> bool {
    *n == 1
}
fn default_h() -> Real {
    Real(1e-3)
}

/// One FMI call. `c`, `s`, `b` are slot numbers below [`SLOTS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "fn", deny_unknown_fields)]
#[allow(missing_docs)]
pub enum Call {
    /// `fmi2GetTypesPlatform`.
    GetTypesPlatform,
    /// `fmi2GetVersion`.
    GetVersion,
    /// `fmi2Instantiate` into slot `c` (an occupied slot is freed first, its states too).
    Instantiate {
        c: usize,
        /// Instance name; default `fuzz<c>`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        #[serde(default)]
        guid: Guid,
        /// fmi2Type: 1 = Co-Simulation.
        #[serde(default = "one", skip_serializing_if = "is_one")]
        fmu_type: u32,
        #[serde(default)]
        callbacks: Callbacks,
        #[serde(default, skip_serializing_if = "is_false")]
        logging_on: bool,
    },
    /// `fmi2FreeInstance` of slot `c` (its FMU states are freed first).
    FreeInstance { c: usize },
    /// `fmi2SetDebugLogging`.
    SetDebugLogging {
        c: usize,
        on: bool,
        #[serde(default)]
        categories: Vec<String>,
        /// Pass a NULL array with `nCategories` = `categories.len()`.
        #[serde(default, skip_serializing_if = "is_false")]
        null_array: bool,
    },
    /// `fmi2SetupExperiment`; `None` = not defined.
    SetupExperiment {
        c: usize,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        tolerance: Option<Real>,
        start: Real,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        stop: Option<Real>,
    },
    /// `fmi2EnterInitializationMode`.
    EnterInitializationMode { c: usize },
    /// `fmi2ExitInitializationMode`.
    ExitInitializationMode { c: usize },
    /// `fmi2Terminate`.
    Terminate { c: usize },
    /// `fmi2Reset`.
    Reset { c: usize },
    /// `fmi2GetReal`.
    GetReal {
        c: usize,
        vars: Vec<Var>,
        #[serde(default, skip_serializing_if = "is_false")]
        null_arrays: bool,
    },
    /// `fmi2GetInteger`.
    GetInteger {
        c: usize,
        vars: Vec<Var>,
        #[serde(default, skip_serializing_if = "is_false")]
        null_arrays: bool,
    },
    /// `fmi2GetBoolean`.
    GetBoolean {
        c: usize,
        vars: Vec<Var>,
        #[serde(default, skip_serializing_if = "is_false")]
        null_arrays: bool,
    },
    /// `fmi2GetString`.
    GetString {
        c: usize,
        vars: Vec<Var>,
        #[serde(default, skip_serializing_if = "is_false")]
        null_arrays: bool,
    },
    /// `fmi2SetReal` (`values` cycled if shorter than `vars`).
    SetReal {
        c: usize,
        vars: Vec<Var>,
        values: Vec<Real>,
        #[serde(default, skip_serializing_if = "is_false")]
        null_arrays: bool,
    },
    /// `fmi2SetInteger`.
    SetInteger {
        c: usize,
        vars: Vec<Var>,
        values: Vec<i32>,
        #[serde(default, skip_serializing_if = "is_false")]
        null_arrays: bool,
    },
    /// `fmi2SetBoolean` (any int, not only 0 and 1).
    SetBoolean {
        c: usize,
        vars: Vec<Var>,
        values: Vec<i32>,
        #[serde(default, skip_serializing_if = "is_false")]
        null_arrays: bool,
    },
    /// `fmi2SetString` (`None` = a NULL string).
    SetString {
        c: usize,
        vars: Vec<Var>,
        values: Vec<Option<String>>,
        #[serde(default, skip_serializing_if = "is_false")]
        null_arrays: bool,
    },
    /// `fmi2GetFMUstate` into slot `s` (a filled slot is overwritten in place).
    GetFMUstate {
        c: usize,
        s: usize,
        /// Pass NULL instead of `&state`.
        #[serde(default, skip_serializing_if = "is_false")]
        null_pointer: bool,
    },
    /// `fmi2SetFMUstate` from slot `s`.
    SetFMUstate { c: usize, s: usize },
    /// `fmi2FreeFMUstate` of slot `s`.
    FreeFMUstate {
        c: usize,
        s: usize,
        #[serde(default, skip_serializing_if = "is_false")]
        null_pointer: bool,
    },
    /// `fmi2SerializedFMUstateSize` of slot `s`.
    SerializedFMUstateSize {
        c: usize,
        s: usize,
        #[serde(default, skip_serializing_if = "is_false")]
        null_size: bool,
    },
    /// `fmi2SerializeFMUstate` of slot `s` into blob `b`: the runner asks for the size first,
    /// then passes a buffer `shrink` bytes shorter (or NULL).
    SerializeFMUstate {
        c: usize,
        s: usize,
        b: usize,
        #[serde(default, skip_serializing_if = "is_zero")]
        shrink: usize,
        #[serde(default, skip_serializing_if = "is_false")]
        null_buffer: bool,
    },
    /// `fmi2DeSerializeFMUstate` of blob `b` (after `mutation`) into slot `s`.
    DeSerializeFMUstate {
        c: usize,
        b: usize,
        s: usize,
        #[serde(default)]
        mutation: Mutation,
        #[serde(default, skip_serializing_if = "is_false")]
        null_buffer: bool,
    },
    /// `fmi2GetDirectionalDerivative` (seed 1 for every known).
    GetDirectionalDerivative {
        c: usize,
        unknowns: Vec<Var>,
        knowns: Vec<Var>,
    },
    /// `fmi2SetRealInputDerivatives`.
    SetRealInputDerivatives {
        c: usize,
        vars: Vec<Var>,
        orders: Vec<i32>,
        values: Vec<Real>,
    },
    /// `fmi2GetRealOutputDerivatives`.
    GetRealOutputDerivatives {
        c: usize,
        vars: Vec<Var>,
        orders: Vec<i32>,
    },
    /// `fmi2DoStep`.
    DoStep {
        c: usize,
        #[serde(default)]
        t: Time,
        #[serde(default = "default_h")]
        h: Real,
        #[serde(default, skip_serializing_if = "is_false")]
        no_set_prior: bool,
    },
    /// `fmi2CancelStep`.
    CancelStep { c: usize },
    /// `fmi2GetStatus`.
    GetStatus {
        c: usize,
        kind: u32,
        #[serde(default, skip_serializing_if = "is_false")]
        null_value: bool,
    },
    /// `fmi2GetRealStatus`.
    GetRealStatus {
        c: usize,
        kind: u32,
        #[serde(default, skip_serializing_if = "is_false")]
        null_value: bool,
    },
    /// `fmi2GetIntegerStatus`.
    GetIntegerStatus {
        c: usize,
        kind: u32,
        #[serde(default, skip_serializing_if = "is_false")]
        null_value: bool,
    },
    /// `fmi2GetBooleanStatus`.
    GetBooleanStatus {
        c: usize,
        kind: u32,
        #[serde(default, skip_serializing_if = "is_false")]
        null_value: bool,
    },
    /// `fmi2GetStringStatus`.
    GetStringStatus {
        c: usize,
        kind: u32,
        #[serde(default, skip_serializing_if = "is_false")]
        null_value: bool,
    },
}

/// The 34 functions of the FMI 2.0 Co-Simulation API, by their C names.
pub const FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

impl Call {
    /// The C name of the function this call makes.
    pub fn function(&self) -> &'static str {
        use Call::*;
        match self {
            GetTypesPlatform => "fmi2GetTypesPlatform",
            GetVersion => "fmi2GetVersion",
            Instantiate { .. } => "fmi2Instantiate",
            FreeInstance { .. } => "fmi2FreeInstance",
            SetDebugLogging { .. } => "fmi2SetDebugLogging",
            SetupExperiment { .. } => "fmi2SetupExperiment",
            EnterInitializationMode { .. } => "fmi2EnterInitializationMode",
            ExitInitializationMode { .. } => "fmi2ExitInitializationMode",
            Terminate { .. } => "fmi2Terminate",
            Reset { .. } => "fmi2Reset",
            GetReal { .. } => "fmi2GetReal",
            GetInteger { .. } => "fmi2GetInteger",
            GetBoolean { .. } => "fmi2GetBoolean",
            GetString { .. } => "fmi2GetString",
            SetReal { .. } => "fmi2SetReal",
            SetInteger { .. } => "fmi2SetInteger",
            SetBoolean { .. } => "fmi2SetBoolean",
            SetString { .. } => "fmi2SetString",
            GetFMUstate { .. } => "fmi2GetFMUstate",
            SetFMUstate { .. } => "fmi2SetFMUstate",
            FreeFMUstate { .. } => "fmi2FreeFMUstate",
            SerializedFMUstateSize { .. } => "fmi2SerializedFMUstateSize",
            SerializeFMUstate { .. } => "fmi2SerializeFMUstate",
            DeSerializeFMUstate { .. } => "fmi2DeSerializeFMUstate",
            GetDirectionalDerivative { .. } => "fmi2GetDirectionalDerivative",
            SetRealInputDerivatives { .. } => "fmi2SetRealInputDerivatives",
            GetRealOutputDerivatives { .. } => "fmi2GetRealOutputDerivatives",
            DoStep { .. } => "fmi2DoStep",
            CancelStep { .. } => "fmi2CancelStep",
            GetStatus { .. } => "fmi2GetStatus",
            GetRealStatus { .. } => "fmi2GetRealStatus",
            GetIntegerStatus { .. } => "fmi2GetIntegerStatus",
            GetBooleanStatus { .. } => "fmi2GetBooleanStatus",
            GetStringStatus { .. } => "fmi2GetStringStatus",
        }
    }

    /// The slot numbers this call uses, so the runner can refuse a bad file up front.
    pub fn slots(&self) -> Vec<(char, usize)> {
        use Call::*;
        match self {
            GetTypesPlatform | GetVersion => vec![],
            Instantiate { c, .. }
            | FreeInstance { c }
            | SetDebugLogging { c, .. }
            | SetupExperiment { c, .. }
            | EnterInitializationMode { c }
            | ExitInitializationMode { c }
            | Terminate { c }
            | Reset { c }
            | GetReal { c, .. }
            | GetInteger { c, .. }
            | GetBoolean { c, .. }
            | GetString { c, .. }
            | SetReal { c, .. }
            | SetInteger { c, .. }
            | SetBoolean { c, .. }
            | SetString { c, .. }
            | GetDirectionalDerivative { c, .. }
            | SetRealInputDerivatives { c, .. }
            | GetRealOutputDerivatives { c, .. }
            | DoStep { c, .. }
            | CancelStep { c }
            | GetStatus { c, .. }
            | GetRealStatus { c, .. }
            | GetIntegerStatus { c, .. }
            | GetBooleanStatus { c, .. }
            | GetStringStatus { c, .. } => vec![('c', *c)],
            GetFMUstate { c, s, .. }
            | SetFMUstate { c, s }
            | FreeFMUstate { c, s, .. }
            | SerializedFMUstateSize { c, s, .. } => vec![('c', *c), ('s', *s)],
            SerializeFMUstate { c, s, b, .. } | DeSerializeFMUstate { c, s, b, .. } => {
                vec![('c', *c), ('s', *s), ('b', *b)]
            }
        }
    }
}

/// A named call sequence: one corpus file, or one case of the property test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sequence {
    /// Short name.
    #[serde(default)]
    pub name: String,
    /// What the sequence exercises.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The calls, in order.
    pub calls: Vec<Call>,
}

/// A renaming of variables, so that the generic corpus (written with FtStaController.fmu's
/// names) runs against another FMU: each name maps to a variable of that FMU with the same role
/// (`corpus/rename/<modelIdentifier>.json`). Names it does not list stay as they are (and are
/// unknown references if that FMU has no such variable, which the oracle checks as well).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Rename {
    /// Why the mapping is what it is.
    #[serde(default)]
    pub about: String,
    /// Corpus name -> this FMU's name.
    pub names: std::collections::BTreeMap<String, String>,
}

impl Rename {
    /// Reads a rename file; the error names the file.
    pub fn load(path: &std::path::Path) -> Result<Rename, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// `seq` with every named variable of every call renamed.
    pub fn apply(&self, seq: &Sequence) -> Sequence {
        fn walk(v: &mut serde_json::Value, names: &std::collections::BTreeMap<String, String>) {
            match v {
                serde_json::Value::Object(m) => {
                    for (k, x) in m.iter_mut() {
                        if matches!(k.as_str(), "vars" | "unknowns" | "knowns") {
                            if let serde_json::Value::Array(items) = x {
                                for item in items {
                                    if let Some(to) = item.as_str().and_then(|n| names.get(n)) {
                                        *item = serde_json::Value::String(to.clone());
                                    }
                                }
                            }
                        } else {
                            walk(x, names);
                        }
                    }
                }
                serde_json::Value::Array(items) => items.iter_mut().for_each(|x| walk(x, names)),
                _ => {}
            }
        }
        let mut value = serde_json::to_value(seq).expect("sequences serialize");
        walk(&mut value, &self.names);
        serde_json::from_value(value).expect("a renamed sequence is still a sequence")
    }
}

impl Sequence {
    /// Refuses slot numbers out of range, naming the call.
    pub fn check(&self) -> Result<(), String> {
        for (i, call) in self.calls.iter().enumerate() {
            for (kind, slot) in call.slots() {
                if slot >= SLOTS {
                    return Err(format!(
                        "sequence `{}` call {i} ({}): slot {kind} = {slot} is out of range: allowed 0..{SLOTS}",
                        self.name,
                        call.function()
                    ));
                }
            }
        }
        Ok(())
    }
}

impl Record {
    /// The record of call `index` of sequence `seq`, to `function`, before it returns.
    pub fn of_call(seq: usize, index: usize, function: &str) -> Record {
        Record {
            seq,
            index,
            function: function.into(),
            ..Record::default()
        }
    }

    /// The last record of sequence `seq`, which has `calls` calls: every one ran.
    pub fn done(seq: usize, calls: usize) -> Record {
        Record {
            seq,
            index: calls,
            done: true,
            ..Record::default()
        }
    }

    /// `why` prefixed with where it happened: the sequence, this record's call and function.
    pub fn locate(&self, sequence: &str, why: String) -> String {
        let housekeeping = if self.cleanup {
            ", runner housekeeping"
        } else {
            ""
        };
        format!(
            "sequence `{sequence}` call {} ({}{housekeeping}): {why}",
            self.index, self.function
        )
    }

    /// The record of a housekeeping call of the runner (`function` on instance slot `c`, state
    /// slot `s` if any) serving call `index` of sequence `seq`.
    pub fn cleanup(
        (seq, index): (usize, usize),
        function: &str,
        status: Option<u32>,
        messages: u64,
        c: usize,
        s: Option<usize>,
    ) -> Record {
        Record {
            seq,
            index,
            function: function.into(),
            status,
            messages,
            cleanup: true,
            c: Some(c),
            s,
            ..Record::default()
        }
    }
}

/// What the runner reports for one executed call (one JSON line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Record {
    /// Sequence number within the run.
    pub seq: usize,
    /// Index of the call within the sequence; housekeeping calls repeat the index of the call
    /// they serve (or the sequence length at the end) and have `cleanup` set.
    pub index: usize,
    /// C name of the function.
    pub function: String,
    /// Returned status (absent for the functions that return none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub status: Option<u32>,
    /// `fmi2Instantiate`: whether a component came back.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub created: Option<bool>,
    /// A NULL component was passed (empty slot).
    #[serde(default, skip_serializing_if = "is_false")]
    pub null_component: bool,
    /// Values read by `fmi2GetReal` / `fmi2GetRealStatus` (when the status is OK/Warning).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reals: Vec<Real>,
    /// Values read by the Integer/Boolean getters and status getters.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ints: Vec<i64>,
    /// Text returned (`fmi2GetTypesPlatform`, `fmi2GetVersion`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub text: Option<String>,
    /// `fmi2DoStep`: the communication point actually passed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t: Option<Real>,
    /// Size reported / buffer size used by the serialization functions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<usize>,
    /// Messages the FMU logged during the call.
    #[serde(default)]
    pub messages: u64,
    /// A housekeeping call made by the runner, not written in the sequence.
    #[serde(default, skip_serializing_if = "is_false")]
    pub cleanup: bool,
    /// Housekeeping calls: the instance slot they were made on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c: Option<usize>,
    /// Housekeeping `fmi2FreeFMUstate`: the state slot freed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub s: Option<usize>,
    /// Set on the last line of a sequence: every call ran.
    #[serde(default, skip_serializing_if = "is_false")]
    pub done: bool,
}
