//! [`DenseLp`]: a small dense LP solver (bounded-variable active-set primal simplex); the
//! method is described on the type.

use crate::error::{LpError, Result, check_finite, check_not_nan};
use crate::{Active, Real, Side};

/// A dense LP `min c . y  s.t. row_lo <= A y <= row_hi, var_lo <= y <= var_hi`, borrowed from
/// the caller. Sizes: `n = c.len()` variables, `m = row_lo.len()` rows.
#[derive(Clone, Copy, Debug)]
pub struct DenseProblem<'a> {
    /// Objective, length `n`, finite.
    pub c: &'a [Real],
    /// Constraint matrix, row-major, length `m * n` (`a[k * n + j]` is row `k`, column `j`),
    /// finite.
    pub a: &'a [Real],
    /// Row lower bounds, length `m`, `-inf` allowed.
    pub row_lo: &'a [Real],
    /// Row upper bounds, length `m`, `+inf` allowed.
    pub row_hi: &'a [Real],
    /// Variable lower bounds, length `n`, `-inf` allowed.
    pub var_lo: &'a [Real],
    /// Variable upper bounds, length `n`, `+inf` allowed.
    pub var_hi: &'a [Real],
}

impl DenseProblem<'_> {
    /// Number of variables `n`.
    pub fn n(&self) -> usize {
        self.c.len()
    }
    /// Number of rows `m`.
    pub fn m(&self) -> usize {
        self.row_lo.len()
    }
}

/// Tolerances and limits of [`DenseLp`].
///
/// Feasibility is judged per constraint side as in [`crate::Lp2Settings`]: a row
/// `lo <= a . y <= hi` is satisfied within `feas_tol * max(|a|_inf, |bound|)`, a variable bound
/// within `feas_tol * max(1, |bound|)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenseSettings {
    /// Relative feasibility tolerance (default `1e-9`).
    pub feas_tol: Real,
    /// Relative optimality tolerance: a working-set member may leave only if the objective
    /// decreases along its edge at a rate above `opt_tol * |c|_inf` per unit of
    /// `|step|_inf` (default `1e-9`).
    pub opt_tol: Real,
    /// Relative pivot tolerance: a constraint blocks a step only if
    /// `|a . d| > pivot_tol * |a|_inf * |d|_inf` (default `1e-9`).
    pub pivot_tol: Real,
    /// Rows with `|a|_inf <= zero_row_tol` are zero rows: feasible iff `lo <= 0 <= hi`
    /// within tolerance, and otherwise ignored (default `1e-14`, absolute).
    pub zero_row_tol: Real,
    /// Iteration limit; `0` means `50 + 10 * (n + m)` (default `0`).
    pub max_iterations: usize,
    /// Refactorize the basis inverse after this many pivots (default `32`).
    pub refactor_interval: usize,
    /// Switch to Bland's rule after this many consecutive degenerate steps (default `8`).
    pub bland_after: usize,
}

impl Default for DenseSettings {
    fn default() -> Self {
        Self {
            feas_tol: 1e-9,
            opt_tol: 1e-9,
            pivot_tol: 1e-9,
            zero_row_tol: 1e-14,
            max_iterations: 0,
            refactor_interval: 32,
            bland_after: 8,
        }
    }
}

/// Outcome of a [`DenseLp`] solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DenseStatus {
    /// An optimal vertex (or optimal point, if the optimal face has no vertex) was found.
    Optimal,
    /// No point satisfies all constraints within tolerance; `y` minimizes the sum of
    /// violations (locally) and `culprit` names the most violated constraint there.
    Infeasible,
    /// The objective decreases without limit along `ray` from the feasible point `y`.
    Unbounded,
    /// `max_iterations` was reached; `y` is the last iterate.
    IterationLimit,
    /// The basis became numerically singular and could not be recovered.
    NumericalFailure,
}

/// Whether a row or variable bound is in the final working set (active), and at which side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ConstraintState {
    /// Not in the working set (it may still be tight at a degenerate vertex).
    #[default]
    Inactive,
    /// Active at its lower bound.
    AtLower,
    /// Active at its upper bound.
    AtUpper,
    /// An equality (`lo == hi`), active.
    Equality,
}

/// A solve's result, borrowing the workspace's buffers.
#[derive(Clone, Copy, Debug)]
pub struct DenseSolution<'a> {
    /// See [`DenseStatus`].
    pub status: DenseStatus,
    /// `c . y` (Optimal, IterationLimit); `-inf` (Unbounded); `+inf` (Infeasible).
    pub objective: Real,
    /// The point, length `n`.
    pub y: &'a [Real],
    /// Row activities `A y`, length `m`.
    pub row_activity: &'a [Real],
    /// Row multipliers, length `m`: for an active row, the rate of change of the optimal
    /// objective per unit increase of its active bound (`>= 0` at a lower bound, `<= 0` at an
    /// upper bound, any sign for an equality); 0 for inactive rows. With `var_dual` they satisfy
    /// `c = A^T row_dual + var_dual`. Valid for Optimal only (zero otherwise).
    pub row_dual: &'a [Real],
    /// Variable-bound multipliers, length `n`, same convention as `row_dual`.
    pub var_dual: &'a [Real],
    /// Which rows are active at the end (the working set), length `m`.
    pub row_state: &'a [ConstraintState],
    /// Which variable bounds are active at the end, length `n`.
    pub var_state: &'a [ConstraintState],
    /// Unbounded: a direction (length `n`) with `c . ray < 0` along which `y` stays feasible;
    /// zeros otherwise.
    pub ray: &'a [Real],
    /// Infeasible: the most violated constraint at `y`; `None` otherwise.
    pub culprit: Option<Active>,
    /// Simplex iterations (pivots and bound flips) taken.
    pub iterations: usize,
    /// How many of them were spent in phase 1 (reaching feasibility).
    pub phase1_iterations: usize,
    /// Whether the solve started from a previous working set.
    pub warm_started: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum MSide {
    Lower,
    Upper,
    Equal,
    /// A variable held at `target` without an active bound (not a constraint).
    Pin,
}

