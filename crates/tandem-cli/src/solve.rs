//! Solving a single-arm scenario: the plan certified and checked by tandem-scenario
//! ([`ArmScenario::solve`]), the compared planners, the results written, the summary.
//!
//! The result of every scenario is a [`Solved`]: the JSON object `--json` prints (`status`,
//! `method`, `duration`, `gridpoints`, `sd_sq`, `switch_points`, `timing`, `check`, plus the
//! scenario's extras) and the readable summary. The other kinds of system have a `solve`
//! function of their own that returns the same (`solve_coop`, `solve_table`).

use crate::exit::CliError;
use crate::plots::{self, JointPanels, JointSeries, PhasePlane, PhaseProfile};
use crate::results::{ResultsFolder, write_json};
use serde::Serialize;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use tandem_scenario::arm::{ArmScenario, Bounds, SingleArm, default_dt};
use tandem_scenario::plan::{PlanRun, run_planner};
use tandem_scenario::solve::{CertifiedArm, PlanOptions, check_samples};
use tandem_topp::certify::Certification;
use tandem_topp::checker::{CheckReport, LimitKind};
use tandem_topp::trajectory::{Trajectory, TrajectorySamples};
use tandem_topp::{Outcome, Profile};

/// Most points of the maximum velocity curve computed for plots and `profile.json`.
pub const MVC_POINTS: usize = 1500;
/// How to solve.
#[derive(Clone, Debug, Default)]
pub struct SolveOptions {
    /// Solve the main planner this many times for the timing.
    pub repeats: usize,
    /// Draw a spinner while planning.
    pub progress: bool,
    /// Skip planning when the output folder holds complete results of this scenario
    /// ([`crate::results::resumed`]; `tandem batch --resume`).
    pub resume: bool,
    /// The content hash of the scenario file ([`crate::results::content_hash`]), recorded in
    /// `summary.json` and compared by `resume`; set by `solve_file`.
    pub scenario_hash: Option<String>,
    /// The checker's tolerance (fraction of a limit; None: its default, 1e-6), as `tandem check
    /// --tolerance` takes it.
    pub check_tolerance: Option<f64>,
}

/// Whether a plan was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// A plan (exit code 0).
    Optimal,
    /// No plan exists (exit code 2).
    Infeasible,
}

/// The answer of a study.
#[derive(Clone, Debug)]
pub struct Solved {
    /// Found or not.
    pub status: Status,
    /// The JSON object of `--json`.
    pub json: Value,
    /// The readable summary.
    pub summary: String,
    /// The message of an infeasible problem.
    pub message: String,
    /// Duration of the plan (s; infinite when infeasible).
    pub duration: f64,
    /// Largest checker violation (fraction of a limit), when checked.
    pub check: Option<f64>,
    /// Main planner's time (ms, median).
    pub solve_ms: f64,
    /// The results written, whose `summary.json` [`crate::results::finish`] writes last (None:
    /// no output folder, or skipped).
    pub results: Option<ResultsFolder>,
    /// Skipped by `--resume`: the outcome is the earlier run's.
    pub resumed: bool,
}

/// Energy figures of a sampled trajectory (trapezoid rule in time).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Energy {
    /// `integral sum_j |tau_j qdot_j| dt` (J): work the drives spend, braking counted.
    pub absolute_work: f64,
    /// `integral sum_j max(0, tau_j qdot_j) dt` (J): work the drives put in.
    pub positive_work: f64,
}

/// Work of the drive torques over `count` uniform time steps (trapezoid rule), evaluated one
/// sample at a time so that memory does not grow with the grid. `None` without a model.
fn energy(traj: &Trajectory, count: usize) -> Result<Option<Energy>, CliError> {
    if traj.model().is_none() || count < 1 {
        return Ok(None);
    }
    let mut state = traj.new_state();
    let mut power = |t: f64| -> Result<(f64, f64), CliError> {
        traj.eval(t, &mut state)
            .map_err(|e| CliError::internal(format!("sampling the trajectory: {e}")))?;
        let mut abs = 0.0;
        let mut pos = 0.0;
        for (tau, qdot) in state.tau.iter().zip(&state.qdot) {
            let p = tau * qdot;
            abs += p.abs();
            pos += p.max(0.0);
        }
        Ok((abs, pos))
    };
    let mut e = Energy {
        absolute_work: 0.0,
        positive_work: 0.0,
    };
    let t_end = traj.duration();
    let dt = t_end / count as f64;
    let mut prev = power(0.0)?;
    for k in 1..=count {
        let cur = power(t_end * k as f64 / count as f64)?;
        e.absolute_work += 0.5 * dt * (prev.0 + cur.0);
        e.positive_work += 0.5 * dt * (prev.1 + cur.1);
        prev = cur;
    }
    Ok(Some(e))
}

