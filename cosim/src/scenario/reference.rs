//! Reference signals: the kinds a scenario may name (constant, step, sine, table), evaluated by
//! [`reference_signal`] (the implementation `Reference.fmu` shares), and the per-run plan that
//! shares one `sin_cos` among sines of the same frequency and phase.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::Scenario;

/// Shape of a reference signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReferenceKind {
    /// `value` at all times.
    Constant,
    /// `from` before `time`, `to` from `time` on (derivatives zero: the jump's impulse is not
    /// passed on, as with a step input in a block diagram).
    Step,
    /// `offset + amplitude·sin(ω·t + phase)`, ω from `angular_frequency` (rad/s) or
    /// `frequency_hz` (Hz).
    Sine,
    /// Samples from the CSV `file` (header `t,value`), linearly interpolated and held constant
    /// outside its time range.
    Table,
}

/// One reference signal as written: `kind` and the fields that kind uses. (A flat table rather
/// than a tagged enum, so a wrong field is reported with its own path and line.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSignal {
    /// The shape.
    pub kind: ReferenceKind,
    /// Constant: the value (m or rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// Step: value before `time` (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<f64>,
    /// Step: value from `time` on (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to: Option<f64>,
    /// Step: switch time, s, in [0, inf) (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<f64>,
    /// Sine: amplitude (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<f64>,
    /// Sine: ω in rad/s (this or `frequency_hz`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angular_frequency: Option<f64>,
    /// Sine: f in Hz, ω = 2π·f (this or `angular_frequency`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    /// Sine: phase at t = 0, rad (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<f64>,
    /// Sine: offset (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
    /// Table: CSV path, relative to the scenario file (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
}

/// A reference ready to evaluate (tables loaded).
#[derive(Debug, Clone, PartialEq)]
pub enum Reference {
    /// See [`ReferenceKind::Constant`].
    Constant(f64),
    /// See [`ReferenceKind::Step`].
    Step {
        /// Before.
        from: f64,
        /// After.
        to: f64,
        /// When, s.
        time: f64,
    },
    /// See [`ReferenceKind::Sine`]; `omega` in rad/s.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// ω, rad/s.
        omega: f64,
        /// Phase, rad.
        phase: f64,
        /// Offset.
        offset: f64,
    },
    /// Strictly increasing times (s) and values.
    Table {
        /// Sample times, s.
        t: Vec<f64>,
        /// Sample values.
        v: Vec<f64>,
    },
}

/// Value, first and second derivative of a reference at one time.
pub type ReferenceSample = reference_signal::Sample;

/// offset + A·sin(ωt + φ) and its derivatives, from s = sin(ωt + φ) and c = cos(ωt + φ).
pub(crate) fn sine_sample(
    amplitude: f64,
    omega: f64,
    offset: f64,
    s: f64,
    c: f64,
) -> ReferenceSample {
    reference_signal::sine_from(amplitude, omega, offset, s, c)
}

impl Reference {
    /// Value and derivatives at time `t` (s).
    pub fn at(&self, t: f64) -> ReferenceSample {
        match self {
            Reference::Constant(v) => reference_signal::constant(*v),
            Reference::Step { from, to, time } => reference_signal::step(*from, *to, *time, t),
            Reference::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => reference_signal::sine(*amplitude, *omega, *phase, *offset, t),
            Reference::Table { t: ts, v } => reference_signal::table(ts, v, t),
        }
    }

    /// The size of the motion this reference asks for, the scale of the tracking measures:
    /// the sine's amplitude, the step's height, half a table's range; `None` for a constant.
    pub fn scale(&self) -> Option<f64> {
        let s = match self {
            Reference::Constant(_) => return None,
            Reference::Step { from, to, .. } => (to - from).abs(),
            Reference::Sine { amplitude, .. } => amplitude.abs(),
            Reference::Table { v, .. } => {
                let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
                let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                (hi - lo) / 2.0
            }
        };
        (s > 0.0).then_some(s)
    }

    /// Whether the paper's step-response definitions (rise, overshoot, settling) are meaningful
    /// for this reference.
    pub fn is_step(&self) -> bool {
        matches!(self, Reference::Step { .. })
    }

    /// Short human-readable form, e.g. `2 + 1·sin(0.5 t)`.
    pub fn describe(&self) -> String {
        match self {
            Reference::Constant(v) => format!("constant {v}"),
            Reference::Step { from, to, time } => format!("step {from} → {to} at {time} s"),
            Reference::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => {
                let ph = if *phase != 0.0 {
                    format!(" + {phase}")
                } else {
                    String::new()
                };
                let off = if *offset != 0.0 {
                    format!("{offset} + ")
                } else {
                    String::new()
                };
                format!("{off}{amplitude}·sin({omega} t{ph}) (ω in rad/s)")
            }
            Reference::Table { t, .. } => format!("table of {} samples", t.len()),
        }
    }
}

