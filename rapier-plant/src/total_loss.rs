//! The total-loss campaign (`rapier-plant total-loss FILE`): one rotor lost completely at a
//! given time, swept over rotor × fault time × detection (from the measured rotor speeds, or a
//! detector handing `k_ext` over with a delay) × motor lag × yaw damping × outer loop × plant,
//! each run measured against the flight-after-loss targets.
//!
//! ```toml
//! name = "total-loss"
//! base = "../scenarios/total-loss-hover.toml"  # references, parameters, plant options
//! duration = 12.0                               # s
//! [sweep]
//! rotors = [1, 2, 3, 4]
//! fault_times = [2.0]
//! detection_delay = [0.0, 0.05, 0.1, 0.2]      # s, allocation 2 (k_ext delayed)
//! speed_detection = true                        # also allocation 1 (no delay given)
//! motor_time_constant = [0.0, 0.025]            # s, 0 = ideal motors
//! yaw_damping = [0.0, 2.75e-3, 5e-3]            # N·m·s
//! outer_loop = [0, 1]                           # 0 = hover on attitude refs, 1 = position hold
//! plants = ["ode", "rapier"]
//! ```
//!
//! Targets per run (after the fault at t_f): no crash; |z − z_d| ≤ 0.3 m from t_f + 3 s; the
//! horizontal distance from the hold point never beyond 2 m and within 0.5 m from t_f + 8 s; the
//! rotor commands inside [0, Ω_max] once the FMU reports relaxed hover (mode 2).

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use cosim::contract::StartValue;
use cosim::files::write_atomic;
use cosim::scenario::Scenario;
use cosim::{Outcome, Sample};
use fmi_import::Fmu;
use quadrotor_plant::{FaultEvent, FaultKind, MotorModel, PlantKind};

/// The sweep, as written.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TotalLossSweep {
    /// Lost rotor, 1..=4; 13 or 24 = that opposing pair lost at once.
    pub rotors: Vec<usize>,
    /// Fault times, s.
    pub fault_times: Vec<f64>,
    /// Delays of the `k_ext` detector (allocation 2), s.
    #[serde(default)]
    pub detection_delay: Vec<f64>,
    /// Whether to add runs with detection from the measured rotor speeds (allocation 1).
    #[serde(default)]
    pub speed_detection: bool,
    /// Motor time constants, s (0 = ideal).
    pub motor_time_constant: Vec<f64>,
    /// Yaw damping of the true vehicle, N·m·s.
    pub yaw_damping: Vec<f64>,
    /// The FMU's `outer_loop`.
    pub outer_loop: Vec<i64>,
    /// Plants: `ode`, `rapier`.
    pub plants: Vec<PlantKind>,
}

/// A total-loss campaign file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TotalLossFile {
    /// Name.
    #[serde(default)]
    pub name: Option<String>,
    /// What it studies.
    #[serde(default)]
    pub description: Option<String>,
    /// Base scenario, relative to this file.
    pub base: PathBuf,
    /// Simulated time per run, s [default: the base's].
    #[serde(default)]
    pub duration: Option<f64>,
    /// The sweep.
    pub sweep: TotalLossSweep,
}

/// How the loss is detected in one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Detection {
    /// From the measured rotor speeds (allocation 1).
    Speeds,
    /// `k_ext` handed over this many seconds late (allocation 2).
    Delayed(f64),
}

