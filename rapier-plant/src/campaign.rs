//! Fault campaigns: the cartesian product of rotor × loss level × fault kind × fault time ×
//! allocation mode (optionally × model mismatch × sensor noise × gains) on a base scenario,
//! run in parallel (`rapier-plant sweep`), sharded for job arrays (`--shard K/N`) and joined
//! again (`rapier-plant merge`).
//!
//! Determinism: run `i` depends only on the campaign and `i` (its noise seed is derived from
//! the campaign seed and `i`), every run has its own plant and FMU instance, and rows are
//! written in run-index order, so the output is the same byte for byte whatever the thread
//! count or sharding. Memory stays flat: runs are taken in index order ([`rayon`]'s
//! `par_bridge`), each run is measured while it streams ([`cosim::run_streaming`]) and only
//! its row is kept, until it can be written in order.
//!
//! One FMU is unpacked and loaded once per process ([`Fmu`]); threads share it and each run
//! instantiates its own slave.
//!
//! Output folder: `runs.csv` (one row per run), `campaign.json` (what the rows are, so shards
//! can be checked and merged), and for a complete campaign `envelope.md` and the heat maps
//! `heatmap-<kind>-alloc<mode>[-<variant>].png`.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::mpsc;

use rayon::iter::{ParallelBridge, ParallelIterator};
use serde::{Deserialize, Serialize};

use crate::config::{FaultEvent, FaultKind, PlantKind, SensorNoise};
use crate::cosim::{self, Outcome, Sample};
use crate::envelope::{self, Limits};
use crate::fmu::contract::StartValue;
use crate::fmu::Fmu;
use crate::metrics::response;
use crate::output::write_atomic;
use crate::scenario::{Scenario, CHANNELS};
use fmi_schema::fmi2::Causality;

/// A campaign that cannot be run or merged; the message names the field or file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct CampaignError(pub String);

fn err<T>(msg: impl Into<String>) -> Result<T, CampaignError> {
    Err(CampaignError(msg.into()))
}

/// Loss levels, % of thrust effectiveness lost: a list, or `{ from, to, step }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Levels {
    /// Explicit values.
    List(Vec<f64>),
    /// `from`, `from + step`, … up to `to` (inclusive, to rounding).
    Range {
        /// First level, %.
        from: f64,
        /// Last level, %.
        to: f64,
        /// Increment, % (> 0).
        step: f64,
    },
}

impl Levels {
    fn values(&self) -> Result<Vec<f64>, CampaignError> {
        match self {
            Levels::List(v) => Ok(v.clone()),
            Levels::Range { from, to, step } => {
                if !(step.is_finite() && *step > 0.0 && from.is_finite() && to >= from) {
                    return err(format!(
                        "field `sweep.loss_percent`: from = {from}, to = {to}, step = {step}: \
                         allowed step in (0, inf) and from <= to"
                    ));
                }
                let n = ((to - from) / step + 1e-9).floor() as usize;
                // From the index, not a running sum, so 5 % steps land on 5, 10, … exactly.
                Ok((0..=n).map(|i| from + i as f64 * step).collect())
            }
        }
    }
}

/// The dimensions of the sweep. Each is a list; the campaign is their cartesian product.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Faulty rotor, 1..=4 (numbered as in eq. (6)).
    pub rotors: Vec<usize>,
    /// Loss of thrust effectiveness, % in [0, 100]: the fault's level is k = 1 − loss/100.
    pub loss_percent: Levels,
    /// `thrust` (propeller damage, invisible in the measured speed) and/or `speed` (motor
    /// degradation, the rotor spins at √k of its command).
    pub kinds: Vec<FaultKind>,
    /// Fault start times, s [default: 0].
    #[serde(default = "zero")]
    pub fault_times: Vec<f64>,
    /// The FMU's `allocation` parameter: 0 nominal, 1 estimated, 2 k_ext = true effectiveness.
    pub allocation: Vec<i64>,
    /// Model mismatch: the TRUE mass over the controller's model mass [default: 1].
    #[serde(default = "one")]
    pub mass_scale: Vec<f64>,
    /// Model mismatch: the TRUE inertias over the model's, all three axes [default: 1].
    #[serde(default = "one")]
    pub inertia_scale: Vec<f64>,
    /// Sensor-noise settings [default: the base scenario's].
    #[serde(default)]
    pub sensor_noise: Vec<SensorNoise>,
    /// Sets of FMU parameter overrides (e.g. `{ "gains.phi.k" = 300.0 }`) [default: none].
    #[serde(default)]
    pub gains: Vec<BTreeMap<String, f64>>,
}

fn zero() -> Vec<f64> {
    vec![0.0]
}

fn one() -> Vec<f64> {
    vec![1.0]
}

/// What "tracking kept" allows: the largest |error| per channel after the transient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Tolerance {
    /// Altitude, m.
    pub z: f64,
    /// Roll, rad.
    pub phi: f64,
    /// Pitch, rad.
    pub theta: f64,
    /// Yaw, rad.
    pub psi: f64,
}

