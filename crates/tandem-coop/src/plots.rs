//! The paper-style figures of a plan as PNG and SVG (feature `plots`): the phase plane with the
//! maximum velocity curve and the switching points, the load shares, the end-effector forces
//! and every arm's joint torques against their limits (Moon & Ahmad's Figures 5 to 7), drawn
//! from [`FigureData`].
//!
//! `plotters`' bitmap and SVG backends and tandem-plot's bundled font need no system library.

use crate::figures::{FigureData, Panel};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

use tandem_plot::{COLORS, DrawResult, err};

/// Writes every panel of `fig` as `<dir>/<name>_<k>_<slug>.{png,svg}` (for each format in
/// `formats`: `"png"`, `"svg"`); returns the files written.
pub fn write_figures(
    fig: &FigureData,
    dir: &Path,
    name: &str,
    formats: &[String],
) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create '{}': {e}", dir.display()))?;
    let mut written = Vec::new();
    for (k, panel) in fig.panels.iter().enumerate() {
        let slug: String = panel
            .title
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '_'
                }
            })
            .collect::<String>()
            .split('_')
            .filter(|w| !w.is_empty())
            .take(4)
            .collect::<Vec<_>>()
            .join("_");
        let stem = format!("{name}_{k}_{slug}");
        written.extend(tandem_plot::write_formats(
            dir,
            &stem,
            formats,
            (900, 560),
            &|root| draw_panel(root, &fig.title, panel),
            &|root| draw_panel(root, &fig.title, panel),
        )?);
    }
    Ok(written)
}

fn draw_panel<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panel: &Panel,
) -> DrawResult {
    // Torque panels come in (torque, limit) pairs: one colour per joint, the limits +- thin.
    let paired = panel.title.starts_with("joint torques");
    let values = panel.series.iter().flat_map(|s| {
        s.y.iter()
            .flat_map(move |v| [*v, if paired { -*v } else { *v }])
    });
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !(lo.is_finite() && hi > lo) {
        (lo, hi) = (lo.min(0.0) - 1.0, hi.max(0.0) + 1.0);
    }
    let (lo, hi) = tandem_plot::padded(lo, hi, 0.05);
    let (xr, yr) = (tandem_plot::axis(0.0, 1.0), tandem_plot::axis(lo, hi));
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{title}: {}", panel.title), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(xr.clone(), yr.clone())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    for (i, s) in panel.series.iter().enumerate() {
        let c = COLORS[if paired { i / 2 } else { i } % COLORS.len()];
        let limit = paired && i % 2 == 1;
        let width = if limit { 1 } else { 2 };
        let pts: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.y)
                .filter(|(_, y)| y.is_finite())
                .map(|(x, y)| tandem_plot::on_chart(&xr, &yr, (*x, *y)))
                .collect();
        if limit {
            let neg: Vec<(f64, f64)> = pts.iter().map(|(x, y)| (*x, -*y)).collect();
            chart
                .draw_series(LineSeries::new(neg, c.stroke_width(width)))
                .map_err(err)?;
        }
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(width)))
            .map_err(err)?
            .label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], c.stroke_width(width)));
    }
    chart
        .draw_series(
            panel
                .marks
                .iter()
                .map(|(x, y, _)| Circle::new((*x, *y), 6, BLACK.filled())),
        )
        .map_err(err)?;
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    Ok(())
}
