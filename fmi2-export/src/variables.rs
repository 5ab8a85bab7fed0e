//! The shape of a model's variable table: one row per FMI variable, holding everything the
//! wrapper, `modelDescription.xml` and the documentation need (name, causality, variability,
//! type, unit, allowed range, description) and how to read and write the value in the model.
//! The value reference of a row is its index in the table.

use std::fmt;

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set by the importer before the start and kept (initial = "exact").
    Parameter,
    /// Set by the importer at every communication point.
    Input,
    /// Computed by the model.
    Output,
}

/// FMI 2.0 variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Settable only before `fmi2ExitInitializationMode`.
    Fixed,
    /// Settable also between steps; takes effect at the next step.
    Tunable,
    /// Changes only at communication points (Integer/Boolean signals).
    Discrete,
    /// Real signal.
    Continuous,
}

impl Causality {
    /// The attribute value in `modelDescription.xml`.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

impl Variability {
    /// The attribute value in `modelDescription.xml`.
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// Allowed interval of a Real value; open ends exclude the bound. Values must also be finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealRange {
    /// Lower bound (may be −∞).
    pub min: f64,
    /// Whether `min` itself is excluded.
    pub min_open: bool,
    /// Upper bound (may be +∞).
    pub max: f64,
    /// Whether `max` itself is excluded.
    pub max_open: bool,
}

impl RealRange {
    /// Any finite value.
    pub const FINITE: RealRange = RealRange {
        min: f64::NEG_INFINITY,
        min_open: true,
        max: f64::INFINITY,
        max_open: true,
    };
    /// (0, ∞).
    pub const POSITIVE: RealRange = RealRange::open(0.0, f64::INFINITY);
    /// [0, ∞).
    pub const NON_NEGATIVE: RealRange = RealRange {
        min: 0.0,
        min_open: false,
        max: f64::INFINITY,
        max_open: true,
    };

    /// (min, max).
    pub const fn open(min: f64, max: f64) -> Self {
        RealRange {
            min,
            min_open: true,
            max,
            max_open: true,
        }
    }

    /// [min, max].
    pub const fn closed(min: f64, max: f64) -> Self {
        RealRange {
            min,
            min_open: false,
            max,
            max_open: false,
        }
    }

    /// Whether `v` is finite and inside the interval.
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.min_open {
            v > self.min
        } else {
            v >= self.min
        };
        let below = if self.max_open {
            v < self.max
        } else {
            v <= self.max
        };
        v.is_finite() && above && below
    }
}

impl fmt::Display for RealRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let lo = if self.min_open { '(' } else { '[' };
        let hi = if self.max_open { ')' } else { ']' };
        let num = |v: f64| {
            if v == f64::INFINITY {
                "inf".to_string()
            } else if v == f64::NEG_INFINITY {
                "-inf".to_string()
            } else {
                format!("{v}")
            }
        };
        write!(f, "{lo}{}, {}{hi}", num(self.min), num(self.max))?;
        if self.min == f64::NEG_INFINITY && self.max == f64::INFINITY {
            write!(f, ", finite")?;
        }
        Ok(())
    }
}

/// Allowed values of an Integer variable: `min..=max`, optionally even numbers only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IntRange {
    /// Smallest allowed value.
    pub min: i32,
    /// Largest allowed value.
    pub max: i32,
    /// Only even values are allowed.
    pub even: bool,
}

impl IntRange {
    /// `min..=max`, every value in it allowed.
    pub const fn between(min: i32, max: i32) -> Self {
        IntRange {
            min,
            max,
            even: false,
        }
    }

    /// Whether `v` is allowed.
    pub fn contains(&self, v: i32) -> bool {
        v >= self.min && v <= self.max && (!self.even || v % 2 == 0)
    }
}

impl fmt::Display for IntRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.even {
            write!(f, "even integers in [{}, {}]", self.min, self.max)
        } else {
            write!(f, "integers in [{}, {}]", self.min, self.max)
        }
    }
}

/// Type, unit, range and accessors of a variable of model `M`.
pub enum Value<M> {
    /// `fmi2Real`.
    Real {
        /// Unit name, declared in `<UnitDefinitions>` (empty: none).
        unit: &'static str,
        /// Allowed values.
        range: RealRange,
        /// Reads the value.
        get: fn(&M) -> f64,
        /// Writes the value (None for outputs).
        set: Option<fn(&mut M, f64)>,
    },
    /// `fmi2Integer`.
    Integer {
        /// Allowed values.
        range: IntRange,
        /// Reads the value.
        get: fn(&M) -> i32,
        /// Writes the value (None for outputs).
        set: Option<fn(&mut M, i32)>,
    },
    /// `fmi2Boolean`.
    Boolean {
        /// Reads the value.
        get: fn(&M) -> bool,
        /// Writes the value (None for outputs).
        set: Option<fn(&mut M, bool)>,
    },
}

