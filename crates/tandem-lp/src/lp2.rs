//! The 2-variable LP: incremental Seidel algorithm with exact handling of degenerate cases.
//!
//! Problem: minimize `c . y`, `y in R^2`, subject to `lo_k <= a_k . y <= hi_k` and
//! `bounds[j][0] <= y_j <= bounds[j][1]`.
//!
//! Algorithm (deterministic, no shuffle): start at the optimum of the bounding box (a point, or
//! a ray when the box is open in an improving direction); add the rows one by one. If the current
//! optimum satisfies the new row (within tolerance) it stays optimal. Otherwise an optimum of the
//! enlarged problem lies on the violated side's boundary line, found by a 1-variable LP along
//! that line against the box and every earlier row. A ray state (objective unbounded so far) is
//! kept while the new row does not cut the ray; otherwise the same line LP decides. The last
//! state is the answer: a point (Optimal) or a ray (Unbounded).

use crate::error::{Result, check_finite, check_not_nan};
use crate::{Active, Real, Side};

/// One two-sided row `lo <= coef . y <= hi` of a 2-variable LP. `lo` may be `-inf`, `hi` may be
/// `+inf`; `lo == hi` is an equality; `coef == [0, 0]` is a zero row (feasible iff
/// `lo <= 0 <= hi`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row2 {
    /// The coefficients `a_k` (length 2, finite), in the units of the row per unit of `y_j`.
    pub coef: [Real; 2],
    /// Lower bound of `coef . y` (may be `-inf`).
    pub lo: Real,
    /// Upper bound of `coef . y` (may be `+inf`).
    pub hi: Real,
}

impl Row2 {
    /// `lo <= coef . y <= hi`.
    pub const fn new(coef: [Real; 2], lo: Real, hi: Real) -> Self {
        Self { coef, lo, hi }
    }
    /// `coef . y <= hi`.
    pub const fn upper(coef: [Real; 2], hi: Real) -> Self {
        Self {
            coef,
            lo: Real::NEG_INFINITY,
            hi,
        }
    }
    /// `coef . y >= lo`.
    pub const fn lower(coef: [Real; 2], lo: Real) -> Self {
        Self {
            coef,
            lo,
            hi: Real::INFINITY,
        }
    }
    /// `coef . y == value`.
    pub const fn equal(coef: [Real; 2], value: Real) -> Self {
        Self {
            coef,
            lo: value,
            hi: value,
        }
    }
    /// `coef . y` at the point `y` (length 2).
    pub fn eval(&self, y: [Real; 2]) -> Real {
        self.coef[0] * y[0] + self.coef[1] * y[1]
    }
    /// How far `y` (length 2) lies outside the row, in row units (0 if inside): `max(0, lo - a.y,
    /// a.y - hi)`.
    pub fn violation(&self, y: [Real; 2]) -> Real {
        let v = self.eval(y);
        (self.lo - v).max(v - self.hi).max(0.0)
    }
}

/// Tolerances of [`solve_lp1`](crate::solve_lp1), [`solve_lp2`] and friends.
///
/// Feasibility: a row `lo <= a . y <= hi` counts as satisfied when
/// `lo - feas_tol * max(|a|_inf, |lo|) <= a . y <= hi + feas_tol * max(|a|_inf, |hi|)`;
/// a variable bound with `feas_tol * max(1, |bound|)`. These are relative tolerances (scaling a
/// row scales its tolerance) with an absolute floor of `feas_tol` per unit of `y`, so the
/// variables should be of order 1..1e4 in their units (true for `u = sddot`, `x = sdot^2`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lp2Settings {
    /// Relative feasibility tolerance (default `1e-10`). A point on (or within this of) a
    /// constraint counts as feasible; constraints that conflict by less than this are
    /// treated as touching.
    pub feas_tol: Real,
    /// Rows with `max(|a_0|, |a_1|) <= zero_row_tol` are zero rows (default `1e-14`, absolute,
    /// in row units per unit of `y`): feasible iff `lo <= feas_tol * max(1, |lo|)` and
    /// `hi >= -feas_tol * max(1, |hi|)`, otherwise ignored.
    pub zero_row_tol: Real,
    /// Two rows count as parallel when `|a x b| <= parallel_tol * |a|_inf * |b|_inf`
    /// (the sine of the angle between them, roughly; default `1e-12`). A parallel row is then
    /// either satisfied along the whole line or violated along all of it.
    pub parallel_tol: Real,
    /// The objective counts as perpendicular to a line (a tie along an edge) when
    /// `|c . e| <= objective_tol * |c|_inf * |e|_inf` for the line's direction `e`
    /// (default `1e-12`); also an objective coefficient `|c_j| <= objective_tol * |c|_inf`
    /// counts as zero.
    pub objective_tol: Real,
}

