//! Why a problem is infeasible, and what would make it feasible.
//!
//! A planner finds out that no profile exists where its pass gets stuck, which is often far
//! from the cause (RA's backward pass starts at the end of the path, DP's sweep at the start).
//! The diagnosis looks at the limits themselves, on the planner's grid:
//!
//! * **The ends.** A path that starts at `sdot = sd_start` must admit `x_0 = sd_start^2` at
//!   gridpoint 0 with some path acceleration `u`, and `u >= 0` when it starts at rest (the speed
//!   cannot become negative); the same at the end with `u <= 0`. [`check_ends`] tests this with
//!   exact arithmetic (tolerances relative to each row's own terms, no absolute floor), so a
//!   bound of `1e-300` that excludes zero is caught. Planners call it before planning.
//! * **Rest.** At rest (`x = 0`, `u = 0`) a row reads `lo <= c <= hi`: gravity (and Coulomb
//!   friction) must be within the torque limits, every acceleration interval must contain zero,
//!   and velocity-type limits must admit zero speed. [`rest_violations`] finds, per row, the
//!   contiguous gridpoint ranges where this fails, with the worst value and the bound needed. A
//!   rest-to-rest problem whose limits hold at rest at every gridpoint is feasible (standing
//!   still on every stage satisfies every row, and a slow enough motion approaches it), so when
//!   such a problem is infeasible these ranges are the cause; the converse does not hold (a
//!   robot may coast through a short stretch where its drives could not hold it still).
//! * **Otherwise** the planner's own finding (where its controllable set emptied and the row
//!   binding there) is the cause.
//!
//! [`explain`] turns a planner's [`Infeasibility`] into one that names the cause ([`Cause`]):
//! the same problem gets the same cause from RA, NI and DP. For a limit that can be scaled
//! (torque limits `[-tau_max, tau_max]`) the remedy is the smallest factor on the limits at
//! which the robot can be held still at every gridpoint: `max_i max(c_i / hi_i, c_i / lo_i)`,
//! e.g. `max_s |g_j(q(s))| / effort_j` for gravity against symmetric effort limits.

use crate::Real;
use crate::constraints::JointTorque;
use crate::evaluator::GridRows;
use crate::problem::Problem;
use crate::profile::{Infeasibility, Method};
use crate::rows::{PointRows, ROW_TOLERANCE, Row, RowId};
use serde::Serialize;
use tandem_model::JointKind;

/// What makes a problem infeasible.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CauseKind {
    /// The start speed is not admissible at gridpoint 0 (at rest: no `u >= 0` satisfies the
    /// rows there).
    CannotStart,
    /// The end speed is not admissible at the last gridpoint (at rest: no `u <= 0`).
    CannotStop,
    /// Some limit does not hold at rest on part of the path ([`RestViolation`]).
    Rest,
    /// No simpler cause: the planner's controllable set emptied (where and which row, as the
    /// planner found it).
    Controllability,
}

/// Which bound of a row fails.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundSide {
    /// The lower bound.
    Lower,
    /// The upper bound.
    Upper,
}

/// A row that does not hold at rest on a contiguous range of gridpoints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RestViolation {
    /// The row.
    #[serde(skip)]
    pub row: RowId,
    /// The row's name, `"joint_torque[panda_joint2]"`.
    pub constraint: String,
    /// The limit kind, `"joint_torque"`.
    pub limit: String,
    /// What the row concerns (the joint's name).
    pub joint: String,
    /// Whether it is a velocity-type (first-order) limit that excludes zero path speed.
    pub first_order: bool,
    /// The bound that fails.
    pub side: BoundSide,
    /// First and last gridpoint of the range.
    pub gridpoints: [usize; 2],
    /// Path parameters of those gridpoints.
    pub s_range: [Real; 2],
    /// Gridpoint where the failure is worst.
    pub worst_gridpoint: usize,
    /// The row's value at rest there (its constant term `c`, e.g. the gravity torque in N m;
    /// for a first-order row, 0).
    pub value: Real,
    /// The bound it violates there (for a first-order row, the smallest admissible `sdot^2`).
    pub bound: Real,
    /// The bound that would admit rest on the whole range (lower: the smallest value, upper:
    /// the largest; for a first-order row, 0).
    pub needed: Real,
    /// The factor on the row's bounds that admits rest on the whole range (None when the bound
    /// has the wrong sign, e.g. an interval that excludes zero with a zero value).
    pub factor: Option<Real>,
    /// Whether the row's bounds are symmetric (`lo = -hi`) at the worst gridpoint.
    pub symmetric: bool,
}

