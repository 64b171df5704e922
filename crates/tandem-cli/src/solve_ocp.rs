//! `tandem solve` for an arm on a mobile base moved by optimal control (scenarios with
//! `[[link]]`, `[base]` or `[motors]`, built by tandem-scenario): the sweep over the joint-speed
//! weight with a progress bar, each case checked independently, the largest payload when the
//! scenario asks, `trajectory_case<k>.csv` per case, `summary.json` and the plots.
//!
//! A case that does not converge makes the solve infeasible (exit 2) with how far it got and
//! what to try; so does a converged case that fails its checks.

use crate::exit::CliError;
use crate::solve::{SolveOptions, Solved, Status};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tandem_ocp::ocp::study::CaseReport;
use tandem_scenario::ocp::OcpScenario;

/// The method name recorded in results.
const METHOD: &str = "minimum principle, collocation";

/// Plans an optimal-control scenario.
pub fn solve(scenario: &OcpScenario, opts: &SolveOptions) -> Result<Solved, CliError> {
    let folder = scenario.output.folder.clone();
    if let Some(dir) = &folder
        && let Some(done) = crate::results::resumed(opts, dir)
    {
        return Ok(done);
    }
    if opts.check_tolerance.is_some() {
        return Err(CliError::input(format!(
            "{}: --tolerance does not apply to optimal control (its checks have their own \
             tolerance, solver.check_tolerance)",
            scenario.name
        )));
    }
    let task = &scenario.task;
    let weights = &task.joint_speed_weights;
    let bar = crate::progress::bar(opts.progress, weights.len() as u64, "cases");
    let (cases, timing) = task
        .solve_timed(&mut |k, _| bar.set_position(k as u64 + 1))
        .map_err(|e| CliError::input(format!("{}: {e}", scenario.name)))?;
    bar.finish_and_clear();
    let sweep_ms = timing.sweep_ms;
    let payload_started = Instant::now();
    let payload = match &scenario.payload {
        Some(search) if cases.iter().all(case_ok) => {
            let spinner = crate::progress::spinner(opts.progress, "largest payload");
            let limit = task.max_payload(search);
            spinner.finish_and_clear();
            Some(limit.map_err(|e| CliError::input(format!("{}: {e}", scenario.name)))?)
        }
        _ => None,
    };
    let payload_ms = payload
        .as_ref()
        .map(|_| payload_started.elapsed().as_secs_f64() * 1e3);

    let failure = cases.iter().enumerate().find_map(|(k, c)| {
        let f = &c.figures;
        if f.status != "converged" {
            Some(format!(
                "case {} (w = {}) did not converge: {}",
                k + 1,
                f.weight,
                f.reason
            ))
        } else if !case_ok(c) {
            Some(format!(
                "case {} (w = {}) converged but fails its checks: {}",
                k + 1,
                f.weight,
                c.check.as_ref().map_or(String::new(), check_line)
            ))
        } else {
            None
        }
    });
    let status = if failure.is_none() {
        Status::Optimal
    } else {
        Status::Infeasible
    };
    let mut value = json!({
        "scenario": scenario.name,
        "kind": "optimal_control",
        "status": if failure.is_none() { "optimal" } else { "infeasible" },
        "method": METHOD,
        "t_final": task.t_final,
        "cases": cases.iter().map(case_json).collect::<Vec<_>>(),
        "check": {
            "ok": cases.iter().all(case_ok),
            "tolerance": task.check_tolerance,
            "cases": cases.iter().map(|c| json!(c.check)).collect::<Vec<_>>(),
        },
        "timing": { "solve_ms": sweep_ms, "check_ms": timing.check_ms, "payload_ms": payload_ms },
    });
    if let Some(p) = &payload {
        value["payload"] = json!(p);
    }
    if let Some(m) = &failure {
        value["message"] = json!(m);
        let cause = if cases.iter().any(|c| c.figures.status != "converged") {
            "not_converged"
        } else {
            "fails_check"
        };
        value["cause"] = json!(cause);
    }

    let mut results = None;
    let mut written = Vec::new();
    if let Some(dir) = &folder {
        crate::results::prepare_folder(dir)?;
        for (k, c) in cases.iter().enumerate() {
            written.push(write_case_csv(dir, k + 1, scenario, c)?);
        }
        let plots = crate::plots_ocp::write_all(dir, &scenario.output.plots, scenario, &cases)
            .map_err(|e| CliError::internal(format!("plotting: {e}")))?;
        written.extend(plots);
        results = Some(crate::results::ResultsFolder::new(
            dir,
            written.clone(),
            value.clone(),
            &mut value,
        ));
    }

    let mut summary = String::new();
    let _ = writeln!(
        summary,
        "{}: {} cases of the joint-speed weight, t_f = {} s (solved in {:.0} ms, checked in {:.0} ms)",
        scenario.name,
        cases.len(),
        task.t_final,
        sweep_ms,
        timing.check_ms
    );
    for (k, c) in cases.iter().enumerate() {
        let f = &c.figures;
        let verdict = match (&c.check, f.status.as_str()) {
            (Some(ch), _) => check_line(ch),
            (None, _) => "not converged".into(),
        };
        let _ = writeln!(
            summary,
            "  case {} w = {:<6} cost {:>9.4}  joint speed [{:+.3}, {:+.3}] rad/s  |u| max {}  \
             nodes {}\n    {verdict}",
            k + 1,
            f.weight,
            f.cost,
            f.joint_speed_min,
            f.joint_speed_max,
            f.control_abs_max
                .iter()
                .map(|u| format!("{u:.2}"))
                .collect::<Vec<_>>()
                .join("/"),
            f.solver.nodes,
        );
    }
    if let Some(c) = cases.last() {
        let _ = writeln!(
            summary,
            "  base heading at t_f: {:.4} rad",
            c.figures.base_heading_end
        );
    }
    if let Some(p) = &payload {
        let above = p.infeasible_from.map_or_else(
            || " (the search's upper end)".to_string(),
            |m| format!(", not {m:.3} kg"),
        );
        let _ = writeln!(
            summary,
            "  largest payload at w = {}: {:.3} kg{above}; joint {} on its bound longest, from {:.3} to {:.3} s",
            p.weight,
            p.max_payload,
            p.limiting_joint,
            p.limiting_interval[0],
            p.limiting_interval[1]
        );
    }
    if let Some(m) = &failure {
        let _ = writeln!(summary, "  {m}");
    }
    if let Some(dir) = &folder {
        let _ = writeln!(
            summary,
            "  results         {}/ (summary.json, {} files)",
            dir.display(),
            written.len()
        );
    }
    Ok(Solved {
        status,
        message: failure.unwrap_or_default(),
        duration: task.t_final,
        check: None,
        solve_ms: sweep_ms,
        json: value,
        summary,
        results,
        resumed: false,
    })
}