/// The `certification` object of the JSON result: what the repair did, and its time (the
/// replanning rounds and their checks, ms).
pub(crate) fn certification_json(c: Option<&Certification>, ms: f64) -> Value {
    match c {
        Some(c) => {
            let mut v = json!(c);
            v["time_ms"] = json!(ms);
            v
        }
        None => Value::Null,
    }
}

/// A fraction as a percentage, with enough digits for small ones.
fn percent(f: f64) -> String {
    let p = 100.0 * f;
    if p != 0.0 && p.abs() < 0.01 {
        format!("{p:.1e} %")
    } else {
        format!("{p:.3} %")
    }
}

/// One line on what certified planning did.
pub(crate) fn certification_line(c: &Certification) -> String {
    let exceeded = match c.uncertified_violation {
        Some(v) if v > c.tolerance => format!(
            " and exceeded a limit by {} between the gridpoints",
            percent(v)
        ),
        Some(_) => " and held every limit".to_string(),
        None => String::new(),
    };
    let before = format!(
        "the planner's own plan took {}{exceeded}",
        fmt_time(c.uncertified_duration)
    );
    if !c.enabled {
        return format!("off (--certify off): {before}");
    }
    if c.certified && c.rounds == 0 {
        return format!("yes, as planned: {before}");
    }
    let rounds = match c.rounds {
        1 => "1 repair round".to_string(),
        n => format!("{n} repair rounds"),
    };
    let sign = if c.price_percent < 0.0 { "-" } else { "+" };
    let what = format!(
        "{rounds}, limits tightened on {} stages, {sign}{} in time ({before})",
        c.tightened_stages,
        percent(c.price_percent.abs() / 100.0)
    );
    match (&c.stopped, c.certified) {
        (_, true) => format!("yes: {what}"),
        (Some(why), false) => format!("no: {why}; {what}"),
        (None, false) => format!("no: {what}"),
    }
}

fn fmt_time(t: f64) -> String {
    if t.is_finite() {
        format!("{t:.4} s")
    } else {
        "infinite".into()
    }
}

fn pct(v: f64) -> String {
    format!("{:.4}%", 100.0 * v)
}

/// Binding limits: name and fraction of stages, most frequent first.
fn binding_shares(names: &[String]) -> Vec<(String, f64)> {
    let mut counts: Vec<(String, usize)> = Vec::new();
    for n in names {
        match counts.iter_mut().find(|(k, _)| k == n) {
            Some((_, c)) => *c += 1,
            None => counts.push((n.clone(), 1)),
        }
    }
    counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let total = names.len().max(1) as f64;
    counts
        .into_iter()
        .map(|(k, c)| (k, c as f64 / total))
        .collect()
}

/// `profile.json` of every system kind: the planner's profile on its grid (`gridpoints`,
/// `sd_sq`, `sdot`, `sdd` per stage, `t` at the gridpoints), its switching points and kinds,
/// the binding limit of each stage and, for RA, the controllable sets. `t`: the gridpoint
/// times of the trajectory written (s).
pub fn profile_json(
    scenario: &str,
    method: &str,
    (profile, t): (&Profile, &[f64]),
    binding: &[String],
) -> Value {
    let (sw, kinds) = switch_json(profile);
    json!({
        "scenario": scenario,
        "method": method,
        "status": "optimal",
        "stages": profile.u.len(),
        "gridpoints": profile.grid,
        "sd_sq": profile.x,
        "sdot": profile.sdot(),
        "sdd": profile.u,
        "t": t,
        "switch_points": sw,
        "switch_point_kinds": kinds,
        "binding": binding,
        "controllable_sets": profile.controllable_sets,
    })
}

