//! Plots of a [`Report`] as PNG and SVG (feature `plots`): heat maps of travel time and energy
//! over `(a, b)` (the paper's Figures 6 and 10), joint speed and torque histories (Figures 8
//! and 9), the relative speed (Figure 7), the time-energy trade-off and the sharp-corner
//! strategy's times against sharpness (Tables III and IV).
//!
//! Drawn with `plotters`' bitmap and SVG backends and tandem-plot's bundled font; no system
//! library is needed.

use crate::Real;
use crate::report::{ProfileEntry, Report};
use crate::search::{CornerEntry, ParetoEntry};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

use tandem_plot::{COLORS, DrawResult, axis, err, log_axis, write_formats};

const INFEASIBLE: RGBColor = RGBColor(200, 200, 200);

/// A perceptually ordered colour map (viridis, 5 anchors interpolated) at `t` in [0, 1].
fn colormap(t: Real) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let t = t.clamp(0.0, 1.0) * (ANCHORS.len() - 1) as Real;
    let i = (t.floor() as usize).min(ANCHORS.len() - 2);
    let f = t - i as Real;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    let mix = |x: u8, y: u8| (x as Real + f * (y as Real - x as Real)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn range(values: impl Iterator<Item = Real>) -> (Real, Real) {
    let (lo, hi) = tandem_plot::finite_range(values);
    tandem_plot::padded(lo, hi, 0.05)
}

fn cell_width(v: &[Real]) -> Real {
    let mut w = Real::INFINITY;
    for p in v.windows(2) {
        w = w.min((p[1] - p[0]).abs());
    }
    if w.is_finite() && w > 0.0 { w } else { 0.1 }
}

/// One heat map: `values[i * b.len() + j]` at `(a[i], b[j])`, `None` infeasible (grey).
pub struct HeatMap<'a> {
    /// Title.
    pub title: String,
    /// Colour-bar label with unit.
    pub unit: String,
    /// Values of `a`.
    pub a: &'a [Real],
    /// Values of `b`.
    pub b: &'a [Real],
    /// The values.
    pub values: Vec<Option<Real>>,
    /// Cell to outline (the best split).
    pub mark: Option<usize>,
}

fn draw_heat<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, h: &HeatMap) -> DrawResult {
    if h.a.is_empty() || h.b.is_empty() {
        return Err("a heat map needs at least one value of a and of b".into());
    }
    let (main, bar) = root.split_horizontally(root.dim_in_pixel().0 as i32 - 150);
    let (wa, wb) = (cell_width(h.a), cell_width(h.b));
    let (a0, a1) = range(h.a.iter().copied());
    let (b0, b1) = range(h.b.iter().copied());
    let (a0, a1) = (
        a0.min(h.a[0] - wa / 2.0),
        a1.max(h.a[h.a.len() - 1] + wa / 2.0),
    );
    let (b0, b1) = (
        b0.min(h.b[0] - wb / 2.0),
        b1.max(h.b[h.b.len() - 1] + wb / 2.0),
    );
    let finite: Vec<Real> = h
        .values
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let (v0, v1) = finite
        .iter()
        .fold((Real::INFINITY, Real::NEG_INFINITY), |(l, u), v| {
            (l.min(*v), u.max(*v))
        });
    let span = if v1 > v0 { v1 - v0 } else { 1.0 };
    let mut chart = ChartBuilder::on(&main)
        .caption(&h.title, ("sans-serif", 24))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(axis(a0, a1), axis(b0, b1))
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("a (robot's share of x)")
        .y_desc("b (robot's share of y)")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(err)?;
    let nb = h.b.len();
    for (i, &a) in h.a.iter().enumerate() {
        for (j, &b) in h.b.iter().enumerate() {
            let v = h.values.get(i * nb + j).copied().flatten();
            let color = match v {
                Some(v) if v.is_finite() => colormap((v - v0) / span),
                _ => INFEASIBLE,
            };
            let rect = [(a - wa / 2.0, b - wb / 2.0), (a + wa / 2.0, b + wb / 2.0)];
            chart
                .draw_series(std::iter::once(Rectangle::new(rect, color.filled())))
                .map_err(err)?;
            if h.mark == Some(i * nb + j) {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        rect,
                        ShapeStyle::from(&RED).stroke_width(3),
                    )))
                    .map_err(err)?;
            }
            if h.a.len() <= 21 && h.b.len() <= 21 {
                let text = match v {
                    Some(v) if v.is_finite() => format_value(v),
                    _ => "x".into(),
                };
                let light = v.is_some_and(|v| (v - v0) / span > 0.6);
                let style =
                    ("sans-serif", 11)
                        .into_font()
                        .color(if light { &BLACK } else { &WHITE });
                chart
                    .draw_series(std::iter::once(Text::new(
                        text,
                        (a - 0.38 * wa, b + 0.12 * wb),
                        style,
                    )))
                    .map_err(err)?;
            }
        }
    }
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(50)
        .margin_bottom(62)
        .margin_right(12)
        .y_label_area_size(70)
        .build_cartesian_2d(axis(0.0, 1.0), axis(v0.min(v1), v1.max(v0)))
        .map_err(err)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(&h.unit)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(err)?;
    let steps = 64;
    for k in 0..steps {
        let lo = v0 + span * k as Real / steps as Real;
        let hi = v0 + span * (k + 1) as Real / steps as Real;
        cb.draw_series(std::iter::once(Rectangle::new(
            [(0.0, lo), (1.0, hi)],
            colormap((k as Real + 0.5) / steps as Real).filled(),
        )))
        .map_err(err)?;
    }
    Ok(())
}

