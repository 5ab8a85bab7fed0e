//! PNG plots in the style of the paper's Figs. 8–15: reference red, response blue, with a zoom
//! panel on 5–5.2 s; plus rotor speeds (commanded and actual) and the effectiveness in use;
//! for runs with horizontal references or a rotor loss, the x–y path, position against time,
//! and spin rate, tilt and flight mode.
//!
//! Text is rendered with plotters' `ab_glyph` backend and the DejaVu Sans font embedded by the
//! `dejavu` crate, so no system font or fontconfig is needed.

use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::metrics::response;
use cosim::files::{temp_sibling, OutputError};
use cosim::scenario::Scenario;
use cosim::{RunRecord, Sample};

const FONT: &str = "sans-serif";
/// The zoom window of Figs. 8–15, s.
pub const ZOOM: Range<f64> = 5.0..5.2;

fn register_font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
                .map_err(|_| "the embedded DejaVu Sans font could not be registered".to_string())
        })
        .clone()
}

/// Padded [min, max] of the values, never empty.
fn bounds<'a>(values: impl Iterator<Item = &'a f64>) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in values {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return -1.0..1.0;
    }
    let pad = ((hi - lo) * 0.08).max(1e-6 * hi.abs().max(1.0)).max(1e-9);
    (lo - pad)..(hi + pad)
}

/// One line on a chart.
struct Series<'a> {
    name: &'a str,
    color: RGBColor,
    width: u32,
    points: Vec<(f64, f64)>,
}

fn series(name: &str, color: RGBColor, width: u32, points: Vec<(f64, f64)>) -> Series<'_> {
    Series {
        name,
        color,
        width,
        points,
    }
}

/// One series per rotor r: `names[r]`, `color(r)`, `width`, the points (t, `value(sample, r)`).
fn per_rotor<'a>(
    names: [&'a str; 4],
    color: impl Fn(usize) -> RGBColor,
    width: u32,
    samples: &[Sample],
    value: impl Fn(&Sample, usize) -> f64,
) -> Vec<Series<'a>> {
    (0..4)
        .map(|r| {
            let points = samples.iter().map(|x| (x.t, value(x, r))).collect();
            series(names[r], color(r), width, points)
        })
        .collect()
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// Draws named series on one chart.
fn chart(
    area: &Area<'_>,
    caption: &str,
    y_label: &str,
    x_range: Range<f64>,
    series: &[Series<'_>],
    legend: bool,
) -> Result<(), String> {
    let y_range = bounds(series.iter().flat_map(|s| s.points.iter().map(|p| &p.1)));
    let axes = ("time (s)", y_label);
    axes_chart(area, caption, axes, (x_range, y_range), series, legend)
}

/// An x–y chart (both axes in metres, the same scale on both so the path keeps its shape).
fn path_chart(area: &Area<'_>, caption: &str, series: &[Series<'_>]) -> Result<(), String> {
    projection_chart(area, caption, ("x (m, world)", "y (m, world)"), series)
}

/// A chart of one projection of the path, both axes in metres on the same scale.
fn projection_chart(
    area: &Area<'_>,
    caption: &str,
    axes: (&str, &str),
    series: &[Series<'_>],
) -> Result<(), String> {
    let x = bounds(series.iter().flat_map(|s| s.points.iter().map(|p| &p.0)));
    let y = bounds(series.iter().flat_map(|s| s.points.iter().map(|p| &p.1)));
    let half = 0.5 * (x.end - x.start).max(y.end - y.start).max(0.2);
    let (cx, cy) = (0.5 * (x.start + x.end), 0.5 * (y.start + y.end));
    let ranges = ((cx - half)..(cx + half), (cy - half)..(cy + half));
    axes_chart(area, caption, axes, ranges, series, true)
}

/// Draws named series on one chart with axes `(x, y)` labelled `axes` over `ranges`, with a
/// legend if asked.
fn axes_chart(
    area: &Area<'_>,
    caption: &str,
    axes: (&str, &str),
    ranges: (Range<f64>, Range<f64>),
    series: &[Series<'_>],
    legend: bool,
) -> Result<(), String> {
    let mut c = ChartBuilder::on(area)
        .caption(caption, (FONT, 20))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(ranges.0, ranges.1)
        .map_err(|e| e.to_string())?;
    c.configure_mesh()
        .x_desc(axes.0)
        .y_desc(axes.1)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    for line in series {
        let style = line.color.stroke_width(line.width);
        let drawn = c
            .draw_series(LineSeries::new(line.points.iter().copied(), style))
            .map_err(|e| e.to_string())?;
        if legend {
            drawn
                .label(line.name)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], style));
        }
    }
    if legend {
        c.configure_series_labels()
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Tilt of the body z axis from the world vertical, rad, from a unit quaternion `[w, x, y, z]`
/// (R33 = 1 − 2(x² + y²)).
fn tilt(q: [f64; 4]) -> f64 {
    (1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]))
        .clamp(-1.0, 1.0)
        .acos()
}

