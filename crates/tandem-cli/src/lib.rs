//! `tandem`: time-optimal trajectories for robot systems, from the command line.
//!
//! The binary (`src/main.rs`) calls [`run`]; tests call it in process too (the fuzz harness,
//! `tests/fuzz.rs`).
//!
//! Exit codes: 0 solved, 1 bad input, 2 infeasible (or, for `tandem check`, limits exceeded),
//! 3 internal failure. With `--json`, one JSON object is printed on stdout in every case
//! (`{"status": "error", "message": ...}` on errors).
//!
//! The pipeline: tandem-scenario reads the file and builds the system, its planning problem
//! and settings (`tandem_scenario::Scenario`) and plans it, certified and checked
//! (`tandem_scenario::solve`, the numbers a library user gets too); here `solve` (a single
//! arm's compared planners, result files, `plots`, summary; `solve_coop`, `solve_table` and
//! `coop_json` for the other kinds of system) ->
//! `results` (the result files, written atomically, and when they are complete). Commands:
//! `solve_cmd`, `check_cmd`, `dynamics_cmd`, `bench_cmd`, `batch_cmd`.
//!
//! Snapshot tests compare the terminal summary with files in `tests/snapshots/` after
//! replacing timings; a tiny helper does this instead of a snapshot crate because the
//! normalization (timings, temporary paths) is specific and needs no regex engine.

// First: its print!/println! (a closed stdout is not an error) replace std's in every module.
#[macro_use]
mod exit;
mod batch_cmd;
mod bench_cmd;
mod check_cmd;
mod coop_json;
mod dynamics_cmd;
mod plots;
mod plots_ocp;
mod progress;
mod results;
mod solve;
mod solve_cmd;
mod solve_coop;
mod solve_ocp;
mod solve_table;

use clap::{Parser, Subcommand};
use exit::CliError;
pub use exit::ExitKind;
use std::ffi::OsString;
use std::io::Write;

/// Tandem plans time-optimal robot trajectories and checks that they respect every limit.
#[derive(Parser, Debug)]
#[command(
    name = "tandem",
    version,
    about,
    long_about = None,
    after_help = "Start here:
  tandem solve scenarios/panda_quickstart.toml     plan, check, write results and plots
  tandem check scenarios/panda_quickstart.toml tandem-out/panda_quickstart/trajectory.csv

Scenario files are documented in docs/scenarios.md."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Plan a scenario or benchmark problem: trajectory, checker verdict, results and plots.
    Solve(solve_cmd::SolveArgs),
    /// Check a trajectory (CSV, from Tandem or elsewhere) against a scenario's limits.
    Check(check_cmd::CheckArgs),
    /// Plan many scenarios in parallel on all cores, with a summary table.
    Batch(batch_cmd::BatchArgs),
    /// Time the planners on the bundled benchmark problems at N = 100, 1000, 10000.
    Bench(bench_cmd::BenchArgs),
    /// Kinematics and dynamics of a model at given states (RNEA, CRBA, gravity, Jacobian).
    Dynamics(dynamics_cmd::DynamicsArgs),
}

impl Command {
    fn json(&self) -> bool {
        match self {
            Command::Dynamics(a) => a.json,
            Command::Solve(a) => a.json,
            Command::Check(a) => a.json,
            Command::Batch(a) => a.json,
            Command::Bench(a) => a.json,
        }
    }
}

/// How a run of `tandem` ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exit {
    /// Done (exit code 0): planned, every limit holds, or help printed.
    Success,
    /// Not done, for this reason (exit codes 1, 2, 3).
    Failure(ExitKind),
}

impl Exit {
    /// The process exit code.
    pub fn code(self) -> i32 {
        match self {
            Exit::Success => 0,
            Exit::Failure(kind) => kind.code(),
        }
    }
}

/// Runs `tandem` with `args` (the program name first, as in `std::env::args_os`). The final
/// JSON object (`--json`) goes to `out`, the error line (`tandem: error: ...`) and clap's
/// messages to `err`; the commands' readable summaries and tables go to standard output as
/// usual (none with `--json` or `--quiet`). A panic is caught and reported as an internal
/// error. Write errors on `out` and `err` (a closed pipe) are ignored.
pub fn run<I, T>(args: I, out: &mut dyn Write, err: &mut dyn Write) -> Exit
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let args: Vec<OsString> = args.into_iter().map(Into::into).collect();
    let cli = match Cli::try_parse_from(&args) {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            let text = e.render().to_string();
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = write!(out, "{text}");
                return Exit::Success;
            }
            // Bad arguments are bad input: exit code 1 (clap's own is 2, which means
            // infeasible here), and a JSON object when --json was asked for.
            if args.iter().any(|a| a == "--json") {
                let message = e.kind().as_str().unwrap_or("invalid arguments").to_string();
                let first = e.to_string().lines().next().unwrap_or("").to_string();
                let _ = writeln!(
                    out,
                    "{}",
                    serde_json::json!({"status": "error", "message": format!("{message}: {first}")})
                );
            }
            let _ = write!(err, "{text}");
            return Exit::Failure(ExitKind::Input);
        }
    };
    let json = cli.command.json();
    let outcome = std::panic::catch_unwind(|| match &cli.command {
        Command::Dynamics(args) => dynamics_cmd::run(args),
        Command::Solve(args) => solve_cmd::run(args),
        Command::Check(args) => check_cmd::run(args),
        Command::Batch(args) => batch_cmd::run(args),
        Command::Bench(args) => bench_cmd::run(args),
    })
    .unwrap_or_else(|_| {
        Err(CliError::internal(
            "the program panicked (see the message above)",
        ))
    });
    match outcome {
        Ok(value) => {
            if json {
                let _ = writeln!(
                    out,
                    "{}",
                    serde_json::to_string_pretty(&value).unwrap_or_default()
                );
            }
            Exit::Success
        }
        Err(e) => {
            if json {
                let _ = writeln!(
                    out,
                    "{}",
                    serde_json::to_string_pretty(&e.to_json()).unwrap_or_default()
                );
            }
            let label = match (e.kind, &cli.command) {
                (ExitKind::Infeasible, Command::Check(_)) => "limits exceeded",
                (ExitKind::Infeasible, _) => "infeasible",
                _ => "error",
            };
            let _ = writeln!(err, "tandem: {label}: {}", e.message);
            Exit::Failure(e.kind)
        }
    }
}