fn switch_json(p: &Profile) -> (Vec<f64>, Vec<tandem_topp::SwitchKind>) {
    (
        p.switch_points.iter().map(|s| s.s).collect(),
        p.switch_points.iter().map(|s| s.kind).collect(),
    )
}

fn sdot_at(p: &Profile, s: f64) -> f64 {
    let k = p.grid.partition_point(|&g| g < s).min(p.grid.len() - 1);
    p.x[k].max(0.0).sqrt()
}

fn compare_json(arm: &SingleArm, runs: &[PlanRun], main_duration: f64) -> Vec<Value> {
    runs.iter()
        .map(|r| match &r.outcome {
            Outcome::Solved(p) => {
                let (sw, kinds) = switch_json(p);
                json!({
                    "method": r.method.name(),
                    "status": "optimal",
                    "duration": p.duration(),
                    "relative_to_main": p.duration() / main_duration - 1.0,
                    "stages": p.u.len(),
                    "switch_points": sw,
                    "switch_point_kinds": kinds,
                    "timing": r.timing,
                    "dp": r.dp,
                    "binding": p.binding_names(&arm.problem),
                    "gridpoints": p.grid,
                    "sd_sq": p.x,
                })
            }
            Outcome::Infeasible(inf) => {
                let mut v = json!({
                    "method": r.method.name(),
                    "status": "infeasible",
                    "message": infeasible_message(arm, inf),
                    "s": inf.s,
                    "gridpoint": inf.gridpoint,
                    "constraint": inf.constraint,
                    "timing": r.timing,
                });
                add_cause_json(arm, inf, &mut v);
                v
            }
        })
        .collect()
}

/// The factor that the user's limits of kind `limit` (`"joint_torque"`, ...) carry on the
/// robot description's own limits (`torque = { scale = 0.2 }` gives 0.2, `"model"` 1), when
/// every joint carries the same one and the bounds are symmetric.
fn limit_scale(arm: &SingleArm, limit: &str) -> Option<f64> {
    let l = &arm.limits;
    let (bounds, model): (_, Vec<f64>) = match limit {
        "joint_torque" => (
            l.torque.as_ref()?,
            arm.model
                .bodies()
                .iter()
                .map(|b| b.joint.limits.effort)
                .collect(),
        ),
        "joint_velocity" => (
            l.velocity.as_ref()?,
            arm.model
                .bodies()
                .iter()
                .map(|b| b.joint.limits.velocity)
                .collect(),
        ),
        "joint_acceleration" => (
            l.acceleration.as_ref()?,
            arm.model
                .bodies()
                .iter()
                .map(|b| b.joint.limits.acceleration)
                .collect(),
        ),
        _ => return None,
    };
    let ratios: Vec<f64> = bounds
        .upper
        .iter()
        .zip(&bounds.lower)
        .zip(&model)
        .map(|((u, l), m)| {
            if *l == -*u && m.is_finite() && *m > 0.0 {
                u / m
            } else {
                f64::NAN
            }
        })
        .collect();
    let first = *ratios.first()?;
    (first.is_finite()
        && ratios
            .iter()
            .all(|r| (r - first).abs() <= 1e-9 * first.abs()))
    .then_some(first)
}

/// The message of an infeasible outcome, with the remedy in the scenario's terms (a torque
/// scale) when the diagnosis gives one.
fn infeasible_message(arm: &SingleArm, inf: &tandem_topp::Infeasibility) -> String {
    match inf.cause.as_deref() {
        Some(c) => {
            let scale = c
                .remedy
                .as_ref()
                .and_then(|r| r.factor.and(limit_scale(arm, &r.limit)));
            c.message(scale)
        }
        None => inf.message.clone(),
    }
}

