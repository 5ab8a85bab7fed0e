//! The fault envelope: the physical limit of single-rotor loss (analytic at hover, numerical
//! along a scenario's reference trajectory), the campaign report `envelope.md`, and the heat
//! maps (loss × rotor, colour = worst peak error over its tolerance, crashes marked).
//!
//! The limit. With rotor r at thrust effectiveness k, full four-axis tracking needs the wrench
//! U = (thrust, τx, τy, τz) the reference trajectory demands, so the effective rotor thrusts
//! are fixed: f = B⁻¹·U with B the matrix of eq. (6) (f_i = k_i·ω_i², (rad/s)²). Rotor r can
//! give f_r only if f_r ≤ k·Ω_max², so the smallest workable k is max_t f_r(t)/Ω_max² (and the
//! healthy rotors must stay within [0, Ω_max²]). At hover f_r = m·g/(4·K_f), so k ≥ 1/(T/W).
//! The wrench along the trajectory assumes perfect tracking: thrust m·(g + z̈_d)/(cos φ cos θ),
//! torques from Euler's equations with the body rates and accelerations of the reference Euler
//! angles (ZYX) and the rotor gyroscopic term (rotor speeds √f_i, the `speed` reading of a fault;
//! the `thrust` reading spins rotor r faster, which changes τ by under 0.1 % here).
//!
//! This is written from the equations, not from the controller's code, so the campaign's
//! envelope is compared with an independent number.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::OnceLock;

use fmu_controller::VehicleParams;
use nalgebra::{Matrix4, Vector4};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use crate::campaign::{Manifest, RunRow};
use crate::output::temp_sibling;
use crate::scenario::{Scenario, CHANNELS};

/// Physical limits of single-rotor loss for one vehicle and scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Thrust-to-weight ratio with four healthy rotors at Ω_max.
    pub thrust_to_weight: f64,
    /// Smallest effectiveness of one rotor that can still hover with all four axes held.
    pub hover_min_effectiveness: f64,
    /// The largest loss, % (= 100·(1 − hover_min_effectiveness)).
    pub hover_max_loss_pct: f64,
    /// Per rotor 1..4: smallest effectiveness that can follow the whole reference trajectory.
    pub trajectory_min_effectiveness: [f64; 4],
    /// Per rotor: the largest loss, %.
    pub trajectory_max_loss_pct: [f64; 4],
    /// Per rotor: when along the trajectory that need is largest, s.
    pub trajectory_worst_time: [f64; 4],
    /// Whether the healthy rotors' needs stay within [0, Ω_max²] all along (else no loss at
    /// all can be tracked and the limits above are not reachable).
    pub healthy_rotors_feasible: bool,
}

/// The matrix B of eq. (6): [U1, U2, U3, U4] = B·[ω1², …, ω4²].
fn mixer(p: &VehicleParams) -> Matrix4<f64> {
    let (kf, km, l) = (p.thrust_coefficient, p.drag_coefficient, p.arm_length);
    Matrix4::new(
        kf,
        kf,
        kf,
        kf, //
        0.0,
        -l * kf,
        0.0,
        l * kf, //
        l * kf,
        0.0,
        -l * kf,
        0.0, //
        -km,
        km,
        -km,
        km,
    )
}

/// Spin of rotors 1..4 about body z (+1 counter-clockwise from above), eq. (6)'s yaw row.
const SPIN: [f64; 4] = [1.0, -1.0, 1.0, -1.0];

