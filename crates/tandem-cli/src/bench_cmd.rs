//! `tandem bench`: the bundled benchmark problems at N = 100, 1000 and 10000 with every
//! applicable planner; a table a person can compare with the peers' figures (and `--json`).
//!
//! Times are in-process: building the constraint rows plus solving, median and minimum over
//! the repeats, file loading excluded (as `tandem solve --repeat`). Build with `--release`.

use crate::exit::CliError;
use serde_json::json;
use std::path::{Path, PathBuf};
use tandem_scenario::plan::run_planner;
use tandem_scenario::{Overrides, Scenario};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::{Grid, Method, Outcome};

/// Arguments of `tandem bench`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  cargo run --release -p tandem-cli -- bench
  tandem bench --sizes 1000 --methods ra --repeat 50 --json

Problems: every .json file of bench/problems/ (or --problems DIR). Planners: RA where every
limit is linear in (sddot, sdot^2), NI and DP always.")]
pub struct BenchArgs {
    /// Folder of benchmark problem files.
    #[arg(long)]
    pub problems: Option<PathBuf>,
    /// Numbers of stages.
    #[arg(long, value_delimiter = ',', default_values_t = [100usize, 1000, 10000])]
    pub sizes: Vec<usize>,
    /// Planners to time (ra, ni, dp); default every applicable one.
    #[arg(long, value_delimiter = ',')]
    pub methods: Vec<String>,
    /// Repeats per case (the median and minimum are reported).
    #[arg(long, default_value_t = 5)]
    pub repeat: usize,
    /// Print one JSON object on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
    /// Skip the papers' examples (Moon & Ahmad 5.1 with LPP and OLD, Jouaneh et al.'s 11 x 11
    /// split grid).
    #[arg(long)]
    pub no_papers: bool,
}

fn problems_dir(arg: &Option<PathBuf>) -> Result<PathBuf, CliError> {
    if let Some(p) = arg {
        return Ok(p.clone());
    }
    checkout_dir("bench/problems").ok_or_else(|| {
        CliError::input(
            "no bench/problems folder here: run from the Tandem checkout or give --problems DIR",
        )
    })
}

/// A folder of the checkout: relative to the working directory, else to the sources.
fn checkout_dir(rel: &str) -> Option<PathBuf> {
    let here = PathBuf::from(rel);
    if here.is_dir() {
        return Some(here);
    }
    let built = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel);
    built.is_dir().then_some(built)
}

