//! The reports of every campaign kind, written from the rows as read back from runs.csv (so a
//! run and a merge of its shards report alike): a sweep's `envelope.md` (a Monte Carlo sweep's
//! statistics) and heat maps ([`heatmap`]), a total-loss campaign's `envelope.md`
//! ([`total_loss`]), a detection campaign's `detection.md` ([`detection`]).

use std::collections::BTreeMap;
use std::path::Path;

use super::manifest::Details;
use super::spec::SweepDetails;
use super::{for_each_row, read_rows, CampaignError, Manifest, RunRow};
use cosim::contract::Allocation;
use cosim::files::write_atomic;
use cosim::scenario::CHANNELS;

mod detection;
mod heatmap;
mod total_loss;
mod vehicles;

pub use heatmap::heat_maps;

/// The variant of a row: every swept dimension except kind, allocation, rotor and loss.
pub(super) fn variant_key(r: &RunRow) -> String {
    format!(
        "fault at {} s, mass ×{}, inertia ×{}, noise #{}, gains #{}{}",
        r.fault_time,
        r.mass_scale,
        r.inertia_scale,
        r.noise,
        r.gains,
        r.motor_tau
            .map_or(String::new(), |t| format!(", motors τ = {} ms", t * 1e3))
    )
}

/// Distinct values in order of first appearance.
pub(super) fn distinct<T: PartialEq + Clone>(items: impl Iterator<Item = T>) -> Vec<T> {
    let mut out: Vec<T> = Vec::new();
    for x in items {
        if !out.contains(&x) {
            out.push(x);
        }
    }
    out
}

fn mode_name(a: Allocation) -> &'static str {
    match a {
        Allocation::Nominal => "0 (nominal, fault-unaware)",
        Allocation::Estimated => "1 (estimated, eqs. (30)–(33))",
        Allocation::External => "2 (k_ext = true effectiveness)",
    }
}

/// Largest loss L of the grid such that `ok` holds at every level ≤ L (None if not at the
/// lowest level); rows must be one rotor's, any order.
pub(super) fn contiguous_max(rows: &[&RunRow], ok: impl Fn(&RunRow) -> bool) -> Option<f64> {
    let mut sorted: Vec<&&RunRow> = rows.iter().collect();
    sorted.sort_by(|a, b| a.loss_pct.total_cmp(&b.loss_pct));
    let mut best = None;
    for r in sorted {
        if ok(r) {
            best = Some(r.loss_pct);
        } else {
            break;
        }
    }
    best
}

/// The largest grid level at which every row of that level and of every lower level passes
/// `ok` (`None`: not even the lowest).
pub(super) fn all_pass_up_to(rows: &[&RunRow], ok: impl Fn(&RunRow) -> bool) -> Option<f64> {
    let mut levels: Vec<f64> = distinct(rows.iter().map(|r| r.loss_pct));
    levels.sort_by(f64::total_cmp);
    let mut best = None;
    for l in levels {
        if rows.iter().filter(|r| r.loss_pct == l).all(|r| ok(r)) {
            best = Some(l);
        } else {
            break;
        }
    }
    best
}

/// The table of why runs ended early (first 80 characters of the reason, with its count), so a
/// crash wave is not mistaken for a tracking problem; nothing when every run survived.
pub(super) fn early_end_reasons(md: &mut String, rows: &[RunRow]) {
    let mut reasons: BTreeMap<String, usize> = BTreeMap::new();
    for r in rows.iter().filter(|r| !r.survived()) {
        let short: String = r.reason.chars().take(80).collect();
        *reasons.entry(short).or_default() += 1;
    }
    if !reasons.is_empty() {
        md.push_str("Runs that ended early, by reason:\n\n| reason | runs |\n| --- | --- |\n");
        for (reason, n) in reasons {
            md.push_str(&format!("| {} | {n} |\n", reason.replace('|', "\\|")));
        }
        md.push('\n');
    }
}