/// The FMI type of a variable, for messages and type checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// Real.
    Real,
    /// Integer.
    Integer,
    /// Boolean.
    Boolean,
    /// String (no variable of this model has it; kept for the wrong-type messages).
    String,
}

impl VarType {
    /// The element name in `modelDescription.xml`.
    pub fn as_str(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        }
    }
}

impl<M> Value<M> {
    /// The FMI type.
    pub fn var_type(&self) -> VarType {
        match self {
            Value::Real { .. } => VarType::Real,
            Value::Integer { .. } => VarType::Integer,
            Value::Boolean { .. } => VarType::Boolean,
        }
    }

    /// The allowed values as text, for messages and documentation.
    pub fn allowed(&self) -> String {
        match self {
            Value::Real { range, .. } => range.to_string(),
            Value::Integer { range, .. } => range.to_string(),
            Value::Boolean { .. } => "{false, true}".to_string(),
        }
    }
}

impl<M> Value<M> {
    /// The value as a number (a boolean as 0 or 1).
    pub fn get_number(&self, m: &M) -> f64 {
        match self {
            Value::Real { get, .. } => get(m),
            Value::Integer { get, .. } => get(m) as f64,
            Value::Boolean { get, .. } => f64::from(u8::from(get(m))),
        }
    }

    /// Writes a number (an integer truncated toward zero, a boolean true when nonzero);
    /// `false` for a value that has no setter (an output).
    pub fn set_number(&self, m: &mut M, v: f64) -> bool {
        match self {
            Value::Real { set: Some(s), .. } => s(m, v),
            Value::Integer { set: Some(s), .. } => s(m, v as i32),
            Value::Boolean { set: Some(s), .. } => s(m, v != 0.0),
            _ => return false,
        }
        true
    }
}

/// The row named `name` of a table (for tools and tests that drive a model by name, as an
/// importer does); `None` if there is none.
pub fn find<M>(table: &'static [Variable<M>], name: &str) -> Option<&'static Variable<M>> {
    table.iter().find(|v| v.name == name)
}

/// The names of the rows of `causality` whose type is one of `types`, in table order (what an
/// importer lists from the model description).
pub fn names<M>(
    table: &'static [Variable<M>],
    causality: Causality,
    types: &[VarType],
) -> Vec<&'static str> {
    table
        .iter()
        .filter(|v| v.causality == causality && types.contains(&v.value.var_type()))
        .map(|v| v.name)
        .collect()
}

/// One row of the variable table.
pub struct Variable<M> {
    /// Structured name, e.g. `omega_meas[1]` or `gains.z.k`.
    pub name: &'static str,
    /// One-line meaning, with its frame where it is a vector component.
    pub description: &'static str,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Type, unit, range and accessors.
    pub value: Value<M>,
    /// For outputs: names of the inputs and parameters the value depends on before the first
    /// step (`<InitialUnknowns>`). After a step outputs depend on no input at that communication
    /// point (sampled data), so `<Outputs>` lists none.
    pub initial_dependencies: &'static [&'static str],
}

impl<M> Variable<M> {
    /// A Real row, with no initial dependencies (see [`Variable::depending_on`]).
    #[allow(clippy::too_many_arguments)]
    pub const fn real(
        name: &'static str,
        description: &'static str,
        causality: Causality,
        variability: Variability,
        unit: &'static str,
        range: RealRange,
        get: fn(&M) -> f64,
        set: Option<fn(&mut M, f64)>,
    ) -> Self {
        let value = Value::Real {
            unit,
            range,
            get,
            set,
        };
        Variable::new(name, description, causality, variability, value)
    }

    /// An Integer row, with no initial dependencies.
    pub const fn integer(
        name: &'static str,
        description: &'static str,
        causality: Causality,
        variability: Variability,
        range: IntRange,
        get: fn(&M) -> i32,
        set: Option<fn(&mut M, i32)>,
    ) -> Self {
        let value = Value::Integer { range, get, set };
        Variable::new(name, description, causality, variability, value)
    }

    const fn new(
        name: &'static str,
        description: &'static str,
        causality: Causality,
        variability: Variability,
        value: Value<M>,
    ) -> Self {
        Variable {
            name,
            description,
            causality,
            variability,
            value,
            initial_dependencies: &[],
        }
    }

    /// The row with the `<InitialUnknowns>` dependencies `names`.
    pub const fn depending_on(mut self, names: &'static [&'static str]) -> Self {
        self.initial_dependencies = names;
        self
    }
}

