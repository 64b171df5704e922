//! `tandem check <scenario> <trajectory.csv>`: check a trajectory made anywhere against a
//! scenario's limits, with tandem-topp's independent checker (RNEA torques, torque-speed laws,
//! Cartesian speed).
//!
//! The CSV has a header line and one line per sample: `t` (s, increasing) and `q_<joint>` for
//! every joint of the scenario's robot (rad or m); `qdot_<joint>` and `qddot_<joint>` are used
//! when present, else estimated by finite differences of `q` (second order on uneven steps).
//! Other columns (`s`, `tau_<joint>`, ...) are ignored, except that with an `s` column the
//! distance of `q` from the scenario's path `q(s)` is reported as well.

use crate::exit::CliError;
use serde_json::json;
use std::path::{Path, PathBuf};
use tandem_scenario::{Overrides, ScenarioFile, ScenarioKind};
use tandem_topp::checker::{CheckSettings, ExternalSamples, check_samples};

/// Arguments of `tandem check`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  tandem solve scenarios/panda_quickstart.toml
  tandem check scenarios/panda_quickstart.toml tandem-out/panda_quickstart/trajectory.csv
  tandem check scenarios/ur5_torque.toml my_trajectory.csv --json

The CSV needs a header with t and q_<joint> for every joint; qdot_<joint> and qddot_<joint>
are used when present (else finite differences). Exit code 0: every limit holds; 2: some limit
is exceeded (by more than 1e-6 of the limit); 1: bad input.")]
pub struct CheckArgs {
    /// The scenario whose robot and limits to check against (.toml).
    pub scenario: PathBuf,
    /// The trajectory (CSV).
    pub trajectory: PathBuf,
    /// Print one JSON object on stdout instead of the readable verdict.
    #[arg(long)]
    pub json: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A trajectory read from CSV.
pub struct CsvTrajectory {
    /// The samples (`qdot`, `qddot` absent when the file has no such columns).
    pub samples: ExternalSamples,
}

/// Reads a trajectory CSV for the joints `names`.
pub fn read_csv(file: &Path, names: &[String]) -> Result<CsvTrajectory, CliError> {
    let err = |m: String| CliError::input(format!("{}: {m}", file.display()));
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(file)
        .map_err(|e| err(format!("cannot read: {e}")))?;
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| err(format!("cannot read the header: {e}")))?
        .iter()
        .map(String::from)
        .collect();
    let col = |name: &str| header.iter().position(|h| h == name);
    let t_col = col("t").ok_or_else(|| {
        err(format!(
            "no column 't' (time, s) in the header {:?}",
            header
        ))
    })?;
    let mut q_cols = Vec::new();
    for n in names {
        q_cols.push(col(&format!("q_{n}")).ok_or_else(|| {
            err(format!(
                "no column 'q_{n}': the robot's joints are {} (columns q_<joint>)",
                names.join(", ")
            ))
        })?);
    }
    let v_cols: Option<Vec<usize>> = names.iter().map(|n| col(&format!("qdot_{n}"))).collect();
    let a_cols: Option<Vec<usize>> = names.iter().map(|n| col(&format!("qddot_{n}"))).collect();
    let s_col = col("s");
    let mut t = Vec::new();
    let mut s = Vec::new();
    let (mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
    for (row, rec) in reader.records().enumerate() {
        let line = row + 2;
        let rec = rec.map_err(|e| err(format!("line {line}: {e}")))?;
        let num = |c: usize| -> Result<f64, CliError> {
            let text = rec.get(c).unwrap_or("");
            let v: f64 = text.parse().map_err(|_| {
                err(format!(
                    "line {line}, column '{}': '{text}' is not a number",
                    header[c]
                ))
            })?;
            if !v.is_finite() {
                return Err(err(format!(
                    "line {line}, column '{}': {v} is not a finite number",
                    header[c]
                )));
            }
            Ok(v)
        };
        let ti = num(t_col)?;
        if let Some(&prev) = t.last()
            && ti <= prev
        {
            return Err(err(format!(
                "line {line}: t = {ti} does not increase (previous {prev})"
            )));
        }
        t.push(ti);
        if let Some(c) = s_col {
            s.push(num(c)?);
        }
        for &c in &q_cols {
            q.push(num(c)?);
        }
        if let Some(v) = &v_cols {
            for &c in v {
                qd.push(num(c)?);
            }
        }
        if let Some(a) = &a_cols {
            for &c in a {
                qdd.push(num(c)?);
            }
        }
    }
    let m = t.len();
    if m < 3 && (v_cols.is_none() || a_cols.is_none()) {
        return Err(err(format!(
            "{m} samples: at least 3 are needed to estimate velocities and accelerations"
        )));
    }
    Ok(CsvTrajectory {
        samples: ExternalSamples {
            t,
            q,
            qdot: v_cols.map(|_| qd),
            qddot: a_cols.map(|_| qdd),
            s: s_col.map(|_| s),
            sdot: None,
            sddot: None,
        },
    })
}

/// Runs `tandem check`.
pub fn run(args: &CheckArgs) -> Result<serde_json::Value, CliError> {
    let source = tandem_scenario::SourceFile::read(&args.scenario)?;
    if tandem_scenario::kind_of(&source.text) != ScenarioKind::SingleArm {
        return Err(CliError::input(format!(
            "{}: tandem check takes single-arm scenarios ([robot] and [path]); cooperative and robot-and-table plans are checked by tandem solve",
            args.scenario.display()
        )));
    }
    let tandem_scenario::Scenario::SingleArm(study) =
        ScenarioFile::parse(source)?.build(&Overrides::default())?
    else {
        return Err(CliError::internal(
            "a single-arm scenario built as another kind",
        ));
    };
    let arm = &study.arm;
    let names = arm.model.joint_names();
    let traj = read_csv(&args.trajectory, &names)?;
    let limits = arm
        .limits
        .checker_limits(&arm.model, arm.problem.path.clone())
        .map_err(|e| CliError::internal(format!("checker limits: {e}")))?;
    let report = check_samples(&traj.samples, &limits, &CheckSettings::default())
        .map_err(|e| CliError::input(format!("{}: {e}", args.trajectory.display())))?;
    let deviation = traj.samples.s.as_ref().map(|s| {
        let path = &arm.problem.path;
        let n = names.len();
        let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut worst: f64 = 0.0;
        for (k, &sk) in s.iter().enumerate() {
            path.eval(sk, &mut q, &mut dq, &mut ddq);
            for (a, b) in traj.samples.q[k * n..(k + 1) * n].iter().zip(&q) {
                worst = worst.max((a - b).abs());
            }
        }
        worst
    });
    let t = &traj.samples.t;
    let duration = t.last().copied().unwrap_or(0.0) - t.first().copied().unwrap_or(0.0);
    let value = json!({
        "status": if report.ok { "ok" } else { "violated" },
        "scenario": study.name,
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