/// With the motor time constant swept: per time constant, fault kind and allocation, the
/// largest loss that every variant (rotor, mismatch, noise, ...) survives and keeps tracking.
fn motor_summary(md: &mut String, rows: &[RunRow]) {
    let mut taus: Vec<f64> = distinct(rows.iter().filter_map(|r| r.motor_tau));
    if taus.is_empty() {
        return;
    }
    taus.sort_by(f64::total_cmp);
    md.push_str(
        "## Per motor time constant, over every rotor and variant\n\n\
         Largest loss (%) that every run of that level and of every lower level survived (no \
         crash) and kept tracking.\n\n\
         | motor τ (ms) | fault kind | allocation | runs | survived by all up to | tracking kept by all up to | saturated, % of steps (mean / max) |\n\
         | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for tau in taus {
        let at: Vec<&RunRow> = rows.iter().filter(|r| r.motor_tau == Some(tau)).collect();
        for (kind, alloc) in distinct(at.iter().map(|r| (r.kind, r.allocation))) {
            let cell: Vec<&RunRow> = at
                .iter()
                .copied()
                .filter(|r| r.kind == kind && r.allocation == alloc)
                .collect();
            md.push_str(&format!(
                "| {} | {kind} | {} | {} | {} | {} | {} |\n",
                tau * 1e3,
                mode_name(alloc),
                cell.len(),
                pct(all_pass_up_to(&cell, |r| r.survived())),
                pct(all_pass_up_to(&cell, |r| r.tracking_kept)),
                saturation(cell.iter().map(|r| r.saturated_fraction())),
            ));
        }
    }
    md.push('\n');
}

/// Mean and largest of per-run fractions, in % of steps: `12.3 / 98.0` (`—` without runs).
pub(super) fn saturation(fractions: impl Iterator<Item = f64>) -> String {
    let (mut n, mut sum, mut max) = (0usize, 0.0, 0.0f64);
    for f in fractions {
        n += 1;
        sum += f;
        max = max.max(f);
    }
    if n == 0 {
        return "—".into();
    }
    format!("{:.1} / {:.1}", 100.0 * sum / n as f64, 100.0 * max)
}

pub(super) fn pct(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| format!("{x}"))
}

/// The campaign report (Markdown) from its rows, sorted by run index.
pub fn report(m: &Manifest, d: &SweepDetails, rows: &[RunRow]) -> String {
    let t = &d.tolerance;
    let l = &d.limits;
    let mut md = format!("# Fault envelope: {}\n\n", m.name);
    if let Some(d) = &m.description {
        md.push_str(&format!("{d}\n\n"));
    }
    let survived = rows.iter().filter(|r| r.survived()).count();
    let kept = rows.iter().filter(|r| r.tracking_kept).count();
    md.push_str(&format!(
        "- {} runs on the `{}` plant, {} s each at a {} s step; {} survived, {} kept tracking; \
         saturated (a rotor speed limit hit or an axis given up) in {} % of the steps (mean / max \
         over the runs).\n",
        rows.len(),
        d.plant,
        d.duration,
        d.step,
        survived,
        kept,
        saturation(rows.iter().map(|r| r.saturated_fraction()))
    ));
    md.push_str(&format!(
        "- References: z {}; φ {}; θ {}; ψ {}.\n",
        d.references.first().map_or("", String::as_str),
        d.references.get(1).map_or("", String::as_str),
        d.references.get(2).map_or("", String::as_str),
        d.references.get(3).map_or("", String::as_str),
    ));
    md.push_str(&format!(
        "- **Tracking kept** means: the run lasted its whole duration (no ground contact, no \
         non-finite state, no FMU error) and, from {} s after the fault to the end, \
         |error| ≤ {} m on z and ≤ {} / {} / {} rad on φ / θ / ψ at every communication point \
         (ψ error wrapped to (−π, π]).\n",
        d.transient, t.z, t.phi, t.theta, t.psi
    ));
    md.push_str(&format!(
        "- Physical limit at hover (analytic): T/W = {:.4}, so one rotor needs k ≥ 1/(T/W) = \
         {:.4}: **loss ≤ {:.2} %**.\n",
        l.thrust_to_weight, l.hover_min_effectiveness, l.hover_max_loss_pct
    ));
    md.push_str(
        "- Physical limit along these references (max over the trajectory of the rotor's \
         required effective thrust over Ω_max², perfect tracking):",
    );
    for r in 0..4 {
        md.push_str(&format!(
            " rotor {}: k ≥ {:.4}, loss ≤ **{:.2} %** (worst at t = {:.3} s);",
            r + 1,
            l.trajectory_min_effectiveness[r],
            l.trajectory_max_loss_pct[r],
            l.trajectory_worst_time[r]
        ));
    }
    md.pop();
    md.push_str(if l.healthy_rotors_feasible {
        ".\n\n"
    } else {
        ". (The healthy rotors' needs leave [0, Ω_max²] somewhere along the trajectory: \
         these limits are not reachable.)\n\n"
    });

    motor_summary(&mut md, rows);

    let variants = distinct(rows.iter().map(variant_key));
    for v in &variants {
        let vrows: Vec<&RunRow> = rows.iter().filter(|r| &variant_key(r) == v).collect();
        if variants.len() > 1 {
            md.push_str(&format!("## {v}\n\n"));
        }
        let rotors = {
            let mut r = distinct(vrows.iter().map(|r| r.rotor));
            r.sort();
            r
        };
        md.push_str(
            "Largest loss (%) with tracking kept at that level and every lower one of the grid; \
             in brackets the largest loss survived the same way (no crash). —: not even the \
             lowest level.\n\n",
        );
        md.push_str("| fault kind | allocation |");
        for r in &rotors {
            md.push_str(&format!(" rotor {r} |"));
        }
        md.push_str(
            " limit along the trajectory (%) | saturated, % of steps (mean / max) |\n| --- | --- |",
        );
        for _ in &rotors {
            md.push_str(" --- |");
        }
        md.push_str(" --- | --- |\n");
        for (kind, alloc) in distinct(vrows.iter().map(|r| (r.kind, r.allocation))) {
            md.push_str(&format!("| {kind} | {} |", mode_name(alloc)));
            let mut limit_cells = Vec::new();
            for &rotor in &rotors {
                let cell: Vec<&RunRow> = vrows
                    .iter()
                    .copied()
                    .filter(|r| r.kind == kind && r.allocation == alloc && r.rotor == rotor)
                    .collect();
                let k = contiguous_max(&cell, |r| r.tracking_kept);
                let s = contiguous_max(&cell, |r| r.survived());
                md.push_str(&format!(" {} ({}) |", pct(k), pct(s)));
                limit_cells.push(format!("{:.1}", l.trajectory_max_loss_pct[rotor - 1]));
            }
            let row_runs = vrows
                .iter()
                .filter(|r| r.kind == kind && r.allocation == alloc);
            md.push_str(&format!(
                " {} | {} |\n",
                limit_cells.join(" / "),
                saturation(row_runs.map(|r| r.saturated_fraction()))
            ));
        }
        md.push('\n');
    }

    early_end_reasons(&mut md, rows);
    md.push_str(&format!(
        "Per-run figures (peak and RMS error per channel after the transient, settling, time \
         saturated, largest rotor speed) are in `runs.csv`; heat maps `heatmap-*.png` show, per \
         fault kind and allocation mode, the worst channel's peak |error| over its tolerance \
         ({}), crashes marked ×.\n",
        CHANNELS.join(", ")
    ));
    md
}