/// Whether two names are the same (`==` on `str` is not available in a `const fn`).
const fn same_name(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// Whether `row` is a parameter (or, `with_inputs`, an input) not named in `except`.
const fn is_dependency<M>(row: &Variable<M>, with_inputs: bool, except: &[&str]) -> bool {
    let known = match row.causality {
        Causality::Parameter => true,
        Causality::Input => with_inputs,
        Causality::Output => false,
    };
    let mut k = 0;
    while k < except.len() {
        if same_name(row.name, except[k]) {
            return false;
        }
        k += 1;
    }
    known
}

/// How many names [`dependency_names`] picks from `rows` (the length of its array).
pub const fn dependency_count<M>(
    rows: &[Variable<M>],
    with_inputs: bool,
    except: &[&str],
) -> usize {
    let (mut n, mut i) = (0, 0);
    while i < rows.len() {
        if is_dependency(&rows[i], with_inputs, except) {
            n += 1;
        }
        i += 1;
    }
    n
}

/// The names of the parameters (and, `with_inputs`, the inputs) of `rows` but those in `except`,
/// in table order: the initial dependencies of outputs that depend on all of them, built at
/// compile time (`N` from [`dependency_count`]).
pub const fn dependency_names<M, const N: usize>(
    rows: &[Variable<M>],
    with_inputs: bool,
    except: &[&str],
) -> [&'static str; N] {
    let mut names = [""; N];
    let (mut k, mut i) = (0, 0);
    while i < rows.len() {
        if is_dependency(&rows[i], with_inputs, except) {
            names[k] = rows[i].name;
            k += 1;
        }
        i += 1;
    }
    assert!(k == N);
    names
}

/// `rows` with `deps` as the initial dependencies of every output row that names none (at
/// compile time, so the table stays static data).
pub const fn with_output_dependencies<M, const N: usize>(
    mut rows: [Variable<M>; N],
    deps: &'static [&'static str],
) -> [Variable<M>; N] {
    let mut i = 0;
    while i < N {
        if matches!(rows[i].causality, Causality::Output) && rows[i].initial_dependencies.is_empty()
        {
            rows[i].initial_dependencies = deps;
        }
        i += 1;
    }
    rows
}

/// A unit of `<UnitDefinitions>` with its SI base-unit exponents.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Unit {
    /// Unit name as used in the variables' `unit` attribute.
    pub name: &'static str,
    /// Exponent of kg.
    pub kg: i32,
    /// Exponent of m.
    pub m: i32,
    /// Exponent of s.
    pub s: i32,
    /// Exponent of rad.
    pub rad: i32,
}

impl Unit {
    /// `name` = kg^`kg`·m^`m`·s^`s`·rad^`rad`.
    pub const fn new(name: &'static str, kg: i32, m: i32, s: i32, rad: i32) -> Unit {
        Unit {
            name,
            kg,
            m,
            s,
            rad,
        }
    }
}

/// A run of consecutive Real variables of the table (value references `first` to
/// `first + len − 1`) that the model also stores as one plain `[f64]` array, element `i` being
/// the value of variable `first + i`.
///
/// `fmi2SetReal` / `fmi2GetReal` on an ascending, contiguous run of value references inside a
/// block then check the values against precomputed bounds and copy the slice, instead of one
/// accessor call per value; everything else (and any value the check refuses) goes through
/// the rows' accessors as before. The rows stay the source of truth for the model
/// description, the messages and every other path: the block is only a faster way to the same
/// storage, which [`check_real_blocks`](crate::instance::check_real_blocks) verifies.
pub struct RealBlock<M> {
    /// Value reference of the first variable.
    pub first: u32,
    /// Number of variables.
    pub len: u32,
    /// The values, `len` of them.
    pub values: fn(&M) -> &[f64],
    /// The values for writing, for a block of settable variables (`None` for outputs). The
    /// rows' setters must store exactly there (besides anything `changed` does).
    pub values_mut: Option<fn(&mut M) -> &mut [f64]>,
    /// Called once after values were written through `values_mut`: what the rows' setters do
    /// besides storing the value (mark outputs stale, mirror the values into the model's
    /// structs).
    pub changed: fn(&mut M),
}

impl<M> RealBlock<M> {
    /// A block of `len` outputs from value reference `first`, read from `values`: nothing to
    /// write, nothing to do after a write.
    pub const fn outputs(first: u32, len: u32, values: fn(&M) -> &[f64]) -> Self {
        RealBlock {
            first,
            len,
            values,
            values_mut: None,
            changed: unchanged::<M>,
        }
    }
}

/// [`RealBlock::changed`] of a block whose writes need nothing besides the store.
fn unchanged<M>(_: &mut M) {}
