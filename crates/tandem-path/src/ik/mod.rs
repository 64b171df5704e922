//! Inverse kinematics: lifting Cartesian and pose paths to joint paths.
//!
//! An [`IkSolver`] answers, at one path parameter `s`, "which `q` puts the tool on the target"
//! (near a given configuration) and "what are `q'`, `q''` there" (from the Jacobian relations
//! `J q' = x'`, `J q'' = x'' - J' q'`). [`lift`] follows the path with it by continuation and
//! returns a [`LiftedPath`], a [`Path`] that can be evaluated at any `s`; [`lift_on_grid`]
//! solves exactly on a planner's grid. See the crate docs for the accuracy each gives.

mod closed;
mod numeric;
mod planar;
mod ypp;

pub use numeric::{
    IkTask, NumericIk, NumericIkOptions, NumericIkWorkspace, frame_jacobian_derivative,
};
pub use planar::{Planar3R, Planar3RIk};
pub use ypp::{YawPitchPitch, YppIk};

use crate::Real;
use crate::error::{PathError, Result, check_finite, check_length};
use crate::path::{Path, PathSamples};
use crate::piecewise::PiecewisePolynomial;

/// Which way an analytic arm's elbow bends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Elbow {
    /// The elbow joint angle is positive (planar 3R: `q2 > 0`; yaw-pitch-pitch: `q3 > 0`,
    /// elbow down).
    Positive,
    /// The elbow joint angle is negative (planar 3R: `q2 < 0`; yaw-pitch-pitch: `q3 < 0`,
    /// elbow up).
    Negative,
}

/// One point of inverse kinematics along a path, as an [`IkSolver`] sees it.
///
/// Every method takes the solver's workspace (buffers, a model's `Data`) so that one solver can
/// serve several threads, each with its own workspace. `left` selects the limit from the left
/// of the task path's derivatives at its breakpoints.
pub trait IkSolver: Send + Sync {
    /// Workspace buffers (e.g. `tandem_model::Data`); one per thread.
    type Workspace;

    /// Number of joints.
    fn dof(&self) -> usize;

    /// Fresh workspace.
    fn workspace(&self) -> Self::Workspace;

    /// Breakpoints of the task path (where `x'` or `x''` jumps), increasing, in (0, 1).
    fn breakpoints(&self) -> Vec<Real>;

    /// Whether the continuation should predict the next configuration by integrating `q'`
    /// (numerical solvers, whose Newton iteration needs a close guess). Analytic solvers
    /// return `false`: they solve in closed form on a fixed branch.
    fn predicts(&self) -> bool;

    /// Joint positions `q` (length dof) reaching the target at `s`, near `near` (length dof):
    /// Newton's method from `near`, or the closed-form branch with every angle the
    /// `2 pi`-equivalent nearest to `near`.
    fn solve(&self, ws: &mut Self::Workspace, s: Real, near: &[Real], q: &mut [Real])
    -> Result<()>;

    /// `q'` (length dof) at a solved `q`, from `J q' = x'` (minimum-norm for redundant arms).
    /// Returns the smallest singular value of the task Jacobian.
    fn velocity(
        &self,
        ws: &mut Self::Workspace,
        s: Real,
        left: bool,
        q: &[Real],
        dq: &mut [Real],
    ) -> Result<Real>;

    /// `q'` and `q''` (length dof each) at a solved `q`; returns the smallest singular value of
    /// the task Jacobian.
    fn rates(
        &self,
        ws: &mut Self::Workspace,
        s: Real,
        left: bool,
        q: &[Real],
        dq: &mut [Real],
        ddq: &mut [Real],
    ) -> Result<Real>;

    /// Task-space error of `q` at `s`: the larger of the position error (m) and the orientation
    /// error (rad) where the task has one.
    fn residual(&self, ws: &mut Self::Workspace, s: Real, q: &[Real]) -> Result<Real>;