/// The diagnosis's fields of an infeasible outcome: `cause` (its kind), `joint`, `limit`,
/// `s_range`, `gridpoint_range`, `remedy`, `rest_violations`.
fn add_cause_json(arm: &SingleArm, inf: &tandem_topp::Infeasibility, v: &mut Value) {
    let Some(c) = inf.cause.as_deref() else {
        return;
    };
    let remedy = c.remedy.as_ref().map(|r| {
        let scale = r.factor.and(limit_scale(arm, &r.limit));
        json!({
            "limit": r.limit,
            "factor": r.factor,
            "scale": scale.zip(r.factor).map(|(s, f)| s * f),
            "constraint": r.constraint,
            "bound": r.side,
            "needed": r.needed,
        })
    });
    if let Some(obj) = v.as_object_mut() {
        obj.insert("cause".into(), json!(c.kind));
        obj.insert("joint".into(), json!(c.joint));
        obj.insert("limit".into(), json!(c.limit));
        obj.insert("s_range".into(), json!(c.s_range));
        obj.insert("gridpoint_range".into(), json!(c.gridpoints));
        obj.insert("remedy".into(), json!(remedy));
        obj.insert("rest_violations".into(), json!(c.rest));
    }
}

fn plot_grid(grid: &[f64]) -> Vec<f64> {
    if grid.len() <= MVC_POINTS {
        return grid.to_vec();
    }
    let step = grid.len().div_ceil(MVC_POINTS);
    let mut s: Vec<f64> = grid.iter().step_by(step).copied().collect();
    if s.last() != grid.last() {
        s.push(grid[grid.len() - 1]);
    }
    s
}

fn phase_profiles(runs: &[&PlanRun]) -> Vec<PhaseProfile> {
    runs.iter()
        .filter_map(|r| r.outcome.profile().map(|p| (r, p)))
        .map(|(r, p)| PhaseProfile {
            label: format!("{}: {}", r.method.name(), fmt_time(p.duration())),
            s: p.grid.clone(),
            sdot: p.sdot(),
            switches: p
                .switch_points
                .iter()
                .map(|sw| (sw.s, sdot_at(p, sw.s)))
                .collect(),
        })
        .collect()
}

fn joint_figures(
    dir: &Path,
    formats: &[String],
    name: &str,
    arm: &SingleArm,
    s: &TrajectorySamples,
) -> Result<Vec<PathBuf>, String> {
    let n = s.dof;
    let m = s.len();
    let col = |v: &[f64], j: usize| -> Vec<f64> { (0..m).map(|k| v[k * n + j]).collect() };
    let unit = |j: usize, rev: &str, pri: &str| -> String {
        if arm.model.joint(j).kind == tandem_model::JointKind::Prismatic {
            pri.to_string()
        } else {
            rev.to_string()
        }
    };
    let all_revolute =
        (0..n).all(|j| arm.model.joint(j).kind != tandem_model::JointKind::Prismatic);
    let label = |what: &str, rev: &str, pri: &str| {
        if all_revolute {
            format!("{what} ({rev})")
        } else {
            format!("{what} ({rev} or {pri})")
        }
    };
    let mut files = Vec::new();
    let constant = |b: &Option<Bounds>, j: usize| {
        b.as_ref()
            .map(|b| (vec![b.lower[j]; m], vec![b.upper[j]; m]))
            .filter(|(l, u)| l[0].is_finite() || u[0].is_finite())
    };
    // Velocity and acceleration panels: samples against constant limits.
    let constant_panels =
        |what: &str, plural: &str, units: (&str, &str), values: &[f64], bounds| JointPanels {
            title: format!("{name}: joint {plural} and their limits"),
            y_label: label(what, units.0, units.1),
            t: s.t.clone(),
            joints: (0..n)
                .map(|j| JointSeries {
                    name: format!("{} ({})", s.joint_names[j], unit(j, units.0, units.1)),
                    values: col(values, j),
                    limits: constant(bounds, j),
                })
                .collect(),
        };
    let vel = constant_panels(
        "velocity",
        "velocities",
        ("rad/s", "m/s"),
        &s.qdot,
        &arm.limits.velocity,
    );
    files.extend(plots::joint_panels(dir, "joint_velocity", formats, &vel)?);
    let acc = constant_panels(
        "acceleration",
        "accelerations",
        ("rad/s²", "m/s²"),
        &s.qddot,
        &arm.limits.acceleration,
    );
    files.extend(plots::joint_panels(
        dir,
        "joint_acceleration",
        formats,
        &acc,
    )?);
    if s.has_tau() {
        let limits = |j: usize| -> Option<(Vec<f64>, Vec<f64>)> {
            let b = arm.limits.torque.as_ref()?;
            if arm.limits.speed_law {
                let act = arm.model.joint(j).actuator;
                let (lo, hi): (Vec<f64>, Vec<f64>) = (0..m)
                    .map(|k| act.torque_bounds(b.upper[j], s.qdot[k * n + j]))
                    .unzip();
                Some((lo, hi))
            } else {
                constant(&arm.limits.torque, j)
            }
        };
        let title = if arm.limits.speed_law {
            format!("{name}: joint torques and their speed-dependent limits")
        } else {
            format!("{name}: joint torques and their limits")
        };
        let tq = JointPanels {
            title,
            y_label: label("torque", "N m", "N"),
            t: s.t.clone(),
            joints: (0..n)
                .map(|j| JointSeries {
                    name: format!("{} ({})", s.joint_names[j], unit(j, "N m", "N")),
                    values: col(&s.tau, j),
                    limits: limits(j),
                })
                .collect(),
        };
        files.extend(plots::joint_panels(dir, "joint_torque", formats, &tq)?);
    }
    Ok(files)
}