/// What would make the problem feasible.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Remedy {
    /// The limit kind it concerns (`"joint_torque"`).
    pub limit: String,
    /// The row it concerns, when one bound must change (`"joint_acceleration[panda_joint2]"`).
    pub constraint: Option<String>,
    /// Multiply all bounds of the limit by this (>= 1) to admit rest at every gridpoint.
    pub factor: Option<Real>,
    /// The bound that must change, when no factor helps.
    pub side: Option<BoundSide>,
    /// The value that bound needs (at most for a lower bound, at least for an upper one).
    pub needed: Option<Real>,
}

/// The cause of an infeasible problem: kind, the row, where, and the remedy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cause {
    /// What kind of cause.
    pub kind: CauseKind,
    /// The row's name, `"joint_torque[panda_joint2]"`, when one is to blame.
    pub constraint: Option<String>,
    /// The limit kind, `"joint_torque"`.
    pub limit: Option<String>,
    /// The joint (the row's label).
    pub joint: Option<String>,
    /// Path parameters where it fails (first and last): for a failed start or stop whose row
    /// fails at rest, that row's range.
    pub s_range: [Real; 2],
    /// Where a start or stop fails: path parameter and gridpoint.
    pub at: Option<(Real, Option<usize>)>,
    /// The first gridpoints (first and last, contiguous) where no path speed at all is
    /// admissible, among those where the limits fail at rest, with their path parameters.
    pub no_speed: Option<([usize; 2], [Real; 2])>,
    /// The boundary speed of a failed start or stop (`sd_start` or `sd_end`).
    pub boundary_speed: Option<Real>,
    /// For a failed start or stop at a velocity-type limit: the path speeds it admits there,
    /// `[min, max]`.
    pub speed_interval: Option<[Real; 2]>,
    /// Gridpoints where it fails (first and last), when on a grid.
    pub gridpoints: Option<[usize; 2]>,
    /// The row that conflicts with [`Cause::constraint`] at a failed start or stop.
    pub other: Option<String>,
    /// Whether the row alone admits the end, but only with a path acceleration of the wrong
    /// sign (negative at the start, positive at the stop).
    pub wrong_sign: bool,
    /// The row's id.
    #[serde(skip)]
    pub row: Option<RowId>,
    /// The conflicting row's id.
    #[serde(skip)]
    pub other_row: Option<RowId>,
    /// Every rest violation found (the main one first).
    pub rest: Vec<RestViolation>,
    /// What would make it feasible.
    pub remedy: Option<Remedy>,
    /// The planner's own finding: the planner, and its message.
    pub detected: Option<(Method, String)>,
    /// Units of the row's values (`"N m"`, `"rad/s^2"`, or empty).
    pub unit: String,
    /// Describes torque rows at rest: `"gravity"`, or `"gravity and friction"` when drive
    /// friction is included.
    pub rest_load: String,
}

/// Why an end of the path is not admissible.
#[derive(Clone, Copy, Debug, PartialEq)]
struct EndFailure {
    /// The row that fails (for a sign failure: the row that demands the wrong sign of `u`).
    row: Option<RowId>,
    /// The row it conflicts with.
    other: Option<RowId>,
    /// The row demands a path acceleration of the wrong sign.
    wrong_sign: bool,
}

/// Whether `v` violates `[lo, hi]` beyond a tolerance relative to the violated bound and the
/// terms of the row (no absolute floor: a bound of `1e-300` above a value of 0 is violated).
fn outside(v: Real, terms: Real, lo: Real, hi: Real) -> Option<BoundSide> {
    if v < lo && lo - v > ROW_TOLERANCE * terms.max(lo.abs()).max(v.abs()) {
        Some(BoundSide::Lower)
    } else if v > hi && v - hi > ROW_TOLERANCE * terms.max(hi.abs()).max(v.abs()) {
        Some(BoundSide::Upper)
    } else {
        None
    }
}

/// Whether `(u, x)` is admissible at point `p`: each second-order row within tolerance.
fn admits(p: &PointRows, x: Real, u: Real) -> bool {
    let sdot = x.max(0.0).sqrt();
    p.rows.iter().enumerate().all(|(k, r)| {
        let (extra, lo, hi) = match &p.speed[k] {
            Some(sp) => sp.at(sdot, r.lo, r.hi),
            None => (0.0, r.lo, r.hi),
        };
        let (au, bx) = (r.a * u, r.b * x);
        let terms = au.abs().max(bx.abs()).max(r.c.abs()).max(extra.abs());
        outside(au + bx + r.c + extra, terms, lo, hi).is_none()
    })
}

