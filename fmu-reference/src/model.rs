//! The `Reference` FMU model: THE variable table and the signal generator behind it.
//!
//! Six channels (altitude z in m; roll phi, pitch theta, yaw psi in rad; then the horizontal
//! position x, y in m, world frame, appended after the first four so their value references
//! did not move), each a constant, a step, a sine or a table of up to [`TABLE_POINTS`] samples,
//! output with its first and second time derivatives under the controller's input names
//! (`ref.z`, `ref.z_dot`, `ref.z_ddot`, ..., `ref.x`, `ref.y_ddot`), so an SSP connects them one
//! to one.
//!
//! Time: the outputs read after `fmi2DoStep(t, h)` are the references at `t + h`, the time at
//! which the importer hands them on; before the first step they are those at the start time of
//! `fmi2SetupExperiment`. A communication point within 1e-9 h of a multiple of `h` is taken as
//! that multiple, so a master that sums its step sizes (t drifts by a few ulp over 10⁴ steps) and
//! one that multiplies an index by `h` sample a step reference on the same side of its switch
//! time.

use std::sync::LazyLock;

use serde::{Deserialize, Serialize};

use fmi2_export::{Causality, IntRange, Model, RealRange, Unit, Value, Variability, Variable};

/// Largest number of samples of a table reference.
pub const TABLE_POINTS: usize = 16;

/// Number of reference channels: z, phi, theta, psi, x, y.
pub const CHANNELS: usize = 6;

/// Channel names, in table order: the controller's attitude-loop references, then its
/// (optional) horizontal position references.
pub const CHANNEL_NAMES: [&str; CHANNELS] = ["z", "phi", "theta", "psi", "x", "y"];

/// `kind` codes of a channel.
pub mod kind {
    /// `value` at all times.
    pub const CONSTANT: i32 = 0;
    /// `from` before `time`, `to` from `time` on (derivatives zero).
    pub const STEP: i32 = 1;
    /// `offset + amplitude·sin(angular_frequency·t + phase)`.
    pub const SINE: i32 = 2;
    /// Linear interpolation of `table_points` samples, held outside their time range.
    pub const TABLE: i32 = 3;
}

/// The parameters of one channel (every kind's fields; `kind` says which are used).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChannelConfig {
    /// Kind code, see [`kind`].
    pub kind: i32,
    /// Constant: the value.
    pub value: f64,
    /// Step: value before `time`.
    pub from: f64,
    /// Step: value from `time` on.
    pub to: f64,
    /// Step: switch time, s.
    pub time: f64,
    /// Sine: amplitude.
    pub amplitude: f64,
    /// Sine: angular frequency, rad/s.
    pub angular_frequency: f64,
    /// Sine: phase at t = 0, rad.
    pub phase: f64,
    /// Sine: offset.
    pub offset: f64,
    /// Table: number of samples used, 2..=TABLE_POINTS.
    pub table_points: i32,
    /// Table: sample times, s, strictly increasing over the first `table_points`.
    pub table_t: [f64; TABLE_POINTS],
    /// Table: sample values.
    pub table_v: [f64; TABLE_POINTS],
}

impl Default for ChannelConfig {
    fn default() -> Self {
        ChannelConfig {
            kind: kind::CONSTANT,
            value: 0.0,
            from: 0.0,
            to: 0.0,
            time: 0.0,
            amplitude: 0.0,
            angular_frequency: 0.0,
            phase: 0.0,
            offset: 0.0,
            table_points: 2,
            table_t: std::array::from_fn(|i| i as f64),
            table_v: [0.0; TABLE_POINTS],
        }
    }
}

/// Value, first and second time derivative of one channel.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Sample {
    /// Value (m or rad).
    pub value: f64,
    /// First derivative.
    pub rate: f64,
    /// Second derivative.
    pub accel: f64,
}

impl ChannelConfig {
    /// Checks the fields the kind uses; `channel` names the channel in the message.
    pub fn validate(&self, channel: &str) -> Result<(), String> {
        let bad = |field: &str, v: String, allowed: &str| {
            Err(format!(
                "parameter `{channel}.{field}` = {v} is out of range: allowed {allowed}"
            ))
        };
        match self.kind {
            kind::CONSTANT | kind::STEP | kind::SINE => Ok(()),
            kind::TABLE => {
                let n = self.table_points;
                if !(2..=TABLE_POINTS as i32).contains(&n) {
                    return bad(
                        "table_points",
                        n.to_string(),
                        &format!("integers in [2, {TABLE_POINTS}] for kind = 3 (table)"),
                    );
                }
                for k in 1..n as usize {
                    if self.table_t[k] <= self.table_t[k - 1] {
                        return bad(
                            &format!("table.t[{}]", k + 1),
                            self.table_t[k].to_string(),
                            &format!(
                                "strictly greater than table.t[{}] = {} (times strictly increasing)",
                                k,
                                self.table_t[k - 1]
                            ),
                        );
                    }
                }
                Ok(())
            }
            k => bad("kind", k.to_string(), "0 constant, 1 step, 2 sine, 3 table"),
        }
    }