/// Plans a single-arm scenario (or benchmark problem), checks and writes the results.
pub fn solve_single_arm(study: &ArmScenario, opts: &SolveOptions) -> Result<Solved, CliError> {
    let arm = &study.arm;
    if let Some(done) =
        (study.output.folder.as_deref()).and_then(|dir| crate::results::resumed(opts, dir))
    {
        return Ok(done);
    }
    let problem = &arm.problem;
    let spinner = crate::progress::spinner(
        opts.progress,
        &format!(
            "planning {} with {}",
            study.name,
            study.planner.method.name()
        ),
    );
    // The main planner's plan, certified and checked; from here on its outcome is the
    // certified one.
    let CertifiedArm {
        grid,
        run: main,
        trajectory,
        report: checked,
        certification,
        certify_ms,
    } = study.solve(&PlanOptions {
        repeats: opts.repeats,
        check_tolerance: opts.check_tolerance,
    })?;
    let mut others = Vec::new();
    for &m in &study.planner.compare {
        spinner.set_message(format!("planning {} with {}", study.name, m.name()));
        others.push(run_planner(problem, &grid, m, &study.planner.dp, 1)?);
    }
    spinner.finish_and_clear();
    let folder = study.output.folder.as_ref();
    if let Some(dir) = folder {
        crate::results::prepare_folder(dir)?;
    }
    let want_plots = folder.is_some() && !study.output.plots.is_empty();
    let mvc_s = plot_grid(grid.points());
    let mvc = if folder.is_some() {
        Some(
            tandem_topp::planners::ni::max_velocity_curve(problem, &mvc_s)
                .map_err(|e| CliError::internal(format!("maximum velocity curve: {e}")))?
                .into_iter()
                // NaN (nothing admissible) stays NaN: f64::max would turn it into 0.
                .map(|x| if x.is_nan() { x } else { x.max(0.0).sqrt() })
                .collect::<Vec<f64>>(),
        )
    } else {
        None
    };
    let mut files: Vec<PathBuf> = Vec::new();
    let phase_title = |extra: &str| format!("{}: phase plane{extra}", study.name);
    let mut all_runs: Vec<&PlanRun> = vec![&main];
    all_runs.extend(others.iter());
    let profile = match &main.outcome {
        Outcome::Infeasible(inf) => {
            let message = infeasible_message(arm, inf);
            let mut value = json!({
                "status": "infeasible",
                "scenario": study.name,
                "method": main.method.name(),
                "message": message,
                "s": inf.s,
                "gridpoint": inf.gridpoint,
                "constraint": inf.constraint,
                "stages": grid.stages(),
                "timing": main.timing,
                "compare": compare_json(arm, &others, f64::INFINITY),
            });
            add_cause_json(arm, inf, &mut value);
            if let (Some(dir), Some(mvc)) = (folder, &mvc)
                && want_plots
            {
                let pp = PhasePlane {
                    title: phase_title(" (infeasible)"),
                    mvc: (mvc_s.clone(), mvc.clone()),
                    profiles: phase_profiles(&all_runs),
                };
                files.extend(
                    plots::phase_plane(dir, &study.output.plots, &pp).map_err(|e| {
                        CliError::internal(format!("plotting the phase plane: {e}"))
                    })?,
                );
            }
            let mut summary = String::new();
            let _ = writeln!(
                summary,
                "{}: no plan with {} on {} stages",
                study.name,
                main.method.name(),
                grid.stages()
            );
            let _ = writeln!(summary, "  why             {message}");
            if let Some(c) = &inf.constraint {
                let _ = writeln!(summary, "  binding limit   {c} at s = {:.4}", inf.s);
            }
            if let Some(mvc) = &mvc {
                let bad: Vec<f64> = mvc_s
                    .iter()
                    .zip(mvc)
                    .filter(|(_, v)| v.is_nan())
                    .map(|(s, _)| *s)
                    .collect();
                if let (Some(a), Some(b)) = (bad.first(), bad.last()) {
                    let _ = writeln!(
                        summary,
                        "  note            no speed at all is admissible at {} of {} sampled points between s = {a:.4} and s = {b:.4}: the limits cannot even hold the robot still there",
                        bad.len(),
                        mvc_s.len()
                    );
                }
            }
            if let Some(dir) = folder {
                let _ = writeln!(summary, "  results         {}", dir.display());
            }
            return Ok(Solved {
                status: Status::Infeasible,
                results: folder.map(|dir| ResultsFolder {
                    dir: dir.clone(),
                    files,
                    summary: value.clone(),
                }),
                json: value,
                summary,
                message,
                duration: f64::INFINITY,
                check: None,
                solve_ms: main.timing.solve_ms_median,
                resumed: false,
            });
        }
        Outcome::Solved(p) => p,
    };
    let (Some(traj), Some(report)) = (&trajectory, checked) else {
        return Err(CliError::internal("a solved plan without its trajectory"));
    };
    let en = energy(traj, check_samples(grid.stages()))?;
    let duration = profile.duration();
    let (sw, kinds) = switch_json(profile);
    let binding = profile.binding_names(problem);
    let shares = binding_shares(&binding);
    if let Some(dir) = folder {
        let (csv, samples) = write_trajectory_csv(dir, traj, study.output.dt)?;
        files.push(csv);
        let mut prof = profile_json(
            &study.name,
            main.method.name(),
            (profile, traj.gridpoint_times()),
            &binding,
        );
        prof["maximum_velocity_curve"] =
            json!({"s": mvc_s, "sdot": mvc.clone().unwrap_or_default()});
        prof["compare"] = json!(compare_json(arm, &others, duration));
        files.push(write_json(dir, "profile.json", &prof)?);
        if want_plots {
            let mvc = mvc.clone().unwrap_or_default();
            let pp = PhasePlane {
                title: phase_title(""),
                mvc: (mvc_s.clone(), mvc),
                profiles: phase_profiles(&all_runs),
            };
            let plot_err = |e: String| CliError::internal(format!("plotting: {e}"));
            files.extend(plots::phase_plane(dir, &study.output.plots, &pp).map_err(plot_err)?);
            files.extend(
                joint_figures(dir, &study.output.plots, &study.name, arm, &samples)
                    .map_err(plot_err)?,
            );
        }
    }
    let mut value = json!({
        "status": "optimal",
        "scenario": study.name,
        "method": main.method.name(),
        "duration": duration,
        "energy": en,
        "stages": profile.u.len(),
        "gridpoints": profile.grid,
        "sd_sq": profile.x,
        "sdd": profile.u,
        "switch_points": sw,
        "switch_point_kinds": kinds,
        "binding": binding,
        "binding_shares": shares.iter().map(|(k, f)| json!({"limit": k, "fraction_of_stages": f})).collect::<Vec<_>>(),
        "timing": main.timing,
        "dp": main.dp,
        "certification": certification_json(certification.as_ref(), certify_ms),
        "check": report,
        "compare": compare_json(arm, &others, duration),
    });
    // The planner's profile must pass the checker where the planner imposed the limits (the
    // gridpoints); one that does not is no plan, whatever the planner said: exit 2, with the
    // files kept for inspection.
    let rejection = tandem_scenario::solve::gridpoint_failure(&report);
    if let Some(m) = &rejection {
        mark_rejected(&mut value, m);
    }
    let mut results = None;
    if let Some(dir) = folder {
        let names: Vec<String> = files
            .iter()
            .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
            .chain(std::iter::once("summary.json".to_string()))
            .collect();
        let mut summary_json = value.clone();
        if let Some(obj) = summary_json.as_object_mut() {
            for k in ["gridpoints", "sd_sq", "sdd", "binding"] {
                obj.remove(k);
            }
            if let Some(Value::Array(c)) = obj.get_mut("compare") {
                for e in c.iter_mut().filter_map(Value::as_object_mut) {
                    for k in ["gridpoints", "sd_sq", "binding"] {
                        e.remove(k);
                    }
                }
            }
            obj.insert("description".into(), json!(study.description));
            obj.insert("scenario_file".into(), json!(study.file));
            obj.insert("files".into(), json!(names));
            obj.insert("tandem_version".into(), json!(env!("CARGO_PKG_VERSION")));
        }
        results = Some(ResultsFolder::new(
            dir,
            files.clone(),
            summary_json,
            &mut value,
        ));
    }
    let summary = summary_text(
        study,
        arm,
        &main,
        &others,
        profile,
        &report,
        en,
        &shares,
        folder,
        &files,
        certification.as_ref(),
    );
    let (status, message) = match rejection {
        None => (Status::Optimal, String::new()),
        Some(m) => (Status::Infeasible, m),
    };
    Ok(Solved {
        status,
        json: value,
        summary,
        message,
        duration,
        check: Some(report.max_violation.max()),
        solve_ms: main.timing.solve_ms_median,
        results,
        resumed: false,
    })
}