/// Writes `path_xy.png` (horizontal path and reference) and `position.png` (x, y, z against
/// time) when the scenario has horizontal references or a rotor is lost; `loss.png` (spin rate,
/// tilt, flight mode) when the FMU left its normal mode.
fn write_path_plots(
    dir: &Path,
    scenario: &Scenario,
    record: &RunRecord,
    t_end: f64,
) -> Result<(), OutputError> {
    let s = &record.samples;
    let lost = s.iter().any(|x| x.mode != 0);
    if !(scenario.has_horizontal_reference() || lost) {
        return Ok(());
    }
    render(&dir.join("path_xy.png"), (900, 900), |root| {
        path_chart(
            root,
            &format!("Horizontal path — {}", scenario.name),
            &[
                series(
                    "response",
                    RESP,
                    3,
                    s.iter()
                        .map(|x| (x.state.position[0], x.state.position[1]))
                        .collect(),
                ),
                series(
                    "reference",
                    REF,
                    1,
                    s.iter()
                        .map(|x| (x.reference_xy[0], x.reference_xy[1]))
                        .collect(),
                ),
            ],
        )
    })?;
    render(&dir.join("position.png"), (1200, 900), |root| {
        let areas = root.split_evenly((3, 1));
        for (i, (name, area)) in ["x", "y", "z"].iter().zip(areas.iter()).enumerate() {
            let reference: Vec<(f64, f64)> = s
                .iter()
                .map(|x| {
                    (
                        x.t,
                        if i < 2 {
                            x.reference_xy[i]
                        } else {
                            x.reference[0]
                        },
                    )
                })
                .collect();
            chart(
                area,
                &format!("{name} against its reference — {}", scenario.name),
                &format!("{name} (m)"),
                0.0..t_end,
                &[
                    series(
                        "response",
                        RESP,
                        3,
                        s.iter().map(|x| (x.t, x.state.position[i])).collect(),
                    ),
                    series("reference", REF, 1, reference),
                ],
                i == 0,
            )?;
        }
        Ok(())
    })?;
    if lost {
        render(&dir.join("loss.png"), (1200, 900), |root| {
            let areas = root.split_evenly((3, 1));
            chart(
                &areas[0],
                &format!("Spin rate r (body z) — {}", scenario.name),
                "r (rad/s)",
                0.0..t_end,
                &[series(
                    "r",
                    RESP,
                    2,
                    s.iter().map(|x| (x.t, x.state.body_rates[2])).collect(),
                )],
                false,
            )?;
            chart(
                &areas[1],
                "Tilt of body z from vertical",
                "tilt (deg)",
                0.0..t_end,
                &[series(
                    "tilt",
                    RESP,
                    2,
                    s.iter()
                        .map(|x| (x.t, tilt(x.state.quaternion).to_degrees()))
                        .collect(),
                )],
                false,
            )?;
            chart(
                &areas[2],
                "FMU mode (0 normal, 1 spin-up, 2 relaxed hover)",
                "mode",
                0.0..t_end,
                &[series(
                    "mode",
                    REF,
                    2,
                    s.iter().map(|x| (x.t, x.mode as f64)).collect(),
                )],
                false,
            )
        })?;
        write_loss_flight(dir, scenario, record)?;
    }
    Ok(())
}

