//! The 1-variable LP: minimize `c * t` subject to `lo_k <= a_k * t <= hi_k` and bounds.

use crate::error::{Result, check_finite, check_not_nan};
use crate::{Active, Lp2Settings, Lp2Status, Real, Side};

/// One two-sided row `lo <= coef * t <= hi` of a 1-variable LP. `lo` may be `-inf`, `hi` may be
/// `+inf`, `lo == hi` is an equality.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row1 {
    /// The coefficient `a_k` (finite).
    pub coef: Real,
    /// Lower bound of `coef * t` (may be `-inf`).
    pub lo: Real,
    /// Upper bound of `coef * t` (may be `+inf`).
    pub hi: Real,
}

impl Row1 {
    /// `lo <= coef * t <= hi`.
    pub const fn new(coef: Real, lo: Real, hi: Real) -> Self {
        Self { coef, lo, hi }
    }
}

/// Result of [`solve_lp1`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lp1Solution {
    /// Optimal, Infeasible or Unbounded.
    pub status: Lp2Status,
    /// The minimizer (Optimal); a feasible point (Unbounded); unspecified but finite
    /// (Infeasible).
    pub t: Real,
    /// `c * t` (Optimal); `-inf` (Unbounded); `+inf` (Infeasible).
    pub objective: Real,
    /// The constraint that defines `t` (Optimal), or [`Active::None`] if `t` is free (only when
    /// `c == 0` and no constraint limits `t`).
    pub active: Active,
    /// For Infeasible: the constraint whose addition (bounds first, then rows in order) emptied
    /// the feasible interval; `None` otherwise.
    pub culprit: Option<Active>,
    /// For Unbounded: `+1` or `-1`, the direction in which `c * t` decreases without limit; `0`
    /// otherwise.
    pub ray: Real,
}

/// Minimizes `c * t` over `t` subject to `bounds[0] <= t <= bounds[1]` and the rows.
///
/// Tolerances follow [`Lp2Settings`]: a row counts as satisfied within
/// `feas_tol * max(|coef|, |bound|)`, a bound within `feas_tol * max(1, |bound|)`; rows with
/// `|coef| <= zero_row_tol` are zero rows (feasible iff `lo <= 0 <= hi` within tolerance). When
/// the constraints conflict by no more than the tolerance, the returned `t` lies in the
/// tolerance-widened interval. If `c == 0`, `t` is the lowest finite end of the feasible interval
/// (else the highest, else `0`).
///
/// # Errors
/// [`crate::LpError::InvalidValue`] for a non-finite `c` or coefficient, or a NaN bound.
pub fn solve_lp1(
    c: Real,
    rows: &[Row1],
    bounds: [Real; 2],
    settings: &Lp2Settings,
) -> Result<Lp1Solution> {
    check_finite("c", 0, 0, c)?;
    check_not_nan("bounds", 0, 0, bounds[0])?;
    check_not_nan("bounds", 0, 1, bounds[1])?;
    for (k, r) in rows.iter().enumerate() {
        check_finite("rows.coef", k, 0, r.coef)?;
        check_not_nan("rows.lo", k, 0, r.lo)?;
        check_not_nan("rows.hi", k, 0, r.hi)?;
    }
    let ft = settings.feas_tol;
    let infeasible = |culprit: Active| Lp1Solution {
        status: Lp2Status::Infeasible,
        t: 0.0,
        objective: Real::INFINITY,
        active: Active::None,
        culprit: Some(culprit),
        ray: 0.0,
    };
    let (blo, bhi) = (bounds[0], bounds[1]);
    let lower_bound = Active::Bound {
        var: 0,
        side: Side::Lower,
    };
    let upper_bound = Active::Bound {
        var: 0,
        side: Side::Upper,
    };
    if blo == Real::INFINITY || bhi == Real::NEG_INFINITY {
        return Ok(infeasible(lower_bound));
    }
    // Exact interval [tl, th] and tolerance-widened interval [rl, rh].
    let (mut tl, mut th) = (blo, bhi);
    let (mut al, mut ah) = (lower_bound, upper_bound);
    let mut rl = blo - ft * blo.abs().max(1.0);
    let mut rh = bhi + ft * bhi.abs().max(1.0);
    if rl > rh {
        return Ok(infeasible(lower_bound));
    }
    for (k, r) in rows.iter().enumerate() {
        let a = r.coef;
        let dl = ft * a.abs().max(r.lo.abs());
        let dh = ft * a.abs().max(r.hi.abs());
        if r.lo == Real::INFINITY || r.hi == Real::NEG_INFINITY || r.lo - dl > r.hi + dh {
            return Ok(infeasible(Active::Row {
                index: k,
                side: Side::Lower,
            }));
        }
        if a.abs() <= settings.zero_row_tol {
            // A zero row: `lo <= 0 <= hi` with an absolute floor of `feas_tol` (row units).
            if r.lo > ft * r.lo.abs().max(1.0) {
                return Ok(infeasible(Active::Row {
                    index: k,
                    side: Side::Lower,
                }));
            }
            if r.hi < -ft * r.hi.abs().max(1.0) {
                return Ok(infeasible(Active::Row {
                    index: k,
                    side: Side::Upper,
                }));
            }
            continue;
        }
        // t-interval of this row and which side gives which end.
        let inv = 1.0 / a;
        let (lo_t, hi_t, lo_rt, hi_rt, lo_side, hi_side) = if a > 0.0 {
            (
                r.lo * inv,
                r.hi * inv,
                (r.lo - dl) * inv,
                (r.hi + dh) * inv,
                Side::Lower,
                Side::Upper,
            )
        } else {
            (
                r.hi * inv,
                r.lo * inv,
                (r.hi + dh) * inv,
                (r.lo - dl) * inv,
                Side::Upper,
                Side::Lower,
            )
        };
        if lo_t > tl {
            tl = lo_t;
            al = Active::Row {
                index: k,
                side: lo_side,
            };
        }
        if hi_t < th {
            th = hi_t;
            ah = Active::Row {
                index: k,
                side: hi_side,
            };
        }
        if lo_rt > rl {
            rl = lo_rt;
            if rl > rh {
                return Ok(infeasible(Active::Row {
                    index: k,
                    side: lo_side,
                }));
            }
        }
        if hi_rt < rh {
            rh = hi_rt;
            if rl > rh {
                return Ok(infeasible(Active::Row {
                    index: k,
                    side: hi_side,
                }));
            }
        }
    }
    let (t, active) = if tl <= th {
        if c > 0.0 {
            if tl == Real::NEG_INFINITY {
                return Ok(unbounded(th, -1.0));
            }
            (tl, al)
        } else if c < 0.0 {
            if th == Real::INFINITY {
                return Ok(unbounded(tl, 1.0));
            }
            (th, ah)
        } else if tl > Real::NEG_INFINITY {
            (tl, al)
        } else if th < Real::INFINITY {
            (th, ah)
        } else {
            (0.0, Active::None)
        }
    } else if c < 0.0 {
        // Conflict within tolerance: stay in the widened interval, on the better side.
        if tl <= rh { (tl, al) } else { (rh, ah) }
    } else if th >= rl {
        (th, ah)
    } else {
        (rl, al)
    };
    Ok(Lp1Solution {
        status: Lp2Status::Optimal,
        t,
        objective: c * t,
        active,
        culprit: None,
        ray: 0.0,
    })
}

