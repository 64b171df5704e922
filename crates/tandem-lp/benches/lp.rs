//! Benchmarks of the 2-variable LP (TOPP-RA-like rows) and the dense LP.
//!
//! Run: `CARGO_TARGET_DIR=/work/target-lp cargo bench -p tandem-lp --bench lp`.
//! Every figure is the time of one LP (criterion's throughput is set to the number of LPs per
//! iteration, so read the "time" divided by that count, or the reported elements/s).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use tandem_lp::{
    Active, DenseLp, DenseProblem, DenseSettings, DenseStatus, Lp2Settings, Real, Row2, solve_lp2,
    solve_lp2_warm,
};

const INF: Real = Real::INFINITY;
/// Gridpoints per simulated path.
const GRID: usize = 200;

/// One gridpoint's LP of the reachability planner: variables `(u, x) = (sddot, sdot^2)`.
struct Lp2Case {
    c: [Real; 2],
    rows: Vec<Row2>,
    bounds: [[Real; 2]; 2],
}

/// A smooth path of TOPP-RA-like LPs with `m` rows each: per joint a velocity row
/// `q'^2 x <= v^2`, an acceleration row `|q' u + q'' x| <= a` and a torque row
/// `|m u + b x + g| <= tau`, with coefficients varying smoothly along `s`, plus the row
/// `x_lo <= x + 2 ds u <= x_hi` of the next controllable set. Objectives alternate between the
/// backward pass's min / max of `x` and the forward pass's max of `x + 2 ds u`.
fn lp2_path(m: usize, seed: u64) -> Vec<Lp2Case> {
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

fn bench_lp2(c: &mut Criterion) {
    let st = Lp2Settings::default();
    let mut group = c.benchmark_group("lp2");
    for m in [10, 30, 60] {
        let cases = lp2_path(m, 7 + m as u64);
        let optimal = cases
            .iter()
            .filter(|k| {
                let s = solve_lp2(k.c, &k.rows, k.bounds, &st).unwrap();
                s.status == tandem_lp::Lp2Status::Optimal
            })
            .count();
        eprintln!("lp2 m={m}: {optimal} of {} LPs optimal", cases.len());
        group.throughput(Throughput::Elements(cases.len() as u64));
        group.bench_with_input(BenchmarkId::new("cold", m), &cases, |b, cases| {
            b.iter(|| {
                let mut acc = 0.0;
                for k in cases {
                    let s = solve_lp2(black_box(k.c), black_box(&k.rows), k.bounds, &st).unwrap();
                    acc += s.y[1];
                }
                acc
            })
        });
        // Warm: the hint is the active set of the same objective at the previous gridpoint,
        // as a planner sweeping the grid would pass it.
        group.bench_with_input(BenchmarkId::new("warm", m), &cases, |b, cases| {
            b.iter(|| {
                let mut acc = 0.0;
                let mut hints = [[Active::None; 2]; 3];
                for (i, k) in cases.iter().enumerate() {
                    let h = &mut hints[i % 3];
                    let s = solve_lp2_warm(black_box(k.c), black_box(&k.rows), k.bounds, *h, &st)
                        .unwrap();
                    *h = s.active;
                    acc += s.y[1];
                }
                acc
            })
        });
    }
    group.finish();
}

/// A dense LP in row-major storage.
struct DenseCase {
    c: Vec<Real>,
    a: Vec<Real>,
    lo: Vec<Real>,
    hi: Vec<Real>,
    vlo: Vec<Real>,
    vhi: Vec<Real>,
}

impl DenseCase {
    fn problem(&self) -> DenseProblem<'_> {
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
fn dense_path(n: usize, m: usize, seed: u64, len: usize) -> Vec<DenseCase> {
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

fn bench_dense(c: &mut Criterion) {
    let st = DenseSettings::default();
    let mut group = c.benchmark_group("dense");
    for n in [2, 6, 13] {
        for m in [30, 60] {
            let cases = dense_path(n, m, 100 + (n * m) as u64, 50);
            let mut ws = DenseLp::new(n, m);
            let (mut it_cold, mut it_warm) = (0, 0);
            for k in &cases {
                let s = ws.solve(&k.problem(), &st).unwrap();
                assert_eq!(s.status, DenseStatus::Optimal);
                it_cold += s.iterations;
            }
            for k in &cases {
                it_warm += ws.solve_warm(&k.problem(), &st).unwrap().iterations;
            }
            eprintln!(
                "dense n={n} m={m}: mean iterations cold {:.1}, warm {:.1}",
                it_cold as Real / cases.len() as Real,
                it_warm as Real / cases.len() as Real
            );
            let id = format!("n{n}_m{m}");
            group.throughput(Throughput::Elements(cases.len() as u64));
            group.bench_with_input(BenchmarkId::new("cold", &id), &cases, |b, cases| {
                b.iter(|| {
                    let mut acc = 0.0;
                    for k in cases {
                        acc += ws.solve(black_box(&k.problem()), &st).unwrap().objective;
                    }
                    acc
                })
            });
            group.bench_with_input(BenchmarkId::new("warm", &id), &cases, |b, cases| {
                b.iter(|| {
                    let mut acc = 0.0;
                    for k in cases {
                        acc += ws
                            .solve_warm(black_box(&k.problem()), &st)
                            .unwrap()
                            .objective;
                    }
                    acc
                })
            });
        }
    }
    group.finish();
}

/// The same dense LPs solved by `microlp` (a general sparse LP solver, the tests' independent
/// reference), to show what a general crate costs at this size.
fn bench_microlp(c: &mut Criterion) {
    use microlp::{ComparisonOp, OptimizationDirection, Problem};
    let mut group = c.benchmark_group("microlp");
    for (n, m) in [(2, 30), (6, 30), (13, 60)] {
        let cases = dense_path(n, m, 100 + (n * m) as u64, 50);
        group.throughput(Throughput::Elements(cases.len() as u64));
        let id = format!("n{n}_m{m}");
        group.bench_with_input(BenchmarkId::new("solve", &id), &cases, |b, cases| {
            b.iter(|| {
                let mut acc = 0.0;
                for k in cases {
                    let mut p = Problem::new(OptimizationDirection::Minimize);
                    let vars: Vec<_> = (0..n)
                        .map(|j| p.add_var(k.c[j], (k.vlo[j], k.vhi[j])))
                        .collect();
                    for r in 0..m {
                        let expr: Vec<_> = (0..n).map(|j| (vars[j], k.a[r * n + j])).collect();
                        if k.lo[r] == k.hi[r] {
                            p.add_constraint(expr.as_slice(), ComparisonOp::Eq, k.lo[r]);
                            continue;
                        }
                        if k.lo[r] > -INF {
                            p.add_constraint(expr.as_slice(), ComparisonOp::Ge, k.lo[r]);
                        }
                        if k.hi[r] < INF {
                            p.add_constraint(expr.as_slice(), ComparisonOp::Le, k.hi[r]);
                        }
                    }
                    let sol = p.solve().unwrap().into_solution().unwrap();
                    acc += sol.objective();
                }
                acc
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_lp2, bench_dense, bench_microlp);
criterion_main!(benches);
