//! Random dense LPs (n up to 15, m up to 60) cross-checked against the independent pure-Rust
//! LP solver `microlp`, including infeasible, unbounded and degenerate instances; and warm
//! starts checked against cold solves on sequences of slightly perturbed problems.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;
use common::*;
use microlp::{ComparisonOp, Error, OptimizationDirection, Problem};
use rand::Rng;
use tandem_lp::{DenseLp, DenseSettings, DenseSolution, DenseStatus, Real};

#[derive(Debug, PartialEq)]
enum Reference {
    Optimal(Real),
    Infeasible,
    Unbounded,
    Failed,
}

fn microlp(lp: &Lp) -> Reference {
    let mut p = Problem::new(OptimizationDirection::Minimize);
    let vars: Vec<_> = (0..lp.n)
        .map(|j| p.add_var(lp.c[j], (lp.vlo[j], lp.vhi[j])))
        .collect();
    for k in 0..lp.m() {
        let expr: Vec<_> = (0..lp.n)
            .filter(|&j| lp.row(k)[j] != 0.0)
            .map(|j| (vars[j], lp.row(k)[j]))
            .collect();
        if lp.lo[k] == lp.hi[k] {
            p.add_constraint(expr.as_slice(), ComparisonOp::Eq, lp.lo[k]);
            continue;
        }
        if lp.lo[k] > -INF {
            p.add_constraint(expr.as_slice(), ComparisonOp::Ge, lp.lo[k]);
        }
        if lp.hi[k] < INF {
            p.add_constraint(expr.as_slice(), ComparisonOp::Le, lp.hi[k]);
        }
    }
    match p.solve() {
        Ok(out) => match out.into_solution() {
            Ok(sol) => Reference::Optimal(sol.objective()),
            Err(_) => Reference::Failed,
        },
        Err(Error::Infeasible) => Reference::Infeasible,
        Err(Error::Unbounded) => Reference::Unbounded,
        Err(_) => Reference::Failed,
    }
}

/// Checks our answer against microlp's: the same status, the same optimal value (within 1e-6
/// of the objective's scale) with a valid certificate, a feasible point and a descent ray when
/// unbounded. Returns which count it adds to: optimal, infeasible, unbounded, microlp failed.
fn check_against_microlp(
    lp: &Lp,
    sol: &DenseSolution,
    reference: &Reference,
    ctx: &dyn Fn() -> String,
) -> usize {
    match reference {
        Reference::Optimal(f) => {
            assert_eq!(sol.status, DenseStatus::Optimal, "{}", ctx());
            let s = obj_scale(lp, sol.y);
            assert!((sol.objective - f).abs() <= 1e-6 * s, "{}", ctx());
            check_certificate(lp, sol, ctx);
            0
        }
        Reference::Infeasible => {
            assert_eq!(sol.status, DenseStatus::Infeasible, "{}", ctx());
            1
        }
        Reference::Unbounded => {
            assert_eq!(sol.status, DenseStatus::Unbounded, "{}", ctx());
            let v = lp.max_rel_violation(sol.y);
            assert!(v <= DENSE_FEAS, "{}", ctx());
            assert!(lp.objective(sol.ray) < 0.0, "{}", ctx());
            2
        }
        Reference::Failed => 3,
    }
}

#[test]
fn random_problems_match_microlp() {
    let mut ws = DenseLp::new(15, 60);
    let st = DenseSettings::default();
    let cases = cases(1500);
    let mut counts = [0usize; 4];
    let mut iters_total = 0usize;
    for i in 0..cases {
        let seed = 300_000 + i as u64;
        let mut r = rng(seed);
        let n = 1 + r.random_range(0..15);
        let m = 1 + r.random_range(0..60);
        let kind = [Kind::Boxed, Kind::Open, Kind::Degenerate][i % 3];
        let lp = random_lp(&mut r, n, m, kind);
        let reference = microlp(&lp);
        let sol = ws.solve(&lp.problem(), &st).unwrap();
        iters_total += sol.iterations;
        let ctx = || format!("seed {seed}: {lp:?}\nours {sol:?}\nmicrolp {reference:?}");
        counts[check_against_microlp(&lp, &sol, &reference, &ctx)] += 1;
    }
    eprintln!(
        "vs microlp: optimal {}, infeasible {}, unbounded {}, microlp failed {}; mean iterations {:.1}",
        counts[0],
        counts[1],
        counts[2],
        counts[3],
        iters_total as Real / cases as Real
    );
    assert!(
        counts[0] > 0 && counts[1] > 0 && counts[2] > 0,
        "{counts:?}"
    );
    assert!(
        counts[3] * 100 <= cases,
        "microlp failed too often: {counts:?}"
    );
}