/// Unbounded result with a feasible base point: the finite end `other` if there is one, else 0.
fn unbounded(other: Real, ray: Real) -> Lp1Solution {
    Lp1Solution {
        status: Lp2Status::Unbounded,
        t: if other.is_finite() { other } else { 0.0 },
        objective: Real::NEG_INFINITY,
        active: Active::None,
        culprit: None,
        ray,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s() -> Lp2Settings {
        Lp2Settings::default()
    }

    #[test]
    fn simple_bounds_and_rows() {
        let rows = [Row1::new(2.0, -4.0, 6.0), Row1::new(-1.0, -2.5, 10.0)];
        let sol = solve_lp1(-1.0, &rows, [-10.0, 10.0], &s()).unwrap();
        assert_eq!(sol.status, Lp2Status::Optimal);
        assert_eq!(sol.t, 2.5);
        assert_eq!(
            sol.active,
            Active::Row {
                index: 1,
                side: Side::Lower
            }
        );
        let sol = solve_lp1(1.0, &rows, [-10.0, 10.0], &s()).unwrap();
        assert_eq!(sol.t, -2.0);
    }

    #[test]
    fn unbounded_and_infeasible() {
        let rows = [Row1::new(1.0, 1.0, Real::INFINITY)];
        let sol = solve_lp1(-1.0, &rows, [Real::NEG_INFINITY, Real::INFINITY], &s()).unwrap();
        assert_eq!(sol.status, Lp2Status::Unbounded);
        assert_eq!(sol.ray, 1.0);
        assert_eq!(sol.t, 1.0);
        let rows = [Row1::new(1.0, 1.0, 2.0), Row1::new(1.0, 3.0, 4.0)];
        let sol = solve_lp1(0.0, &rows, [-5.0, 5.0], &s()).unwrap();
        assert_eq!(sol.status, Lp2Status::Infeasible);
        assert_eq!(
            sol.culprit,
            Some(Active::Row {
                index: 1,
                side: Side::Lower
            })
        );
    }

    #[test]
    fn tight_conflict_within_tolerance_is_feasible() {
        let rows = [Row1::new(1.0, 1.0 + 1e-12, 2.0), Row1::new(3.0, 0.0, 3.0)];
        let sol = solve_lp1(1.0, &rows, [-5.0, 5.0], &s()).unwrap();
        assert_eq!(sol.status, Lp2Status::Optimal);
        assert!((sol.t - 1.0).abs() < 1e-11);
        let rows = [Row1::new(1.0, 1.0 + 1e-6, 2.0), Row1::new(3.0, 0.0, 3.0)];
        let sol = solve_lp1(1.0, &rows, [-5.0, 5.0], &s()).unwrap();
        assert_eq!(sol.status, Lp2Status::Infeasible);
    }

    #[test]
    fn zero_rows_and_bad_input() {
        let rows = [Row1::new(0.0, -1.0, 1.0)];
        let sol = solve_lp1(0.0, &rows, [2.0, 3.0], &s()).unwrap();
        assert_eq!((sol.status, sol.t), (Lp2Status::Optimal, 2.0));
        let rows = [Row1::new(0.0, 0.5, 1.0)];
        let sol = solve_lp1(0.0, &rows, [2.0, 3.0], &s()).unwrap();
        assert_eq!(sol.status, Lp2Status::Infeasible);
        let rows = [Row1::new(Real::NAN, 0.5, 1.0)];
        assert!(solve_lp1(0.0, &rows, [2.0, 3.0], &s()).is_err());
    }
}