fn format_value(v: Real) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else if v.abs() >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.3}")
    }
}

/// Writes a heat map as `<stem>.png` / `.svg` in `dir`.
pub fn heat_map(
    dir: &Path,
    stem: &str,
    formats: &[String],
    h: &HeatMap,
) -> std::result::Result<Vec<PathBuf>, String> {
    write_formats(dir, stem, formats, (900, 760), &|r| draw_heat(r, h), &|r| {
        draw_heat(r, h)
    })
}

/// Which history to plot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Quantity {
    /// Joint speeds with their limits.
    Speed,
    /// Drive torques with their (speed-dependent) limits.
    Torque,
}

/// Times, values, lower and upper limits of one history.
type Series = (Vec<Real>, Vec<Real>, Vec<Real>, Vec<Real>);

fn draw_joints<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    entries: &[ProfileEntry],
    q: Quantity,
) -> DrawResult {
    let Some(first) = entries.first() else {
        return Ok(());
    };
    let names = &first.histories.joints;
    let n = names.len();
    let (title_area, body) = root.split_vertically(50);
    title_area.titled(title, ("sans-serif", 24)).map_err(err)?;
    let cols = 2;
    let rows = n.div_ceil(cols) + 1;
    let panels = body.split_evenly((rows, cols));
    let t_max = entries
        .iter()
        .filter_map(|e| e.histories.t.last().copied())
        .fold(0.0, Real::max)
        .max(1e-9);
    for (j, area) in panels.iter().enumerate().take(n) {
        let series: Vec<Series> = entries
            .iter()
            .map(|e| {
                let h = &e.histories;
                match q {
                    Quantity::Speed => (
                        h.t.clone(),
                        h.speed[j].clone(),
                        vec![-h.speed_limit[j]; h.t.len()],
                        vec![h.speed_limit[j]; h.t.len()],
                    ),
                    Quantity::Torque => (
                        h.torque_t.clone(),
                        h.torque[j].clone(),
                        h.torque_lower[j].clone(),
                        h.torque_upper[j].clone(),
                    ),
                }
            })
            .collect();
        let (mut y0, mut y1) = range(
            series
                .iter()
                .flat_map(|s| s.1.iter().chain(&s.2).chain(&s.3).copied()),
        );
        if y0 > 0.0 {
            y0 = -0.05 * y1;
        }
        if y1 < 0.0 {
            y1 = -0.05 * y0;
        }
        let unit = match (q, names[j].starts_with("table.")) {
            (Quantity::Speed, false) => "rad/s",
            (Quantity::Speed, true) => "m/s",
            (Quantity::Torque, false) => "N m",
            (Quantity::Torque, true) => "N",
        };
        let mut chart = ChartBuilder::on(area)
            .caption(format!("{} ({unit})", names[j]), ("sans-serif", 17))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(55)
            .build_cartesian_2d(axis(0.0, t_max), axis(y0, y1))
            .map_err(err)?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(235, 235, 235))
            .label_style(("sans-serif", 12))
            .x_desc("time (s)")
            .axis_desc_style(("sans-serif", 13))
            .draw()
            .map_err(err)?;
        for (k, (t, v, lo, hi)) in series.iter().enumerate() {
            let color = COLORS[k % COLORS.len()];
            chart
                .draw_series(LineSeries::new(
                    t.iter().zip(v).map(|(a, b)| (*a, *b)),
                    color.stroke_width(2),
                ))
                .map_err(err)?;
            for bound in [lo, hi] {
                let pts: Vec<(Real, Real)> = t
                    .iter()
                    .zip(bound)
                    .filter(|(_, b)| b.is_finite())
                    .map(|(a, b)| (*a, *b))
                    .collect();
                chart
                    .draw_series(DashedLineSeries::new(
                        pts,
                        6,
                        4,
                        color.mix(0.6).stroke_width(1),
                    ))
                    .map_err(err)?;
            }
        }
    }
    // Legend in the last row.
    if let Some(area) = panels.get((rows - 1) * cols) {
        for (k, e) in entries.iter().enumerate() {
            let y = 20 + 24 * k as i32;
            let color = COLORS[k % COLORS.len()];
            area.draw(&PathElement::new(
                vec![(20, y), (56, y)],
                color.stroke_width(3),
            ))
            .map_err(err)?;
            area.draw(&Text::new(
                format!(
                    "{} ({:.3} s)",
                    e.label,
                    e.histories.t.last().copied().unwrap_or(0.0)
                ),
                (64, y - 8),
                ("sans-serif", 15).into_font(),
            ))
            .map_err(err)?;
        }
        let y = 20 + 24 * entries.len() as i32;
        area.draw(&Text::new(
            "dashed: limits",
            (20, y - 8),
            ("sans-serif", 15).into_font(),
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// Writes joint histories of several splits as `<stem>.png` / `.svg` in `dir`.
pub fn joint_histories(
    dir: &Path,
    stem: &str,
    formats: &[String],
    title: &str,
    entries: &[ProfileEntry],
    q: Quantity,
) -> std::result::Result<Vec<PathBuf>, String> {
    write_formats(
        dir,
        stem,
        formats,
        (1200, 1100),
        &|r| draw_joints(r, title, entries, q),
        &|r| draw_joints(r, title, entries, q),
    )
}

/// A line plot of several `(x, y)` series with markers.
pub struct LinePlot {
    /// Title.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// `(label, points)` per series.
    pub series: Vec<(String, Vec<(Real, Real)>)>,
}

fn draw_lines<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, p: &LinePlot) -> DrawResult {
    let all = || p.series.iter().flat_map(|s| s.1.iter());
    let (x0, x1) = if p.log_x {
        let (lo, hi) = range(all().map(|q| q.0.max(1e-12).ln()));
        (lo.exp(), hi.exp())
    } else {
        range(all().map(|q| q.0))
    };
    let (y0, y1) = range(all().map(|q| q.1));
    let mut builder = ChartBuilder::on(root);
    builder
        .caption(&p.title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(75);
    macro_rules! finish {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .light_line_style(RGBColor(235, 235, 235))
                .x_desc(&p.x_label)
                .y_desc(&p.y_label)
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .draw()
                .map_err(err)?;
            for (k, (label, pts)) in p.series.iter().enumerate() {
                let color = COLORS[k % COLORS.len()];
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))
                    .map_err(err)?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(2))
                    });
                chart
                    .draw_series(pts.iter().map(|&q| Circle::new(q, 4, color.filled())))
                    .map_err(err)?;
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.9))
                .border_style(RGBColor(180, 180, 180))
                .label_font(("sans-serif", 15))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(err)?;
        }};
    }
    if p.log_x {
        finish!(
            builder
                .build_cartesian_2d(log_axis(x0, x1).log_scale(), axis(y0, y1))
                .map_err(err)?
        );
    } else {
        finish!(
            builder
                .build_cartesian_2d(axis(x0, x1), axis(y0, y1))
                .map_err(err)?
        );
    }
    Ok(())
}

