//! The CBOR-aware mutations of a state's model data ([`Mutation::ModelValue`],
//! [`Mutation::ModelPath`]): the model data decoded as a `ciborium::Value`, one value replaced,
//! re-encoded. The framing around it (payload length, CRC) is the caller's.
//!
//! [`Mutation::ModelValue`]: crate::calls::Mutation::ModelValue
//! [`Mutation::ModelPath`]: crate::calls::Mutation::ModelPath

use ciborium::Value;

use crate::calls::Extreme;

/// Bytes of the payload's fixed fields before the model's own data (machine state u8, start
/// time f64, time f64, stop-time flag u8, stop time f64), from the documented state layout.
pub const FIXED_PAYLOAD_BYTES: usize = 1 + 8 + 8 + 1 + 8;

/// Nesting of [`Extreme::DeepMap`]: the stack-overflow blob had 300.
const DEEP_MAP_LEVELS: usize = 300;

/// Length of [`Extreme::LongString`], bytes.
const LONG_STRING_BYTES: usize = 64 * 1024;

/// Where the parts of a serialized state are, from the layout the FMU documents (magic 8,
/// version 4, GUID length 2 + GUID, payload length 8, payload, CRC-32 4), read here on its own
/// so the mutations do not reuse the FMU's parser.
pub struct StateLayout<'a> {
    /// Offset of the payload length field.
    pub length_at: usize,
    /// The payload.
    pub payload: &'a [u8],
}

impl<'a> StateLayout<'a> {
    /// The layout of `blob`, if its lengths are consistent.
    pub fn of(blob: &'a [u8]) -> Option<Self> {
        let guid_len = u16::from_le_bytes(blob.get(12..14)?.try_into().ok()?) as usize;
        let length_at = 14 + guid_len;
        let payload_len =
            u64::from_le_bytes(blob.get(length_at..length_at + 8)?.try_into().ok()?) as usize;
        let start = length_at + 8;
        let payload = blob.get(start..start.checked_add(payload_len)?)?;
        (start + payload_len + 4 == blob.len()).then_some(StateLayout { length_at, payload })
    }
}

/// The model data of `payload` as one CBOR item, if it is exactly one (no trailing bytes).
pub fn decode(payload: &[u8]) -> Option<Value> {
    let model = payload.get(FIXED_PAYLOAD_BYTES..)?;
    let mut reader = std::io::Cursor::new(model);
    let value: Value = ciborium::de::from_reader(&mut reader).ok()?;
    (reader.position() as usize == model.len()).then_some(value)
}

/// `payload` with its model data replaced by the encoding of `value`.
pub fn encode_into(payload: &mut Vec<u8>, value: &Value) {
    payload.truncate(FIXED_PAYLOAD_BYTES);
    ciborium::into_writer(value, &mut *payload).expect("a CBOR value always encodes");
}

/// The CBOR value `extreme` stands for, typed after `old` where it has a float and an integer
/// form.
pub fn value_of(extreme: Extreme, old: Option<&Value>) -> Value {
    let float_slot = matches!(old, Some(Value::Float(_)));
    let number = |f: f64, i: i128| {
        if float_slot {
            Value::Float(f)
        } else {
            Value::Integer(i.try_into().expect("the named integers fit CBOR"))
        }
    };
    match extreme {
        Extreme::Nan => Value::Float(f64::NAN),
        Extreme::Inf => Value::Float(f64::INFINITY),
        Extreme::NegInf => Value::Float(f64::NEG_INFINITY),
        Extreme::Huge => Value::Float(1e308),
        Extreme::MinusOne => number(-1.0, -1),
        Extreme::Zero => number(0.0, 0),
        Extreme::TwoPow63 => number(2f64.powi(63), 1i128 << 63),
        Extreme::LongString => Value::Text("x".repeat(LONG_STRING_BYTES)),
        Extreme::DeepMap => {
            let mut v = Value::Map(Vec::new());
            for _ in 0..DEEP_MAP_LEVELS {
                v = Value::Map(vec![(Value::Text("deep".into()), v)]);
            }
            v
        }
        Extreme::Float(r) => Value::Float(r.0),
        Extreme::Int(i) => Value::Integer(i.into()),
    }
}

