//! Per-channel performance measures of a run.
//!
//! - The paper's step-response measures, computed from MATLAB's documented `stepinfo`
//!   definitions (`stepinfo(y, t, yfinal, yinit)` with `yfinal` = last sample, `yinit` = first
//!   sample, so a channel that starts at 0 gets exactly `stepinfo(y, t)`): with
//!   `ynorm = (y − yinit)/(yfinal − yinit)`, rise time is the time ynorm takes from 10 % to 90 %
//!   (the last upward crossing of 10 % before the first time it reaches 90 %), overshoot is
//!   `100·max(0, max ynorm − 1)` %, settling time is the time after which
//!   `|y − yfinal| ≤ 2 %·|yfinal − yinit|` for good. Crossing times are linearly interpolated
//!   between samples. These are meaningful for step references only; for the sinusoids of the
//!   paper's Tables 2–3 they are reported because the paper reports them.
//! - Tracking measures that mean something for any reference: RMS error, peak |error| as a
//!   percentage of the reference's scale (sine amplitude, step height), and the last time
//!   |error| exceeds 2 % of that scale.

use serde::Serialize;

use cosim::scenario::{PaperTable, Scenario, CHANNELS};
use cosim::{Outcome, RunRecord};

/// The paper's reported values, per channel z, φ, θ, ψ: (rise time s, overshoot %, settling s).
/// Used ONLY for the column labelled as the paper's.
pub fn paper_values(table: PaperTable) -> [(f64, f64, f64); 4] {
    match table {
        // Table 2 (no failure): roll, pitch, yaw, altitude rows, reordered to z, φ, θ, ψ.
        PaperTable::Table2 => [
            (1.818, 2.2, 0.25),
            (1.828, 0.503, 0.0),
            (1.828, 0.503, 0.0),
            (1.829, 0.505, 0.0),
        ],
        // Table 3 (rotor 4 at 60 % loss).
        PaperTable::Table3 => [
            (1.829, 4.80, 0.64),
            (1.829, 5.70, 0.65),
            (1.807, 5.72, 0.60),
            (1.830, 15.2, 1.08),
        ],
    }
}

/// Step-response characteristics as MATLAB's `stepinfo` defines them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepInfo {
    /// 10 %→90 % rise time, s (`None` if the response never reaches 90 %).
    pub rise_time: Option<f64>,
    /// Overshoot, % of |yfinal − yinit|.
    pub overshoot: f64,
    /// 2 % settling time, s from the first sample (`None` if it never settles).
    pub settling_time: Option<f64>,
    /// The `yinit` used.
    pub y_init: f64,
    /// The `yfinal` used.
    pub y_final: f64,
}

/// Time at which the line through (t0, a0), (t1, a1) reaches `level`.
fn cross(t0: f64, a0: f64, t1: f64, a1: f64, level: f64) -> f64 {
    if a1 == a0 {
        t1
    } else {
        t0 + (level - a0) * (t1 - t0) / (a1 - a0)
    }
}

/// `stepinfo(y, t, y_final, y_init)` with settling threshold `threshold` (0.02 for 2 %) and
/// rise limits 10 %/90 %. `None` when the inputs do not define a step (fewer than two samples,
/// lengths differ, or `y_final == y_init`).
pub fn stepinfo(
    t: &[f64],
    y: &[f64],
    y_init: f64,
    y_final: f64,
    threshold: f64,
) -> Option<StepInfo> {
    let n = t.len();
    let span = y_final - y_init;
    if n < 2 || y.len() != n || span == 0.0 || !span.is_finite() {
        return None;
    }
    let norm: Vec<f64> = y.iter().map(|v| (v - y_init) / span).collect();

    let rise_time = norm.iter().position(|&v| v >= 0.9).map(|ih| {
        let t_high = if ih == 0 {
            t[0]
        } else {
            cross(t[ih - 1], norm[ih - 1], t[ih], norm[ih], 0.9)
        };
        // Last sample below 10 % before reaching 90 %: the rise starts there (an initial dip
        // or a response going the wrong way first does not count as rising).
        let t_low = match norm[..=ih].iter().rposition(|&v| v < 0.1) {
            None => t[0],
            Some(il) => cross(t[il], norm[il], t[il + 1], norm[il + 1], 0.1),
        };
        t_high - t_low
    });

    let peak = norm.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let overshoot = 100.0 * (peak - 1.0).max(0.0);

    let band = threshold * span.abs();
    let err: Vec<f64> = y.iter().map(|v| (v - y_final).abs()).collect();
    let settling_time = match err.iter().rposition(|&e| e > band) {
        None => Some(0.0),
        Some(i) if i + 1 < n => Some(cross(t[i], err[i], t[i + 1], err[i + 1], band) - t[0]),
        // Still outside the band at the last sample: it never settles within the record.
        Some(_) => None,
    };
    Some(StepInfo {
        rise_time,
        overshoot,
        settling_time,
        y_init,
        y_final,
    })
}

