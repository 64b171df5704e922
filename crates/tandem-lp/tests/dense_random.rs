//! Random dense LPs cross-checked against `solve_lp2` (n = 2) and brute-force vertex
//! enumeration (n <= 4); optimality certificates (duals) checked on every optimal answer.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;
use common::*;
use tandem_lp::{DenseLp, DenseSettings, DenseStatus, Lp2Settings, Lp2Status, Real, solve_lp2};

fn check_against_brute(lp: &Lp, seed: u64, ws: &mut DenseLp, stats: &mut [usize; 4]) {
    let st = DenseSettings::default();
    let sol = ws.solve(&lp.problem(), &st).unwrap();
    let loose = brute(lp, 1e-7);
    let tight = brute(lp, 1e-12);
    let ctx = || format!("seed {seed}: {lp:?}\nsolution {sol:?}\nloose {loose:?} tight {tight:?}");
    match (&loose, &tight) {
        (Brute::Infeasible, Brute::Infeasible) => {
            assert_eq!(sol.status, DenseStatus::Infeasible, "{}", ctx());
            assert!(sol.culprit.is_some(), "{}", ctx());
            stats[0] += 1;
        }
        (Brute::Unbounded, Brute::Unbounded) => {
            assert_eq!(sol.status, DenseStatus::Unbounded, "{}", ctx());
            assert!(lp.max_rel_violation(sol.y) <= DENSE_FEAS, "{}", ctx());
            assert!(lp.objective(sol.ray) < 0.0, "{}", ctx());
            let rn = sol.ray.iter().fold(0.0, |a: Real, x| a.max(x.abs()));
            let far: Vec<Real> = sol
                .y
                .iter()
                .zip(sol.ray)
                .map(|(y, d)| y + 1e3 / rn * d)
                .collect();
            assert!(lp.max_rel_violation(&far) <= 1e-8, "{}", ctx());
            stats[1] += 1;
        }
        (Brute::Optimal(fl), Brute::Optimal(ft)) => {
            assert_eq!(sol.status, DenseStatus::Optimal, "{}", ctx());
            let s = obj_scale(lp, sol.y);
            assert!(sol.objective <= ft + 1e-8 * s, "{}", ctx());
            assert!(sol.objective >= fl - 1e-8 * s, "{}", ctx());
            check_certificate(lp, &sol, &ctx);
            stats[2] += 1;
        }
        _ => stats[3] += 1,
    }
}

fn run_brute(n: usize, kind: Kind, seed0: u64, default_cases: usize, max_m: usize) -> [usize; 4] {
    let mut ws = DenseLp::new(n, max_m);
    let mut stats = [0; 4];
    let cases = cases(default_cases);
    for i in 0..cases {
        let seed = seed0 + i as u64;
        let mut r = rng(seed);
        let m = 1 + i % max_m;
        let lp = random_lp(&mut r, n, m, kind);
        if !pointed(&lp) {
            continue;
        }
        check_against_brute(&lp, seed, &mut ws, &mut stats);
    }
    eprintln!(
        "n={n} {kind:?}: infeasible {}, unbounded {}, optimal {}, borderline skipped {}",
        stats[0], stats[1], stats[2], stats[3]
    );
    assert!(
        stats[3] * 100 <= cases,
        "too many borderline instances: {stats:?}"
    );
    assert!(stats[2] > 0);
    stats
}

#[test]
fn n3_boxed_matches_brute_force() {
    run_brute(3, Kind::Boxed, 7_000, 600, 14);
}

#[test]
fn n3_open_matches_brute_force() {
    let s = run_brute(3, Kind::Open, 17_000, 600, 14);
    assert!(s[1] > 0, "{s:?}");
}

#[test]
fn n4_mixed_matches_brute_force() {
    run_brute(4, Kind::Boxed, 27_000, 200, 10);
    let s = run_brute(4, Kind::Open, 37_000, 200, 10);
    assert!(s[1] > 0, "{s:?}");
    run_brute(4, Kind::Degenerate, 47_000, 200, 10);
}

#[test]
fn n2_matches_solve_lp2() {
    let mut ws = DenseLp::new(2, 60);
    let st = DenseSettings::default();
    let st2 = Lp2Settings::default();
    let mut counts = [0usize; 3];
    let cases = cases(3000);
    for i in 0..cases {
        let seed = 60_000 + i as u64;
        let mut r = rng(seed);
        let kind = [Kind::Boxed, Kind::Open, Kind::Degenerate][i % 3];
        let lp = random_lp(&mut r, 2, 1 + i % 60, kind);
        let s2 = solve_lp2([lp.c[0], lp.c[1]], &lp.rows2(), lp.bounds2(), &st2).unwrap();
        let sd = ws.solve(&lp.problem(), &st).unwrap();
        let ctx = || format!("seed {seed}: {lp:?}\nlp2 {s2:?}\ndense {sd:?}");
        let expected = match s2.status {
            Lp2Status::Optimal => DenseStatus::Optimal,
            Lp2Status::Infeasible => DenseStatus::Infeasible,
            Lp2Status::Unbounded => DenseStatus::Unbounded,
        };
        if expected != sd.status {
            // Only acceptable where feasibility is decided inside the tolerance band.
            let b = brute(&lp, 1e-7) != brute(&lp, 1e-12);
            assert!(b, "status differs: {}", ctx());
            continue;
        }
        counts[match sd.status {
            DenseStatus::Optimal => 0,
            DenseStatus::Infeasible => 1,
            _ => 2,
        }] += 1;
        if sd.status == DenseStatus::Optimal {
            let s = obj_scale(&lp, sd.y);
            assert!((sd.objective - s2.objective).abs() <= 1e-8 * s, "{}", ctx());
            check_certificate(&lp, &sd, &ctx);
        }
    }
    eprintln!(
        "n=2 vs lp2: optimal {}, infeasible {}, unbounded {}",
        counts[0], counts[1], counts[2]
    );
    assert!(counts.iter().all(|&c| c > 0), "{counts:?}");
}