impl Default for Tolerance {
    /// 10 % of the paper's reference amplitudes (1 m, 0.5 rad).
    fn default() -> Self {
        Tolerance {
            z: 0.1,
            phi: 0.05,
            theta: 0.05,
            psi: 0.05,
        }
    }
}

impl Tolerance {
    fn as_array(&self) -> [f64; 4] {
        [self.z, self.phi, self.theta, self.psi]
    }
}

fn default_transient() -> f64 {
    2.0
}

/// A campaign file (TOML), as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignFile {
    /// Short name [default: the file stem].
    #[serde(default)]
    pub name: Option<String>,
    /// What the campaign studies.
    #[serde(default)]
    pub description: Option<String>,
    /// Base scenario, relative to the campaign file: references, initial state, plant options.
    /// Its faults are replaced by the campaign's.
    pub base: PathBuf,
    /// Plant: `rapier` or `ode` [default: ode]; `--plant` overrides.
    #[serde(default)]
    pub plant: Option<String>,
    /// Simulated time per run, s [default: the base scenario's].
    #[serde(default)]
    pub duration: Option<f64>,
    /// Time after the fault excluded from the peak and RMS errors, s [default: 2].
    #[serde(default = "default_transient")]
    pub transient: f64,
    /// Campaign seed; run i's sensor-noise seed is derived from it and i.
    #[serde(default)]
    pub seed: u64,
    /// The sweep.
    pub sweep: SweepSpec,
    /// "Tracking kept" tolerances.
    #[serde(default)]
    pub tracking: Tolerance,
}

/// The parameters of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunParams {
    /// Run index, 0-based, in the campaign's cartesian order.
    pub index: usize,
    /// Faulty rotor 1..=4.
    pub rotor: usize,
    /// Loss of effectiveness, %.
    pub loss_percent: f64,
    /// Fault kind.
    pub kind: FaultKind,
    /// Fault time, s.
    pub fault_time: f64,
    /// `allocation` parameter.
    pub allocation: i64,
    /// True mass / model mass.
    pub mass_scale: f64,
    /// True inertia / model inertia.
    pub inertia_scale: f64,
    /// Index into `sweep.sensor_noise` (0 when not swept).
    pub noise: usize,
    /// Index into `sweep.gains` (0 when not swept).
    pub gains: usize,
    /// Sensor-noise seed of this run.
    pub seed: u64,
}

/// A loaded, validated campaign.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// Name.
    pub name: String,
    /// As written.
    pub file: CampaignFile,
    /// The base scenario (duration already set to the campaign's).
    pub base: Scenario,
    /// Plant used.
    pub plant: PlantKind,
    levels: Vec<f64>,
    noise: Vec<SensorNoise>,
    gains: Vec<BTreeMap<String, f64>>,
    /// Hash of the definition (campaign and base scenario), to check shards belong together.
    pub hash: String,
}