/// Median and minimum (ms) of `repeat` runs of `f`, and its last result.
fn time<T>(
    repeat: usize,
    mut f: impl FnMut() -> Result<T, CliError>,
) -> Result<(T, f64, f64), CliError> {
    let mut times = Vec::with_capacity(repeat);
    let mut last = None;
    for _ in 0..repeat.max(1) {
        let start = std::time::Instant::now();
        last = Some(f()?);
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    let last = last.ok_or_else(|| CliError::internal("no run"))?;
    Ok((last, median, times[0]))
}

/// The papers' examples, timed next to what the papers report.
fn papers(repeat: usize) -> Result<Vec<serde_json::Value>, CliError> {
    let Some(dir) = checkout_dir("scenarios") else {
        return Ok(Vec::new());
    };
    let input = |e: &dyn std::fmt::Display| CliError::input(e.to_string());
    let mut out = Vec::new();
    // Moon & Ahmad 5.1: LPP (the paper: 5.78 s for 108 phase-plane steps on a Gould NP1) and
    // OLD (0.8 s for 79 steps), here on the scenario's 100 stages.
    let moon = dir.join("moon_ahmad_5_1.toml");
    for (method, paper_s, paper_what) in [
        ("lpp-ra", 5.78, "LPP, 108 steps"),
        ("lpp-ni", 5.78, "LPP, 108 steps"),
        ("old", 0.8, "OLD, 79 steps"),
    ] {
        let over = Overrides {
            method: Some(method.into()),
            ..Overrides::default()
        };
        let Scenario::Coop(s) = Scenario::load_with(&moon, &over)? else {
            return Err(CliError::internal("moon_ahmad_5_1.toml is not cooperative"));
        };
        let settings = &s.settings;
        let (plan, median, min) = time(repeat, || {
            tandem_coop::plan(&s.system, s.method, settings).map_err(|e| input(&e))
        })?;
        out.push(json!({
            "example": "moon_ahmad_5_1",
            "method": method,
            "stages": settings.stages,
            "duration": plan.duration,
            "paper_duration": 0.339,
            "timing": {"solve_ms_median": median, "solve_ms_min": min},
            "paper_compute_s": paper_s,
            "paper_compute": format!("{paper_what}, Gould NP1, 1990"),
        }));
    }
    // Jouaneh et al.: the 11 x 11 split grid of the straight line, about 30 stages per path
    // (the paper gives no computation time; the goal is well under 1 s).
    for name in ["jouaneh_line_constant", "jouaneh_line_variable"] {
        let Scenario::Table(scenario) = Scenario::load(dir.join(format!("{name}.toml")))? else {
            return Err(CliError::internal(format!(
                "{name}.toml is not a robot-and-table scenario"
            )));
        };
        let plan = &scenario.plan;
        let (search, median, min) = time(repeat, || {
            plan.study
                .search(&plan.grid, &tandem_table::no_progress)
                .map_err(|e| input(&e))
        })?;
        let best = search.best();
        out.push(json!({
            "example": name,
            "method": "dp over 11 x 11 splits",
            "stages": plan.study.settings.stages,
            "duration": best.and_then(|b| b.duration),
            "best_split": best.map(|b| [b.a, b.b]),
            "timing": {"solve_ms_median": median, "solve_ms_min": min},
            "paper_compute_s": null,
            "paper_compute": "not reported; goal: well under 1 s for the grid",
        }));
    }
    // Korayem et al.: the four-case weight sweep of the optimal-control scenarios, from the
    // default guess, without the checks (the paper gives no computation time; the goal is under
    // 1 s with rigid links and 5 s with flexible ones). "stages": the final mesh's nodes of the
    // last case; "duration": the motion's t_f.
    for name in ["korayem_rigid", "korayem_flexible"] {
        let Scenario::Ocp(scenario) = Scenario::load(dir.join(format!("{name}.toml")))? else {
            return Err(CliError::internal(format!(
                "{name}.toml is not an optimal-control scenario"
            )));
        };
        let task = &scenario.task;
        let mut times = Vec::with_capacity(repeat.max(1));
        let mut cases = Vec::new();
        for _ in 0..repeat.max(1) {
            let (solved, timing) = task.solve_timed(&mut |_, _| {}).map_err(|e| input(&e))?;
            times.push(timing.sweep_ms);
            cases = solved;
        }
        times.sort_by(f64::total_cmp);
        let converged = cases.iter().all(|c| c.figures.status == "converged");
        out.push(json!({
            "example": name,
            "method": "PMP, collocation",
            "stages": cases.last().map(|c| c.figures.solver.nodes),
            "duration": task.t_final,
            "cases": cases.len(),
            "converged": converged,
            "costs": cases.iter().map(|c| c.figures.cost).collect::<Vec<_>>(),
            "timing": {"solve_ms_median": times[times.len() / 2], "solve_ms_min": times[0]},
            "paper_compute_s": null,
            "paper_compute": "not reported; goal: the four cases under 1 s rigid, 5 s flexible",
        }));
    }
    Ok(out)
}

/// Planners of this build.
const BUILT: [Method; 3] = [Method::Ra, Method::Ni, Method::Dp];

/// Runs `tandem bench`.
pub fn run(args: &BenchArgs) -> Result<serde_json::Value, CliError> {
    let dir = problems_dir(&args.problems)?;
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| CliError::input(format!("{}: {e}", dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(CliError::input(format!(
            "{}: no .json problem files",
            dir.display()
        )));
    }
    let wanted: Vec<Method> = if args.methods.is_empty() {
        BUILT.to_vec()
    } else {
        args.methods
            .iter()
            .map(|m| {
                m.parse::<tandem_scenario::methods::ArmMethod>()
                    .map(|m| m.0)
                    .map_err(|e| CliError::input(format!("--methods: {e}")))
            })
            .collect::<Result<_, _>>()?
    };
    if args.repeat == 0 {
        return Err(CliError::input("--repeat: must be at least 1"));
    }
    let mut loaded = Vec::new();
    for f in &files {
        loaded.push(load_problem_file(f).map_err(|e| CliError::input(e.to_string()))?);
    }
    let mut cases = Vec::new();
    for l in &loaded {
        for &n in &args.sizes {
            for &m in &wanted {
                if m == Method::Ra && l.problem.is_speed_dependent() {
                    continue;
                }
                if !BUILT.contains(&m) {
                    continue;
                }
                cases.push((l, n, m));
            }
        }
    }
    let show = crate::progress::enabled(args.quiet, args.json);
    let pb = crate::progress::bar(show, cases.len() as u64, "benchmarking");
    let mut rows = Vec::new();
    let dp = tandem_topp::planners::dp::DpSettings::default();
    for (l, n, m) in cases {
        pb.set_message(format!("{} N={n} {}", l.spec.name, m.name()));
        let grid = Grid::uniform(l.problem.path.domain(), n)
            .map_err(|e| CliError::input(format!("--sizes: {e}")))?;
        let run = run_planner(&l.problem, &grid, m, &dp, args.repeat)?;
        let duration = match &run.outcome {
            Outcome::Solved(p) => Some(p.duration()),
            Outcome::Infeasible(_) => None,
        };
        rows.push(json!({
            "problem": l.spec.name,
            "stages": n,
            "method": m.name(),
            "status": if duration.is_some() { "optimal" } else { "infeasible" },
            "duration": duration,
            "timing": run.timing,
        }));
        pb.inc(1);
    }
    pb.finish_and_clear();
    let examples = if args.no_papers {
        Vec::new()
    } else {
        papers(args.repeat)?
    };
    if !args.json && !args.quiet {
        println!(
            "{:<22} {:>7} {:<6} {:>13} {:>12} {:>12}",
            "problem", "N", "method", "duration (s)", "median (ms)", "min (ms)"
        );
        for r in &rows {
            println!(
                "{:<22} {:>7} {:<6} {:>13} {:>12.3} {:>12.3}",
                r["problem"].as_str().unwrap_or(""),
                r["stages"],
                r["method"].as_str().unwrap_or(""),
                r["duration"]
                    .as_f64()
                    .map(|d| format!("{d:.6}"))
                    .unwrap_or_else(|| "infeasible".into()),
                r["timing"]["solve_ms_median"].as_f64().unwrap_or(f64::NAN),
                r["timing"]["solve_ms_min"].as_f64().unwrap_or(f64::NAN),
            );
        }
        println!(
            "(rows + solve, in process; {} repeats each{})",
            args.repeat,
            if cfg!(debug_assertions) {
                "; this is a debug build: use --release for real figures"
            } else {
                ""
            }
        );
        if !examples.is_empty() {
            println!();
            println!(
                "{:<24} {:<24} {:>7} {:>13} {:>12} {:>12}   the paper",
                "example", "method", "stages", "duration (s)", "median (ms)", "min (ms)"
            );
            for r in &examples {
                let paper = match r["paper_compute_s"].as_f64() {
                    Some(t) => format!("{t} s ({})", r["paper_compute"].as_str().unwrap_or("")),
                    None => r["paper_compute"].as_str().unwrap_or("").to_string(),
                };
                println!(
                    "{:<24} {:<24} {:>7} {:>13} {:>12.3} {:>12.3}   {paper}",
                    r["example"].as_str().unwrap_or(""),
                    r["method"].as_str().unwrap_or(""),
                    r["stages"],
                    r["duration"]
                        .as_f64()
                        .map(|d| format!("{d:.6}"))
                        .unwrap_or_else(|| "-".into()),
                    r["timing"]["solve_ms_median"].as_f64().unwrap_or(f64::NAN),
                    r["timing"]["solve_ms_min"].as_f64().unwrap_or(f64::NAN),
                );
            }
        }
    }
    Ok(json!({
        "status": "ok",
        "repeats": args.repeat,
        "release_build": !cfg!(debug_assertions),
        "results": rows,
        "papers": examples,
    }))
}