fn case_ok(c: &CaseReport) -> bool {
    c.figures.status == "converged" && c.check.as_ref().is_some_and(|ch| ch.ok)
}

fn check_line(c: &tandem_ocp::ocp::check::OcpCheck) -> String {
    format!(
        "check {}: end state off by {:.1e}, bounds exceeded by {:.1e} N m, minimum condition gap \
         {:.1e}, cost differs by {:.1e}",
        if c.ok { "ok" } else { "FAILED" },
        c.final_state_error,
        c.bound_violation,
        c.minimum_condition_gap,
        c.cost_relative_difference
    )
}

fn case_json(c: &CaseReport) -> Value {
    let mut v = json!(c.figures);
    v["continuation"] = json!(c.path);
    v
}

/// The names of the arm coordinates: `joint<i>`, then `e<i>_<j>` (mode j of link i).
pub fn coordinate_names(scenario: &OcpScenario) -> Vec<String> {
    let arm = &scenario.task.system.arm;
    let mut names = scenario.joint_names.clone();
    for (i, link) in arm.spec().links.iter().enumerate() {
        for j in 1..=link.modes() {
            names.push(format!("e{}_{j}", i + 1));
        }
    }
    names
}

fn write_case_csv(
    dir: &Path,
    k: usize,
    scenario: &OcpScenario,
    c: &CaseReport,
) -> Result<PathBuf, CliError> {
    let names = coordinate_names(scenario);
    let n = scenario.joint_names.len();
    let mut header: Vec<String> = ["t", "base_x", "base_y", "base_th0"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    header.extend(names.iter().cloned());
    header.extend(names.iter().map(|s| format!("{s}_rate")));
    for j in 1..=n {
        header.extend([
            format!("u{j}"),
            format!("u{j}_lower"),
            format!("u{j}_upper"),
        ]);
    }
    header.extend(names.iter().map(|s| format!("costate_{s}")));
    header.extend(names.iter().map(|s| format!("costate_{s}_rate")));
    header.extend(["ee_x".to_string(), "ee_y".to_string()]);
    header.extend((1..=n).map(|i| format!("link{i}_deflection")));
    let tr = &c.trajectory;
    let file = dir.join(format!("trajectory_case{k}.csv"));
    crate::results::write_with(&file, |w| {
        writeln!(w, "{}", header.join(","))?;
        for i in 0..tr.t.len() {
            let mut row = vec![tr.t[i]];
            row.extend(tr.base[i]);
            row.extend(&tr.samples.x[i]);
            for j in 0..n {
                row.extend([tr.samples.u[i][j], tr.lower[i][j], tr.upper[i][j]]);
            }
            row.extend(&tr.samples.lambda[i]);
            row.extend(tr.end_effector[i]);
            row.extend(&tr.deflection[i]);
            let cells: Vec<String> = row.iter().map(|v| format!("{v:.10e}")).collect();
            writeln!(w, "{}", cells.join(","))?;
        }
        Ok(())
    })?;
    Ok(file)
}
