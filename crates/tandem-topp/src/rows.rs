//! Canonical constraint rows and the admissible path acceleration they imply.
//!
//! Every constraint contributes, at a path point, rows `lo <= a u + b x + c <= hi` with
//! `x = sdot^2` and `u = sddot` (the canonical form of docs/notation.md). A row may also depend on the path
//! speed `sdot = sqrt(x)` through a [`SpeedDependence`] (torque-speed laws, viscous friction):
//! then its middle gains `viscous * w` and its bounds become the actuator's bounds at the joint
//! speed `w = dq * sdot`. Those rows are not linear in `(u, x)`; they are exact through the
//! admissible-acceleration oracle [`PointRows::u_bounds`].

use crate::Real;
use tandem_model::Actuator;

/// One canonical row at one path point: `lo <= a u + b x + c <= hi` (either bound may be
/// infinite; `lo == hi` is an equality).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// Coefficient of `u = sddot`.
    pub a: Real,
    /// Coefficient of `x = sdot^2`.
    pub b: Real,
    /// Constant term.
    pub c: Real,
    /// Lower bound.
    pub lo: Real,
    /// Upper bound.
    pub hi: Real,
}

impl Default for Row {
    fn default() -> Self {
        Self {
            a: 0.0,
            b: 0.0,
            c: 0.0,
            lo: Real::NEG_INFINITY,
            hi: Real::INFINITY,
        }
    }
}

/// The speed-dependent part of a row: with `w = dq * sdot`, the row reads
/// `lo(w) <= a u + b x + c + viscous * w <= hi(w)`, where `(lo(w), hi(w)) =
/// actuator.torque_bounds(stall, w)` when a torque-speed law is given, else the row's static
/// bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedDependence {
    /// Joint speed per unit path speed, `q'_j(s)`.
    pub dq: Real,
    /// Viscous friction coefficient added to the row's middle (N m s/rad or N s/m).
    pub viscous: Real,
    /// The actuator whose torque-speed law gives the bounds, with its stall torque (N m or N);
    /// `None`: the row's static bounds apply.
    pub law: Option<(Actuator, Real)>,
}

impl SpeedDependence {
    /// The middle's extra term and the bounds at path speed `sdot` (>= 0), given the row's
    /// static bounds.
    #[inline]
    pub fn at(&self, sdot: Real, lo: Real, hi: Real) -> (Real, Real, Real) {
        let w = self.dq * sdot;
        let (lo, hi) = match &self.law {
            Some((actuator, stall)) => actuator.torque_bounds(*stall, w),
            None => (lo, hi),
        };
        (self.viscous * w, lo, hi)
    }
}

/// How a second-order row is imposed on a stage (toppra's discretization schemes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Discretization {
    /// The row holds at gridpoint `s_i` with `(u_i, x_i)`.
    Collocation,
    /// The row holds at `s_i` and also at `s_(i+1)` with `u_i` and `x_(i+1) = x_i + 2 Delta_i u_i`.
    Interpolation,
}

/// Whether a constraint involves the path acceleration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// Rows with `a = 0` at every point (velocity-type limits): folded into bounds on `x`.
    First,
    /// Rows involving `u`.
    Second,
}

/// Which limit binds: the constraint, its row, and for systems of several devices the device.
/// For one arm, `constraint` indexes [`crate::Problem::constraints`], `row` the row within it
/// and `device` is 0; other systems (cooperating arms) give each field their own meaning (the
/// kind of limit, the joint or force component, the arm) and name their limits themselves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RowId {
    /// Constraint index in [`crate::Problem::constraints`] (or the kind of limit).
    pub constraint: usize,
    /// Row index within that constraint (or the joint or component).
    pub row: usize,
    /// The device (arm) the limit belongs to; 0 for one arm.
    pub device: usize,
}

impl RowId {
    /// Row `row` of constraint `constraint` of a single-device problem.
    pub fn new(constraint: usize, row: usize) -> Self {
        Self {
            constraint,
            row,
            device: 0,
        }
    }
}

/// The admissible range of `u` at a point for a given `x`, with the rows that bound it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UBounds {
    /// Smallest admissible path acceleration.
    pub lo: Real,
    /// Largest admissible path acceleration.
    pub hi: Real,
    /// Row giving `lo` (None: unbounded below).
    pub lo_row: Option<RowId>,
    /// Row giving `hi` (None: unbounded above).
    pub hi_row: Option<RowId>,
}

