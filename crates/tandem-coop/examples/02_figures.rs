//! Draws Moon & Ahmad-style figures (phase plane with the maximum velocity curve and the
//! switching points, load shares, end-effector forces, joint torques against their limits) of a
//! cooperative scenario as PNG files, from `tandem_coop::figure_data`. Pure Rust: plotters with
//! the DejaVu Sans font bundled in the CLI crate; no system library.
//!
//! ```text
//! cargo run --release -p tandem-coop --example 02_figures -- scenarios/moon_ahmad_5_1.toml \
//!     [--method lpp-ni|lpp-ra|old|old-ni] [--out folder]
//! ```
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use plotters::prelude::*;
use plotters::style::FontStyle;
use tandem_coop::{ReportSettings, figure_data, load_scenario, plan, report};

static FONT: &[u8] = include_bytes!("../../tandem-cli/assets/fonts/DejaVuSans.ttf");

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (mut file, mut method, mut out) = (None, None, String::from("tandem-out/figures"));
    while let Some(a) = args.next() {
        match a.as_str() {
            "--method" => method = args.next(),
            "--out" => out = args.next().ok_or("--out needs a folder")?,
            _ => file = Some(a),
        }
    }
    let file = file.ok_or("usage: 02_figures <scenario.toml> [--method m] [--out folder]")?;
    let l = load_scenario(&file)?;
    let sys = l.spec.build(&l.dir)?;
    let (m, st) = l.spec.plan_settings(method.as_deref())?;
    let p = plan(&sys, m, &st)?;
    let rep = report(&sys, &p, &ReportSettings::default())?;
    let fig = figure_data(&format!("{} ({})", l.name, m.name()), &sys, &p, &rep)?;
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| "cannot load the bundled font")?;
    std::fs::create_dir_all(&out)?;
    let colors = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    for (k, panel) in fig.panels.iter().enumerate() {
        let path = format!("{out}/{}_{k}.png", l.name);
        let root = BitMapBackend::new(&path, (900, 560)).into_drawing_area();
        root.fill(&WHITE)?;
        let all = panel.series.iter().flat_map(|s| {
            s.y.iter().flat_map(|v| {
                [
                    *v,
                    if panel.title.starts_with("joint torques") {
                        -*v
                    } else {
                        *v
                    },
                ]
            })
        });
        let (mut lo, mut hi) = all
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if !(lo.is_finite() && hi > lo) {
            (lo, hi) = (lo.min(0.0) - 1.0, hi.max(0.0) + 1.0);
        }
        let pad = 0.05 * (hi - lo);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{}: {}", fig.title, panel.title),
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc(panel.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .label_style(("sans-serif", 14))
            .draw()?;
        // Torque panels come in (torque, limit) pairs: one colour per joint, the limits +- thin.
        let paired = panel.title.starts_with("joint torques");
        for (i, s) in panel.series.iter().enumerate() {
            let c = colors[if paired { i / 2 } else { i } % colors.len()];
            let limit = paired && i % 2 == 1;
            let width = if limit { 1 } else { 2 };
            let pts: Vec<(f64, f64)> =
                s.x.iter()
                    .zip(&s.y)
                    .filter(|(_, y)| y.is_finite())
                    .map(|(x, y)| (*x, *y))
                    .collect();
            if limit {
                let neg: Vec<(f64, f64)> = pts.iter().map(|(x, y)| (*x, -*y)).collect();
                chart.draw_series(LineSeries::new(neg, c.stroke_width(width)))?;
            }
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(width)))?
                .label(s.label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 18, y)], c.stroke_width(width))
                });
        }
        chart.draw_series(
            panel
                .marks
                .iter()
                .map(|(x, y, _)| Circle::new((*x, *y), 6, BLACK.filled())),
        )?;
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
        root.present()?;
        println!("{path}");
    }
    Ok(())
}