/// How one channel of a [`ReferencePlan`] is evaluated.
#[derive(Debug, Clone, Copy)]
enum Slot<'a> {
    /// The same sample at every time (a constant).
    Fixed(ReferenceSample),
    /// A sine whose sin/cos is that of argument `group` of the plan.
    Sine {
        amplitude: f64,
        omega: f64,
        offset: f64,
        group: usize,
    },
    /// Anything else, through [`Reference::at`].
    Other(&'a Reference),
}

/// The references z, φ, θ, ψ, x, y of a scenario, classified once for a run: constants become
/// fixed samples, and sines of the same angular frequency and phase share one `sin_cos` per
/// time (the paper's four references: one). Every sample is bit for bit that of
/// [`Reference::at`] (the same operations on the same operands), so a run with the plan and a
/// run without it, or the Reference FMU, agree exactly.
#[derive(Debug, Clone)]
pub struct ReferencePlan<'a> {
    slots: [Slot<'a>; 6],
    /// (ω, phase) of each distinct sine argument.
    groups: [(f64, f64); 6],
    n_groups: usize,
}

impl<'a> ReferencePlan<'a> {
    /// The plan of `scenario`'s references.
    pub fn new(scenario: &'a Scenario) -> Self {
        let mut groups = [(0.0, 0.0); 6];
        let mut n_groups = 0;
        let channels = scenario.references.iter().chain(&scenario.horizontal);
        let mut slots = [Slot::Fixed(ReferenceSample::default()); 6];
        for (slot, r) in slots.iter_mut().zip(channels) {
            *slot = match *r {
                Reference::Constant(_) => Slot::Fixed(r.at(0.0)),
                Reference::Sine {
                    amplitude,
                    omega,
                    phase,
                    offset,
                } => {
                    // Grouped by the bits of (ω, phase): equal operands, equal sin_cos.
                    let same = |g: &(f64, f64)| {
                        (g.0.to_bits(), g.1.to_bits()) == (omega.to_bits(), phase.to_bits())
                    };
                    let group = match groups[..n_groups].iter().position(same) {
                        Some(g) => g,
                        None => {
                            groups[n_groups] = (omega, phase);
                            n_groups += 1;
                            n_groups - 1
                        }
                    };
                    Slot::Sine {
                        amplitude,
                        omega,
                        offset,
                        group,
                    }
                }
                _ => Slot::Other(r),
            };
        }
        ReferencePlan {
            slots,
            groups,
            n_groups,
        }
    }

    /// z, φ, θ, ψ (as [`Scenario::references_at`]) and x, y (as [`Scenario::horizontal_at`])
    /// at time `t`.
    pub fn at(&self, t: f64) -> ([ReferenceSample; 4], [ReferenceSample; 2]) {
        let mut sc = [(0.0, 0.0); 6];
        for (v, &(omega, phase)) in sc.iter_mut().zip(&self.groups[..self.n_groups]) {
            *v = (omega * t + phase).sin_cos();
        }
        let sample = |slot: &Slot| match *slot {
            Slot::Fixed(s) => s,
            Slot::Sine {
                amplitude,
                omega,
                offset,
                group,
            } => {
                let (s, c) = sc[group];
                sine_sample(amplitude, omega, offset, s, c)
            }
            Slot::Other(r) => r.at(t),
        };
        let s = &self.slots;
        (
            [sample(&s[0]), sample(&s[1]), sample(&s[2]), sample(&s[3])],
            [sample(&s[4]), sample(&s[5])],
        )
    }
}