#[test]
fn warm_start_matches_cold_on_perturbed_sequences() {
    let mut cold = DenseLp::new(15, 60);
    let mut warm = DenseLp::new(15, 60);
    let st = DenseSettings::default();
    let sequences = cases(1500) / 10;
    let (mut it_cold, mut it_warm, mut used) = (0usize, 0usize, 0usize);
    for i in 0..sequences {
        let seed = 500_000 + i as u64;
        let mut r = rng(seed);
        let n = 2 + r.random_range(0..12);
        let m = n + r.random_range(0..40);
        let mut lp = random_lp(&mut r, n, m, Kind::Boxed);
        for step in 0..10 {
            // perturb data slightly, as between consecutive gridpoints
            for x in lp.a.iter_mut() {
                *x *= 1.0 + 0.01 * r.random_range(-1.0..1.0);
            }
            for b in lp.hi.iter_mut().chain(lp.lo.iter_mut()) {
                if b.is_finite() {
                    *b += 0.01 * r.random_range(-1.0..1.0);
                }
            }
            for k in 0..lp.m() {
                if lp.lo[k] > lp.hi[k] {
                    lp.hi[k] = lp.lo[k];
                }
            }
            let c = cold.solve(&lp.problem(), &st).unwrap();
            let (cs, cf, ci) = (c.status, c.objective, c.iterations);
            let w = warm.solve_warm(&lp.problem(), &st).unwrap();
            let ctx = || format!("seed {seed} step {step}: {lp:?}\nwarm {w:?}");
            assert_eq!(w.status, cs, "{}", ctx());
            if cs == DenseStatus::Optimal {
                let s = obj_scale(&lp, w.y);
                assert!((w.objective - cf).abs() <= 1e-8 * s, "{}", ctx());
                check_certificate(&lp, &w, &ctx);
                it_cold += ci;
                it_warm += w.iterations;
                used += usize::from(w.warm_started);
            }
        }
    }
    eprintln!(
        "optimal solves: cold iterations {it_cold}, warm iterations {it_warm}, warm starts used {used}"
    );
    assert!(used > 0);
}

#[test]
fn largest_sizes_match_microlp() {
    // The upper end of the intended sizes: n up to 40, m up to 200.
    let mut ws = DenseLp::new(40, 200);
    let st = DenseSettings::default();
    let cases = cases(1500) / 25;
    let mut counts = [0usize; 4];
    for i in 0..cases {
        let seed = 900_000 + i as u64;
        let mut r = rng(seed);
        let n = 20 + r.random_range(0..21);
        let m = 100 + r.random_range(0..101);
        let kind = [Kind::Boxed, Kind::Open, Kind::Degenerate][i % 3];
        let lp = random_lp(&mut r, n, m, kind);
        let reference = microlp(&lp);
        let sol = ws.solve(&lp.problem(), &st).unwrap();
        let ctx = || {
            format!(
                "seed {seed}: n {n} m {m}\nours {:?} after {} iterations\nmicrolp {reference:?}",
                sol.status, sol.iterations
            )
        };
        counts[check_against_microlp(&lp, &sol, &reference, &ctx)] += 1;
    }
    eprintln!(
        "large vs microlp: optimal {}, infeasible {}, unbounded {}, microlp failed {}",
        counts[0], counts[1], counts[2], counts[3]
    );
    assert!(counts[0] > 0, "{counts:?}");
    assert!(
        counts[3] * 10 <= cases.max(10),
        "microlp failed too often: {counts:?}"
    );
}
