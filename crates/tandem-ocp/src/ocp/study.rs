//! A planar arm on its base moving between two states in a fixed time, as a user plans it: the
//! task ([`ArmTask`]: the arm on its base, motor bounds, ends, `t_f`, the weights), its sweep
//! over the joint-speed weight ([`ArmTask::solve`], each case checked independently and
//! summarized in [`CaseFigures`], sampled in [`CaseTrajectory`]), and the largest payload the
//! motors can carry on the task ([`ArmTask::max_payload`]).
//!
//! The cost is Korayem et al.'s `J = integral of 1/2 (X1' W1 X1 + X2' W2 X2 + U' R U) dt` with
//! `W1` on the joint angles (`joint_angle_weight`; modal coordinates unweighted),
//! `W2 = diag(w, .., w, 0, .., 0)` on the joint speeds (the swept `w`; modal rates unweighted)
//! and a diagonal `R`.

use super::Saturation;
use super::check::{CheckSettings, OcpCheck, Samples, check_answer};
use super::sweep::{
    ContinuationSettings, SweepCase, WeightStep, quintic_guess, sweep_with_progress,
};
use super::tpbvp::OcpSolution;
use super::{Boundary, ControlBounds, OcpError, OptimalControlProblem, QuadraticCost, Result};
use crate::bvp::BvpStatus;
use crate::model::{MobileArm, ModelError};
use serde::Serialize;

/// The point-to-point task of an arm on its base.
#[derive(Clone, Debug)]
pub struct ArmTask {
    /// The arm on its prescribed base.
    pub system: MobileArm,
    /// Bounds on the joint torques (N m), constant or motor lines.
    pub bounds: ControlBounds,
    /// End states (`x = [q_a; qd_a]`, length `2 n_a`).
    pub boundary: Boundary,
    /// Duration `t_f` (s), > 0.
    pub t_final: f64,
    /// Diagonal of `R` (1/(N m)^2 s, length n links), each > 0.
    pub control_weight: Vec<f64>,
    /// Weight on every joint angle (`W1`'s joint entries), >= 0.
    pub joint_angle_weight: f64,
    /// The swept weights `w` on the joint speeds (`W2`'s joint entries), each >= 0.
    pub joint_speed_weights: Vec<f64>,
    /// The continuation.
    pub continuation: ContinuationSettings,
    /// Nodes of the default guess's mesh (at least 2).
    pub guess_nodes: usize,
    /// When a flexible arm starts from its rigid counterpart's answer.
    pub rigid_start: RigidStart,
    /// Samples of each case's trajectory (at least 2; uniform in time).
    pub samples: usize,
    /// Tolerance of the independent checks (end-state error, bounds, minimum condition, cost).
    pub check_tolerance: f64,
    /// Settings of the checks.
    pub check: CheckSettings,
}

/// When the sweep of an arm with flexible links starts from the answer of the same arm with
/// rigid links (the continuation from rigid to flexible).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RigidStart {
    /// Only when the first case does not converge from the default guess (default).
    #[default]
    Fallback,
    /// Always.
    Always,
    /// Never.
    Never,
}

/// How a case's solver run ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolverFigures {
    /// Nodes of the final mesh.
    pub nodes: usize,
    /// Mesh iterations over every solve of the case (inserted weights and smooth clips too).
    pub iterations: usize,
    /// Largest RMS relative collocation residual of the final solve.
    pub max_residual: f64,
}

/// The figures of one case, as `tandem solve --json` prints them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseFigures {
    /// The joint-speed weight `w`.
    pub weight: f64,
    /// `"converged"`, or `"not_converged"` with the reason in `reason`.
    pub status: String,
    /// Why it did not converge (empty when it did).
    #[serde(skip_serializing_if = "String::is_empty")]
    pub reason: String,
    /// The cost `J` along the solution.
    pub cost: f64,
    /// Smallest joint speed over the joints and the samples (rad/s).
    pub joint_speed_min: f64,
    /// Largest joint speed (rad/s).
    pub joint_speed_max: f64,
    /// Largest `|u_i|` per joint (N m, length n).
    pub control_abs_max: Vec<f64>,
    /// Fraction of the samples at which each control sits on a bound (per joint, length n).
    pub time_at_bound: Vec<f64>,
    /// Largest deflection `|w_i(x)|` along each link over the samples (m, length n).
    pub deflection_abs_max: Vec<f64>,
    /// The base heading `th0(t_f)` (rad).
    pub base_heading_end: f64,
    /// The solver's run.
    pub solver: SolverFigures,
}