/// Samples `traj` every `dt` s (default 1 ms, coarsened to at most
/// `MAX_DEFAULT_SAMPLES` samples) and writes them to `dir/trajectory.csv`, the time samples
/// of every system kind: one column per system joint (`q_robot.joint1`, `q_table.x` for
/// systems of several devices).
pub fn write_trajectory_csv(
    dir: &Path,
    traj: &Trajectory,
    dt: Option<f64>,
) -> Result<(PathBuf, TrajectorySamples), CliError> {
    let dt = dt.unwrap_or_else(|| default_dt(traj.duration()));
    let samples = traj
        .sample(dt)
        .map_err(|e| CliError::input(format!("output.dt: {e}")))?;
    let csv = dir.join("trajectory.csv");
    crate::results::write_with(&csv, |mut w| samples.write_csv(&mut w))?;
    Ok((csv, samples))
}

/// Turns a planned result's JSON into that of a plan the checker rejects: status
/// `infeasible`, cause `plan_fails_check`, and the checker's finding as the message.
pub fn mark_rejected(value: &mut Value, message: &str) {
    if let Some(obj) = value.as_object_mut() {
        obj.insert("status".into(), json!("infeasible"));
        obj.insert("cause".into(), json!("plan_fails_check"));
        obj.insert("message".into(), json!(message));
    }
}