/// Tracking measures of one channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tracking {
    /// RMS of the tracking error over the run (m or rad).
    pub rms_error: f64,
    /// Largest |error| (m or rad).
    pub peak_error: f64,
    /// Largest |error| as % of the reference scale (`None` for a constant reference).
    pub peak_error_pct: Option<f64>,
    /// Last time |error| exceeded 2 % of the reference scale, s (`None`: never, or constant
    /// reference).
    pub last_outside_2pct: Option<f64>,
    /// The scale used (sine amplitude, step height).
    pub scale: Option<f64>,
}

/// Tracking measures from errors `e` at times `t`, relative to `scale`.
pub fn tracking(t: &[f64], e: &[f64], scale: Option<f64>) -> Tracking {
    let n = e.len().max(1) as f64;
    let rms_error = (e.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
    let peak_error = e.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let peak_error_pct = scale.map(|s| 100.0 * peak_error / s);
    let last_outside_2pct =
        scale.and_then(|s| e.iter().rposition(|v| v.abs() > 0.02 * s).map(|i| t[i]));
    Tracking {
        rms_error,
        peak_error,
        peak_error_pct,
        last_outside_2pct,
        scale,
    }
}

/// Everything measured on one channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelMetrics {
    /// `z`, `phi`, `theta` or `psi`.
    pub channel: &'static str,
    /// `m` or `rad`.
    pub unit: &'static str,
    /// The reference, in words.
    pub reference: String,
    /// Whether the reference is a step (the stepinfo measures are meaningful).
    pub step_reference: bool,
    /// The paper's definitions applied to the response.
    pub stepinfo: Option<StepInfo>,
    /// Tracking measures.
    pub tracking: Tracking,
    /// The paper's values for this channel (rise s, overshoot %, settling s), if the scenario
    /// names a paper table.
    pub paper: Option<(f64, f64, f64)>,
}

/// A run's metrics, as written to metrics.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunMetrics {
    /// Scenario name.
    pub scenario: String,
    /// Scenario description.
    pub description: Option<String>,
    /// Plant used (`rapier` or `ode`).
    pub plant: String,
    /// `allocation` parameter set (None: the FMU's default).
    pub allocation: Option<i64>,
    /// The fault and the reading of it this run uses.
    pub fault_reading: String,
    /// How the run ended.
    pub outcome: Outcome,
    /// Simulated time covered, s.
    pub simulated_time: f64,
    /// Paper table compared with.
    pub paper_table: Option<PaperTable>,
    /// Per channel z, φ, θ, ψ.
    pub channels: Vec<ChannelMetrics>,
    /// Fraction of steps in which the FMU reported saturation.
    pub saturated_fraction: f64,
}

/// Response of channel `i` (z, φ, θ, ψ) at sample `s`.
pub fn response(s: &cosim::Sample, i: usize) -> f64 {
    if i == 0 {
        s.state.position[2]
    } else {
        s.state.euler[i - 1]
    }
}

/// Measures a run.
pub fn measure(scenario: &Scenario, plant: &str, record: &RunRecord) -> RunMetrics {
    let t: Vec<f64> = record.samples.iter().map(|s| s.t).collect();
    let mut channels = Vec::new();
    for (i, &channel) in CHANNELS.iter().enumerate() {
        let y: Vec<f64> = record.samples.iter().map(|s| response(s, i)).collect();
        let e: Vec<f64> = record
            .samples
            .iter()
            .zip(&y)
            .map(|(s, y)| {
                let d = y - s.reference[i];
                if i == 3 {
                    ftsta_control::wrap_to_pi(d)
                } else {
                    d
                }
            })
            .collect();
        let r = &scenario.references[i];
        let info = match (y.first(), y.last()) {
            (Some(&a), Some(&b)) => stepinfo(&t, &y, a, b, 0.02),
            _ => None,
        };
        channels.push(ChannelMetrics {
            channel,
            unit: if i == 0 { "m" } else { "rad" },
            reference: r.describe(),
            step_reference: r.is_step(),
            stepinfo: info,
            tracking: tracking(&t, &e, r.scale()),
            paper: scenario.file.paper_table.map(|p| paper_values(p)[i]),
        });
    }
    let n = record.samples.len().max(1) as f64;
    let saturated = record
        .samples
        .iter()
        .filter(|s| s.outputs.saturated)
        .count() as f64
        / n;
    RunMetrics {
        scenario: scenario.name.clone(),
        description: scenario.file.description.clone(),
        plant: plant.to_string(),
        allocation: scenario.allocation_override(),
        fault_reading: scenario.fault_reading(),
        outcome: record.outcome.clone(),
        simulated_time: record
            .samples
            .last()
            .map_or(0.0, |s| s.t + scenario.file.step),
        paper_table: scenario.file.paper_table,
        channels,
        saturated_fraction: saturated,
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) => format!("{x:.digits$}"),
        None => "—".into(),
    }
}