/// FNV-1a, 64 bit: a stable fingerprint (not a security measure).
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// SplitMix64: well-spread seeds from (campaign seed, run index).
fn run_seed(seed: u64, index: usize) -> u64 {
    let mut z = seed ^ (index as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Campaign {
    /// Reads and validates a campaign file (and its base scenario).
    pub fn load(path: &Path, plant_override: Option<PlantKind>) -> Result<Campaign, CampaignError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| CampaignError(format!("{}: cannot read: {e}", path.display())))?;
        Campaign::parse(&text, path, plant_override)
    }

    /// Parses and validates campaign text; `path` resolves `base` and names errors.
    pub fn parse(
        text: &str,
        path: &Path,
        plant_override: Option<PlantKind>,
    ) -> Result<Campaign, CampaignError> {
        let where_ = path.display().to_string();
        let de = toml::Deserializer::parse(text)
            .map_err(|e| CampaignError(format!("{where_}: not valid TOML: {}", e.message())))?;
        let file: CampaignFile = serde_path_to_error::deserialize(de).map_err(|e| {
            CampaignError(format!(
                "{where_}: field `{}`: {}",
                e.path(),
                e.inner().message().trim()
            ))
        })?;
        let bad =
            |field: &str, msg: String| CampaignError(format!("{where_}: field `{field}`: {msg}"));
        let base_path = path.parent().unwrap_or(Path::new(".")).join(&file.base);
        let mut base = Scenario::load(&base_path).map_err(|e| bad("base", e.to_string()))?;
        if let Some(d) = file.duration {
            if !(d.is_finite() && d > 0.0 && d <= 1e5) {
                return Err(bad("duration", format!("{d} s: allowed (0, 1e5] s")));
            }
            let steps = d / base.file.step;
            if (steps - steps.round()).abs() > 1e-6 * steps.max(1.0) {
                return Err(bad(
                    "duration",
                    format!(
                        "{d} s is not a whole number of the base's {} s steps",
                        base.file.step
                    ),
                ));
            }
            base.file.duration = d;
            base.steps = steps.round() as usize;
        }
        let duration = base.file.duration;
        let plant = match (plant_override, &file.plant) {
            (Some(k), _) => k,
            (None, Some(name)) => name
                .parse::<PlantKind>()
                .map_err(|e| bad("plant", e.to_string()))?,
            (None, None) => PlantKind::Ode,
        };
        if !(file.transient.is_finite() && file.transient >= 0.0 && file.transient < duration) {
            return Err(bad(
                "transient",
                format!("{} s: allowed [0, duration = {duration}) s", file.transient),
            ));
        }
        let s = &file.sweep;
        let nonempty = |name: &str, len: usize| {
            if len == 0 {
                Err(bad(
                    &format!("sweep.{name}"),
                    "is empty: give at least one value".into(),
                ))
            } else {
                Ok(())
            }
        };
        nonempty("rotors", s.rotors.len())?;
        nonempty("kinds", s.kinds.len())?;
        nonempty("fault_times", s.fault_times.len())?;
        nonempty("allocation", s.allocation.len())?;
        nonempty("mass_scale", s.mass_scale.len())?;
        nonempty("inertia_scale", s.inertia_scale.len())?;
        for (i, &r) in s.rotors.iter().enumerate() {
            if !(1..=4).contains(&r) {
                return Err(bad(
                    &format!("sweep.rotors[{i}]"),
                    format!("{r}: allowed 1..=4"),
                ));
            }
        }
        let levels = s.loss_percent.values()?;
        nonempty("loss_percent", levels.len())?;
        for (i, &l) in levels.iter().enumerate() {
            if !(l.is_finite() && (0.0..=100.0 + 1e-9).contains(&l)) {
                return Err(bad(
                    &format!("sweep.loss_percent[{i}]"),
                    format!("{l} %: allowed [0, 100] %"),
                ));
            }
        }
        for (i, k) in s.kinds.iter().enumerate() {
            if !k.uses_level() {
                return Err(bad(
                    &format!("sweep.kinds[{i}]"),
                    format!("{k:?} takes no level: allowed thrust, speed"),
                ));
            }
        }
        for (i, &t) in s.fault_times.iter().enumerate() {
            if !(t.is_finite() && t >= 0.0 && t <= duration) {
                return Err(bad(
                    &format!("sweep.fault_times[{i}]"),
                    format!("{t} s: allowed [0, duration = {duration}] s"),
                ));
            }
        }
        for (i, &a) in s.allocation.iter().enumerate() {
            if !(0..=2).contains(&a) {
                return Err(bad(
                    &format!("sweep.allocation[{i}]"),
                    format!("{a}: allowed 0, 1, 2"),
                ));
            }
        }
        for (name, list) in [
            ("mass_scale", &s.mass_scale),
            ("inertia_scale", &s.inertia_scale),
        ] {
            for (i, &v) in list.iter().enumerate() {
                if !(v.is_finite() && v > 0.0 && v <= 100.0) {
                    return Err(bad(
                        &format!("sweep.{name}[{i}]"),
                        format!("{v}: allowed (0, 100]"),
                    ));
                }
            }
        }
        let noise = if s.sensor_noise.is_empty() {
            vec![base.file.plant.sensor_noise]
        } else {
            s.sensor_noise.clone()
        };
        for (i, n) in noise.iter().enumerate() {
            let mut p = base.file.plant.clone();
            p.sensor_noise = *n;
            p.validate()
                .map_err(|e| bad(&format!("sweep.sensor_noise[{i}]"), e.to_string()))?;
        }
        let gains = if s.gains.is_empty() {
            vec![BTreeMap::new()]
        } else {
            s.gains.clone()
        };
        for (i, g) in gains.iter().enumerate() {
            for (name, v) in g {
                if !v.is_finite() {
                    return Err(bad(
                        &format!("sweep.gains[{i}].{name}"),
                        format!("{v} is not finite"),
                    ));
                }
            }
        }
        let t = Tolerance::as_array(&file.tracking);
        for (i, v) in t.iter().enumerate() {
            if !(v.is_finite() && *v > 0.0) {
                return Err(bad(
                    &format!("tracking.{}", CHANNELS[i]),
                    format!("{v}: allowed (0, inf)"),
                ));
            }
        }
        let name = file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map_or("campaign".into(), |s| s.to_string_lossy().into_owned())
        });
        // The definition as resolved: the campaign, the base scenario as loaded and the plant.
        let definition = serde_json::json!({
            "campaign": &file,
            "base": &base.file,
            "plant": plant.name(),
            "levels": &levels,
        });
        let hash = format!("{:016x}", fnv1a(definition.to_string().as_bytes()));
        Ok(Campaign {
            name,
            file,
            base,
            plant,
            levels,
            noise,
            gains,
            hash,
        })
    }

    /// Number of runs (the product of the dimension sizes).
    pub fn len(&self) -> usize {
        let s = &self.file.sweep;
        self.gains.len()
            * self.noise.len()
            * s.mass_scale.len()
            * s.inertia_scale.len()
            * s.fault_times.len()
            * s.kinds.len()
            * s.allocation.len()
            * s.rotors.len()
            * self.levels.len()
    }

    /// Whether the campaign has no run (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The parameters of run `index` (loss level varies fastest, then rotor, allocation, kind,
    /// fault time, inertia, mass, noise, gains).
    pub fn params(&self, index: usize) -> RunParams {
        let s = &self.file.sweep;
        let mut rest = index;
        let mut take = |n: usize| {
            let i = rest % n;
            rest /= n;
            i
        };
        let loss = take(self.levels.len());
        let rotor = take(s.rotors.len());
        let allocation = take(s.allocation.len());
        let kind = take(s.kinds.len());
        let fault_time = take(s.fault_times.len());
        let inertia = take(s.inertia_scale.len());
        let mass = take(s.mass_scale.len());
        let noise = take(self.noise.len());
        let gains = take(self.gains.len());
        RunParams {
            index,
            rotor: s.rotors[rotor],
            loss_percent: self.levels[loss],
            kind: s.kinds[kind],
            fault_time: s.fault_times[fault_time],
            allocation: s.allocation[allocation],
            mass_scale: s.mass_scale[mass],
            inertia_scale: s.inertia_scale[inertia],
            noise,
            gains,
            seed: run_seed(self.file.seed, index),
        }
    }

    /// The scenario of one run: the base with the run's fault, allocation, mismatch, noise,
    /// seed and parameter overrides.
    pub fn scenario(&self, p: &RunParams) -> Scenario {
        let mut sc = self.base.clone();
        sc.name = format!("{}-{}", self.name, p.index);
        let f = &mut sc.file;
        f.plant.faults = vec![FaultEvent {
            time: p.fault_time,
            rotor: p.rotor,
            kind: p.kind,
            level: Some((1.0 - p.loss_percent / 100.0).clamp(0.0, 1.0)),
        }];
        f.parameters
            .insert("allocation".into(), StartValue::Integer(p.allocation));
        for (name, v) in &self.gains[p.gains] {
            f.parameters.insert(name.clone(), StartValue::Real(*v));
        }
        let v = &mut f.plant.params;
        v.mass *= p.mass_scale;
        v.inertia_x *= p.inertia_scale;
        v.inertia_y *= p.inertia_scale;
        v.inertia_z *= p.inertia_scale;
        f.plant.sensor_noise = self.noise[p.noise];
        f.seed = p.seed;
        sc
    }

    /// Checks the parameter overrides against the FMU's variables, before any run.
    pub fn check_against(&self, fmu: &Fmu) -> Result<(), CampaignError> {
        for (i, g) in self.gains.iter().enumerate() {
            for name in g.keys() {
                match fmu.info().variable(name) {
                    Some(v) if v.causality == Causality::Parameter => {}
                    _ => {
                        return err(format!(
                            "field `sweep.gains[{i}].{name}`: not a parameter of the FMU"
                        ))
                    }
                }
            }
        }
        Ok(())
    }

    fn manifest(&self, shard: Option<Shard>) -> Manifest {
        let b = &self.base;
        Manifest {
            name: self.name.clone(),
            description: self.file.description.clone(),
            definition_hash: self.hash.clone(),
            total_runs: self.len(),
            shard: shard.filter(|s| s.count > 1).map(|s| s.to_string()),
            plant: self.plant.name().to_string(),
            duration: b.file.duration,
            step: b.file.step,
            transient: self.file.transient,
            tolerance: self.file.tracking,
            references: b.references.iter().map(|r| r.describe()).collect(),
            noise_variants: self.noise.len(),
            gains_variants: self.gains.clone(),
            limits: envelope::limits(&b.file.plant.params, b),
        }
    }
}