/// One run's settings and measures.
#[derive(Debug, Clone, Serialize)]
pub struct TotalLossRow {
    /// Lost rotor 1..4.
    pub rotor: usize,
    /// Fault time, s.
    pub fault_time: f64,
    /// `speeds` or the k_ext delay in s.
    pub detection: String,
    /// Motor time constant, s.
    pub motor_time_constant: f64,
    /// True yaw damping, N·m·s.
    pub yaw_damping: f64,
    /// FMU `outer_loop`.
    pub outer_loop: i64,
    /// Plant.
    pub plant: String,
    /// Completed or crashed (with time).
    pub outcome: String,
    /// Time from the fault to the FMU leaving its normal mode, s (NaN if it never did).
    pub detection_time: f64,
    /// Largest |z − z_d| from t_f + 3 s, m.
    pub altitude_error: f64,
    /// Largest horizontal distance from the hold point after the fault, m.
    pub max_excursion: f64,
    /// Largest horizontal distance from the hold point from t_f + 8 s, m.
    pub late_excursion: f64,
    /// Largest |r| over the run, rad/s.
    pub max_spin: f64,
    /// Mean r over the last second, rad/s.
    pub final_spin: f64,
    /// Rotor commands stayed in [0, Ω_max] once in relaxed hover.
    pub commands_in_range: bool,
    /// All targets met.
    pub pass: bool,
}

struct Meter {
    fault_time: f64,
    end: f64,
    omega_max: f64,
    hold: Option<[f64; 2]>,
    detected: Option<f64>,
    altitude_error: f64,
    max_excursion: f64,
    late_excursion: f64,
    max_spin: f64,
    spin_sum: f64,
    spin_count: usize,
    in_range: bool,
}

impl Meter {
    fn add(&mut self, s: &Sample) {
        let p = s.state.position;
        if s.t + 1e-9 >= self.fault_time {
            let hold = *self
                .hold
                .get_or_insert([s.reference_xy[0], s.reference_xy[1]]);
            let d = (p[0] - hold[0]).hypot(p[1] - hold[1]);
            self.max_excursion = self.max_excursion.max(d);
            if s.t >= self.fault_time + 8.0 {
                self.late_excursion = self.late_excursion.max(d);
            }
            if s.t >= self.fault_time + 3.0 {
                self.altitude_error = self.altitude_error.max((p[2] - s.reference[0]).abs());
            }
            if s.mode != 0 && self.detected.is_none() {
                self.detected = Some(s.t - self.fault_time);
            }
        }
        let r = s.state.body_rates[2];
        self.max_spin = self.max_spin.max(r.abs());
        if s.t >= self.end - 1.0 {
            self.spin_sum += r;
            self.spin_count += 1;
        }
        if s.mode == 2
            && s.outputs
                .omega_cmd
                .iter()
                .any(|&w| !(0.0..=self.omega_max).contains(&w))
        {
            self.in_range = false;
        }
    }
}