/// Effective thrusts f = B⁻¹·U (rad/s)² needed to follow the references exactly at time `t`.
pub fn required_effective_thrusts(p: &VehicleParams, scenario: &Scenario, t: f64) -> [f64; 4] {
    let r = scenario.references_at(t);
    let (zdd, [phi, th, _psi]) = (r[0].accel, [r[1].value, r[2].value, r[3].value]);
    let (phid, thd, psid) = (r[1].rate, r[2].rate, r[3].rate);
    let (phidd, thdd, psidd) = (r[1].accel, r[2].accel, r[3].accel);
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = th.sin_cos();
    // Body rates of the ZYX Euler-angle trajectory and their derivatives.
    let wx = phid - st * psid;
    let wy = cf * thd + sf * ct * psid;
    let wz = -sf * thd + cf * ct * psid;
    let dwx = phidd - ct * thd * psid - st * psidd;
    let dwy = -sf * phid * thd + cf * thdd + cf * ct * phid * psid - sf * st * thd * psid
        + sf * ct * psidd;
    let dwz = -cf * phid * thd - sf * thdd - sf * ct * phid * psid - cf * st * thd * psid
        + cf * ct * psidd;
    let (ix, iy, iz) = (p.inertia_x, p.inertia_y, p.inertia_z);
    let thrust = p.mass * (p.gravity + zdd) / (cf * ct);
    let inv = mixer(p)
        .try_inverse()
        .expect("eq. (6) is invertible for l, K_f, K_m > 0");
    let mut f = [p.hover_speed_squared(); 4];
    // The gyroscopic torque depends on the rotor speeds it helps decide: a few fixed-point
    // passes converge (the term is ~1e-3 of the torques).
    for _ in 0..4 {
        let h = p.rotor_inertia * (0..4).map(|i| SPIN[i] * f[i].max(0.0).sqrt()).sum::<f64>();
        let u = Vector4::new(
            thrust,
            ix * dwx + (iz - iy) * wy * wz + wy * h,
            iy * dwy + (ix - iz) * wz * wx - wx * h,
            iz * dwz + (iy - ix) * wx * wy,
        );
        f = (inv * u).into();
    }
    f
}

/// The limits for the vehicle `p` and the references of `scenario` (sampled at its step).
pub fn limits(p: &VehicleParams, scenario: &Scenario) -> Limits {
    let w2max = p.omega_max * p.omega_max;
    let tw = p.thrust_to_weight();
    let mut worst = [f64::NEG_INFINITY; 4];
    let mut when = [0.0; 4];
    let mut feasible = true;
    for i in 0..=scenario.steps {
        let t = i as f64 * scenario.file.step;
        let f = required_effective_thrusts(p, scenario, t);
        for r in 0..4 {
            if f[r] > worst[r] {
                worst[r] = f[r];
                when[r] = t;
            }
            if !(0.0..=w2max).contains(&f[r]) {
                feasible = false;
            }
        }
    }
    let kmin = worst.map(|f| f / w2max);
    Limits {
        thrust_to_weight: tw,
        hover_min_effectiveness: 1.0 / tw,
        hover_max_loss_pct: 100.0 * (1.0 - 1.0 / tw),
        trajectory_min_effectiveness: kmin,
        trajectory_max_loss_pct: kmin.map(|k| 100.0 * (1.0 - k)),
        trajectory_worst_time: when,
        healthy_rotors_feasible: feasible,
    }
}

/// The variant of a row: every swept dimension except kind, allocation, rotor and loss.
fn variant_key(r: &RunRow) -> String {
    format!(
        "fault at {} s, mass ×{}, inertia ×{}, noise #{}, gains #{}",
        r.fault_time, r.mass_scale, r.inertia_scale, r.noise, r.gains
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

fn mode_name(a: i64) -> &'static str {
    match a {
        0 => "0 (nominal, fault-unaware)",
        1 => "1 (estimated, eqs. (30)–(33))",
        2 => "2 (k_ext = true effectiveness)",
        _ => "?",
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
        for (kind, alloc) in distinct(vrows.iter().map(|r| (r.kind.clone(), r.allocation))) {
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
        for (kind, alloc) in distinct(vrows.iter().map(|r| (r.kind.clone(), r.allocation))) {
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
            let path = out.join(format!("heatmap-{kind}-alloc{alloc}{suffix}.png"));
            let caption = format!("{kind} fault, allocation {alloc}");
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mixer_matches_the_controllers_geometry() {
        // Two derivations of eq. (6): typed from the paper here, derived from rotor positions
        // and spins in fmu_controller::geometry. Same products of the same numbers: 1e-15
        // relative is rounding.
        let p = VehicleParams::default();
        let ours = mixer(&p);
        let theirs = fmu_controller::RotorGeometry::from_params(&p).effectiveness_matrix(&p);
        for i in 0..4 {
            for j in 0..4 {
                let scale = ours[(i, j)].abs().max(1e-12);
                assert!(
                    (ours[(i, j)] - theirs[(i, j)]).abs() <= 1e-15 * scale,
                    "{i},{j}"
                );
            }
        }
    }

    #[test]
    fn colours_separate_kept_from_lost_tracking() {
        // Green channel dominates at and below 1, red above.
        let kept = ratio_colour(0.5);
        let lost = ratio_colour(5.0);
        assert!(kept.1 > kept.0, "{kept:?}");
        assert!(lost.0 > lost.1, "{lost:?}");
    }
}