/// `--shard K/N`: run indices i with i mod N = K − 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard number K.
    pub index: usize,
    /// Number of shards N.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("--shard `{s}`: allowed K/N with 1 <= K <= N, e.g. 3/8");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// `campaign.json`: what a folder of rows holds, for merging and for the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Campaign name.
    pub name: String,
    /// Campaign description.
    pub description: Option<String>,
    /// Fingerprint of the definition; shards of one campaign share it.
    pub definition_hash: String,
    /// Runs in the whole campaign.
    pub total_runs: usize,
    /// `K/N` for a shard, `None` for a whole campaign.
    pub shard: Option<String>,
    /// Plant used.
    pub plant: String,
    /// Simulated time per run, s.
    pub duration: f64,
    /// Communication step, s.
    pub step: f64,
    /// Transient after the fault excluded from the errors, s.
    pub transient: f64,
    /// "Tracking kept" tolerances.
    pub tolerance: Tolerance,
    /// The references z, φ, θ, ψ, in words.
    pub references: Vec<String>,
    /// Number of sensor-noise variants.
    pub noise_variants: usize,
    /// Parameter-override variants.
    pub gains_variants: Vec<BTreeMap<String, f64>>,
    /// The physical limits of the scenario (see [`envelope::limits`]).
    pub limits: Limits,
}

