//! `tandem`: time-optimal trajectories for robot systems, from the command line.
//!
//! Exit codes: 0 solved, 1 bad input, 2 infeasible, 3 internal failure. With `--json`, one JSON
//! object is printed on stdout in every case (`{"status": "error", "message": ...}` on errors).

mod dynamics_cmd;
mod exit;
mod solve_cmd;

use clap::{Parser, Subcommand};
use exit::CliError;

/// Tandem plans optimal trajectories for robot systems and proves that they respect every limit.
#[derive(Parser, Debug)]
#[command(name = "tandem", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Plan a problem: the time-optimal path parameterization, its timing and report.
    Solve(solve_cmd::SolveArgs),
    /// Kinematics and dynamics of a model at given states (RNEA, CRBA, gravity, Jacobian).
    Dynamics(dynamics_cmd::DynamicsArgs),
}

impl Command {
    fn json(&self) -> bool {
        match self {
            Command::Dynamics(a) => a.json,
            Command::Solve(a) => a.json,
        }
    }
}

fn main() {
    // A panic is a bug, never the user's fault: say so plainly and use exit code 3.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("tandem: internal error (this is a bug, please report it): {info}");
    }));
    let cli = Cli::parse();
    let json = cli.command.json();
    let outcome = std::panic::catch_unwind(|| match &cli.command {
        Command::Dynamics(args) => dynamics_cmd::run(args),
        Command::Solve(args) => solve_cmd::run(args),
    })
    .unwrap_or_else(|_| {
        Err(CliError::internal(
            "the program panicked (see the message above)",
        ))
    });
    match outcome {
        Ok(value) => {
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&value).unwrap_or_default()
                );
            }
        }
        Err(e) => {
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&e.to_json()).unwrap_or_default()
                );
            }
            let label = match e.kind {
                exit::ExitKind::Infeasible => "infeasible",
                _ => "error",
            };
            eprintln!("tandem: {label}: {}", e.message);
            std::process::exit(e.kind.code());
        }
    }
}