/// Whether the path speed `x` is admissible at `p` with some `u` of the given sign (`+1`:
/// `u >= 0`, `-1`: `u <= 0`, `0`: any).
fn end_admissible(p: &PointRows, x: Real, sign: i8) -> Option<EndFailure> {
    if outside(x, 0.0, p.x_lo, p.x_hi).is_some() {
        let row = if x > p.x_hi { p.x_hi_row } else { p.x_lo_row };
        return Some(EndFailure {
            row,
            other: None,
            wrong_sign: false,
        });
    }
    let sdot = x.max(0.0).sqrt();
    let (mut lo, mut hi) = (Real::NEG_INFINITY, Real::INFINITY);
    let (mut lo_row, mut hi_row) = (None, None);
    for (k, r) in p.rows.iter().enumerate() {
        let (extra, blo, bhi) = match &p.speed[k] {
            Some(sp) => sp.at(sdot, r.lo, r.hi),
            None => (0.0, r.lo, r.hi),
        };
        let rest = r.b * x + r.c + extra;
        if r.a == 0.0 {
            let terms = (r.b * x).abs().max(r.c.abs()).max(extra.abs());
            if outside(rest, terms, blo, bhi).is_some() {
                return Some(EndFailure {
                    row: Some(p.ids[k]),
                    other: None,
                    wrong_sign: false,
                });
            }
            continue;
        }
        let (l, h) = if r.a > 0.0 {
            ((blo - rest) / r.a, (bhi - rest) / r.a)
        } else {
            ((bhi - rest) / r.a, (blo - rest) / r.a)
        };
        if l > lo {
            (lo, lo_row) = (l, Some(p.ids[k]));
        }
        if h < hi {
            (hi, hi_row) = (h, Some(p.ids[k]));
        }
    }
    let (mut slo, mut shi) = (lo, hi);
    if sign > 0 {
        slo = slo.max(0.0);
    } else if sign < 0 {
        shi = shi.min(0.0);
    }
    if slo <= shi {
        return None;
    }
    // Empty by exact arithmetic: accept it when an end of the interval satisfies every row
    // within the rows' tolerance (rounding in the limits' own terms).
    let candidates = [slo, shi, 0.5 * (slo + shi)];
    let sign_ok = |u: Real| (sign <= 0 || u >= 0.0) && (sign >= 0 || u <= 0.0);
    if candidates
        .iter()
        .filter(|u| u.is_finite() && sign_ok(**u))
        .any(|&u| admits(p, x, u))
    {
        return None;
    }
    if lo <= hi {
        // The rows alone admit some u, but of the wrong sign: the row that demands it.
        let row = if sign > 0 { hi_row } else { lo_row };
        return Some(EndFailure {
            row,
            other: None,
            wrong_sign: true,
        });
    }
    Some(EndFailure {
        row: lo_row.or(hi_row),
        other: hi_row.filter(|h| Some(*h) != lo_row),
        wrong_sign: false,
    })
}

/// Tests the ends of the path before planning: the start speed at gridpoint 0 (with
/// `u >= 0` when it is zero) and the end speed at the last gridpoint (with `u <= 0`), exactly.
/// Returns the [`Cause`] when an end is not admissible.
pub fn check_ends(problem: &Problem, start: &PointRows, end: &PointRows) -> Option<Cause> {
    let x0 = problem.sd_start * problem.sd_start;
    let xn = problem.sd_end * problem.sd_end;
    let sign = |x: Real, s: i8| if x == 0.0 { s } else { 0 };
    let (kind, failure, p) = if let Some(f) = end_admissible(start, x0, sign(x0, 1)) {
        (CauseKind::CannotStart, f, start)
    } else if let Some(f) = end_admissible(end, xn, sign(xn, -1)) {
        (CauseKind::CannotStop, f, end)
    } else {
        return None;
    };
    let mut cause = Cause::new(problem, kind, failure.row, [p.s, p.s], None);
    cause.at = Some((p.s, None));
    cause.boundary_speed = Some(if kind == CauseKind::CannotStart {
        problem.sd_start
    } else {
        problem.sd_end
    });
    let x = if kind == CauseKind::CannotStart {
        x0
    } else {
        xn
    };
    if outside(x, 0.0, p.x_lo, p.x_hi).is_some() {
        cause.speed_interval = Some([p.x_lo.max(0.0).sqrt(), p.x_hi.max(0.0).sqrt()]);
    }
    cause.other = failure.other.map(|id| problem.row_name(id));
    cause.other_row = failure.other;
    cause.wrong_sign = failure.wrong_sign;
    Some(cause)
}

/// [`check_ends`] at the first and last gridpoint of `rows`.
pub fn check_ends_on_grid(problem: &Problem, rows: &GridRows) -> Option<Cause> {
    let n = rows.grid.stages();
    let (mut start, mut end) = (PointRows::default(), PointRows::default());
    rows.point(0, &mut start);
    rows.point(n, &mut end);
    let mut cause = check_ends(problem, &start, &end)?;
    let g = if cause.kind == CauseKind::CannotStart {
        0
    } else {
        n
    };
    cause.gridpoints = Some([g, g]);
    cause.at = Some((cause.s_range[0], Some(g)));
    Some(cause)
}

