//! Scenario files (TOML): duration, communication step, initial state, one reference per
//! channel, FMU parameter overrides and the plant's options (vehicle, motors, faults, noise…).
//! Unknown fields are refused; every error names the field path and the line.
//!
//! ```toml
//! name = "example"
//! duration = 10.0          # s
//! step = 0.001             # s, communication step
//! [initial_state]
//! position = [0.0, 0.0, 2.0]
//! [reference.z]            # channels: z (m), phi, theta, psi (rad)
//! kind = "sine"            # constant | step | sine | table
//! amplitude = 1.0
//! angular_frequency = 0.5  # rad/s (or frequency_hz = …, Hz)
//! offset = 2.0
//! [parameters]             # FMU parameters by name, set before initialisation
//! allocation = 1
//! [plant]                  # rapier_plant::PlantConfig: true vehicle, motor, noise, …
//! ground = true
//! substeps = 1             # plant integration substeps per communication step
//! [[plant.faults]]
//! time = 0.0
//! rotor = 4
//! kind = "speed"
//! level = 0.4
//! ```

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::fmu::contract::StartValue;
use quadrotor_plant::{FaultKind, InitialState, PlantConfig, PlantError};

/// Channel names in reference order z, φ, θ, ψ.
pub const CHANNELS: [&str; 4] = ["z", "phi", "theta", "psi"];

/// A scenario that cannot be used; the message names the file, line, field path and what is
/// allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{location}: {message}")]
pub struct ScenarioError {
    /// `file:line:column`, or just the file when no position applies.
    pub location: String,
    /// Dotted field path, if known.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
}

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
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferenceSample {
    /// Value.
    pub value: f64,
    /// First time derivative.
    pub rate: f64,
    /// Second time derivative.
    pub accel: f64,
}

/// offset + A·sin(ωt + φ) and its derivatives, from s = sin(ωt + φ) and c = cos(ωt + φ).
fn sine_sample(amplitude: f64, omega: f64, offset: f64, s: f64, c: f64) -> ReferenceSample {
    ReferenceSample {
        value: offset + amplitude * s,
        rate: amplitude * omega * c,
        accel: -amplitude * omega * omega * s,
    }
}

impl Reference {
    /// Value and derivatives at time `t` (s).
    pub fn at(&self, t: f64) -> ReferenceSample {
        match self {
            Reference::Constant(v) => ReferenceSample {
                value: *v,
                ..Default::default()
            },
            Reference::Step { from, to, time } => ReferenceSample {
                value: if t >= *time { *to } else { *from },
                ..Default::default()
            },
            Reference::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => {
                let (s, c) = (omega * t + phase).sin_cos();
                sine_sample(*amplitude, *omega, *offset, s, c)
            }
            Reference::Table { t: ts, v } => {
                let n = ts.len();
                if t <= ts[0] {
                    return ReferenceSample {
                        value: v[0],
                        ..Default::default()
                    };
                }
                if t >= ts[n - 1] {
                    return ReferenceSample {
                        value: v[n - 1],
                        ..Default::default()
                    };
                }
                // First sample strictly after t: t lies in [ts[k-1], ts[k]).
                let k = ts.partition_point(|&x| x <= t);
                let slope = (v[k] - v[k - 1]) / (ts[k] - ts[k - 1]);
                ReferenceSample {
                    value: v[k - 1] + slope * (t - ts[k - 1]),
                    rate: slope,
                    // Piecewise linear: the second derivative is zero between samples.
                    accel: 0.0,
                }
            }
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

/// References per channel as written in the file; a missing channel holds its initial value.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// Altitude, world z, m.
    pub z: Option<ReferenceSignal>,
    /// Roll, rad.
    pub phi: Option<ReferenceSignal>,
    /// Pitch, rad.
    pub theta: Option<ReferenceSignal>,
    /// Yaw, rad.
    pub psi: Option<ReferenceSignal>,
    /// Horizontal position x, world frame, m: the FMU's `ref.x` (used by its position loop,
    /// `outer_loop = 1`, and its loss modes). Missing: the initial x.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<ReferenceSignal>,
    /// Horizontal position y, world frame, m (`ref.y`). Missing: the initial y.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<ReferenceSignal>,
}

/// Which of the paper's tables a run is compared with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PaperTable {
    /// Table 2: without rotor failure.
    Table2,
    /// Table 3: with the 60 % rotor-4 failure.
    Table3,
}

fn default_step() -> f64 {
    0.001
}

/// The file's contents, as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Short name (defaults to the file stem); names the results folder.
    #[serde(default)]
    pub name: Option<String>,
    /// One or two sentences: what the run shows and which reading of the fault it uses.
    #[serde(default)]
    pub description: Option<String>,
    /// Simulated time, s, in (0, 1e5].
    pub duration: f64,
    /// Communication step, s, in (0, duration]; duration must be a whole number of steps.
    #[serde(default = "default_step")]
    pub step: f64,
    /// Initial state of the vehicle.
    #[serde(default)]
    pub initial_state: InitialState,
    /// References.
    #[serde(default)]
    pub reference: ReferenceSpec,
    /// FMU parameters (or input start values) by name, set before initialisation.
    #[serde(default)]
    pub parameters: BTreeMap<String, StartValue>,
    /// Plant options (true vehicle, motors, faults, noise, disturbance, ground, substeps).
    #[serde(default)]
    pub plant: PlantConfig,
    /// The paper table this run is compared with, if any.
    #[serde(default)]
    pub paper_table: Option<PaperTable>,
    /// Seed of the sensor-noise stream (used only when `plant.sensor_noise` is non-zero).
    #[serde(default)]
    pub seed: u64,
    /// With `allocation = 2`: how long after the plant the `k_ext` handed to the FMU follows
    /// the true rotor effectiveness, s, in [0, 10] — a fault detector's delay.
    #[serde(default)]
    pub k_ext_delay: f64,
}

