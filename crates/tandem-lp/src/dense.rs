//! [`DenseLp`]: a small dense LP solver (bounded-variable active-set primal simplex).
//!
//! Problem: minimize `c . y`, `y in R^n`, subject to `row_lo <= A y <= row_hi` (m rows) and
//! `var_lo <= y <= var_hi`, every bound possibly infinite, `lo == hi` an equality.
//!
//! Method: the primal simplex method in "inequality form", which suits `m >> n`. A vertex is
//! described by a working set of `n` linearly independent active constraints (rows or variable
//! bounds, each at one side); the `n x n` matrix `B` of their normals is kept as an explicit
//! inverse, updated by a rank-one pivot per iteration and refactorized from scratch (Gauss-Jordan
//! with partial pivoting on row-scaled `B`) every `refactor_interval` iterations and whenever the
//! residual of `B y = beta` grows. Variables without an active bound enter the working set as
//! *pins* (`y_j` held at its current value), which leave as soon as the objective allows.
//!
//! * Multipliers `lambda = B^-T c` price the working set: a member whose multiplier has the
//!   wrong sign leaves (largest decrease of the objective per unit step length, i.e. Dantzig's
//!   rule on normalized directions); the step goes along the column of `B^-1`.
//! * Ratio test: Harris's two passes (largest step allowed with tolerance-widened bounds, then
//!   the largest pivot among the constraints that block within it), so that tiny pivots are
//!   avoided and degenerate vertices (many rows through one point) are passed robustly. After
//!   `bland_after` consecutive degenerate steps, Bland's smallest-index rule is used for both
//!   choices until a step makes progress: no cycling.
//! * Phase 1 minimizes the sum of infeasibilities (a composite, big-M-free objective rebuilt
//!   every iteration from the currently violated constraints); a violated constraint enters the
//!   working set when it becomes satisfied. Phase 2 then keeps every constraint satisfied.
//! * Cold start: the optimum of the variable box (pins for free variables). Warm start: the
//!   working set of a previous solve, re-solved against the new data (fall back to cold if it is
//!   singular).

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
/// number of problems up to those sizes without allocating.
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
    /// Position in the working set of each constraint (`m + n`), or NONE.
    pos_of: Vec<usize>,
    y: Vec<Real>,
    d: Vec<Real>,
    lam: Vec<Real>,
    u: Vec<Real>,
    cost: Vec<Real>,
    /// Row activities `A y` (m) followed by nothing; variable values live in `y`.
    act: Vec<Real>,
    ad: Vec<Real>,
    norm: Vec<Real>,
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
            pos_of: vec![NONE; m + n],
            y: vec![0.0; n],
            d: vec![0.0; n],
            lam: vec![0.0; n],
            u: vec![0.0; n],
            cost: vec![0.0; n],
            act: vec![0.0; m],
            ad: vec![0.0; m],
            norm: vec![0.0; m],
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
    /// infinite bounds on their open side).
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
        for (i, &v) in p.a.iter().enumerate() {
            if !v.is_finite() {
                check_finite("a", i / n.max(1), i % n.max(1), v)?;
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

    // ---- constraint accessors (con < m: row; else variable con - m) ----

    #[inline(always)]
    fn bounds_of(&self, p: &DenseProblem, con: usize) -> (Real, Real) {
        if con < self.m {
            (p.row_lo[con], p.row_hi[con])
        } else {
            (p.var_lo[con - self.m], p.var_hi[con - self.m])
        }
    }

    #[inline(always)]
    fn norm_of(&self, con: usize) -> Real {
        if con < self.m { self.norm[con] } else { 1.0 }
    }

    #[inline(always)]
    fn value_of(&self, con: usize) -> Real {
        if con < self.m {
            self.act[con]
        } else {
            self.y[con - self.m]
        }
    }

    #[inline(always)]
    fn rate_of(&self, con: usize) -> Real {
        if con < self.m {
            self.ad[con]
        } else {
            self.d[con - self.m]
        }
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
            return Ok(self.finish(p, DenseStatus::Infeasible, Some(c), 0, false));
        }
        let warm_ok = warm && self.try_warm_start(p);
        if !warm_ok {
            self.cold_start(p);
        }
        let (mut status, mut iters) = self.iterate(p, st, max_iter);
        if status == DenseStatus::NumericalFailure {
            // One retry from scratch.
            self.cold_start(p);
            let (s2, i2) = self.iterate(p, st, max_iter.saturating_sub(iters).max(1));
            status = s2;
            iters += i2;
        }
        let culprit = if status == DenseStatus::Infeasible {
            self.most_violated(p, st)
        } else {
            None
        };
        Ok(self.finish(p, status, culprit, iters, warm_ok))
    }

    /// Row norms; detects data that is infeasible by itself (crossed bounds, violated zero
    /// rows).
    fn setup(&mut self, p: &DenseProblem, st: &DenseSettings) -> Option<Active> {
        let (n, m) = (self.n, self.m);
        let ft = st.feas_tol;
        for k in 0..m {
            let row = &p.a[k * n..k * n + n];
            let norm = row.iter().fold(0.0, |acc: Real, x| acc.max(x.abs()));
            let (lo, hi) = (p.row_lo[k], p.row_hi[k]);
            let dl = ft * norm.max(lo.abs());
            let dh = ft * norm.max(hi.abs());
            if lo == Real::INFINITY || hi == Real::NEG_INFINITY || lo - dl > hi + dh {
                return Some(Active::Row {
                    index: k,
                    side: Side::Lower,
                });
            }
            if norm <= st.zero_row_tol {
                // A zero row: `lo <= 0 <= hi` with an absolute floor of `feas_tol`.
                if lo > ft * lo.abs().max(1.0) {
                    return Some(Active::Row {
                        index: k,
                        side: Side::Lower,
                    });
                }
                if hi < -ft * hi.abs().max(1.0) {
                    return Some(Active::Row {
                        index: k,
                        side: Side::Upper,
                    });
                }
                self.norm[k] = 0.0;
            } else {
                self.norm[k] = norm;
            }
        }
        for j in 0..n {
            let (lo, hi) = (p.var_lo[j], p.var_hi[j]);
            if lo == Real::INFINITY
                || hi == Real::NEG_INFINITY
                || lo - ft * lo.abs().max(1.0) > hi + ft * hi.abs().max(1.0)
            {
                return Some(Active::Bound {
                    var: j,
                    side: Side::Lower,
                });
            }
        }
        None
    }

    /// Working set = one bound or pin per variable, at the optimum of the box.
    fn cold_start(&mut self, p: &DenseProblem) {
        let (n, m) = (self.n, self.m);
        self.basis.members.clear();
        self.pos_of[..m + n].fill(NONE);
        for j in 0..n {
            let (lo, hi, cj) = (p.var_lo[j], p.var_hi[j], p.c[j]);
            let (side, target) = if lo == hi {
                (MSide::Equal, lo)
            } else if cj > 0.0 && lo > Real::NEG_INFINITY {
                (MSide::Lower, lo)
            } else if cj < 0.0 && hi < Real::INFINITY {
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
            let (lo, hi) = self.bounds_of(p, mem.con);
            let new = if mem.side == MSide::Pin {
                if mem.con < m || !mem.target.is_finite() {
                    return false;
                }
                mem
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
        let n = self.n;
        let w = 2 * n;
        for i in 0..n {
            let con = self.basis.members[i].con;
            let s = self.norm_of(con);
            let inv = 1.0 / s;
            let row = &mut self.scratch[i * w..i * w + w];
            row.fill(0.0);
            if con < self.m {
                for (dst, src) in row[..n].iter_mut().zip(&p.a[con * n..con * n + n]) {
                    *dst = src * inv;
                }
            } else {
                row[con - self.m] = 1.0;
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
            let s = self.norm_of(self.basis.members[i].con);
            let inv = 1.0 / s;
            for r in 0..n {
                self.binv[i * n + r] = self.scratch[r * w + n + i] * inv;
            }
        }
        true
    }

    /// `y = B^-1 beta`, `act = A y`.
    fn compute_point(&mut self, p: &DenseProblem) {
        let n = self.n;
        self.y[..n].fill(0.0);
        for i in 0..n {
            let t = self.basis.members[i].target;
            if t != 0.0 {
                let col = &self.binv[i * n..i * n + n];
                for (yr, cr) in self.y[..n].iter_mut().zip(col) {
                    *yr += cr * t;
                }
            }
        }
        for k in 0..self.m {
            self.act[k] = dot(&p.a[k * n..k * n + n], &self.y[..n]);
        }
    }

    /// Recomputes the point from the current inverse; refactorizes if `B y = beta` is no
    /// longer met to near machine precision. `false` if the basis is singular.
    fn refresh(&mut self, p: &DenseProblem) -> bool {
        self.compute_point(p);
        let n = self.n;
        let yinf = self.y[..n].iter().fold(0.0, |a: Real, x| a.max(x.abs()));
        let mut worst: Real = 0.0;
        for i in 0..n {
            let mem = self.basis.members[i];
            let v = self.dot_con(p, mem.con, &self.y);
            let scale = self.norm_of(mem.con) * (1.0 + yinf) + mem.target.abs();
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

    /// Phase-1 cost (sum of violations) if anything is violated, else `c`. Returns the number
    /// of violated constraints.
    fn build_cost(&mut self, p: &DenseProblem, st: &DenseSettings) -> usize {
        let (n, m) = (self.n, self.m);
        let ft = st.feas_tol;
        self.cost[..n].fill(0.0);
        let mut count = 0;
        for k in 0..m {
            let norm = self.norm[k];
            if norm == 0.0 || self.pos_of[k] != NONE {
                continue;
            }
            let v = self.act[k];
            let (lo, hi) = (p.row_lo[k], p.row_hi[k]);
            let sgn = if v < lo - ft * norm.max(lo.abs()) {
                -1.0
            } else if v > hi + ft * norm.max(hi.abs()) {
                1.0
            } else {
                continue;
            };
            count += 1;
            for (cj, aj) in self.cost[..n].iter_mut().zip(&p.a[k * n..k * n + n]) {
                *cj += sgn * aj;
            }
        }
        for j in 0..n {
            if self.pos_of[m + j] != NONE
                && self.basis.members[self.pos_of[m + j]].side != MSide::Pin
            {
                continue;
            }
            let v = self.y[j];
            let (lo, hi) = (p.var_lo[j], p.var_hi[j]);
            if v < lo - ft * lo.abs().max(1.0) {
                self.cost[j] -= 1.0;
                count += 1;
            } else if v > hi + ft * hi.abs().max(1.0) {
                self.cost[j] += 1.0;
                count += 1;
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

    /// Step length, blocking constraint and its side for the candidate constraint `con`, or
    /// `None` if it does not block. Returns `(theta, theta_widened, side, |rate| / norm)`.
    #[inline(always)]
    fn block(
        &self,
        p: &DenseProblem,
        st: &DenseSettings,
        con: usize,
        dinf: Real,
    ) -> Option<(Real, Real, MSide, Real)> {
        let nrm = self.norm_of(con);
        if nrm == 0.0 {
            return None;
        }
        let r = self.rate_of(con);
        let ptol = st.pivot_tol * nrm * dinf;
        if r.abs() <= ptol {
            return None;
        }
        let v = self.value_of(con);
        let (lo, hi) = self.bounds_of(p, con);
        let (dl, dh) = if con < self.m {
            (
                st.feas_tol * nrm.max(lo.abs()),
                st.feas_tol * nrm.max(hi.abs()),
            )
        } else {
            (
                st.feas_tol * lo.abs().max(1.0),
                st.feas_tol * hi.abs().max(1.0),
            )
        };
        let eq = lo == hi;
        let piv = r.abs() / nrm;
        if r > 0.0 {
            if v < lo - dl {
                let t = (lo - v) / r;
                Some((t, t, if eq { MSide::Equal } else { MSide::Lower }, piv))
            } else if v > hi + dh || hi == Real::INFINITY {
                None
            } else {
                Some((
                    ((hi - v) / r).max(0.0),
                    (hi + dh - v) / r,
                    if eq { MSide::Equal } else { MSide::Upper },
                    piv,
                ))
            }
        } else if v > hi + dh {
            let t = (hi - v) / r;
            Some((t, t, if eq { MSide::Equal } else { MSide::Upper }, piv))
        } else if v < lo - dl || lo == Real::NEG_INFINITY {
            None
        } else {
            Some((
                ((lo - v) / r).max(0.0),
                (lo - dl - v) / r,
                if eq { MSide::Equal } else { MSide::Lower },
                piv,
            ))
        }
    }

    /// Ratio test along `d` for the leaving member `leave`.
    fn ratio_test(&self, p: &DenseProblem, st: &DenseSettings, leave: usize, bland: bool) -> Ratio {
        let (n, m) = (self.n, self.m);
        let dinf = self.d[..n].iter().fold(0.0, |a: Real, x| a.max(x.abs()));
        let leave_con = self.basis.members[leave].con;
        let is_candidate = |con: usize| self.pos_of[con] == NONE || con == leave_con;
        // Pass 1: the longest step allowed by the widened bounds (Harris), or the shortest
        // exact step (Bland).
        let mut amax = Real::INFINITY;
        for con in 0..m + n {
            if !is_candidate(con) {
                continue;
            }
            if let Some((t, tr, _, _)) = self.block(p, st, con, dinf) {
                amax = amax.min(if bland { t } else { tr });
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
        let mut chosen = None;
        let mut best_piv = -1.0;
        for con in 0..m + n {
            if !is_candidate(con) {
                continue;
            }
            let Some((t, _, side, piv)) = self.block(p, st, con, dinf) else {
                continue;
            };
            if t > limit {
                continue;
            }
            if bland {
                chosen = Some((con, side, t));
                break;
            }
            if piv > best_piv {
                best_piv = piv;
                chosen = Some((con, side, t));
            }
        }
        match chosen {
            None => Ratio::Unblocked,
            Some((con, side, alpha)) => {
                if con == leave_con && self.basis.members[leave].side != MSide::Pin {
                    Ratio::Flip { alpha }
                } else {
                    Ratio::Enter { con, side, alpha }
                }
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
        let (lo, hi) = self.bounds_of(p, con);
        let target = if side == MSide::Upper { hi } else { lo };
        let old = self.basis.members[leave].con;
        self.pos_of[old] = NONE;
        self.basis.members[leave] = Member { con, side, target };
        self.pos_of[con] = leave;
        if con < m {
            self.act[con] = target;
        } else {
            self.y[con - m] = target;
        }
    }

    /// The simplex loop. Returns the status and the number of iterations.
    fn iterate(
        &mut self,
        p: &DenseProblem,
        st: &DenseSettings,
        max_iter: usize,
    ) -> (DenseStatus, usize) {
        let (n, m) = (self.n, self.m);
        let mut iters = 0;
        let mut since_refactor = 0;
        let mut degenerate = 0;
        let mut fresh = true;
        loop {
            let bland = degenerate >= st.bland_after;
            let phase1 = self.build_cost(p, st) > 0;
            let Some((leave, sign)) = self.price(st, bland) else {
                if !fresh {
                    if !self.refresh(p) {
                        return (DenseStatus::NumericalFailure, iters);
                    }
                    fresh = true;
                    continue;
                }
                let status = if phase1 {
                    DenseStatus::Infeasible
                } else {
                    DenseStatus::Optimal
                };
                return (status, iters);
            };
            if iters >= max_iter {
                return (DenseStatus::IterationLimit, iters);
            }
            for r in 0..n {
                self.d[r] = sign * self.binv[leave * n + r];
            }
            for k in 0..m {
                self.ad[k] = if self.norm[k] == 0.0 {
                    0.0
                } else {
                    dot(&p.a[k * n..k * n + n], &self.d[..n])
                };
            }
            let alpha = match self.ratio_test(p, st, leave, bland) {
                Ratio::Unblocked => {
                    if !fresh {
                        if !self.refresh(p) {
                            return (DenseStatus::NumericalFailure, iters);
                        }
                        fresh = true;
                        continue;
                    }
                    if phase1 {
                        return (DenseStatus::NumericalFailure, iters);
                    }
                    self.ray[..n].copy_from_slice(&self.d[..n]);
                    return (DenseStatus::Unbounded, iters);
                }
                Ratio::Flip { alpha } => {
                    self.step(alpha);
                    let mem = self.basis.members[leave];
                    let (lo, hi) = self.bounds_of(p, mem.con);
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
                    alpha
                }
                Ratio::Enter { con, side, alpha } => {
                    self.step(alpha);
                    self.pivot(p, leave, con, side);
                    alpha
                }
            };
            iters += 1;
            since_refactor += 1;
            fresh = false;
            let dinf = self.d[..n].iter().fold(0.0, |a: Real, x| a.max(x.abs()));
            let yinf = self.y[..n].iter().fold(0.0, |a: Real, x| a.max(x.abs()));
            if alpha * dinf <= 1e-12 * (1.0 + yinf) {
                degenerate += 1;
            } else {
                degenerate = 0;
            }
            if since_refactor >= st.refactor_interval.max(1) {
                if !self.refactor(p) {
                    return (DenseStatus::NumericalFailure, iters);
                }
                self.compute_point(p);
                since_refactor = 0;
                fresh = true;
            }
        }
    }

    /// `y += alpha d`, `act += alpha A d`.
    fn step(&mut self, alpha: Real) {
        if alpha == 0.0 {
            return;
        }
        let (n, m) = (self.n, self.m);
        for r in 0..n {
            self.y[r] += alpha * self.d[r];
        }
        for k in 0..m {
            self.act[k] += alpha * self.ad[k];
        }
    }

    /// The constraint with the largest violation relative to its tolerance scale.
    fn most_violated(&self, p: &DenseProblem, st: &DenseSettings) -> Option<Active> {
        let (n, m) = (self.n, self.m);
        let mut best = None;
        let mut worst = 0.0;
        let mut consider = |viol: Real, scale: Real, who: Active| {
            let r = viol / scale;
            if r > worst {
                worst = r;
                best = Some(who);
            }
        };
        for k in 0..m {
            let norm = self.norm[k];
            if norm == 0.0 {
                continue;
            }
            let v = self.act[k];
            let (lo, hi) = (p.row_lo[k], p.row_hi[k]);
            let scale = |b: Real| st.feas_tol * norm.max(b.abs());
            if v < lo - scale(lo) {
                consider(
                    lo - v,
                    norm.max(lo.abs()),
                    Active::Row {
                        index: k,
                        side: Side::Lower,
                    },
                );
            } else if v > hi + scale(hi) {
                consider(
                    v - hi,
                    norm.max(hi.abs()),
                    Active::Row {
                        index: k,
                        side: Side::Upper,
                    },
                );
            }
        }
        for j in 0..n {
            let v = self.y[j];
            let (lo, hi) = (p.var_lo[j], p.var_hi[j]);
            if v < lo - st.feas_tol * lo.abs().max(1.0) {
                consider(
                    lo - v,
                    lo.abs().max(1.0),
                    Active::Bound {
                        var: j,
                        side: Side::Lower,
                    },
                );
            } else if v > hi + st.feas_tol * hi.abs().max(1.0) {
                consider(
                    v - hi,
                    hi.abs().max(1.0),
                    Active::Bound {
                        var: j,
                        side: Side::Upper,
                    },
                );
            }
        }
        best
    }

    fn finish(
        &mut self,
        p: &DenseProblem,
        status: DenseStatus,
        culprit: Option<Active>,
        iterations: usize,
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
            _ => dot(&p.c[..n], &self.y[..n]),
        };
        DenseSolution {
            status,
            objective,
            y: &self.y[..n],
            row_activity: &self.act[..m],
            row_dual: &self.row_dual[..m],
            var_dual: &self.var_dual[..n],
            row_state: &self.row_state[..m],
            var_state: &self.var_state[..n],
            ray: &self.ray[..n],
            culprit,
            iterations,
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