/// The measured outcome of one run: one CSV row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// Run index.
    pub run: usize,
    /// Faulty rotor.
    pub rotor: usize,
    /// Loss of thrust effectiveness, %.
    pub loss_pct: f64,
    /// `thrust` or `speed`.
    pub kind: String,
    /// Fault time, s.
    pub fault_time: f64,
    /// `allocation` parameter.
    pub allocation: i64,
    /// True mass / model mass.
    pub mass_scale: f64,
    /// True inertia / model inertia.
    pub inertia_scale: f64,
    /// Sensor-noise variant.
    pub noise: usize,
    /// Parameter-override variant.
    pub gains: usize,
    /// Sensor-noise seed.
    pub seed: u64,
    /// `survived` (ran the whole duration) or `crashed`.
    pub outcome: String,
    /// When it crashed, s.
    pub crash_time: Option<f64>,
    /// Why it crashed (ground contact, non-finite state, FMU error, …).
    pub reason: String,
    /// Survived and every channel's |error| stayed within the tolerance after the transient.
    pub tracking_kept: bool,
    /// Peak |error| after the transient: z (m).
    pub peak_z: Option<f64>,
    /// φ (rad).
    pub peak_phi: Option<f64>,
    /// θ (rad).
    pub peak_theta: Option<f64>,
    /// ψ (rad).
    pub peak_psi: Option<f64>,
    /// RMS error after the transient: z (m).
    pub rms_z: Option<f64>,
    /// φ (rad).
    pub rms_phi: Option<f64>,
    /// θ (rad).
    pub rms_theta: Option<f64>,
    /// ψ (rad).
    pub rms_psi: Option<f64>,
    /// Settling after the fault, s: time from the fault until |error| stays within the
    /// tolerance for good (empty: never within the run): z.
    pub settling_z: Option<f64>,
    /// φ.
    pub settling_phi: Option<f64>,
    /// θ.
    pub settling_theta: Option<f64>,
    /// ψ.
    pub settling_psi: Option<f64>,
    /// Time with the FMU's `saturated` output true, s.
    pub saturated_time: f64,
    /// Largest actual rotor speed, rad/s.
    pub max_rotor_speed: f64,
    /// Simulated time covered, s.
    pub simulated_time: f64,
}

impl RunRow {
    /// Peak errors z, φ, θ, ψ.
    pub fn peaks(&self) -> [Option<f64>; 4] {
        [self.peak_z, self.peak_phi, self.peak_theta, self.peak_psi]
    }
    /// Whether the run ran its whole duration.
    pub fn survived(&self) -> bool {
        self.outcome == "survived"
    }
}

/// Streaming measures of one run.
struct Meter {
    tolerance: [f64; 4],
    fault_time: f64,
    window_start: f64,
    step: f64,
    count: usize,
    sum_sq: [f64; 4],
    peak: [f64; 4],
    last_outside: [Option<f64>; 4],
    outside_now: [bool; 4],
    saturated_steps: usize,
    max_speed: f64,
    last_t: f64,
}

impl Meter {
    fn new(tolerance: [f64; 4], fault_time: f64, transient: f64, step: f64) -> Self {
        Meter {
            tolerance,
            fault_time,
            window_start: fault_time + transient,
            step,
            count: 0,
            sum_sq: [0.0; 4],
            peak: [0.0; 4],
            last_outside: [None; 4],
            outside_now: [false; 4],
            saturated_steps: 0,
            max_speed: 0.0,
            last_t: -1.0,
        }
    }