/// envelope.md and the heat maps, from the rows as read back from `csv` (exactly as written, so
/// a sweep and a merge of its shards report alike). A Monte Carlo campaign gets its statistics
/// instead, computed while the rows stream past, so its memory does not grow with its size.
pub(crate) fn write_report(out: &Path, m: &Manifest, csv: &Path) -> Result<(), CampaignError> {
    let (name, md) = match &m.details {
        Details::Sweep(d) if d.monte_carlo.is_some() => {
            ("envelope.md", monte_carlo_report(m, d, csv)?)
        }
        Details::Sweep(d) if d.vehicles.is_some() => {
            // The heat maps' rotor × loss grid holds one vehicle; the tables say it per vehicle.
            ("envelope.md", vehicles::report(m, d, &read_rows(csv)?))
        }
        Details::Sweep(d) => {
            let rows = read_rows(csv)?;
            heat_maps(out, d, &rows).map_err(CampaignError)?;
            ("envelope.md", report(m, d, &rows))
        }
        Details::TotalLoss { total_loss } => (
            "envelope.md",
            total_loss::report(total_loss, &read_kind_rows(csv)?),
        ),
        Details::Detection { detection } => (
            "detection.md",
            detection::report(detection, &read_kind_rows(csv)?),
        ),
    };
    write_atomic(&out.join(name), md.as_bytes()).map_err(|e| CampaignError(e.to_string()))
}

/// The rows of a total-loss or detection runs.csv.
fn read_kind_rows<R: serde::de::DeserializeOwned>(csv: &Path) -> Result<Vec<R>, CampaignError> {
    let mut r = csv::Reader::from_path(csv)
        .map_err(|e| CampaignError(format!("{}: {e}", csv.display())))?;
    r.deserialize()
        .enumerate()
        .map(|(i, row)| {
            row.map_err(|e| CampaignError(format!("{} row {}: {e}", csv.display(), i + 2)))
        })
        .collect()
}

