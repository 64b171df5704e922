//! Sets of squared path speeds `x` at one path point, as sorted unions of closed intervals:
//! the admissible set `A(s)` (where the rows leave a non-empty interval of `u`) and the set of
//! the implicit (collocation) step, both computed exactly from the rows.
//!
//! Rows without speed dependence are affine in `x`: every pair of a lower and an upper bound of
//! `u` gives a half-line, so `A(s)` is one interval (exact pairwise computation).
//!
//! Speed-dependent rows (torque-speed laws, viscous friction) are piecewise quadratic in
//! `sigma = sdot = sqrt(x)`: the bounds of an actuator's law are affine in the joint speed
//! `w = q'_j sigma` between its kinks (`|w|` = no-load speed), the friction term is linear in
//! `sigma` and `b x = b sigma^2`. On each piece between kinks, the pairwise conditions
//! `U_j(sigma) - L_i(sigma) >= 0` are quadratics; their real roots split the piece into
//! sub-intervals on which admissibility cannot change, and the oracle decides each one at its
//! midpoint. This finds every island of inadmissibility (Shin & McKay) exactly, whatever its size.

use crate::Real;
use crate::error::{Result, ToppError};
use crate::rows::{PointRows, Row, RowId, SpeedDependence, first_order_interval, u_bounds_of_rows};
use tandem_model::TorqueSpeedLaw;

/// What bounds an interval of `x` from above.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Edge {
    /// The boundary of what can still be brought to the end: a maximum-deceleration arc.
    Flow,
    /// A first-order (velocity-type) limit, with its row when known.
    Velocity(Option<RowId>),
    /// Second-order rows: the maximum velocity curve, or the lower edge of an island.
    Boundary,
    /// A path corner, where `x` must be 0.
    Corner,
    /// The end condition `x = sd_end^2`.
    End,
    /// Nothing bounds `x`.
    Unbounded,
}

/// A closed interval `[lo, hi]` of `x` with what bounds it from above.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Lower end (>= 0).
    pub lo: Real,
    /// Upper end (may be infinite).
    pub hi: Real,
    /// What gives `hi`.
    pub edge: Edge,
}

/// Relative slack with which two intervals still count as touching (rounding of the flows).
pub(crate) const TOUCH_TOLERANCE: Real = 1e-12;

/// `c0 + c1 t + c2 t^2`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Quad {
    pub c0: Real,
    pub c1: Real,
    pub c2: Real,
}

impl Quad {
    fn eval(&self, t: Real) -> Real {
        self.c0 + t * (self.c1 + t * self.c2)
    }

    fn sub(&self, o: &Quad) -> Quad {
        Quad {
            c0: self.c0 - o.c0,
            c1: self.c1 - o.c1,
            c2: self.c2 - o.c2,
        }
    }

    fn scale(&self) -> Real {
        self.c0.abs().max(self.c1.abs()).max(self.c2.abs())
    }

    /// Real roots strictly inside `(a, b)` (`b` may be infinite), appended to `out`.
    fn roots_in(&self, a: Real, b: Real, out: &mut Vec<Real>) {
        let mut push = |t: Real| {
            if t > a && t < b && t.is_finite() {
                out.push(t);
            }
        };
        if self.c2 == 0.0 {
            if self.c1 != 0.0 {
                push(-self.c0 / self.c1);
            }
            return;
        }
        let d = self.c1 * self.c1 - 4.0 * self.c2 * self.c0;
        if d < 0.0 {
            return;
        }
        let q = -0.5 * (self.c1 + self.c1.signum() * d.sqrt());
        if q == 0.0 {
            push(0.0);
            return;
        }
        push(q / self.c2);
        push(self.c0 / q);
    }
}

/// The bounds of `u` one row gives on a piece of `sigma`, as quadratics in `sigma`
/// (`None`: that side is unbounded), or the conditions of a row without `u`.
#[derive(Clone, Copy, Debug, Default)]
struct PieceRow {
    /// `a != 0`: lower bound of `u`.
    lower: Option<Quad>,
    /// `a != 0`: upper bound of `u`.
    upper: Option<Quad>,
    /// `a == 0`: conditions `q(sigma) >= 0`.
    cond: [Option<Quad>; 2],
}

