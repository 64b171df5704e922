//! Plots as SVG and PNG, drawn with `plotters` and tandem-plot's bundled font (no system
//! library or font is needed).
//!
//! * [`phase_plane`]: path speed `sdot` against `s`: the maximum velocity curve, the profiles of
//!   one or more planners, switching points.
//! * [`joint_panels`]: one panel per joint of a quantity over time (velocity, acceleration,
//!   torque) with its limits, which may vary with time (torque-speed laws).
//!
//! Later systems add their own figures here (load shares, grasp forces, split heat maps) with
//! the same helpers.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
pub use tandem_plot::COLORS;
use tandem_plot::{DrawResult, axis, err, finite_range, on_chart, padded, runs, write_formats};

const LIMIT_COLOR: RGBColor = RGBColor(200, 30, 30);
const MVC_COLOR: RGBColor = RGBColor(60, 60, 60);

/// One profile in the phase plane.
pub struct PhaseProfile {
    /// Legend label (`"ra: 1.234 s"`).
    pub label: String,
    /// Gridpoints.
    pub s: Vec<f64>,
    /// Path speeds there (1/s).
    pub sdot: Vec<f64>,
    /// Switching points `(s, sdot)`.
    pub switches: Vec<(f64, f64)>,
}

/// Everything the phase-plane figure shows.
pub struct PhasePlane {
    /// Figure title.
    pub title: String,
    /// Maximum velocity curve: `s` and the largest admissible `sdot` (NaN where no speed is
    /// admissible).
    pub mvc: (Vec<f64>, Vec<f64>),
    /// The profiles, the first is the main one.
    pub profiles: Vec<PhaseProfile>,
}

/// One joint's series and limits over time.
pub struct JointSeries {
    /// Joint name.
    pub name: String,
    /// Values at the sample times.
    pub values: Vec<f64>,
    /// Lower and upper limits at the sample times (None: no limit).
    pub limits: Option<(Vec<f64>, Vec<f64>)>,
}

/// A figure with one panel per joint.
pub struct JointPanels {
    /// Figure title.
    pub title: String,
    /// Y axis label with unit (`"velocity (rad/s)"`).
    pub y_label: String,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// One per joint.
    pub joints: Vec<JointSeries>,
}