/// Every row that does not hold at rest (`x = 0`, `u = 0`), as contiguous ranges of gridpoints
/// (in order of row, then `s`). Rows from the right at breakpoints.
pub fn rest_violations(problem: &Problem, rows: &GridRows) -> Vec<RestViolation> {
    let pts = rows.grid.points();
    let mut open: Vec<Option<RestViolation>> = vec![None; rows.m + 1];
    let mut first_open: Option<RestViolation> = None;
    let mut out = Vec::new();
    let new = |row: RowId, first_order: bool, side, i: usize, value: Real, bound: Real| {
        let c = problem.constraints.get(row.constraint);
        RestViolation {
            row,
            constraint: problem.row_name(row),
            limit: c.map(|c| c.name().to_string()).unwrap_or_default(),
            joint: c.map(|c| c.row_label(row.row)).unwrap_or_default(),
            first_order,
            side,
            gridpoints: [i, i],
            s_range: [pts[i], pts[i]],
            worst_gridpoint: i,
            value,
            bound,
            needed: if first_order { 0.0 } else { value },
            factor: None,
            symmetric: false,
        }
    };
    for i in 0..pts.len() {
        for k in 0..rows.m {
            let r: Row = rows.row(i, k);
            let (lo, hi) = match rows.speed.as_ref().and_then(|s| s[i * rows.m + k]) {
                Some(sp) => {
                    let (_, lo, hi) = sp.at(0.0, r.lo, r.hi);
                    (lo, hi)
                }
                None => (r.lo, r.hi),
            };
            let side = outside(r.c, r.c.abs(), lo, hi);
            let slot = &mut open[k];
            let Some(side) = side else {
                if let Some(v) = slot.take() {
                    out.push(v);
                }
                continue;
            };
            let bound = if side == BoundSide::Lower { lo } else { hi };
            let factor = (bound != 0.0 && r.c / bound > 0.0).then(|| r.c / bound);
            let start = |slot: &mut Option<RestViolation>| {
                let mut v = new(rows.ids[k], false, side, i, r.c, bound);
                v.factor = factor;
                v.symmetric = lo == -hi;
                *slot = Some(v);
            };
            match slot.as_mut() {
                Some(v) if v.side == side => {
                    v.gridpoints[1] = i;
                    v.s_range[1] = pts[i];
                    let worse = match (factor, v.factor) {
                        (Some(f), Some(g)) => f > g,
                        _ => (r.c - bound).abs() > (v.value - v.bound).abs(),
                    };
                    if worse {
                        v.worst_gridpoint = i;
                        v.value = r.c;
                        v.bound = bound;
                        v.symmetric = lo == -hi;
                    }
                    v.factor = v.factor.zip(factor).map(|(g, f)| g.max(f));
                    v.needed = match side {
                        BoundSide::Lower => v.needed.min(r.c),
                        BoundSide::Upper => v.needed.max(r.c),
                    };
                }
                Some(_) => {
                    out.extend(slot.take());
                    start(slot);
                }
                None => start(slot),
            }
        }
        // Velocity-type limits: zero path speed must be admissible.
        let excluded = rows.x_lo[i] > 0.0 || rows.x_hi[i] < 0.0;
        match (excluded, rows.x_lo_row[i].or(rows.x_hi_row[i])) {
            (true, Some(id)) => {
                let v = first_open
                    .get_or_insert_with(|| new(id, true, BoundSide::Lower, i, 0.0, rows.x_lo[i]));
                if v.row != id {
                    out.push(v.clone());
                    *v = new(id, true, BoundSide::Lower, i, 0.0, rows.x_lo[i]);
                }
                v.gridpoints[1] = i;
                v.s_range[1] = pts[i];
                if rows.x_lo[i] > v.bound {
                    v.bound = rows.x_lo[i];
                    v.worst_gridpoint = i;
                }
            }
            _ => {
                if let Some(v) = first_open.take() {
                    out.push(v);
                }
            }
        }
    }
    out.extend(open.into_iter().flatten());
    out.extend(first_open);
    out.sort_by(|a, b| {
        (a.row.constraint, a.row.row, a.gridpoints[0]).cmp(&(
            b.row.constraint,
            b.row.row,
            b.gridpoints[0],
        ))
    });
    out
}

