//! Shared test helpers: random problem generators and brute-force reference solvers.
#![allow(
    dead_code,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::collapsible_if,
    missing_docs
)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tandem_lp::{ConstraintState, DenseSolution, Real, Row2};

pub const INF: Real = Real::INFINITY;

/// Number of random cases: `default`, or `TANDEM_RANDOM_CASES` if set.
pub fn cases(default: usize) -> usize {
    std::env::var("TANDEM_RANDOM_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A general LP `min c.y, lo <= A y <= hi, var bounds`, row-major `a`.
#[derive(Clone, Debug)]
pub struct Lp {
    pub n: usize,
    pub c: Vec<Real>,
    pub a: Vec<Real>,
    pub lo: Vec<Real>,
    pub hi: Vec<Real>,
    pub vlo: Vec<Real>,
    pub vhi: Vec<Real>,
}

impl Lp {
    pub fn m(&self) -> usize {
        self.lo.len()
    }
    pub fn row(&self, k: usize) -> &[Real] {
        &self.a[k * self.n..(k + 1) * self.n]
    }
    pub fn problem(&self) -> tandem_lp::DenseProblem<'_> {
        tandem_lp::DenseProblem {
            c: &self.c,
            a: &self.a,
            row_lo: &self.lo,
            row_hi: &self.hi,
            var_lo: &self.vlo,
            var_hi: &self.vhi,
        }
    }
    pub fn rows2(&self) -> Vec<Row2> {
        assert_eq!(self.n, 2);
        (0..self.m())
            .map(|k| Row2::new([self.a[2 * k], self.a[2 * k + 1]], self.lo[k], self.hi[k]))
            .collect()
    }
    pub fn bounds2(&self) -> [[Real; 2]; 2] {
        [[self.vlo[0], self.vhi[0]], [self.vlo[1], self.vhi[1]]]
    }
    pub fn from_rows2(c: [Real; 2], rows: &[Row2], bounds: [[Real; 2]; 2]) -> Lp {
        Lp {
            n: 2,
            c: c.to_vec(),
            a: rows.iter().flat_map(|r| r.coef).collect(),
            lo: rows.iter().map(|r| r.lo).collect(),
            hi: rows.iter().map(|r| r.hi).collect(),
            vlo: vec![bounds[0][0], bounds[1][0]],
            vhi: vec![bounds[0][1], bounds[1][1]],
        }
    }

    /// Largest violation of any constraint at `y`, each relative to its tolerance scale
    /// `max(|a|_inf, |bound|)` (rows) or `max(1, |bound|)` (bounds), minus an allowance for the
    /// rounding of evaluating `a . y` (in units of that scale).
    pub fn max_rel_violation(&self, y: &[Real]) -> Real {
        let mut worst: Real = 0.0;
        for k in 0..self.m() {
            let r = self.row(k);
            let v: Real = r.iter().zip(y).map(|(a, b)| a * b).sum();
            let mag: Real = r.iter().zip(y).map(|(a, b)| (a * b).abs()).sum();
            let norm = r.iter().fold(0.0, |a: Real, x| a.max(x.abs()));
            if norm == 0.0 {
                continue;
            }
            let round = 64.0 * Real::EPSILON * mag;
            if self.lo[k] > -INF {
                let s = norm.max(self.lo[k].abs());
                worst = worst.max((self.lo[k] - v - round) / s);
            }
            if self.hi[k] < INF {
                let s = norm.max(self.hi[k].abs());
                worst = worst.max((v - self.hi[k] - round) / s);
            }
        }
        for j in 0..self.n {
            if self.vlo[j] > -INF {
                worst = worst.max((self.vlo[j] - y[j]) / self.vlo[j].abs().max(1.0));
            }
            if self.vhi[j] < INF {
                worst = worst.max((y[j] - self.vhi[j]) / self.vhi[j].abs().max(1.0));
            }
        }
        worst
    }

    pub fn objective(&self, y: &[Real]) -> Real {
        self.c.iter().zip(y).map(|(a, b)| a * b).sum()
    }

    /// The constraint hyperplanes `g . y = b`: every finite row side and variable bound.
    fn planes(&self) -> Vec<(Vec<Real>, Real)> {
        let mut out = Vec::new();
        for k in 0..self.m() {
            let r = self.row(k).to_vec();
            if r.iter().all(|&x| x == 0.0) {
                continue;
            }
            if self.lo[k] > -INF {
                out.push((r.clone(), self.lo[k]));
            }
            if self.hi[k] < INF && self.hi[k] != self.lo[k] {
                out.push((r, self.hi[k]));
            }
        }
        for j in 0..self.n {
            let mut e = vec![0.0; self.n];
            e[j] = 1.0;
            if self.vlo[j] > -INF {
                out.push((e.clone(), self.vlo[j]));
            }
            if self.vhi[j] < INF && self.vhi[j] != self.vlo[j] {
                out.push((e, self.vhi[j]));
            }
        }
        out
    }

    /// The recession cone `{d : rows and bounds with a finite side allow d}` intersected
    /// with the box `|d_j| <= 1`, as an LP whose minimum of `c . d` is negative iff the LP is
    /// unbounded (when it is feasible).
    fn recession(&self) -> Lp {
        let zero = |b: Real| if b.is_finite() { 0.0 } else { b };
        Lp {
            n: self.n,
            c: self.c.clone(),
            a: self.a.clone(),
            lo: self.lo.iter().map(|&b| zero(b)).collect(),
            hi: self.hi.iter().map(|&b| zero(b)).collect(),
            vlo: self
                .vlo
                .iter()
                .map(|&b| if b.is_finite() { 0.0 } else { -1.0 })
                .collect(),
            vhi: self
                .vhi
                .iter()
                .map(|&b| if b.is_finite() { 0.0 } else { 1.0 })
                .collect(),
        }
    }
}

/// Result of brute-force vertex enumeration.
#[derive(Clone, Debug, PartialEq)]
pub enum Brute {
    Infeasible,
    Unbounded,
    Optimal(Real),
}

/// Best feasible vertex (within relative tolerance `tol`), or None if no vertex is feasible.
/// Enumerates all `n`-subsets of the constraint hyperplanes.
pub fn best_vertex(lp: &Lp, tol: Real) -> Option<(Real, Vec<Real>)> {
    let planes = lp.planes();
    let n = lp.n;
    let mut best: Option<(Real, Vec<Real>)> = None;
    let mut idx: Vec<usize> = (0..n).collect();
    if planes.len() < n {
        return None;
    }
    loop {
        if let Some(y) = solve_square(&idx.iter().map(|&i| &planes[i]).collect::<Vec<_>>()) {
            if lp.max_rel_violation(&y) <= tol {
                let f = lp.objective(&y);
                if best.as_ref().is_none_or(|(b, _)| f < *b) {
                    best = Some((f, y));
                }
            }
        }
        // next combination
        let mut i = n;
        loop {
            if i == 0 {
                return best;
            }
            i -= 1;
            if idx[i] < planes.len() - n + i {
                idx[i] += 1;
                for j in i + 1..n {
                    idx[j] = idx[j - 1] + 1;
                }
                break;
            }
        }
    }
}

/// Solves the square system of the chosen planes; None if (nearly) singular.
fn solve_square(planes: &[&(Vec<Real>, Real)]) -> Option<Vec<Real>> {
    let n = planes.len();
    let mut m: Vec<Vec<Real>> = planes
        .iter()
        .map(|(g, b)| {
            let s = g.iter().fold(0.0, |a: Real, x| a.max(x.abs()));
            let mut r: Vec<Real> = g.iter().map(|x| x / s).collect();
            r.push(b / s);
            r
        })
        .collect();
    for col in 0..n {
        let p = (col..n).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if m[p][col].abs() < 1e-9 {
            return None;
        }
        m.swap(p, col);
        for r in 0..n {
            if r != col {
                let f = m[r][col] / m[col][col];
                for j in col..=n {
                    let x = m[col][j];
                    m[r][j] -= f * x;
                }
            }
        }
    }
    Some((0..n).map(|i| m[i][n] / m[i][i]).collect())
}

/// Brute-force answer with feasibility tolerance `tol` (relative, as in the solvers).
/// Assumes the feasible set, if nonempty, has a vertex (constraint normals span R^n).
pub fn brute(lp: &Lp, tol: Real) -> Brute {
    match best_vertex(lp, tol) {
        None => Brute::Infeasible,
        Some((f, _)) => {
            let rec = lp.recession();
            let cn = lp.c.iter().fold(0.0, |a: Real, x| a.max(x.abs()));
            match best_vertex(&rec, 1e-9) {
                Some((g, _)) if g < -1e-7 * cn => Brute::Unbounded,
                _ => Brute::Optimal(f),
            }
        }
    }
}

/// Scale of an LP's objective values, for comparing them.
pub fn obj_scale(lp: &Lp, y: &[Real]) -> Real {
    1.0 + lp.c.iter().zip(y).map(|(a, b)| (a * b).abs()).sum::<Real>()
}

/// Log-uniform in [lo, hi].
pub fn log_uniform(r: &mut impl Rng, lo: Real, hi: Real) -> Real {
    (r.random_range(lo.ln()..hi.ln())).exp()
}

/// Kinds of random LPs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// Finite variable box: never unbounded.
    Boxed,
    /// Some infinite variable bounds: may be unbounded.
    Open,
    /// Rows through a common vertex, duplicated rows.
    Degenerate,
}

