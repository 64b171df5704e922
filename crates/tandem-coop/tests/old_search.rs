#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! OLD's line search (Algorithms 4.1 to 4.4) and the n-arm search on the simplex against brute
//! force on random rows of the share model.

use tandem_coop::shares::*;
use tandem_model::sample::SplitMix64;

fn cases() -> usize {
    tandem_fixtures::random_cases(300) as usize
}

fn random_rows(r: &mut SplitMix64, n_arms: usize, per_arm: usize) -> Vec<ShareRow> {
    let mut rows = Vec::new();
    for arm in 0..n_arms {
        for _ in 0..per_arm {
            let t = r.uniform(5.0, 15.0);
            rows.push(ShareRow {
                d0: r.uniform(-2.0, 2.0),
                d1: r.uniform(-1.5, 1.5),
                n0: r.uniform(-4.0, 4.0),
                n1: r.uniform(-8.0, 8.0),
                lo: -t,
                hi: t,
                arm,
                index: rows.len(),
            });
        }
    }
    rows
}

/// `[g, f]` at fixed shares, or None.
fn interval(rows: &[ShareRow], alpha: &[f64]) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for r in rows {
        let a = alpha[r.arm];
        let den = r.d0 + r.d1 * a;
        let num = r.n0 + r.n1 * a;
        if den == 0.0 {
            if num < r.lo || num > r.hi {
                return None;
            }
            continue;
        }
        let (x, y) = ((r.lo - num) / den, (r.hi - num) / den);
        let (l, h) = if den > 0.0 { (x, y) } else { (y, x) };
        lo = lo.max(l);
        hi = hi.min(h);
    }
    (lo <= hi + 1e-9 * lo.abs().max(hi.abs()).max(1.0)).then_some((lo, hi))
}

/// Brute force on the two-arm segment: the largest f(alpha) with g <= f over a fine grid,
/// refined by golden-section-free local sampling.
fn brute_two(rows: &[ShareRow]) -> Option<(f64, f64)> {
    let m = 20_000;
    let mut best: Option<(f64, f64)> = None;
    for k in 0..=m {
        let a = k as f64 / m as f64;
        if let Some((_, f)) = interval(rows, &[a, 1.0 - a])
            && best.is_none_or(|b| f > b.1)
        {
            best = Some((a, f));
        }
    }
    // Local refinement around the best grid point.
    let (mut a0, mut f0) = best?;
    let mut h = 1.0 / m as f64;
    for _ in 0..60 {
        for a in [a0 - h, a0 + h] {
            if (0.0..=1.0).contains(&a)
                && let Some((_, f)) = interval(rows, &[a, 1.0 - a])
                && f > f0
            {
                a0 = a;
                f0 = f;
            }
        }
        h *= 0.7;
    }
    Some((a0, f0))
}

#[test]
fn line_search_matches_brute_force_and_both_algorithms_agree() {
    let mut r = SplitMix64::new(7);
    let (mut compared, mut poles) = (0, 0);
    for _ in 0..cases() {
        let rows = random_rows(&mut r, 2, 3);
        if rows.iter().any(|w| {
            let (d0, d1) = if w.arm == 0 {
                (w.d0, w.d1)
            } else {
                (w.d0 + w.d1, -w.d1)
            };
            d1 != 0.0 && (0.0..1.0).contains(&(-d0 / d1))
        }) {
            poles += 1;
        }
        let brute = brute_two(&rows);
        for sign in [1.0, -1.0] {
            let mirrored: Vec<ShareRow> = if sign > 0.0 {
                rows.clone()
            } else {
                rows.iter()
                    .map(|w| ShareRow {
                        d0: -w.d0,
                        d1: -w.d1,
                        ..*w
                    })
                    .collect()
            };
            let brute = if sign > 0.0 {
                brute
            } else {
                brute_two(&mirrored)
            };
            let a = line_search_max(&rows, sign, OldAlgorithm::CandidatePoints);
            let b = line_search_max(&rows, sign, OldAlgorithm::MinimumCurve);
            let mut warm = Vec::new();
            let c = simplex_max(&rows, 2, sign, &mut warm, &ShareSettings::default());
            match (brute, &a) {
                (None, ShareBound::Inadmissible { .. }) => {}
                (Some((_, fb)), ShareBound::Bounded { u, alpha, .. }) => {
                    compared += 1;
                    let tol = 1e-7 * fb.abs().max(1.0);
                    assert!(
                        *u >= fb - tol,
                        "line search {u} below brute force {fb}: {rows:?}"
                    );
                    assert!(
                        *u <= fb + 1e-3 * fb.abs().max(1.0),
                        "line search {u} above brute force {fb}"
                    );
                    // The bound is attained: admissible at the returned shares.
                    let (g, f) = interval(&mirrored, alpha).expect("admissible shares");
                    assert!(
                        g <= f + 1e-9 * f.abs().max(1.0)
                            && (f - u).abs() <= 1e-9 * u.abs().max(1.0)
                    );
                    let ShareBound::Bounded { u: ub, .. } = b else {
                        panic!("algorithm 4.2 disagrees: {b:?}");
                    };
                    assert!(
                        (ub - u).abs() <= 1e-9 * u.abs().max(1.0),
                        "4.2 {ub} vs 4.3 {u}"
                    );
                    let ShareBound::Bounded { u: uc, .. } = c else {
                        panic!("simplex search disagrees: {c:?}");
                    };
                    assert!(
                        (uc - u).abs() <= 1e-9 * u.abs().max(1.0),
                        "simplex {uc} vs line {u}"
                    );
                }
                (x, y) => {
                    // Unbounded cases and grid misses are rare; they must agree on admissibility.
                    assert!(
                        matches!(y, ShareBound::Unbounded) || x.is_none(),
                        "brute {x:?} vs line search {y:?}"
                    );
                }
            }
        }
    }
    println!("{compared} bounds compared, {poles} problems with a pole in (0, 1)");
    assert!(compared > cases());
    assert!(poles > cases() / 10);
}

