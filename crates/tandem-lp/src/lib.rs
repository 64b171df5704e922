//! # tandem-lp
//!
//! Tiny dense linear programs, solved thousands of times per plan: the reachability planner
//! (TOPP-RA) solves two or three 2-variable LPs per gridpoint, the cooperative-arms planner one
//! small LP per gridpoint.
//!
//! * [`solve_lp2`] (and [`solve_lp2_warm`], [`solve_lp2_fixed`]): minimize `c . y`,
//!   `y in R^2`, subject to two-sided rows `lo_k <= a_k . y <= hi_k` ([`Row2`]) and bounds
//!   `lo_j <= y_j <= hi_j`. Seidel's incremental algorithm, deterministic.
//! * [`solve_lp1`]: the 1-variable LP (`lo_k <= a_k t <= hi_k`, bounds).
//! * [`DenseLp`]: minimize `c . y`, `y in R^n` (n up to ~40), subject to
//!   `row_lo <= A y <= row_hi` (m up to ~200) and variable bounds ([`DenseProblem`]). A
//!   bounded-variable primal simplex in inequality form (working sets of `n` active
//!   constraints, an explicit `n x n` basis inverse), with a long-step composite phase 1,
//!   Harris's ratio test, Bland's rule against cycling, warm starts and dual values.
//!
//! Every bound may be infinite; `lo == hi` is an equality. No function allocates: the 2- and
//! 1-variable solvers work on the stack, and [`DenseLp`] is a workspace created once with the
//! largest sizes.
//!
//! ## Why these are written here
//!
//! General LP crates (for example `microlp`, used by the tests as an independent reference)
//! build a model, presolve and factorize sparse matrices for every solve: for an LP of the
//! cooperative planner's size (6 variables, 30 rows) that costs about 0.1-0.5 ms and allocates
//! (measured: `microlp` 0.3 ms against 5 us cold and 1.4 us warm here, see
//! `benches/README.md`). A planner solving one per
//! gridpoint, thousands per plan, needs microseconds; the reachability planner's 2-variable LPs
//! need well under a microsecond. Dedicated dense solvers for these sizes do that.
//!
//! ## Tolerances
//!
//! Feasibility is relative, per constraint side: a row `lo <= a . y <= hi` counts as
//! satisfied when `a . y <= hi + feas_tol * max(|a|_inf, |hi|)` (and likewise at `lo`); a
//! variable bound within `feas_tol * max(1, |bound|)`; a zero row (`a = 0`, see
//! `zero_row_tol`) when `lo <= feas_tol * max(1, |lo|)` and `hi >= -feas_tol * max(1, |hi|)`.
//! So a point exactly on a constraint, or rounded off it by a few ulps, is feasible, and
//! constraints that conflict by less than the tolerance count as touching. The defaults are
//! `feas_tol = 1e-10` for [`Lp2Settings`] and `1e-9` for [`DenseSettings`]; every tolerance is
//! a named, documented setting. The absolute floor of `feas_tol` per unit of `y` assumes
//! variables of order 1..1e4 in their units (true for `u = sddot` and `x = sdot^2`).
//!
//! ## Degenerate cases (2-variable LP)
//!
//! * Zero rows are checked once (feasible or Infeasible with that row as culprit) and
//!   otherwise ignored.
//! * Parallel and anti-parallel rows: along a line parallel to a row (sine of the angle below
//!   `parallel_tol`) the row is either satisfied everywhere or violated everywhere, so
//!   near-coincident lines never produce a spurious intersection. Equalities are two sides of
//!   one line.
//! * Constraints meeting in one point (many rows through a vertex, a feasible set that is a
//!   single point): when the exact interval along a line is empty by rounding, it is recomputed
//!   with every constraint widened by its tolerance, and the point returned lies in it.
//! * Ties (objective perpendicular to the optimal edge, or `c = 0`): the end of the edge with
//!   the lower line parameter is returned: a vertex whenever the edge has an end, and always
//!   the same answer for the same input.
//! * Unbounded problems: the state is a ray while the rows seen so far do not cut it; a final
//!   ray is reported as [`Lp2Status::Unbounded`] with a feasible point and the direction,
//!   never a huge number.
//! * Infeasible problems: the row (or bound) whose addition emptied the feasible set is the
//!   `culprit`, and `active` names two earlier constraints that, with it, have no common point.
//!
//! The dense solver's handling is described on [`DenseLp`].
//!
//! ```
//! use tandem_lp::{Lp2Settings, Lp2Status, Row2, solve_lp2};
//! let inf = f64::INFINITY;
//! // max y0 + y1  s.t.  y0 + 2 y1 <= 4,  3 y0 + y1 <= 6,  y >= 0.
//! let rows = [Row2::upper([1.0, 2.0], 4.0), Row2::upper([3.0, 1.0], 6.0)];
//! let sol = solve_lp2([-1.0, -1.0], &rows, [[0.0, inf], [0.0, inf]], &Lp2Settings::default())
//!     .unwrap();
//! assert_eq!(sol.status, Lp2Status::Optimal);
//! assert!((sol.y[0] - 1.6).abs() < 1e-12 && (sol.y[1] - 1.2).abs() < 1e-12);
//! ```
//!
//! ```
//! use tandem_lp::{DenseLp, DenseProblem, DenseSettings, DenseStatus};
//! let inf = f64::INFINITY;
//! // max 3x + 5y  s.t.  x <= 4,  2y <= 12,  3x + 2y <= 18,  x, y >= 0.
//! let mut lp = DenseLp::new(2, 3);
//! let p = DenseProblem {
//!     c: &[-3.0, -5.0],
//!     a: &[1.0, 0.0, 0.0, 2.0, 3.0, 2.0],
//!     row_lo: &[-inf, -inf, -inf],
//!     row_hi: &[4.0, 12.0, 18.0],
//!     var_lo: &[0.0, 0.0],
//!     var_hi: &[inf, inf],
//! };
//! let sol = lp.solve(&p, &DenseSettings::default()).unwrap();
//! assert_eq!(sol.status, DenseStatus::Optimal);
//! assert!((sol.objective + 36.0).abs() < 1e-12);
//! // The third row binds: one more unit of its bound is worth 1 (objective -36 -> -37).
//! assert!((sol.row_dual[2] + 1.0).abs() < 1e-12);
//! ```

/// The floating-point type of this crate. It equals `tandem_model::Real` (`f64`); it is
/// defined here so that `tandem-lp` depends on no other Tandem crate.
pub type Real = f64;

mod active;
mod dense;
mod error;
mod lp1;
mod lp2;

pub use active::{Active, Side};
pub use dense::{
    Basis, ConstraintState, DenseLp, DenseProblem, DenseSettings, DenseSolution, DenseStatus,
};
pub use error::{LpError, Result};
pub use lp1::{Lp1Solution, Row1, solve_lp1};
pub use lp2::{
    Lp2Settings, Lp2Solution, Lp2Status, Row2, solve_lp2, solve_lp2_fixed, solve_lp2_warm,
};