/// The factor on the bounds of constraint `constraint` (an index into
/// [`Problem::constraints`]) from which every one of its rows holds at rest at every gridpoint
/// of `rows`: `max over gridpoints and rows of c / hi (c > 0) or c / lo (c < 0)`, e.g.
/// `max_s |g_j(q(s))| / effort_j` for gravity against symmetric torque limits. Below 1 the
/// limits hold at rest with that margin. `None` when scaling cannot help (a bound of the wrong
/// sign or zero against a nonzero value) or the constraint has no second-order rows.
pub fn rest_scale(rows: &GridRows, constraint: usize) -> Option<Real> {
    let mut scale: Option<Real> = None;
    for i in 0..rows.grid.points().len() {
        for k in 0..rows.m {
            if rows.ids[k].constraint != constraint {
                continue;
            }
            let r = rows.row(i, k);
            let (lo, hi) = match rows.speed.as_ref().and_then(|s| s[i * rows.m + k]) {
                Some(sp) => {
                    let (_, lo, hi) = sp.at(0.0, r.lo, r.hi);
                    (lo, hi)
                }
                None => (r.lo, r.hi),
            };
            let f = if r.c > 0.0 {
                (hi > 0.0).then(|| r.c / hi)?
            } else if r.c < 0.0 {
                (lo < 0.0).then(|| r.c / lo)?
            } else if lo <= 0.0 && hi >= 0.0 {
                0.0
            } else {
                return None;
            };
            scale = Some(scale.map_or(f, |s: Real| s.max(f)));
        }
    }
    scale
}

/// How bad a rest violation is, for choosing the main one: the factor its bounds need, or
/// infinity when no factor helps.
fn severity(v: &RestViolation) -> Real {
    v.factor.unwrap_or(Real::INFINITY)
}

impl Cause {
    fn new(
        problem: &Problem,
        kind: CauseKind,
        row: Option<RowId>,
        s_range: [Real; 2],
        gridpoints: Option<[usize; 2]>,
    ) -> Self {
        let c = row.and_then(|id| problem.constraints.get(id.constraint).map(|c| (id, c)));
        let unit = c.map_or(String::new(), |(id, c)| unit_of(problem, c.name(), id.row));
        let friction = c.is_some_and(|(_, c)| {
            c.as_any().downcast_ref::<JointTorque>().is_some_and(|t| {
                t.options().friction
                    && t.model()
                        .bodies()
                        .iter()
                        .any(|b| b.joint.actuator.coulomb_friction != 0.0)
            })
        });
        Self {
            kind,
            constraint: row.map(|id| problem.row_name(id)),
            limit: c.map(|(_, c)| c.name().to_string()),
            joint: c.map(|(id, c)| c.row_label(id.row)),
            s_range,
            gridpoints,
            at: None,
            no_speed: None,
            boundary_speed: None,
            speed_interval: None,
            other: None,
            wrong_sign: false,
            row,
            other_row: None,
            rest: Vec::new(),
            remedy: None,
            detected: None,
            unit,
            rest_load: if friction {
                "gravity and friction".into()
            } else {
                "gravity".into()
            },
        }
    }

    /// The rest violation of the cause's own row that contains its first gridpoint, else the
    /// main one.
    fn main_violation(&self) -> Option<&RestViolation> {
        let g = self.gridpoints.map(|g| g[0]);
        self.rest
            .iter()
            .find(|v| {
                Some(&v.constraint) == self.constraint.as_ref()
                    && g.is_some_and(|g| v.gridpoints[0] <= g && g <= v.gridpoints[1])
            })
            .or(self.rest.first())
    }