/// A working-set member: constraint `con` (`0..m` rows, `m..m+n` variable bounds; for a pin,
/// `m + j` names the variable).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Member {
    con: usize,
    side: MSide,
    target: Real,
}

/// A working set saved from a [`DenseLp`], to warm-start a later solve of a problem of the same
/// size (see [`DenseLp::basis`], [`DenseLp::set_basis`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Basis {
    members: Vec<Member>,
    n: usize,
    m: usize,
}

impl Basis {
    /// `true` if it holds a working set.
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }
    /// The problem size `(n, m)` it was made for.
    pub fn dims(&self) -> (usize, usize) {
        (self.n, self.m)
    }
}

const NONE: usize = usize::MAX;

/// Reusable workspace of the dense LP solver: create once with the largest sizes, then solve any
/// number of problems ([`DenseProblem`]) up to those sizes without allocating.
///
/// Problem: minimize `c . y`, `y in R^n`, subject to `row_lo <= A y <= row_hi` (m rows) and
/// `var_lo <= y <= var_hi`, every bound possibly infinite, `lo == hi` an equality.
///
/// Method: the primal simplex method in "inequality form", which suits `m >> n`. A vertex is
/// described by a working set of `n` linearly independent active constraints (rows or variable
/// bounds, each at one side); the `n x n` matrix `B` of their normals is kept as an explicit
/// inverse, updated by a rank-one pivot per iteration (`O(n^2)`; the ratio test costs
/// `O(m n)`) and refactorized from scratch (Gauss-Jordan with partial pivoting on the row-scaled
/// `B`) every `refactor_interval` pivots and whenever the residual of `B y = beta` grows.
/// Variables without an active bound enter the working set as *pins* (`y_j` held at its current
/// value), which leave as soon as the objective allows; an optimum on a face without a vertex
/// may keep a pin (its multiplier is then zero).
///
/// * Pricing: multipliers `lambda = B^-T cost`; a member whose multiplier has the wrong sign
///   leaves, the one with the largest objective decrease per unit of step (`|lambda_i|` over
///   the infinity norm of its edge direction, a normalized Dantzig rule). Equalities never
///   leave.
/// * Ratio test: Harris's two passes (the longest step allowed by the tolerance-widened bounds,
///   then the largest normalized pivot among the constraints that block within it), so that
///   tiny pivots are avoided and degenerate vertices (many rows through one point, duplicated
///   rows) are passed robustly. A two-sided constraint leaving one bound may flip to its other
///   bound. After `bland_after` consecutive degenerate steps, Bland's smallest-index rule is
///   used for both choices until a step makes progress, so the method cannot cycle.
/// * Phase 1 minimizes the sum of violations (a composite, big-M-free objective rebuilt from
///   the currently violated constraints) with a long step: along the chosen edge it passes
///   the breakpoints where violated constraints become satisfied (or satisfied ones become
///   violated on their other side) while the sum still decreases, and the constraint at the
///   last breakpoint enters. Phase 2 keeps every constraint satisfied (within tolerance).
///   Phase 1 ending with violations left is [`DenseStatus::Infeasible`].
/// * Cold start ([`DenseLp::solve`]): of the box point nearest the origin (free variables
///   pinned at 0) and the box optimum, the one with the smaller sum of row violations.
///   Warm start ([`DenseLp::solve_warm`]): the working set of the previous solve (or one set
///   with [`DenseLp::set_basis`]), re-targeted to the new bounds and refactorized; if it is
///   singular for the new data, the cold start. Consecutive, slightly different problems then
///   need about 0-1 pivots instead of 7-17 (see `benches/README.md`).
/// * Before declaring the answer, the point is recomputed from the inverse and re-checked.
///
/// Internally, constraints are numbered uniformly: `0..m` are the rows, `m..m+n` the variable
/// bounds.
#[derive(Clone, Debug)]
pub struct DenseLp {
    n_cap: usize,
    m_cap: usize,
    n: usize,
    m: usize,
    /// Basis inverse, column-major: `binv[i * n + r]` = row r of column i.
    binv: Vec<Real>,
    /// Gauss-Jordan scratch, `n x 2n`.
    scratch: Vec<Real>,
    basis: Basis,
    /// Per constraint (`m + n`): position in the working set or NONE.
    pos_of: Vec<usize>,
    /// Per constraint: bounds, tolerance-widened bounds, infinity norm of the normal (0 marks a
    /// zero row, which is ignored).
    lo: Vec<Real>,
    hi: Vec<Real>,
    lo_t: Vec<Real>,
    hi_t: Vec<Real>,
    norm: Vec<Real>,
    /// Per constraint: value `g . y` (so `act[m..]` is `y`) and rate `g . d` along the step
    /// (`ad[m..]` is `d`).
    act: Vec<Real>,
    ad: Vec<Real>,
    /// Per working-set position: multipliers, pivot row `u = g^T B^-1`, objective in use.
    lam: Vec<Real>,
    u: Vec<Real>,
    cost: Vec<Real>,
    /// Ratio-test scratch per constraint: exact step (INFINITY if not blocking) and pivot size.
    theta: Vec<Real>,
    piv: Vec<Real>,
    /// Phase-1 breakpoints `(step, constraint, side, slope increase)`.
    breaks: Vec<(Real, usize, MSide, Real)>,
    row_dual: Vec<Real>,
    var_dual: Vec<Real>,
    row_state: Vec<ConstraintState>,
    var_state: Vec<ConstraintState>,
    ray: Vec<Real>,
}