    /// Checks joint position limits at `s` (default: none).
    fn check_limits(&self, _s: Real, _q: &[Real]) -> Result<()> {
        Ok(())
    }
}

/// Knots (targets of the continuation) closer than this in s are merged.
pub const MIN_KNOT_SPACING: Real = 1e-12;

/// Settings of [`lift`]. Tolerances are named here with their defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct LiftOptions {
    /// Uniform knots on [0, 1] the lifting always visits (>= 2). Default 201.
    pub samples: usize,
    /// Further parameters the lifted path must have as knots, e.g. a planner's grid: at a knot
    /// the lifted path is exact (Newton-converged `q`, Jacobian `q'`, `q''`). Default none.
    pub extra_knots: Vec<Real>,
    /// Largest task-space error (m or rad) allowed for the interpolant at the middle of each
    /// segment between knots; larger errors subdivide the segment. Default 1e-10.
    pub interpolation_tolerance: Real,
    /// Largest change of any joint (rad or m) between consecutive knots. Default 0.05.
    pub max_joint_step: Real,
    /// Largest Newton correction (rad or m) allowed from the predicted configuration; larger
    /// ones mean a jump to another branch and shorten the step. Default 1e-3.
    pub max_correction: Real,
    /// Smallest step in s before the lifting gives up (this is also how precisely the first
    /// failing s is located). Default 1e-9.
    pub min_step: Real,
    /// Smallest singular value of the task Jacobian accepted. Default 1e-6.
    pub singular_tolerance: Real,
    /// Upper bound on the number of knots (protects against endless refinement). Default 1e6.
    pub max_knots: usize,
}

impl Default for LiftOptions {
    fn default() -> Self {
        Self {
            samples: 201,
            extra_knots: Vec::new(),
            interpolation_tolerance: 1e-10,
            max_joint_step: 0.05,
            max_correction: 1e-3,
            min_step: 1e-9,
            singular_tolerance: 1e-6,
            max_knots: 1_000_000,
        }
    }
}

/// What the lifting measured.
#[derive(Clone, Debug, PartialEq)]
pub struct LiftReport {
    /// Number of knots of the lifted path.
    pub knots: usize,
    /// Largest task-space error at the knots (m or rad).
    pub max_knot_residual: Real,
    /// Largest task-space error of the interpolant at the segment midpoints (m or rad), where
    /// the quintic Hermite interpolation error peaks.
    pub max_midpoint_residual: Real,
    /// Smallest singular value of the task Jacobian over the knots, and where.
    pub min_sigma: Real,
    /// Parameter of `min_sigma`.
    pub min_sigma_s: Real,
    /// Largest joint change between consecutive knots (rad or m).
    pub max_knot_step: Real,
}

/// A joint path obtained by inverse kinematics: exact at its knots (`q` Newton-converged or
/// closed-form, `q'` and `q''` from the Jacobian relations), quintic Hermite interpolation of
/// `(q, q', q'')` in between, so that `q`, `q'`, `q''` are continuous between breakpoints and
/// `q'`, `q''` are the derivatives of the `q` returned.
#[derive(Clone, Debug, PartialEq)]
pub struct LiftedPath {
    pp: PiecewisePolynomial,
    knots: Vec<Real>,
    breakpoints: Vec<Real>,
    report: LiftReport,
}

impl LiftedPath {
    /// The knots (increasing, first 0, last 1).
    pub fn knots(&self) -> &[Real] {
        &self.knots
    }

    /// What the lifting measured.
    pub fn report(&self) -> &LiftReport {
        &self.report
    }

    /// The quintic piecewise polynomial.
    pub fn polynomial(&self) -> &PiecewisePolynomial {
        &self.pp
    }
}

impl Path for LiftedPath {
    fn dof(&self) -> usize {
        self.pp.dof()
    }
    fn domain(&self) -> (Real, Real) {
        self.pp.domain()
    }
    fn eval(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.pp.eval(s, q, dq, ddq)
    }
    fn eval_left(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.pp.eval_left(s, q, dq, ddq)
    }
    fn breakpoints(&self) -> Vec<Real> {
        self.breakpoints.clone()
    }
    fn eval_grid(&self, grid: &[Real], out: &mut PathSamples) {
        self.pp.eval_grid(grid, out)
    }
}