    fn add(&mut self, s: &Sample) {
        // Half a step of slack: sample times are i·h, the window edge need not be.
        let in_window = s.t >= self.window_start - 0.5 * self.step;
        let after_fault = s.t >= self.fault_time - 0.5 * self.step;
        for i in 0..4 {
            let mut e = response(s, i) - s.reference[i];
            if i == 3 {
                e = (e + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
            }
            let a = e.abs();
            if in_window {
                self.sum_sq[i] += e * e;
                self.peak[i] = self.peak[i].max(a);
            }
            if after_fault {
                self.outside_now[i] = a > self.tolerance[i];
                if self.outside_now[i] {
                    self.last_outside[i] = Some(s.t);
                }
            }
        }
        if in_window {
            self.count += 1;
        }
        if s.outputs.saturated {
            self.saturated_steps += 1;
        }
        for w in s.state.rotor_speeds {
            self.max_speed = self.max_speed.max(w);
        }
        self.last_t = s.t;
    }
}

fn params_row(p: &RunParams) -> RunRow {
    RunRow {
        run: p.index,
        rotor: p.rotor,
        loss_pct: p.loss_percent,
        kind: format!("{:?}", p.kind).to_lowercase(),
        fault_time: p.fault_time,
        allocation: p.allocation,
        mass_scale: p.mass_scale,
        inertia_scale: p.inertia_scale,
        noise: p.noise,
        gains: p.gains,
        seed: p.seed,
        outcome: "crashed".into(),
        crash_time: None,
        reason: String::new(),
        tracking_kept: false,
        peak_z: None,
        peak_phi: None,
        peak_theta: None,
        peak_psi: None,
        rms_z: None,
        rms_phi: None,
        rms_theta: None,
        rms_psi: None,
        settling_z: None,
        settling_phi: None,
        settling_theta: None,
        settling_psi: None,
        saturated_time: 0.0,
        max_rotor_speed: 0.0,
        simulated_time: 0.0,
    }
}

/// A reason on one line (FMU errors carry the FMU's log, one message per line), so every
/// row of runs.csv is one line of text.
fn one_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" / ")
}

/// Runs one member of the campaign and measures it. Never fails: whatever goes wrong
/// (a plant that cannot be built, an FMU error, a non-finite state, a panic) ends up as the
/// row's reason.
pub fn run_one(campaign: &Campaign, fmu: &Fmu, p: &RunParams) -> RunRow {
    let mut row = params_row(p);
    let sc = campaign.scenario(p);
    let h = sc.file.step;
    let mut meter = Meter::new(
        campaign.file.tracking.as_array(),
        p.fault_time,
        campaign.file.transient,
        h,
    );
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        sc.file.plant.validate().map_err(|e| e.to_string())?;
        let mut plant = crate::build_plant(campaign.plant, &sc.file.plant, &sc.file.initial_state)
            .map_err(|e| e.to_string())?;
        cosim::run_streaming(fmu, plant.as_mut(), &sc, None, None, &mut |s| meter.add(s))
            .map_err(|e| format!("FMU error: {e}"))
    }));
    let end = match result {
        Ok(Ok(end)) => Ok(end.outcome),
        Ok(Err(e)) => Err(e),
        Err(panic) => Err(format!(
            "panic: {}",
            panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("(no message)")
        )),
    };
    let simulated = if meter.last_t >= 0.0 {
        meter.last_t + h
    } else {
        0.0
    };
    row.simulated_time = simulated;
    row.saturated_time = meter.saturated_steps as f64 * h;
    row.max_rotor_speed = meter.max_speed;
    if meter.count > 0 {
        let n = meter.count as f64;
        let rms = meter.sum_sq.map(|s| (s / n).sqrt());
        [row.peak_z, row.peak_phi, row.peak_theta, row.peak_psi] = meter.peak.map(Some);
        [row.rms_z, row.rms_phi, row.rms_theta, row.rms_psi] = rms.map(Some);
    }
    match end {
        Ok(Outcome::Completed) => {
            row.outcome = "survived".into();
            let settling: [Option<f64>; 4] = [0, 1, 2, 3].map(|i| {
                if meter.outside_now[i] {
                    None
                } else {
                    Some(meter.last_outside[i].map_or(0.0, |t| t + h - p.fault_time))
                }
            });
            [
                row.settling_z,
                row.settling_phi,
                row.settling_theta,
                row.settling_psi,
            ] = settling;
            let tol = campaign.file.tracking.as_array();
            row.tracking_kept = meter.count > 0 && (0..4).all(|i| meter.peak[i] <= tol[i]);
        }
        Ok(Outcome::Crashed { time, reason }) => {
            row.crash_time = Some(time);
            row.reason = one_line(&reason);
        }
        Err(reason) => {
            row.crash_time = Some(simulated);
            row.reason = one_line(&reason);
        }
    }
    row
}

/// The CSV header of `runs.csv`.
pub const CSV_HEADER: &str = "run,rotor,loss_pct,kind,fault_time,allocation,mass_scale,inertia_scale,noise,gains,seed,outcome,crash_time,reason,tracking_kept,peak_z,peak_phi,peak_theta,peak_psi,rms_z,rms_phi,rms_theta,rms_psi,settling_z,settling_phi,settling_theta,settling_psi,saturated_time,max_rotor_speed,simulated_time";

/// One CSV line (with its newline). Numbers in Rust's shortest round-trip form, so reading the
/// file back gives the same values (merge and report depend on that).
pub fn csv_line(row: &RunRow) -> String {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    // Serialising plain numbers, strings and options cannot fail.
    w.serialize(row).expect("a run row serialises");
    String::from_utf8(w.into_inner().expect("in-memory writer")).expect("UTF-8 CSV")
}

