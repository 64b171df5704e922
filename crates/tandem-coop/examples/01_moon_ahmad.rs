//! Solves a cooperative scenario (Moon & Ahmad's examples in `scenarios/moon_ahmad_*.toml`,
//! read by tandem-scenario) and prints a summary (`tandem solve <scenario> --json` prints the
//! JSON object).
//!
//! ```text
//! cargo run --release -p tandem-coop --example 01_moon_ahmad -- scenarios/moon_ahmad_5_1.toml \
//!     [--method lpp-ni|lpp-ra|old|old-ni] [--repeat K] [--stages N] [--figures out.json]
//! ```
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use tandem_coop::{CoopPlan, ReportSettings, figure_data, plan, report};
use tandem_scenario::{Overrides, Scenario};

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mut file = None;
    let (mut method, mut repeat, mut stages, mut figures) = (None, 1, None, None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--method" => method = args.next(),
            "--repeat" => repeat = args.next().ok_or("--repeat needs a number")?.parse()?,
            "--stages" => stages = Some(args.next().ok_or("--stages needs a number")?.parse()?),
            "--figures" => figures = args.next(),
            _ if file.is_none() => file = Some(a),
            other => return Err(format!("unknown argument '{other}'").into()),
        }
    }
    let file = file.ok_or("usage: 01_moon_ahmad <scenario.toml> [--method m] [--stages N]")?;
    let over = Overrides {
        method,
        gridpoints: stages,
        ..Overrides::default()
    };
    let Scenario::Coop(scenario) = Scenario::load_with(&file, &over)? else {
        return Err(format!("{file} is not a cooperative scenario").into());
    };
    let (name, sys, m) = (&scenario.name, &scenario.system, scenario.method);
    let plans: Vec<CoopPlan> = (0..repeat.max(1))
        .map(|_| plan(sys, m, &scenario.settings))
        .collect::<Result<_, _>>()?;
    let last = plans.last().ok_or("no plan")?;
    let rep = last
        .profile()
        .map(|_| report(sys, last, &ReportSettings::default()))
        .transpose()?;
    if let (Some(path), Some(rep)) = (figures, rep.as_ref()) {
        let fig = figure_data(&format!("{name} ({})", m.name()), sys, last, rep)?;
        std::fs::write(&path, serde_json::to_string_pretty(&fig)?)?;
    }
    let median = |f: &dyn Fn(&CoopPlan) -> f64| {
        let mut v: Vec<f64> = plans.iter().map(|p| f(p) * 1e3).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!("{name}: {} ({:?})", m.name(), last.engine);
    match (last.profile(), rep) {
        (Some(p), Some(rep)) => {
            println!(
                "  traversal time {:.2} ms on {} stages",
                last.duration * 1e3,
                p.u.len()
            );
            for sp in &p.switch_points {
                println!("  switching point at s = {:.4} ({:?})", sp.s, sp.kind);
            }
            println!(
                "  compute time {:.3} ms (rows {:.3} ms, planner {:.3} ms), median of {}",
                median(&|p| p.rows_seconds + p.solve_seconds),
                median(&|p| p.rows_seconds),
                median(&|p| p.solve_seconds),
                plans.len()
            );
            let c = &rep.check;
            println!(
                "  check: object equation residual {:.1e}, torque utilization {:.4}, violation {:.1e}, ok {}",
                c.object_equation_residual, c.torque_utilization, c.torque_violation, c.ok
            );
            println!(
                "  s      sdot    share({})",
                sys.arms
                    .iter()
                    .map(|a| a.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            let n = rep.gridpoints.len();
            for k in (0..n).step_by((n / 10).max(1)) {
                let g = &rep.gridpoints[k];
                let sh: Vec<String> = rep
                    .load_shares
                    .iter()
                    .map(|v| format!("{:.3}", v[k]))
                    .collect();
                println!(
                    "  {:.2}  {:6.3}  {}   {}",
                    g.s,
                    g.sdot,
                    sh.join("  "),
                    g.binding.join(" ")
                );
            }
        }
        _ => match &last.outcome {
            tandem_topp::Outcome::Infeasible(inf) => println!("  infeasible: {}", inf.message),
            tandem_topp::Outcome::Solved(_) => println!("  solved, not checked"),
        },
    }
    Ok(())
}
