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

use serde::{Deserialize, Serialize};

use fmi2_export::{Causality, IntRange, Model, RealBlock, RealRange, Unit, Variability, Variable};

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
pub use reference_signal::Sample;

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
            kind::STEP => reference_signal::step(self.from, self.to, self.time, t),
            kind::SINE => reference_signal::sine(
                self.amplitude,
                self.angular_frequency,
                self.phase,
                self.offset,
                t,
            ),
            kind::TABLE => {
                let n = self.table_points as usize;
                reference_signal::table(&self.table_t[..n], &self.table_v[..n], t)
            }
            _ => reference_signal::constant(self.value),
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
    /// Per channel its three outputs (value, first and second derivative; table order), for the
    /// FMI layer's bulk path ([`Model::real_blocks`]); always equal to `outputs` (written with
    /// them; not saved, rebuilt on load).
    #[serde(skip)]
    output_block: [[f64; 3]; CHANNELS],
}

impl ReferenceGenerator {
    fn refresh(&mut self) {
        for (o, c) in self.outputs.iter_mut().zip(&self.channels) {
            *o = c.at(self.time);
        }
        self.sync_block();
    }

    /// Copies `outputs` into `output_block`.
    fn sync_block(&mut self) {
        for (b, o) in self.output_block.iter_mut().zip(&self.outputs) {
            *b = [o.value, o.rate, o.accel];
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
        self.sync_block();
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

/// The block of channel `C`'s three outputs (value references `C`·[`CHANNEL_ROWS`] + 0..3).
const fn output_block<const C: usize>() -> RealBlock<M> {
    RealBlock::outputs((C * CHANNEL_ROWS) as u32, 3, |m| &m.output_block[C])
}

/// The outputs a master reads every step, stored as plain arrays too, for the FMI layer's bulk
/// path: one block per channel (a channel's three outputs are adjacent rows, its parameters
/// follow). (The layer checks each block against the table and ignores one that does not fit;
/// the model's tests check that none is ignored and that each reads the rows' storage.)
static REAL_BLOCKS: &[RealBlock<M>] = &[
    output_block::<0>(),
    output_block::<1>(),
    output_block::<2>(),
    output_block::<3>(),
    output_block::<4>(),
    output_block::<5>(),
];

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

/// An output row (its initial dependencies are filled in by [`VARIABLES`]).
macro_rules! output {
    ($name:expr, $unit:expr, $desc:expr, $get:expr) => {
        Variable::real(
            $name,
            $desc,
            Causality::Output,
            Variability::Continuous,
            $unit,
            RealRange::FINITE,
            $get,
            None,
        )
    };
}

/// Range of a parameter by its unit: what a flight reference can physically be, wide enough
/// for any vehicle, narrow enough that a sine's second derivative (amplitude × ω²) and every
/// value the channel forms stay finite. Positions within 1000 km; angles within a thousand
/// turns; times within 1e9 s (three decades); angular frequencies within 1e4 rad/s (1.6 kHz,
/// far beyond any attitude loop).
const fn parameter_range(unit: &str) -> RealRange {
    let u = unit.as_bytes();
    let bound = match u {
        b"m" => 1e6,
        b"rad" => 2e3 * std::f64::consts::PI,
        b"s" => 1e9,
        b"rad/s" => 1e4,
        _ => f64::INFINITY,
    };
    if bound.is_finite() {
        RealRange::closed(-bound, bound)
    } else {
        RealRange::FINITE
    }
}

macro_rules! real_parameter {
    ($name:expr, $unit:expr, $desc:expr, $get:expr, $set:expr) => {
        Variable::real(
            $name,
            $desc,
            Causality::Parameter,
            Variability::Fixed,
            $unit,
            parameter_range($unit),
            $get,
            Some($set),
        )
    };
}

/// A fixed Integer parameter in `[min, max]`.
macro_rules! int_parameter {
    ($name:expr, $min:expr, $max:expr, $desc:expr, $get:expr, $set:expr) => {
        Variable::integer(
            $name,
            $desc,
            Causality::Parameter,
            Variability::Fixed,
            IntRange::between($min, $max),
            $get,
            Some($set),
        )
    };
}

/// The table as one array literal: per channel (index `$c`, name, units of the value and its
/// derivatives, what the value is) its three outputs, then its parameters. Names and
/// descriptions are `concat!`ed at compile time, so the table is static data.
macro_rules! table {
    ($(($c:literal, $name:literal, $unit:literal, $rate:literal, $accel:literal, $what:literal)),* $(,)?) => {
        [
            $(
                output!(concat!("ref.", $name), $unit, $what, value_of::<$c>),
                output!(concat!("ref.", $name, "_dot"), $rate, concat!("First time derivative of ref.", $name), rate_of::<$c>),
                output!(concat!("ref.", $name, "_ddot"), $accel, concat!("Second time derivative of ref.", $name), accel_of::<$c>),
                int_parameter!(concat!($name, ".kind"), 0, 3, concat!("Shape of ref.", $name, ": 0 constant (", $name, ".value), 1 step (", $name, ".from before ", $name, ".time, ", $name, ".to from then on), 2 sine (", $name, ".offset + ", $name, ".amplitude sin(", $name, ".angular_frequency t + ", $name, ".phase)), 3 table (linear between the ", $name, ".table_points samples ", $name, ".table.t/v[k], held outside)"), get_kind::<$c>, set_kind::<$c>),
                real_parameter!(concat!($name, ".value"), $unit, concat!("Constant reference value (kind 0) of ref.", $name), get_value::<$c>, set_value::<$c>),
                real_parameter!(concat!($name, ".from"), $unit, concat!("Step: value before the switch time (kind 1) of ref.", $name), get_from::<$c>, set_from::<$c>),
                real_parameter!(concat!($name, ".to"), $unit, concat!("Step: value from the switch time on (kind 1) of ref.", $name), get_to::<$c>, set_to::<$c>),
                real_parameter!(concat!($name, ".time"), "s", concat!("Step: switch time (kind 1) of ref.", $name), get_time::<$c>, set_time::<$c>),
                real_parameter!(concat!($name, ".amplitude"), $unit, concat!("Sine: amplitude (kind 2) of ref.", $name), get_amplitude::<$c>, set_amplitude::<$c>),
                real_parameter!(concat!($name, ".angular_frequency"), "rad/s", concat!("Sine: angular frequency omega (kind 2) of ref.", $name), get_angular_frequency::<$c>, set_angular_frequency::<$c>),
                real_parameter!(concat!($name, ".phase"), "rad", concat!("Sine: phase at t = 0 (kind 2) of ref.", $name), get_phase::<$c>, set_phase::<$c>),
                real_parameter!(concat!($name, ".offset"), $unit, concat!("Sine: offset added to the sine (kind 2) of ref.", $name), get_offset::<$c>, set_offset::<$c>),
                int_parameter!(concat!($name, ".table_points"), 2, TABLE_POINTS as i32, concat!("Table: number of samples of ref.", $name, " used (kind 3), the first ", $name, ".table.t/v[1..n]"), get_points::<$c>, set_points::<$c>),
                real_parameter!(concat!($name, ".table.t[1]"), "s", concat!("Table: time of sample 1 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 0>, set_table_t::<$c, 0>),
                real_parameter!(concat!($name, ".table.v[1]"), $unit, concat!("Table: value of sample 1 of ref.", $name, " (kind 3)"), get_table_v::<$c, 0>, set_table_v::<$c, 0>),
                real_parameter!(concat!($name, ".table.t[2]"), "s", concat!("Table: time of sample 2 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 1>, set_table_t::<$c, 1>),
                real_parameter!(concat!($name, ".table.v[2]"), $unit, concat!("Table: value of sample 2 of ref.", $name, " (kind 3)"), get_table_v::<$c, 1>, set_table_v::<$c, 1>),
                real_parameter!(concat!($name, ".table.t[3]"), "s", concat!("Table: time of sample 3 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 2>, set_table_t::<$c, 2>),
                real_parameter!(concat!($name, ".table.v[3]"), $unit, concat!("Table: value of sample 3 of ref.", $name, " (kind 3)"), get_table_v::<$c, 2>, set_table_v::<$c, 2>),
                real_parameter!(concat!($name, ".table.t[4]"), "s", concat!("Table: time of sample 4 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 3>, set_table_t::<$c, 3>),
                real_parameter!(concat!($name, ".table.v[4]"), $unit, concat!("Table: value of sample 4 of ref.", $name, " (kind 3)"), get_table_v::<$c, 3>, set_table_v::<$c, 3>),
                real_parameter!(concat!($name, ".table.t[5]"), "s", concat!("Table: time of sample 5 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 4>, set_table_t::<$c, 4>),
                real_parameter!(concat!($name, ".table.v[5]"), $unit, concat!("Table: value of sample 5 of ref.", $name, " (kind 3)"), get_table_v::<$c, 4>, set_table_v::<$c, 4>),
                real_parameter!(concat!($name, ".table.t[6]"), "s", concat!("Table: time of sample 6 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 5>, set_table_t::<$c, 5>),
                real_parameter!(concat!($name, ".table.v[6]"), $unit, concat!("Table: value of sample 6 of ref.", $name, " (kind 3)"), get_table_v::<$c, 5>, set_table_v::<$c, 5>),
                real_parameter!(concat!($name, ".table.t[7]"), "s", concat!("Table: time of sample 7 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 6>, set_table_t::<$c, 6>),
                real_parameter!(concat!($name, ".table.v[7]"), $unit, concat!("Table: value of sample 7 of ref.", $name, " (kind 3)"), get_table_v::<$c, 6>, set_table_v::<$c, 6>),
                real_parameter!(concat!($name, ".table.t[8]"), "s", concat!("Table: time of sample 8 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 7>, set_table_t::<$c, 7>),
                real_parameter!(concat!($name, ".table.v[8]"), $unit, concat!("Table: value of sample 8 of ref.", $name, " (kind 3)"), get_table_v::<$c, 7>, set_table_v::<$c, 7>),
                real_parameter!(concat!($name, ".table.t[9]"), "s", concat!("Table: time of sample 9 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 8>, set_table_t::<$c, 8>),
                real_parameter!(concat!($name, ".table.v[9]"), $unit, concat!("Table: value of sample 9 of ref.", $name, " (kind 3)"), get_table_v::<$c, 8>, set_table_v::<$c, 8>),
                real_parameter!(concat!($name, ".table.t[10]"), "s", concat!("Table: time of sample 10 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 9>, set_table_t::<$c, 9>),
                real_parameter!(concat!($name, ".table.v[10]"), $unit, concat!("Table: value of sample 10 of ref.", $name, " (kind 3)"), get_table_v::<$c, 9>, set_table_v::<$c, 9>),
                real_parameter!(concat!($name, ".table.t[11]"), "s", concat!("Table: time of sample 11 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 10>, set_table_t::<$c, 10>),
                real_parameter!(concat!($name, ".table.v[11]"), $unit, concat!("Table: value of sample 11 of ref.", $name, " (kind 3)"), get_table_v::<$c, 10>, set_table_v::<$c, 10>),
                real_parameter!(concat!($name, ".table.t[12]"), "s", concat!("Table: time of sample 12 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 11>, set_table_t::<$c, 11>),
                real_parameter!(concat!($name, ".table.v[12]"), $unit, concat!("Table: value of sample 12 of ref.", $name, " (kind 3)"), get_table_v::<$c, 11>, set_table_v::<$c, 11>),
                real_parameter!(concat!($name, ".table.t[13]"), "s", concat!("Table: time of sample 13 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 12>, set_table_t::<$c, 12>),
                real_parameter!(concat!($name, ".table.v[13]"), $unit, concat!("Table: value of sample 13 of ref.", $name, " (kind 3)"), get_table_v::<$c, 12>, set_table_v::<$c, 12>),
                real_parameter!(concat!($name, ".table.t[14]"), "s", concat!("Table: time of sample 14 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 13>, set_table_t::<$c, 13>),
                real_parameter!(concat!($name, ".table.v[14]"), $unit, concat!("Table: value of sample 14 of ref.", $name, " (kind 3)"), get_table_v::<$c, 13>, set_table_v::<$c, 13>),
                real_parameter!(concat!($name, ".table.t[15]"), "s", concat!("Table: time of sample 15 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 14>, set_table_t::<$c, 14>),
                real_parameter!(concat!($name, ".table.v[15]"), $unit, concat!("Table: value of sample 15 of ref.", $name, " (kind 3)"), get_table_v::<$c, 14>, set_table_v::<$c, 14>),
                real_parameter!(concat!($name, ".table.t[16]"), "s", concat!("Table: time of sample 16 of ref.", $name, " (kind 3), strictly increasing"), get_table_t::<$c, 15>, set_table_t::<$c, 15>),
                real_parameter!(concat!($name, ".table.v[16]"), $unit, concat!("Table: value of sample 16 of ref.", $name, " (kind 3)"), get_table_v::<$c, 15>, set_table_v::<$c, 15>),
            )*
        ]
    };
}

/// Rows per channel: 3 outputs, `kind`, 8 Real fields, `table_points`, 2 × [`TABLE_POINTS`].
const CHANNEL_ROWS: usize = 3 + 1 + 8 + 1 + 2 * TABLE_POINTS;

/// Parameters per channel (every row of a channel after its three outputs).
const CHANNEL_PARAMETERS: usize = CHANNEL_ROWS - 3;

/// The table without the outputs' initial dependencies.
// A const, not a static, because `VARIABLES` takes it by value; it is used only in static
// initialisers, i.e. at compile time, so no copy of it exists at run time.
#[allow(clippy::large_const_arrays)]
const ROWS: [Variable<M>; CHANNELS * CHANNEL_ROWS] = table![
    (
        0,
        "z",
        "m",
        "m/s",
        "m/s2",
        "Altitude reference z_d, world frame (z up)"
    ),
    (1, "phi", "rad", "rad/s", "rad/s2", "Roll reference phi_d"),
    (
        2,
        "theta",
        "rad",
        "rad/s",
        "rad/s2",
        "Pitch reference theta_d"
    ),
    (3, "psi", "rad", "rad/s", "rad/s2", "Yaw reference psi_d"),
    // Appended: value references of the four channels above stay where they were.
    (
        4,
        "x",
        "m",
        "m/s",
        "m/s2",
        "Horizontal position reference x_d, world frame (the controller's outer loop)"
    ),
    (
        5,
        "y",
        "m",
        "m/s",
        "m/s2",
        "Horizontal position reference y_d, world frame (the controller's outer loop)"
    ),
];

/// Names of each channel's parameters, in table order.
const fn channel_parameter_names(
    rows: &[Variable<M>],
) -> [[&'static str; CHANNEL_PARAMETERS]; CHANNELS] {
    let mut names = [[""; CHANNEL_PARAMETERS]; CHANNELS];
    let mut c = 0;
    while c < CHANNELS {
        let mut k = 0;
        while k < CHANNEL_PARAMETERS {
            let row = &rows[c * CHANNEL_ROWS + 3 + k];
            assert!(matches!(row.causality, Causality::Parameter));
            names[c][k] = row.name;
            k += 1;
        }
        c += 1;
    }
    names
}

/// Before the first step an output depends on its channel's parameters.
static PARAMETER_NAMES: [[&str; CHANNEL_PARAMETERS]; CHANNELS] = channel_parameter_names(&ROWS);

const fn with_initial_dependencies(
    mut rows: [Variable<M>; CHANNELS * CHANNEL_ROWS],
    names: &'static [[&'static str; CHANNEL_PARAMETERS]; CHANNELS],
) -> [Variable<M>; CHANNELS * CHANNEL_ROWS] {
    let mut c = 0;
    while c < CHANNELS {
        let mut k = 0;
        while k < 3 {
            let row = &mut rows[c * CHANNEL_ROWS + k];
            assert!(matches!(row.causality, Causality::Output));
            row.initial_dependencies = &names[c];
            k += 1;
        }
        c += 1;
    }
    rows
}

/// The variable table (value reference = index): static data, built at compile time, so a
/// host that loads and unloads the library allocates nothing for it.
pub static VARIABLES: [Variable<M>; CHANNELS * CHANNEL_ROWS] =
    with_initial_dependencies(ROWS, &PARAMETER_NAMES);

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
            output_block: [[0.0; 3]; CHANNELS],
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
        let (mut m, rest): (ReferenceGenerator, _) = postcard::take_from_bytes(bytes)
            .map_err(|e| format!("serialized model data cannot be read: {e}"))?;
        if !rest.is_empty() {
            return Err(format!(
                "serialized model data has {} unexpected trailing bytes",
                rest.len()
            ));
        }
        m.validate()?;
        if !m.time.is_finite() {
            return Err(format!(
                "serialized model data holds time = {}: allowed finite",
                m.time
            ));
        }
        // The outputs are a function of the parameters and the time: recomputed rather than
        // taken from the bytes, so a crafted state cannot show values its channels do not
        // produce (an error names an output that is not finite there).
        m.advance_to(m.time)
            .map_err(|e| format!("serialized model data: {e}"))?;
        Ok(m)
    }

    fn check_clock(&self, _start_time: f64, time: f64) -> Result<(), String> {
        // The outputs are for the instance's time (snapped to the step grid within 1e-9 h).
        let tolerance = 1e-6 * time.abs().max(1.0);
        if (self.time - time).abs() > tolerance {
            return Err(format!(
                "serialized state holds references for t = {} s, the instance is at {time} s: \
                 allowed within {tolerance:e} s",
                self.time
            ));
        }
        Ok(())
    }

    fn real_blocks() -> &'static [RealBlock<Self>] {
        REAL_BLOCKS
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