pub(crate) fn resolve_reference(
    s: &ReferenceSignal,
    base: &Path,
) -> Result<Reference, (String, String)> {
    let kind_name = match s.kind {
        ReferenceKind::Constant => "constant",
        ReferenceKind::Step => "step",
        ReferenceKind::Sine => "sine",
        ReferenceKind::Table => "table",
    };
    let allowed: &[&str] = match s.kind {
        ReferenceKind::Constant => &["value"],
        ReferenceKind::Step => &["from", "to", "time"],
        ReferenceKind::Sine => &[
            "amplitude",
            "angular_frequency",
            "frequency_hz",
            "phase",
            "offset",
        ],
        ReferenceKind::Table => &["file"],
    };
    let given = [
        ("value", s.value.is_some()),
        ("from", s.from.is_some()),
        ("to", s.to.is_some()),
        ("time", s.time.is_some()),
        ("amplitude", s.amplitude.is_some()),
        ("angular_frequency", s.angular_frequency.is_some()),
        ("frequency_hz", s.frequency_hz.is_some()),
        ("phase", s.phase.is_some()),
        ("offset", s.offset.is_some()),
        ("file", s.file.is_some()),
    ];
    for (name, present) in given {
        if present && !allowed.contains(&name) {
            return Err((
                format!(".{name}"),
                format!(
                    "does not apply to kind \"{kind_name}\": allowed fields {}",
                    allowed.join(", ")
                ),
            ));
        }
    }
    let required = |name: &str, v: Option<f64>| {
        v.ok_or_else(|| {
            (
                String::new(),
                format!("kind \"{kind_name}\" needs `{name}`"),
            )
        })
    };
    let finite = |name: &str, v: f64| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err((format!(".{name}"), format!("{v} is not finite")))
        }
    };
    Ok(match s.kind {
        ReferenceKind::Constant => {
            Reference::Constant(finite("value", required("value", s.value)?)?)
        }
        ReferenceKind::Step => {
            let from = finite("from", s.from.unwrap_or(0.0))?;
            let to = finite("to", required("to", s.to)?)?;
            let time = s.time.unwrap_or(0.0);
            if !(time.is_finite() && time >= 0.0) {
                return Err((
                    ".time".into(),
                    format!("{time} s is out of range: allowed [0, inf) s"),
                ));
            }
            Reference::Step { from, to, time }
        }
        ReferenceKind::Sine => {
            let omega = match (s.angular_frequency, s.frequency_hz) {
                (Some(w), None) => {
                    if !(w.is_finite() && w > 0.0) {
                        return Err((
                            ".angular_frequency".into(),
                            format!("{w} rad/s is out of range: allowed (0, inf) rad/s"),
                        ));
                    }
                    w
                }
                (None, Some(f)) => {
                    if !(f.is_finite() && f > 0.0) {
                        return Err((
                            ".frequency_hz".into(),
                            format!("{f} Hz is out of range: allowed (0, inf) Hz"),
                        ));
                    }
                    std::f64::consts::TAU * f
                }
                _ => {
                    return Err((
                        String::new(),
                        "a sine needs exactly one of `angular_frequency` (rad/s) and \
                         `frequency_hz` (Hz)"
                            .into(),
                    ))
                }
            };
            Reference::Sine {
                amplitude: finite("amplitude", required("amplitude", s.amplitude)?)?,
                omega,
                phase: finite("phase", s.phase.unwrap_or(0.0))?,
                offset: finite("offset", s.offset.unwrap_or(0.0))?,
            }
        }
        ReferenceKind::Table => {
            let file = s
                .file
                .as_ref()
                .ok_or_else(|| (String::new(), "kind \"table\" needs `file`".to_string()))?;
            let (t, v) = read_table(&base.join(file)).map_err(|m| (".file".to_string(), m))?;
            Reference::Table { t, v }
        }
    })
}

fn read_table(path: &Path) -> Result<(Vec<f64>, Vec<f64>), String> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_path(path)
        .map_err(|e| format!("cannot read table `{}`: {e}", path.display()))?;
    let headers = reader
        .headers()
        .map_err(|e| format!("table `{}`: {e}", path.display()))?
        .clone();
    if headers.len() != 2 || &headers[0] != "t" || &headers[1] != "value" {
        return Err(format!(
            "table `{}`: the header must be `t,value`, found `{}`",
            path.display(),
            headers.iter().collect::<Vec<_>>().join(",")
        ));
    }
    let (mut t, mut v) = (Vec::new(), Vec::new());
    for (row, rec) in reader.records().enumerate() {
        let line = row + 2;
        let rec = rec.map_err(|e| format!("table `{}` line {line}: {e}", path.display()))?;
        let num = |i: usize, what: &str| -> Result<f64, String> {
            let x: f64 = rec[i].parse().map_err(|_| {
                format!(
                    "table `{}` line {line}: {what} `{}` is not a number",
                    path.display(),
                    &rec[i]
                )
            })?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(format!(
                    "table `{}` line {line}: {what} is not finite",
                    path.display()
                ))
            }
        };
        let ti = num(0, "t")?;
        if let Some(&prev) = t.last() {
            if ti <= prev {
                return Err(format!(
                    "table `{}` line {line}: times must increase strictly ({ti} after {prev})",
                    path.display()
                ));
            }
        }
        t.push(ti);
        v.push(num(1, "value")?);
    }
    if t.is_empty() {
        return Err(format!("table `{}` has no rows", path.display()));
    }
    Ok((t, v))
}