/// Buffers of the exact set computations, reused across points (no allocation per point once
/// warm). Opaque: other implementations of `PhasePoint` may ignore it.
#[derive(Default)]
pub struct SetWork {
    kinks: Vec<Real>,
    roots: Vec<Real>,
    origins: Vec<(Real, TopSig)>,
    pieces: Vec<PieceRow>,
    tmp: Vec<Interval>,
}

/// Affine bounds `(l0, l1, h0, h1)` of a row on a piece `[t0, t1]` of `sigma` and its friction
/// slope `e` (the middle gains `e sigma`); infinite bounds stay infinite (`l0` or `h0`).
fn affine_bounds(
    r: &Row,
    sp: &SpeedDependence,
    t0: Real,
    t1: Real,
    s: Real,
) -> Result<(Real, Real, Real, Real, Real)> {
    let (tau1, tau2, tau3) = if t1.is_finite() {
        let w = t1 - t0;
        (t0 + 0.25 * w, t0 + 0.75 * w, t0 + 0.5 * w)
    } else {
        let base = t0.max(1.0);
        (t0 + base, t0 + 2.0 * base, t0 + 1.5 * base)
    };
    let (_, lo1, hi1) = sp.at(tau1, r.lo, r.hi);
    let (_, lo2, hi2) = sp.at(tau2, r.lo, r.hi);
    let (_, lo3, hi3) = sp.at(tau3, r.lo, r.hi);
    let e = sp.viscous * sp.dq;
    let fit = |v1: Real, v2: Real, v3: Real| -> Result<(Real, Real)> {
        if !v1.is_finite() {
            return Ok((v1, 0.0));
        }
        let k = (v2 - v1) / (tau2 - tau1);
        let v0 = v1 - k * tau1;
        let pred = v0 + k * tau3;
        if (pred - v3).abs() > 1e-9 * (v3.abs() + (k * tau3).abs() + 1.0) {
            return Err(ToppError::Unsupported(format!(
                "NI: a speed-dependent torque bound is not piecewise linear in the joint speed at s = {s} (got {v3} at sdot = {tau3}, expected {pred})"
            )));
        }
        Ok((v0, k))
    };
    let (l0, l1) = fit(lo1, lo2, lo3)?;
    let (h0, h1) = fit(hi1, hi2, hi3)?;
    Ok((l0, l1, h0, h1, e))
}

/// Kinks in `sigma` of the rows' torque-speed laws: where `|q'_j sigma|` reaches the no-load
/// speed (every law of [`TorqueSpeedLaw`] is affine in the joint speed between those points).
fn law_kink(sp: &SpeedDependence) -> Option<Real> {
    let (act, _) = sp.law.as_ref()?;
    match act.torque_speed {
        TorqueSpeedLaw::Constant => None,
        TorqueSpeedLaw::Linear { no_load_speed, .. } => {
            (sp.dq != 0.0 && no_load_speed > 0.0).then(|| no_load_speed / sp.dq.abs())
        }
    }
}

/// The bounds of `u` of a linear row as affine functions of `x`: `(lambda_lo, nu, lambda_hi)`
/// with `L = lambda_lo + nu x`, `U = lambda_hi + nu x` (infinite lambdas: no bound).
#[inline]
pub(crate) fn affine_u_bounds(r: &Row) -> (Real, Real, Real) {
    let nu = -r.b / r.a;
    if r.a > 0.0 {
        ((r.lo - r.c) / r.a, nu, (r.hi - r.c) / r.a)
    } else {
        ((r.hi - r.c) / r.a, nu, (r.lo - r.c) / r.a)
    }
}

/// The first-order `x` bounds of a point as an interval `[max(x_lo, 0), x_hi]`, or `None`.
fn x_range(p: &PointRows) -> Option<(Real, Real)> {
    let lo = p.x_lo.max(0.0);
    let hi = p.x_hi;
    if lo <= hi {
        Some((lo, hi))
    } else if lo - hi <= 1e-9 * lo.max(1e-12) {
        Some((hi, hi))
    } else {
        None
    }
}

fn top_edge(p: &PointRows, hi: Real) -> Edge {
    if !hi.is_finite() {
        Edge::Unbounded
    } else if p.x_hi.is_finite() && hi >= p.x_hi * (1.0 - 1e-12) {
        Edge::Velocity(p.x_hi_row)
    } else {
        Edge::Boundary
    }
}

