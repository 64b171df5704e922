//! The optimal-control figures, every case of the sweep overlaid as in Korayem et al.: joint
//! angles, joint speeds, torques against their moving bounds (dashed, the case's colour), the
//! deflection of each link, and the plane (the end effector's and the base's paths, with
//! snapshots of the arm of the last case).

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use tandem_ocp::ocp::study::CaseReport;
use tandem_plot::{COLORS, DrawResult, axis, err, finite_range, on_chart, padded, write_formats};
use tandem_scenario::ocp::OcpScenario;

/// One line of a panel.
struct Line {
    values: Vec<f64>,
    color: usize,
    dashed: bool,
}

/// One panel: a quantity over time.
struct Panel {
    title: String,
    lines: Vec<Line>,
}

/// A figure of panels over the shared time axis, with a legend of the cases.
struct Panels {
    title: String,
    y_label: String,
    t: Vec<f64>,
    legend: Vec<String>,
    panels: Vec<Panel>,
}

fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    labels: &[String],
) -> DrawResult {
    let w = area.dim_in_pixel().0 as i32;
    let centre = plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Center,
        plotters::style::text_anchor::VPos::Top,
    );
    area.draw(&Text::new(
        title.to_string(),
        (w / 2, 10),
        ("sans-serif", 26).into_font().color(&BLACK).pos(centre),
    ))
    .map_err(err)?;
    let step = 150;
    let x0 = w / 2 - step * labels.len() as i32 / 2;
    for (k, label) in labels.iter().enumerate() {
        let x = x0 + step * k as i32;
        area.draw(&PathElement::new(
            vec![(x, 56), (x + 30, 56)],
            COLORS[k % COLORS.len()].stroke_width(3),
        ))
        .map_err(err)?;
        area.draw(&Text::new(
            label.clone(),
            (x + 36, 47),
            ("sans-serif", 17).into_font(),
        ))
        .map_err(err)?;
    }
    Ok(())
}

fn draw_panels<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &Panels) -> DrawResult {
    let (top, body) = root.split_vertically(80);
    legend(&top, &f.title, &f.legend)?;
    let cols = if f.panels.len() > 1 { 2 } else { 1 };
    let rows = f.panels.len().div_ceil(cols).max(1);
    let areas = body.split_evenly((rows, cols));
    let (t0, t1) = finite_range(f.t.iter().copied());
    for (area, p) in areas.iter().zip(&f.panels) {
        let (lo, hi) = finite_range(p.lines.iter().flat_map(|l| l.values.iter().copied()));
        let (lo, hi) = padded(lo, hi, 0.06);
        let (xr, yr) = (axis(t0, t1), axis(lo, hi));
        let at = |q: (f64, f64)| on_chart(&xr, &yr, q);
        let mut chart = ChartBuilder::on(area)
            .caption(&p.title, ("sans-serif", 20))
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
            .draw()
            .map_err(err)?;
        for l in &p.lines {
            let color = COLORS[l.color % COLORS.len()];
            let points: Vec<(f64, f64)> =
                f.t.iter()
                    .copied()
                    .zip(l.values.iter().copied())
                    .map(at)
                    .collect();
            if l.dashed {
                chart
                    .draw_series(DashedLineSeries::new(points, 7, 5, color.stroke_width(1)))
                    .map_err(err)?;
            } else {
                chart
                    .draw_series(LineSeries::new(points, color.stroke_width(2)))
                    .map_err(err)?;
            }
        }
    }
    Ok(())
}

fn write_panels(
    dir: &Path,
    stem: &str,
    formats: &[String],
    f: &Panels,
) -> Result<Vec<PathBuf>, String> {
    let rows = f.panels.len().div_ceil(2).max(1) as u32;
    write_formats(
        dir,
        stem,
        formats,
        (1400, 80 + 330 * rows),
        &|root| draw_panels(root, f),
        &|root| draw_panels(root, f),
    )
}