/// Seconds of the run before the FMU leaves its normal mode and after, shown in
/// `loss_flight.png`'s rotor-speed chart.
const LOSS_WINDOW: (f64, f64) = (0.5, 3.0);

/// Writes `loss_flight.png`: the path seen from above (x–y) and from the side (x–z), with the
/// point where the FMU left its normal mode, and the rotor speeds from
/// [`LOSS_WINDOW`].0 s before that point to [`LOSS_WINDOW`].1 s after it.
fn write_loss_flight(
    dir: &Path,
    scenario: &Scenario,
    record: &RunRecord,
) -> Result<(), OutputError> {
    let s = &record.samples;
    let Some(entry) = s.iter().find(|x| x.mode != 0) else {
        return Ok(());
    };
    let t0 = entry.t;
    let before: Vec<&cosim::Sample> = s.iter().filter(|x| x.t <= t0).collect();
    let after: Vec<&cosim::Sample> = s.iter().filter(|x| x.t >= t0).collect();
    let proj = |v: &[&cosim::Sample], a: usize, b: usize| -> Vec<(f64, f64)> {
        v.iter()
            .map(|x| (x.state.position[a], x.state.position[b]))
            .collect()
    };
    render(&dir.join("loss_flight.png"), (1200, 1100), |root| {
        let (top, bottom) = root.split_vertically(600);
        let halves = top.split_evenly((1, 2));
        for (area, (b, caption, axes)) in halves.iter().zip([
            (1, "Path from above", ("x (m, world)", "y (m, world)")),
            (
                2,
                "Path from the side",
                ("x (m, world)", "z (m, world, up)"),
            ),
        ]) {
            projection_chart(
                area,
                &format!("{caption} — {}", scenario.name),
                axes,
                &[
                    series("before the loss mode", REF, 2, proj(&before, 0, b)),
                    series("in the loss mode", RESP, 2, proj(&after, 0, b)),
                ],
            )?;
        }
        let t_last = s.last().map_or(t0, |x| x.t);
        let window = (t0 - LOSS_WINDOW.0).max(0.0)..(t0 + LOSS_WINDOW.1).min(t_last.max(t0 + 0.1));
        let near: Vec<&cosim::Sample> = s.iter().filter(|x| window.contains(&x.t)).collect();
        let names = ["rotor 1", "rotor 2", "rotor 3", "rotor 4"];
        let lines: Vec<Series<'_>> = (0..4)
            .map(|i| {
                series(
                    names[i],
                    ROTOR[i],
                    2,
                    near.iter()
                        .map(|x| (x.t, x.state.rotor_speeds[i]))
                        .collect(),
                )
            })
            .collect();
        chart(
            &bottom,
            &format!("Rotor speeds across the loss (loss mode from t = {t0:.3} s)"),
            "rotor speed (rad/s)",
            window,
            &lines,
            true,
        )
    })
}

fn render(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> Result<(), String>,
) -> Result<(), OutputError> {
    register_font().map_err(|e| OutputError::new(path, e))?;
    let tmp = temp_sibling(path);
    {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| OutputError::new(path, e))?;
        draw(&root).map_err(|e| OutputError::new(path, e))?;
        root.present().map_err(|e| OutputError::new(path, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        OutputError::new(path, e)
    })
}