/// Per (fault kind, allocation, rotor, loss) of a Monte Carlo campaign.
#[derive(Default)]
struct Stats {
    runs: usize,
    survived: usize,
    kept: usize,
    /// Worst channel's peak |error| over its tolerance: sum over survived runs, and the max.
    ratio_sum: f64,
    ratio_max: f64,
    peak_max: [f64; 4],
    mass: (f64, f64),
    inertia: (f64, f64),
    /// Fraction of steps saturated: sum over the runs, and the max.
    saturated_sum: f64,
    saturated_max: f64,
}

/// envelope.md of a Monte Carlo campaign: survival, tracking kept and the spread of the worst
/// peak error per grid point, streamed from runs.csv.
fn monte_carlo_report(m: &Manifest, d: &SweepDetails, csv: &Path) -> Result<String, CampaignError> {
    let tol = d.tolerance.as_array();
    let mut groups: BTreeMap<(String, i64, usize, u64), Stats> = BTreeMap::new();
    let total = for_each_row(csv, |r| {
        let key = (
            r.kind.to_string(),
            r.allocation.code(),
            r.rotor,
            r.loss_pct.to_bits(),
        );
        let g = groups.entry(key).or_insert_with(|| Stats {
            mass: (f64::INFINITY, f64::NEG_INFINITY),
            inertia: (f64::INFINITY, f64::NEG_INFINITY),
            ..Stats::default()
        });
        g.runs += 1;
        let sat = r.saturated_fraction();
        g.saturated_sum += sat;
        g.saturated_max = g.saturated_max.max(sat);
        g.mass = (g.mass.0.min(r.mass_scale), g.mass.1.max(r.mass_scale));
        g.inertia = (
            g.inertia.0.min(r.inertia_scale),
            g.inertia.1.max(r.inertia_scale),
        );
        if r.survived() {
            g.survived += 1;
            let peaks = r.peaks();
            let ratio = (0..4)
                .filter_map(|i| peaks[i].map(|p| p / tol[i]))
                .fold(0.0, f64::max);
            g.ratio_sum += ratio;
            g.ratio_max = g.ratio_max.max(ratio);
            for (m, p) in g.peak_max.iter_mut().zip(peaks) {
                *m = m.max(p.unwrap_or(0.0));
            }
        }
        g.kept += r.tracking_kept as usize;
    })?;
    let mc = d.monte_carlo.expect("a Monte Carlo manifest");
    let mut md = format!("# Monte Carlo: {}\n\n", m.name);
    if let Some(d) = &m.description {
        md.push_str(&format!("{d}\n\n"));
    }
    md.push_str(&format!(
        "- {total} runs on the `{}` plant, {} s each at a {} s step: {} draws per grid point (own sensor-noise seed each; mass scale {}, inertia scale {}).\n",
        d.plant,
        d.duration,
        d.step,
        mc.draws,
        mc.mass_scale.map_or("from the grid".into(), |[a, b]| format!("uniform in [{a}, {b}]")),
        mc.inertia_scale.map_or("from the grid".into(), |[a, b]| format!("uniform in [{a}, {b}]")),
    ));
    md.push_str(&format!(
        "- Tracking kept: survived and |error| within {} m / {} / {} / {} rad (z / φ / θ / ψ) from {} s after the fault on. Ratio: the worst channel's peak |error| over its tolerance (survived runs).\n\n",
        d.tolerance.z, d.tolerance.phi, d.tolerance.theta, d.tolerance.psi, d.transient
    ));
    md.push_str("| kind | allocation | rotor | loss % | runs | survived | kept | mean ratio | max ratio | max peak z (m) | φ (rad) | θ (rad) | ψ (rad) | mass drawn | inertia drawn | saturated, % of steps (mean / max) |\n");
    md.push_str("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for ((kind, alloc, rotor, loss), g) in &groups {
        let mean = if g.survived > 0 {
            g.ratio_sum / g.survived as f64
        } else {
            f64::NAN
        };
        md.push_str(&format!(
            "| {kind} | {alloc} | {rotor} | {} | {} | {} | {} | {:.3} | {:.3} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | [{:.3}, {:.3}] | [{:.3}, {:.3}] | {:.1} / {:.1} |\n",
            f64::from_bits(*loss),
            g.runs,
            g.survived,
            g.kept,
            mean,
            g.ratio_max,
            g.peak_max[0],
            g.peak_max[1],
            g.peak_max[2],
            g.peak_max[3],
            g.mass.0,
            g.mass.1,
            g.inertia.0,
            g.inertia.1,
            100.0 * g.saturated_sum / g.runs as f64,
            100.0 * g.saturated_max,
        ));
    }
    Ok(md)
}
