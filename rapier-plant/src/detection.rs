//! The thrust-fault detection campaign (`rapier-plant detection FILE`): detection time per rotor
//! and loss level of the controller's attitude-residual detector (`detector.enable = 1`), and
//! false alarms in long fault-free runs, on the base scenario's plant (noise, motors) with the
//! true mass and inertia scaled against the controller's model.
//!
//! ```toml
//! name = "thrust-detection"
//! base = "../scenarios/realistic-thrust-detected.toml"  # references, parameters, plant options
//! fault_time = 1.0            # s
//! duration = 4.0              # s, fault runs
//! nominal_duration = 60.0     # s, fault-free runs
//! [sweep]
//! rotors = [1, 2, 3, 4]
//! loss_percent = [20, 40, 60, 80, 100]
//! motor_time_constant = [0.0, 0.025]   # s, plant and controller model (0 = ideal motors)
//! mismatch = [0.9, 1.0, 1.1]           # true mass and inertia / the controller's model
//! nominal_seeds = [1, 2]               # sensor-noise seeds of the fault-free runs
//! ```
//!
//! Measures per fault run: the time from the fault until the allocator uses an effectiveness
//! ≤ 1 − `detector.threshold`/2 for the faulty rotor (the detector's release level; the speed
//! estimator's noise stays far above it), the time until the FMU leaves its normal mode, and
//! whether the run crashed. A false alarm is an effectiveness ≤ that level on any rotor while
//! it is healthy (any rotor before the fault, the other rotors after it) or a loss mode entered
//! in a fault-free run.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use cosim::contract::StartValue;
use cosim::files::write_atomic;
use cosim::scenario::Scenario;
use cosim::{Outcome, Sample};
use fmi_import::Fmu;
use ftsta_control::VehicleParams;
use quadrotor_plant::{FaultEvent, FaultKind, MotorModel, PlantKind};

/// The sweep, as written.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DetectionSweep {
    /// Faulty rotor, 1..=4.
    pub rotors: Vec<usize>,
    /// Loss of thrust effectiveness, % in (0, 100].
    pub loss_percent: Vec<f64>,
    /// Motor time constants of plant and controller model, s (0 = ideal).
    pub motor_time_constant: Vec<f64>,
    /// True mass and inertia over the controller's model (Table 1).
    pub mismatch: Vec<f64>,
    /// Sensor-noise seeds of the fault-free runs.
    pub nominal_seeds: Vec<u64>,
}

/// A detection campaign file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DetectionFile {
    /// Name.
    #[serde(default)]
    pub name: Option<String>,
    /// What it studies.
    #[serde(default)]
    pub description: Option<String>,
    /// Base scenario, relative to this file.
    pub base: PathBuf,
    /// Fault time, s.
    pub fault_time: f64,
    /// Simulated time of the fault runs, s.
    pub duration: f64,
    /// Simulated time of the fault-free runs, s.
    pub nominal_duration: f64,
    /// The sweep.
    pub sweep: DetectionSweep,
}

/// One run's settings and measures.
#[derive(Debug, Clone, Serialize)]
pub struct DetectionRow {
    /// Faulty rotor 1..4, 0 for a fault-free run.
    pub rotor: usize,
    /// Loss of thrust effectiveness, % (0 fault-free).
    pub loss_pct: f64,
    /// Motor time constant, s.
    pub motor_time_constant: f64,
    /// True mass and inertia / model.
    pub mismatch: f64,
    /// Sensor-noise seed.
    pub seed: u64,
    /// Completed or crashed (with time).
    pub outcome: String,
    /// Time from the fault to the detector flagging the faulty rotor, s (NaN: never).
    pub detection_time: f64,
    /// Time from the fault to the FMU leaving its normal mode, s (NaN: never).
    pub mode_time: f64,
    /// Samples with a false alarm (see the module docs).
    pub false_alarm_samples: usize,
    /// Time of the first false alarm, s (NaN: none).
    pub first_false_alarm: f64,
    /// Smallest effectiveness used for a healthy rotor.
    pub min_healthy_k: f64,
}

struct Meter {
    rotor: usize,
    fault_time: f64,
    level: f64,
    detected: Option<f64>,
    mode: Option<f64>,
    false_alarms: usize,
    first_false: Option<f64>,
    min_healthy_k: f64,
}

impl Meter {
    fn add(&mut self, s: &Sample) {
        let faulty = self.rotor > 0 && s.t + 1e-9 >= self.fault_time;
        let mut false_alarm = false;
        for (i, &k) in s.outputs.k_est.iter().enumerate() {
            if faulty && i + 1 == self.rotor {
                if k <= self.level && self.detected.is_none() {
                    self.detected = Some(s.t - self.fault_time);
                }
            } else if s.mode == 0 {
                self.min_healthy_k = self.min_healthy_k.min(k);
                false_alarm |= k <= self.level;
            }
        }
        if s.mode != 0 {
            if faulty {
                self.mode.get_or_insert(s.t - self.fault_time);
            } else {
                false_alarm = true;
            }
        }
        if false_alarm {
            self.false_alarms += 1;
            self.first_false.get_or_insert(s.t);
        }
    }
}