#[allow(clippy::too_many_arguments)]
fn summary_text(
    study: &ArmScenario,
    arm: &SingleArm,
    main: &PlanRun,
    others: &[PlanRun],
    profile: &Profile,
    report: &CheckReport,
    en: Option<Energy>,
    shares: &[(String, f64)],
    folder: Option<&PathBuf>,
    files: &[PathBuf],
    certification: Option<&Certification>,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} planned on {} stages: {} ({} joints), {}",
        study.name,
        main.method.name(),
        profile.u.len(),
        arm.name,
        arm.model.dof(),
        arm.path_description
    );
    let energy = en
        .map(|e| {
            format!(
                "   (energy {:.3} J of drive work, {:.3} J positive)",
                e.absolute_work, e.positive_work
            )
        })
        .unwrap_or_default();
    let _ = writeln!(
        s,
        "  duration        {}{energy}",
        fmt_time(profile.duration())
    );
    let sw: Vec<String> = profile
        .switch_points
        .iter()
        .map(|p| {
            format!(
                "s = {:.4} ({})",
                p.s,
                serde_json::to_value(p.kind)
                    .ok()
                    .and_then(|v| v.as_str().map(String::from))
                    .unwrap_or_default()
            )
        })
        .collect();
    let _ = writeln!(
        s,
        "  switch points   {}",
        if sw.is_empty() {
            "none".to_string()
        } else {
            sw.join(", ")
        }
    );
    let top: Vec<String> = shares
        .iter()
        .take(4)
        .map(|(k, f)| format!("{k} {:.0}%", 100.0 * f))
        .collect();
    let more = if shares.len() > 4 {
        format!(", {} more", shares.len() - 4)
    } else {
        String::new()
    };
    let _ = writeln!(
        s,
        "  binding limits  {}{more} (share of stages)",
        top.join(", ")
    );
    if let Some(c) = certification {
        let _ = writeln!(s, "  certified       {}", certification_line(c));
    }
    let verdict = verdict_line(report);
    let _ = writeln!(s, "  checker         {verdict}");
    for line in report.summary().lines().skip(1) {
        let _ = writeln!(s, "                {line}");
    }
    for r in others {
        let line = match &r.outcome {
            Outcome::Solved(p) => format!(
                "{}: {} ({:+.3}% vs {}), {:.3} ms",
                r.method.name(),
                fmt_time(p.duration()),
                100.0 * (p.duration() / profile.duration() - 1.0),
                main.method.name(),
                r.timing.solve_ms_median
            ),
            Outcome::Infeasible(inf) => {
                format!(
                    "{}: infeasible ({})",
                    r.method.name(),
                    infeasible_message(arm, inf)
                )
            }
        };
        let _ = writeln!(s, "  compared        {line}");
    }
    let _ = writeln!(
        s,
        "  compute time    {:.3} ms (rows + solve, median of {})",
        main.timing.solve_ms_median, main.timing.repeats
    );
    if let Some(dir) = folder {
        let plots = files
            .iter()
            .filter(|f| f.extension().is_some_and(|e| e == "png" || e == "svg"))
            .count();
        let _ = writeln!(
            s,
            "  results         {}/ (trajectory.csv, profile.json, summary.json, {plots} plots)",
            dir.display()
        );
    }
    s
}

