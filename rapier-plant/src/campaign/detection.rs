//! The detection kind of campaign (`kind = "detection"`, or `rapier-plant detection FILE`): detection time per rotor
//! and loss level of the controller's attitude-residual detector (`detector.enable = 1`), and
//! false alarms in long fault-free runs, on the base scenario's plant (noise, motors) with the
//! true mass and inertia scaled against the controller's model.
//!
//! ```toml
//! kind = "detection"
//! name = "thrust-detection"
//! plant = "ode"              # ode (default) or rapier; `--plant` overrides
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

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::common::{campaign_file, field_errors, fingerprint, schema, SweepCheck};
use super::common::{load_base, require_fields, resolve_plant, streamed_outcome, Saturation};
use super::CampaignError;
use cosim::contract::StartValue;
use cosim::scenario::Scenario;
use cosim::Sample;
use fmi_import::Fmu;
use ftsta_control::VehicleParams;
use quadrotor_plant::{FaultEvent, FaultKind, MotorModel, PlantKind};

schema! {
/// The sweep, as written.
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
}

campaign_file! {
/// A detection campaign file.
pub struct DetectionFile {
    /// Plant: `ode` or `rapier` [default: ode]; `--plant` overrides.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<String>,
    /// Fault time, s.
    pub fault_time: f64,
    /// Simulated time of the fault runs, s.
    pub duration: f64,
    /// Simulated time of the fault-free runs, s.
    pub nominal_duration: f64,
    /// The sweep.
    pub sweep: DetectionSweep,
}
}

/// One run's settings and measures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// Fraction of the steps with the FMU's `saturated` output true (a rotor speed limit hit
    /// or an axis given up).
    pub saturated_fraction: f64,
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
    saturation: Saturation,
}

impl Meter {
    fn add(&mut self, s: &Sample) {
        self.saturation.add(s);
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

/// The header of a detection `runs.csv` (the field names of [`DetectionRow`]).
pub const DETECTION_HEADER: &str = "rotor,loss_pct,motor_time_constant,mismatch,seed,outcome,detection_time,mode_time,false_alarm_samples,first_false_alarm,min_healthy_k,saturated_fraction";

/// A loaded, validated detection campaign.
#[derive(Debug, Clone)]
pub struct Detection {
    /// As written.
    pub file: DetectionFile,
    /// The base scenario.
    pub base: Scenario,
    /// The plant every run uses.
    pub plant: PlantKind,
    /// Effectiveness at or below which a rotor counts as flagged: the detector's release level
    /// 1 − threshold/2.
    level: f64,
    /// Fingerprint of the definition (file, base scenario, plant).
    pub hash: String,
}

/// The settings of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Combo {
    /// 0 for a fault-free run.
    rotor: usize,
    loss: f64,
    tau: f64,
    mismatch: f64,
    seed: u64,
}

impl Detection {
    /// Validates `file` (read from `path`, which resolves `base` and names errors).
    pub(crate) fn new(
        file: DetectionFile,
        path: &Path,
        plant_override: Option<PlantKind>,
    ) -> Result<Detection, CampaignError> {
        let bad = field_errors(path);
        let base = load_base(path, &file.base, &bad)?;
        let plant = resolve_plant(plant_override, file.plant.as_deref(), &bad)?;
        let s = &file.sweep;
        require_fields!(s, &bad; rotors, loss_percent, motor_time_constant, mismatch)?;
        let check = SweepCheck {
            bad: &bad,
            indexed: false,
        };
        let rotor_ok = |r: usize| (1..=4).contains(&r);
        check.each("rotors", &s.rotors, rotor_ok, ": allowed 1..=4")?;
        let loss_ok = |l: f64| l > 0.0 && l <= 100.0;
        check.each(
            "loss_percent",
            &s.loss_percent,
            loss_ok,
            ": allowed (0, 100]",
        )?;
        let mismatch_ok = |m: f64| (0.5..=2.0).contains(&m);
        check.each("mismatch", &s.mismatch, mismatch_ok, ": allowed [0.5, 2]")?;
        let (taus, tau_ok) = (&s.motor_time_constant, |t: f64| (0.0..=1.0).contains(&t));
        check.each("motor_time_constant", taus, tau_ok, ": allowed [0, 1] s")?;
        for (name, v, lo) in [
            ("fault_time", file.fault_time, 0.0),
            ("duration", file.duration, file.fault_time),
            ("nominal_duration", file.nominal_duration, 0.0),
        ] {
            if !(v.is_finite() && v > lo && v <= 1e4) {
                return Err(bad(name, format!("{v}: allowed ({lo}, 1e4] s")));
            }
            cosim::scenario::step_count(v, base.file.step).map_err(|(_, m)| bad(name, m))?;
        }
        let threshold = match base.file.parameters.get("detector.threshold") {
            Some(StartValue::Real(x)) => *x,
            Some(StartValue::Integer(i)) => *i as f64,
            _ => ftsta_control::DetectorConfig::default().threshold,
        };
        let definition = serde_json::json!({
            "campaign": &file,
            "base": &base.file,
            "plant": plant.name(),
        });
        Ok(Detection {
            hash: fingerprint(&definition),
            file,
            base,
            plant,
            level: 1.0 - 0.5 * threshold,
        })
    }