/// Loads `path`, runs every combination in parallel on `plant` and returns the rows (fault
/// runs in sweep order, then the fault-free ones).
pub fn run_campaign(
    path: &Path,
    fmu: &Fmu,
    plant: PlantKind,
) -> Result<(DetectionFile, Vec<DetectionRow>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let file: DetectionFile =
        toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let base_path = path.parent().unwrap_or(Path::new(".")).join(&file.base);
    let base = Scenario::load(&base_path).map_err(|e| e.to_string())?;
    let s = &file.sweep;
    for &r in &s.rotors {
        if !(1..=4).contains(&r) {
            return Err(format!("field `sweep.rotors`: {r}: allowed 1..=4"));
        }
    }
    for &l in &s.loss_percent {
        if !(l > 0.0 && l <= 100.0) {
            return Err(format!("field `sweep.loss_percent`: {l}: allowed (0, 100]"));
        }
    }
    for &m in &s.mismatch {
        if !(0.5..=2.0).contains(&m) {
            return Err(format!("field `sweep.mismatch`: {m}: allowed [0.5, 2]"));
        }
    }
    for &t in &s.motor_time_constant {
        if !(0.0..=1.0).contains(&t) {
            return Err(format!(
                "field `sweep.motor_time_constant`: {t}: allowed [0, 1] s"
            ));
        }
    }
    for (name, v, lo) in [
        ("fault_time", file.fault_time, 0.0),
        ("duration", file.duration, file.fault_time),
        ("nominal_duration", file.nominal_duration, 0.0),
    ] {
        if !(v.is_finite() && v > lo && v <= 1e4) {
            return Err(format!("field `{name}`: {v}: allowed ({lo}, 1e4] s"));
        }
    }
    let threshold = match base.file.parameters.get("detector.threshold") {
        Some(StartValue::Real(x)) => *x,
        Some(StartValue::Integer(i)) => *i as f64,
        _ => ftsta_control::DetectorConfig::default().threshold,
    };
    let level = 1.0 - 0.5 * threshold;
    let mut combos = Vec::new();
    for &tau in &s.motor_time_constant {
        for &mis in &s.mismatch {
            for &rotor in &s.rotors {
                for &loss in &s.loss_percent {
                    combos.push((rotor, loss, tau, mis, base.file.seed));
                }
            }
            for &seed in &s.nominal_seeds {
                combos.push((0, 0.0, tau, mis, seed));
            }
        }
    }
    let model = VehicleParams::default();
    let rows = combos
        .par_iter()
        .map(|&(rotor, loss, tau, mis, seed)| {
            let mut sc = base.clone();
            let duration = if rotor == 0 {
                file.nominal_duration
            } else {
                file.duration
            };
            sc.file.duration = duration;
            sc.steps = (duration / sc.file.step).round() as usize;
            sc.file.seed = seed;
            sc.file.plant.faults = if rotor == 0 {
                Vec::new()
            } else {
                vec![FaultEvent {
                    time: file.fault_time,
                    rotor,
                    kind: FaultKind::Thrust,
                    level: Some(1.0 - loss / 100.0),
                }]
            };
            let p = &mut sc.file.plant.params;
            p.mass = model.mass * mis;
            p.inertia_x = model.inertia_x * mis;
            p.inertia_y = model.inertia_y * mis;
            p.inertia_z = model.inertia_z * mis;
            sc.file.plant.motor = if tau > 0.0 {
                match sc.file.plant.motor {
                    MotorModel::FirstOrder { slew_limit, .. } => MotorModel::FirstOrder {
                        time_constant: tau,
                        time_constant_down: None,
                        slew_limit,
                    },
                    MotorModel::Ideal => MotorModel::first_order(tau),
                }
            } else {
                MotorModel::Ideal
            };
            sc.file.parameters.insert(
                "estimator.motor_time_constant".into(),
                StartValue::Real(tau),
            );
            let mut meter = Meter {
                rotor,
                fault_time: file.fault_time,
                level,
                detected: None,
                mode: None,
                false_alarms: 0,
                first_false: None,
                min_healthy_k: 1.0,
            };
            let outcome =
                quadrotor_plant::build_plant(plant, &sc.file.plant, &sc.file.initial_state)
                    .map_err(|e| e.to_string())
                    .and_then(|mut pl| {
                        cosim::run_streaming(fmu, pl.as_mut(), &sc, None, None, &mut |x| {
                            meter.add(x)
                        })
                        .map_err(|e| e.to_string())
                    });
            let outcome = match outcome {
                Ok(end) => match end.outcome {
                    Outcome::Completed => "completed".to_string(),
                    Outcome::Crashed { time, reason } => {
                        format!("crashed at {time:.3} s: {reason}")
                    }
                },
                Err(e) => format!("error: {e}"),
            };
            DetectionRow {
                rotor,
                loss_pct: loss,
                motor_time_constant: tau,
                mismatch: mis,
                seed,
                outcome,
                detection_time: meter.detected.unwrap_or(f64::NAN),
                mode_time: meter.mode.unwrap_or(f64::NAN),
                false_alarm_samples: meter.false_alarms,
                first_false_alarm: meter.first_false.unwrap_or(f64::NAN),
                min_healthy_k: meter.min_healthy_k,
            }
        })
        .collect();
    Ok((file, rows))
}