    /// The sentence for the user. `scale`: the factor the limit of the remedy already carries
    /// in the user's terms (a scenario's `torque = { scale = 0.2 }`), so that the remedy reads
    /// "from scale 0.209" instead of "from 1.045 times their values".
    pub fn message(&self, scale: Option<Real>) -> String {
        let mut out = String::new();
        let at = |s: Real, g: Option<usize>| match g {
            Some(g) => format!("s = {s:.3} (gridpoint {g})"),
            None => format!("s = {s:.3}"),
        };
        let first_g = self.gridpoints.map(|g| g[0]);
        match self.kind {
            CauseKind::CannotStart | CauseKind::CannotStop => {
                let what = if self.kind == CauseKind::CannotStart {
                    "start"
                } else {
                    "stop"
                };
                let (s, g) = self.at.unwrap_or((self.s_range[0], first_g));
                out.push_str(&format!("the plan cannot {what} at {}", at(s, g)));
                let which = if self.kind == CauseKind::CannotStart {
                    "start speed sd_start"
                } else {
                    "end speed sd_end"
                };
                if let (Some(v), Some([lo, hi]), Some(c)) =
                    (self.boundary_speed, self.speed_interval, &self.constraint)
                {
                    out.push_str(&format!(
                        ": the {which} = {} is outside what {c} admits there (sdot in [{}, {}])",
                        fmt_value(v),
                        fmt_value(lo),
                        fmt_value(hi)
                    ));
                } else if let Some(v) = self.boundary_speed.filter(|v| *v != 0.0) {
                    out.push_str(&format!(" with the {which} = {}", fmt_value(v)));
                }
                let own = self
                    .main_violation()
                    .filter(|v| Some(&v.constraint) == self.constraint.as_ref());
                if let Some(v) = own {
                    out.push_str(": ");
                    out.push_str(&self.describe(v));
                }
                let sign = if self.kind == CauseKind::CannotStart {
                    "negative"
                } else {
                    "positive"
                };
                match (&self.constraint, &self.other) {
                    (Some(c), Some(o)) if own.is_some() => out.push_str(&format!(
                        "; at rest there no path acceleration satisfies both {c} and {o}"
                    )),
                    (Some(c), Some(o)) => out.push_str(&format!(
                        ": no path acceleration satisfies both {c} and {o} there"
                    )),
                    (Some(c), None) if self.wrong_sign => out.push_str(&format!(
                        "{}{c} needs a {sign} path acceleration at rest there",
                        if own.is_some() { "; " } else { ": " }
                    )),
                    (Some(c), None) if own.is_none() && self.speed_interval.is_none() => {
                        out.push_str(&format!(": {c} cannot hold there"))
                    }
                    _ => {}
                }
            }
            CauseKind::Rest => {
                if let Some(v) = self.rest.first() {
                    out.push_str(&self.describe(v));
                }
                if let Some((g, s)) = self.no_speed {
                    out.push_str(&format!(
                        "; no path speed at all is admissible on s = {:.3}..{:.3} (gridpoints {}..{})",
                        s[0], s[1], g[0], g[1]
                    ));
                }
            }
            CauseKind::Controllability => {
                if let Some((_, m)) = &self.detected {
                    out.push_str(m);
                }
            }
        }
        if let Some(r) = &self.remedy {
            out.push_str("; ");
            out.push_str(&remedy_text(r, scale));
        }
        let others: Vec<&RestViolation> = match self.main_violation() {
            Some(m) => self.rest.iter().filter(|v| *v != m).collect(),
            None => Vec::new(),
        };
        if !others.is_empty() {
            let shown: Vec<String> = others
                .iter()
                .take(2)
                .map(|v| {
                    format!(
                        "{} on s = {:.3}..{:.3}",
                        v.constraint, v.s_range[0], v.s_range[1]
                    )
                })
                .collect();
            out.push_str(&format!(
                "; the limits also fail at rest: {}",
                shown.join(", ")
            ));
            if others.len() > 2 {
                out.push_str(&format!(" and {} more", others.len() - 2));
            }
        }
        out
    }

    /// One rest violation in words.
    fn describe(&self, v: &RestViolation) -> String {
        let range = format!(
            "s = {:.3}..{:.3} (gridpoints {}..{})",
            v.s_range[0], v.s_range[1], v.gridpoints[0], v.gridpoints[1]
        );
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        if v.first_order {
            return format!(
                "{} excludes zero path speed on {range}: it needs sdot >= {:.6}",
                v.constraint,
                v.bound.max(0.0).sqrt()
            );
        }
        if v.value == 0.0 {
            return format!(
                "{} excludes zero on {range}: its {} bound {} does not admit rest",
                v.constraint,
                side_name(v.side),
                fmt_value(v.bound)
            );
        }
        if v.limit == "joint_torque" {
            let verb = if self.rest_load.contains(" and ") {
                "exceed"
            } else {
                "exceeds"
            };
            let (what, value, bound) = if v.symmetric {
                ("|tau| up to", v.value.abs(), v.bound.abs())
            } else if v.side == BoundSide::Upper {
                ("tau up to", v.value, v.bound)
            } else {
                ("tau down to", v.value, v.bound)
            };
            return format!(
                "{} alone {verb} {} on {range}: {what} {}{unit} against a limit of {}{unit}",
                self.rest_load,
                v.constraint,
                fmt_value(value),
                fmt_value(bound)
            );
        }
        format!(
            "{} does not hold at rest on {range}: its value at rest reaches {}{unit} against the {} bound {}{unit}",
            v.constraint,
            fmt_value(v.value),
            side_name(v.side),
            fmt_value(v.bound)
        )
    }
}

fn side_name(side: BoundSide) -> &'static str {
    match side {
        BoundSide::Lower => "lower",
        BoundSide::Upper => "upper",
    }
}

/// Four significant digits, plain where that is readable.
fn fmt_value(v: Real) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if a != 0.0 && !(1e-3..1e6).contains(&a) {
        format!("{v:.3e}")
    } else {
        let digits = if a >= 1.0 {
            (3 - a.log10().floor() as i32).max(0) as usize
        } else {
            4
        };
        format!("{v:.digits$}")
    }
}

/// `v` rounded up to three significant digits (a sufficient factor stays sufficient).
fn ceil_3(v: Real) -> Real {
    if !(v.is_finite() && v > 0.0) {
        return v;
    }
    let e = 10f64.powi(v.log10().floor() as i32 - 2);
    let r = (v / e).ceil() * e;
    // Undo representation noise (e.g. 0.209 stored as 0.20900000000000002).
    let text = format!("{r:.12}");
    text.parse().unwrap_or(r)
}

