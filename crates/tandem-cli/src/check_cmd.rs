//! `tandem check <scenario> <trajectory.csv>`: check a trajectory made anywhere against a
//! scenario's limits, with tandem-topp's independent checker, for every system kind: one arm
//! (RNEA torques, torque-speed laws, Cartesian speed), cooperating arms (each arm's joint
//! speeds and accelerations; torques and internal forces under the most interior grasp
//! forces, which need the path state) and a robot with a table (each device's joint speeds
//! and torques with its own model).
//!
//! The CSV has a header line and one line per sample: `t` (s, increasing) and `q_<joint>` for
//! every joint of the scenario's system (rad or m; `q_<device>.<joint>` for systems of
//! several devices, as `tandem solve` writes them); `qdot_<joint>` and `qddot_<joint>` are
//! used when present, else estimated by finite differences of `q` (second order on uneven
//! steps); `s`, `sdot`, `sddot` when present (limits checked through the path state need
//! them). Other columns (`tau_<joint>`, ...) are ignored. With an `s` column the distance of
//! `q` from the scenario's path `q(s)` is reported as well (one arm, cooperating arms: their
//! paths are fixed by the scenario).

use crate::exit::CliError;
use serde_json::json;
use std::path::PathBuf;
use std::sync::Arc;
use tandem_path::Path;
use tandem_scenario::{Overrides, Scenario, ScenarioFile, SourceFile};
use tandem_topp::checker::{CheckSettings, ExternalSamples, Limits, check_samples};

/// Arguments of `tandem check`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  tandem solve scenarios/panda_quickstart.toml
  tandem check scenarios/panda_quickstart.toml tandem-out/panda_quickstart/trajectory.csv
  tandem check scenarios/ur5_torque.toml my_trajectory.csv --json

The CSV needs a header with t and q_<joint> for every joint (q_<device>.<joint> for
cooperating arms and robot-and-table systems, as tandem solve writes them); qdot_<joint> and
qddot_<joint> are used when present (else finite differences), s, sdot and sddot for limits
that need the path state. Besides the limits, the joints' ranges (of the robot descriptions)
and the joint speeds at the first and last sample (against the scenario's boundary; needs the
qdot columns) are checked. Exit code 0: every limit holds; 2: some limit is exceeded (by more
than the tolerance, 1e-6 of the limit by default, as `tandem solve` checks); 1: bad input.")]
pub struct CheckArgs {
    /// The scenario whose system and limits to check against (.toml).
    pub scenario: PathBuf,
    /// The trajectory (CSV).
    pub trajectory: PathBuf,
    /// Print one JSON object on stdout instead of the readable verdict.
    #[arg(long)]
    pub json: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
    /// Largest normalized violation that passes (fraction of the limit); default 1e-6, the
    /// tolerance `tandem solve` checks its plans with.
    #[arg(long)]
    pub tolerance: Option<f64>,
}

/// What a scenario's trajectories are checked against.
struct SystemLimits {
    name: String,
    joint_names: Vec<String>,
    limits: Limits,
    /// The joint path, where the scenario fixes it.
    path: Option<Arc<dyn Path>>,
}

impl SystemLimits {
    fn of(scenario: &Scenario) -> Result<Self, CliError> {
        let internal = |e: String| CliError::internal(format!("checker limits: {e}"));
        Ok(match scenario {
            Scenario::SingleArm(study) => {
                let arm = &study.arm;
                let path = arm.problem.path.clone();
                Self {
                    name: study.name.clone(),
                    joint_names: arm.model.joint_names(),
                    limits: arm
                        .limits
                        .checker_limits(&arm.model, &arm.problem)
                        .map_err(|e| internal(e.to_string()))?,
                    path: Some(path),
                }
            }
            Scenario::Coop(c) => {
                let engine = tandem_coop::engine_for(&c.system, c.method, &c.settings);
                Self {
                    name: c.name.clone(),
                    joint_names: tandem_coop::check::joint_names(&c.system),
                    limits: tandem_coop::check::checker_limits(&c.system, engine)
                        .map_err(|e| internal(e.to_string()))?,
                    path: Some(
                        tandem_coop::check::joint_path(&c.system)
                            .map_err(|e| internal(e.to_string()))?,
                    ),
                }
            }
            Scenario::Table(t) => {
                let system = &t.plan.study.system;
                Self {
                    name: t.name.clone(),
                    joint_names: system.joint_names(),
                    limits: system
                        .checker_limits()
                        .map_err(|e| internal(e.to_string()))?,
                    // The devices' paths depend on the split the plan chose.
                    path: None,
                }
            }
            Scenario::Ocp(o) => {
                return Err(CliError::input(format!(
                    "tandem check: {} is an optimal-control scenario, whose answers `tandem \
                     solve` checks itself (simulation, bounds, minimum condition, cost: the \
                     `check` of its JSON); tandem check reads joint trajectories of the \
                     path-following kinds",
                    o.name
                )));
            }
            _ => {
                return Err(CliError::input(
                    "tandem check: a scenario kind it cannot check",
                ));
            }
        })
    }
}