impl Default for Lp2Settings {
    fn default() -> Self {
        Self {
            feas_tol: 1e-10,
            zero_row_tol: 1e-14,
            parallel_tol: 1e-12,
            objective_tol: 1e-12,
        }
    }
}

/// Outcome of a 1- or 2-variable LP.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Lp2Status {
    /// An optimal point was found.
    Optimal,
    /// No point satisfies all constraints (within tolerance).
    Infeasible,
    /// The feasible set contains a ray along which the objective decreases without limit.
    Unbounded,
}

/// Result of [`solve_lp2`], [`solve_lp2_warm`] and [`solve_lp2_fixed`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lp2Solution {
    /// Optimal, Infeasible or Unbounded.
    pub status: Lp2Status,
    /// The optimum (Optimal); a feasible point on the unbounded ray (Unbounded); for Infeasible
    /// the optimum of the constraints processed before the culprit (finite, informative only).
    pub y: [Real; 2],
    /// `c . y` (Optimal), `-inf` (Unbounded), `+inf` (Infeasible).
    pub objective: Real,
    /// Optimal: the constraints whose boundaries meet at `y` (the vertex); a slot is
    /// [`Active::None`] where a coordinate is not fixed by a constraint (ties with a free
    /// direction, or zero objective). Infeasible: up to two earlier constraints which, together
    /// with `culprit`, have no common point. Unbounded: both `None`.
    pub active: [Active; 2],
    /// Infeasible: the row or bound whose addition made the problem infeasible (bounds are
    /// added first, then rows in order; with [`solve_lp2_warm`] the hinted rows come first).
    pub culprit: Option<Active>,
    /// Unbounded: a direction (length 2, not normalized) along which `y + t * ray` stays feasible
    /// for all `t >= 0` and `c . ray < 0`. Zero otherwise.
    pub ray: [Real; 2],
}

/// Minimizes `c . y` over `y in R^2` subject to `rows` and `bounds[j][0] <= y_j <= bounds[j][1]`.
///
/// * `c`: objective, length 2, finite.
/// * `rows`: any number of two-sided rows (see [`Row2`]).
/// * `bounds`: `[[lo_0, hi_0], [lo_1, hi_1]]`, infinite entries allowed.
///
/// Ties (the objective perpendicular to the optimal edge) are broken deterministically: the
/// answer depends only on the input, and is a vertex whenever the optimal edge has an end.
/// With `c = 0` the answer is some feasible point. Never allocates.
///
/// # Errors
/// [`crate::LpError::InvalidValue`] for a non-finite `c` or coefficient, or a NaN bound.
pub fn solve_lp2(
    c: [Real; 2],
    rows: &[Row2],
    bounds: [[Real; 2]; 2],
    settings: &Lp2Settings,
) -> Result<Lp2Solution> {
    seidel(c, rows, bounds, &Natural, settings)
}