/// Quintic Hermite coefficients (scipy order, highest power first) on `[0, h]` for one joint.
fn quintic(h: Real, p0: Real, v0: Real, a0: Real, p1: Real, v1: Real, a1: Real) -> [Real; 6] {
    let d = p1 - p0 - v0 * h - 0.5 * a0 * h * h;
    let dv = v1 - v0 - a0 * h;
    let da = a1 - a0;
    let h2 = h * h;
    let h3 = h2 * h;
    [
        (6.0 * d - 3.0 * dv * h + 0.5 * da * h2) / (h3 * h2),
        (-15.0 * d + 7.0 * dv * h - da * h2) / (h3 * h),
        (10.0 * d - 4.0 * dv * h + 0.5 * da * h2) / h3,
        0.5 * a0,
        v0,
        p0,
    ]
}

fn eval_quintic(c: &[Real; 6], t: Real) -> Real {
    c.iter().fold(0.0, |acc, &x| acc * t + x)
}

/// A knot of the lifting.
#[derive(Clone, Debug)]
struct Knot {
    s: Real,
    q: Vec<Real>,
    dq_right: Vec<Real>,
    ddq_right: Vec<Real>,
}

fn inf_dist(a: &[Real], b: &[Real]) -> Real {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, Real::max)
}

/// Lifts the solver's task path to a joint path, following it continuously from `start`
/// (length dof; for numerical solvers the configuration Newton starts from at s = 0, for
/// analytic ones the reference for the `2 pi` choice of each angle).
///
/// The continuation walks from s = 0 to 1 through the uniform samples, the extra knots and the
/// task's breakpoints. Each step predicts (RK4 on `q' = J^+ x'` for numerical solvers), corrects
/// (Newton), and is rejected and halved if Newton fails, if the correction exceeds
/// `max_correction` (a branch jump), if a joint moves more than `max_joint_step`, if the
/// Jacobian's smallest singular value is below `singular_tolerance`, or if the interpolant's
/// error at the segment midpoint exceeds `interpolation_tolerance`. Below `min_step` the
/// lifting stops with the error met at the first failing s (out of reach, singular, lost).
pub fn lift<S: IkSolver>(solver: &S, start: &[Real], options: &LiftOptions) -> Result<LiftedPath> {
    let n = solver.dof();
    validate_options(options)?;
    check_length("start", 0, n, start.len())?;
    check_finite("start", 0, start)?;
    for (i, &s) in options.extra_knots.iter().enumerate() {
        if !(0.0..=1.0).contains(&s) {
            return Err(PathError::BadParameter {
                what: "extra_knots",
                value: s,
                reason: format!("entry {i} must be in [0, 1]"),
            });
        }
    }
    let breakpoints: Vec<Real> = solver
        .breakpoints()
        .into_iter()
        .filter(|&b| b > 0.0 && b < 1.0)
        .collect();
    let mut targets = crate::uniform_knots(options.samples);
    targets.extend_from_slice(&options.extra_knots);
    targets.extend_from_slice(&breakpoints);
    targets.sort_by(|a, b| a.total_cmp(b));
    // Merge targets closer than MIN_KNOT_SPACING (keeping breakpoints and the ends).
    let mut merged: Vec<Real> = Vec::with_capacity(targets.len());
    for t in targets {
        match merged.last_mut() {
            Some(last) if t - *last < MIN_KNOT_SPACING => {
                if t == 1.0 || (breakpoints.contains(&t) && *last != 0.0) {
                    *last = t;
                }
            }
            _ => merged.push(t),
        }
    }
    let targets = merged;

    let mut ws = solver.workspace();
    let mut q0 = vec![0.0; n];
    solver.solve(&mut ws, 0.0, start, &mut q0)?;
    solver.check_limits(0.0, &q0)?;
    let (mut dq0, mut ddq0) = (vec![0.0; n], vec![0.0; n]);
    let sigma0 = solver.rates(&mut ws, 0.0, false, &q0, &mut dq0, &mut ddq0)?;
    if sigma0 < options.singular_tolerance {
        return Err(PathError::Singular {
            s: 0.0,
            sigma_min: sigma0,
            tolerance: options.singular_tolerance,
        });
    }
    let mut report = LiftReport {
        knots: 1,
        max_knot_residual: solver.residual(&mut ws, 0.0, &q0)?,
        max_midpoint_residual: 0.0,
        min_sigma: sigma0,
        min_sigma_s: 0.0,
        max_knot_step: 0.0,
    };
    let mut knots = vec![Knot {
        s: 0.0,
        q: q0,
        dq_right: dq0,
        ddq_right: ddq0,
    }];
    let mut coefs: Vec<[Real; 6]> = Vec::new(); // per segment, per joint
    let h0 = 1.0 / (options.samples - 1) as Real;
    let mut h_try = h0;
    // Scratch.
    let (mut guess, mut qn) = (vec![0.0; n], vec![0.0; n]);
    let (mut dql, mut ddql) = (vec![0.0; n], vec![0.0; n]);
    let (mut k2, mut k3, mut k4, mut tmp) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut seg = vec![[0.0; 6]; n];
    let mut qmid = vec![0.0; n];

    for &target in targets.iter().skip(1) {
        loop {
            let cur = knots.last().ok_or_else(|| PathError::LostPath {
                s: 0.0,
                reason: "no knot".into(),
            })?;
            let s0 = cur.s;
            if s0 >= target {
                break;
            }
            if knots.len() >= options.max_knots {
                return Err(PathError::LostPath {
                    s: s0,
                    reason: format!("more than max_knots = {} knots needed", options.max_knots),
                });
            }
            // Steps within 10 % of the rest of the way go all the way (no sliver segments).
            let rest = target - s0;
            let s1 = if h_try >= rest * (1.0 - 0.1) {
                target
            } else {
                s0 + h_try
            };
            let h = s1 - s0;
            let can_halve = h > options.min_step;
            // Attempt the step; Err(e) = reject (halve, or fail at the minimum step).
            let attempt: std::result::Result<(Real, Real), PathError> = (|| {
                if solver.predicts() {
                    // RK4 on q' = J^+ x'.
                    let k1 = &cur.dq_right;
                    for j in 0..n {
                        tmp[j] = cur.q[j] + 0.5 * h * k1[j];
                    }
                    solver.velocity(&mut ws, s0 + 0.5 * h, false, &tmp, &mut k2)?;
                    for j in 0..n {
                        tmp[j] = cur.q[j] + 0.5 * h * k2[j];
                    }
                    solver.velocity(&mut ws, s0 + 0.5 * h, false, &tmp, &mut k3)?;
                    for j in 0..n {
                        tmp[j] = cur.q[j] + h * k3[j];
                    }
                    solver.velocity(&mut ws, s1, true, &tmp, &mut k4)?;
                    for j in 0..n {
                        guess[j] = cur.q[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
                    }
                } else {
                    guess.copy_from_slice(&cur.q);
                }
                solver.solve(&mut ws, s1, &guess, &mut qn)?;
                if solver.predicts() {
                    let corr = inf_dist(&qn, &guess);
                    if corr > options.max_correction {
                        return Err(PathError::LostPath {
                            s: s1,
                            reason: format!(
                                "Newton moved {corr:.3e} from the prediction (> max_correction {:.1e}): a jump to another branch",
                                options.max_correction
                            ),
                        });
                    }
                }
                let step = inf_dist(&qn, &cur.q);
                if step > options.max_joint_step {
                    return Err(PathError::LostPath {
                        s: s1,
                        reason: format!(
                            "a joint moved {step:.3e} in a step of {h:.3e} in s (> max_joint_step {:.1e})",
                            options.max_joint_step
                        ),
                    });
                }
                let sigma = solver.rates(&mut ws, s1, true, &qn, &mut dql, &mut ddql)?;
                if sigma < options.singular_tolerance {
                    return Err(PathError::Singular {
                        s: s1,
                        sigma_min: sigma,
                        tolerance: options.singular_tolerance,
                    });
                }
                for j in 0..n {
                    seg[j] = quintic(
                        h,
                        cur.q[j],
                        cur.dq_right[j],
                        cur.ddq_right[j],
                        qn[j],
                        dql[j],
                        ddql[j],
                    );
                    qmid[j] = eval_quintic(&seg[j], 0.5 * h);
                }
                let mid = solver.residual(&mut ws, s0 + 0.5 * h, &qmid)?;
                if mid > options.interpolation_tolerance && can_halve {
                    return Err(PathError::LostPath {
                        s: s1,
                        reason: format!("interpolation error {mid:.3e} at the segment midpoint"),
                    });
                }
                Ok((sigma, mid))
            })();
            match attempt {
                Ok((sigma, mid)) => {
                    solver.check_limits(s1, &qn)?;
                    let is_break = breakpoints.contains(&s1) && s1 < 1.0;
                    let (dqr, ddqr) = if is_break {
                        let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
                        let sr = solver.rates(&mut ws, s1, false, &qn, &mut a, &mut b)?;
                        if sr < options.singular_tolerance {
                            return Err(PathError::Singular {
                                s: s1,
                                sigma_min: sr,
                                tolerance: options.singular_tolerance,
                            });
                        }
                        (a, b)
                    } else {
                        (dql.clone(), ddql.clone())
                    };
                    let res = solver.residual(&mut ws, s1, &qn)?;
                    report.max_knot_residual = report.max_knot_residual.max(res);
                    report.max_midpoint_residual = report.max_midpoint_residual.max(mid);
                    report.max_knot_step = report.max_knot_step.max(inf_dist(&qn, &cur.q));
                    if sigma < report.min_sigma {
                        report.min_sigma = sigma;
                        report.min_sigma_s = s1;
                    }
                    coefs.extend_from_slice(&seg);
                    knots.push(Knot {
                        s: s1,
                        q: qn.clone(),
                        dq_right: dqr,
                        ddq_right: ddqr,
                    });
                    h_try = (2.0 * h).min(h0);
                }
                Err(e) => {
                    if can_halve {
                        h_try = 0.5 * h;
                    } else {
                        return Err(e);
                    }
                }
            }
        }
    }
    report.knots = knots.len();
    let m = knots.len() - 1;
    let mut flat = vec![0.0; m * 6 * n];
    for i in 0..m {
        for j in 0..n {
            let c = &coefs[i * n + j];
            for k in 0..6 {
                flat[(i * 6 + k) * n + j] = c[k];
            }
        }
    }
    let svals: Vec<Real> = knots.iter().map(|k| k.s).collect();
    let pp = PiecewisePolynomial::from_raw(svals.clone(), 5, n, flat);
    Ok(LiftedPath {
        pp,
        knots: svals,
        breakpoints,
        report,
    })
}

fn validate_options(o: &LiftOptions) -> Result<()> {
    if o.samples < 2 {
        return Err(PathError::BadParameter {
            what: "samples",
            value: o.samples as Real,
            reason: "at least 2 uniform samples are needed".into(),
        });
    }
    for (what, v) in [
        ("interpolation_tolerance", o.interpolation_tolerance),
        ("max_joint_step", o.max_joint_step),
        ("max_correction", o.max_correction),
        ("min_step", o.min_step),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(PathError::BadParameter {
                what,
                value: v,
                reason: "must be positive and finite".into(),
            });
        }
    }
    if !(o.singular_tolerance.is_finite() && o.singular_tolerance >= 0.0) {
        return Err(PathError::BadParameter {
            what: "singular_tolerance",
            value: o.singular_tolerance,
            reason: "must be finite and >= 0".into(),
        });
    }
    Ok(())
}