fn remedy_text(r: &Remedy, scale: Option<Real>) -> String {
    let what = match r.limit.as_str() {
        "joint_torque" => "the torque limits".to_string(),
        "joint_acceleration" => "the acceleration limits".to_string(),
        "joint_velocity" => "the velocity limits".to_string(),
        other => format!("the {other} limits"),
    };
    if let Some(f) = r.factor {
        return match scale {
            Some(s) => format!("{what} hold at rest from scale {}", trim(ceil_3(s * f))),
            None => format!(
                "{what} hold at rest from {} times their values",
                trim(ceil_3(f))
            ),
        };
    }
    match (&r.constraint, r.side, r.needed) {
        (Some(c), Some(side), Some(v)) => {
            let (bound, rel) = match side {
                BoundSide::Lower => ("lower", "at most"),
                BoundSide::Upper => ("upper", "at least"),
            };
            format!("the {bound} bound of {c} must be {rel} {}", fmt_value(v))
        }
        (Some(c), _, _) => format!("the bounds of {c} must admit zero speed"),
        _ => format!("{what} must admit rest"),
    }
}

/// A number without trailing zeros.
fn trim(v: Real) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

fn unit_of(problem: &Problem, limit: &str, row: usize) -> String {
    let prismatic = problem
        .model
        .as_ref()
        .filter(|m| row < m.dof())
        .is_some_and(|m| m.joint(row).kind == JointKind::Prismatic);
    match (limit, prismatic) {
        ("joint_torque", false) => "N m".into(),
        ("joint_torque", true) => "N".into(),
        ("joint_acceleration", false) => "rad/s^2".into(),
        ("joint_acceleration", true) => "m/s^2".into(),
        _ => String::new(),
    }
}

/// The remedy for a set of rest violations, led by `main`: the factor on all bounds of its
/// limit when every violation of that limit can be scaled away, else the bound `main` needs.
fn remedy_for(main: &RestViolation, all: &[RestViolation]) -> Remedy {
    let same: Vec<&RestViolation> = all
        .iter()
        .filter(|v| v.row.constraint == main.row.constraint)
        .collect();
    let factor = same
        .iter()
        .map(|v| v.factor)
        .try_fold(1.0, |m: Real, f| f.map(|f| m.max(f)));
    match factor {
        Some(f) if !main.first_order => Remedy {
            limit: main.limit.clone(),
            constraint: None,
            factor: Some(f),
            side: None,
            needed: None,
        },
        _ => Remedy {
            limit: main.limit.clone(),
            constraint: Some(main.constraint.clone()),
            factor: None,
            side: (!main.first_order).then_some(main.side),
            needed: (!main.first_order).then_some(main.needed),
        },
    }
}

/// The first contiguous gridpoints, among those where the limits fail at rest, where no path
/// speed at all is admissible (compared with the per-gridpoint admissible sets).
fn no_speed(rows: &GridRows, rest: &[RestViolation]) -> Option<([usize; 2], [Real; 2])> {
    let mut candidates: Vec<usize> = rest
        .iter()
        .filter(|v| !v.first_order)
        .flat_map(|v| v.gridpoints[0]..=v.gridpoints[1])
        .collect();
    candidates.sort_unstable();
    candidates.dedup();
    let mut p = PointRows::default();
    let mut empty = |i: usize| {
        rows.point(i, &mut p);
        crate::planners::ni::admits_some_speed(&p).is_ok_and(|ok| !ok)
    };
    let first = candidates.iter().position(|&i| empty(i))?;
    let g0 = candidates[first];
    let mut g1 = g0;
    for &i in &candidates[first + 1..] {
        if i != g1 + 1 || !empty(i) {
            break;
        }
        g1 = i;
    }
    let pts = rows.grid.points();
    Some(([g0, g1], [pts[g0], pts[g1]]))
}

