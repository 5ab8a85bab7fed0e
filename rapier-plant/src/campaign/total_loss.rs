//! The total-loss kind of campaign (`kind = "total-loss"`, or `rapier-plant total-loss FILE`):
//! one rotor lost completely at a given time, swept over rotor × fault time × detection (from the measured rotor speeds, or a
//! detector handing `k_ext` over with a delay) × motor lag × yaw damping × outer loop × plant,
//! each run measured against the flight-after-loss targets.
//!
//! ```toml
//! kind = "total-loss"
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

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::common::{campaign_file, field_errors, fingerprint, schema, SweepCheck};
use super::common::{load_base, require_fields, streamed_outcome, Saturation};
use super::spec::IndexDigits;
use super::CampaignError;
use cosim::contract::StartValue;
use cosim::scenario::{step_count, Scenario};
use cosim::Sample;
use fmi_import::Fmu;
use quadrotor_plant::{FaultEvent, FaultKind, MotorModel, PlantKind};

schema! {
/// The sweep, as written.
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
}

campaign_file! {
/// A total-loss campaign file.
pub struct TotalLossFile {
    /// Simulated time per run, s [default: the base's].
    #[serde(default)]
    pub duration: Option<f64>,
    /// The sweep.
    pub sweep: TotalLossSweep,
}
}

/// How the loss is detected in one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum LossDetection {
    /// From the measured rotor speeds (allocation 1).
    Speeds,
    /// `k_ext` handed over this many seconds late (allocation 2).
    Delayed(f64),
}

/// One run's settings and measures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// Fraction of the steps with the FMU's `saturated` output true (a rotor speed limit hit
    /// or an axis given up).
    pub saturated_fraction: f64,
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
    saturation: Saturation,
}

impl Meter {
    fn add(&mut self, s: &Sample) {
        self.saturation.add(s);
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

/// The header of a total-loss `runs.csv` (the field names of [`TotalLossRow`]).
pub const TOTAL_LOSS_HEADER: &str = "rotor,fault_time,detection,motor_time_constant,yaw_damping,outer_loop,plant,outcome,detection_time,altitude_error,max_excursion,late_excursion,max_spin,final_spin,commands_in_range,pass,saturated_fraction";

/// The settings of one run, in sweep order.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Combo {
    rotor: usize,
    fault_time: f64,
    detection: LossDetection,
    motor_time_constant: f64,
    yaw_damping: f64,
    outer_loop: i64,
    plant: PlantKind,
}

/// A loaded, validated total-loss campaign.
#[derive(Debug, Clone)]
pub struct TotalLoss {
    /// As written (with `--plant` applied to `sweep.plants`).
    pub file: TotalLossFile,
    /// The base scenario, duration already the campaign's.
    pub base: Scenario,
    detections: Vec<LossDetection>,
    /// Fingerprint of the definition (file and base scenario).
    pub hash: String,
}

impl TotalLoss {
    /// Validates `file` (read from `path`, which resolves `base` and names errors); a plant
    /// override replaces `sweep.plants`.
    pub(crate) fn new(
        mut file: TotalLossFile,
        path: &Path,
        plant_override: Option<PlantKind>,
    ) -> Result<TotalLoss, CampaignError> {
        let bad = field_errors(path);
        let mut base = load_base(path, &file.base, &bad)?;
        if let Some(d) = file.duration {
            base.steps = step_count(d, base.file.step).map_err(|(_, m)| bad("duration", m))?;
            base.file.duration = d;
        }
        if let Some(p) = plant_override {
            file.sweep.plants = vec![p];
        }
        let s = &file.sweep;
        require_fields!(s, &bad;
            rotors, fault_times, motor_time_constant, yaw_damping, outer_loop, plants)?;
        if s.detection_delay.is_empty() && !s.speed_detection {
            return Err(bad(
                "sweep.detection_delay",
                "is empty and speed_detection is false: give a delay or set speed_detection = true"
                    .into(),
            ));
        }
        let check = SweepCheck {
            bad: &bad,
            indexed: false,
        };
        let rotor_ok = |r: usize| (1..=4).contains(&r) || r == 13 || r == 24;
        let rotor_allowed = ": allowed 1..=4, or 13 / 24 (an opposing pair)";
        check.each("rotors", &s.rotors, rotor_ok, rotor_allowed)?;
        let duration = base.file.duration;
        let in_run = |t: f64| t.is_finite() && (0.0..=duration).contains(&t);
        let in_run_allowed = format!(" s: allowed [0, duration = {duration}] s");
        check.each("fault_times", &s.fault_times, in_run, &in_run_allowed)?;
        check.each(
            "detection_delay",
            &s.detection_delay,
            in_run,
            &in_run_allowed,
        )?;
        let taus = &s.motor_time_constant;
        let tau_ok = |t: f64| t.is_finite() && (0.0..=10.0).contains(&t);
        check.each(
            "motor_time_constant",
            taus,
            tau_ok,
            " s: allowed [0, 10] s (0 = ideal motors)",
        )?;
        let damping_ok = |g: f64| g.is_finite() && (0.0..=1.0).contains(&g);
        check.each(
            "yaw_damping",
            &s.yaw_damping,
            damping_ok,
            " N·m·s: allowed [0, 1] N·m·s",
        )?;
        let outer_ok = |o: i64| (0..=1).contains(&o);
        check.each("outer_loop", &s.outer_loop, outer_ok, ": allowed 0, 1")?;
        let mut detections: Vec<LossDetection> = s
            .detection_delay
            .iter()
            .map(|&d| LossDetection::Delayed(d))
            .collect();
        if s.speed_detection {
            detections.insert(0, LossDetection::Speeds);
        }
        let definition = serde_json::json!({ "campaign": &file, "base": &base.file });
        Ok(TotalLoss {
            hash: fingerprint(&definition),
            file,
            base,
            detections,
        })
    }