/// Why no `u` is admissible at a point for a given `x`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Inadmissible {
    /// `x` is outside the first-order bounds (velocity-type limit `row`).
    Speed {
        /// The binding first-order row (None: `x < 0`).
        row: Option<RowId>,
    },
    /// A row with `a = 0` cannot hold, or the rows' `u` intervals do not meet (between `lo_row` and
    /// `hi_row`).
    Acceleration {
        /// The row giving the largest lower bound.
        lo_row: Option<RowId>,
        /// The row giving the smallest upper bound.
        hi_row: Option<RowId>,
    },
}

/// Tolerances of the admissibility test, relative to the magnitude of each row's terms.
pub const ROW_TOLERANCE: Real = 1e-9;

/// All rows of one path point: bounds on `x` from first-order constraints and the second-order
/// rows with their ids and optional speed dependence. Built by [`crate::Evaluator`].
#[derive(Clone, Debug, Default)]
pub struct PointRows {
    /// Path parameter of the point.
    pub s: Real,
    /// Lower bound on `x` (>= 0).
    pub x_lo: Real,
    /// Upper bound on `x` (may be infinite).
    pub x_hi: Real,
    /// First-order row giving `x_hi` (None: unbounded or set by `x >= 0`).
    pub x_hi_row: Option<RowId>,
    /// First-order row giving `x_lo`.
    pub x_lo_row: Option<RowId>,
    /// Second-order rows.
    pub rows: Vec<Row>,
    /// Their ids (same length as `rows`).
    pub ids: Vec<RowId>,
    /// Their speed dependence (same length as `rows`).
    pub speed: Vec<Option<SpeedDependence>>,
}

impl PointRows {
    /// Clears the rows and resets the `x` bounds to `[0, inf)`.
    pub fn clear(&mut self, s: Real) {
        self.s = s;
        self.x_lo = 0.0;
        self.x_hi = Real::INFINITY;
        self.x_hi_row = None;
        self.x_lo_row = None;
        self.rows.clear();
        self.ids.clear();
        self.speed.clear();
    }

    /// Intersects the `x` bounds with a first-order row `lo <= b x + c <= hi`.
    pub fn add_first_order(&mut self, row: &Row, id: RowId) {
        let (lo, hi) = first_order_interval(row);
        if hi < self.x_hi {
            self.x_hi = hi;
            self.x_hi_row = Some(id);
        }
        if lo > self.x_lo {
            self.x_lo = lo;
            self.x_lo_row = Some(id);
        }
    }

    /// Whether any row depends on the path speed.
    pub fn is_speed_dependent(&self) -> bool {
        self.speed.iter().any(Option::is_some)
    }

    /// The admissible `u` interval at squared path speed `x` (the oracle of NI and DP), or why
    /// there is none. Exact for speed-dependent rows.
    pub fn u_bounds(&self, x: Real) -> Result<UBounds, Inadmissible> {
        // Tolerances relative to each bound (an infinite upper bound must not widen the lower).
        let lo_tol = ROW_TOLERANCE * self.x_lo.abs().max(1.0);
        let hi_tol = ROW_TOLERANCE * self.x_hi.abs().max(1e-12);
        if x < self.x_lo - lo_tol || x < -lo_tol || x > self.x_hi + hi_tol {
            let row = if x > self.x_hi {
                self.x_hi_row
            } else {
                self.x_lo_row
            };
            return Err(Inadmissible::Speed { row });
        }
        let sdot = x.max(0.0).sqrt();
        u_bounds_of_rows(&self.rows, &self.ids, &self.speed, x, sdot)
    }
}

/// The `x` interval of a first-order row `lo <= b x + c <= hi` (`a` ignored).
pub fn first_order_interval(row: &Row) -> (Real, Real) {
    let (lo, hi) = (row.lo - row.c, row.hi - row.c);
    if row.b > 0.0 {
        (lo / row.b, hi / row.b)
    } else if row.b < 0.0 {
        (hi / row.b, lo / row.b)
    } else {
        let tol = ROW_TOLERANCE * row.c.abs().max(1.0);
        if lo <= tol && hi >= -tol {
            (Real::NEG_INFINITY, Real::INFINITY)
        } else {
            (Real::INFINITY, Real::NEG_INFINITY)
        }
    }
}