/// The largest `|q_k - q(s_k)|` over the samples (rad or m).
fn path_deviation(path: &dyn Path, s: &[f64], q: &[f64]) -> f64 {
    let n = path.dof();
    let (mut qs, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut worst: f64 = 0.0;
    for (k, &sk) in s.iter().enumerate() {
        path.eval(sk, &mut qs, &mut dq, &mut ddq);
        for (a, b) in q[k * n..(k + 1) * n].iter().zip(&qs) {
            worst = worst.max((a - b).abs());
        }
    }
    worst
}

/// Runs `tandem check`.
pub fn run(args: &CheckArgs) -> Result<serde_json::Value, CliError> {
    let mut settings = CheckSettings::default();
    if let Some(tol) = args.tolerance {
        if !(tol.is_finite() && tol >= 0.0) {
            return Err(CliError::input(format!(
                "--tolerance {tol}: needs a non-negative fraction of the limit (default 1e-6)"
            )));
        }
        settings.tolerance = tol;
    }
    let scenario =
        ScenarioFile::parse(SourceFile::read(&args.scenario)?)?.build(&Overrides::default())?;
    let system = SystemLimits::of(&scenario)?;
    let text = std::fs::read_to_string(&args.trajectory)
        .map_err(|e| CliError::input(format!("{}: cannot read: {e}", args.trajectory.display())))?;
    let samples = ExternalSamples::from_csv(
        &text,
        &args.trajectory.display().to_string(),
        &system.joint_names,
    )
    .map_err(|e| CliError::input(e.to_string()))?;
    let report = check_samples(&samples, &system.limits, &settings)
        .map_err(|e| CliError::input(format!("{}: {e}", args.trajectory.display())))?;
    let deviation = match (&system.path, &samples.s) {
        (Some(path), Some(s)) => Some(path_deviation(path.as_ref(), s, &samples.q)),
        _ => None,
    };
    let t = &samples.t;
    let duration = t.last().copied().unwrap_or(0.0) - t.first().copied().unwrap_or(0.0);
    let value = json!({
        "status": if report.ok { "ok" } else { "violated" },
        "scenario": system.name,
        "trajectory": args.trajectory,
        "samples": report.evaluated.samples,
        "duration": duration,
        "check": report,
        "path_deviation": deviation,
    });
    if !args.json && !args.quiet {
        println!(
            "{}: {} samples over {duration:.4} s checked against {}",
            args.trajectory.display(),
            report.evaluated.samples,
            args.scenario.display()
        );
        for line in report.summary().lines() {
            println!("  {line}");
        }
        if let Some(d) = deviation {
            println!("  path deviation: {d:.3e} (largest |q - q(s)|, rad or m)");
        }
        println!(
            "  verdict: {}",
            if report.ok {
                "every limit holds"
            } else {
                "some limit is exceeded"
            }
        );
    }
    if report.ok {
        return Ok(value);
    }
    let worst = report
        .worst
        .as_ref()
        .map(|w| {
            format!(
                "{}[{}] exceeded by {:.3}% at t = {:.4} s",
                w.constraint,
                w.label,
                100.0 * w.extreme.violation,
                w.extreme.t
            )
        })
        .unwrap_or_default();
    Err(CliError::infeasible(
        format!(
            "{}: a limit is exceeded: {worst}",
            args.trajectory.display()
        ),
        value,
    ))
}