/// One case's trajectory at uniform samples in time (each vector one entry per sample).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CaseTrajectory {
    /// Times (s).
    pub t: Vec<f64>,
    /// The base `[x_F, y_F, th0]` (m, m, rad).
    pub base: Vec<[f64; 3]>,
    /// The state, costate and control (`x = [q_a; qd_a]`).
    pub samples: Samples,
    /// `U-(x)` and `U+(x)` per joint (N m).
    pub lower: Vec<Vec<f64>>,
    /// See `lower`.
    pub upper: Vec<Vec<f64>>,
    /// The end effector (m).
    pub end_effector: Vec<[f64; 2]>,
    /// The joints and the tip in the plane (m; n + 1 points), for snapshots of the arm.
    pub joints: Vec<Vec<[f64; 2]>>,
    /// Per link, the deflection of largest magnitude along it, signed (m, length n).
    pub deflection: Vec<Vec<f64>>,
}

/// One case of [`ArmTask::solve`].
#[derive(Clone, Debug)]
pub struct CaseReport {
    /// The figures.
    pub figures: CaseFigures,
    /// The independent checks (None when the case did not converge).
    pub check: Option<OcpCheck>,
    /// The continuation path taken.
    pub path: Vec<WeightStep>,
    /// The sampled trajectory.
    pub trajectory: CaseTrajectory,
    /// The solver's solution.
    pub solution: OcpSolution,
}

/// Wall-clock times of [`ArmTask::solve_timed`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StudyTiming {
    /// The sweep: every collocation solve of every case (ms).
    pub sweep_ms: f64,
    /// Sampling and checking the cases (ms).
    pub check_ms: f64,
}

/// One probe of [`ArmTask::max_payload`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PayloadProbe {
    /// The payload tried (kg).
    pub mass: f64,
    /// Whether the task was solved with it (converged and checked).
    pub feasible: bool,
}

/// The largest payload of [`ArmTask::max_payload`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PayloadLimit {
    /// The joint-speed weight of the search.
    pub weight: f64,
    /// The largest payload found feasible (kg).
    pub max_payload: f64,
    /// The smallest payload found infeasible (kg), None when even the search's upper end was
    /// feasible.
    pub infeasible_from: Option<f64>,
    /// The joint (from 1) whose torque sits on its bound the longest at `max_payload`.
    pub limiting_joint: usize,
    /// The start and end (s) of that joint's longest run on a bound.
    pub limiting_interval: [f64; 2],
    /// Fraction of the time each joint's torque sits on a bound at `max_payload`.
    pub time_at_bound: Vec<f64>,
    /// The probes in order.
    pub probes: Vec<PayloadProbe>,
}

/// Settings of [`ArmTask::max_payload`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PayloadSearch {
    /// The joint-speed weight `w` of the task searched.
    pub weight: f64,
    /// Upper end of the search (kg), above the task's payload.
    pub upper: f64,
    /// Width of the final bracket (kg), > 0.
    pub tolerance: f64,
}

fn model_error(e: ModelError) -> OcpError {
    OcpError::BadInput(e.to_string())
}

impl ArmTask {
    /// The optimal control problem of joint-speed weight `w`.
    pub fn problem(&self, w: f64) -> OptimalControlProblem<MobileArm> {
        let na = self.system.arm.n_arm();
        let n = self.system.arm.n_links();
        let mut state_weight = vec![0.0; 2 * na];
        for j in 0..n {
            state_weight[j] = self.joint_angle_weight;
            state_weight[na + j] = w;
        }
        OptimalControlProblem {
            system: self.system.clone(),
            cost: QuadraticCost::diagonal(&state_weight, &self.control_weight),
            bounds: self.bounds.clone(),
            boundary: self.boundary.clone(),
            t_final: self.t_final,
            saturation: Saturation::Exact,
        }
    }