#[test]
fn the_minimum_curve_is_the_lower_envelope() {
    let mut r = SplitMix64::new(9);
    for _ in 0..cases() {
        let funs: Vec<BoundFunction> = (0..6)
            .map(|k| BoundFunction {
                h: r.uniform(5.0, 15.0),
                d0: r.uniform(1.0, 3.0),
                d1: r.uniform(-0.9, 0.9),
                n0: r.uniform(-4.0, 4.0),
                n1: r.uniform(-8.0, 8.0),
                row: k,
            })
            .collect();
        let curve = minimum_curve(&funs, 0.0, 1.0);
        assert_eq!(curve.first().unwrap().from, 0.0);
        assert!((curve.last().unwrap().to - 1.0).abs() < 1e-12);
        for w in curve.windows(2) {
            assert!((w[0].to - w[1].from).abs() < 1e-15);
        }
        for k in 0..=200 {
            let a = k as f64 / 200.0;
            let piece = curve.iter().find(|p| a >= p.from && a <= p.to).unwrap();
            let m = funs.iter().map(|f| f.at(a)).fold(f64::INFINITY, f64::min);
            assert!((piece.function.at(a) - m).abs() <= 1e-9 * m.abs().max(1.0));
        }
    }
}

#[test]
fn simplex_search_matches_a_fine_lattice_for_three_arms() {
    let mut r = SplitMix64::new(11);
    let mut compared = 0;
    for _ in 0..cases() / 3 {
        let rows = random_rows(&mut r, 3, 3);
        let mut warm = Vec::new();
        let b = simplex_max(&rows, 3, 1.0, &mut warm, &ShareSettings::default());
        let div = 200;
        let mut best: Option<f64> = None;
        for i in 0..=div {
            for j in 0..=div - i {
                let a = [
                    i as f64 / div as f64,
                    j as f64 / div as f64,
                    (div - i - j) as f64 / div as f64,
                ];
                if let Some((_, f)) = interval(&rows, &a) {
                    best = Some(best.map_or(f, |v: f64| v.max(f)));
                }
            }
        }
        match (best, b) {
            (Some(fb), ShareBound::Bounded { u, alpha, .. }) => {
                compared += 1;
                assert!(u >= fb - 1e-7 * fb.abs().max(1.0), "{u} < lattice {fb}");
                assert!(u <= fb + 0.05 * fb.abs().max(1.0), "{u} >> lattice {fb}");
                let (g, f) = interval(&rows, &alpha).expect("admissible");
                assert!(g <= f + 1e-9 && f >= u - 1e-9 * u.abs().max(1.0));
                assert!((alpha.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            }
            (None, ShareBound::Inadmissible { .. }) => {}
            (x, y) => assert!(
                matches!(y, ShareBound::Unbounded) || x.is_none(),
                "{x:?} vs {y:?}"
            ),
        }
    }
    assert!(compared > cases() / 6, "{compared}");
}
