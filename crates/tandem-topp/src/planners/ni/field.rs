//! The phase-plane fields: the largest lower bound `alpha(s, x)` (maximum deceleration) and the
//! smallest upper bound `beta(s, x)` (maximum acceleration) of `u`, evaluated from the rows
//! without the admissibility test (so that integrator stages slightly outside the admissible
//! region still get a value), and one RK4 step of `dx/ds = 2 alpha` or `2 beta`.

use crate::Real;
use crate::phase::{BoundSide as Side, PhasePoint};
use crate::rows::{PointRows, Row, SpeedDependence};

/// The bounds of `u` of row `r` at `(x, sdot)`: `(L, U)` (infinite when a side is open).
#[inline]
fn row_bounds(r: &Row, sp: &Option<SpeedDependence>, x: Real, sdot: Real) -> (Real, Real) {
    let (extra, lo, hi) = match sp {
        Some(sp) => sp.at(sdot, r.lo, r.hi),
        None => (0.0, r.lo, r.hi),
    };
    let rest = r.b * x + r.c + extra;
    if r.a > 0.0 {
        ((lo - rest) / r.a, (hi - rest) / r.a)
    } else {
        ((hi - rest) / r.a, (lo - rest) / r.a)
    }
}

/// `alpha` or `beta` at `(p, x)` and the index of the row that gives it (`None`: no row bounds
/// that side; the value is then `-inf` or `+inf`). Rows with `a = 0` do not bound `u`.
#[inline]
pub(crate) fn bound(p: &PointRows, x: Real, side: Side) -> (Real, Option<usize>) {
    let sdot = x.max(0.0).sqrt();
    let mut best = match side {
        Side::Lower => Real::NEG_INFINITY,
        Side::Upper => Real::INFINITY,
    };
    let mut row = None;
    for (k, r) in p.rows.iter().enumerate() {
        if r.a == 0.0 {
            continue;
        }
        let (l, u) = row_bounds(r, &p.speed[k], x, sdot);
        match side {
            Side::Lower if l > best => {
                best = l;
                row = Some(k);
            }
            Side::Upper if u < best => {
                best = u;
                row = Some(k);
            }
            _ => {}
        }
    }
    (best, row)
}

/// `d/dx` of `alpha` or `beta` at `(p, x)` (of the row that gives it; `None` when no row
/// bounds that side): negative where the field contracts in the forward direction.
pub(crate) fn slope(p: &PointRows, x: Real, side: Side) -> Option<Real> {
    let (_, row) = bound(p, x, side);
    row.map(|k| bound_slope(p, k, x, side))
}

/// `d/dx` of row `k`'s bound on `side` at `x` (for the stiffness test).
pub(crate) fn bound_slope(p: &PointRows, k: usize, x: Real, side: Side) -> Real {
    let r = &p.rows[k];
    match &p.speed[k] {
        None => -r.b / r.a,
        Some(_) => {
            let x = x.max(0.0);
            let dx = 1e-6 * x.max(1e-8);
            let pick = |v: (Real, Real)| match side {
                Side::Lower => v.0,
                Side::Upper => v.1,
            };
            let f0 = pick(row_bounds(r, &p.speed[k], x, x.sqrt()));
            let x1 = x + dx;
            let f1 = pick(row_bounds(r, &p.speed[k], x1, x1.sqrt()));
            (f1 - f0) / dx
        }
    }
}

/// Result of one integration step of a field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Step {
    /// The new `x` (infinite when the field is unbounded at the start).
    Value(Real),
    /// The step is stiff or non-finite: use the implicit (collocation) step instead.
    Stiff,
}

/// One classical RK4 step of `dx/ds = 2 f(s, x)` (`f` = `alpha` or `beta` per `side`) from the
/// point with rows `p0` over the signed step `dh` to the point with rows `p1`; `pm` are the rows
/// at the midpoint. A stage where `2 |dh| |df/dx|` exceeds `limit` (stiffness, near dynamic
/// singularities) or whose value is not finite makes the step [`Step::Stiff`].
pub(crate) fn rk4<P: PhasePoint>(
    p0: &P,
    pm: &P,
    p1: &P,
    x: Real,
    dh: Real,
    side: Side,
    limit: Real,
) -> Step {
    let judge = |(f, row, slope): (Real, Option<usize>, Option<Real>)| -> Option<Real> {
        row?;
        if !f.is_finite() {
            return None;
        }
        // A point that does not know the slope has no stiffness test.
        slope
            .is_none_or(|sl| 2.0 * dh.abs() * sl.abs() <= limit)
            .then_some(f)
    };
    let stage = |p: &P, x: Real| judge(p.bound_and_slope(x, side));
    // An open side at the start: the flow leaves for infinity at once, unless the other end
    // bounds it (all rows singular at the start): then the step is stiff.
    let first = p0.bound_and_slope(x, side);
    if first.1.is_none() {
        return if p1.bound(x, side).1.is_none() && pm.bound(x, side).1.is_none() {
            Step::Value(first.0 * dh.signum())
        } else {
            Step::Stiff
        };
    }
    let Some(k1) = judge(first) else {
        return Step::Stiff;
    };
    let Some(k2) = stage(pm, x + dh * k1) else {
        return Step::Stiff;
    };
    let Some(k3) = stage(pm, x + dh * k2) else {
        return Step::Stiff;
    };
    let Some(k4) = stage(p1, x + 2.0 * dh * k3) else {
        return Step::Stiff;
    };
    let v = x + dh / 3.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    if v.is_finite() {
        Step::Value(v)
    } else {
        Step::Stiff
    }
}

/// The explicit collocation step from `(p0, x)` over `h > 0`: `[x + 2 h alpha, x + 2 h beta]`
/// (RA's forward step), with the rows giving each end.
pub(crate) fn explicit_reach<P: PhasePoint>(
    p0: &P,
    x: Real,
    h: Real,
) -> (Real, Real, Option<usize>, Option<usize>) {
    let (a, ra) = p0.bound(x, Side::Lower);
    let (b, rb) = p0.bound(x, Side::Upper);
    (x + 2.0 * h * a, x + 2.0 * h * b, ra, rb)
}
