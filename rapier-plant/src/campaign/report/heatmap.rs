//! The heat maps of a sweep: loss × rotor, colour = worst peak error over its tolerance,
//! crashes marked, the physical limit of [`quadrotor_plant::envelope`] drawn.

use std::path::Path;
use std::sync::OnceLock;

use plotters::prelude::*;

use super::super::spec::SweepDetails;
use super::super::RunRow;
use super::{distinct, variant_key};
use cosim::files::temp_sibling;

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
pub fn heat_maps(out: &Path, d: &SweepDetails, rows: &[RunRow]) -> Result<(), String> {
    register_font()?;
    let tol = [
        d.tolerance.z,
        d.tolerance.phi,
        d.tolerance.theta,
        d.tolerance.psi,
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
            draw_heat_map(&path, &caption, v, &cells, &tol, d)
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
    d: &SweepDetails,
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
            let y = d.limits.trajectory_max_loss_pct[rotor - 1];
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
    fn colours_separate_kept_from_lost_tracking() {
        // Green channel dominates at and below 1, red above.
        let kept = ratio_colour(0.5);
        let lost = ratio_colour(5.0);
        assert!(kept.1 > kept.0, "{kept:?}");
        assert!(lost.0 > lost.1, "{lost:?}");
    }
}