    /// Number of runs (the product of the dimension sizes).
    pub fn len(&self) -> usize {
        let s = &self.file.sweep;
        s.rotors.len()
            * s.fault_times.len()
            * self.detections.len()
            * s.motor_time_constant.len()
            * s.yaw_damping.len()
            * s.outer_loop.len()
            * s.plants.len()
    }

    /// Whether the campaign has no run (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Run `index` in sweep order: the plant varies fastest, then outer loop, yaw damping,
    /// motor lag, detection, fault time, rotor.
    fn combo(&self, index: usize) -> Combo {
        let s = &self.file.sweep;
        let mut digits = IndexDigits(index);
        let mut take = |n: usize| digits.take(n);
        let plant = s.plants[take(s.plants.len())];
        let outer_loop = s.outer_loop[take(s.outer_loop.len())];
        let yaw_damping = s.yaw_damping[take(s.yaw_damping.len())];
        let motor_time_constant = s.motor_time_constant[take(s.motor_time_constant.len())];
        let detection = self.detections[take(self.detections.len())];
        let fault_time = s.fault_times[take(s.fault_times.len())];
        let rotor = s.rotors[take(s.rotors.len())];
        Combo {
            rotor,
            fault_time,
            detection,
            motor_time_constant,
            yaw_damping,
            outer_loop,
            plant,
        }
    }

    /// The scenario of one run: the base with the run's loss, motors, yaw damping, outer loop
    /// and detection.
    fn scenario(&self, c: &Combo) -> Scenario {
        let mut sc = self.base.clone();
        let lost: Vec<usize> = if c.rotor > 4 {
            vec![c.rotor / 10, c.rotor % 10]
        } else {
            vec![c.rotor]
        };
        sc.file.plant.faults = lost
            .iter()
            .map(|&r| FaultEvent {
                time: c.fault_time,
                rotor: r,
                kind: FaultKind::Loss,
                level: None,
            })
            .collect();
        sc.file.plant.yaw_damping = c.yaw_damping;
        sc.file.plant.motor = if c.motor_time_constant > 0.0 {
            MotorModel::FirstOrder {
                time_constant: c.motor_time_constant,
                time_constant_down: None,
                slew_limit: None,
            }
        } else {
            MotorModel::Ideal
        };
        let params = &mut sc.file.parameters;
        params.insert("outer_loop".into(), StartValue::Integer(c.outer_loop));
        params.insert(
            "estimator.motor_time_constant".into(),
            StartValue::Real(c.motor_time_constant),
        );
        let (allocation, delay) = match c.detection {
            LossDetection::Speeds => (1, 0.0),
            LossDetection::Delayed(d) => (2, d),
        };
        params.insert("allocation".into(), StartValue::Integer(allocation));
        sc.file.k_ext_delay = delay;
        sc
    }

    /// Runs member `index` and measures it against the targets. Never fails: an error or a
    /// panic ends up in the row's outcome.
    pub fn run(&self, fmu: &Fmu, index: usize) -> TotalLossRow {
        let c = self.combo(index);
        let sc = self.scenario(&c);
        let mut meter = Meter {
            fault_time: c.fault_time,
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
            saturation: Saturation::default(),
        };
        let outcome = streamed_outcome(fmu, c.plant, &sc, &mut |x| meter.add(x));
        let pass = outcome == "completed"
            && meter.altitude_error <= 0.3
            && meter.max_excursion <= 2.0
            && meter.late_excursion <= 0.5
            && meter.in_range;
        TotalLossRow {
            rotor: c.rotor,
            fault_time: c.fault_time,
            detection: match c.detection {
                LossDetection::Speeds => "speeds".into(),
                LossDetection::Delayed(d) => format!("{d}"),
            },
            motor_time_constant: c.motor_time_constant,
            yaw_damping: c.yaw_damping,
            outer_loop: c.outer_loop,
            plant: c.plant.name().into(),
            outcome,
            detection_time: meter.detected.unwrap_or(f64::NAN),
            altitude_error: meter.altitude_error,
            max_excursion: meter.max_excursion,
            late_excursion: meter.late_excursion,
            max_spin: meter.max_spin,
            final_spin: meter.spin_sum / meter.spin_count.max(1) as f64,
            commands_in_range: meter.in_range,
            pass,
            saturated_fraction: meter.saturation.fraction(),
        }
    }
}
