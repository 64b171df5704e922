//! `tandem solve` for cooperating arms carrying an object (scenarios with `[object]`,
//! `[[arm]]`, `[[grasp]]`, built by tandem-scenario): plans with LPP-NI, LPP-RA or OLD, prints
//! the JSON of [`crate::coop_json::solve_json`] (the single-arm fields plus `load_shares`) and
//! writes `summary.json`, `trajectory.csv` (every arm's joints in time, as for every system),
//! `profile.json` (the profile on the output grid, as for every system),
//! `gridpoints.csv` (joint states, torques, wrenches and load shares at the gridpoints),
//! `figures.json` (the data of the paper's figures) and the plots to the output folder.

use crate::coop_json::{Timing, solve_json};
use crate::exit::CliError;
use crate::solve::{
    SolveOptions, Solved, Status, profile_json, verdict_line, write_trajectory_csv,
};
use std::fmt::Write as _;
use tandem_coop::{CoopPlan, ReportSettings, figure_data, report};
use tandem_scenario::coop::CoopScenario;

/// Plans a cooperative scenario.
pub fn solve(scenario: &CoopScenario, opts: &SolveOptions) -> Result<Solved, CliError> {
    let (sys, method, settings) = (&scenario.system, scenario.method, &scenario.settings);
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
    let plans: Vec<CoopPlan> = (0..opts.repeats.max(1))
        .map(|_| scenario.plan())
        .collect::<Result<_, _>>()?;
    spinner.finish_and_clear();
    let timing = Timing::from_plans(&plans.iter().collect::<Vec<_>>());
    let own = plans
        .last()
        .ok_or_else(|| CliError::internal("no plan was run"))?;
    // Certified (or, off, the planner's own plan checked): the plan reported from here on.
    let start = std::time::Instant::now();
    let certified = tandem_coop::certify::certify(
        sys,
        method,
        settings,
        &crate::coop_json::check_settings(opts.check_tolerance),
        &if scenario.certify {
            tandem_topp::certify::CertifySettings::default()
        } else {
            tandem_topp::certify::CertifySettings::off()
        },
        own.clone(),
    )
    .map_err(|e| CliError::internal(format!("certifying the plan: {e}")))?;
    let certify_ms = start.elapsed().as_secs_f64() * 1e3;
    let last = &certified.plan;
    let report_settings = ReportSettings::default();
    let rep = last
        .profile()
        .map(|_| report(sys, last, &report_settings))
        .transpose()
        .map_err(|e| CliError::internal(format!("checking the plan: {e}")))?;
    let checked = certified.trajectory.clone().zip(certified.report.clone());
    let mut value = solve_json(
        name,
        sys,
        last,
        (rep.as_ref(), checked.as_ref().map(|c| &c.1)),
        timing,
    )?;
    value["certification"] =
        crate::solve::certification_json(certified.certification.as_ref(), certify_ms);
    // A plan that exceeds a limit at its gridpoints (beyond the checker's tolerance) is no
    // plan, whatever the planner said (exit 2; the files are written for inspection). The
    // object equation residual is reported, not judged here: it measures how well the arms'
    // joint splines follow the object path, which a coarse grid makes worse, not a limit.
    let tolerance = report_settings.violation_tolerance;
    let check_failure = rep
        .as_ref()
        .map(|r| &r.check)
        .filter(|c| {
            [
                c.torque_violation,
                c.force_limit_violation,
                c.speed_violation,
                c.acceleration_violation,
            ]
            .iter()
            .any(|v| *v > tolerance || v.is_nan())
        })
        .map(|c| {
            format!(
                "the planner's plan exceeds the limits at its gridpoints (relative violations: torque {:.3e}, internal force {:.3e}, speed {:.3e}, acceleration {:.3e}; tolerance {tolerance:.0e}): the checker rejects it, so there is no valid plan; the limits may allow almost no motion, or the grid is too coarse",
                c.torque_violation,
                c.force_limit_violation,
                c.speed_violation,
                c.acceleration_violation,
            )
        });
    if let Some(m) = &check_failure {
        crate::solve::mark_rejected(&mut value, m);
    }
    crate::results::prepare_folder(&folder)?;
    let mut files = Vec::new();
    let mut plot_count = 0;
    if let Some(rep) = &rep {
        let fig = figure_data(&format!("{name} ({})", method.name()), sys, last, rep)
            .map_err(|e| CliError::internal(e.to_string()))?;
        if let Some((traj, _)) = &checked {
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
            settings.stages,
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
        if let Some(rep) = &rep {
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
        if let Some((_, c)) = &checked {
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
        check: checked.as_ref().map(|c| c.1.max_violation.max()),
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