fn is_leaf(v: &Value) -> bool {
    match v {
        Value::Array(a) => a.is_empty(),
        Value::Map(m) => m.is_empty(),
        Value::Tag(_, inner) => is_leaf(inner),
        _ => true,
    }
}

/// Number of leaves of `v`: values that are not a non-empty array or map (map keys excluded).
pub fn leaf_count(v: &Value) -> usize {
    match v {
        _ if is_leaf(v) => 1,
        Value::Array(a) => a.iter().map(leaf_count).sum(),
        Value::Map(m) => m.iter().map(|(_, x)| leaf_count(x)).sum(),
        Value::Tag(_, inner) => leaf_count(inner),
        _ => 1,
    }
}

/// Replaces leaf number `*k` (depth first) of `v` by `extreme`; true once done.
pub fn replace_leaf(v: &mut Value, k: &mut usize, extreme: Extreme) -> bool {
    if is_leaf(v) {
        if *k == 0 {
            *v = value_of(extreme, Some(v));
            return true;
        }
        *k -= 1;
        return false;
    }
    match v {
        Value::Array(a) => a.iter_mut().any(|x| replace_leaf(x, k, extreme)),
        Value::Map(m) => m.iter_mut().any(|(_, x)| replace_leaf(x, k, extreme)),
        Value::Tag(_, inner) => replace_leaf(inner, k, extreme),
        _ => false,
    }
}

/// Sets the value at the dotted `path` of `root` (see [`Mutation::ModelPath`]); Err names the
/// segment that does not resolve.
///
/// [`Mutation::ModelPath`]: crate::calls::Mutation::ModelPath
pub fn set_path(root: &mut Value, path: &str, extreme: Extreme) -> Result<(), String> {
    let segments: Vec<&str> = if path.is_empty() {
        Vec::new()
    } else {
        path.split('.').collect()
    };
    let Some((last, parents)) = segments.split_last() else {
        return Err("an empty path names no value to set".into());
    };
    let mut v = root;
    for seg in parents {
        v = child(v, seg).ok_or_else(|| format!("path `{path}`: no `{seg}`"))?;
    }
    if let Some(slot) = child(v, last) {
        *slot = value_of(extreme, Some(slot));
        return Ok(());
    }
    match v {
        Value::Map(m) => {
            m.push((Value::Text((*last).into()), value_of(extreme, None)));
            Ok(())
        }
        _ => Err(format!(
            "path `{path}`: no `{last}`, and its parent is not a map"
        )),
    }
}

/// The entry `seg` of a map (text key) or an array (index).
fn child<'v>(v: &'v mut Value, seg: &str) -> Option<&'v mut Value> {
    match v {
        Value::Map(m) => m
            .iter_mut()
            .find(|(k, _)| k.as_text() == Some(seg))
            .map(|(_, x)| x),
        Value::Array(a) => a.get_mut(seg.parse::<usize>().ok()?),
        Value::Tag(_, inner) => child(inner, seg),
        _ => None,
    }
}

/// The dotted path of every leaf of `v`, in the order [`replace_leaf`] counts them (map keys
/// that are not text are shown in CBOR diagnostic-like form).
pub fn leaf_paths(v: &Value) -> Vec<String> {
    fn walk(v: &Value, prefix: &str, out: &mut Vec<String>) {
        let join = |seg: &str| {
            if prefix.is_empty() {
                seg.to_string()
            } else {
                format!("{prefix}.{seg}")
            }
        };
        if is_leaf(v) {
            out.push(prefix.to_string());
            return;
        }
        match v {
            Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    walk(x, &join(&i.to_string()), out);
                }
            }
            Value::Map(m) => {
                for (k, x) in m {
                    let key = k.as_text().map_or_else(|| format!("{k:?}"), str::to_string);
                    walk(x, &join(&key), out);
                }
            }
            Value::Tag(_, inner) => walk(inner, prefix, out),
            _ => out.push(prefix.to_string()),
        }
    }
    let mut out = Vec::new();
    walk(v, "", &mut out);
    out
}