/// Reads `runs.csv` rows.
pub fn read_rows(path: &Path) -> Result<Vec<RunRow>, CampaignError> {
    let mut r = csv::Reader::from_path(path)
        .map_err(|e| CampaignError(format!("{}: {e}", path.display())))?;
    let header = r
        .headers()
        .map_err(|e| CampaignError(format!("{}: {e}", path.display())))?
        .iter()
        .collect::<Vec<_>>()
        .join(",");
    if header != CSV_HEADER {
        return err(format!(
            "{}: not a campaign runs.csv (header differs from this version's)",
            path.display()
        ));
    }
    r.deserialize()
        .enumerate()
        .map(|(i, row)| {
            row.map_err(|e| CampaignError(format!("{} row {}: {e}", path.display(), i + 2)))
        })
        .collect()
}

/// What [`sweep`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSummary {
    /// Runs done in this process.
    pub runs: usize,
    /// Of which survived.
    pub survived: usize,
    /// Of which kept tracking.
    pub tracking_kept: usize,
    /// Whether the folder holds a whole campaign (envelope and heat maps written).
    pub complete: bool,
}

/// Runs the campaign (or one shard of it) on `threads` threads (`None`: all cores) and writes
/// `out`. `progress` shows a bar on stderr (drawn only when stderr is a terminal).
pub fn sweep(
    campaign: &Campaign,
    fmu: &Fmu,
    out: &Path,
    threads: Option<usize>,
    shard: Option<Shard>,
    progress: bool,
) -> Result<SweepSummary, CampaignError> {
    campaign.check_against(fmu)?;
    std::fs::create_dir_all(out)
        .map_err(|e| CampaignError(format!("cannot create `{}`: {e}", out.display())))?;
    let shard = shard.unwrap_or(Shard { index: 1, count: 1 });
    let indices: Vec<usize> = (0..campaign.len())
        .filter(|i| i % shard.count == shard.index - 1)
        .collect();
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            return err("--threads 0: allowed 1 or more");
        }
        builder = builder.num_threads(n);
    }
    let pool = builder
        .build()
        .map_err(|e| CampaignError(format!("cannot start the thread pool: {e}")))?;

    let bar = indicatif::ProgressBar::with_draw_target(
        Some(indices.len() as u64),
        if progress {
            indicatif::ProgressDrawTarget::stderr()
        } else {
            indicatif::ProgressDrawTarget::hidden()
        },
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:40}] {pos}/{len} runs, {elapsed_precise} elapsed, ETA {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_prefix(campaign.name.clone());

    let csv_path = out.join("runs.csv");
    let tmp = crate::output::temp_sibling(&csv_path);
    let file = std::fs::File::create(&tmp)
        .map_err(|e| CampaignError(format!("cannot write `{}`: {e}", tmp.display())))?;
    let mut writer = std::io::BufWriter::new(file);
    let io = |e: std::io::Error| CampaignError(format!("cannot write `{}`: {e}", tmp.display()));
    writeln!(writer, "{CSV_HEADER}").map_err(io)?;

    let (tx, rx) = mpsc::channel::<RunRow>();
    let (mut survived, mut kept) = (0, 0);
    std::thread::scope(|scope| -> Result<(), CampaignError> {
        let work = &indices;
        scope.spawn(move || {
            pool.install(|| {
                // par_bridge takes runs in index order, so the reorder buffer below stays
                // about as small as the number of threads.
                work.iter().par_bridge().for_each_with(tx, |tx, &i| {
                    let row = run_one(campaign, fmu, &campaign.params(i));
                    // The receiver only goes away on a write error, which is reported there.
                    let _ = tx.send(row);
                });
            });
        });
        let mut pending: BTreeMap<usize, RunRow> = BTreeMap::new();
        let mut next = 0; // position in `indices` of the next row to write
        for row in rx {
            pending.insert(row.run, row);
            while next < indices.len() {
                let Some(row) = pending.remove(&indices[next]) else {
                    break;
                };
                survived += row.survived() as usize;
                kept += row.tracking_kept as usize;
                writer.write_all(csv_line(&row).as_bytes()).map_err(io)?;
                next += 1;
                bar.inc(1);
            }
        }
        if next != indices.len() {
            return err(format!(
                "{} of {} runs produced no row",
                indices.len() - next,
                indices.len()
            ));
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    writer.flush().map_err(io)?;
    drop(writer);
    std::fs::rename(&tmp, &csv_path)
        .map_err(|e| CampaignError(format!("cannot write `{}`: {e}", csv_path.display())))?;
    let manifest = campaign.manifest(Some(shard));
    write_manifest(out, &manifest)?;
    let complete = shard.count == 1;
    if complete {
        // From the files as written, exactly as `merge` does, so both give the same report.
        let rows = read_rows(&csv_path)?;
        write_report(out, &read_manifest(out)?, &rows)?;
    }
    Ok(SweepSummary {
        runs: indices.len(),
        survived,
        tracking_kept: kept,
        complete,
    })
}

fn write_manifest(out: &Path, m: &Manifest) -> Result<(), CampaignError> {
    let mut text = serde_json::to_string_pretty(m)
        .map_err(|e| CampaignError(format!("campaign.json: {e}")))?;
    text.push('\n');
    write_atomic(&out.join("campaign.json"), text.as_bytes())
        .map_err(|e| CampaignError(e.to_string()))
}

fn read_manifest(dir: &Path) -> Result<Manifest, CampaignError> {
    let path = dir.join("campaign.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        CampaignError(format!(
            "{}: {e} (is `{}` the output of `rapier-plant sweep`?)",
            path.display(),
            dir.display()
        ))
    })?;
    serde_json::from_str(&text).map_err(|e| CampaignError(format!("{}: {e}", path.display())))
}

