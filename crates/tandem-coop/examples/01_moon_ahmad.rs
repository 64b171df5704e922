//! Solves a cooperative scenario (Moon & Ahmad's examples in `scenarios/moon_ahmad_*.toml`) and
//! prints a summary or the JSON object `tandem solve --json` prints.
//!
//! ```text
//! cargo run --release -p tandem-coop --example 01_moon_ahmad -- scenarios/moon_ahmad_5_1.toml \
//!     [--method lpp-ni|lpp-ra|old|old-ni] [--json] [--repeat K] [--stages N] [--figures out.json]
//! ```
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use tandem_coop::{
    CoopPlan, ReportSettings, Timing, figure_data, load_scenario, plan, report, solve_json,
};

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mut file = None;
    let (mut method, mut json, mut repeat, mut stages, mut figures) = (None, false, 1, None, None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--method" => method = args.next(),
            "--json" => json = true,
            "--repeat" => repeat = args.next().ok_or("--repeat needs a number")?.parse()?,
            "--stages" => stages = Some(args.next().ok_or("--stages needs a number")?.parse()?),
            "--figures" => figures = args.next(),
            _ if file.is_none() => file = Some(a),
            other => return Err(format!("unknown argument '{other}'").into()),
        }
    }
    let file = file.ok_or("usage: 01_moon_ahmad <scenario.toml> [--method m] [--json]")?;
    let loaded = load_scenario(&file)?;
    let sys = loaded.spec.build(&loaded.dir)?;
    let (m, mut st) = loaded.spec.plan_settings(method.as_deref())?;
    if let Some(n) = stages {
        st.stages = n;
    }
    let plans: Vec<CoopPlan> = (0..repeat.max(1))
        .map(|_| plan(&sys, m, &st))
        .collect::<Result<_, _>>()?;
    let timing = Timing::from_plans(&plans.iter().collect::<Vec<_>>());
    let last = plans.last().ok_or("no plan")?;
    let rep = last
        .profile()
        .map(|_| report(&sys, last, &ReportSettings::default()))
        .transpose()?;
    let value = solve_json(&loaded.name, &sys, last, rep.as_ref(), timing)?;
    if let (Some(path), Some(rep)) = (figures, rep.as_ref()) {
        let fig = figure_data(&format!("{} ({})", loaded.name, m.name()), &sys, last, rep)?;
        std::fs::write(&path, serde_json::to_string_pretty(&fig)?)?;
    }
    if json {
        println!("{}", serde_json::to_string(&value)?);
        return Ok(());
    }
    println!("{}: {} ({:?})", loaded.name, m.name(), last.engine);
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
                timing.solve_ms_median,
                timing.rows_ms_median,
                timing.planner_ms_median,
                timing.repeats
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
        _ => println!("  {}", value["message"]),
    }
    Ok(())
}