/// Loads `path`, runs every combination (in parallel) and returns the rows in sweep order.
pub fn run_campaign(path: &Path, fmu: &Fmu) -> Result<(TotalLossFile, Vec<TotalLossRow>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let file: TotalLossFile =
        toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let base_path = path.parent().unwrap_or(Path::new(".")).join(&file.base);
    let mut base = Scenario::load(&base_path).map_err(|e| e.to_string())?;
    if let Some(d) = file.duration {
        base.file.duration = d;
        base.steps = (d / base.file.step).round() as usize;
    }
    let s = &file.sweep;
    for &r in &s.rotors {
        if !(1..=4).contains(&r) && r != 13 && r != 24 {
            return Err(format!(
                "field `sweep.rotors`: {r}: allowed 1..=4, or 13 / 24 (an opposing pair)"
            ));
        }
    }
    let mut detections: Vec<Detection> = s
        .detection_delay
        .iter()
        .map(|&d| Detection::Delayed(d))
        .collect();
    if s.speed_detection {
        detections.insert(0, Detection::Speeds);
    }
    let mut combos = Vec::new();
    for &rotor in &s.rotors {
        for &tf in &s.fault_times {
            for &det in &detections {
                for &tau in &s.motor_time_constant {
                    for &gamma in &s.yaw_damping {
                        for &outer in &s.outer_loop {
                            for &plant in &s.plants {
                                combos.push((rotor, tf, det, tau, gamma, outer, plant));
                            }
                        }
                    }
                }
            }
        }
    }
    let rows: Vec<TotalLossRow> = combos
        .par_iter()
        .map(|&(rotor, tf, det, tau, gamma, outer, plant)| {
            let mut sc = base.clone();
            let lost: Vec<usize> = if rotor > 4 {
                vec![rotor / 10, rotor % 10]
            } else {
                vec![rotor]
            };
            sc.file.plant.faults = lost
                .iter()
                .map(|&r| FaultEvent {
                    time: tf,
                    rotor: r,
                    kind: FaultKind::Loss,
                    level: None,
                })
                .collect();
            sc.file.plant.yaw_damping = gamma;
            sc.file.plant.motor = if tau > 0.0 {
                MotorModel::FirstOrder {
                    time_constant: tau,
                    time_constant_down: None,
                    slew_limit: None,
                }
            } else {
                MotorModel::Ideal
            };
            let params = &mut sc.file.parameters;
            params.insert("outer_loop".into(), StartValue::Integer(outer));
            params.insert(
                "estimator.motor_time_constant".into(),
                StartValue::Real(tau),
            );
            match det {
                Detection::Speeds => {
                    params.insert("allocation".into(), StartValue::Integer(1));
                    sc.file.k_ext_delay = 0.0;
                }
                Detection::Delayed(d) => {
                    params.insert("allocation".into(), StartValue::Integer(2));
                    sc.file.k_ext_delay = d;
                }
            }
            let mut meter = Meter {
                fault_time: tf,
                end: sc.file.duration,
                omega_max: sc.file.plant.params.omega_max,
                hold: None,
                detected: None,
                altitude_error: 0.0,
                max_excursion: 0.0,
                late_excursion: 0.0,
                max_spin: 0.0,
                spin_sum: 0.0,
                spin_count: 0,
                in_range: true,
            };
            let outcome =
                quadrotor_plant::build_plant(plant, &sc.file.plant, &sc.file.initial_state)
                    .map_err(|e| e.to_string())
                    .and_then(|mut p| {
                        cosim::run_streaming(fmu, p.as_mut(), &sc, None, None, &mut |x| {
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
            let pass = outcome == "completed"
                && meter.altitude_error <= 0.3
                && meter.max_excursion <= 2.0
                && meter.late_excursion <= 0.5
                && meter.in_range;
            TotalLossRow {
                rotor,
                fault_time: tf,
                detection: match det {
                    Detection::Speeds => "speeds".into(),
                    Detection::Delayed(d) => format!("{d}"),
                },
                motor_time_constant: tau,
                yaw_damping: gamma,
                outer_loop: outer,
                plant: plant.name().into(),
                outcome,
                detection_time: meter.detected.unwrap_or(f64::NAN),
                altitude_error: meter.altitude_error,
                max_excursion: meter.max_excursion,
                late_excursion: meter.late_excursion,
                max_spin: meter.max_spin,
                final_spin: meter.spin_sum / meter.spin_count.max(1) as f64,
                commands_in_range: meter.in_range,
                pass,
            }
        })
        .collect();
    Ok((file, rows))
}

/// Writes `runs.csv` and `envelope.md` (survival table, detection times, largest tolerated
/// detection delay per rotor) into `dir`.
pub fn write_report(dir: &Path, file: &TotalLossFile, rows: &[TotalLossRow]) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| e.to_string())?;
    }
    let bytes = w.into_inner().map_err(|e| e.to_string())?;
    write_atomic(&dir.join("runs.csv"), &bytes).map_err(|e| e.to_string())?;

    let mut md = String::new();
    let name = file.name.clone().unwrap_or_else(|| "total-loss".into());
    md.push_str(&format!(
        "# {name}: flight after the total loss of one rotor\n\n"
    ));
    if let Some(d) = &file.description {
        md.push_str(&format!("{d}\n\n"));
    }
    let passed = rows.iter().filter(|r| r.pass).count();
    let survived = rows.iter().filter(|r| r.outcome == "completed").count();
    md.push_str(&format!(
        "{} runs: {survived} without a crash, {passed} meeting every target (altitude within 0.3 m \
         from 3 s after the loss; horizontal excursion ≤ 2 m and ≤ 0.5 m from 8 s after; rotor \
         commands in [0, Ω_max] in relaxed hover).\n\n",
        rows.len()
    ));
    md.push_str("| rotor | detection | runs | no crash | all targets | worst altitude error (m) | worst excursion (m) | worst late excursion (m) | largest spin (rad/s) |\n|---|---|---|---|---|---|---|---|---|\n");
    let mut keys: Vec<(usize, String)> = rows
        .iter()
        .map(|r| (r.rotor, r.detection.clone()))
        .collect();
    keys.dedup();
    keys.sort_by(|a, b| {
        a.0.cmp(&b.0)
            .then(sort_key(&a.1).total_cmp(&sort_key(&b.1)))
    });
    keys.dedup();
    for (rotor, det) in &keys {
        let g: Vec<&TotalLossRow> = rows
            .iter()
            .filter(|r| r.rotor == *rotor && &r.detection == det)
            .collect();
        let worst = |f: fn(&TotalLossRow) -> f64| g.iter().map(|r| f(r)).fold(0.0, f64::max);
        md.push_str(&format!(
            "| {rotor} | {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.1} |\n",
            if det == "speeds" {
                "rotor speeds (allocation 1)".to_string()
            } else {
                format!("k_ext after {det} s")
            },
            g.len(),
            g.iter().filter(|r| r.outcome == "completed").count(),
            g.iter().filter(|r| r.pass).count(),
            worst(|r| r.altitude_error),
            worst(|r| r.max_excursion),
            worst(|r| r.late_excursion),
            worst(|r| r.max_spin),
        ));
    }
    md.push_str("\n## Largest tolerated detection delay per rotor\n\nThe largest k_ext delay at which every run of that rotor (all motor lags, yaw dampings, outer loops and plants) meets every target, with all smaller delays also passing.\n\n| rotor | largest tolerated delay (s) |\n|---|---|\n");
    let mut rotors: Vec<usize> = rows.iter().map(|r| r.rotor).collect();
    rotors.sort_unstable();
    rotors.dedup();
    for rotor in rotors {
        let mut delays: Vec<f64> = rows
            .iter()
            .filter(|r| r.rotor == rotor && r.detection != "speeds")
            .filter_map(|r| r.detection.parse().ok())
            .collect();
        delays.sort_by(f64::total_cmp);
        delays.dedup();
        let mut best = None;
        for d in delays {
            let all = rows
                .iter()
                .filter(|r| r.rotor == rotor && r.detection.parse::<f64>().ok() == Some(d))
                .all(|r| r.pass);
            if all {
                best = Some(d);
            } else {
                break;
            }
        }
        md.push_str(&format!(
            "| {rotor} | {} |\n",
            best.map_or("none of those swept".to_string(), |d| format!("{d}"))
        ));
    }
    let speed_rows: Vec<&TotalLossRow> = rows.iter().filter(|r| r.detection == "speeds").collect();
    if !speed_rows.is_empty() {
        let times: Vec<f64> = speed_rows
            .iter()
            .map(|r| r.detection_time)
            .filter(|t| t.is_finite())
            .collect();
        let max = times.iter().cloned().fold(0.0, f64::max);
        md.push_str(&format!(
            "\n## Detection from the rotor speeds\n\n{} of {} runs detected; slowest detection {:.1} ms after the loss.\n",
            times.len(),
            speed_rows.len(),
            1e3 * max
        ));
    }
    write_atomic(&dir.join("envelope.md"), md.as_bytes()).map_err(|e| e.to_string())?;
    Ok(())
}

fn sort_key(det: &str) -> f64 {
    if det == "speeds" {
        -1.0
    } else {
        det.parse().unwrap_or(f64::INFINITY)
    }
}