/// A random LP with `n` variables and `m` rows. Rows have random directions and scales,
/// mixed one- and two-sided bounds, a few equalities; offsets are placed around a random
/// center so that many instances are feasible and some are not.
pub fn random_lp(r: &mut impl Rng, n: usize, m: usize, kind: Kind) -> Lp {
    let center: Vec<Real> = (0..n).map(|_| r.random_range(-3.0..3.0)).collect();
    let mut a = Vec::with_capacity(m * n);
    let mut lo = Vec::with_capacity(m);
    let mut hi = Vec::with_capacity(m);
    let vertex: Vec<Real> = center
        .iter()
        .map(|x| x + r.random_range(-1.0..1.0))
        .collect();
    // Half of the instances contain the center (feasible by construction).
    let contains_center = r.random_bool(0.5);
    // For open instances, often all rows are one-sided with normals in a half-space
    // {g . w > 0} and the box is open: the recession cone then contains -w.
    let coned = kind == Kind::Open && r.random_bool(0.5);
    let w: Vec<Real> = (0..n).map(|_| r.random_range(-1.0..1.0)).collect();
    let mut k = 0;
    while k < m {
        let scale = log_uniform(r, 0.1, 10.0);
        let mut g: Vec<Real> = (0..n).map(|_| r.random_range(-1.0..1.0)).collect();
        if n > 2 && r.random_bool(0.3) {
            // sparse row
            for x in g.iter_mut() {
                if r.random_bool(0.5) {
                    *x = 0.0;
                }
            }
        }
        if g.iter().all(|&x| x == 0.0) {
            g[0] = 1.0;
        }
        if coned {
            let gw: Real = g.iter().zip(&w).map(|(a, b)| a * b).sum();
            if gw < 0.0 {
                for x in g.iter_mut() {
                    *x = -*x;
                }
            }
        }
        for x in g.iter_mut() {
            *x *= scale;
        }
        let at_center: Real = g.iter().zip(&center).map(|(a, b)| a * b).sum();
        let norm = g.iter().map(|x| x * x).sum::<Real>().sqrt();
        let (l, h) = if kind == Kind::Degenerate && r.random_bool(0.5) {
            // through the common vertex, feasible side containing the center
            let at_v: Real = g.iter().zip(&vertex).map(|(a, b)| a * b).sum();
            if at_center <= at_v {
                (-INF, at_v)
            } else {
                (at_v, INF)
            }
        } else {
            let width = if contains_center {
                norm * r.random_range(0.05..4.0)
            } else {
                norm * r.random_range(-0.3..4.0)
            };
            let u = r.random::<Real>();
            if coned {
                (-INF, at_center + width)
            } else if u < 0.05 {
                let v = if contains_center {
                    at_center
                } else {
                    at_center + norm * r.random_range(-0.5..0.5)
                };
                (v, v)
            } else if u < 0.4 {
                (-INF, at_center + width)
            } else if u < 0.6 {
                (at_center - width, INF)
            } else {
                (
                    at_center - width * r.random_range(0.2..1.0),
                    at_center + width,
                )
            }
        };
        a.extend_from_slice(&g);
        lo.push(l);
        hi.push(h);
        k += 1;
        if kind == Kind::Degenerate && k < m && r.random_bool(0.2) {
            // duplicate (positively scaled) of the row just made
            let f = log_uniform(r, 0.5, 2.0);
            let row: Vec<Real> = a[(k - 1) * n..k * n].iter().map(|x| x * f).collect();
            a.extend_from_slice(&row);
            lo.push(l * f);
            hi.push(h * f);
            k += 1;
        }
    }
    let mut vlo = Vec::with_capacity(n);
    let mut vhi = Vec::with_capacity(n);
    for j in 0..n {
        let half = r.random_range(2.0..8.0);
        let (l, h) = (center[j] - half, center[j] + half);
        match kind {
            Kind::Boxed | Kind::Degenerate => {
                vlo.push(l);
                vhi.push(h);
            }
            Kind::Open if coned => {
                vlo.push(-INF);
                vhi.push(INF);
            }
            Kind::Open => {
                let u = r.random::<Real>();
                vlo.push(if u < 0.5 { -INF } else { l });
                vhi.push(if u > 0.3 && u < 0.8 { INF } else { h });
            }
        }
    }
    let c: Vec<Real> = match r.random_range(0..10) {
        0 => vec![0.0; n],
        1 => {
            let mut c = vec![0.0; n];
            c[r.random_range(0..n)] = if r.random_bool(0.5) { 1.0 } else { -1.0 };
            c
        }
        _ => (0..n).map(|_| r.random_range(-1.0..1.0)).collect(),
    };
    Lp {
        n,
        c,
        a,
        lo,
        hi,
        vlo,
        vhi,
    }
}