const REF: RGBColor = RGBColor(220, 20, 20);
const RESP: RGBColor = RGBColor(20, 60, 220);
const ROTOR: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// Writes `z.png`, `phi.png`, `theta.png`, `psi.png`, `rotor_speeds.png` and `k_est.png`, and
/// the path and loss plots of `write_path_plots` where they apply.
pub fn write_plots(dir: &Path, scenario: &Scenario, record: &RunRecord) -> Result<(), OutputError> {
    let s = &record.samples;
    if s.is_empty() {
        return Ok(());
    }
    let t_end = s.last().map_or(1.0, |x| x.t).max(scenario.file.step);
    let titles = [
        ("z", "Altitude", "z (m)"),
        ("phi", "Roll angle", "φ (rad)"),
        ("theta", "Pitch angle", "θ (rad)"),
        ("psi", "Yaw angle", "ψ (rad)"),
    ];
    for (i, (file, title, unit)) in titles.iter().enumerate() {
        let reference: Vec<(f64, f64)> = s.iter().map(|x| (x.t, x.reference[i])).collect();
        let resp: Vec<(f64, f64)> = s.iter().map(|x| (x.t, response(x, i))).collect();
        let in_zoom = |p: &&(f64, f64)| p.0 >= ZOOM.start && p.0 <= ZOOM.end;
        let zr: Vec<(f64, f64)> = reference.iter().filter(in_zoom).copied().collect();
        let zy: Vec<(f64, f64)> = resp.iter().filter(in_zoom).copied().collect();
        let caption = format!("{title} tracking — {}", scenario.name);
        render(&dir.join(format!("{file}.png")), (1200, 560), |root| {
            let (main, zoom) = root.split_horizontally(820);
            chart(
                &main,
                &caption,
                unit,
                0.0..t_end,
                // Response wide underneath, reference thin on top: both stay visible where
                // they coincide.
                &[
                    series("response", RESP, 3, resp.clone()),
                    series("reference", REF, 1, reference.clone()),
                ],
                true,
            )?;
            if !zr.is_empty() {
                chart(
                    &zoom,
                    "zoom 5–5.2 s",
                    unit,
                    ZOOM,
                    &[
                        series("response", RESP, 3, zy),
                        series("reference", REF, 1, zr),
                    ],
                    false,
                )?;
            }
            Ok(())
        })?;
    }

    render(&dir.join("rotor_speeds.png"), (1200, 800), |root| {
        let (top, bottom) = root.split_vertically(400);
        let names = ["ω1", "ω2", "ω3", "ω4"];
        let actual = per_rotor(names, |r| ROTOR[r], 2, s, |x, r| x.state.rotor_speeds[r]);
        let names = ["ω1 cmd", "ω2 cmd", "ω3 cmd", "ω4 cmd"];
        let commanded = per_rotor(names, |r| ROTOR[r], 2, s, |x, r| x.outputs.omega_cmd[r]);
        chart(
            &top,
            &format!("Rotor speeds (actual) — {}", scenario.name),
            "ω (rad/s)",
            0.0..t_end,
            &actual,
            true,
        )?;
        chart(
            &bottom,
            "Rotor speed commands (FMU output omega_cmd)",
            "ω_cmd (rad/s)",
            0.0..t_end,
            &commanded,
            true,
        )
    })?;

    render(&dir.join("k_est.png"), (1200, 560), |root| {
        let names = ["k1 in use", "k2 in use", "k3 in use", "k4 in use"];
        let faded = |r: usize| ROTOR[r].mix(0.45).to_rgba().into_rgb();
        let mut lines = per_rotor(names, faded, 5, s, |x, r| x.outputs.k_est[r]);
        let names = ["k1 true", "k2 true", "k3 true", "k4 true"];
        let truth = |x: &Sample, r: usize| x.state.rotor_effectiveness[r];
        lines.extend(per_rotor(names, |r| ROTOR[r], 1, s, truth));
        chart(
            root,
            &format!(
                "Rotor effectiveness: in use by the allocator (wide) and true (thin) — {}",
                scenario.name
            ),
            "thrust effectiveness k (1)",
            0.0..t_end,
            &lines,
            true,
        )
    })?;
    write_path_plots(dir, scenario, record, t_end)
}

trait IntoRgb {
    fn into_rgb(self) -> RGBColor;
}

impl IntoRgb for RGBAColor {
    /// Blends the colour over white, so "faded" series stay opaque lines.
    fn into_rgb(self) -> RGBColor {
        let RGBAColor(r, g, b, a) = self;
        let mix = |c: u8| (c as f64 * a + 255.0 * (1.0 - a)).round() as u8;
        RGBColor(mix(r), mix(g), mix(b))
    }
}

/// Frames of `flight.gif` and the delay between them: 60 frames of 100 ms, a 6 s animation
/// whatever the run's length (0.9 MB at 640 × 320 for `total-loss-hover`).
const GIF_FRAMES: usize = 60;
const GIF_FRAME_DELAY_MS: u32 = 100;