/// A validated scenario, references loaded.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name (file stem if not given).
    pub name: String,
    /// As written.
    pub file: ScenarioFile,
    /// References z, φ, θ, ψ.
    pub references: [Reference; 4],
    /// Horizontal position references x, y (world frame, m).
    pub horizontal: [Reference; 2],
    /// Number of communication steps.
    pub steps: usize,
}

/// Largest number of communication steps accepted: more than a day at 1 kHz is a typo.
pub const MAX_STEPS: usize = 100_000_000;

/// The number of communication steps of `step` s in `duration` s: duration in (0, 1e5] s,
/// step in (0, duration], a whole number of steps (relative 1e-6) and at most [`MAX_STEPS`].
/// On refusal, the field at fault (`duration` or `step`) and why.
pub fn step_count(duration: f64, step: f64) -> Result<usize, (&'static str, String)> {
    if !(duration.is_finite() && duration > 0.0 && duration <= 1e5) {
        return Err((
            "duration",
            format!("{duration} s is out of range: allowed (0, 1e5] s"),
        ));
    }
    if !(step.is_finite() && step > 0.0 && step <= duration) {
        return Err((
            "step",
            format!("{step} s is out of range: allowed (0, duration = {duration}] s"),
        ));
    }
    let ratio = duration / step;
    let steps = ratio.round();
    if (ratio - steps).abs() > 1e-6 * ratio.max(1.0) || steps as usize > MAX_STEPS {
        return Err((
            "step",
            format!(
                "duration {duration} s is not a whole number of steps of {step} s (at most {MAX_STEPS})"
            ),
        ));
    }
    Ok(steps as usize)
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before
        .rfind('\n')
        .map_or(before.len(), |i| before.len() - i - 1)
        + 1;
    (line, col)
}

/// One step of a field path: a table key or an array index.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

/// Splits `plant.faults[0].level` into keys and indices.
fn split_path(path: &str) -> Vec<Seg> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let mut rest = part;
        if let Some(i) = rest.find('[') {
            if i > 0 {
                out.push(Seg::Key(rest[..i].to_string()));
            }
            rest = &rest[i..];
            while let Some(stripped) = rest.strip_prefix('[') {
                let end = stripped.find(']').unwrap_or(stripped.len());
                if let Ok(n) = stripped[..end].parse() {
                    out.push(Seg::Index(n));
                }
                rest = stripped.get(end + 1..).unwrap_or("");
            }
        } else if !rest.is_empty() {
            out.push(Seg::Key(rest.to_string()));
        }
    }
    out
}

