//! Benchmarks of the 2-variable LP (TOPP-RA-like rows) and the dense LP.
//!
//! Run: `cargo bench -p tandem-lp --bench lp`.
//! Every figure is the time of one LP (criterion's throughput is set to the number of LPs per
//! iteration, so read the "time" divided by that count, or the reported elements/s).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{INF, dense_path, lp2_path};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use tandem_lp::{
    Active, DenseLp, DenseSettings, DenseStatus, Lp2Settings, Real, solve_lp2, solve_lp2_warm,
};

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