    /// Value and derivatives at time `t` (s). `self` is assumed validated.
    pub fn at(&self, t: f64) -> Sample {
        match self.kind {
            kind::STEP => Sample {
                value: if t >= self.time { self.to } else { self.from },
                ..Default::default()
            },
            kind::SINE => {
                let (s, c) = (self.angular_frequency * t + self.phase).sin_cos();
                let (a, w) = (self.amplitude, self.angular_frequency);
                Sample {
                    value: self.offset + a * s,
                    rate: a * w * c,
                    accel: -a * w * w * s,
                }
            }
            kind::TABLE => {
                let n = self.table_points as usize;
                let (ts, v) = (&self.table_t[..n], &self.table_v[..n]);
                if t <= ts[0] {
                    return Sample {
                        value: v[0],
                        ..Default::default()
                    };
                }
                if t >= ts[n - 1] {
                    return Sample {
                        value: v[n - 1],
                        ..Default::default()
                    };
                }
                let k = ts.partition_point(|&x| x <= t);
                let slope = (v[k] - v[k - 1]) / (ts[k] - ts[k - 1]);
                Sample {
                    value: v[k - 1] + slope * (t - ts[k - 1]),
                    rate: slope,
                    accel: 0.0,
                }
            }
            _ => Sample {
                value: self.value,
                ..Default::default()
            },
        }
    }
}

/// `t + h`, snapped to the nearest multiple of `h` when within 1e-9 h of it (see the module docs).
pub fn next_communication_point(t: f64, h: f64) -> f64 {
    let next = t + h;
    let n = (next / h).round();
    let on_grid = n * h;
    if (next - on_grid).abs() <= 1e-9 * h {
        on_grid
    } else {
        next
    }
}

/// The FMU model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceGenerator {
    channels: [ChannelConfig; CHANNELS],
    /// Time the outputs are for, s.
    time: f64,
    outputs: [Sample; CHANNELS],
}

impl ReferenceGenerator {
    fn refresh(&mut self) {
        for (o, c) in self.outputs.iter_mut().zip(&self.channels) {
            *o = c.at(self.time);
        }
    }

    /// Moves to time `t` if every output there is finite; else leaves the model as it was and
    /// names the first output that is not (a sine whose amplitude times angular frequency
    /// squared overflows, a table slope over nearly equal times, ...).
    fn advance_to(&mut self, t: f64) -> Result<(), String> {
        let mut outputs = self.outputs;
        for (k, (o, c)) in outputs.iter_mut().zip(&self.channels).enumerate() {
            *o = c.at(t);
            let name = CHANNEL_NAMES[k];
            for (v, suffix) in [(o.value, ""), (o.rate, "_dot"), (o.accel, "_ddot")] {
                if !v.is_finite() {
                    return Err(format!(
                        "output `ref.{name}{suffix}` = {v} at t = {t} s is not finite: the \
                         parameters of channel `{name}` are out of range (allowed: values whose \
                         reference and first two derivatives are finite)"
                    ));
                }
            }
        }
        self.time = t;
        self.outputs = outputs;
        Ok(())
    }

    fn validate(&self) -> Result<(), String> {
        for (c, name) in self.channels.iter().zip(CHANNEL_NAMES) {
            c.validate(name)?;
        }
        Ok(())
    }

    /// A model at its start values but with the channel parameters `channels` (z, phi, theta,
    /// psi, x, y), used to write SSP parameter sets as the difference to the start values.
    pub fn with_channels(channels: [ChannelConfig; CHANNELS]) -> Self {
        let mut m = <Self as Model>::new();
        m.channels = channels;
        if m.validate().is_ok() {
            m.refresh();
        }
        m
    }

    /// The parameters of channel `i` (0 z, 1 phi, 2 theta, 3 psi, 4 x, 5 y).
    pub fn channel(&self, i: usize) -> &ChannelConfig {
        &self.channels[i]
    }
}

