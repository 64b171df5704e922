//! `tandem solve`: plan a scenario (TOML) or a benchmark problem (JSON), check the trajectory,
//! write the results and print a summary.

use crate::exit::CliError;
use crate::solve::{SolveOptions, Solved, Status, solve_single_arm};
use std::path::PathBuf;
use tandem_scenario::{Overrides, Scenario};

/// Arguments of `tandem solve`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  tandem solve scenarios/panda_quickstart.toml
  tandem solve scenarios/planner_comparison.toml --out /tmp/cmp --json
  tandem solve bench/problems/b2_panda_vat_tight.json --method ra --gridpoints 1000 --repeat 20 --json
  tandem solve scenarios/moon_ahmad_5_1.toml --method old --json     (cooperating arms)
  tandem solve scenarios/jouaneh_line_constant.toml                  (robot and table)
  tandem solve scenarios/korayem_rigid.toml --json                   (optimal control)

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
    /// The checker's tolerance: a limit counts as exceeded when a value is beyond it by more
    /// than this fraction of the limit (default 1e-6; `tandem check --tolerance` takes the
    /// same, so that a plan solve accepts passes check at the same tolerance).
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Certified planning (single arm): `on` (default) repairs and replans until the trajectory
    /// holds every limit between the gridpoints too; `off` gives the planner's own plan, as
    /// other tools plan. Replaces the scenario's planner.certify
    #[arg(long, value_name = "on|off", value_parser = parse_on_off)]
    pub certify: Option<bool>,
}

/// Solves one file with the given overrides (shared with `tandem batch`): a benchmark problem,
/// or a scenario of the kind its sections say ([`tandem_scenario::kind_of`]).
///
/// The results are written atomically, `summary.json` last with the content hash of `input`
/// ([`crate::results`]); with `opts.resume` a scenario whose results are complete is skipped.
pub fn solve_file(
    input: &std::path::Path,
    over: &Overrides,
    opts: &SolveOptions,
) -> Result<Solved, CliError> {
    let opts = SolveOptions {
        scenario_hash: std::fs::read(input)
            .ok()
            .map(|b| crate::results::content_hash(&b)),
        ..opts.clone()
    };
    let solved = match &Scenario::load_with(input, over)? {
        Scenario::SingleArm(s) => solve_single_arm(s, &opts)?,
        Scenario::Coop(s) => crate::solve_coop::solve(s, &opts)?,
        Scenario::Table(s) => crate::solve_table::solve(s, &opts)?,
        Scenario::Ocp(s) => crate::solve_ocp::solve(s, &opts)?,
        _ => {
            return Err(CliError::internal(
                "a kind of scenario this program cannot solve",
            ));
        }
    };
    crate::results::finish(&solved, opts.scenario_hash.as_deref())?;
    Ok(solved)
}

/// `on` / `off` (also `true` / `false`).
fn parse_on_off(s: &str) -> Result<bool, String> {
    match s {
        "on" | "true" => Ok(true),
        "off" | "false" => Ok(false),
        _ => Err(format!("'{s}': expected on or off")),
    }
}

/// Runs `tandem solve`.
pub fn run(args: &SolveArgs) -> Result<serde_json::Value, CliError> {
    if args.repeat == 0 {
        return Err(CliError::input("--repeat: must be at least 1"));
    }
    if let Some(tol) = args.tolerance
        && !(tol.is_finite() && tol >= 0.0)
    {
        return Err(CliError::input(format!(
            "--tolerance {tol}: needs a non-negative fraction of the limit (default 1e-6)"
        )));
    }
    let over = Overrides {
        method: args.method.clone(),
        gridpoints: args.gridpoints,
        out: args.out.clone(),
        no_plots: args.no_plots,
        certify: args.certify,
    };
    let opts = SolveOptions {
        repeats: args.repeat,
        progress: crate::progress::enabled(args.quiet, args.json),
        check_tolerance: args.tolerance,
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