/// Writes a line plot as `<stem>.png` / `.svg` in `dir`.
pub fn line_plot(
    dir: &Path,
    stem: &str,
    formats: &[String],
    p: &LinePlot,
) -> std::result::Result<Vec<PathBuf>, String> {
    write_formats(
        dir,
        stem,
        formats,
        (1000, 680),
        &|r| draw_lines(r, p),
        &|r| draw_lines(r, p),
    )
}

fn pareto_plot(entries: &[ParetoEntry]) -> LinePlot {
    let pts: Vec<(Real, Real)> = entries
        .iter()
        .filter_map(|e| Some((e.duration?, e.energy?)))
        .collect();
    LinePlot {
        title: "Time-energy trade-off at the best split (a2 / a1 grows to the right)".into(),
        x_label: "travel time (s)".into(),
        y_label: "energy (J)".into(),
        log_x: false,
        series: vec![("DP, a1 T + a2 E".into(), pts)],
    }
}

fn corner_plot(entries: &[CornerEntry], sharp: Option<Real>) -> LinePlot {
    let pick = |f: &dyn Fn(&CornerEntry) -> Option<Real>| -> Vec<(Real, Real)> {
        entries
            .iter()
            .filter_map(|e| Some((e.sharpness, f(e)?)))
            .collect()
    };
    LinePlot {
        title: "Sharp-corner strategy: travel time against sharpness".into(),
        x_label: "clothoid sharpness k (1/m^2)".into(),
        y_label: "travel time (s)".into(),
        log_x: true,
        series: vec![
            (
                "robot on the smoothed corner, table on the tangent".into(),
                pick(&|e| e.coordinated.duration),
            ),
            (
                "robot alone on the smoothed corner".into(),
                pick(&|e| e.robot_alone.duration),
            ),
            ("robot alone on the sharp corner".into(), pick(&|_| sharp)),
        ],
    }
}

