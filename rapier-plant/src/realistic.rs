//! The realistic profile's targets (see `docs/results-realistic.md`): the figures of a run that
//! the targets are stated in, the variants of a scenario they compare with, and the report that
//! `rapier-plant paper` prints.
//!
//! Targets, on `realistic-fault` (allocation 1):
//! - peak |error| over the whole run below the paper's Table 3 figure on every channel, and
//!   below 1 % of the amplitude on every channel after 2 s;
//! - no rotor command at 0 or Ω_max after the first 0.5 s, and saturation (a rotor limit or an
//!   axis given up) reported in under 1 % of the steps after it; the rotor commands' total variation
//!   (Σ|Δω_cmd| per second) at most 3× that of the same run without measurement noise;
//! - with 50 ms motors (plant and controller): no crash, every channel below 2 % after 2 s.

use serde::Serialize;

use crate::metrics::{paper_values, response};
use cosim::scenario::{PaperTable, Scenario, CHANNELS};
use cosim::{Outcome, RunRecord};

/// Time after which the "settled" peak error is taken, s.
pub const SETTLED_AFTER: f64 = 2.0;
/// Time after which a rotor command at a limit counts as clipping, s.
pub const CLIP_FREE_AFTER: f64 = 0.5;
/// Settled peak error allowed on `realistic-fault`, % of the amplitude.
pub const SETTLED_TARGET_PCT: f64 = 1.0;
/// Settled peak error allowed with 50 ms motors, % of the amplitude.
pub const SLOW_MOTOR_TARGET_PCT: f64 = 2.0;
/// Steps with saturation reported after [`CLIP_FREE_AFTER`] allowed, %.
pub const SATURATED_TARGET_PCT: f64 = 1.0;
/// Largest ratio of the commands' total variation with and without noise.
pub const VARIATION_RATIO_TARGET: f64 = 3.0;
/// Motor time constant of the slow-motor variant, s.
pub const SLOW_MOTOR_TIME_CONSTANT: f64 = 0.05;

/// The figures the targets are stated in, for one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RealisticFigures {
    /// Peak |error| over the whole run, % of each channel's amplitude (z, φ, θ, ψ).
    pub peak_pct: [f64; 4],
    /// Peak |error| from [`SETTLED_AFTER`] on, %.
    pub settled_pct: [f64; 4],
    /// Total variation of the rotor commands, Σ_i Σ_rotors |ω_cmd(t_i) − ω_cmd(t_i−1)| over the
    /// run, divided by its duration, rad/s per s.
    pub command_variation: f64,
    /// Samples from [`CLIP_FREE_AFTER`] on with a rotor command at 0 or Ω_max.
    pub clipped_samples: usize,
    /// Steps in which the controller reported saturation (a rotor limit or an axis given up),
    /// % of all steps.
    pub saturated_pct: f64,
    /// The same from [`CLIP_FREE_AFTER`] on, % of those steps.
    pub saturated_after_pct: f64,
    /// Whether the run completed.
    pub completed: bool,
}

impl RealisticFigures {
    /// Figures of `record`, a run of `scenario`; `omega_max` is the controller's Ω_max (rad/s).
    pub fn of(scenario: &Scenario, record: &RunRecord, omega_max: f64) -> Self {
        let mut peak = [0.0f64; 4];
        let mut settled = [0.0f64; 4];
        let scale: [f64; 4] =
            std::array::from_fn(|i| scenario.references[i].scale().unwrap_or(1.0));
        let mut variation = 0.0;
        let mut clipped = 0;
        let (mut saturated, mut saturated_after, mut after) = (0usize, 0usize, 0usize);
        let mut last: Option<[f64; 4]> = None;
        for s in &record.samples {
            for i in 0..4 {
                let mut e = response(s, i) - s.reference[i];
                if i == 3 {
                    e = ftsta_control::wrap_to_pi(e);
                }
                let pct = 100.0 * e.abs() / scale[i];
                peak[i] = peak[i].max(pct);
                if s.t >= SETTLED_AFTER - 1e-9 {
                    settled[i] = settled[i].max(pct);
                }
            }
            let cmd = s.outputs.omega_cmd;
            if let Some(prev) = last {
                variation += cmd
                    .iter()
                    .zip(prev)
                    .map(|(a, b)| (a - b).abs())
                    .sum::<f64>();
            }
            last = Some(cmd);
            saturated += usize::from(s.outputs.saturated);
            if s.t >= CLIP_FREE_AFTER - 1e-9 {
                after += 1;
                saturated_after += usize::from(s.outputs.saturated);
            }
            // A command within 1e-9 rad/s of a limit is at it (the allocator clamps exactly).
            if s.t >= CLIP_FREE_AFTER - 1e-9
                && cmd.iter().any(|&w| w <= 1e-9 || w >= omega_max - 1e-9)
            {
                clipped += 1;
            }
        }
        let duration = record.samples.len() as f64 * scenario.file.step;
        RealisticFigures {
            peak_pct: peak,
            settled_pct: settled,
            command_variation: if duration > 0.0 {
                variation / duration
            } else {
                0.0
            },
            clipped_samples: clipped,
            saturated_pct: percent(saturated, record.samples.len()),
            saturated_after_pct: percent(saturated_after, after),
            completed: record.outcome == Outcome::Completed,
        }
    }
}

