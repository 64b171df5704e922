//! Draws Moon & Ahmad-style figures (phase plane with the maximum velocity curve and the
//! switching points, load shares, end-effector forces, joint torques against their limits) of a
//! cooperative scenario as PNG and SVG files, with `tandem_coop::plots`. Pure Rust: plotters
//! with the DejaVu Sans font bundled in the CLI crate; no system library.
//!
//! ```text
//! cargo run --release -p tandem-coop --example 02_figures -- scenarios/moon_ahmad_5_1.toml \
//!     [--method lpp-ni|lpp-ra|old|old-ni] [--out folder]
//! ```
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use tandem_coop::{ReportSettings, figure_data, plan, plots, report};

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
    let over = tandem_scenario::Overrides {
        method,
        ..Default::default()
    };
    let tandem_scenario::Scenario::Coop(s) = tandem_scenario::Scenario::load_with(&file, &over)?
    else {
        return Err(format!("{file} is not a cooperative scenario").into());
    };
    let (sys, m) = (&s.system, s.method);
    let p = plan(sys, m, &s.settings)?;
    let rep = report(sys, &p, &ReportSettings::default())?;
    let fig = figure_data(&format!("{} ({})", s.name, m.name()), sys, &p, &rep)?;
    let formats = vec!["png".to_string(), "svg".to_string()];
    for f in plots::write_figures(&fig, std::path::Path::new(&out), &s.name, &formats)? {
        println!("{}", f.display());
    }
    Ok(())
}