    /// Checks the task: every weight, the problem of the first weight.
    pub fn validate(&self) -> Result<()> {
        for (k, &w) in self.joint_speed_weights.iter().enumerate() {
            if !(w.is_finite() && w >= 0.0) {
                return Err(OcpError::BadInput(format!(
                    "joint speed weight [{k}] = {w}: must be >= 0"
                )));
            }
        }
        if !(self.joint_angle_weight.is_finite() && self.joint_angle_weight >= 0.0) {
            return Err(OcpError::BadInput(format!(
                "joint angle weight {}: must be >= 0",
                self.joint_angle_weight
            )));
        }
        let w = self.joint_speed_weights.first().copied().unwrap_or(0.0);
        self.problem(w).validate()
    }

    /// Solves every case of the sweep from the default guess with the continuation, checks
    /// each converged case, and calls `progress(k, weight)` as case `k` is done.
    pub fn solve(&self, progress: &mut dyn FnMut(usize, f64)) -> Result<Vec<CaseReport>> {
        Ok(self.solve_timed(progress)?.0)
    }

    /// [`ArmTask::solve`] with the wall-clock time of the sweep and of the checks.
    pub fn solve_timed(
        &self,
        progress: &mut dyn FnMut(usize, f64),
    ) -> Result<(Vec<CaseReport>, StudyTiming)> {
        self.validate()?;
        let started = std::time::Instant::now();
        let first = self.joint_speed_weights.first().copied().unwrap_or(0.0);
        let na = self.system.arm.n_arm();
        let flexible = self.system.arm.n_modes() > 0;
        let mut run = |mesh: &[f64], guess: &[f64]| {
            sweep_with_progress(
                |w| self.problem(w),
                &self.joint_speed_weights,
                mesh,
                guess,
                &self.continuation,
                &mut |k, c: &SweepCase| progress(k, c.weight),
            )
        };
        let cases = if flexible && self.rigid_start == RigidStart::Always {
            let (mesh, guess) = self.start_from_rigid(first)?;
            run(&mesh, &guess)?
        } else {
            let (mesh, guess) = quintic_guess(&self.problem(first), na, self.guess_nodes);
            let cases = run(&mesh, &guess)?;
            let first_failed = cases.first().is_some_and(|c| !c.converged);
            if flexible && first_failed && self.rigid_start == RigidStart::Fallback {
                let (mesh, guess) = self.start_from_rigid(first)?;
                run(&mesh, &guess)?
            } else {
                cases
            }
        };
        let sweep_ms = started.elapsed().as_secs_f64() * 1e3;
        let started = std::time::Instant::now();
        let reports = cases
            .into_iter()
            .map(|c| self.report(c))
            .collect::<Result<Vec<_>>>()?;
        let timing = StudyTiming {
            sweep_ms,
            check_ms: started.elapsed().as_secs_f64() * 1e3,
        };
        Ok((reports, timing))
    }

    fn report(&self, case: SweepCase) -> Result<CaseReport> {
        let problem = self.problem(case.weight);
        let s = &case.solution;
        let trajectory = self.trajectory(&problem, s)?;
        let check = if case.converged {
            let control = |t: f64| s.control_at(&problem, t).unwrap_or_default();
            Some(check_answer(
                &problem,
                &trajectory.samples,
                &control,
                s.cost,
                self.check_tolerance,
                &self.check,
            )?)
        } else {
            None
        };
        let figures = self.figures(&case, &trajectory);
        Ok(CaseReport {
            figures,
            check,
            path: case.path,
            trajectory,
            solution: case.solution,
        })
    }

