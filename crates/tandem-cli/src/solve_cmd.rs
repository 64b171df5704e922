//! `tandem solve`: plan a problem and report the result.

use crate::exit::CliError;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;
use tandem_topp::planners::{RaSettings, solve_ra_rows};
use tandem_topp::problem_file::{LoadedProblem, load_problem_file};
use tandem_topp::{Grid, GridRows, Method, Outcome, Problem, Profile};

/// Arguments of `tandem solve`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  tandem solve bench/problems/a_panda_va.json\n  tandem solve bench/problems/b2_panda_vat_tight.json --method ra --gridpoints 1000 --repeat 20 --json"
)]
pub struct SolveArgs {
    /// A benchmark problem file (.json, the format of the shared fixtures).
    pub problem: PathBuf,
    /// Planner: ra (reachability), ni (phase-plane integration) or dp (dynamic programming).
    #[arg(long, default_value = "ra")]
    pub method: String,
    /// Number of stages N (N + 1 gridpoints, uniform).
    #[arg(long, default_value_t = 1000)]
    pub gridpoints: usize,
    /// Solve K times and report the median and minimum solve time.
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
    /// Print one JSON object on stdout instead of the readable summary.
    #[arg(long)]
    pub json: bool,
}

/// Timing of the repeated solves (ms): rows plus solve, file loading excluded.
#[derive(Serialize, Clone, Copy, Debug)]
pub struct Timing {
    /// Median over the repeats.
    pub solve_ms_median: f64,
    /// Minimum over the repeats.
    pub solve_ms_min: f64,
    /// Number of repeats.
    pub repeats: usize,
}

impl Timing {
    /// From per-repeat durations in seconds.
    pub fn from_seconds(mut t: Vec<f64>) -> Self {
        t.sort_by(f64::total_cmp);
        let n = t.len();
        let median = if n == 0 {
            0.0
        } else if n % 2 == 1 {
            t[n / 2]
        } else {
            0.5 * (t[n / 2 - 1] + t[n / 2])
        };
        Self {
            solve_ms_median: median * 1e3,
            solve_ms_min: t.first().copied().unwrap_or(0.0) * 1e3,
            repeats: n,
        }
    }
}

/// Parses a method name.
pub fn parse_method(name: &str) -> Result<Method, CliError> {
    match name {
        "ra" => Ok(Method::Ra),
        "ni" => Ok(Method::Ni),
        "dp" => Ok(Method::Dp),
        other => Err(CliError::input(format!(
            "--method: unknown planner '{other}' (expected ra, ni or dp)"
        ))),
    }
}

/// One planner run: rows + solve on a uniform grid of `stages`, repeated; the last outcome.
pub fn plan(
    problem: &Problem,
    method: Method,
    stages: usize,
    repeats: usize,
) -> Result<(Outcome, Timing), CliError> {
    let grid = Grid::uniform(problem.path.domain(), stages)
        .map_err(|e| CliError::input(format!("--gridpoints: {e}")))?;
    let mut times = Vec::with_capacity(repeats.max(1));
    let mut outcome = None;
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let o = match method {
            Method::Ra => {
                let rows =
                    GridRows::build(problem, &grid).map_err(|e| CliError::input(e.to_string()))?;
                solve_ra_rows(problem, &rows, &RaSettings::default())
                    .map_err(|e| CliError::input(e.to_string()))?
                    .outcome
            }
            Method::Ni | Method::Dp => {
                return Err(CliError::input(format!(
                    "--method {}: this planner is not part of this build yet; use --method ra",
                    method.name()
                )));
            }
        };
        times.push(start.elapsed().as_secs_f64());
        outcome = Some(o);
    }
    let outcome = outcome.ok_or_else(|| CliError::internal("no solve was run"))?;
    Ok((outcome, Timing::from_seconds(times)))
}

#[derive(Serialize)]
struct SolvedJson<'a> {
    status: &'static str,
    problem: &'a str,
    method: &'static str,
    duration: f64,
    stages: usize,
    gridpoints: &'a [f64],
    sd_sq: &'a [f64],
    sdd: &'a [f64],
    switch_points: Vec<f64>,
    switch_point_kinds: Vec<tandem_topp::SwitchKind>,
    binding: Vec<String>,
    timing: Timing,
}

/// Runs `tandem solve`.
pub fn run(args: &SolveArgs) -> Result<serde_json::Value, CliError> {
    let method = parse_method(&args.method)?;
    let loaded: LoadedProblem =
        load_problem_file(&args.problem).map_err(|e| CliError::input(e.to_string()))?;
    let (outcome, timing) = plan(&loaded.problem, method, args.gridpoints, args.repeat)?;
    match outcome {
        Outcome::Solved(profile) => {
            let value = solved_json(&loaded, &profile, method, timing)?;
            if !args.json {
                print_summary(&loaded, &profile, &timing);
            }
            Ok(value)
        }
        Outcome::Infeasible(inf) => {
            let value = serde_json::json!({
                "status": "infeasible",
                "problem": loaded.spec.name,
                "method": method.name(),
                "message": inf.message,
                "s": inf.s,
                "gridpoint": inf.gridpoint,
                "constraint": inf.constraint,
                "timing": timing,
            });
            Err(CliError::infeasible(inf.message.clone(), value))
        }
    }
}

fn solved_json(
    loaded: &LoadedProblem,
    p: &Profile,
    method: Method,
    timing: Timing,
) -> Result<serde_json::Value, CliError> {
    let out = SolvedJson {
        status: "optimal",
        problem: &loaded.spec.name,
        method: method.name(),
        duration: p.duration(),
        stages: p.u.len(),
        gridpoints: &p.grid,
        sd_sq: &p.x,
        sdd: &p.u,
        switch_points: p.switch_points.iter().map(|s| s.s).collect(),
        switch_point_kinds: p.switch_points.iter().map(|s| s.kind).collect(),
        binding: p.binding_names(&loaded.problem),
        timing,
    };
    serde_json::to_value(&out).map_err(|e| CliError::internal(e.to_string()))
}

fn print_summary(loaded: &LoadedProblem, p: &Profile, timing: &Timing) {
    println!(
        "{}: {} on {} stages: duration {:.6} s",
        loaded.spec.name,
        p.method.name(),
        p.u.len(),
        p.duration()
    );
    let sw: Vec<String> = p
        .switch_points
        .iter()
        .map(|s| format!("{:.4} ({:?})", s.s, s.kind))
        .collect();
    println!(
        "  switching points: {}",
        if sw.is_empty() {
            "none".into()
        } else {
            sw.join(", ")
        }
    );
    println!(
        "  compute time: {:.3} ms median, {:.3} ms min over {} run(s)",
        timing.solve_ms_median, timing.solve_ms_min, timing.repeats
    );
}