/// Byte span of the value at `path` in the TOML text (the deepest part of the path found).
fn span_of(text: &str, path: &str) -> Option<Range<usize>> {
    use toml::de::{DeTable, DeValue};
    let root = DeTable::parse(text).ok()?;
    let segs = split_path(path);
    let mut best: Option<Range<usize>> = None;
    let table = root.get_ref();
    let mut value: Option<&toml::Spanned<DeValue>> = None;
    for seg in segs {
        let next = match (&seg, value.map(|v| v.get_ref())) {
            (Seg::Key(k), None) => table.get(k.as_str()),
            (Seg::Key(k), Some(DeValue::Table(t))) => t.get(k.as_str()),
            (Seg::Index(i), Some(DeValue::Array(a))) => a.get(*i),
            _ => None,
        };
        match next {
            Some(v) => {
                best = Some(v.span());
                value = Some(v);
            }
            None => break,
        }
    }
    best
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            location: path.display().to_string(),
            field: None,
            message: format!("cannot read scenario file: {e}"),
        })?;
        Scenario::parse(&text, path)
    }

    /// Parses and validates scenario text; `path` is used for messages, the default name and
    /// to resolve table files.
    pub fn parse(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        let file_name = path.display().to_string();
        let at = |span: Option<Range<usize>>| match span {
            Some(s) => {
                let (l, c) = line_col(text, s.start);
                format!("{file_name}:{l}:{c}")
            }
            None => file_name.clone(),
        };
        let de = toml::Deserializer::parse(text).map_err(|e| ScenarioError {
            location: at(e.span()),
            field: None,
            message: format!("not valid TOML: {}", e.message()),
        })?;
        let file: ScenarioFile = serde_path_to_error::deserialize(de).map_err(|e| {
            let field = e.path().to_string();
            let inner = e.into_inner();
            let span = inner.span().or_else(|| span_of(text, &field));
            ScenarioError {
                location: at(span),
                message: format!("field `{field}`: {}", inner.message().trim()),
                field: Some(field),
            }
        })?;
        let fail = |field: &str, message: String| ScenarioError {
            location: at(span_of(text, field)),
            field: Some(field.to_string()),
            message: format!("field `{field}`: {message}"),
        };

        let steps = step_count(file.duration, file.step).map_err(|(f, m)| fail(f, m))?;
        let plant_error = |e: PlantError| {
            let (field, msg) = match &e {
                PlantError::Invalid { field, .. } | PlantError::Missing { field, .. } => {
                    (field.clone(), e.to_string())
                }
                PlantError::UnknownPlant(_) => (String::new(), e.to_string()),
            };
            let prefixed = if field.starts_with("initial_state") {
                field
            } else if field.is_empty() {
                "plant".to_string()
            } else {
                format!("plant.{field}")
            };
            fail(&prefixed, msg)
        };
        file.initial_state.validate().map_err(plant_error)?;
        file.plant.validate().map_err(plant_error)?;
        for (i, f) in file.plant.faults.iter().enumerate() {
            if f.time > file.duration {
                return Err(fail(
                    &format!("plant.faults[{i}].time"),
                    format!(
                        "{} s is after the end of the run: allowed [0, duration = {}] s",
                        f.time, file.duration
                    ),
                ));
            }
        }
        for (name, value) in &file.parameters {
            if let StartValue::Real(x) = value {
                if !x.is_finite() {
                    return Err(fail(
                        &format!("parameters.{name}"),
                        format!("{x} is not finite"),
                    ));
                }
            }
        }

        let base = path.parent().unwrap_or(Path::new("."));
        let initial = [
            file.initial_state.position[2],
            file.initial_state.euler[0],
            file.initial_state.euler[1],
            file.initial_state.euler[2],
        ];
        let specs = [
            &file.reference.z,
            &file.reference.phi,
            &file.reference.theta,
            &file.reference.psi,
        ];
        let mut references: Vec<Reference> = Vec::with_capacity(4);
        for (i, spec) in specs.iter().enumerate() {
            let field = format!("reference.{}", CHANNELS[i]);
            let r = match spec {
                None => Reference::Constant(initial[i]),
                Some(s) => resolve_reference(s, base)
                    .map_err(|(sub, msg)| fail(&format!("{field}{sub}"), msg))?,
            };
            references.push(r);
        }
        let references: [Reference; 4] = references.try_into().expect("four channels");
        let mut horizontal = Vec::with_capacity(2);
        for (i, (axis, spec)) in [("x", &file.reference.x), ("y", &file.reference.y)]
            .into_iter()
            .enumerate()
        {
            let r = match spec {
                None => Reference::Constant(file.initial_state.position[i]),
                Some(s) => resolve_reference(s, base)
                    .map_err(|(sub, msg)| fail(&format!("reference.{axis}{sub}"), msg))?,
            };
            horizontal.push(r);
        }
        let horizontal: [Reference; 2] = horizontal.try_into().expect("two axes");
        if !(file.k_ext_delay.is_finite() && (0.0..=10.0).contains(&file.k_ext_delay)) {
            return Err(fail(
                "k_ext_delay",
                format!("{} s is out of range: allowed [0, 10] s", file.k_ext_delay),
            ));
        }
        let name = file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".into())
        });
        if name.is_empty() || name.contains(['/', '\\']) || name == "." || name == ".." {
            return Err(fail(
                "name",
                format!("`{name}` cannot name a results folder: use letters, digits, - and _"),
            ));
        }
        Ok(Scenario {
            name,
            file,
            references,
            horizontal,
            steps,
        })
    }

    /// The horizontal references x, y at time `t`.
    pub fn horizontal_at(&self, t: f64) -> [ReferenceSample; 2] {
        [0, 1].map(|i| self.horizontal[i].at(t))
    }

    /// Whether the scenario asks for horizontal motion or flies the FMU's position loop (then
    /// the x–y path is worth a plot).
    pub fn has_horizontal_reference(&self) -> bool {
        self.file.reference.x.is_some()
            || self.file.reference.y.is_some()
            || matches!(
                self.file.parameters.get("outer_loop"),
                Some(StartValue::Integer(1))
            )
    }

    /// The references z, φ, θ, ψ at time `t`.
    pub fn references_at(&self, t: f64) -> [ReferenceSample; 4] {
        // Sines of the same frequency and phase (the paper's four references) share one
        // sin_cos: the same operands give the same sin and cos, so every sample is identical
        // to `Reference::at`'s.
        let mut known: [(u64, u64, f64, f64); 4] = [(0, 0, 0.0, 0.0); 4];
        let mut n_known = 0;
        let mut out = [ReferenceSample::default(); 4];
        for (o, r) in out.iter_mut().zip(&self.references) {
            *o = match *r {
                Reference::Sine {
                    amplitude,
                    omega,
                    phase,
                    offset,
                } => {
                    let key = (omega.to_bits(), phase.to_bits());
                    let (s, c) = match known[..n_known].iter().find(|k| (k.0, k.1) == key) {
                        Some(&(_, _, s, c)) => (s, c),
                        None => {
                            let (s, c) = (omega * t + phase).sin_cos();
                            known[n_known] = (key.0, key.1, s, c);
                            n_known += 1;
                            (s, c)
                        }
                    };
                    sine_sample(amplitude, omega, offset, s, c)
                }
                _ => r.at(t),
            };
        }
        out
    }

    /// The six references prepared for evaluation at many times (see [`ReferencePlan`]).
    pub fn reference_plan(&self) -> ReferencePlan<'_> {
        ReferencePlan::new(self)
    }

    /// The references sampled at every communication point, as the plant library's envelope
    /// takes them.
    pub fn reference_trajectory(
        &self,
    ) -> impl Iterator<Item = (f64, quadrotor_plant::envelope::TrajectorySample)> + '_ {
        (0..=self.steps).map(|i| {
            let t = i as f64 * self.file.step;
            let r = self.references_at(t);
            (t, r.map(|c| [c.value, c.rate, c.accel]))
        })
    }

    /// The `allocation` parameter this scenario sets, if it does.
    pub fn allocation_override(&self) -> Option<i64> {
        match self.file.parameters.get("allocation") {
            Some(StartValue::Integer(i)) => Some(*i),
            _ => None,
        }
    }

    /// Which reading of the fault the run uses, in words (for metrics.md).
    pub fn fault_reading(&self) -> String {
        if self.file.plant.faults.is_empty() {
            return "no fault".into();
        }
        let parts: Vec<String> = self
            .file
            .plant
            .faults
            .iter()
            .map(|f| {
                let what = match (f.kind, f.level) {
                    (FaultKind::Speed, Some(k)) => format!(
                        "`speed` fault (motor degradation): the rotor spins at √k = {:.3} of its \
                         command, thrust effectiveness k = {k}, speed loss LE = {:.3} in the sense \
                         of eq. (30); visible in the measured rotor speed",
                        k.sqrt(),
                        1.0 - k.sqrt()
                    ),
                    (FaultKind::Thrust, Some(k)) => format!(
                        "`thrust` fault (propeller damage): thrust and drag × k = {k}, speed as \
                         commanded, so invisible in the measured rotor speed"
                    ),
                    (FaultKind::Stuck, _) => "`stuck` fault: speed frozen".to_string(),
                    (FaultKind::Loss, _) => "total loss (k = 0)".to_string(),
                    (_, None) => format!("{:?} fault", f.kind),
                };
                format!("rotor {} from t = {} s: {what}", f.rotor, f.time)
            })
            .collect();
        parts.join("; ")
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

fn resolve_reference(s: &ReferenceSignal, base: &Path) -> Result<Reference, (String, String)> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_sine_arguments_give_the_per_channel_samples_bit_for_bit() {
        // Two sines share an argument, one differs in phase, one is a step: the shared
        // sin_cos must not change a single bit against each reference's own evaluation.
        let text = "duration = 2.0\n[initial_state]\nposition = [0.0, 0.0, 2.0]\n\
            [reference.z]\nkind = \"sine\"\namplitude = 1.0\nangular_frequency = 0.5\noffset = 2.0\n\
            [reference.phi]\nkind = \"sine\"\namplitude = 0.5\nangular_frequency = 0.5\n\
            [reference.theta]\nkind = \"sine\"\namplitude = 0.5\nangular_frequency = 0.5\nphase = 0.3\n\
            [reference.psi]\nkind = \"step\"\nfrom = 0.0\nto = 0.2\ntime = 1.0\n\
            [reference.x]\nkind = \"sine\"\namplitude = 2.0\nangular_frequency = 0.5\n\
            [reference.y]\nkind = \"constant\"\nvalue = -1.5\n";
        let sc = Scenario::parse(text, Path::new("mixed.toml")).unwrap();
        let plan = sc.reference_plan();
        let bits = |r: &ReferenceSample| [r.value, r.rate, r.accel].map(f64::to_bits);
        for k in 0..=2000 {
            let t = k as f64 * 1e-3;
            let shared = sc.references_at(t);
            let (planned, planned_xy) = plan.at(t);
            for (i, (got, r)) in shared.iter().zip(&sc.references).enumerate() {
                assert_eq!(*got, r.at(t), "t = {t}, channel {i}");
                assert_eq!(
                    bits(&planned[i]),
                    bits(&r.at(t)),
                    "plan, t = {t}, channel {i}"
                );
            }
            for (i, r) in sc.horizontal.iter().enumerate() {
                assert_eq!(
                    bits(&planned_xy[i]),
                    bits(&r.at(t)),
                    "plan, t = {t}, x/y {i}"
                );
            }
        }
    }

    #[test]
    fn sine_derivatives_match_finite_differences() {
        let r = Reference::Sine {
            amplitude: 0.5,
            omega: 0.5,
            phase: 0.3,
            offset: 1.0,
        };
        let h = 1e-4;
        for &t in &[0.0, 1.3, 7.7] {
            let s = r.at(t);
            let d = (r.at(t + h).value - r.at(t - h).value) / (2.0 * h);
            let dd = (r.at(t + h).rate - r.at(t - h).rate) / (2.0 * h);
            // Central differences have O(h²·ω³·A) ≈ 1e-9 error here; 1e-7 leaves room for
            // rounding of the differences (≈ 1e-16/1e-4).
            assert!((s.rate - d).abs() < 1e-7, "{t}");
            assert!((s.accel - dd).abs() < 1e-7, "{t}");
        }
    }

    #[test]
    fn table_interpolates_linearly_and_holds_outside() {
        let r = Reference::Table {
            t: vec![0.0, 1.0, 3.0],
            v: vec![0.0, 2.0, 1.0],
        };
        // Exact: values are binary fractions.
        assert_eq!(r.at(0.5).value, 1.0);
        assert_eq!(r.at(0.5).rate, 2.0);
        assert_eq!(r.at(2.0).value, 1.5);
        assert_eq!(r.at(2.0).rate, -0.5);
        assert_eq!(r.at(5.0).value, 1.0);
        assert_eq!(r.at(5.0).rate, 0.0);
        assert_eq!(r.at(-1.0).value, 0.0);
    }

    #[test]
    fn path_splitting() {
        assert_eq!(
            split_path("plant.faults[0].level"),
            vec![
                Seg::Key("plant".into()),
                Seg::Key("faults".into()),
                Seg::Index(0),
                Seg::Key("level".into())
            ]
        );
    }
}
