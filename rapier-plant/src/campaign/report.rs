//! The campaign report `envelope.md` and the heat maps (loss × rotor, colour = worst peak error
//! over its tolerance, crashes marked, the physical limit of [`quadrotor_plant::envelope`]
//! drawn).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::OnceLock;

use plotters::prelude::*;

use super::{for_each_row, read_rows, CampaignError, Manifest, RunRow};
use cosim::contract::Allocation;
use cosim::files::{temp_sibling, write_atomic};
use cosim::scenario::CHANNELS;

/// The variant of a row: every swept dimension except kind, allocation, rotor and loss.
fn variant_key(r: &RunRow) -> String {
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
fn distinct<T: PartialEq + Clone>(items: impl Iterator<Item = T>) -> Vec<T> {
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
fn contiguous_max(rows: &[&RunRow], ok: impl Fn(&RunRow) -> bool) -> Option<f64> {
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
fn all_pass_up_to(rows: &[&RunRow], ok: impl Fn(&RunRow) -> bool) -> Option<f64> {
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
         | motor τ (ms) | fault kind | allocation | runs | survived by all up to | tracking kept by all up to |\n\
         | --- | --- | --- | --- | --- | --- |\n",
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
                "| {} | {kind} | {} | {} | {} | {} |\n",
                tau * 1e3,
                mode_name(alloc),
                cell.len(),
                pct(all_pass_up_to(&cell, |r| r.survived())),
                pct(all_pass_up_to(&cell, |r| r.tracking_kept)),
            ));
        }
    }
    md.push('\n');
}

fn pct(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| format!("{x}"))
}

/// The campaign report (Markdown) from its rows, sorted by run index.
pub fn report(m: &Manifest, rows: &[RunRow]) -> String {
    let t = &m.tolerance;
    let l = &m.limits;
    let mut md = format!("# Fault envelope: {}\n\n", m.name);
    if let Some(d) = &m.description {
        md.push_str(&format!("{d}\n\n"));
    }
    let survived = rows.iter().filter(|r| r.survived()).count();
    let kept = rows.iter().filter(|r| r.tracking_kept).count();
    md.push_str(&format!(
        "- {} runs on the `{}` plant, {} s each at a {} s step; {} survived, {} kept tracking.\n",
        rows.len(),
        m.plant,
        m.duration,
        m.step,
        survived,
        kept
    ));
    md.push_str(&format!(
        "- References: z {}; φ {}; θ {}; ψ {}.\n",
        m.references.first().map_or("", String::as_str),
        m.references.get(1).map_or("", String::as_str),
        m.references.get(2).map_or("", String::as_str),
        m.references.get(3).map_or("", String::as_str),
    ));
    md.push_str(&format!(
        "- **Tracking kept** means: the run lasted its whole duration (no ground contact, no \
         non-finite state, no FMU error) and, from {} s after the fault to the end, \
         |error| ≤ {} m on z and ≤ {} / {} / {} rad on φ / θ / ψ at every communication point \
         (ψ error wrapped to (−π, π]).\n",
        m.transient, t.z, t.phi, t.theta, t.psi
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
        md.push_str(" limit along the trajectory (%) |\n| --- | --- |");
        for _ in &rotors {
            md.push_str(" --- |");
        }
        md.push_str(" --- |\n");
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
            md.push_str(&format!(" {} |\n", limit_cells.join(" / ")));
        }
        md.push('\n');
    }

    // Why runs failed, so a crash wave is not mistaken for a tracking problem.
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
    md.push_str(&format!(
        "Per-run figures (peak and RMS error per channel after the transient, settling, time \
         saturated, largest rotor speed) are in `runs.csv`; heat maps `heatmap-*.png` show, per \
         fault kind and allocation mode, the worst channel's peak |error| over its tolerance \
         ({}), crashes marked ×.\n",
        CHANNELS.join(", ")
    ));
    md
}

const FONT: &str = "sans-serif";

fn register_font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(
                FONT,
                plotters::style::FontStyle::Normal,
                dejavu::sans::regular(),
            )
            .map_err(|_| "the embedded DejaVu Sans font could not be registered".to_string())
        })
        .clone()
}

/// Colour of a worst-peak/tolerance ratio: greens up to 1 (tracking kept), then yellow to red
/// at 10 and beyond, on a log scale.
fn ratio_colour(ratio: f64) -> RGBColor {
    let lerp = |a: (f64, f64, f64), b: (f64, f64, f64), s: f64| {
        let s = s.clamp(0.0, 1.0);
        RGBColor(
            (a.0 + (b.0 - a.0) * s) as u8,
            (a.1 + (b.1 - a.1) * s) as u8,
            (a.2 + (b.2 - a.2) * s) as u8,
        )
    };
    let x = ratio.max(1e-12).log10();
    if x <= 0.0 {
        // 0.01 → dark green, 1 → pale green.
        lerp((0.0, 100.0, 0.0), (190.0, 235.0, 160.0), (x + 2.0) / 2.0)
    } else {
        // 1 → yellow, 10 → red.
        lerp((250.0, 220.0, 40.0), (200.0, 20.0, 20.0), x)
    }
}