    /// Runs per (motor lag, mismatch) block: the fault runs, then the fault-free ones.
    fn block(&self) -> usize {
        let s = &self.file.sweep;
        s.rotors.len() * s.loss_percent.len() + s.nominal_seeds.len()
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        let s = &self.file.sweep;
        s.motor_time_constant.len() * s.mismatch.len() * self.block()
    }

    /// Whether the campaign has no run (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Run `index`: per motor lag (slowest) and mismatch, every rotor × loss level (loss
    /// fastest), then the fault-free runs of each nominal seed.
    fn combo(&self, index: usize) -> Combo {
        let s = &self.file.sweep;
        let block = self.block();
        let (outer, within) = (index / block, index % block);
        let mismatch = s.mismatch[outer % s.mismatch.len()];
        let tau = s.motor_time_constant[outer / s.mismatch.len()];
        let faults = s.rotors.len() * s.loss_percent.len();
        if within < faults {
            Combo {
                rotor: s.rotors[within / s.loss_percent.len()],
                loss: s.loss_percent[within % s.loss_percent.len()],
                tau,
                mismatch,
                seed: self.base.file.seed,
            }
        } else {
            Combo {
                rotor: 0,
                loss: 0.0,
                tau,
                mismatch,
                seed: s.nominal_seeds[within - faults],
            }
        }
    }

    fn scenario(&self, c: &Combo) -> Scenario {
        let mut sc = self.base.clone();
        let duration = if c.rotor == 0 {
            self.file.nominal_duration
        } else {
            self.file.duration
        };
        sc.file.duration = duration;
        sc.steps = (duration / sc.file.step).round() as usize;
        sc.file.seed = c.seed;
        sc.file.plant.faults = if c.rotor == 0 {
            Vec::new()
        } else {
            vec![FaultEvent {
                time: self.file.fault_time,
                rotor: c.rotor,
                kind: FaultKind::Thrust,
                level: Some(1.0 - c.loss / 100.0),
            }]
        };
        // The controller's model is Table 1: the true vehicle is that, scaled.
        let model = VehicleParams::default();
        let p = &mut sc.file.plant.params;
        p.mass = model.mass * c.mismatch;
        p.inertia_x = model.inertia_x * c.mismatch;
        p.inertia_y = model.inertia_y * c.mismatch;
        p.inertia_z = model.inertia_z * c.mismatch;
        sc.file.plant.motor = if c.tau > 0.0 {
            match sc.file.plant.motor {
                MotorModel::FirstOrder { slew_limit, .. } => MotorModel::FirstOrder {
                    time_constant: c.tau,
                    time_constant_down: None,
                    slew_limit,
                },
                MotorModel::Ideal => MotorModel::first_order(c.tau),
            }
        } else {
            MotorModel::Ideal
        };
        sc.file.parameters.insert(
            "estimator.motor_time_constant".into(),
            StartValue::Real(c.tau),
        );
        sc
    }

    /// Runs member `index` and measures detection and false alarms. Never fails: an error or
    /// a panic ends up in the row's outcome.
    pub fn run(&self, fmu: &Fmu, index: usize) -> DetectionRow {
        let c = self.combo(index);
        let sc = self.scenario(&c);
        let mut meter = Meter {
            rotor: c.rotor,
            fault_time: self.file.fault_time,
            level: self.level,
            detected: None,
            mode: None,
            false_alarms: 0,
            first_false: None,
            min_healthy_k: 1.0,
            saturation: Saturation::default(),
        };
        let outcome = streamed_outcome(fmu, self.plant, &sc, &mut |x| meter.add(x));
        DetectionRow {
            rotor: c.rotor,
            loss_pct: c.loss,
            motor_time_constant: c.tau,
            mismatch: c.mismatch,
            seed: c.seed,
            outcome,
            detection_time: meter.detected.unwrap_or(f64::NAN),
            mode_time: meter.mode.unwrap_or(f64::NAN),
            false_alarm_samples: meter.false_alarms,
            first_false_alarm: meter.first_false.unwrap_or(f64::NAN),
            min_healthy_k: meter.min_healthy_k,
            saturated_fraction: meter.saturation.fraction(),
        }
    }
}