/// One line: the checker's verdict and, when a limit is exceeded, the worst place.
pub fn verdict_line(report: &CheckReport) -> String {
    let evaluated = format!(
        "{} gridpoint states and {} samples between them",
        report.evaluated.gridpoint_states, report.evaluated.between_samples
    );
    let place = |l: Option<&tandem_topp::checker::LimitReport>| {
        l.and_then(|l| {
            l.worst
                .map(|e| format!("{}[{}] at t = {:.4} s", l.constraint, l.label, e.t))
        })
        .unwrap_or_default()
    };
    let worst = place(report.worst_planned());
    let position = report.max_violation.get(LimitKind::Position);
    let range = if position > report.tolerance {
        format!(
            "; the path leaves a joint's range by up to {} of its half-width ({})",
            pct(position),
            place(report.worst_of(LimitKind::Position))
        )
    } else {
        String::new()
    };
    let planned = report.max_violation.max_planned();
    if report.ok {
        format!(
            "ok: no limit exceeded on {evaluated} (tolerance {:.0e})",
            report.tolerance
        )
    } else if report.ok_at_gridpoints == Some(true) && planned <= report.tolerance {
        format!("every limit the planner imposes holds on {evaluated}{range}")
    } else if report.ok_at_gridpoints == Some(true) {
        format!(
            "every limit holds at the gridpoints; between them exceeded by up to {} ({worst}; more gridpoints make it smaller){range}",
            pct(planned)
        )
    } else {
        let at_grid = report
            .at_gridpoints
            .as_ref()
            .map(|f| f.max_violation.max_planned())
            .unwrap_or(planned);
        format!(
            "LIMITS EXCEEDED at the gridpoints: by up to {} ({worst}){range}",
            pct(at_grid)
        )
    }
}
