//! Random 2-variable LPs cross-checked against brute-force vertex enumeration.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;
use common::*;
use tandem_lp::{Lp2Settings, Lp2Status, Real, solve_lp2, solve_lp2_warm};

/// Tolerance of the solver's answer: twice the feasibility tolerance (the solver may sit on a
/// tolerance-widened boundary) of its own settings.
const FEAS: Real = 2.0 * 1e-10;

fn check(lp: &Lp, seed: u64, stats: &mut [usize; 5]) {
    let st = Lp2Settings::default();
    let rows = lp.rows2();
    let c = [lp.c[0], lp.c[1]];
    let sol = solve_lp2(c, &rows, lp.bounds2(), &st).unwrap();
    // Reference with a looser and a tighter tolerance: the solver must lie between them.
    let loose = brute(lp, 1e-7);
    let tight = brute(lp, 1e-12);
    let ctx = || format!("seed {seed}: {lp:?}\nsolution {sol:?}\nloose {loose:?} tight {tight:?}");
    match (&loose, &tight) {
        (Brute::Infeasible, Brute::Infeasible) => {
            assert_eq!(sol.status, Lp2Status::Infeasible, "{}", ctx());
            assert!(sol.culprit.is_some(), "{}", ctx());
            stats[0] += 1;
        }
        (Brute::Unbounded, Brute::Unbounded) => {
            assert_eq!(sol.status, Lp2Status::Unbounded, "{}", ctx());
            assert!(lp.max_rel_violation(&sol.y) <= FEAS, "{}", ctx());
            assert!(lp.objective(&sol.ray) < 0.0, "{}", ctx());
            // the ray stays feasible
            let far = [sol.y[0] + 1e3 * sol.ray[0], sol.y[1] + 1e3 * sol.ray[1]];
            assert!(lp.max_rel_violation(&far) <= 1e-9, "{}", ctx());
            assert!(sol.objective == Real::NEG_INFINITY);
            stats[1] += 1;
        }
        (Brute::Optimal(fl), Brute::Optimal(ft)) => {
            assert_eq!(sol.status, Lp2Status::Optimal, "{}", ctx());
            let v = lp.max_rel_violation(&sol.y);
            assert!(v <= FEAS, "violation {v}: {}", ctx());
            let s = obj_scale(lp, &sol.y);
            assert!(sol.objective <= ft + 1e-9 * s, "{}", ctx());
            assert!(sol.objective >= fl - 1e-9 * s, "{}", ctx());
            stats[2] += 1;
        }
        _ => {
            // Borderline instance (feasibility decided within the tolerance band): skipped.
            stats[3] += 1;
            return;
        }
    }
    // The warm start with the solution's own active set gives the same answer.
    let warm = solve_lp2_warm(c, &rows, lp.bounds2(), sol.active, &st).unwrap();
    assert_eq!(warm.status, sol.status, "{}", ctx());
    if sol.status == Lp2Status::Optimal {
        let s = obj_scale(lp, &sol.y);
        assert!(
            (warm.objective - sol.objective).abs() <= 1e-9 * s,
            "warm {warm:?}\n{}",
            ctx()
        );
        assert!(lp.max_rel_violation(&warm.y) <= FEAS, "{}", ctx());
        stats[4] += 1;
    }
}

fn run(kind: Kind, seed0: u64, default_cases: usize) -> [usize; 5] {
    let mut stats = [0; 5];
    let cases = cases(default_cases);
    for i in 0..cases {
        let seed = seed0 + i as u64;
        let mut r = rng(seed);
        let m = 2 + (i % 40);
        let lp = random_lp(&mut r, 2, m, kind);
        if !pointed(&lp) {
            continue;
        }
        check(&lp, seed, &mut stats);
    }
    eprintln!(
        "{kind:?}: infeasible {}, unbounded {}, optimal {}, borderline skipped {}, warm {}",
        stats[0], stats[1], stats[2], stats[3], stats[4]
    );
    assert!(
        stats[3] * 100 <= cases,
        "too many borderline instances: {stats:?}"
    );
    stats
}

#[test]
fn boxed_random_problems_match_brute_force() {
    let s = run(Kind::Boxed, 1000, 3000);
    assert!(s[0] > 0 && s[2] > 0, "{s:?}");
}

#[test]
fn open_random_problems_match_brute_force() {
    let s = run(Kind::Open, 50_000, 3000);
    assert!(s[0] > 0 && s[1] > 0 && s[2] > 0, "{s:?}");
}

#[test]
fn degenerate_random_problems_match_brute_force() {
    let s = run(Kind::Degenerate, 90_000, 2000);
    assert!(s[2] > 0, "{s:?}");
}
