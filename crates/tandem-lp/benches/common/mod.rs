//! Problem generators shared by the benches: TOPP-RA-like 2-variable LPs and smooth
//! sequences of dense LPs.
#![allow(dead_code)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tandem_lp::{DenseProblem, Real, Row2};

pub const INF: Real = Real::INFINITY;
/// Gridpoints per simulated path.
pub const GRID: usize = 200;

/// One gridpoint's LP of the reachability planner: variables `(u, x) = (sddot, sdot^2)`.
pub struct Lp2Case {
    pub c: [Real; 2],
    pub rows: Vec<Row2>,
    pub bounds: [[Real; 2]; 2],
}

/// A smooth path of TOPP-RA-like LPs with `m` rows each: per joint a velocity row
/// `q'^2 x <= v^2`, an acceleration row `|q' u + q'' x| <= a` and a torque row
/// `|m u + b x + g| <= tau`, with coefficients varying smoothly along `s`, plus the row
/// `x_lo <= x + 2 ds u <= x_hi` of the next controllable set. Objectives alternate between the
/// backward pass's min / max of `x` and the forward pass's max of `x + 2 ds u`.
pub fn lp2_path(m: usize, seed: u64) -> Vec<Lp2Case> {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    let joints = (m - 1).div_ceil(3);
    let ph: Vec<[Real; 6]> = (0..joints)
        .map(|_| std::array::from_fn(|_| r.random_range(0.0..std::f64::consts::TAU)))
        .collect();
    let lim: Vec<[Real; 3]> = (0..joints)
        .map(|_| {
            [
                r.random_range(1.0..3.0),
                r.random_range(5.0..20.0),
                r.random_range(30.0..100.0),
            ]
        })
        .collect();
    let ds = 1.0 / GRID as Real;
    (0..GRID)
        .map(|i| {
            let s = i as Real * ds;
            let mut rows = Vec::with_capacity(m);
            for (j, p) in ph.iter().enumerate() {
                let dq = (2.0 * s + p[0]).sin();
                let ddq = 2.0 * (2.0 * s + p[0]).cos() + 0.3 * (5.0 * s + p[1]).sin();
                let mass = 2.0 + (3.0 * s + p[2]).sin();
                let tm = mass * dq;
                let tb = mass * ddq + 0.5 * (4.0 * s + p[3]).sin() * dq * dq;
                let g = 15.0 * (1.5 * s + p[4]).cos();
                let [v, a, tau] = lim[j];
                rows.push(Row2::upper([0.0, dq * dq], v * v));
                rows.push(Row2::new([dq, ddq], -a, a));
                rows.push(Row2::new([tm, tb], -tau - g, tau - g));
            }
            rows.truncate(m - 1);
            let x_hi = 3.0 + (7.0 * s + ph[0][5]).sin();
            rows.push(Row2::new([2.0 * ds, 1.0], 0.2 * x_hi, x_hi));
            let c = match i % 3 {
                0 => [0.0, 1.0],
                1 => [0.0, -1.0],
                _ => [-2.0 * ds, -1.0],
            };
            Lp2Case {
                c,
                rows,
                bounds: [[-INF, INF], [0.0, INF]],
            }
        })
        .collect()
}

/// A dense LP in row-major storage.
pub struct DenseCase {
    pub c: Vec<Real>,
    pub a: Vec<Real>,
    pub lo: Vec<Real>,
    pub hi: Vec<Real>,
    pub vlo: Vec<Real>,
    pub vhi: Vec<Real>,
}

impl DenseCase {
    pub fn problem(&self) -> DenseProblem<'_> {
        DenseProblem {
            c: &self.c,
            a: &self.a,
            row_lo: &self.lo,
            row_hi: &self.hi,
            var_lo: &self.vlo,
            var_hi: &self.vhi,
        }
    }
}

/// A smooth sequence of feasible, bounded dense LPs (`n` variables, `m` rows: random dense
/// rows, two-sided or one-sided around a feasible center, a few equalities when `n > 2`; a box
/// on the variables), changing slightly from one to the next like a planner's gridpoints.
pub fn dense_path(n: usize, m: usize, seed: u64, len: usize) -> Vec<DenseCase> {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    let base: Vec<Real> = (0..m * n).map(|_| r.random_range(-1.0..1.0)).collect();
    let wig: Vec<Real> = (0..m * n)
        .map(|_| r.random_range(0.0..std::f64::consts::TAU))
        .collect();
    let width: Vec<Real> = (0..m).map(|_| r.random_range(0.5..3.0)).collect();
    let kind: Vec<u8> = (0..m)
        .map(|k| {
            if n > 2 && k < n / 3 {
                3
            } else {
                r.random_range(0..3)
            }
        })
        .collect();
    let c: Vec<Real> = (0..n).map(|_| r.random_range(-1.0..1.0)).collect();
    (0..len)
        .map(|i| {
            let s = i as Real / len as Real;
            let a: Vec<Real> = base
                .iter()
                .zip(&wig)
                .map(|(b, w)| b + 0.2 * (3.0 * s + w).sin())
                .collect();
            let center: Vec<Real> = (0..n).map(|j| 0.5 * (2.0 * s + j as Real).sin()).collect();
            let mut lo = Vec::with_capacity(m);
            let mut hi = Vec::with_capacity(m);
            for k in 0..m {
                let at: Real = (0..n).map(|j| a[k * n + j] * center[j]).sum();
                let w = width[k];
                let (l, h) = match kind[k] {
                    0 => (-INF, at + w),
                    1 => (at - w, INF),
                    2 => (at - w, at + w),
                    _ => (at, at),
                };
                lo.push(l);
                hi.push(h);
            }
            DenseCase {
                c: c.clone(),
                a,
                lo,
                hi,
                vlo: vec![-10.0; n],
                vhi: vec![10.0; n],
            }
        })
        .collect()
}