/// The heat maps, one per variant, fault kind and allocation mode.
pub fn heat_maps(out: &Path, m: &Manifest, rows: &[RunRow]) -> Result<(), String> {
    register_font()?;
    let tol = [
        m.tolerance.z,
        m.tolerance.phi,
        m.tolerance.theta,
        m.tolerance.psi,
    ];
    let variants = distinct(rows.iter().map(variant_key));
    for (vi, v) in variants.iter().enumerate() {
        let vrows: Vec<&RunRow> = rows.iter().filter(|r| &variant_key(r) == v).collect();
        for (kind, alloc) in distinct(vrows.iter().map(|r| (r.kind, r.allocation))) {
            let cells: Vec<&RunRow> = vrows
                .iter()
                .copied()
                .filter(|r| r.kind == kind && r.allocation == alloc)
                .collect();
            let suffix = if variants.len() > 1 {
                format!("-v{}", vi + 1)
            } else {
                String::new()
            };
            let path = out.join(format!("heatmap-{kind}-alloc{}{suffix}.png", alloc.code()));
            let caption = format!("{kind} fault, allocation {}", alloc.code());
            draw_heat_map(&path, &caption, v, &cells, &tol, m)
                .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
        }
    }
    Ok(())
}

fn draw_heat_map(
    path: &Path,
    caption: &str,
    variant: &str,
    cells: &[&RunRow],
    tol: &[f64; 4],
    m: &Manifest,
) -> Result<(), String> {
    let rotors = {
        let mut r = distinct(cells.iter().map(|r| r.rotor));
        r.sort();
        r
    };
    let mut levels = distinct(cells.iter().map(|r| r.loss_pct));
    levels.sort_by(f64::total_cmp);
    let half = if levels.len() > 1 {
        (levels[1] - levels[0]) / 2.0
    } else {
        2.5
    };
    let (lo, hi) = (levels[0] - half, levels[levels.len() - 1] + half);
    let tmp = temp_sibling(path);
    {
        let root = BitMapBackend::new(&tmp, (720, 760)).into_drawing_area();
        let e = |x: &dyn std::fmt::Display| x.to_string();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let (plot_area, legend) = root.split_horizontally(600);
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(format!("{caption}: worst peak |e| / tolerance"), (FONT, 20))
            .margin(10)
            .x_label_area_size(55)
            .y_label_area_size(60)
            .build_cartesian_2d(0.5..(rotors.len() as f64 + 0.5), lo..hi)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(rotors.len())
            .x_label_formatter(&|x| {
                let i = x.round() as usize;
                rotors
                    .get(i.wrapping_sub(1))
                    .map_or(String::new(), |r| format!("rotor {r}"))
            })
            .y_desc("loss of thrust effectiveness (%)")
            .x_desc(variant)
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 14))
            .draw()
            .map_err(|x| e(&x))?;
        for r in cells {
            let Some(xi) = rotors.iter().position(|&q| q == r.rotor) else {
                continue;
            };
            let x = xi as f64 + 1.0;
            let (y0, y1) = (r.loss_pct - half, r.loss_pct + half);
            let rect = [(x - 0.5, y0), (x + 0.5, y1)];
            if r.survived() {
                let ratio = r
                    .peaks()
                    .iter()
                    .zip(tol)
                    .map(|(p, t)| p.unwrap_or(f64::INFINITY) / t)
                    .fold(0.0, f64::max);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        rect,
                        ratio_colour(ratio).filled(),
                    )))
                    .map_err(|x| e(&x))?;
            } else {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        rect,
                        RGBColor(60, 60, 60).filled(),
                    )))
                    .map_err(|x| e(&x))?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        "×",
                        (x - 0.06, r.loss_pct + half * 0.8),
                        (FONT, 18).into_font().color(&WHITE),
                    )))
                    .map_err(|x| e(&x))?;
            }
            chart
                .draw_series(std::iter::once(Rectangle::new(rect, WHITE.stroke_width(1))))
                .map_err(|x| e(&x))?;
        }
        // Physical limit per rotor along the trajectory: a black line.
        for (xi, &rotor) in rotors.iter().enumerate() {
            let y = m.limits.trajectory_max_loss_pct[rotor - 1];
            let x = xi as f64 + 1.0;
            chart
                .draw_series(LineSeries::new(
                    [(x - 0.5, y), (x + 0.5, y)],
                    BLACK.stroke_width(3),
                ))
                .map_err(|x| e(&x))?;
        }
        // Legend: the colour ramp with its ratios, the crash mark and the limit line.
        let style = (FONT, 13).into_font();
        legend
            .draw(&Text::new("peak/tol", (10, 40), style.clone()))
            .map_err(|x| e(&x))?;
        let ramp = [0.01, 0.03, 0.1, 0.3, 1.0, 2.0, 3.0, 5.0, 10.0];
        for (i, r) in ramp.iter().enumerate() {
            let y = 70 + i as i32 * 34;
            legend
                .draw(&Rectangle::new(
                    [(10, y), (40, y + 28)],
                    ratio_colour(*r).filled(),
                ))
                .map_err(|x| e(&x))?;
            legend
                .draw(&Text::new(format!("{r}"), (46, y + 8), style.clone()))
                .map_err(|x| e(&x))?;
        }
        let y = 70 + ramp.len() as i32 * 34 + 10;
        legend
            .draw(&Rectangle::new(
                [(10, y), (40, y + 28)],
                RGBColor(60, 60, 60).filled(),
            ))
            .map_err(|x| e(&x))?;
        legend
            .draw(&Text::new("crash", (46, y + 8), style.clone()))
            .map_err(|x| e(&x))?;
        legend
            .draw(&PathElement::new(
                [(10, y + 50), (40, y + 50)],
                BLACK.stroke_width(3),
            ))
            .map_err(|x| e(&x))?;
        legend
            .draw(&Text::new("limit", (46, y + 44), style))
            .map_err(|x| e(&x))?;
        root.present().map_err(|x| e(&x))?;
    }
    std::fs::rename(&tmp, path).map_err(|x| {
        let _ = std::fs::remove_file(&tmp);
        x.to_string()
    })
}

