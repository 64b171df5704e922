//! `tandem solve` for cooperating arms carrying an object (scenarios with `[object]`,
//! `[[arm]]`, `[[grasp]]`, built by tandem-scenario): plans with LPP-NI, LPP-RA or OLD, prints
//! the JSON of [`crate::coop_json::solve_json`] (the single-arm fields plus `load_shares`) and
//! writes `summary.json`, `trajectory.csv` (every arm's joints in time, as for every system),
//! `profile.json` (the profile on the output grid, as for every system),
//! `gridpoints.csv` (joint states, torques, wrenches and load shares at the gridpoints),
//! `figures.json` (the data of the paper's figures) and the plots to the output folder.

use crate::coop_json::solve_json;
use crate::exit::CliError;
use crate::solve::{
    SolveOptions, Solved, Status, profile_json, verdict_line, write_trajectory_csv,
};
use std::fmt::Write as _;
use tandem_coop::figure_data;
use tandem_scenario::coop::CoopScenario;
use tandem_scenario::solve::PlanOptions;

/// Plans a cooperative scenario.
pub fn solve(scenario: &CoopScenario, opts: &SolveOptions) -> Result<Solved, CliError> {
    let (sys, method) = (&scenario.system, scenario.method);
    let name = &scenario.name;
    let Some(folder) = scenario.output.folder.clone() else {
        return Err(CliError::internal(
            "a cooperative scenario without an output folder",
        ));
    };
    if let Some(done) = crate::results::resumed(opts, &folder) {
        return Ok(done);
    }
    let spinner = crate::progress::spinner(
        opts.progress,
        &format!("planning {name} with {}", method.name()),
    );
    // Certified (or, off, the planner's own plan checked): the plan reported from here on.
    let solved = scenario.solve(&PlanOptions {
        repeats: opts.repeats,
        check_tolerance: opts.check_tolerance,
    })?;
    spinner.finish_and_clear();
    let (certified, timing) = (&solved.certified, solved.timing);
    let last = &certified.plan;
    let rep = solved.at_gridpoints.as_ref();
    let checked = certified.trajectory.as_ref().zip(certified.report.as_ref());
    let mut value = solve_json(name, sys, last, (rep, checked.map(|c| c.1)), timing)?;
    value["certification"] =
        crate::solve::certification_json(certified.certification.as_ref(), solved.certify_ms);
    // A plan that exceeds a limit at its gridpoints is no plan, whatever the planner said
    // (exit 2; the files are written for inspection).
    let check_failure = solved.rejection();
    if let Some(m) = &check_failure {
        crate::solve::mark_rejected(&mut value, m);
    }
    crate::results::prepare_folder(&folder)?;
    let mut files = Vec::new();
    let mut plot_count = 0;
    if let Some(rep) = rep {
        let fig = figure_data(&format!("{name} ({})", method.name()), sys, last, rep)
            .map_err(|e| CliError::internal(e.to_string()))?;
        if let Some((traj, _)) = checked {
            files.push(write_trajectory_csv(&folder, traj, scenario.output.dt)?.0);
        }
        if let Some(p) = last.profile() {
            let binding = crate::coop_json::binding_names(sys, &p.binding);
            let prof = profile_json(name, method.name(), (p, &p.times()), &binding);
            files.push(crate::results::write_json(&folder, "profile.json", &prof)?);
        }
        let csv = folder.join("gridpoints.csv");
        crate::results::write_text(&csv, &gridpoints_csv(sys, rep))?;
        files.push(csv);
        let formats = &scenario.output.plots;
        if !formats.is_empty() {
            let plots = tandem_coop::plots::write_figures(&fig, &folder, name, formats)
                .map_err(|e| CliError::internal(format!("plotting: {e}")))?;
            plot_count = plots.len();
            files.extend(plots);
        }
        let fig = serde_json::to_value(&fig).map_err(|e| CliError::internal(e.to_string()))?;
        files.push(crate::results::write_json(&folder, "figures.json", &fig)?);
    }
    let results = crate::results::ResultsFolder::new(&folder, files, value.clone(), &mut value);
    let mut summary = String::new();
    let arms: Vec<&str> = sys.arms.iter().map(|a| a.name.as_str()).collect();
    let planned = last.profile().is_some();
    let solved = planned && check_failure.is_none();
    if planned {
        let _ = writeln!(
            summary,
            "{}: {} planned on {} stages: {} arms ({}) carrying an object",
            name,
            method.name(),
            scenario.settings.stages,
            arms.len(),
            arms.join(", ")
        );
        let _ = writeln!(summary, "  duration        {:.4} s", last.duration);
        if let Some(sw) = value["switch_points"].as_array() {
            let s: Vec<String> = sw
                .iter()
                .filter_map(|v| v.as_f64())
                .map(|v| format!("s = {v:.4}"))
                .collect();
            let _ = writeln!(
                summary,
                "  switch points   {}",
                if s.is_empty() {
                    "none".into()
                } else {
                    s.join(", ")
                }
            );
        }
        if let Some(rep) = rep {
            let c = &rep.check;
            let _ = writeln!(
                summary,
                "  gridpoints      torque violation {:.3e} (utilization {:.3}), force-limit violation {:.3e}, object equation residual {:.1e}",
                c.torque_violation,
                c.torque_utilization,
                c.force_limit_violation,
                c.object_equation_residual
            );
        }
        if let Some(c) = &certified.certification {
            let _ = writeln!(
                summary,
                "  certified       {}",
                crate::solve::certification_line(c)
            );
        }
        if let Some((_, c)) = checked {
            let _ = writeln!(summary, "  checker         {}", verdict_line(c));
        }
    } else {
        let _ = writeln!(
            summary,
            "{}: no plan with {}: {}",
            name,
            method.name(),
            value["message"].as_str().unwrap_or("infeasible")
        );
    }
    let _ = writeln!(
        summary,
        "  compute time    {:.3} ms (median of {})",
        timing.total.solve_ms_median, timing.total.repeats
    );
    let _ = writeln!(
        summary,
        "  results         {}/ (summary.json{})",
        folder.display(),
        if rep.is_some() {
            format!(
                ", trajectory.csv, profile.json, gridpoints.csv, figures.json, {plot_count} plots"
            )
        } else {
            String::new()
        }
    );
    Ok(Solved {
        status: if solved {
            Status::Optimal
        } else {
            Status::Infeasible
        },
        message: value["message"].as_str().unwrap_or_default().to_string(),
        duration: if solved { last.duration } else { f64::INFINITY },
        check: checked.map(|c| c.1.max_violation.max()),
        solve_ms: timing.total.solve_ms_median,
        json: value,
        summary,
        results: Some(results),
        resumed: false,
    })
}