/// `part` of `whole` in %, 0 of nothing.
fn percent(part: usize, whole: usize) -> f64 {
    if whole == 0 {
        0.0
    } else {
        100.0 * part as f64 / whole as f64
    }
}

/// `scenario` without measurement noise (the reference for the total-variation target).
pub fn without_noise(scenario: &Scenario) -> Scenario {
    let mut s = scenario.clone();
    s.name = format!("{}-noise-free", scenario.name);
    s.file.plant.sensor_noise = Default::default();
    s
}

/// `scenario` with first-order motors of `time_constant` (s) in the plant and the same time
/// constant given to the controller (`estimator.motor_time_constant`).
pub fn with_motor_time_constant(scenario: &Scenario, time_constant: f64) -> Scenario {
    let mut s = scenario.clone();
    s.name = format!("{}-tau-{}ms", scenario.name, time_constant * 1e3);
    s.file.plant.motor = quadrotor_plant::MotorModel::FirstOrder {
        time_constant,
        time_constant_down: None,
        slew_limit: None,
    };
    s.file.parameters.insert(
        "estimator.motor_time_constant".into(),
        cosim::contract::StartValue::Real(time_constant),
    );
    s
}

/// The measured figures of the three runs the targets need.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RealisticReport {
    /// `realistic-fault` as written.
    pub fault: RealisticFigures,
    /// The same without noise.
    pub noise_free: RealisticFigures,
    /// The same with 50 ms motors.
    pub slow_motors: RealisticFigures,
}

/// One target: what, the measured figure, the bound, met or not.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TargetRow {
    /// What is measured.
    pub what: String,
    /// The figure.
    pub measured: f64,
    /// The bound (measured must be below it).
    pub bound: f64,
    /// measured < bound.
    pub met: bool,
}

impl RealisticReport {
    /// Each target with its measured figure.
    pub fn targets(&self) -> Vec<TargetRow> {
        let paper = paper_values(PaperTable::Table3);
        let mut rows = Vec::new();
        let mut push = |what: String, measured: f64, bound: f64| {
            rows.push(TargetRow {
                what,
                measured,
                bound,
                met: measured < bound,
            })
        };
        for (i, ch) in CHANNELS.iter().enumerate() {
            push(
                format!("{ch}: peak \\|e\\| whole run, % (bound: the paper's Table 3 overshoot)"),
                self.fault.peak_pct[i],
                paper[i].1,
            );
        }
        for (i, ch) in CHANNELS.iter().enumerate() {
            push(
                format!("{ch}: peak \\|e\\| after {SETTLED_AFTER} s, %"),
                self.fault.settled_pct[i],
                SETTLED_TARGET_PCT,
            );
        }
        push(
            format!("samples with a rotor command at 0 or Ω_max after {CLIP_FREE_AFTER} s"),
            self.fault.clipped_samples as f64,
            0.5,
        );
        push(
            format!("steps with saturation reported after {CLIP_FREE_AFTER} s, %"),
            self.fault.saturated_after_pct,
            SATURATED_TARGET_PCT,
        );
        push(
            "rotor-command total variation, noisy / noise-free".into(),
            self.fault.command_variation / self.noise_free.command_variation.max(1e-12),
            VARIATION_RATIO_TARGET,
        );
        push(
            format!(
                "{} ms motors: crashed (1) or completed (0)",
                SLOW_MOTOR_TIME_CONSTANT * 1e3
            ),
            if self.slow_motors.completed { 0.0 } else { 1.0 },
            0.5,
        );
        for (i, ch) in CHANNELS.iter().enumerate() {
            push(
                format!(
                    "{} ms motors, {ch}: peak \\|e\\| after {SETTLED_AFTER} s, %",
                    SLOW_MOTOR_TIME_CONSTANT * 1e3
                ),
                self.slow_motors.settled_pct[i],
                SLOW_MOTOR_TARGET_PCT,
            );
        }
        rows
    }

    /// The targets as a Markdown table.
    pub fn to_markdown(&self) -> String {
        let mut md = String::from(
            "# Realistic profile: targets on realistic-fault (allocation 1)\n\n\
             Peak |error| is in % of the reference amplitude; the paper's Table 3 column is its \
             overshoot, a different measure, used here only as the bound the target names.\n\n\
             | target | measured | bound | met |\n| --- | --- | --- | --- |\n",
        );
        for r in self.targets() {
            md.push_str(&format!(
                "| {} | {:.3} | {} | {} |\n",
                r.what,
                r.measured,
                r.bound,
                if r.met { "yes" } else { "NO" }
            ));
        }
        md.push_str(&format!(
            "\nTotal variation of the rotor commands: {:.0} rad/s per s with noise, {:.0} without.\n",
            self.fault.command_variation, self.noise_free.command_variation
        ));
        md.push_str(&format!(
            "\nSteps with saturation reported over the whole run: {:.1} % (realistic-fault), \
             {:.1} % without noise, {:.1} % with {} ms motors.\n",
            self.fault.saturated_pct,
            self.noise_free.saturated_pct,
            self.slow_motors.saturated_pct,
            SLOW_MOTOR_TIME_CONSTANT * 1e3
        ));
        md
    }
}