/// Which constraint gives the top of the admissible set: changes of it between two points
/// mark a kink of the maximum velocity curve between them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TopSig {
    /// No top (empty or unbounded set).
    #[default]
    None,
    /// The first-order bound `x_hi` (its row).
    Velocity(Option<RowId>),
    /// Row `k` without `u` (its first-order interval, or one of its two conditions).
    Single(usize, u8),
    /// The pair of rows `(i, j)`: `L_i = U_j`.
    Pair(usize, usize),
}

/// The admissible set `A(s)` of `x` at the point `p` (sorted, disjoint), into `out`, and what
/// gives its top.
pub(crate) fn admissible(
    p: &PointRows,
    w: &mut SetWork,
    out: &mut Vec<Interval>,
) -> Result<TopSig> {
    out.clear();
    if p.is_speed_dependent() {
        admissible_speed(p, w, out)
    } else {
        Ok(admissible_linear(p, out))
    }
}

fn admissible_linear(p: &PointRows, out: &mut Vec<Interval>) -> TopSig {
    let Some((mut lo, mut hi)) = x_range(p) else {
        return TopSig::None;
    };
    let mut sig = TopSig::Velocity(p.x_hi_row);
    for (k, r) in p.rows.iter().enumerate() {
        if r.a == 0.0 {
            let (l, h) = first_order_interval(r);
            lo = lo.max(l);
            if h < hi {
                hi = h;
                sig = TopSig::Single(k, 0);
            }
        }
    }
    let n = p.rows.len();
    for i in 0..n {
        let ri = &p.rows[i];
        if ri.a == 0.0 {
            continue;
        }
        let (li, nui, _) = affine_u_bounds(ri);
        if li == Real::NEG_INFINITY {
            continue;
        }
        for j in 0..n {
            let rj = &p.rows[j];
            if j == i || rj.a == 0.0 {
                continue;
            }
            let (_, nuj, uj) = affine_u_bounds(rj);
            if uj == Real::INFINITY {
                continue;
            }
            // U_j(x) - L_i(x) = c0 + c1 x >= 0.
            let c0 = uj - li;
            let c1 = nuj - nui;
            if c1.abs() <= 1e-13 * (nui.abs() + nuj.abs()) {
                if c0 < -1e-9 * (uj.abs() + li.abs()).max(1e-300) {
                    return TopSig::None;
                }
            } else if c1 > 0.0 {
                lo = lo.max(-c0 / c1);
            } else if -c0 / c1 < hi {
                hi = -c0 / c1;
                sig = TopSig::Pair(i, j);
            }
        }
    }
    if lo > hi {
        if lo - hi <= 1e-9 * lo.abs().max(1e-12) {
            lo = hi;
        } else {
            return TopSig::None;
        }
    }
    out.push(Interval {
        lo,
        hi,
        edge: top_edge(p, hi),
    });
    if hi.is_finite() { sig } else { TopSig::None }
}

/// Builds the per-row quadratics on the piece `[t0, t1]` of `sigma`.
fn piece_rows(p: &PointRows, t0: Real, t1: Real, rows: &mut Vec<PieceRow>) -> Result<()> {
    rows.clear();
    for (k, r) in p.rows.iter().enumerate() {
        let (l0, l1, h0, h1, e) = match &p.speed[k] {
            Some(sp) => affine_bounds(r, sp, t0, t1, p.s)?,
            None => (r.lo, 0.0, r.hi, 0.0, 0.0),
        };
        let mut pr = PieceRow::default();
        if r.a == 0.0 {
            if h0.is_finite() {
                pr.cond[0] = Some(Quad {
                    c0: h0 - r.c,
                    c1: h1 - e,
                    c2: -r.b,
                });
            }
            if l0.is_finite() {
                pr.cond[1] = Some(Quad {
                    c0: r.c - l0,
                    c1: e - l1,
                    c2: r.b,
                });
            }
        } else {
            let (b_lo, b_lo1, b_hi, b_hi1) = if r.a > 0.0 {
                (l0, l1, h0, h1)
            } else {
                (h0, h1, l0, l1)
            };
            // u-bound from bound value B(sigma) = B0 + B1 sigma: (B - c - e sigma - b sigma^2) / a.
            let quad = |b0: Real, b1: Real| Quad {
                c0: (b0 - r.c) / r.a,
                c1: (b1 - e) / r.a,
                c2: -r.b / r.a,
            };
            if b_lo.is_finite() {
                pr.lower = Some(quad(b_lo, b_lo1));
            }
            if b_hi.is_finite() {
                pr.upper = Some(quad(b_hi, b_hi1));
            }
        }
        rows.push(pr);
    }
    Ok(())
}