type M = ReferenceGenerator;

/// Leaks a generated name or description: the table lives for the whole process.
fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

fn value_of<const C: usize>(m: &M) -> f64 {
    m.outputs[C].value
}
fn rate_of<const C: usize>(m: &M) -> f64 {
    m.outputs[C].rate
}
fn accel_of<const C: usize>(m: &M) -> f64 {
    m.outputs[C].accel
}

macro_rules! channel_field {
    ($get:ident, $set:ident, $field:ident) => {
        fn $get<const C: usize>(m: &M) -> f64 {
            m.channels[C].$field
        }
        fn $set<const C: usize>(m: &mut M, v: f64) {
            m.channels[C].$field = v;
        }
    };
}
channel_field!(get_value, set_value, value);
channel_field!(get_from, set_from, from);
channel_field!(get_to, set_to, to);
channel_field!(get_time, set_time, time);
channel_field!(get_amplitude, set_amplitude, amplitude);
channel_field!(
    get_angular_frequency,
    set_angular_frequency,
    angular_frequency
);
channel_field!(get_phase, set_phase, phase);
channel_field!(get_offset, set_offset, offset);

fn get_kind<const C: usize>(m: &M) -> i32 {
    m.channels[C].kind
}
fn set_kind<const C: usize>(m: &mut M, v: i32) {
    m.channels[C].kind = v;
}
fn get_points<const C: usize>(m: &M) -> i32 {
    m.channels[C].table_points
}
fn set_points<const C: usize>(m: &mut M, v: i32) {
    m.channels[C].table_points = v;
}
fn get_table_t<const C: usize, const K: usize>(m: &M) -> f64 {
    m.channels[C].table_t[K]
}
fn set_table_t<const C: usize, const K: usize>(m: &mut M, v: f64) {
    m.channels[C].table_t[K] = v;
}
fn get_table_v<const C: usize, const K: usize>(m: &M) -> f64 {
    m.channels[C].table_v[K]
}
fn set_table_v<const C: usize, const K: usize>(m: &mut M, v: f64) {
    m.channels[C].table_v[K] = v;
}

type Getter = fn(&M) -> f64;
type Setter = fn(&mut M, f64);

/// The accessors of the table samples of channel `C`, index k = sample k + 1.
fn table_accessors<const C: usize>() -> [(Getter, Setter, Getter, Setter); TABLE_POINTS] {
    macro_rules! row {
        ($($k:literal)*) => {
            [$((
                get_table_t::<C, $k> as Getter,
                set_table_t::<C, $k> as Setter,
                get_table_v::<C, $k> as Getter,
                set_table_v::<C, $k> as Setter,
            )),*]
        };
    }
    row!(0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15)
}

fn output(name: String, unit: &'static str, description: String, get: Getter) -> Variable<M> {
    Variable {
        name: leak(name),
        description: leak(description),
        causality: Causality::Output,
        variability: Variability::Continuous,
        value: Value::Real {
            unit,
            range: RealRange::FINITE,
            get,
            set: None,
        },
        // Before the first step an output depends on its channel's parameters; the table lists
        // them in `channel_rows` (filled after the parameters exist, see `build_table`).
        initial_dependencies: &[],
    }
}

fn real_parameter(
    name: String,
    unit: &'static str,
    description: String,
    get: Getter,
    set: Setter,
) -> Variable<M> {
    Variable {
        name: leak(name),
        description: leak(description),
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        value: Value::Real {
            unit,
            range: RealRange::FINITE,
            get,
            set: Some(set),
        },
        initial_dependencies: &[],
    }
}