/// Solves exactly on a planner's grid (increasing, in [0, 1]): at each `s`, Newton (or the closed
/// form) from the lifted path's interpolated `q`, then `q'`, `q''` from the Jacobian relations
/// (limits from the right at breakpoints, from the left at s = 1). `out` is resized to the grid.
/// Errors if a correction exceeds `max_correction` of `options` (the lifted path and the solver
/// disagree) or the Jacobian is singular.
pub fn lift_on_grid<S: IkSolver>(
    solver: &S,
    lifted: &LiftedPath,
    grid: &[Real],
    options: &LiftOptions,
    out: &mut PathSamples,
) -> Result<()> {
    let n = solver.dof();
    check_length("lifted path dof", 0, n, lifted.dof())?;
    crate::error::check_increasing("grid", grid)?;
    let mut ws = solver.workspace();
    out.resize(n, grid.len());
    out.s.copy_from_slice(grid);
    let (mut guess, mut d1, mut d2) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for (i, &s) in grid.iter().enumerate() {
        if !(0.0..=1.0).contains(&s) {
            return Err(PathError::BadParameter {
                what: "grid",
                value: s,
                reason: format!("entry {i} must be in [0, 1]"),
            });
        }
        lifted.eval(s, &mut guess, &mut d1, &mut d2);
        let (q, dq, ddq) = out.point_mut(i);
        solver.solve(&mut ws, s, &guess, q)?;
        let corr = inf_dist(q, &guess);
        if corr > options.max_correction {
            return Err(PathError::LostPath {
                s,
                reason: format!("the exact solution is {corr:.3e} from the lifted path"),
            });
        }
        let sigma = solver.rates(&mut ws, s, s >= 1.0, q, dq, ddq)?;
        if sigma < options.singular_tolerance {
            return Err(PathError::Singular {
                s,
                sigma_min: sigma,
                tolerance: options.singular_tolerance,
            });
        }
    }
    Ok(())
}