/// The `u` interval of a set of rows at `(x, sdot = sqrt(x))`.
pub fn u_bounds_of_rows(
    rows: &[Row],
    ids: &[RowId],
    speed: &[Option<SpeedDependence>],
    x: Real,
    sdot: Real,
) -> Result<UBounds, Inadmissible> {
    let mut out = UBounds {
        lo: Real::NEG_INFINITY,
        hi: Real::INFINITY,
        lo_row: None,
        hi_row: None,
    };
    for (k, r) in rows.iter().enumerate() {
        let (extra, lo, hi) = match &speed[k] {
            Some(sp) => sp.at(sdot, r.lo, r.hi),
            None => (0.0, r.lo, r.hi),
        };
        let rest = r.b * x + r.c + extra;
        if r.a == 0.0 {
            let tol = ROW_TOLERANCE * (r.b * x).abs().max(r.c.abs()).max(extra.abs()).max(1.0);
            if rest < lo - tol || rest > hi + tol {
                return Err(Inadmissible::Acceleration {
                    lo_row: Some(ids[k]),
                    hi_row: Some(ids[k]),
                });
            }
            continue;
        }
        let (ulo, uhi) = if r.a > 0.0 {
            ((lo - rest) / r.a, (hi - rest) / r.a)
        } else {
            ((hi - rest) / r.a, (lo - rest) / r.a)
        };
        if ulo > out.lo {
            out.lo = ulo;
            out.lo_row = Some(ids[k]);
        }
        if uhi < out.hi {
            out.hi = uhi;
            out.hi_row = Some(ids[k]);
        }
    }
    let scale = out.lo.abs().max(out.hi.abs()).max(1.0);
    if out.lo > out.hi + ROW_TOLERANCE * scale {
        return Err(Inadmissible::Acceleration {
            lo_row: out.lo_row,
            hi_row: out.hi_row,
        });
    }
    if out.lo > out.hi {
        // Within tolerance: the interval is a point.
        let mid = 0.5 * (out.lo + out.hi);
        out.lo = mid;
        out.hi = mid;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id(row: usize) -> RowId {
        RowId::new(0, row)
    }

    #[test]
    fn u_bounds_intersect_rows_of_both_signs() {
        let rows = [
            Row {
                a: 2.0,
                b: 1.0,
                c: 0.0,
                lo: -4.0,
                hi: 4.0,
            },
            Row {
                a: -1.0,
                b: 0.5,
                c: 1.0,
                lo: -1.0,
                hi: 3.0,
            },
        ];
        let speed = [None, None];
        let b = u_bounds_of_rows(&rows, &[id(0), id(1)], &speed, 2.0, 2.0f64.sqrt()).unwrap();
        // Row 0: 2u + 2 in [-4, 4] -> u in [-3, 1]; row 1: -u + 2 in [-1, 3] -> u in [-1, 3].
        assert_eq!((b.lo, b.hi), (-1.0, 1.0));
        assert_eq!((b.lo_row, b.hi_row), (Some(id(1)), Some(id(0))));
    }

    #[test]
    fn zero_a_rows_decide_admissibility_alone() {
        let rows = [Row {
            a: 0.0,
            b: 1.0,
            c: 0.0,
            lo: -1.0,
            hi: 1.0,
        }];
        assert!(u_bounds_of_rows(&rows, &[id(0)], &[None], 0.5, 0.5f64.sqrt()).is_ok());
        assert!(u_bounds_of_rows(&rows, &[id(0)], &[None], 2.0, 2.0f64.sqrt()).is_err());
    }

    #[test]
    fn an_infinite_upper_bound_does_not_widen_the_lower_one() {
        let mut p = PointRows::default();
        p.clear(0.0);
        p.add_first_order(
            &Row {
                a: 0.0,
                b: 1.0,
                c: 0.0,
                lo: 1.0,
                hi: Real::INFINITY,
            },
            id(0),
        );
        assert!(p.u_bounds(0.5).is_err());
        assert!(p.u_bounds(1.0).is_ok());
    }

    #[test]
    fn first_order_rows_become_x_bounds() {
        let mut p = PointRows::default();
        p.clear(0.3);
        p.add_first_order(
            &Row {
                a: 0.0,
                b: 4.0,
                c: 0.0,
                lo: Real::NEG_INFINITY,
                hi: 8.0,
            },
            id(0),
        );
        assert_eq!(p.x_hi, 2.0);
        assert!(p.u_bounds(2.5).is_err());
        assert!(p.u_bounds(1.5).is_ok());
    }
}