/// The plane: the end effector's path per case, the base point F's path, and snapshots of the
/// arm of the last case (links as lines from F through the joints to the tip).
fn draw_plane<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    labels: &[String],
    cases: &[CaseReport],
) -> DrawResult {
    let (top, body) = root.split_vertically(80);
    legend(
        &top,
        "End effector and base in the plane (arm of the last case every 0.25 s, grey)",
        labels,
    )?;
    let pts = cases.iter().flat_map(|c| {
        let tr = &c.trajectory;
        tr.joints
            .iter()
            .flatten()
            .copied()
            .chain(tr.base.iter().map(|b| [b[0], b[1]]))
    });
    let (xs, ys): (Vec<f64>, Vec<f64>) = pts.map(|p| (p[0], p[1])).unzip();
    let (x0, x1) = finite_range(xs.into_iter());
    let (y0, y1) = finite_range(ys.into_iter());
    // Equal scales: widen the shorter span to the body's aspect.
    let (w, h) = body.dim_in_pixel();
    let aspect = f64::from(w.saturating_sub(90).max(1)) / f64::from(h.saturating_sub(60).max(1));
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let half_x = (0.5 * (x1 - x0)).max(0.5 * (y1 - y0) * aspect) * 1.08;
    let half_y = half_x / aspect;
    let (xr, yr) = (
        axis(cx - half_x, cx + half_x),
        axis(cy - half_y, cy + half_y),
    );
    let mut chart = ChartBuilder::on(&body)
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(xr.clone(), yr.clone())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    let at = |p: [f64; 2]| on_chart(&xr, &yr, (p[0], p[1]));
    if let Some(last) = cases.last() {
        let tr = &last.trajectory;
        let tf = tr.t.last().copied().unwrap_or(0.0);
        let snapshots = (tf / 0.25).round().max(1.0) as usize;
        for s in 0..=snapshots {
            let t = tf * s as f64 / snapshots as f64;
            let k =
                tr.t.iter()
                    .position(|&ti| ti >= t - 1e-9)
                    .unwrap_or(tr.t.len() - 1);
            chart
                .draw_series(LineSeries::new(
                    tr.joints[k].iter().copied().map(at),
                    RGBColor(150, 150, 150).stroke_width(2),
                ))
                .map_err(err)?;
            chart
                .draw_series(
                    tr.joints[k]
                        .iter()
                        .map(|&p| Circle::new(at(p), 3, RGBColor(110, 110, 110).filled())),
                )
                .map_err(err)?;
        }
        chart
            .draw_series(DashedLineSeries::new(
                tr.base.iter().map(|b| at([b[0], b[1]])),
                8,
                5,
                BLACK.stroke_width(2),
            ))
            .map_err(err)?;
    }
    for (k, c) in cases.iter().enumerate() {
        chart
            .draw_series(LineSeries::new(
                c.trajectory.end_effector.iter().copied().map(at),
                COLORS[k % COLORS.len()].stroke_width(2),
            ))
            .map_err(err)?;
    }
    Ok(())
}

/// Writes every figure of `cases` in `dir` (for each of `formats`); returns the files.
pub fn write_all(
    dir: &Path,
    formats: &[String],
    scenario: &OcpScenario,
    cases: &[CaseReport],
) -> Result<Vec<PathBuf>, String> {
    if formats.is_empty() || cases.is_empty() {
        return Ok(Vec::new());
    }
    let arm = &scenario.task.system.arm;
    let (na, n) = (arm.n_arm(), arm.n_links());
    let t = cases[0].trajectory.t.clone();
    let labels: Vec<String> = cases
        .iter()
        .map(|c| format!("w = {}", c.figures.weight))
        .collect();
    let per_joint =
        |title: &str, value: &dyn Fn(&CaseReport, usize, usize) -> f64, bounds: bool| {
            (0..n)
                .map(|j| {
                    let mut lines = Vec::new();
                    for (k, c) in cases.iter().enumerate() {
                        let m = c.trajectory.t.len();
                        lines.push(Line {
                            values: (0..m).map(|i| value(c, i, j)).collect(),
                            color: k,
                            dashed: false,
                        });
                        if bounds {
                            for side in [&c.trajectory.lower, &c.trajectory.upper] {
                                lines.push(Line {
                                    values: side.iter().map(|b| b[j]).collect(),
                                    color: k,
                                    dashed: true,
                                });
                            }
                        }
                    }
                    Panel {
                        title: format!("{title} {}", j + 1),
                        lines,
                    }
                })
                .collect::<Vec<_>>()
        };
    let figure = |title: &str, y_label: &str, panels: Vec<Panel>| Panels {
        title: title.into(),
        y_label: y_label.into(),
        t: t.clone(),
        legend: labels.clone(),
        panels,
    };
    let mut files = Vec::new();
    let angles = figure(
        "Joint angles",
        "angle (deg)",
        per_joint(
            "joint",
            &|c, i, j| c.trajectory.samples.x[i][j].to_degrees(),
            false,
        ),
    );
    files.extend(write_panels(dir, "joint_angles", formats, &angles)?);
    let speeds = figure(
        "Joint speeds",
        "speed (rad/s)",
        per_joint("joint", &|c, i, j| c.trajectory.samples.x[i][na + j], false),
    );
    files.extend(write_panels(dir, "joint_speeds", formats, &speeds)?);
    let torques = figure(
        "Joint torques and their motor bounds (dashed)",
        "torque (N m)",
        per_joint("joint", &|c, i, j| c.trajectory.samples.u[i][j], true),
    );
    files.extend(write_panels(dir, "joint_torques", formats, &torques)?);
    if arm.n_modes() > 0 {
        let deflections = figure(
            "Largest deflection along each link",
            "deflection (mm)",
            per_joint(
                "link",
                &|c, i, j| 1e3 * c.trajectory.deflection[i][j],
                false,
            ),
        );
        files.extend(write_panels(dir, "deflections", formats, &deflections)?);
    }
    files.extend(write_formats(
        dir,
        "plane",
        formats,
        (1200, 900),
        &|root| draw_plane(root, &labels, cases),
        &|root| draw_plane(root, &labels, cases),
    )?);
    Ok(files)
}