/// envelope.md and the heat maps, from the rows as read back from `csv` (exactly as written, so
/// a sweep and a merge of its shards report alike). A Monte Carlo campaign gets its statistics
/// instead, computed while the rows stream past, so its memory does not grow with its size.
pub(crate) fn write_report(out: &Path, m: &Manifest, csv: &Path) -> Result<(), CampaignError> {
    let md = if m.monte_carlo.is_some() {
        monte_carlo_report(m, csv)?
    } else {
        let rows = read_rows(csv)?;
        heat_maps(out, m, &rows).map_err(CampaignError)?;
        report(m, &rows)
    };
    write_atomic(&out.join("envelope.md"), md.as_bytes()).map_err(|e| CampaignError(e.to_string()))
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
}

/// envelope.md of a Monte Carlo campaign: survival, tracking kept and the spread of the worst
/// peak error per grid point, streamed from runs.csv.
fn monte_carlo_report(m: &Manifest, csv: &Path) -> Result<String, CampaignError> {
    let tol = m.tolerance.as_array();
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
    let mc = m.monte_carlo.expect("a Monte Carlo manifest");
    let mut md = format!("# Monte Carlo: {}\n\n", m.name);
    if let Some(d) = &m.description {
        md.push_str(&format!("{d}\n\n"));
    }
    md.push_str(&format!(
        "- {total} runs on the `{}` plant, {} s each at a {} s step: {} draws per grid point (own sensor-noise seed each; mass scale {}, inertia scale {}).\n",
        m.plant,
        m.duration,
        m.step,
        mc.draws,
        mc.mass_scale.map_or("from the grid".into(), |[a, b]| format!("uniform in [{a}, {b}]")),
        mc.inertia_scale.map_or("from the grid".into(), |[a, b]| format!("uniform in [{a}, {b}]")),
    ));
    md.push_str(&format!(
        "- Tracking kept: survived and |error| within {} m / {} / {} / {} rad (z / φ / θ / ψ) from {} s after the fault on. Ratio: the worst channel's peak |error| over its tolerance (survived runs).\n\n",
        m.tolerance.z, m.tolerance.phi, m.tolerance.theta, m.tolerance.psi, m.transient
    ));
    md.push_str("| kind | allocation | rotor | loss % | runs | survived | kept | mean ratio | max ratio | max peak z (m) | φ (rad) | θ (rad) | ψ (rad) | mass drawn | inertia drawn |\n");
    md.push_str("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for ((kind, alloc, rotor, loss), g) in &groups {
        let mean = if g.survived > 0 {
            g.ratio_sum / g.survived as f64
        } else {
            f64::NAN
        };
        md.push_str(&format!(
            "| {kind} | {alloc} | {rotor} | {} | {} | {} | {} | {:.3} | {:.3} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | [{:.3}, {:.3}] | [{:.3}, {:.3}] |\n",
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
        ));
    }
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_separate_kept_from_lost_tracking() {
        // Green channel dominates at and below 1, red above.
        let kept = ratio_colour(0.5);
        let lost = ratio_colour(5.0);
        assert!(kept.1 > kept.0, "{kept:?}");
        assert!(lost.0 > lost.1, "{lost:?}");
    }
}
