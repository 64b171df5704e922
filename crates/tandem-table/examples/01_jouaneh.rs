//! Jouaneh et al.'s robot and positioning table: runs a robot-and-table scenario file (read by
//! tandem-scenario) and prints what it found, as one JSON object with `--json` (the object `tandem solve <scenario> --json`
//! prints: `splits`, `best`, `timing`, ...), else a readable summary; writes the plots (heat
//! maps of time and energy over the split, joint speed and torque histories, the relative
//! speed, and, when the scenario asks for them, the time-energy trade-off and the sharp-corner
//! strategy's times against sharpness) into the scenario's output folder.
//!
//!     cargo run --release -p tandem-table --example 01_jouaneh -- scenarios/jouaneh_line_constant.toml --json

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::io::Write;
use std::sync::Mutex;
use tandem_scenario::Scenario;
use tandem_table::{Progress, plots, run_searches};

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let json = args.iter().any(|a| a == "--json");
    let files: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let [file] = files.as_slice() else {
        return Err("usage: 01_jouaneh <scenario.toml> [--json]".into());
    };
    let Scenario::Table(scenario) = Scenario::load(file).map_err(|e| e.to_string())? else {
        return Err(format!("{file} is not a robot-and-table scenario"));
    };
    let (plan, output) = (&scenario.plan, &scenario.output);
    let folder = output.folder.clone().unwrap_or_default();
    // A one-line progress report on stderr (the CLI draws a bar from the same callback).
    let last = Mutex::new((String::new(), 0usize));
    let progress = |p: Progress| {
        if let Ok(mut l) = last.lock() {
            let phase = format!("{:?}", p.phase).to_lowercase();
            if phase != l.0 || p.done >= l.1 + 10 || p.done == p.total {
                *l = (phase.clone(), p.done);
                eprint!("\r{phase}: {}/{}      ", p.done, p.total);
                let _ = std::io::stderr().flush();
            }
        }
    };
    let report = run_searches(plan, &progress).map_err(|e| e.to_string())?;
    eprintln!();
    let written = plots::write_report_plots(&report, &folder, &output.plots)?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?
        );
    } else {
        summary(&report);
    }
    for f in written {
        eprintln!("wrote {}", f.display());
    }
    Ok(())
}

fn summary(r: &tandem_table::Report) {
    let show = |name: &str, b: &Option<tandem_table::Best>| match b {
        Some(b) => println!(
            "{name:<14} a = {:.3}, b = {:.3}: {:.4} s, {:.1} J",
            b.a,
            b.b,
            b.duration,
            b.energy.unwrap_or(f64::NAN)
        ),
        None => println!("{name:<14} -"),
    };
    println!(
        "{} ({} torque limits, {} stages, a1 = {}, a2 = {})",
        r.scenario, r.torque_speed, r.stages, r.time_weight, r.energy_weight
    );
    show("robot alone", &r.robot_alone);
    show("table alone", &r.table_alone);
    show("best on grid", &r.best);
    show("refined", &r.refined);
    if let Some(v) = &r.varying {
        println!(
            "varying split  a = {:?}, b = {:?}: {:.4} s ({:.2} % better than constant)",
            v.a,
            v.b,
            v.duration.unwrap_or(f64::NAN),
            100.0 * v.improvement
        );
    }
    for c in &r.cross_check {
        println!(
            "cross-check    {}: {:.4} s, DP {:.4} s ({:+.2} %)",
            c.optimum.method,
            c.optimum.duration.unwrap_or(f64::NAN),
            c.dp_duration.unwrap_or(f64::NAN),
            100.0 * c.relative_gap.unwrap_or(f64::NAN)
        );
    }
    for p in &r.pareto {
        println!(
            "pareto a2 = {:<8} {:.4} s, {:.1} J",
            p.energy_weight,
            p.duration.unwrap_or(f64::NAN),
            p.energy.unwrap_or(f64::NAN)
        );
    }
    if let Some(b) = &r.corner_robot_alone {
        println!(
            "robot alone on the sharp corner ({} stages): {:.4} s",
            r.corner_stages, b.duration
        );
    }
    for c in &r.corner {
        println!(
            "sharpness {:>8.0}: coordinated {:.4} s, robot alone on its smoothed path {:.4} s",
            c.sharpness,
            c.coordinated.duration.unwrap_or(f64::NAN),
            c.robot_alone.duration.unwrap_or(f64::NAN)
        );
    }
    let infeasible = r.splits.iter().filter(|s| !s.is_solved()).count();
    println!(
        "{} splits, {infeasible} not solved; search {:.0} ms, total {:.0} ms on {} threads",
        r.splits.len(),
        r.timing.search_ms,
        r.timing.total_ms,
        r.timing.threads
    );
}