/// The plan at its gridpoints as CSV: `t, s, sdot, sddot`, then per arm and joint `q`, `qdot`,
/// `qddot`, `tau`, then per arm its wrench on the object (world axes, at the centre of mass:
/// `fx, fy, fz` in N, `mx, my, mz` in N m) and its load share.
fn gridpoints_csv(sys: &tandem_coop::CoopSystem, rep: &tandem_coop::CoopReport) -> String {
    let mut header = vec!["t".to_string(), "s".into(), "sdot".into(), "sddot".into()];
    for arm in &sys.arms {
        let joints = arm.model.joint_names();
        for what in ["q", "qdot", "qddot", "tau"] {
            for j in &joints {
                header.push(format!("{what}_{}_{j}", arm.name));
            }
        }
    }
    for arm in &sys.arms {
        for c in ["fx", "fy", "fz", "mx", "my", "mz", "share"] {
            header.push(format!("{c}_{}", arm.name));
        }
    }
    let mut out = header.join(",") + "\n";
    for g in &rep.gridpoints {
        let mut row: Vec<f64> = vec![g.t, g.s, g.sdot, g.sddot];
        for a in &g.arms {
            for v in [&a.q, &a.qdot, &a.qddot, &a.torque] {
                row.extend(v.iter().copied());
            }
        }
        for a in &g.arms {
            row.extend(a.wrench);
            row.push(a.share);
        }
        let cells: Vec<String> = row.iter().map(|v| format!("{v:.12e}")).collect();
        out += &(cells.join(",") + "\n");
    }
    out
}