/// A point strictly inside `(a, b)` (`b` may be infinite).
fn inner_point(a: Real, b: Real) -> Real {
    if b.is_finite() {
        0.5 * (a + b)
    } else {
        2.0 * a + 1.0
    }
}

/// Splits `[t_lo, t_hi]` of `sigma` at the laws' kinks into `w.kinks` (including both ends).
fn pieces(p: &PointRows, t_lo: Real, t_hi: Real, kinks: &mut Vec<Real>) {
    kinks.clear();
    kinks.push(t_lo);
    for sp in p.speed.iter().flatten() {
        if let Some(k) = law_kink(sp)
            && k > t_lo
            && k < t_hi
        {
            kinks.push(k);
        }
    }
    kinks.push(t_hi);
    kinks.sort_by(|a, b| a.total_cmp(b));
    kinks.dedup();
}

/// Appends the `sigma` interval `[a, b]` (as `x` = `sigma^2`) to `out`, merging with the last one.
fn push_sigma(out: &mut Vec<Interval>, a: Real, b: Real, edge: Edge) {
    let (lo, hi) = (a * a, b * b);
    if let Some(last) = out.last_mut()
        && lo <= last.hi * (1.0 + TOUCH_TOLERANCE)
    {
        if hi > last.hi {
            last.hi = hi;
            last.edge = edge;
        }
        return;
    }
    out.push(Interval { lo, hi, edge });
}

fn admissible_speed(p: &PointRows, w: &mut SetWork, out: &mut Vec<Interval>) -> Result<TopSig> {
    let Some((xlo, xhi)) = x_range(p) else {
        return Ok(TopSig::None);
    };
    let (t_lo, t_hi) = (xlo.sqrt(), xhi.sqrt());
    let ok = |t: Real| u_bounds_of_rows(&p.rows, &p.ids, &p.speed, t * t, t).is_ok();
    if t_hi - t_lo <= 1e-15 * t_hi.max(1e-300) {
        if ok(t_hi) {
            out.push(Interval {
                lo: xlo,
                hi: xhi,
                edge: top_edge(p, xhi),
            });
            return Ok(TopSig::Velocity(p.x_hi_row));
        }
        return Ok(TopSig::None);
    }
    let mut sig = TopSig::None;
    pieces(p, t_lo, t_hi, &mut w.kinks);
    let kinks = std::mem::take(&mut w.kinks);
    for piece in kinks.windows(2) {
        let (t0, t1) = (piece[0], piece[1]);
        piece_rows(p, t0, t1, &mut w.pieces)?;
        w.origins.clear();
        for (i, ri) in w.pieces.iter().enumerate() {
            for (c, q) in ri.cond.iter().enumerate() {
                if let Some(q) = q {
                    w.roots.clear();
                    q.roots_in(t0, t1, &mut w.roots);
                    let tag = TopSig::Single(i, c as u8);
                    w.origins.extend(w.roots.iter().map(|&t| (t, tag)));
                }
            }
            let Some(li) = ri.lower else { continue };
            for (j, rj) in w.pieces.iter().enumerate() {
                if let Some(uj) = rj.upper
                    && i != j
                {
                    w.roots.clear();
                    uj.sub(&li).roots_in(t0, t1, &mut w.roots);
                    w.origins
                        .extend(w.roots.iter().map(|&t| (t, TopSig::Pair(i, j))));
                }
            }
        }
        w.origins.push((t0, TopSig::None));
        let end_tag = if t1 == t_hi {
            TopSig::Velocity(p.x_hi_row)
        } else {
            TopSig::None
        };
        w.origins.push((t1, end_tag));
        w.origins.sort_by(|a, b| a.0.total_cmp(&b.0));
        w.origins.dedup_by(|b, a| a.0 == b.0);
        for seg in w.origins.windows(2) {
            let ((a, _), (b, tag)) = (seg[0], seg[1]);
            if ok(inner_point(a, b)) {
                let edge = if b == t_hi {
                    top_edge(p, xhi)
                } else {
                    Edge::Boundary
                };
                push_sigma(out, a, b, edge);
                sig = if b.is_finite() { tag } else { TopSig::None };
            }
        }
    }
    w.kinks = kinks;
    // Exact end values: the x range's ends are exact, not squares of their roots.
    if let Some(first) = out.first_mut()
        && first.lo <= xlo * (1.0 + 1e-12)
    {
        first.lo = xlo;
    }
    if let Some(last) = out.last_mut()
        && matches!(last.edge, Edge::Velocity(_) | Edge::Unbounded)
    {
        last.hi = xhi;
    }
    Ok(sig)
}