fn draw_phase<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, p: &PhasePlane) -> DrawResult {
    let profile_max = p
        .profiles
        .iter()
        .flat_map(|q| q.sdot.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let mvc_max = p
        .mvc
        .1
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    // The MVC can shoot up where a joint barely moves; keep the profiles readable.
    let y_max = if profile_max > 0.0 {
        mvc_max.min(2.5 * profile_max).max(profile_max) * 1.08
    } else {
        mvc_max.max(1.0) * 1.08
    };
    let (s0, s1) = finite_range(
        p.mvc
            .0
            .iter()
            .copied()
            .chain(p.profiles.iter().flat_map(|q| q.s.iter().copied())),
    );
    let mut chart = ChartBuilder::on(root)
        .caption(&p.title, ("sans-serif", 26))
        .margin(20)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(axis(s0, s1), axis(0.0, y_max))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("path parameter s (-)")
        .y_desc("path speed ds/dt (1/s)")
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    let clip = |v: f64| v.min(y_max);
    let mut first = true;
    for run in runs(&p.mvc.0, &p.mvc.1) {
        let pts: Vec<(f64, f64)> = run.into_iter().map(|(a, b)| (a, clip(b))).collect();
        let series = chart
            .draw_series(LineSeries::new(pts, MVC_COLOR.stroke_width(2)))
            .map_err(err)?;
        if first {
            series.label("maximum velocity curve").legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], MVC_COLOR.stroke_width(2))
            });
            first = false;
        }
    }
    for (i, prof) in p.profiles.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let width = if i == 0 { 3 } else { 2 };
        let pts: Vec<(f64, f64)> = prof
            .s
            .iter()
            .zip(&prof.sdot)
            .map(|(a, b)| (*a, clip(*b)))
            .collect();
        if i == 0 {
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(width)))
                .map_err(err)?
                .label(&prof.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
                });
        } else {
            chart
                .draw_series(DashedLineSeries::new(pts, 10, 6, color.stroke_width(width)))
                .map_err(err)?
                .label(&prof.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(2))
                });
        }
    }
    let sw: Vec<(f64, f64)> = p
        .profiles
        .first()
        .map(|q| q.switches.clone())
        .unwrap_or_default();
    if !sw.is_empty() {
        chart
            .draw_series(sw.iter().map(|&(s, v)| {
                Circle::new((s, clip(v)), 7, ShapeStyle::from(&BLACK).stroke_width(2))
            }))
            .map_err(err)?
            .label("switching points")
            .legend(|(x, y)| Circle::new((x + 12, y), 6, ShapeStyle::from(&BLACK).stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(180, 180, 180))
        .label_font(("sans-serif", 18))
        // The profile comes down to the boundary speeds at both ends: the bottom middle is
        // usually free.
        .position(SeriesLabelPosition::LowerMiddle)
        .draw()
        .map_err(err)?;
    Ok(())
}

/// Writes the phase plane as `phase_plane.png` / `.svg` in `dir`.
pub fn phase_plane(dir: &Path, formats: &[String], p: &PhasePlane) -> Result<Vec<PathBuf>, String> {
    write_formats(
        dir,
        "phase_plane",
        formats,
        (1200, 750),
        &|root| draw_phase(root, p),
        &|root| draw_phase(root, p),
    )
}

fn draw_panels<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &JointPanels) -> DrawResult {
    let n = f.joints.len().max(1);
    let cols = if n == 1 { 1 } else { 2 };
    let rows = n.div_ceil(cols);
    let (title_area, body) = root.split_vertically(80);
    let w = title_area.dim_in_pixel().0 as i32;
    title_area
        .draw(&Text::new(
            f.title.clone(),
            (w / 2, 12),
            ("sans-serif", 26).into_font().color(&BLACK).pos(
                plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Top,
                ),
            ),
        ))
        .map_err(err)?;
    let legend_y = 58;
    let x0 = w / 2 - 170;
    title_area
        .draw(&PathElement::new(
            vec![(x0, legend_y), (x0 + 36, legend_y)],
            RGBColor(80, 80, 80).stroke_width(3),
        ))
        .map_err(err)?;
    title_area
        .draw(&Text::new(
            "value",
            (x0 + 44, legend_y - 9),
            ("sans-serif", 17).into_font(),
        ))
        .map_err(err)?;
    let x1 = x0 + 150;
    for k in 0..3 {
        let a = x1 + k * 13;
        title_area
            .draw(&PathElement::new(
                vec![(a, legend_y), (a + 8, legend_y)],
                LIMIT_COLOR.stroke_width(3),
            ))
            .map_err(err)?;
    }
    title_area
        .draw(&Text::new(
            "limit (dashed)",
            (x1 + 44, legend_y - 9),
            ("sans-serif", 17).into_font(),
        ))
        .map_err(err)?;
    let panels = body.split_evenly((rows, cols));
    let (t0, t1) = finite_range(f.t.iter().copied());
    for (k, area) in panels.iter().enumerate() {
        let Some(j) = f.joints.get(k) else {
            continue;
        };
        let mut vals: Vec<f64> = j.values.clone();
        if let Some((lo, hi)) = &j.limits {
            vals.extend(lo.iter().chain(hi).copied().filter(|v| v.is_finite()));
        }
        let (lo, hi) = finite_range(vals.into_iter());
        let (lo, hi) = padded(lo, hi, 0.08);
        let (xr, yr) = (axis(t0, t1), axis(lo, hi));
        let at = |p: (f64, f64)| on_chart(&xr, &yr, p);
        let mut chart = ChartBuilder::on(area)
            .caption(&j.name, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.clone(), yr.clone())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc(&f.y_label)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .x_labels(6)
            .y_labels(6)
            .draw()
            .map_err(err)?;
        let color = COLORS[k % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                f.t.iter().copied().zip(j.values.iter().copied()).map(at),
                color.stroke_width(2),
            ))
            .map_err(err)?;
        if let Some((lo_l, hi_l)) = &j.limits {
            for side in [lo_l, hi_l] {
                for run in runs(&f.t, side) {
                    chart
                        .draw_series(DashedLineSeries::new(
                            run.into_iter().map(at),
                            8,
                            5,
                            LIMIT_COLOR.stroke_width(2),
                        ))
                        .map_err(err)?;
                }
            }
        }
    }
    Ok(())
}

/// Writes a figure with one panel per joint as `stem.png` / `.svg` in `dir`.
pub fn joint_panels(
    dir: &Path,
    stem: &str,
    formats: &[String],
    f: &JointPanels,
) -> Result<Vec<PathBuf>, String> {
    let n = f.joints.len().max(1);
    let rows = if n == 1 { 1 } else { n.div_ceil(2) };
    let height = (80 + 290 * rows as u32).max(420);
    write_formats(
        dir,
        stem,
        formats,
        (1400, height),
        &|root| draw_panels(root, f),
        &|root| draw_panels(root, f),
    )
}