/// Whether the normals of all constraints with a finite side span R^n (then a nonempty
/// feasible set has a vertex, which brute-force enumeration needs).
pub fn pointed(lp: &Lp) -> bool {
    // Normalized normals; after elimination, a remainder below 1e-9 counts as zero.
    let mut rows: Vec<Vec<Real>> = lp
        .planes()
        .into_iter()
        .map(|(g, _)| {
            let s = g.iter().fold(0.0, |a: Real, x| a.max(x.abs()));
            g.iter().map(|x| x / s).collect()
        })
        .collect();
    let n = lp.n;
    let mut rank = 0;
    for col in 0..n {
        let Some(p) =
            (rank..rows.len()).max_by(|&a, &b| rows[a][col].abs().total_cmp(&rows[b][col].abs()))
        else {
            break;
        };
        if rows[p][col].abs() <= 1e-9 {
            continue;
        }
        rows.swap(p, rank);
        for r in rank + 1..rows.len() {
            let f = rows[r][col] / rows[rank][col];
            for j in 0..n {
                let x = rows[rank][j];
                rows[r][j] -= f * x;
            }
        }
        rank += 1;
    }
    rank == n
}

/// Twice the solver's feasibility tolerance (Harris's ratio test may leave a constraint
/// violated by up to the tolerance, and the answer may sit on a widened boundary).
pub const DENSE_FEAS: Real = 2.0 * 1e-9;