/// Writes every plot of `report` into `dir` (created if missing) in `formats` (`"png"`,
/// `"svg"`); returns the files written.
pub fn write_report_plots(
    report: &Report,
    dir: &Path,
    formats: &[String],
) -> std::result::Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut out = Vec::new();
    if formats.is_empty() {
        return Ok(out);
    }
    let law = if report.torque_speed == "constant" {
        "constant torque limits"
    } else {
        "speed-dependent torque limits"
    };
    if report.grid_a.len() * report.grid_b.len() > 1 {
        let mark = report
            .best
            .as_ref()
            .and_then(|b| report.splits.iter().position(|o| o.a == b.a && o.b == b.b));
        for (stem, title, unit, pick) in [
            (
                "time_heatmap",
                format!("Travel time over the split ({law})"),
                "travel time (s)",
                (|o: &crate::SplitOutcome| o.duration) as fn(&crate::SplitOutcome) -> Option<Real>,
            ),
            (
                "energy_heatmap",
                format!("Energy over the split ({law})"),
                "energy (J)",
                |o: &crate::SplitOutcome| o.energy,
            ),
        ] {
            let h = HeatMap {
                title,
                unit: unit.into(),
                a: &report.grid_a,
                b: &report.grid_b,
                values: report.splits.iter().map(pick).collect(),
                mark,
            };
            out.extend(heat_map(dir, stem, formats, &h)?);
        }
    }
    if !report.profiles.is_empty() {
        out.extend(joint_histories(
            dir,
            "joint_speeds",
            formats,
            &format!("Joint speeds ({law})"),
            &report.profiles,
            Quantity::Speed,
        )?);
        out.extend(joint_histories(
            dir,
            "joint_torques",
            formats,
            &format!("Drive torques and forces ({law})"),
            &report.profiles,
            Quantity::Torque,
        )?);
        let series = report
            .profiles
            .iter()
            .map(|e| {
                (
                    e.label.clone(),
                    e.histories
                        .t
                        .iter()
                        .copied()
                        .zip(e.relative_speed.iter().copied())
                        .collect(),
                )
            })
            .collect();
        out.extend(line_plot(
            dir,
            "relative_speed",
            formats,
            &LinePlot {
                title: "Speed of the tool relative to the table".into(),
                x_label: "time (s)".into(),
                y_label: "relative speed (m/s)".into(),
                log_x: false,
                series,
            },
        )?);
    }
    if report.pareto.len() > 1 {
        out.extend(line_plot(
            dir,
            "pareto",
            formats,
            &pareto_plot(&report.pareto),
        )?);
    }
    if !report.corner.is_empty() {
        out.extend(line_plot(
            dir,
            "sharpness",
            formats,
            &corner_plot(
                &report.corner,
                report.corner_robot_alone.as_ref().map(|b| b.duration),
            ),
        )?);
    }
    Ok(out)
}
