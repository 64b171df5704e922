//! `tandem solve` for a robot with a positioning table (scenarios with `[table]` or `[split]`,
//! built by tandem-scenario): the search over motion splits with one progress bar, the
//! report as JSON (`splits`, `best`, `timing`, ...) in `summary.json` and on `--json`, and
//! tandem-table's plots (heat maps of time and energy over the split, joint histories) drawn
//! with the bundled font.

use crate::exit::CliError;
use crate::solve::{
    SolveOptions, Solved, Status, profile_json, verdict_line, write_trajectory_csv,
};
use std::fmt::Write as _;
use std::sync::Mutex;
use tandem_scenario::solve::{PlanOptions, gridpoint_failure, table_duration};
use tandem_scenario::table::TableScenario;
use tandem_table::plots;

/// Plans a robot-and-table scenario.
pub fn solve(scenario: &TableScenario, opts: &SolveOptions) -> Result<Solved, CliError> {
    let Some(folder) = scenario.output.folder.clone() else {
        return Err(CliError::internal(
            "a robot-and-table scenario without an output folder",
        ));
    };
    if let Some(done) = crate::results::resumed(opts, &folder) {
        return Ok(done);
    }
    let bar = Mutex::new(None::<(String, indicatif::ProgressBar)>);
    let progress = |p: tandem_table::Progress| {
        if !opts.progress {
            return;
        }
        if let Ok(mut b) = bar.lock() {
            let phase = format!("{:?}", p.phase).to_lowercase();
            let fresh = b.as_ref().is_none_or(|(ph, _)| *ph != phase);
            if fresh {
                if let Some((_, old)) = b.take() {
                    old.finish_and_clear();
                }
                *b = Some((
                    phase.clone(),
                    crate::progress::bar(true, p.total as u64, &phase),
                ));
            }
            if let Some((_, pb)) = b.as_ref() {
                pb.set_position(p.done as u64);
            }
        }
    };
    let options = PlanOptions {
        repeats: opts.repeats,
        check_tolerance: opts.check_tolerance,
    };
    let report = scenario.solve(&options, &progress)?;
    if let Ok(mut b) = bar.lock()
        && let Some((_, pb)) = b.take()
    {
        pb.finish_and_clear();
    }

    crate::results::prepare_folder(&folder)?;
    let mut files = Vec::new();
    if let Some(m) = &report.best_motion {
        files.push(write_trajectory_csv(&folder, &m.trajectory, scenario.output.dt)?.0);
        let prof = profile_json(
            &report.scenario,
            "dp",
            (&m.profile, m.trajectory.gridpoint_times()),
            &m.binding,
        );
        files.push(crate::results::write_json(&folder, "profile.json", &prof)?);
    }
    let written = plots::write_report_plots(&report, &folder, &scenario.output.plots)
        .map_err(|e| CliError::internal(format!("plotting: {e}")))?;
    let plot_count = written.len();
    files.extend(written);
    let mut value = serde_json::to_value(&report).map_err(|e| CliError::internal(e.to_string()))?;
    // As for a single arm: a plan that exceeds a limit at its gridpoints is no plan.
    let rejection = report.check.as_ref().and_then(gridpoint_failure);
    if let Some(m) = &rejection {
        crate::solve::mark_rejected(&mut value, m);
    }
    let results = crate::results::ResultsFolder::new(&folder, files, value.clone(), &mut value);
    let mut summary = String::new();
    let solved = report.best.is_some();
    let _ = writeln!(
        summary,
        "{}: {} splits on {} stages (torque-speed law {})",
        report.scenario,
        report.splits.len(),
        report.stages,
        report.torque_speed
    );
    for (what, b) in [
        ("best split", &report.best),
        ("refined", &report.refined),
        ("robot alone", &report.robot_alone),
        ("table alone", &report.table_alone),
    ] {
        if let Some(b) = b {
            let energy = b
                .energy
                .map(|e| format!(", energy {e:.3} J"))
                .unwrap_or_default();
            let _ = writeln!(
                summary,
                "  {what:<15} a = {:.3}, b = {:.3}: {:.4} s{energy}",
                b.a, b.b, b.duration
            );
        }
    }
    if let Some(c) = &report.certification {
        let _ = writeln!(
            summary,
            "  certified       {}",
            crate::solve::certification_line(c)
        );
    }
    if let Some(c) = &report.check {
        let _ = writeln!(summary, "  checker (best)  {}", verdict_line(c));
    }
    let _ = writeln!(
        summary,
        "  results         {}/ (summary.json{}, {} plots)",
        folder.display(),
        if report.best_motion.is_some() {
            ", trajectory.csv, profile.json"
        } else {
            ""
        },
        plot_count
    );
    let (status, message) = match (solved, rejection) {
        (true, None) => (Status::Optimal, String::new()),
        (true, Some(m)) => (Status::Infeasible, m),
        (false, _) => (
            Status::Infeasible,
            "no split of the grid is feasible".into(),
        ),
    };
    Ok(Solved {
        status,
        message,
        // The plan written out: the certified one when certification replanned it.
        duration: table_duration(&report).unwrap_or(f64::INFINITY),
        check: report.check.as_ref().map(|c| c.max_violation.max()),
        solve_ms: value["timing"]["total_ms"].as_f64().unwrap_or(f64::NAN),
        json: value,
        summary,
        results: Some(results),
        resumed: false,
    })
}