    fn trajectory(
        &self,
        problem: &OptimalControlProblem<MobileArm>,
        s: &OcpSolution,
    ) -> Result<CaseTrajectory> {
        let arm = &self.system.arm;
        let (na, n) = (arm.n_arm(), arm.n_links());
        let samples = s.samples(problem, self.samples)?;
        let mut ws = problem.workspace();
        let mut out = CaseTrajectory::default();
        for (k, &t) in samples.t.iter().enumerate() {
            let x = &samples.x[k];
            let c = problem.control(t, x, &samples.lambda[k], &mut ws)?;
            let (q, _) = self
                .system
                .full_state(t, &x[..na], &x[na..])
                .map_err(model_error)?;
            out.base.push([q[0], q[1], q[2]]);
            let joints = arm.joint_positions(&q).map_err(model_error)?;
            out.end_effector.push(joints[n]);
            out.joints.push(joints);
            let mut deflection = Vec::with_capacity(n);
            for i in 1..=n {
                let length = arm.spec().links[i - 1].length;
                let mut worst: f64 = 0.0;
                for p in 0..=20 {
                    let w = arm
                        .deflection(&x[..na], i, length * p as f64 / 20.0)
                        .map_err(model_error)?;
                    if w.abs() > worst.abs() {
                        worst = w;
                    }
                }
                deflection.push(worst);
            }
            out.deflection.push(deflection);
            out.lower.push(c.lower);
            out.upper.push(c.upper);
        }
        out.t.clone_from(&samples.t);
        out.samples = samples;
        Ok(out)
    }

    fn figures(&self, case: &SweepCase, tr: &CaseTrajectory) -> CaseFigures {
        let arm = &self.system.arm;
        let (na, n) = (arm.n_arm(), arm.n_links());
        let s = &case.solution;
        let speeds = tr
            .samples
            .x
            .iter()
            .flat_map(|x| x[na..na + n].iter().copied());
        let (joint_speed_min, joint_speed_max) = speeds
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        let count = tr.t.len().max(1) as f64;
        let control_abs_max = (0..n)
            .map(|i| tr.samples.u.iter().map(|u| u[i].abs()).fold(0.0, f64::max))
            .collect();
        let time_at_bound = (0..n)
            .map(|i| (0..tr.t.len()).filter(|&k| on_bound(tr, k, i)).count() as f64 / count)
            .collect();
        let deflection_abs_max = (0..n)
            .map(|i| tr.deflection.iter().map(|d| d[i].abs()).fold(0.0, f64::max))
            .collect();
        let base_heading_end = tr.base.last().map_or(f64::NAN, |b| b[2]);
        let reason = if case.converged {
            String::new()
        } else {
            let tried: Vec<String> = case.path.iter().map(|p| format!("{}", p.weight)).collect();
            format!(
                "{} after the weights {} (each from smooth to exact saturation); try more \
                 nodes (solver.max_nodes), a denser guess (solver.guess_nodes), or weights \
                 closer together",
                describe(&s.bvp.status),
                tried.join(", ")
            )
        };
        CaseFigures {
            weight: case.weight,
            status: if case.converged {
                "converged".into()
            } else {
                "not_converged".into()
            },
            reason,
            cost: s.cost,
            joint_speed_min,
            joint_speed_max,
            control_abs_max,
            time_at_bound,
            deflection_abs_max,
            base_heading_end,
            solver: SolverFigures {
                nodes: s.bvp.x.len(),
                iterations: case
                    .path
                    .iter()
                    .flat_map(|p| &p.saturation)
                    .map(|c| c.iterations)
                    .sum(),
                max_residual: s.bvp.rms_residuals.iter().copied().fold(0.0, f64::max),
            },
        }
    }

    /// The same task with every link rigid.
    fn rigid(&self) -> Result<ArmTask> {
        let mut spec = self.system.arm.spec().clone();
        for link in &mut spec.links {
            link.flex = None;
        }
        let arm = spec.build().map_err(model_error)?;
        let na = arm.n_arm();
        let mut task = self.clone();
        let keep = |side: &[super::EndCondition]| {
            let n = self.system.arm.n_links();
            let na_old = self.system.arm.n_arm();
            let mut out = vec![super::EndCondition::Fixed(0.0); 2 * na];
            out[..n].copy_from_slice(&side[..n]);
            out[na..na + n].copy_from_slice(&side[na_old..na_old + n]);
            out
        };
        task.boundary = Boundary {
            start: keep(&self.boundary.start),
            end: keep(&self.boundary.end),
        };
        let index: Vec<usize> = (0..arm.n_links()).map(|j| na + j).collect();
        task.bounds = self.bounds_on(&index, 2 * na);
        task.system = MobileArm::new(arm, self.system.base.clone());
        Ok(task)
    }

