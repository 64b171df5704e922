//! `tandem bench`: the bundled benchmark problems at N = 100, 1000 and 10000 with every
//! applicable planner; a table a person can compare with the peers' figures (and `--json`).
//!
//! Times are in-process: building the constraint rows plus solving, median and minimum over
//! the repeats, file loading excluded (as `tandem solve --repeat`). Build with `--release`.

use crate::exit::CliError;
use crate::plan::run_planner;
use serde_json::json;
use std::path::{Path, PathBuf};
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
}

fn problems_dir(arg: &Option<PathBuf>) -> Result<PathBuf, CliError> {
    if let Some(p) = arg {
        return Ok(p.clone());
    }
    let here = PathBuf::from("bench/problems");
    if here.is_dir() {
        return Ok(here);
    }
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench/problems");
    if built.is_dir() {
        return Ok(built);
    }
    Err(CliError::input(
        "no bench/problems folder here: run from the Tandem checkout or give --problems DIR",
    ))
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
                crate::study::parse_method(m)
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
    }
    Ok(json!({
        "status": "ok",
        "repeats": args.repeat,
        "release_build": !cfg!(debug_assertions),
        "results": rows,
    }))
}