fn ms(t: f64) -> String {
    if t.is_nan() {
        "—".into()
    } else {
        format!("{:.0}", t * 1e3)
    }
}

/// Writes `runs.csv` and `detection.md` (detection time per loss level and rotor, worst over
/// motors and mismatch; false alarms) into `dir`.
pub fn write_report(dir: &Path, file: &DetectionFile, rows: &[DetectionRow]) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| e.to_string())?;
    }
    let bytes = w.into_inner().map_err(|e| e.to_string())?;
    write_atomic(&dir.join("runs.csv"), &bytes).map_err(|e| e.to_string())?;

    let mut md = format!(
        "# {}: thrust-fault detection from the attitude residual\n\n",
        file.name.as_deref().unwrap_or("detection")
    );
    if let Some(d) = &file.description {
        md.push_str(&format!("{d}\n\n"));
    }
    let fault_rows: Vec<&DetectionRow> = rows.iter().filter(|r| r.rotor > 0).collect();
    md.push_str(
        "Detection time (ms after the fault; worst over motor lags and mismatches, `—`: not \
         detected in some run) per rotor; in brackets the worst time to the loss mode.\n\n\
         | loss % |",
    );
    let mut rotors: Vec<usize> = fault_rows.iter().map(|r| r.rotor).collect();
    rotors.sort();
    rotors.dedup();
    for r in &rotors {
        md.push_str(&format!(" rotor {r} |"));
    }
    md.push_str(" crashes |\n|---|");
    for _ in &rotors {
        md.push_str("---|");
    }
    md.push_str("---|\n");
    let mut levels: Vec<f64> = fault_rows.iter().map(|r| r.loss_pct).collect();
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    for l in &levels {
        md.push_str(&format!("| {l} |"));
        let at_level: Vec<&&DetectionRow> =
            fault_rows.iter().filter(|r| r.loss_pct == *l).collect();
        for r in &rotors {
            let g: Vec<&&&DetectionRow> = at_level.iter().filter(|x| x.rotor == *r).collect();
            let worst = |f: fn(&DetectionRow) -> f64| {
                g.iter()
                    .map(|x| f(x))
                    .try_fold(0.0f64, |a, t| (!t.is_nan()).then_some(a.max(t)))
                    .unwrap_or(f64::NAN)
            };
            let det = worst(|x| x.detection_time);
            let mode = worst(|x| x.mode_time);
            let any_mode = g.iter().any(|x| !x.mode_time.is_nan());
            if any_mode {
                md.push_str(&format!(" {} ({}) |", ms(det), ms(mode)));
            } else {
                md.push_str(&format!(" {} |", ms(det)));
            }
        }
        let crashes = at_level.iter().filter(|x| x.outcome != "completed").count();
        md.push_str(&format!(" {crashes}/{} |\n", at_level.len()));
    }
    let nominal: Vec<&DetectionRow> = rows.iter().filter(|r| r.rotor == 0).collect();
    let fa_nominal = nominal.iter().filter(|r| r.false_alarm_samples > 0).count();
    let fa_fault = fault_rows
        .iter()
        .filter(|r| r.false_alarm_samples > 0)
        .count();
    let min_k = nominal
        .iter()
        .map(|r| r.min_healthy_k)
        .fold(1.0f64, f64::min);
    let crashed = nominal.iter().filter(|r| r.outcome != "completed").count();
    md.push_str(&format!(
        "\nFault-free runs of {} s: {} runs, {fa_nominal} with a false alarm, {crashed} crashed; \
         smallest effectiveness used for any rotor {min_k:.3}. Fault runs with a false alarm on a \
         healthy rotor: {fa_fault} of {}.\n",
        file.nominal_duration,
        nominal.len(),
        fault_rows.len()
    ));
    write_atomic(&dir.join("detection.md"), md.as_bytes()).map_err(|e| e.to_string())?;
    Ok(())
}