/// The rows of channel `C` (`name`, `unit` of its value): outputs first, then parameters.
fn channel_rows<const C: usize>(name: &str, unit: &'static str, rows: &mut Vec<Variable<M>>) {
    let (rate_unit, accel_unit) = match unit {
        "m" => ("m/s", "m/s2"),
        _ => ("rad/s", "rad/s2"),
    };
    let what = match name {
        "z" => "Altitude reference z_d, world frame (z up)",
        "phi" => "Roll reference phi_d",
        "theta" => "Pitch reference theta_d",
        "psi" => "Yaw reference psi_d",
        "x" => "Horizontal position reference x_d, world frame (the controller's outer loop)",
        _ => "Horizontal position reference y_d, world frame (the controller's outer loop)",
    };
    // Parameters that decide this channel's outputs before the first step.
    let mut deps: Vec<&'static str> = Vec::new();
    let start = rows.len();
    rows.push(output(
        format!("ref.{name}"),
        unit,
        what.to_string(),
        value_of::<C>,
    ));
    rows.push(output(
        format!("ref.{name}_dot"),
        rate_unit,
        format!("First time derivative of ref.{name}"),
        rate_of::<C>,
    ));
    rows.push(output(
        format!("ref.{name}_ddot"),
        accel_unit,
        format!("Second time derivative of ref.{name}"),
        accel_of::<C>,
    ));
    let kind_name = leak(format!("{name}.kind"));
    deps.push(kind_name);
    rows.push(Variable {
        name: kind_name,
        description: leak(format!(
            "Shape of ref.{name}: 0 constant ({name}.value), 1 step ({name}.from before {name}.time, {name}.to from then on), 2 sine ({name}.offset + {name}.amplitude sin({name}.angular_frequency t + {name}.phase)), 3 table (linear between the {name}.table_points samples {name}.table.t/v[k], held outside)"
        )),
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        value: Value::Integer {
            range: IntRange {
                min: 0,
                max: 3,
                even: false,
            },
            get: get_kind::<C>,
            set: Some(set_kind::<C>),
        },
        initial_dependencies: &[],
    });
    let fields: [(&str, &'static str, &str, Getter, Setter); 8] = [
        (
            "value",
            unit,
            "Constant reference value (kind 0)",
            get_value::<C>,
            set_value::<C>,
        ),
        (
            "from",
            unit,
            "Step: value before the switch time (kind 1)",
            get_from::<C>,
            set_from::<C>,
        ),
        (
            "to",
            unit,
            "Step: value from the switch time on (kind 1)",
            get_to::<C>,
            set_to::<C>,
        ),
        (
            "time",
            "s",
            "Step: switch time (kind 1)",
            get_time::<C>,
            set_time::<C>,
        ),
        (
            "amplitude",
            unit,
            "Sine: amplitude (kind 2)",
            get_amplitude::<C>,
            set_amplitude::<C>,
        ),
        (
            "angular_frequency",
            "rad/s",
            "Sine: angular frequency omega (kind 2)",
            get_angular_frequency::<C>,
            set_angular_frequency::<C>,
        ),
        (
            "phase",
            "rad",
            "Sine: phase at t = 0 (kind 2)",
            get_phase::<C>,
            set_phase::<C>,
        ),
        (
            "offset",
            unit,
            "Sine: offset added to the sine (kind 2)",
            get_offset::<C>,
            set_offset::<C>,
        ),
    ];
    for (field, u, desc, get, set) in fields {
        let v = real_parameter(
            format!("{name}.{field}"),
            u,
            format!("{desc} of ref.{name}"),
            get,
            set,
        );
        deps.push(v.name);
        rows.push(v);
    }
    let points_name = leak(format!("{name}.table_points"));
    deps.push(points_name);
    rows.push(Variable {
        name: points_name,
        description: leak(format!(
            "Table: number of samples of ref.{name} used (kind 3), the first {name}.table.t/v[1..n]"
        )),
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        value: Value::Integer {
            range: IntRange {
                min: 2,
                max: TABLE_POINTS as i32,
                even: false,
            },
            get: get_points::<C>,
            set: Some(set_points::<C>),
        },
        initial_dependencies: &[],
    });
    for (k, (gt, st, gv, sv)) in table_accessors::<C>().into_iter().enumerate() {
        let t = real_parameter(
            format!("{name}.table.t[{}]", k + 1),
            "s",
            format!(
                "Table: time of sample {} of ref.{name} (kind 3), strictly increasing",
                k + 1
            ),
            gt,
            st,
        );
        let v = real_parameter(
            format!("{name}.table.v[{}]", k + 1),
            unit,
            format!("Table: value of sample {} of ref.{name} (kind 3)", k + 1),
            gv,
            sv,
        );
        deps.push(t.name);
        deps.push(v.name);
        rows.push(t);
        rows.push(v);
    }
    let deps: &'static [&'static str] = Box::leak(deps.into_boxed_slice());
    for row in &mut rows[start..start + 3] {
        row.initial_dependencies = deps;
    }
}

fn build_table() -> Vec<Variable<M>> {
    let mut rows = Vec::new();
    channel_rows::<0>("z", "m", &mut rows);
    channel_rows::<1>("phi", "rad", &mut rows);
    channel_rows::<2>("theta", "rad", &mut rows);
    channel_rows::<3>("psi", "rad", &mut rows);
    // Appended: value references of the four channels above stay where they were.
    channel_rows::<4>("x", "m", &mut rows);
    channel_rows::<5>("y", "m", &mut rows);
    rows
}