enum Ratio {
    /// Constraint `con` enters at `side` after step `alpha`.
    Enter {
        con: usize,
        side: MSide,
        alpha: Real,
    },
    /// The leaving member moves to its other bound after step `alpha`.
    Flip { alpha: Real },
    /// Nothing blocks.
    Unblocked,
}

impl DenseLp {
    /// A workspace for problems with up to `max_vars` variables and `max_rows` rows.
    pub fn new(max_vars: usize, max_rows: usize) -> Self {
        let (n, m) = (max_vars, max_rows);
        let t = m + n;
        Self {
            n_cap: n,
            m_cap: m,
            n: 0,
            m: 0,
            binv: vec![0.0; n * n],
            scratch: vec![0.0; 2 * n * n],
            basis: Basis {
                members: Vec::with_capacity(n),
                n: 0,
                m: 0,
            },
            pos_of: vec![NONE; t],
            lo: vec![0.0; t],
            hi: vec![0.0; t],
            lo_t: vec![0.0; t],
            hi_t: vec![0.0; t],
            norm: vec![0.0; t],
            act: vec![0.0; t],
            ad: vec![0.0; t],
            lam: vec![0.0; n],
            u: vec![0.0; n],
            cost: vec![0.0; n],
            theta: vec![0.0; t],
            piv: vec![0.0; t],
            breaks: Vec::with_capacity(2 * t),
            row_dual: vec![0.0; m],
            var_dual: vec![0.0; n],
            row_state: vec![ConstraintState::Inactive; m],
            var_state: vec![ConstraintState::Inactive; n],
            ray: vec![0.0; n],
        }
    }

    /// Capacity `(max_vars, max_rows)`.
    pub fn capacity(&self) -> (usize, usize) {
        (self.n_cap, self.m_cap)
    }

    /// The working set left by the last solve (empty before the first).
    pub fn basis(&self) -> &Basis {
        &self.basis
    }

    /// Replaces the stored working set (used by the next [`DenseLp::solve_warm`]). Does not
    /// allocate when `basis` fits the capacity.
    ///
    /// # Errors
    /// [`LpError::Capacity`] if the basis was made for a larger problem.
    pub fn set_basis(&mut self, basis: &Basis) -> Result<()> {
        self.check_capacity(basis.n, basis.m)?;
        self.basis.members.clear();
        self.basis.members.extend_from_slice(&basis.members);
        self.basis.n = basis.n;
        self.basis.m = basis.m;
        Ok(())
    }