/// The cause of an infeasible problem on `rows` (the grid the planner used): a failed end
/// ([`check_ends_on_grid`]), else the limits that fail at rest ([`rest_violations`]), else the
/// planner's own finding `found`. Every planner calls this on its infeasible outcome, so the
/// same problem gets the same cause whichever planner found it infeasible.
pub fn diagnose(
    problem: &Problem,
    rows: &GridRows,
    method: Method,
    found: &Infeasibility,
) -> Cause {
    let mut rest = rest_violations(problem, rows);
    // The main violation first: the worst (largest factor needed; one no factor fixes first),
    // the earliest among equals.
    rest.sort_by(|a, b| {
        severity(b)
            .total_cmp(&severity(a))
            .then(a.gridpoints[0].cmp(&b.gridpoints[0]))
    });
    let mut cause = match check_ends_on_grid(problem, rows) {
        Some(mut c) => {
            // Lead with the row of the failed end that fails at rest there, when one does.
            let g = c.gridpoints.map_or(0, |g| g[0]);
            let covers = |id: Option<RowId>| {
                rest.iter()
                    .position(|v| Some(v.row) == id && v.gridpoints[0] <= g && g <= v.gridpoints[1])
            };
            let pos = match (covers(c.row), covers(c.other_row)) {
                (Some(p), _) => Some(p),
                (None, Some(p)) => {
                    let (row, other) = (c.other_row, c.row);
                    let mut swapped = Cause::new(problem, c.kind, row, c.s_range, c.gridpoints);
                    swapped.at = c.at;
                    swapped.boundary_speed = c.boundary_speed;
                    swapped.other = other.map(|id| problem.row_name(id));
                    swapped.other_row = other;
                    c = swapped;
                    Some(p)
                }
                (None, None) => None,
            };
            if let Some(pos) = pos {
                let v = rest.remove(pos);
                c.s_range = v.s_range;
                c.gridpoints = Some(v.gridpoints);
                rest.insert(0, v);
            }
            c.rest = rest;
            c
        }
        None if !rest.is_empty() => {
            let v = &rest[0];
            let mut c = Cause::new(
                problem,
                CauseKind::Rest,
                Some(v.row),
                v.s_range,
                Some(v.gridpoints),
            );
            c.no_speed = no_speed(rows, &rest);
            c.rest = rest;
            c
        }
        None => {
            let row = found.constraint.as_ref().and_then(|name| {
                problem.constraints.iter().enumerate().find_map(|(ci, c)| {
                    (0..c.num_rows()).find_map(|k| {
                        let id = RowId::new(ci, k);
                        (problem.row_name(id) == *name).then_some(id)
                    })
                })
            });
            let mut c = Cause::new(
                problem,
                CauseKind::Controllability,
                row,
                [found.s, found.s],
                found.gridpoint.map(|g| [g, g]),
            );
            c.constraint = found.constraint.clone();
            c
        }
    };
    if let Some(main) = cause.main_violation().cloned() {
        cause.remedy = Some(remedy_for(&main, &cause.rest));
    }
    cause.detected = Some((method, found.message.clone()));
    cause
}

/// `found` (a planner's infeasible outcome) with the cause: `s`, `gridpoint` and
/// `constraint` name where the cause lies, the message says it, [`Infeasibility::cause`] holds
/// it. See [`diagnose`].
pub fn explain(
    problem: &Problem,
    rows: &GridRows,
    method: Method,
    found: Infeasibility,
) -> Infeasibility {
    if found.cause.is_some() {
        return found;
    }
    let cause = diagnose(problem, rows, method, &found);
    with_cause(found, cause)
}

/// The infeasibility that `cause` describes (the planner's finding kept in
/// [`Cause::detected`]).
pub fn with_cause(found: Infeasibility, cause: Cause) -> Infeasibility {
    let message = cause.message(None);
    let (s, g) = match (cause.at, cause.no_speed) {
        (Some(at), _) => at,
        (None, Some((g, s))) => (s[0], Some(g[0])),
        (None, None) => (cause.s_range[0], cause.gridpoints.map(|g| g[0])),
    };
    Infeasibility {
        s,
        gridpoint: g.or(found.gridpoint),
        constraint: cause.constraint.clone().or(found.constraint),
        message,
        cause: Some(Box::new(cause)),
    }
}

/// The infeasibility of a failed end found before planning ([`check_ends_on_grid`]), with the
/// rest violations on `rows`.
pub fn infeasible_ends(
    problem: &Problem,
    rows: &GridRows,
    method: Method,
    cause: Cause,
) -> Infeasibility {
    let found = Infeasibility {
        s: cause.s_range[0],
        gridpoint: cause.gridpoints.map(|g| g[0]),
        constraint: cause.constraint.clone(),
        message: format!(
            "an end of the path is not admissible ({})",
            cause.constraint.as_deref().unwrap_or("speed")
        ),
        cause: None,
    };
    let mut c = diagnose(problem, rows, method, &found);
    c.detected = None;
    with_cause(found, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_round_up_to_three_digits() {
        assert_eq!(ceil_3(0.20868), 0.209);
        assert_eq!(ceil_3(1.0), 1.0);
        assert_eq!(ceil_3(20.01), 20.1);
    }

    #[test]
    fn a_tiny_bound_above_zero_is_violated_by_zero() {
        assert_eq!(outside(0.0, 0.0, 1e-300, 7.5), Some(BoundSide::Lower));
        assert_eq!(outside(17.4, 17.4, -17.4, 17.4 * (1.0 - 1e-15)), None);
        assert_eq!(outside(0.0, 0.0, 0.0, 1.0), None);
    }
}
