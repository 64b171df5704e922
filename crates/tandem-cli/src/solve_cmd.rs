//! `tandem solve`: plan a scenario (TOML) or a benchmark problem (JSON), check the trajectory,
//! write the results and print a summary.

use crate::exit::CliError;
use crate::scenario::{ScenarioKind, load_scenario};
use crate::solve::{SolveOptions, Solved, Status, solve_study};
use crate::study::{Overrides, Study, build_study, study_from_problem_file};
use std::path::{Path, PathBuf};
use tandem_topp::problem_file::load_problem_file;

/// Arguments of `tandem solve`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  tandem solve scenarios/panda_quickstart.toml
  tandem solve scenarios/planner_comparison.toml --out /tmp/cmp --json
  tandem solve bench/problems/b2_panda_vat_tight.json --method ra --gridpoints 1000 --repeat 20 --json
  tandem solve scenarios/moon_ahmad_5_1.toml --method old --json     (cooperating arms)
  tandem solve scenarios/jouaneh_line_constant.toml                  (robot and table)

A scenario's results go to its output folder (default tandem-out/<name>/): trajectory.csv,
profile.json, summary.json and the plots. Benchmark problems write results only with --out.
Exit codes: 0 solved, 1 bad input, 2 infeasible, 3 internal error.")]
pub struct SolveArgs {
    /// A scenario file (.toml, docs/scenarios.md) or a benchmark problem file (.json).
    pub input: PathBuf,
    /// Planner: ra (reachability), ni (phase-plane integration) or dp (dynamic programming);
    /// for cooperating arms lpp-ni, lpp-ra or old. Replaces the scenario's planner.method.
    #[arg(long)]
    pub method: Option<String>,
    /// Number of stages N (N + 1 gridpoints, uniform; at least 2); replaces planner.gridpoints.
    #[arg(long)]
    pub gridpoints: Option<usize>,
    /// Solve K times and report the median and minimum solve time.
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
    /// Output folder (replaces output.folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write no plots.
    #[arg(long)]
    pub no_plots: bool,
    /// Print one JSON object on stdout instead of the readable summary.
    #[arg(long)]
    pub json: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Whether a file is a benchmark problem (by extension).
pub fn is_problem_file(p: &Path) -> bool {
    p.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
}

/// Loads a scenario or problem file into a study.
pub fn load_study(input: &Path, over: &Overrides) -> Result<Study, CliError> {
    if is_problem_file(input) {
        let loaded = load_problem_file(input).map_err(|e| CliError::input(e.to_string()))?;
        study_from_problem_file(&loaded, over)
    } else if input
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
    {
        let scenario = load_scenario(input)?;
        build_study(&scenario, over)
    } else {
        Err(CliError::input(format!(
            "{}: expected a scenario (.toml) or a benchmark problem (.json)",
            input.display()
        )))
    }
}

/// Solves one file with the given overrides (shared with `tandem batch`): a benchmark problem,
/// or a scenario of the kind its sections say ([`crate::scenario::kind_of`]).
///
/// The results are written atomically, `summary.json` last with the content hash of `input`
/// ([`crate::results`]); with `opts.resume` a scenario whose results are complete is skipped.
pub fn solve_file(input: &Path, over: &Overrides, opts: &SolveOptions) -> Result<Solved, CliError> {
    let bytes = std::fs::read(input).ok();
    let opts = SolveOptions {
        scenario_hash: bytes.as_deref().map(crate::results::content_hash),
        ..opts.clone()
    };
    let text = bytes.as_deref().and_then(|b| std::str::from_utf8(b).ok());
    let kind = match text {
        Some(text) if !is_problem_file(input) => crate::scenario::kind_of(text),
        _ => ScenarioKind::SingleArm,
    };
    let solved = match kind {
        ScenarioKind::Cooperative => crate::solve_coop::solve(input, over, &opts)?,
        ScenarioKind::RobotAndTable => crate::solve_table::solve(input, over, &opts)?,
        ScenarioKind::SingleArm => solve_study(&load_study(input, over)?, &opts)?,
    };
    crate::results::finish(&solved, opts.scenario_hash.as_deref())?;
    Ok(solved)
}

/// Runs `tandem solve`.
pub fn run(args: &SolveArgs) -> Result<serde_json::Value, CliError> {
    if args.repeat == 0 {
        return Err(CliError::input("--repeat: must be at least 1"));
    }
    let over = Overrides {
        method: args.method.clone(),
        gridpoints: args.gridpoints,
        out: args.out.clone(),
        no_plots: args.no_plots,
    };
    let opts = SolveOptions {
        repeats: args.repeat,
        progress: crate::progress::enabled(args.quiet, args.json),
        ..Default::default()
    };
    let solved = solve_file(&args.input, &over, &opts)?;
    if !args.json && !args.quiet {
        print!("{}", solved.summary);
    }
    match solved.status {
        Status::Optimal => Ok(solved.json),
        Status::Infeasible => Err(CliError::infeasible(solved.message, solved.json)),
    }
}