/// envelope.md and the heat maps, from the rows as read back from runs.csv.
fn write_report(out: &Path, m: &Manifest, rows: &[RunRow]) -> Result<(), CampaignError> {
    let md = envelope::report(m, rows);
    write_atomic(&out.join("envelope.md"), md.as_bytes())
        .map_err(|e| CampaignError(e.to_string()))?;
    envelope::heat_maps(out, m, rows).map_err(CampaignError)
}

/// Joins shard folders (outputs of `sweep --shard K/N`, or whole campaigns) into `out`: the
/// same runs.csv, campaign.json, envelope.md and heat maps a single run writes. Refuses
/// folders of different campaigns, duplicate runs and missing runs.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<usize, CampaignError> {
    if dirs.is_empty() {
        return err("merge: give at least one folder");
    }
    let mut manifest: Option<Manifest> = None;
    let mut lines: BTreeMap<usize, (String, PathBuf)> = BTreeMap::new();
    for dir in dirs {
        let m = read_manifest(dir)?;
        if let Some(first) = &manifest {
            if first.definition_hash != m.definition_hash || first.total_runs != m.total_runs {
                return err(format!(
                    "`{}` belongs to another campaign (definition {} with {} runs, not {} with {})",
                    dir.display(),
                    m.definition_hash,
                    m.total_runs,
                    first.definition_hash,
                    first.total_runs
                ));
            }
        } else {
            manifest = Some(m);
        }
        let path = dir.join("runs.csv");
        // Rows are copied as written (not re-formatted), so the merge is exact.
        let text = std::fs::read_to_string(&path)
            .map_err(|e| CampaignError(format!("{}: {e}", path.display())))?;
        let mut it = text.lines();
        if it.next() != Some(CSV_HEADER) {
            return err(format!("{}: not a campaign runs.csv", path.display()));
        }
        for (n, line) in it.enumerate() {
            let run: usize = line
                .split(',')
                .next()
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| {
                    CampaignError(format!("{} line {}: no run index", path.display(), n + 2))
                })?;
            if let Some((_, other)) = lines.get(&run) {
                return err(format!(
                    "run {run} is in both `{}` and `{}`",
                    other.display(),
                    path.display()
                ));
            }
            lines.insert(run, (format!("{line}\n"), path.clone()));
        }
    }
    let mut manifest = manifest.expect("at least one folder");
    let missing: Vec<usize> = (0..manifest.total_runs)
        .filter(|i| !lines.contains_key(i))
        .collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return err(format!(
            "{} of {} runs are missing (runs {}{}): merge every shard",
            missing.len(),
            manifest.total_runs,
            shown.join(", "),
            if missing.len() > 10 { ", …" } else { "" }
        ));
    }
    std::fs::create_dir_all(out)
        .map_err(|e| CampaignError(format!("cannot create `{}`: {e}", out.display())))?;
    let mut csv_text = String::with_capacity(lines.len() * 300);
    csv_text.push_str(CSV_HEADER);
    csv_text.push('\n');
    for (line, _) in lines.values() {
        csv_text.push_str(line);
    }
    let csv_path = out.join("runs.csv");
    write_atomic(&csv_path, csv_text.as_bytes()).map_err(|e| CampaignError(e.to_string()))?;
    manifest.shard = None;
    write_manifest(out, &manifest)?;
    let rows = read_rows(&csv_path)?;
    write_report(out, &manifest, &rows)?;
    Ok(rows.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_parsing_refuses_nonsense() {
        assert_eq!("2/5".parse::<Shard>(), Ok(Shard { index: 2, count: 5 }));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.contains("K/N"), "{e}");
        }
    }

    #[test]
    fn level_ranges_land_on_the_grid() {
        let v = Levels::Range {
            from: 0.0,
            to: 100.0,
            step: 5.0,
        }
        .values()
        .unwrap();
        assert_eq!(v.len(), 21);
        // Integers times 5 are exact in binary floating point.
        assert_eq!(v[12], 60.0);
        assert_eq!(v[20], 100.0);
    }

    #[test]
    fn seeds_differ_between_runs_and_repeat() {
        assert_ne!(run_seed(1, 0), run_seed(1, 1));
        assert_eq!(run_seed(7, 42), run_seed(7, 42));
    }
}
