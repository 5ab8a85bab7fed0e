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
//! # Optional: the controller's model and the plant's true vehicle from one vehicle file
//! # (see [`vehicle`]); `[true_vehicle]` multiplies its figures for the plant.
//! # vehicle = "vehicles/f450.toml"   (a top-level key, before the first table)
//! # [true_vehicle]
//! # mass = 1.1
//! # inertia = 1.1
//! [plant]                  # quadrotor_plant::PlantConfig: true vehicle, motor, noise, …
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
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::contract::StartValue;

mod reference;
pub mod vehicle;
use quadrotor_model::Mismatch;
use quadrotor_plant::{FaultKind, InitialState, PlantConfig, PlantError};
pub use reference::*;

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
    /// Vehicle file (`vehicles/x.toml`) the controller's model parameters and the plant's true
    /// vehicle come from; resolved into `parameters` and `plant` on loading ([`vehicle`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<String>,
    /// The true vehicle's figures as factors on the vehicle file's (only with `vehicle`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub true_vehicle: Option<Mismatch>,
}

/// A validated scenario, references loaded.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name (file stem if not given).
    pub name: String,
    /// As written, with a `vehicle` file resolved into `parameters` and `plant`.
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

/// Writes the scenario's `vehicle` file (if any) with its `[true_vehicle]` factors into
/// `parameters` and `plant` (see [`vehicle`]). Errors: (field, message).
fn apply_vehicle(file: &mut ScenarioFile, text: &str, base: &Path) -> Result<(), (String, String)> {
    let Some(name) = file.vehicle.clone() else {
        if file.true_vehicle.is_some() {
            return Err((
                "true_vehicle".into(),
                "factors need a vehicle file to multiply: add `vehicle = \"vehicles/….toml\"`"
                    .into(),
            ));
        }
        return Ok(());
    };
    let plant_table = text
        .parse::<toml::Table>()
        .ok()
        .and_then(|t| t.get("plant").and_then(|p| p.as_table()).cloned());
    let written = |key: &str| plant_table.as_ref().is_some_and(|t| t.contains_key(key));
    if written("params") {
        return Err((
            "plant.params".into(),
            "the true vehicle comes from `vehicle` and the factors of `[true_vehicle]`: remove \
             `[plant.params]` and give e.g. `[true_vehicle] mass = 1.1`"
                .into(),
        ));
    }
    let path = vehicle::locate(&name, base).map_err(|tried| {
        let tried: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
        (
            "vehicle".to_string(),
            format!("no vehicle file `{name}` (tried {})", tried.join(", ")),
        )
    })?;
    let v = quadrotor_model::VehicleFile::load(&path)
        .map_err(|e| ("vehicle".to_string(), format!("{}: {e}", path.display())))?;
    let mismatch = file.true_vehicle.unwrap_or_default();
    let resolved = vehicle::resolve(&v, &mismatch, written("motor"), &mut file.parameters)?;
    file.plant.params = resolved.plant_params;
    if let Some(m) = resolved.plant_motor {
        file.plant.motor = m;
    }
    Ok(())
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
        let mut file: ScenarioFile = serde_path_to_error::deserialize(de).map_err(|e| {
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
        let base = path.parent().unwrap_or(Path::new("."));
        apply_vehicle(&mut file, text, base).map_err(|(f, m)| fail(&f, m))?;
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