    /// Solves from the box optimum (cold start).
    ///
    /// # Errors
    /// [`LpError::Dimension`] for inconsistent lengths, [`LpError::Capacity`] if the problem is
    /// larger than the workspace, [`LpError::InvalidValue`] for NaN or infinite data (other than
    /// infinite bounds).
    pub fn solve(&mut self, p: &DenseProblem, st: &DenseSettings) -> Result<DenseSolution<'_>> {
        self.solve_impl(p, st, false)
    }

    /// Solves starting from the stored working set (the last solve's, or [`DenseLp::set_basis`])
    /// if it was made for a problem of the same size and is nonsingular for the new data;
    /// otherwise as [`DenseLp::solve`].
    ///
    /// # Errors
    /// As [`DenseLp::solve`].
    pub fn solve_warm(
        &mut self,
        p: &DenseProblem,
        st: &DenseSettings,
    ) -> Result<DenseSolution<'_>> {
        self.solve_impl(p, st, true)
    }

    fn check_capacity(&self, n: usize, m: usize) -> Result<()> {
        if n > self.n_cap {
            return Err(LpError::Capacity {
                what: "variables",
                got: n,
                capacity: self.n_cap,
            });
        }
        if m > self.m_cap {
            return Err(LpError::Capacity {
                what: "rows",
                got: m,
                capacity: self.m_cap,
            });
        }
        Ok(())
    }

    fn validate(&self, p: &DenseProblem) -> Result<()> {
        let (n, m) = (p.n(), p.m());
        self.check_capacity(n, m)?;
        let dims = [
            ("a", p.a.len(), m * n),
            ("row_hi", p.row_hi.len(), m),
            ("var_lo", p.var_lo.len(), n),
            ("var_hi", p.var_hi.len(), n),
        ];
        for (field, got, expected) in dims {
            if got != expected {
                return Err(LpError::Dimension {
                    field,
                    got,
                    expected,
                });
            }
        }
        for (j, &v) in p.c.iter().enumerate() {
            check_finite("c", j, 0, v)?;
        }
        if !p.a.iter().all(|v| v.is_finite()) {
            for (i, &v) in p.a.iter().enumerate() {
                check_finite("a", i / n, i % n, v)?;
            }
        }
        for k in 0..m {
            check_not_nan("row_lo", k, 0, p.row_lo[k])?;
            check_not_nan("row_hi", k, 0, p.row_hi[k])?;
        }
        for j in 0..n {
            check_not_nan("var_lo", j, 0, p.var_lo[j])?;
            check_not_nan("var_hi", j, 0, p.var_hi[j])?;
        }
        Ok(())
    }

    /// `g_con . v` for a vector `v` of length n.
    #[inline(always)]
    fn dot_con(&self, p: &DenseProblem, con: usize, v: &[Real]) -> Real {
        let n = self.n;
        if con < self.m {
            dot(&p.a[con * n..con * n + n], &v[..n])
        } else {
            v[con - self.m]
        }
    }

    fn solve_impl(
        &mut self,
        p: &DenseProblem,
        st: &DenseSettings,
        warm: bool,
    ) -> Result<DenseSolution<'_>> {
        self.validate(p)?;
        let (n, m) = (p.n(), p.m());
        self.n = n;
        self.m = m;
        let max_iter = if st.max_iterations == 0 {
            50 + 10 * (n + m)
        } else {
            st.max_iterations
        };
        self.ray[..n].fill(0.0);
        self.row_dual[..m].fill(0.0);
        self.var_dual[..n].fill(0.0);
        if let Some(c) = self.setup(p, st) {
            self.cold_start(p);
            return Ok(self.finish(p, DenseStatus::Infeasible, Some(c), [0, 0], false));
        }
        let warm_ok = warm && self.try_warm_start(p);
        if !warm_ok {
            self.cold_start(p);
        }
        let (mut status, mut iters) = self.iterate(p, st, max_iter);
        if status == DenseStatus::NumericalFailure {
            // One retry from scratch.
            self.cold_start(p);
            let (s2, i2) = self.iterate(p, st, max_iter.saturating_sub(iters[0]).max(1));
            status = s2;
            iters = [iters[0] + i2[0], iters[1] + i2[1]];
        }
        let culprit = if status == DenseStatus::Infeasible {
            self.most_violated()
        } else {
            None
        };
        Ok(self.finish(p, status, culprit, iters, warm_ok))
    }

    /// Fills the per-constraint arrays; detects data that is infeasible by itself (crossed
    /// bounds, violated zero rows).
    fn setup(&mut self, p: &DenseProblem, st: &DenseSettings) -> Option<Active> {
        let (n, m) = (self.n, self.m);
        let ft = st.feas_tol;
        for k in 0..m {
            let row = &p.a[k * n..k * n + n];
            let norm = row.iter().fold(0.0, |acc: Real, x| acc.max(x.abs()));
            let (lo, hi) = (p.row_lo[k], p.row_hi[k]);
            let zero = norm <= st.zero_row_tol;
            // A zero row is judged with an absolute floor of `feas_tol` (row units).
            let scale = if zero { 1.0 } else { norm };
            let lo_t = lo - ft * scale.max(lo.abs());
            let hi_t = hi + ft * scale.max(hi.abs());
            if lo == Real::INFINITY || hi == Real::NEG_INFINITY || lo_t > hi_t {
                return Some(Active::Row {
                    index: k,
                    side: Side::Lower,
                });
            }
            if zero {
                if lo_t > 0.0 {
                    return Some(Active::Row {
                        index: k,
                        side: Side::Lower,
                    });
                }
                if hi_t < 0.0 {
                    return Some(Active::Row {
                        index: k,
                        side: Side::Upper,
                    });
                }
            }
            self.lo[k] = lo;
            self.hi[k] = hi;
            self.lo_t[k] = lo_t;
            self.hi_t[k] = hi_t;
            self.norm[k] = if zero { 0.0 } else { norm };
        }
        for j in 0..n {
            let (lo, hi) = (p.var_lo[j], p.var_hi[j]);
            let lo_t = lo - ft * lo.abs().max(1.0);
            let hi_t = hi + ft * hi.abs().max(1.0);
            if lo == Real::INFINITY || hi == Real::NEG_INFINITY || lo_t > hi_t {
                return Some(Active::Bound {
                    var: j,
                    side: Side::Lower,
                });
            }
            self.lo[m + j] = lo;
            self.hi[m + j] = hi;
            self.lo_t[m + j] = lo_t;
            self.hi_t[m + j] = hi_t;
            self.norm[m + j] = 1.0;
        }
        None
    }

    /// Working set = one bound or pin per variable. Two candidates are compared by their sum
    /// of relative row violations and the smaller one is taken (ties: the first): the point of
    /// the box nearest to the origin (free coordinates pinned), and the optimum of the box
    /// (a vertex where the box is closed in the improving directions).
    fn cold_start(&mut self, p: &DenseProblem) {
        if !self.start_candidate(p, true) {
            return; // the box optimum is the origin-nearest point
        }
        let v_box = self.violation_sum();
        self.start_candidate(p, false);
        if self.violation_sum() > v_box {
            self.start_candidate(p, true);
        }
    }

    /// Sets up one cold-start candidate; returns whether it differs from the origin-nearest one.
    fn start_candidate(&mut self, p: &DenseProblem, box_optimum: bool) -> bool {
        let (n, m) = (self.n, self.m);
        self.basis.members.clear();
        self.pos_of[..m + n].fill(NONE);
        let mut differs = false;
        for j in 0..n {
            let (lo, hi, cj) = (p.var_lo[j], p.var_hi[j], p.c[j]);
            let (side, target) = if lo == hi {
                (MSide::Equal, lo)
            } else if box_optimum && cj > 0.0 && lo > Real::NEG_INFINITY && lo < 0.0 {
                differs = true;
                (MSide::Lower, lo)
            } else if box_optimum && cj < 0.0 && hi < Real::INFINITY && hi > 0.0 {
                differs = true;
                (MSide::Upper, hi)
            } else if lo > 0.0 {
                (MSide::Lower, lo)
            } else if hi < 0.0 {
                (MSide::Upper, hi)
            } else {
                (MSide::Pin, 0.0)
            };
            self.basis.members.push(Member {
                con: m + j,
                side,
                target,
            });
            self.pos_of[m + j] = j;
        }
        self.binv[..n * n].fill(0.0);
        for j in 0..n {
            self.binv[j * n + j] = 1.0;
        }
        self.basis.n = n;
        self.basis.m = m;
        self.compute_point(p);
        differs
    }

    /// Sum of row violations, each relative to its row's scale.
    fn violation_sum(&self) -> Real {
        let mut sum = 0.0;
        for k in 0..self.m {
            let v = self.act[k];
            if self.norm[k] == 0.0 {
                continue;
            }
            if v < self.lo_t[k] {
                sum += (self.lo[k] - v) / self.norm[k];
            } else if v > self.hi_t[k] {
                sum += (v - self.hi[k]) / self.norm[k];
            }
        }
        sum
    }

    /// Re-targets the stored working set to the new data and factorizes it.
    fn try_warm_start(&mut self, p: &DenseProblem) -> bool {
        let (n, m) = (self.n, self.m);
        if self.basis.n != n || self.basis.m != m || self.basis.members.len() != n {
            return false;
        }
        self.pos_of[..m + n].fill(NONE);
        for i in 0..n {
            let mem = self.basis.members[i];
            if mem.con >= m + n || self.pos_of[mem.con] != NONE {
                return false;
            }
            let (lo, hi) = (self.lo[mem.con], self.hi[mem.con]);
            let new = if mem.side == MSide::Pin {
                if mem.con < m || !mem.target.is_finite() {
                    return false;
                }
                mem
            } else if self.norm[mem.con] == 0.0 {
                return false;
            } else if lo == hi {
                Member {
                    side: MSide::Equal,
                    target: lo,
                    ..mem
                }
            } else {
                let want_upper = mem.side == MSide::Upper;
                if (want_upper || lo == Real::NEG_INFINITY) && hi < Real::INFINITY {
                    Member {
                        side: MSide::Upper,
                        target: hi,
                        ..mem
                    }
                } else if lo > Real::NEG_INFINITY {
                    Member {
                        side: MSide::Lower,
                        target: lo,
                        ..mem
                    }
                } else {
                    return false;
                }
            };
            self.basis.members[i] = new;
            self.pos_of[mem.con] = i;
        }
        if !self.refactor(p) {
            return false;
        }
        self.compute_point(p);
        true
    }

    /// Recomputes the basis inverse from the working set by Gauss-Jordan elimination with
    /// partial pivoting on the row-scaled matrix. `false` if it is singular.
    fn refactor(&mut self, p: &DenseProblem) -> bool {
        let (n, m) = (self.n, self.m);
        let w = 2 * n;
        for i in 0..n {
            let con = self.basis.members[i].con;
            let row = &mut self.scratch[i * w..i * w + w];
            row.fill(0.0);
            if con < m {
                let inv = 1.0 / self.norm[con];
                for (dst, src) in row[..n].iter_mut().zip(&p.a[con * n..con * n + n]) {
                    *dst = src * inv;
                }
            } else {
                row[con - m] = 1.0;
            }
            row[n + i] = 1.0;
        }
        for col in 0..n {
            let mut piv_row = col;
            let mut piv_abs = 0.0;
            for r in col..n {
                let v = self.scratch[r * w + col].abs();
                if v > piv_abs {
                    piv_abs = v;
                    piv_row = r;
                }
            }
            if piv_abs <= 1e-12 {
                return false;
            }
            if piv_row != col {
                for j in 0..w {
                    self.scratch.swap(piv_row * w + j, col * w + j);
                }
            }
            let inv = 1.0 / self.scratch[col * w + col];
            for j in 0..w {
                self.scratch[col * w + j] *= inv;
            }
            for r in 0..n {
                if r == col {
                    continue;
                }
                let f = self.scratch[r * w + col];
                if f != 0.0 {
                    for j in 0..w {
                        let x = self.scratch[col * w + j];
                        self.scratch[r * w + j] -= f * x;
                    }
                }
            }
        }
        for i in 0..n {
            let inv = 1.0 / self.norm[self.basis.members[i].con];
            for r in 0..n {
                self.binv[i * n + r] = self.scratch[r * w + n + i] * inv;
            }
        }
        true
    }

    /// `y = B^-1 beta`, `act = (A y, y)`.
    fn compute_point(&mut self, p: &DenseProblem) {
        let (n, m) = (self.n, self.m);
        let (rows, y) = self.act.split_at_mut(m);
        let y = &mut y[..n];
        y.fill(0.0);
        for i in 0..n {
            let t = self.basis.members[i].target;
            if t != 0.0 {
                let col = &self.binv[i * n..i * n + n];
                for (yr, cr) in y.iter_mut().zip(col) {
                    *yr += cr * t;
                }
            }
        }
        for (k, v) in rows.iter_mut().enumerate() {
            *v = dot(&p.a[k * n..k * n + n], y);
        }
    }

    /// Recomputes the point from the current inverse; refactorizes if `B y = beta` is no
    /// longer met to near machine precision. `false` if the basis is singular.
    fn refresh(&mut self, p: &DenseProblem) -> bool {
        self.compute_point(p);
        let (n, m) = (self.n, self.m);
        let y = &self.act[m..m + n];
        let yinf = y.iter().fold(0.0, |a: Real, x| a.max(x.abs()));
        let mut worst: Real = 0.0;
        for i in 0..n {
            let mem = self.basis.members[i];
            let v = self.dot_con(p, mem.con, y);
            let scale = self.norm[mem.con] * (1.0 + yinf) + mem.target.abs();
            worst = worst.max((v - mem.target).abs() / scale);
        }
        if worst > 1e-11 {
            if !self.refactor(p) {
                return false;
            }
            self.compute_point(p);
        }
        true
    }

    /// Phase-1 cost (gradient of the sum of violations) if anything is violated, else `c`.
    /// Returns the number of violated constraints.
    fn build_cost(&mut self, p: &DenseProblem) -> usize {
        let (n, m) = (self.n, self.m);
        self.cost[..n].fill(0.0);
        let mut count = 0;
        for k in 0..m + n {
            if self.norm[k] == 0.0
                || (self.pos_of[k] != NONE && self.basis.members[self.pos_of[k]].side != MSide::Pin)
            {
                continue;
            }
            let v = self.act[k];
            let sgn = if v < self.lo_t[k] {
                -1.0
            } else if v > self.hi_t[k] {
                1.0
            } else {
                continue;
            };
            count += 1;
            if k < m {
                for (cj, aj) in self.cost[..n].iter_mut().zip(&p.a[k * n..k * n + n]) {
                    *cj += sgn * aj;
                }
            } else {
                self.cost[k - m] += sgn;
            }
        }
        if count == 0 {
            self.cost[..n].copy_from_slice(p.c);
        }
        count
    }

    /// Computes the multipliers of `cost` and picks the leaving member and the direction sign.
    fn price(&mut self, st: &DenseSettings, bland: bool) -> Option<(usize, Real)> {
        let n = self.n;
        let cnorm = self.cost[..n].iter().fold(0.0, |a: Real, x| a.max(x.abs()));
        let mut best = None;
        let mut best_score = 0.0;
        let mut best_con = usize::MAX;
        for i in 0..n {
            let col = &self.binv[i * n..i * n + n];
            let lam = dot(&self.cost[..n], col);
            self.lam[i] = lam;
            let mem = self.basis.members[i];
            if mem.side == MSide::Equal {
                continue;
            }
            let colinf = col.iter().fold(0.0, |a: Real, x| a.max(x.abs()));
            let tol = st.opt_tol * cnorm * colinf;
            let sign = match mem.side {
                MSide::Lower if lam < -tol => 1.0,
                MSide::Upper if lam > tol => -1.0,
                MSide::Pin if lam > tol => -1.0,
                MSide::Pin if lam < -tol => 1.0,
                _ => continue,
            };
            if bland {
                if mem.con < best_con {
                    best_con = mem.con;
                    best = Some((i, sign));
                }
            } else {
                let score = lam.abs() / colinf;
                if score > best_score {
                    best_score = score;
                    best = Some((i, sign));
                }
            }
        }
        best
    }

    /// Ratio test along `d` (rates in `ad`) for the leaving member `leave`; `slope` is the
    /// directional derivative of the phase-1 objective (`None` in phase 2).
    fn ratio_test(
        &mut self,
        st: &DenseSettings,
        leave: usize,
        bland: bool,
        slope: Option<Real>,
    ) -> Ratio {
        let (n, m) = (self.n, self.m);
        let t = m + n;
        let dinf = self.ad[m..t].iter().fold(0.0, |a: Real, x| a.max(x.abs()));
        let leave_con = self.basis.members[leave].con;
        let phase1 = slope.is_some();
        self.breaks.clear();
        // Pass 1: every candidate's exact step and pivot size; the longest step allowed by the
        // widened bounds of the satisfied constraints (Harris), or the shortest exact one
        // (Bland). In phase 1 violated constraints give breakpoints instead of blocks.
        let mut amax = Real::INFINITY;
        for con in 0..t {
            self.theta[con] = Real::INFINITY;
            let nrm = self.norm[con];
            if nrm == 0.0 || (self.pos_of[con] != NONE && con != leave_con) {
                continue;
            }
            let r = self.ad[con];
            if r.abs() <= st.pivot_tol * nrm * dinf {
                continue;
            }
            let v = self.act[con];
            let (lo, hi) = (self.lo[con], self.hi[con]);
            let eq = lo == hi;
            let side_lo = if eq { MSide::Equal } else { MSide::Lower };
            let side_hi = if eq { MSide::Equal } else { MSide::Upper };
            self.piv[con] = r.abs() / nrm;
            let below = v < self.lo_t[con];
            let above = v > self.hi_t[con];
            let (th, thr, side) = if r > 0.0 {
                if below {
                    let t1 = (lo - v) / r;
                    if phase1 {
                        self.breaks.push((t1, con, side_lo, r));
                        if hi < Real::INFINITY {
                            self.breaks.push(((hi - v) / r, con, side_hi, r));
                        }
                        continue;
                    }
                    (t1, t1, side_lo)
                } else if above || hi == Real::INFINITY {
                    continue;
                } else {
                    (((hi - v) / r).max(0.0), (self.hi_t[con] - v) / r, side_hi)
                }
            } else if above {
                let t1 = (hi - v) / r;
                if phase1 {
                    self.breaks.push((t1, con, side_hi, -r));
                    if lo > Real::NEG_INFINITY {
                        self.breaks.push(((lo - v) / r, con, side_lo, -r));
                    }
                    continue;
                }
                (t1, t1, side_hi)
            } else if below || lo == Real::NEG_INFINITY {
                continue;
            } else {
                (((lo - v) / r).max(0.0), (self.lo_t[con] - v) / r, side_lo)
            };
            self.theta[con] = th;
            // Remember the side in the sign of piv: positive = upper/equal-from-below.
            if side == MSide::Lower || (side == MSide::Equal && r < 0.0) {
                self.piv[con] = -self.piv[con];
            }
            amax = amax.min(if bland { th } else { thr });
        }
        // Phase 1 long step: pass breakpoints (violated constraints becoming satisfied, or
        // satisfied ones becoming violated on their other side), nearest first, while the sum
        // of violations still decreases.
        if let Some(mut s) = slope {
            let stop = -st.opt_tol * s.abs();
            let mut last = None;
            loop {
                // The nearest remaining breakpoint (ties: smallest constraint index).
                let mut best = NONE;
                for (i, b) in self.breaks.iter().enumerate() {
                    if b.0 <= amax
                        && (best == NONE
                            || b.0 < self.breaks[best].0
                            || (b.0 == self.breaks[best].0 && b.1 < self.breaks[best].1))
                    {
                        best = i;
                    }
                }
                if best == NONE {
                    break;
                }
                let (tb, con, side, inc) = self.breaks.swap_remove(best);
                s += inc;
                if s >= stop {
                    return Ratio::Enter {
                        con,
                        side,
                        alpha: tb.max(0.0),
                    };
                }
                last = Some((tb, con, side));
            }
            // Only rounding (or rates below the pivot tolerance) can leave the slope negative
            // past the last breakpoint: stop there if nothing else blocks.
            if let (true, Some((tb, con, side))) = (amax == Real::INFINITY, last) {
                return Ratio::Enter {
                    con,
                    side,
                    alpha: tb.max(0.0),
                };
            }
        }
        if amax == Real::INFINITY {
            return Ratio::Unblocked;
        }
        // Pass 2: among the constraints that block within amax, the largest pivot (Harris) or
        // the smallest index (Bland).
        let limit = if bland {
            amax + 1e-12 * (1.0 + amax)
        } else {
            amax
        };
        let mut chosen = NONE;
        let mut best_piv = -1.0;
        for con in 0..t {
            let th = self.theta[con];
            if th > limit {
                continue;
            }
            let pv = self.piv[con].abs();
            if bland {
                chosen = con;
                break;
            }
            if pv > best_piv {
                best_piv = pv;
                chosen = con;
            }
        }
        if chosen == NONE {
            return Ratio::Unblocked;
        }
        let alpha = self.theta[chosen];
        let (lo, hi) = (self.lo[chosen], self.hi[chosen]);
        let side = if lo == hi {
            MSide::Equal
        } else if self.piv[chosen] < 0.0 {
            MSide::Lower
        } else {
            MSide::Upper
        };
        if chosen == leave_con && self.basis.members[leave].side != MSide::Pin {
            Ratio::Flip { alpha }
        } else {
            Ratio::Enter {
                con: chosen,
                side,
                alpha,
            }
        }
    }

    /// Replaces working-set member `leave` by constraint `con` at `side` (rank-one update of
    /// the inverse).
    fn pivot(&mut self, p: &DenseProblem, leave: usize, con: usize, side: MSide) {
        let (n, m) = (self.n, self.m);
        for k in 0..n {
            self.u[k] = if con < m {
                dot(&p.a[con * n..con * n + n], &self.binv[k * n..k * n + n])
            } else {
                self.binv[k * n + (con - m)]
            };
        }
        let inv = 1.0 / self.u[leave];
        for r in 0..n {
            self.binv[leave * n + r] *= inv;
        }
        for k in 0..n {
            let f = self.u[k];
            if k == leave || f == 0.0 {
                continue;
            }
            for r in 0..n {
                let x = self.binv[leave * n + r];
                self.binv[k * n + r] -= f * x;
            }
        }
        let target = if side == MSide::Upper {
            self.hi[con]
        } else {
            self.lo[con]
        };
        let old = self.basis.members[leave].con;
        self.pos_of[old] = NONE;
        self.basis.members[leave] = Member { con, side, target };
        self.pos_of[con] = leave;
        self.act[con] = target;
    }

    /// The simplex loop. Returns the status and the number of iterations `[all, phase 1]`.
    fn iterate(
        &mut self,
        p: &DenseProblem,
        st: &DenseSettings,
        max_iter: usize,
    ) -> (DenseStatus, [usize; 2]) {
        let (n, m) = (self.n, self.m);
        let mut iters = 0;
        let mut iters1 = 0;
        let mut since_refactor = 0;
        let mut degenerate = 0;
        let mut fresh = true;
        // Once feasible, the ratio test keeps the iterates feasible: phase 2 until the next
        // recomputation of the point.
        let mut phase2 = false;
        loop {
            let bland = degenerate >= st.bland_after;
            let phase1 = if phase2 {
                false
            } else {
                let v = self.build_cost(p) > 0;
                phase2 = !v;
                v
            };
            let Some((leave, sign)) = self.price(st, bland) else {
                if !fresh {
                    if !self.refresh(p) {
                        return (DenseStatus::NumericalFailure, [iters, iters1]);
                    }
                    fresh = true;
                    phase2 = false;
                    continue;
                }
                let status = if phase1 {
                    DenseStatus::Infeasible
                } else {
                    DenseStatus::Optimal
                };
                return (status, [iters, iters1]);
            };
            if iters >= max_iter {
                return (DenseStatus::IterationLimit, [iters, iters1]);
            }
            {
                let (rows, d) = self.ad.split_at_mut(m);
                let d = &mut d[..n];
                for (r, dr) in d.iter_mut().enumerate() {
                    *dr = sign * self.binv[leave * n + r];
                }
                for (k, v) in rows.iter_mut().enumerate() {
                    *v = if self.norm[k] == 0.0 {
                        0.0
                    } else {
                        dot(&p.a[k * n..k * n + n], d)
                    };
                }
            }
            let slope = phase1.then(|| sign * self.lam[leave]);
            let alpha = match self.ratio_test(st, leave, bland, slope) {
                Ratio::Unblocked => {
                    if !fresh {
                        if !self.refresh(p) {
                            return (DenseStatus::NumericalFailure, [iters, iters1]);
                        }
                        fresh = true;
                        phase2 = false;
                        continue;
                    }
                    if phase1 {
                        return (DenseStatus::NumericalFailure, [iters, iters1]);
                    }
                    self.ray[..n].copy_from_slice(&self.ad[m..m + n]);
                    return (DenseStatus::Unbounded, [iters, iters1]);
                }
                Ratio::Flip { alpha } => {
                    self.step(alpha);
                    let mem = self.basis.members[leave];
                    let (lo, hi) = (self.lo[mem.con], self.hi[mem.con]);
                    self.basis.members[leave] = if mem.side == MSide::Lower {
                        Member {
                            side: MSide::Upper,
                            target: hi,
                            ..mem
                        }
                    } else {
                        Member {
                            side: MSide::Lower,
                            target: lo,
                            ..mem
                        }
                    };
                    self.act[mem.con] = self.basis.members[leave].target;
                    alpha
                }
                Ratio::Enter { con, side, alpha } => {
                    self.step(alpha);
                    self.pivot(p, leave, con, side);
                    alpha
                }
            };
            iters += 1;
            if phase1 {
                iters1 += 1;
            }
            since_refactor += 1;
            fresh = false;
            let dinf = self.ad[m..m + n]
                .iter()
                .fold(0.0, |a: Real, x| a.max(x.abs()));
            let yinf = self.act[m..m + n]
                .iter()
                .fold(0.0, |a: Real, x| a.max(x.abs()));
            if alpha * dinf <= 1e-12 * (1.0 + yinf) {
                degenerate += 1;
            } else {
                degenerate = 0;
            }
            if since_refactor >= st.refactor_interval.max(1) {
                if !self.refactor(p) {
                    return (DenseStatus::NumericalFailure, [iters, iters1]);
                }
                self.compute_point(p);
                since_refactor = 0;
                fresh = true;
                phase2 = false;
            }
        }
    }

    /// `y += alpha d`, `act += alpha A d`.
    fn step(&mut self, alpha: Real) {
        if alpha == 0.0 {
            return;
        }
        let t = self.m + self.n;
        for (v, r) in self.act[..t].iter_mut().zip(&self.ad[..t]) {
            *v += alpha * r;
        }
    }

    /// The constraint with the largest violation relative to its tolerance scale.
    fn most_violated(&self) -> Option<Active> {
        let (n, m) = (self.n, self.m);
        let mut best = None;
        let mut worst = 0.0;
        for con in 0..m + n {
            if self.norm[con] == 0.0 {
                continue;
            }
            let v = self.act[con];
            let (viol, side, b) = if v < self.lo_t[con] {
                (self.lo[con] - v, Side::Lower, self.lo[con])
            } else if v > self.hi_t[con] {
                (v - self.hi[con], Side::Upper, self.hi[con])
            } else {
                continue;
            };
            let scale = if con < m {
                self.norm[con].max(b.abs())
            } else {
                b.abs().max(1.0)
            };
            let r = viol / scale;
            if r > worst {
                worst = r;
                best = Some(if con < m {
                    Active::Row { index: con, side }
                } else {
                    Active::Bound { var: con - m, side }
                });
            }
        }
        best
    }

    fn finish(
        &mut self,
        p: &DenseProblem,
        status: DenseStatus,
        culprit: Option<Active>,
        iterations: [usize; 2],
        warm_started: bool,
    ) -> DenseSolution<'_> {
        let (n, m) = (self.n, self.m);
        self.row_state[..m].fill(ConstraintState::Inactive);
        self.var_state[..n].fill(ConstraintState::Inactive);
        for i in 0..n {
            let mem = self.basis.members[i];
            let state = match mem.side {
                MSide::Lower => ConstraintState::AtLower,
                MSide::Upper => ConstraintState::AtUpper,
                MSide::Equal => ConstraintState::Equality,
                MSide::Pin => continue,
            };
            if mem.con < m {
                self.row_state[mem.con] = state;
            } else {
                self.var_state[mem.con - m] = state;
            }
        }
        if status == DenseStatus::Optimal {
            for i in 0..n {
                let mem = self.basis.members[i];
                if mem.side == MSide::Pin {
                    continue;
                }
                let lam = dot(&p.c[..n], &self.binv[i * n..i * n + n]);
                if mem.con < m {
                    self.row_dual[mem.con] = lam;
                } else {
                    self.var_dual[mem.con - m] = lam;
                }
            }
        }
        let objective = match status {
            DenseStatus::Unbounded => Real::NEG_INFINITY,
            DenseStatus::Infeasible => Real::INFINITY,
            _ => dot(&p.c[..n], &self.act[m..m + n]),
        };
        DenseSolution {
            status,
            objective,
            y: &self.act[m..m + n],
            row_activity: &self.act[..m],
            row_dual: &self.row_dual[..m],
            var_dual: &self.var_dual[..n],
            row_state: &self.row_state[..m],
            var_state: &self.var_state[..n],
            ray: &self.ray[..n],
            culprit,
            iterations: iterations[0],
            phase1_iterations: iterations[1],
            warm_started,
        }
    }
}

/// Dot product of equal-length slices.
#[inline(always)]
fn dot(a: &[Real], b: &[Real]) -> Real {
    let mut s = 0.0;
    for (x, y) in a.iter().zip(b) {
        s += x * y;
    }
    s
}