/// As [`solve_lp2`], but processes the rows named in `hint` first (for example the `active`
/// pair of the previous, similar LP). When the hinted rows define the optimum, the solve costs
/// one pass over the rows. Entries that are not rows, are out of range or repeat are ignored.
/// The answer is the same as [`solve_lp2`]'s up to ties and tolerance.
///
/// # Errors
/// As [`solve_lp2`].
pub fn solve_lp2_warm(
    c: [Real; 2],
    rows: &[Row2],
    bounds: [[Real; 2]; 2],
    hint: [Active; 2],
    settings: &Lp2Settings,
) -> Result<Lp2Solution> {
    let m = rows.len();
    let h0 = hint[0].row().filter(|&k| k < m);
    let h1 = hint[1].row().filter(|&k| k < m && Some(k) != h0);
    match (h0, h1) {
        (None, None) => seidel(c, rows, bounds, &Natural, settings),
        (Some(a), None) | (None, Some(a)) => {
            seidel(c, rows, bounds, &Front::new(a, None), settings)
        }
        (Some(a), Some(b)) => seidel(c, rows, bounds, &Front::new(a, Some(b)), settings),
    }
}

/// Minimizes `c . y` with variable `var` (0 or 1) fixed to `value`: a 1-variable LP over the
/// other coordinate, against all rows and both bounds. `c[var]` only shifts the objective.
///
/// On Optimal, `active[0]` is the constraint that fixes the free coordinate (or
/// [`Active::None`]) and `active[1]` is `None`. Infeasible with culprit
/// `Bound { var, .. }` if `value` lies outside `bounds[var]`.
///
/// # Errors
/// As [`solve_lp2`]; also [`crate::LpError::InvalidValue`] for `var > 1` or a non-finite
/// `value`.
pub fn solve_lp2_fixed(
    c: [Real; 2],
    rows: &[Row2],
    bounds: [[Real; 2]; 2],
    var: usize,
    value: Real,
    settings: &Lp2Settings,
) -> Result<Lp2Solution> {
    if var > 1 {
        return Err(crate::LpError::InvalidValue {
            field: "var",
            index: var,
            col: 0,
            value: var as Real,
            reason: "must be 0 or 1",
        });
    }
    check_finite("value", 0, 0, value)?;
    validate(c, bounds)?;
    for (k, r) in rows.iter().enumerate() {
        validate_row(k, r)?;
    }
    let ft = settings.feas_tol;
    let (blo, bhi) = (bounds[var][0], bounds[var][1]);
    let bad = if value < blo - ft * blo.abs().max(1.0) {
        Some(Side::Lower)
    } else if value > bhi + ft * bhi.abs().max(1.0) {
        Some(Side::Upper)
    } else {
        None
    };
    let mut q = [0.0; 2];
    q[var] = value;
    if let Some(side) = bad {
        return Ok(infeasible(
            q,
            Active::Bound { var, side },
            [Active::None; 2],
        ));
    }
    let mut e = [0.0; 2];
    e[1 - var] = 1.0;
    let cnorm = c[0].abs().max(c[1].abs());
    match line_lp(
        c,
        rows,
        bounds,
        &Natural,
        rows.len(),
        None,
        q,
        e,
        settings,
        cnorm,
    ) {
        Line::Point { y, act } => Ok(optimal(c, y, [act, Active::None])),
        Line::Ray { p, d } => Ok(unbounded(p, d)),
        Line::Infeasible { by } => {
            let culprit = match by[0] {
                Active::None => by[1],
                a => a,
            };
            Ok(infeasible(q, culprit, [by[1], Active::None]))
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Internals

/// The order in which rows are added: position -> row index.
trait Order {
    fn get(&self, pos: usize) -> usize;
}

/// Rows in the given order.
struct Natural;

impl Order for Natural {
    #[inline(always)]
    fn get(&self, pos: usize) -> usize {
        pos
    }
}

/// Up to two rows moved to the front: the identity permutation composed with the
/// transpositions (0 h0) and then (1 p1).
struct Front {
    h0: usize,
    p1: usize,
}

impl Front {
    fn new(h0: usize, h1: Option<usize>) -> Self {
        // After swapping positions 0 and h0, row h1 sits at position h0 if h1 == 0.
        let p1 = match h1 {
            None => 1,
            Some(0) => h0,
            Some(k) => k,
        };
        Self { h0, p1 }
    }
}

impl Order for Front {
    #[inline(always)]
    fn get(&self, pos: usize) -> usize {
        let x = if pos == 1 {
            self.p1
        } else if pos == self.p1 {
            1
        } else {
            pos
        };
        if x == 0 {
            self.h0
        } else if x == self.h0 {
            0
        } else {
            x
        }
    }
}

/// Outcome of a 1-variable LP along a line.
enum Line {
    Point {
        y: [Real; 2],
        act: Active,
    },
    Ray {
        p: [Real; 2],
        d: [Real; 2],
    },
    /// The constraints that conflict on the line (lower end, upper end), where known.
    Infeasible {
        by: [Active; 2],
    },
}

fn validate(c: [Real; 2], bounds: [[Real; 2]; 2]) -> Result<()> {
    check_finite("c", 0, 0, c[0])?;
    check_finite("c", 1, 0, c[1])?;
    for (j, b) in bounds.iter().enumerate() {
        check_not_nan("bounds", j, 0, b[0])?;
        check_not_nan("bounds", j, 1, b[1])?;
    }
    Ok(())
}

#[inline(always)]
fn validate_row(k: usize, r: &Row2) -> Result<()> {
    if r.coef[0].is_finite() && r.coef[1].is_finite() && !r.lo.is_nan() && !r.hi.is_nan() {
        return Ok(());
    }
    check_finite("rows.coef", k, 0, r.coef[0])?;
    check_finite("rows.coef", k, 1, r.coef[1])?;
    check_not_nan("rows.lo", k, 0, r.lo)?;
    check_not_nan("rows.hi", k, 0, r.hi)
}

fn optimal(c: [Real; 2], y: [Real; 2], active: [Active; 2]) -> Lp2Solution {
    Lp2Solution {
        status: Lp2Status::Optimal,
        y,
        objective: c[0] * y[0] + c[1] * y[1],
        active,
        culprit: None,
        ray: [0.0; 2],
    }
}

fn unbounded(p: [Real; 2], d: [Real; 2]) -> Lp2Solution {
    Lp2Solution {
        status: Lp2Status::Unbounded,
        y: p,
        objective: Real::NEG_INFINITY,
        active: [Active::None; 2],
        culprit: None,
        ray: d,
    }
}

fn infeasible(y: [Real; 2], culprit: Active, active: [Active; 2]) -> Lp2Solution {
    Lp2Solution {
        status: Lp2Status::Infeasible,
        y,
        objective: Real::INFINITY,
        active,
        culprit: Some(culprit),
        ray: [0.0; 2],
    }
}

/// Row `k` side `side` expressed as `g . y <= b` data: (infinite for absent sides).
#[inline(always)]
fn row_tol(ft: Real, norm: Real, b: Real) -> Real {
    ft * norm.max(b.abs())
}

/// The Seidel loop. Rows are added in the order `order`.
fn seidel<O: Order>(
    c: [Real; 2],
    rows: &[Row2],
    bounds: [[Real; 2]; 2],
    order: &O,
    st: &Lp2Settings,
) -> Result<Lp2Solution> {
    validate(c, bounds)?;
    let ft = st.feas_tol;
    let cnorm = c[0].abs().max(c[1].abs());
    let czero = st.objective_tol * cnorm;

    // Optimum of the box: a point, or a ray.
    let mut v = [0.0; 2];
    let mut dir = [0.0; 2];
    let mut act = [Active::None; 2];
    for j in 0..2 {
        let (lo, hi) = (bounds[j][0], bounds[j][1]);
        let lower = Active::Bound {
            var: j,
            side: Side::Lower,
        };
        if lo == Real::INFINITY
            || hi == Real::NEG_INFINITY
            || lo - ft * lo.abs().max(1.0) > hi + ft * hi.abs().max(1.0)
        {
            return finish_infeasible(rows, 0, order, v, lower, [Active::None; 2]);
        }
        let upper = Active::Bound {
            var: j,
            side: Side::Upper,
        };
        if c[j] > czero {
            if lo > Real::NEG_INFINITY {
                v[j] = lo;
                act[j] = lower;
            } else {
                v[j] = hi.min(0.0);
                dir[j] = -1.0;
            }
        } else if c[j] < -czero {
            if hi < Real::INFINITY {
                v[j] = hi;
                act[j] = upper;
            } else {
                v[j] = lo.max(0.0);
                dir[j] = 1.0;
            }
        } else if lo > 0.0 {
            v[j] = lo;
            act[j] = lower;
        } else if hi < 0.0 {
            v[j] = hi;
            act[j] = upper;
        }
    }
    let mut is_ray = dir[0] != 0.0 || dir[1] != 0.0;

    let m = rows.len();
    for pos in 0..m {
        let k = order.get(pos);
        let row = &rows[k];
        let a = row.coef;
        if !is_ray {
            // Fast path: the current optimum satisfies the row exactly. (A finite `w` inside
            // `[lo, hi]` also proves the row's numbers valid: NaN or infinite data make `w`
            // NaN, infinite, or fail a comparison.)
            let w = a[0] * v[0] + a[1] * v[1];
            if w.is_finite() && row.lo <= w && w <= row.hi {
                continue;
            }
        }
        validate_row(k, row)?;
        let norm = a[0].abs().max(a[1].abs());
        let dl = row_tol(ft, norm, row.lo);
        let dh = row_tol(ft, norm, row.hi);
        if row.lo == Real::INFINITY || row.hi == Real::NEG_INFINITY || row.lo - dl > row.hi + dh {
            let culprit = Active::Row {
                index: k,
                side: Side::Lower,
            };
            return finish_infeasible(rows, pos + 1, order, v, culprit, [Active::None; 2]);
        }
        if norm <= st.zero_row_tol {
            // A zero row: `lo <= 0 <= hi` with an absolute floor of `feas_tol` (row units).
            let bad = if row.lo > ft * row.lo.abs().max(1.0) {
                Some(Side::Lower)
            } else if row.hi < -ft * row.hi.abs().max(1.0) {
                Some(Side::Upper)
            } else {
                None
            };
            if let Some(side) = bad {
                let culprit = Active::Row { index: k, side };
                return finish_infeasible(rows, pos + 1, order, v, culprit, [Active::None; 2]);
            }
            continue;
        }
        let w = a[0] * v[0] + a[1] * v[1];
        let violated = if !is_ray {
            if w > row.hi + dh {
                Some(Side::Upper)
            } else if w < row.lo - dl {
                Some(Side::Lower)
            } else {
                None
            }
        } else {
            let s = a[0] * dir[0] + a[1] * dir[1];
            let ptol = st.parallel_tol * norm * dir[0].abs().max(dir[1].abs());
            if s > ptol {
                if row.hi < Real::INFINITY {
                    Some(Side::Upper)
                } else {
                    if w < row.lo - dl {
                        let t = (row.lo - w) / s;
                        v = [v[0] + t * dir[0], v[1] + t * dir[1]];
                    }
                    None
                }
            } else if s < -ptol {
                if row.lo > Real::NEG_INFINITY {
                    Some(Side::Lower)
                } else {
                    if w > row.hi + dh {
                        let t = (row.hi - w) / s;
                        v = [v[0] + t * dir[0], v[1] + t * dir[1]];
                    }
                    None
                }
            } else if w > row.hi + dh {
                Some(Side::Upper)
            } else if w < row.lo - dl {
                Some(Side::Lower)
            } else {
                None
            }
        };
        let Some(side) = violated else {
            continue;
        };
        // Optimum of rows order[0..=pos] lies on this side's line: 1-variable LP along it.
        let beta = match side {
            Side::Upper => row.hi,
            Side::Lower => row.lo,
        };
        let inv = 1.0 / norm;
        let an = [a[0] * inv, a[1] * inv];
        let f = (beta * inv - (an[0] * v[0] + an[1] * v[1])) / (an[0] * an[0] + an[1] * an[1]);
        let q = [v[0] + f * an[0], v[1] + f * an[1]];
        let e = [-an[1], an[0]];
        let this = Active::Row { index: k, side };
        match line_lp(c, rows, bounds, order, pos, Some(k), q, e, st, cnorm) {
            Line::Point { y, act: other } => {
                v = y;
                act = [this, other];
                is_ray = false;
                dir = [0.0; 2];
            }
            Line::Ray { p, d } => {
                v = p;
                dir = d;
                is_ray = true;
                act = [Active::None; 2];
            }
            Line::Infeasible { by } => {
                return finish_infeasible(rows, pos + 1, order, v, this, by);
            }
        }
    }
    if is_ray {
        Ok(unbounded(v, dir))
    } else {
        Ok(optimal(c, v, act))
    }
}

/// Infeasible result; first validates the rows not yet seen, so that bad input is an error
/// whatever the order of discovery.
fn finish_infeasible<O: Order>(
    rows: &[Row2],
    from: usize,
    order: &O,
    y: [Real; 2],
    culprit: Active,
    by: [Active; 2],
) -> Result<Lp2Solution> {
    for pos in from..rows.len() {
        let k = order.get(pos);
        validate_row(k, &rows[k])?;
    }
    Ok(infeasible(y, culprit, by))
}

/// Minimizes `c . (q + t e)` over `t` against the box and the rows `order[0..count]` (skipping
/// row `skip`, the line's own row).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn line_lp<O: Order>(
    c: [Real; 2],
    rows: &[Row2],
    bounds: [[Real; 2]; 2],
    order: &O,
    count: usize,
    skip: Option<usize>,
    q: [Real; 2],
    e: [Real; 2],
    st: &Lp2Settings,
    cnorm: Real,
) -> Line {
    let exact = scan::<false, O>(rows, bounds, order, count, skip, q, e, st);
    let (tl, al, th, ah) = match exact {
        Ok(x) => x,
        Err(by) => {
            return Line::Infeasible {
                by: [by, Active::None],
            };
        }
    };
    let enorm = e[0].abs().max(e[1].abs());
    let g = c[0] * e[0] + c[1] * e[1];
    let gt = st.objective_tol * cnorm * enorm;
    let at = |t: Real| [q[0] + t * e[0], q[1] + t * e[1]];
    if tl <= th {
        if g < -gt {
            if th == Real::INFINITY {
                let base = if tl > Real::NEG_INFINITY { tl } else { 0.0 };
                return Line::Ray { p: at(base), d: e };
            }
            return Line::Point { y: at(th), act: ah };
        }
        if g > gt {
            if tl == Real::NEG_INFINITY {
                let base = if th < Real::INFINITY { th } else { 0.0 };
                return Line::Ray {
                    p: at(base),
                    d: [-e[0], -e[1]],
                };
            }
            return Line::Point { y: at(tl), act: al };
        }
        // Tie: the lowest finite end, a vertex when there is one.
        if tl > Real::NEG_INFINITY {
            return Line::Point { y: at(tl), act: al };
        }
        if th < Real::INFINITY {
            return Line::Point { y: at(th), act: ah };
        }
        return Line::Point {
            y: q,
            act: Active::None,
        };
    }
    // The exact interval is empty: retry with every constraint widened by its tolerance.
    let (rl, al_r, rh, ah_r) = match scan::<true, O>(rows, bounds, order, count, skip, q, e, st) {
        Ok(x) => x,
        Err(by) => {
            return Line::Infeasible {
                by: [by, Active::None],
            };
        }
    };
    if rl > rh {
        return Line::Infeasible { by: [al_r, ah_r] };
    }
    // Feasible within tolerance: stay in [max(rl, th), min(rh, tl)], on the better side.
    if g < -gt {
        if tl <= rh {
            Line::Point { y: at(tl), act: al }
        } else {
            Line::Point {
                y: at(rh),
                act: ah_r,
            }
        }
    } else if th >= rl {
        Line::Point { y: at(th), act: ah }
    } else {
        Line::Point {
            y: at(rl),
            act: al_r,
        }
    }
}

/// The interval `[tl, th]` of `t` allowed on the line `q + t e` by the box and the rows
/// `order[0..count]` (minus `skip`), with the constraints that define its ends. With `RELAX`,
/// every bound is widened by its tolerance. `Err(constraint)` if a row parallel to the line
/// excludes it.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
#[inline(always)]
fn scan<const RELAX: bool, O: Order>(
    rows: &[Row2],
    bounds: [[Real; 2]; 2],
    order: &O,
    count: usize,
    skip: Option<usize>,
    q: [Real; 2],
    e: [Real; 2],
    st: &Lp2Settings,
) -> std::result::Result<(Real, Active, Real, Active), Active> {
    let ft = st.feas_tol;
    let enorm = e[0].abs().max(e[1].abs());
    let mut tl = Real::NEG_INFINITY;
    let mut th = Real::INFINITY;
    let mut al = Active::None;
    let mut ah = Active::None;
    for j in 0..2 {
        let (lo, hi) = (bounds[j][0], bounds[j][1]);
        let (lo, hi) = if RELAX {
            (lo - ft * lo.abs().max(1.0), hi + ft * hi.abs().max(1.0))
        } else {
            (lo, hi)
        };
        let s = e[j];
        let w = q[j];
        let ptol = st.parallel_tol * enorm;
        if s > ptol {
            let inv = 1.0 / s;
            let t1 = (hi - w) * inv;
            let t0 = (lo - w) * inv;
            if t1 < th {
                th = t1;
                ah = Active::Bound {
                    var: j,
                    side: Side::Upper,
                };
            }
            if t0 > tl {
                tl = t0;
                al = Active::Bound {
                    var: j,
                    side: Side::Lower,
                };
            }
        } else if s < -ptol {
            let inv = 1.0 / s;
            let t1 = (lo - w) * inv;
            let t0 = (hi - w) * inv;
            if t1 < th {
                th = t1;
                ah = Active::Bound {
                    var: j,
                    side: Side::Lower,
                };
            }
            if t0 > tl {
                tl = t0;
                al = Active::Bound {
                    var: j,
                    side: Side::Upper,
                };
            }
        } else {
            let lo_r = bounds[j][0] - ft * bounds[j][0].abs().max(1.0);
            let hi_r = bounds[j][1] + ft * bounds[j][1].abs().max(1.0);
            if w > hi_r {
                return Err(Active::Bound {
                    var: j,
                    side: Side::Upper,
                });
            }
            if w < lo_r {
                return Err(Active::Bound {
                    var: j,
                    side: Side::Lower,
                });
            }
        }
    }
    for pos in 0..count {
        let k = order.get(pos);
        if Some(k) == skip {
            continue;
        }
        let row = &rows[k];
        let a = row.coef;
        let norm = a[0].abs().max(a[1].abs());
        if norm <= st.zero_row_tol {
            continue;
        }
        let s = a[0] * e[0] + a[1] * e[1];
        let w = a[0] * q[0] + a[1] * q[1];
        let ptol = st.parallel_tol * norm * enorm;
        let (lo, hi) = if RELAX {
            (
                row.lo - row_tol(ft, norm, row.lo),
                row.hi + row_tol(ft, norm, row.hi),
            )
        } else {
            (row.lo, row.hi)
        };
        // Division-free tests: for s > 0, (hi - w) / s < th  <=>  hi - w < th * s, etc.
        // (infinite bounds and ends compare correctly: th * s keeps th's infinity).
        if s > ptol {
            let nh = hi - w;
            if nh < th * s {
                th = nh / s;
                ah = Active::Row {
                    index: k,
                    side: Side::Upper,
                };
            }
            let nl = lo - w;
            if nl > tl * s {
                tl = nl / s;
                al = Active::Row {
                    index: k,
                    side: Side::Lower,
                };
            }
        } else if s < -ptol {
            let nl = lo - w;
            if nl > th * s {
                th = nl / s;
                ah = Active::Row {
                    index: k,
                    side: Side::Lower,
                };
            }
            let nh = hi - w;
            if nh < tl * s {
                tl = nh / s;
                al = Active::Row {
                    index: k,
                    side: Side::Upper,
                };
            }
        } else {
            let dh = row_tol(ft, norm, row.hi);
            let dl = row_tol(ft, norm, row.lo);
            if w > row.hi + dh {
                return Err(Active::Row {
                    index: k,
                    side: Side::Upper,
                });
            }
            if w < row.lo - dl {
                return Err(Active::Row {
                    index: k,
                    side: Side::Lower,
                });
            }
        }
    }
    Ok((tl, al, th, ah))
}