/// Checks an Optimal answer's certificate: feasibility, `c = A^T row_dual + var_dual`, dual
/// signs and complementary slackness (nonzero multipliers only on tight constraints).
pub fn check_certificate(lp: &Lp, sol: &DenseSolution, ctx: &dyn Fn() -> String) {
    let n = lp.n;
    let v = lp.max_rel_violation(sol.y);
    assert!(v <= DENSE_FEAS, "violation {v}: {}", ctx());
    let cn = lp.c.iter().fold(1e-300, |a: Real, x| a.max(x.abs()));
    let dual_scale = sol
        .row_dual
        .iter()
        .chain(sol.var_dual)
        .fold(cn, |a: Real, x| a.max(x.abs()));
    for j in 0..n {
        let mut g = sol.var_dual[j];
        for k in 0..lp.m() {
            g += lp.row(k)[j] * sol.row_dual[k];
        }
        assert!(
            (g - lp.c[j]).abs() <= 1e-8 * dual_scale * (1.0 + lp.m() as Real).sqrt(),
            "stationarity {j}: {g} vs {}: {}",
            lp.c[j],
            ctx()
        );
    }
    let tol = 1e-9 * dual_scale;
    for k in 0..lp.m() {
        let (lam, state) = (sol.row_dual[k], sol.row_state[k]);
        match state {
            ConstraintState::Inactive => assert_eq!(lam, 0.0),
            ConstraintState::AtLower => assert!(lam >= -tol, "row {k} {lam}: {}", ctx()),
            ConstraintState::AtUpper => assert!(lam <= tol, "row {k} {lam}: {}", ctx()),
            ConstraintState::Equality => {}
        }
        let act = sol.row_activity[k];
        let s = lp.row(k).iter().fold(0.0, |a: Real, x| a.max(x.abs()));
        let near = |b: Real| (act - b).abs() <= 1e-8 * s.max(b.abs()) * (1.0 + act.abs());
        match state {
            ConstraintState::AtLower | ConstraintState::Equality => {
                assert!(near(lp.lo[k]), "row {k} not tight: {}", ctx())
            }
            ConstraintState::AtUpper => assert!(near(lp.hi[k]), "row {k} not tight: {}", ctx()),
            ConstraintState::Inactive => {}
        }
    }
    for j in 0..n {
        let (lam, state) = (sol.var_dual[j], sol.var_state[j]);
        match state {
            ConstraintState::Inactive => assert_eq!(lam, 0.0),
            ConstraintState::AtLower => assert!(lam >= -tol, "var {j} {lam}: {}", ctx()),
            ConstraintState::AtUpper => assert!(lam <= tol, "var {j} {lam}: {}", ctx()),
            ConstraintState::Equality => {}
        }
    }
    // strong duality: the dual objective (multipliers times their active bounds) equals the
    // primal objective
    let at = |state: ConstraintState, lo: Real, hi: Real| match state {
        ConstraintState::AtUpper => hi,
        ConstraintState::Inactive => 0.0,
        _ => lo,
    };
    let mut dual_obj = 0.0;
    for k in 0..lp.m() {
        dual_obj += sol.row_dual[k] * at(sol.row_state[k], lp.lo[k], lp.hi[k]);
    }
    for j in 0..n {
        dual_obj += sol.var_dual[j] * at(sol.var_state[j], lp.vlo[j], lp.vhi[j]);
    }
    let s = obj_scale(lp, sol.y)
        + sol
            .row_dual
            .iter()
            .zip(sol.row_activity)
            .map(|(a, b)| (a * b).abs())
            .sum::<Real>();
    assert!(
        (dual_obj - sol.objective).abs() <= 1e-8 * s,
        "dual objective {dual_obj} vs {}: {}",
        sol.objective,
        ctx()
    );
}