impl RunMetrics {
    /// The metrics as a Markdown document.
    pub fn to_markdown(&self) -> String {
        let mut md = String::new();
        md.push_str(&format!("# {}\n\n", self.scenario));
        if let Some(d) = &self.description {
            md.push_str(&format!("{d}\n\n"));
        }
        md.push_str(&format!("- plant: `{}`\n", self.plant));
        md.push_str(&format!(
            "- allocation: {}\n",
            match self.allocation {
                Some(0) => "0 (nominal, fault-unaware)".to_string(),
                Some(1) => "1 (estimated from commanded vs measured rotor speed)".to_string(),
                Some(2) => "2 (k_ext = the plant's true effectiveness)".to_string(),
                Some(k) => k.to_string(),
                None => "the FMU's default".to_string(),
            }
        ));
        md.push_str(&format!("- fault reading: {}\n", self.fault_reading));
        md.push_str(&format!(
            "- outcome: {}\n",
            match &self.outcome {
                Outcome::Completed => format!("completed ({:.3} s)", self.simulated_time),
                Outcome::Crashed { time, reason } =>
                    format!("**crashed at {time:.3} s**: {reason}"),
            }
        ));
        md.push_str(&format!(
            "- rotor saturation in {:.1} % of the steps\n\n",
            100.0 * self.saturated_fraction
        ));

        md.push_str("## Tracking (meaningful for any reference)\n\n");
        md.push_str(
            "| channel | reference | RMS error | peak \\|error\\| | peak \\|error\\| (% of amplitude) | last \\|error\\| > 2 % of amplitude (s) |\n",
        );
        md.push_str("| --- | --- | --- | --- | --- | --- |\n");
        for c in &self.channels {
            let tr = &c.tracking;
            md.push_str(&format!(
                "| {} | {} | {:.3e} {} | {:.3e} {} | {} | {} |\n",
                c.channel,
                c.reference,
                tr.rms_error,
                c.unit,
                tr.peak_error,
                c.unit,
                opt(tr.peak_error_pct, 3),
                match (tr.scale, tr.last_outside_2pct) {
                    (None, _) => "—".into(),
                    (Some(_), None) => "never".into(),
                    (Some(_), Some(t)) => format!("{t:.3}"),
                }
            ));
        }

        md.push_str("\n## The paper's definitions (MATLAB stepinfo: rise 10–90 %, overshoot, 2 % settling)\n\n");
        if self.channels.iter().all(|c| !c.step_reference) {
            md.push_str(
                "These references are not steps: stepinfo is applied to the response as the paper \
                 did (yinit = first sample, yfinal = last sample), which measures where the \
                 sinusoid happens to end rather than tracking quality — see the tracking table.\n\n",
            );
        }
        let paper_label = match self.paper_table {
            Some(PaperTable::Table2) => "paper, Table 2",
            Some(PaperTable::Table3) => "paper, Table 3",
            None => "paper",
        };
        md.push_str(&format!(
            "| channel | rise (s) | overshoot (%) | settling (s) | {paper_label}: rise (s) | {paper_label}: overshoot (%) | {paper_label}: settling (s) |\n"
        ));
        md.push_str("| --- | --- | --- | --- | --- | --- | --- |\n");
        for c in &self.channels {
            let (r, o, s) = match &c.stepinfo {
                Some(si) => (
                    opt(si.rise_time, 3),
                    format!("{:.3}", si.overshoot),
                    opt(si.settling_time, 3),
                ),
                None => ("—".into(), "—".into(), "—".into()),
            };
            let (pr, po, ps) = match c.paper {
                Some((a, b, c)) => (format!("{a}"), format!("{b}"), format!("{c}")),
                None => ("—".into(), "—".into(), "—".into()),
            };
            md.push_str(&format!(
                "| {} | {r} | {o} | {s} | {pr} | {po} | {ps} |\n",
                c.channel
            ));
        }
        md
    }
}