/// The implicit (collocation) step: the `x` at the point `p` from which some `u` in the bounds
/// at `p` reaches `[target.lo, target.hi]` over the signed step `h`, `x + 2 h u in target`,
/// ignoring admissibility (the caller intersects with `A`). With `h > 0` (`p` at the start of
/// a step of the backward pass) this is RA's stage set on the integration step: exact,
/// first-order accurate and unconditionally stable; with `h < 0` (`p` at the end of a step) it
/// is the set of `x` that can be reached from `target`.
pub(crate) fn implicit_step(
    p: &PointRows,
    h: Real,
    target: &Interval,
    w: &mut SetWork,
    out: &mut Vec<Interval>,
) -> Result<()> {
    if p.is_speed_dependent() {
        return implicit_step_speed(p, h, target, w, out);
    }
    let (mut lo, mut hi) = (0.0 as Real, Real::INFINITY);
    for r in &p.rows {
        if r.a == 0.0 {
            continue;
        }
        let (l, nu, u) = affine_u_bounds(r);
        // With h > 0 the step's reach is [x + 2 h L, x + 2 h U]; with h < 0 the ends swap.
        let (first, second) = if h > 0.0 { (l, u) } else { (u, l) };
        let coef = 1.0 + 2.0 * h * nu;
        // x + 2 h first(x) <= target.hi
        if first.is_finite() && target.hi.is_finite() {
            let rhs = target.hi - 2.0 * h * first;
            bound_x(coef, rhs, true, &mut lo, &mut hi);
        }
        // x + 2 h second(x) >= target.lo
        if second.is_finite() && target.lo.is_finite() {
            let rhs = target.lo - 2.0 * h * second;
            bound_x(coef, rhs, false, &mut lo, &mut hi);
        }
    }
    if lo <= hi {
        out.push(Interval {
            lo,
            hi,
            edge: Edge::Flow,
        });
    }
    Ok(())
}

/// Applies `coef x <= rhs` (`upper`) or `coef x >= rhs` to `[lo, hi]`.
fn bound_x(coef: Real, rhs: Real, upper: bool, lo: &mut Real, hi: &mut Real) {
    let tol = 1e-13 * rhs.abs().max(1e-300);
    if coef == 0.0 {
        let fails = if upper { rhs < -tol } else { rhs > tol };
        if fails {
            *lo = Real::INFINITY;
            *hi = Real::NEG_INFINITY;
        }
        return;
    }
    let v = rhs / coef;
    if (coef > 0.0) == upper {
        *hi = hi.min(v);
    } else {
        *lo = lo.max(v);
    }
}

fn implicit_step_speed(
    p: &PointRows,
    h: Real,
    target: &Interval,
    w: &mut SetWork,
    out: &mut Vec<Interval>,
) -> Result<()> {
    let Some((xlo, xhi)) = x_range(p) else {
        return Ok(());
    };
    let (t_lo, t_hi) = (xlo.sqrt(), xhi.sqrt());
    pieces(p, t_lo, t_hi, &mut w.kinks);
    let kinks = std::mem::take(&mut w.kinks);
    let mut conds: Vec<Quad> = Vec::with_capacity(2 * p.rows.len());
    w.tmp.clear();
    for piece in kinks.windows(2) {
        let (t0, t1) = (piece[0], piece[1]);
        piece_rows(p, t0, t1, &mut w.pieces)?;
        conds.clear();
        for pr in &w.pieces {
            let (first, second) = if h > 0.0 {
                (pr.lower, pr.upper)
            } else {
                (pr.upper, pr.lower)
            };
            // -(sigma^2 + 2 h first(sigma) - target.hi) >= 0
            if let Some(l) = first
                && target.hi.is_finite()
            {
                conds.push(Quad {
                    c0: target.hi - 2.0 * h * l.c0,
                    c1: -2.0 * h * l.c1,
                    c2: -1.0 - 2.0 * h * l.c2,
                });
            }
            // sigma^2 + 2 h second(sigma) - target.lo >= 0
            if let Some(u) = second
                && target.lo.is_finite()
            {
                conds.push(Quad {
                    c0: 2.0 * h * u.c0 - target.lo,
                    c1: 2.0 * h * u.c1,
                    c2: 1.0 + 2.0 * h * u.c2,
                });
            }
        }
        w.roots.clear();
        for q in &conds {
            q.roots_in(t0, t1, &mut w.roots);
        }
        w.roots.push(t0);
        w.roots.push(t1);
        w.roots.sort_by(|a, b| a.total_cmp(b));
        w.roots.dedup();
        for seg in w.roots.windows(2) {
            let (a, b) = (seg[0], seg[1]);
            let t = inner_point(a, b);
            if conds
                .iter()
                .all(|q| q.eval(t) >= -1e-12 * q.scale() * (1.0 + t * t))
            {
                push_sigma(&mut w.tmp, a, b, Edge::Flow);
            }
        }
    }
    w.kinks = kinks;
    out.append(&mut w.tmp);
    Ok(())
}