    /// The control bounds with their speed slopes moved to the state columns `speed_index`
    /// (per joint) of a state of length `nx`: each control keeps its slope on its own joint's
    /// speed (a motor line), and drops any other (the rigid arm has no modal states; its
    /// answer is only a starting guess for the flexible one).
    fn bounds_on(&self, speed_index: &[usize], nx: usize) -> ControlBounds {
        let na = self.system.arm.n_arm();
        let mut b = self.bounds.clone();
        let mut slope = nalgebra::DMatrix::zeros(b.lower.len(), nx);
        for (i, &k) in speed_index.iter().enumerate() {
            slope[(i, k)] = self.bounds.slope[(i, na + i)];
        }
        b.slope = slope;
        b
    }

    /// The continuation from rigid to flexible: the rigid arm's answer at weight `w` (from the
    /// default guess), lifted to this arm with zero modes, modal rates and modal costates (the
    /// limit of infinite stiffness). Returns the mesh and `y` to start this arm's sweep from.
    /// (Steps through stiffer links first, tried with `E I` times 100 and 10, reached the same
    /// answer but refined the mesh to ten times the nodes for the faster modes, and kept
    /// them.)
    fn start_from_rigid(&self, w: f64) -> Result<(Vec<f64>, Vec<f64>)> {
        let rigid = self.rigid()?;
        let n = self.system.arm.n_links();
        let (mesh, guess) = quintic_guess(&rigid.problem(w), n, self.guess_nodes);
        let cases = super::sweep::sweep(
            |w| rigid.problem(w),
            &[w],
            &mesh,
            &guess,
            &self.continuation,
        )?;
        let solved = cases.into_iter().next().filter(|c| c.converged).ok_or_else(|| {
            OcpError::BadInput(format!(
                "the continuation from rigid to flexible: the rigid arm does not converge at w = {w}"
            ))
        })?;
        let na = self.system.arm.n_arm();
        let (mesh, mut y) = (solved.solution.bvp.x.clone(), Vec::new());
        for node in solved.solution.bvp.y.chunks(4 * n) {
            let mut lifted = vec![0.0; 4 * na];
            for j in 0..n {
                lifted[j] = node[j];
                lifted[na + j] = node[n + j];
                lifted[2 * na + j] = node[2 * n + j];
                lifted[3 * na + j] = node[3 * n + j];
            }
            y.extend(lifted);
        }
        Ok((mesh, y))
    }

    /// The same task with the payload's mass replaced (kg).
    pub fn with_payload(&self, mass: f64) -> Result<ArmTask> {
        let spec = self.system.arm.spec().clone();
        let inertia = spec.payload.inertia;
        let arm = spec
            .with_payload(mass, inertia)
            .build()
            .map_err(model_error)?;
        let mut task = self.clone();
        task.system = MobileArm::new(arm, self.system.base.clone());
        Ok(task)
    }