/// Chooses `x + 2 pi k` nearest to `reference`.
pub(crate) fn nearest_angle(x: Real, reference: Real) -> Real {
    let two_pi = 2.0 * std::f64::consts::PI;
    x + two_pi * ((reference - x) / two_pi).round()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quintic_hermite_matches_end_data() {
        let (h, p0, v0, a0, p1, v1, a1) = (0.3, 1.0, -2.0, 0.5, 0.2, 1.5, -3.0);
        let c = quintic(h, p0, v0, a0, p1, v1, a1);
        let d: Vec<Real> = (0..5).map(|k| c[k] * (5 - k) as Real).collect();
        let dd: Vec<Real> = (0..4).map(|k| d[k] * (4 - k) as Real).collect();
        let ev = |c: &[Real], t: Real| c.iter().fold(0.0, |a, &x| a * t + x);
        assert!((ev(&c, 0.0) - p0).abs() < 1e-14);
        assert!((ev(&d, 0.0) - v0).abs() < 1e-14);
        assert!((ev(&dd, 0.0) - a0).abs() < 1e-14);
        assert!((ev(&c, h) - p1).abs() < 1e-13);
        assert!((ev(&d, h) - v1).abs() < 1e-12);
        assert!((ev(&dd, h) - a1).abs() < 1e-11);
    }

    #[test]
    fn nearest_angle_picks_the_closest_representative() {
        let pi = std::f64::consts::PI;
        assert!((nearest_angle(-3.0, 3.2) - (-3.0 + 2.0 * pi)).abs() < 1e-15);
        assert_eq!(nearest_angle(0.5, 0.4), 0.5);
        assert!((nearest_angle(0.5, 13.0) - (0.5 + 4.0 * pi)).abs() < 1e-14);
    }
}