/// Intersects two sorted disjoint interval lists; an interval of `a` cut from above by one of
/// `b` takes `b`'s edge. Intervals within [`TOUCH_TOLERANCE`] (relative) still meet.
pub(crate) fn intersect(a: &[Interval], b: &[Interval], out: &mut Vec<Interval>) {
    out.clear();
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        let (x, y) = (&a[i], &b[j]);
        let tol = TOUCH_TOLERANCE * (1.0 + x.lo.abs().max(y.lo.abs()));
        let lo = x.lo.max(y.lo);
        let hi = x.hi.min(y.hi);
        if lo <= hi + tol {
            let hi = hi.max(lo);
            let edge = if y.hi < x.hi { y.edge } else { x.edge };
            let lo = lo.min(y.hi).max(y.lo);
            let hi = hi.min(y.hi).max(lo);
            push_merged(out, Interval { lo, hi, edge });
        }
        if x.hi < y.hi {
            i += 1;
        } else {
            j += 1;
        }
    }
}

/// Appends to a sorted list, merging with the last interval when they overlap.
pub(crate) fn push_merged(out: &mut Vec<Interval>, iv: Interval) {
    if let Some(last) = out.last_mut()
        && iv.lo <= last.hi + TOUCH_TOLERANCE * (1.0 + last.hi.abs())
    {
        if iv.hi > last.hi {
            last.hi = iv.hi;
            last.edge = iv.edge;
        }
        last.lo = last.lo.min(iv.lo);
        return;
    }
    out.push(iv);
}

/// Sorts and merges an unsorted list in place.
pub(crate) fn normalize(v: &mut Vec<Interval>, tmp: &mut Vec<Interval>) {
    v.sort_by(|a, b| a.lo.total_cmp(&b.lo));
    tmp.clear();
    for iv in v.iter() {
        push_merged(tmp, *iv);
    }
    std::mem::swap(v, tmp);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_roots_are_found_inside_the_range() {
        let q = Quad {
            c0: 2.0,
            c1: -3.0,
            c2: 1.0,
        };
        let mut r = Vec::new();
        q.roots_in(0.0, 10.0, &mut r);
        r.sort_by(|a, b| a.total_cmp(b));
        assert_eq!(r, vec![1.0, 2.0]);
        r.clear();
        q.roots_in(1.5, Real::INFINITY, &mut r);
        assert_eq!(r, vec![2.0]);
    }

    #[test]
    fn intersection_keeps_the_cutting_edge() {
        let a = [Interval {
            lo: 0.0,
            hi: 5.0,
            edge: Edge::Flow,
        }];
        let b = [
            Interval {
                lo: 0.0,
                hi: 1.0,
                edge: Edge::Boundary,
            },
            Interval {
                lo: 2.0,
                hi: 9.0,
                edge: Edge::Velocity(None),
            },
        ];
        let mut out = Vec::new();
        intersect(&a, &b, &mut out);
        assert_eq!(out.len(), 2);
        assert_eq!((out[0].hi, out[0].edge), (1.0, Edge::Boundary));
        assert_eq!((out[1].lo, out[1].hi, out[1].edge), (2.0, 5.0, Edge::Flow));
    }
}