    /// The largest payload (kg) with which the task is solved at `search.weight` (the TPBVP
    /// converges and the answer passes the checks), by bisection between the task's payload
    /// and `search.upper`, each probe warm-started from the solution at the largest payload
    /// found feasible so far. A probe may refine its mesh to 4 times the nodes of that
    /// solution (at least 200, at most the continuation's limit): one that needs more is
    /// counted infeasible, which keeps an infeasible probe from refining up to the node limit
    /// (the answer is then a lower bound on the largest payload). Errors: the task itself is
    /// not solved at its own payload, or bad search settings.
    pub fn max_payload(&self, search: &PayloadSearch) -> Result<PayloadLimit> {
        let start = self.system.arm.spec().payload.mass;
        if !(search.tolerance.is_finite() && search.tolerance > 0.0) {
            return Err(OcpError::BadInput(format!(
                "payload search tolerance {} kg: must be positive",
                search.tolerance
            )));
        }
        if !(search.upper.is_finite() && search.upper > start) {
            return Err(OcpError::BadInput(format!(
                "payload search upper end {} kg: must be above the task's payload {start} kg",
                search.upper
            )));
        }
        let mut settings = self.continuation.clone();
        settings.max_inserted_weights = 0;
        let mut base = self.clone();
        base.joint_speed_weights = vec![search.weight];
        let first = base.solve(&mut |_, _| {})?.remove(0);
        if !solved(&first) {
            return Err(OcpError::BadInput(format!(
                "the task is not solved at its own payload {start} kg and weight {}: {}",
                search.weight, first.figures.reason
            )));
        }
        let mut best = (start, first);
        let mut probes = vec![PayloadProbe {
            mass: start,
            feasible: true,
        }];
        let (mut lo, mut hi) = (start, search.upper);
        let mut infeasible_from = None;
        let mut mass = hi;
        loop {
            let task = base.with_payload(mass)?;
            let warm = &best.1.solution.bvp;
            // An infeasible probe refines its mesh towards the node limit before it gives up;
            // one that needs far more nodes than the nearest feasible answer is taken as
            // infeasible sooner.
            settings.bvp.max_nodes = self
                .continuation
                .bvp
                .max_nodes
                .min((PROBE_NODE_FACTOR * warm.x.len()).max(PROBE_MIN_NODES));
            let cases = super::sweep::sweep(
                |w| task.problem(w),
                &[search.weight],
                &warm.x,
                &warm.y,
                &settings,
            )?;
            let report =
                task.report(cases.into_iter().next().ok_or_else(|| {
                    OcpError::BadInput("the payload search solved no case".into())
                })?)?;
            let feasible = solved(&report);
            probes.push(PayloadProbe { mass, feasible });
            if feasible {
                lo = mass;
                best = (mass, report);
            } else {
                hi = mass;
                infeasible_from = Some(mass);
            }
            if infeasible_from.is_none() || hi - lo <= search.tolerance {
                break;
            }
            mass = 0.5 * (lo + hi);
        }
        let (max_payload, report) = best;
        let time_at_bound = report.figures.time_at_bound.clone();
        let limiting = (0..time_at_bound.len())
            .max_by(|&a, &b| time_at_bound[a].total_cmp(&time_at_bound[b]))
            .unwrap_or(0);
        Ok(PayloadLimit {
            weight: search.weight,
            max_payload,
            infeasible_from,
            limiting_joint: limiting + 1,
            limiting_interval: longest_run(&report.trajectory, limiting),
            time_at_bound,
            probes,
        })
    }
}

/// A payload probe may use this many times the nodes of the nearest feasible answer ...
const PROBE_NODE_FACTOR: usize = 4;
/// ... and at least this many.
const PROBE_MIN_NODES: usize = 200;

fn solved(r: &CaseReport) -> bool {
    r.figures.status == "converged" && r.check.as_ref().is_some_and(|c| c.ok)
}

/// A solver outcome in words.
fn describe(status: &BvpStatus) -> String {
    match status {
        BvpStatus::Converged => "converged".into(),
        BvpStatus::NotConverged {
            max_residual,
            max_bc_residual,
        } => format!(
            "Newton's method stalled (largest residual {max_residual:.2e}, boundary residual \
             {max_bc_residual:.2e})"
        ),
        BvpStatus::SingularJacobian => "the collocation Jacobian became singular".into(),
        BvpStatus::NodeLimit {
            nodes,
            max_residual,
        } => format!(
            "the mesh would need more than the node limit ({nodes} nodes solved, largest \
             residual {max_residual:.2e})"
        ),
    }
}

/// Whether control `i` sits on a bound at sample `k` (within 1e-9 of the box's width).
fn on_bound(tr: &CaseTrajectory, k: usize, i: usize) -> bool {
    let (lo, hi, u) = (tr.lower[k][i], tr.upper[k][i], tr.samples.u[k][i]);
    let slack = 1e-9 * (hi - lo).abs().max(1.0);
    u <= lo + slack || u >= hi - slack
}

/// The start and end (s) of control `i`'s longest run of samples on a bound.
fn longest_run(tr: &CaseTrajectory, i: usize) -> [f64; 2] {
    let (mut best, mut from) = ([0.0, 0.0], None::<usize>);
    let mut best_len = 0;
    for k in 0..=tr.t.len() {
        let on = k < tr.t.len() && on_bound(tr, k, i);
        match (on, from) {
            (true, None) => from = Some(k),
            (false, Some(a)) => {
                if k - a > best_len {
                    best_len = k - a;
                    best = [tr.t[a], tr.t[k - 1]];
                }
                from = None;
            }
            _ => {}
        }
    }
    best
}