/// The variable table (value reference = index), built once.
pub static VARIABLES: LazyLock<Vec<Variable<M>>> = LazyLock::new(build_table);

/// Units with their SI base-unit exponents.
pub static UNITS: &[Unit] = &[
    Unit::new("m", 0, 1, 0, 0),
    Unit::new("m/s", 0, 1, -1, 0),
    Unit::new("m/s2", 0, 1, -2, 0),
    Unit::new("rad", 0, 0, 0, 1),
    Unit::new("rad/s", 0, 0, -1, 1),
    Unit::new("rad/s2", 0, 0, -2, 1),
    Unit::new("s", 0, 0, 1, 0),
];

impl Model for ReferenceGenerator {
    const MODEL_IDENTIFIER: &'static str = "Reference";
    const MODEL_NAME: &'static str = "Reference";
    const GUID: &'static str = "{5d0c7a52-8f4e-4d1b-9a57-3c2e61f0b9a4}";
    const DESCRIPTION: &'static str = "Reference signals (constant, step, sine, table) with their first two time derivatives for the altitude, attitude and horizontal position channels of a quadrotor flight controller";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const AUTHOR: &'static str = "FtSta project";
    const LICENSE: &'static str = "MIT OR Apache-2.0";
    const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 10.0, 0.001);

    fn variables() -> &'static [Variable<Self>] {
        &VARIABLES
    }

    fn units() -> &'static [Unit] {
        UNITS
    }

    fn new() -> Self {
        let mut m = ReferenceGenerator {
            channels: [ChannelConfig::default(); CHANNELS],
            time: 0.0,
            outputs: [Sample::default(); CHANNELS],
        };
        m.refresh();
        m
    }

    fn set_start_time(&mut self, start: f64) {
        self.time = start;
    }

    fn update_outputs(&mut self) -> Result<(), String> {
        // Before the first step: the references at the start time (a table that is not yet
        // valid is reported at fmi2ExitInitializationMode, and evaluated as a constant here).
        if self.validate().is_ok() {
            self.advance_to(self.time)?;
        }
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        self.validate()?;
        self.advance_to(self.time)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.advance_to(next_communication_point(t, h))
    }

    fn save(&self, out: &mut Vec<u8>) {
        let bytes = postcard::to_allocvec(self).expect("plain data always serializes");
        out.extend_from_slice(&bytes);
    }

    fn load(bytes: &[u8]) -> Result<Self, String> {
        let (m, rest): (ReferenceGenerator, _) = postcard::take_from_bytes(bytes)
            .map_err(|e| format!("serialized model data cannot be read: {e}"))?;
        if !rest.is_empty() {
            return Err(format!(
                "serialized model data has {} unexpected trailing bytes",
                rest.len()
            ));
        }
        m.validate()?;
        let finite = m.time.is_finite()
            && m.outputs
                .iter()
                .all(|o| o.value.is_finite() && o.rate.is_finite() && o.accel.is_finite());
        if !finite {
            return Err("serialized model data holds a non-finite time or output".into());
        }
        Ok(m)
    }

    fn documentation_html() -> String {
        format!(
            "<p>Reference signals for the six channels of the flight controller (altitude <code>z</code> in m, \
             roll <code>phi</code>, pitch <code>theta</code>, yaw <code>psi</code> in rad, horizontal position \
             <code>x</code>, <code>y</code> in m, world frame), output under the \
             controller's input names with their first and second time derivatives, so an SSP connects \
             <code>ref.*</code> one to one. Each channel is a constant, a step (derivatives zero: the jump's impulse \
             is not passed on), a sine or a table of up to {TABLE_POINTS} samples (linear interpolation, held \
             outside its time range, second derivative zero between samples), chosen by <code>&lt;channel&gt;.kind</code>.</p>\
             <p>Time: the outputs read after <code>fmi2DoStep(t, h)</code> are the references at <i>t</i>+<i>h</i>, \
             the time at which a master hands them on; before the first step they are those at the start time of \
             <code>fmi2SetupExperiment</code>. A communication point within 1e-9&middot;<i>h</i> of a multiple of \
             <i>h</i> is taken as that multiple, so a master summing its step sizes and one multiplying an index \
             by <i>h</i> sample a step on the same side of its switch time. All parameters are fixed; \
             <code>fmi2ExitInitializationMode</code> checks the kinds and the tables.</p>"
        )
    }
}