/// Centred ranges of one scale on both axes holding every point, so the path keeps its shape.
fn square_bounds(points: &[(f64, f64)]) -> (Range<f64>, Range<f64>) {
    let x = bounds(points.iter().map(|p| &p.0));
    let y = bounds(points.iter().map(|p| &p.1));
    let half = 0.5 * (x.end - x.start).max(y.end - y.start).max(0.6);
    let (cx, cy) = (0.5 * (x.start + x.end), 0.5 * (y.start + y.end));
    ((cx - half)..(cx + half), (cy - half)..(cy + half))
}

/// Writes an animated GIF of the flight to `path`: the path so far from above (x–y) and from
/// the side (x–z), the vehicle as a dot with its thrust axis (body z, 0.3 m long), the time
/// and the FMU's mode in the captions. Axes are fixed over the whole run.
pub fn write_flight_gif(
    path: &Path,
    scenario: &Scenario,
    record: &RunRecord,
) -> Result<(), OutputError> {
    let s = &record.samples;
    let Some(last) = s.last() else {
        return Ok(());
    };
    register_font().map_err(|e| OutputError::new(path, e))?;
    let views = [
        (1, "from above", "y (m)"),
        (2, "from the side", "z (m, up)"),
    ];
    let ranges: Vec<(Range<f64>, Range<f64>)> = views
        .iter()
        .map(|&(b, _, _)| {
            let pts: Vec<(f64, f64)> = s
                .iter()
                .map(|x| (x.state.position[0], x.state.position[b]))
                .collect();
            square_bounds(&pts)
        })
        .collect();
    let tmp = temp_sibling(path);
    let drawn = (|| -> Result<(), String> {
        let root = BitMapBackend::gif(&tmp, (640, 320), GIF_FRAME_DELAY_MS)
            .map_err(|e| e.to_string())?
            .into_drawing_area();
        for f in 0..=GIF_FRAMES {
            let t = last.t * f as f64 / GIF_FRAMES as f64;
            let n = s.partition_point(|x| x.t <= t).max(1);
            let now = &s[n - 1];
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            let halves = root.split_evenly((1, 2));
            let [w, qx, qy, qz] = now.state.quaternion;
            // Body z in the world frame: third column of R(q).
            let axis = [
                2.0 * (qx * qz + w * qy),
                2.0 * (qy * qz - w * qx),
                1.0 - 2.0 * (qx * qx + qy * qy),
            ];
            for ((area, &(b, view, y_desc)), (xr, yr)) in halves.iter().zip(&views).zip(&ranges) {
                let mut c = ChartBuilder::on(area)
                    .caption(
                        format!(
                            "{} {view}, t = {:.1} s, mode {}",
                            scenario.name, now.t, now.mode
                        ),
                        (FONT, 13),
                    )
                    .margin(6)
                    .x_label_area_size(28)
                    .y_label_area_size(40)
                    .build_cartesian_2d(xr.clone(), yr.clone())
                    .map_err(|e| e.to_string())?;
                c.configure_mesh()
                    .x_desc("x (m)")
                    .y_desc(y_desc)
                    .label_style((FONT, 10))
                    .light_line_style(RGBColor(235, 235, 235))
                    .draw()
                    .map_err(|e| e.to_string())?;
                c.draw_series(LineSeries::new(
                    s[..n]
                        .iter()
                        .map(|x| (x.state.position[0], x.state.position[b])),
                    RESP.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?;
                let p = now.state.position;
                c.draw_series(std::iter::once(PathElement::new(
                    [(p[0], p[b]), (p[0] + 0.3 * axis[0], p[b] + 0.3 * axis[b])],
                    REF.stroke_width(3),
                )))
                .map_err(|e| e.to_string())?;
                c.draw_series(std::iter::once(Circle::new(
                    (p[0], p[b]),
                    4,
                    BLACK.filled(),
                )))
                .map_err(|e| e.to_string())?;
            }
            root.present().map_err(|e| e.to_string())?;
        }
        Ok(())
    })();
    if let Err(e) = drawn {
        let _ = std::fs::remove_file(&tmp);
        return Err(OutputError::new(path, e));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        OutputError::new(path, e)
    })
}
