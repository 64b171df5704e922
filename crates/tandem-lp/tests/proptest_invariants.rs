//! Property tests: whatever the data, the answer is feasible within tolerance, no feasible
//! sample point beats it, and an Infeasible verdict is never contradicted by a sample point.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;
use common::*;
use proptest::prelude::*;
use tandem_lp::{DenseLp, DenseSettings, DenseStatus, Lp2Settings, Lp2Status, Real, Row2};

fn row2() -> impl Strategy<Value = Row2> {
    (
        -5.0..5.0f64,
        -5.0..5.0f64,
        -10.0..10.0f64,
        0.0..10.0f64,
        0..5u8,
    )
        .prop_map(|(a0, a1, lo, w, kind)| match kind {
            0 => Row2::upper([a0, a1], lo + w),
            1 => Row2::lower([a0, a1], lo),
            2 => Row2::equal([a0, a1], lo),
            _ => Row2::new([a0, a1], lo, lo + w),
        })
}

fn sample_points() -> impl Strategy<Value = Vec<[Real; 2]>> {
    prop::collection::vec(
        (-10.0..10.0f64, -10.0..10.0f64).prop_map(|(a, b)| [a, b]),
        64,
    )
}

/// A sample point strictly inside every constraint by a margin (so that tolerance questions do
/// not arise).
fn strictly_feasible(lp: &Lp, y: &[Real]) -> bool {
    lp.max_rel_violation(y) < -1e-6
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(512) as u32))]

    #[test]
    fn lp2_answer_is_feasible_and_unbeaten(
        rows in prop::collection::vec(row2(), 0..24),
        c in (-1.0..1.0f64, -1.0..1.0f64),
        pts in sample_points(),
    ) {
        let bounds = [[-10.0, 10.0], [-10.0, 10.0]];
        let c = [c.0, c.1];
        let lp = Lp::from_rows2(c, &rows, bounds);
        let sol = tandem_lp::solve_lp2(c, &rows, bounds, &Lp2Settings::default()).unwrap();
        prop_assert_ne!(sol.status, Lp2Status::Unbounded);
        if sol.status == Lp2Status::Optimal {
            prop_assert!(lp.max_rel_violation(&sol.y) <= 2e-10, "{:?}", sol);
            let s = obj_scale(&lp, &sol.y);
            for p in &pts {
                if strictly_feasible(&lp, p) {
                    prop_assert!(sol.objective <= lp.objective(p) + 1e-12 * s, "{:?} beaten by {:?}", sol, p);
                }
            }
        } else {
            prop_assert!(sol.culprit.is_some());
            for p in &pts {
                prop_assert!(!strictly_feasible(&lp, p), "{:?} but {:?} is feasible", sol, p);
            }
        }
    }

    #[test]
    fn dense_answer_is_feasible_and_unbeaten(
        n in 1usize..8,
        m in 0usize..30,
        seed in any::<u64>(),
        c in prop::collection::vec(-1.0..1.0f64, 8),
        pts in prop::collection::vec(prop::collection::vec(-6.0..6.0f64, 8), 64),
    ) {
        let mut r = rng(seed);
        let mut lp = random_lp(&mut r, n, m, Kind::Boxed);
        lp.c = c[..n].to_vec();
        let mut ws = DenseLp::new(8, 30);
        let sol = ws.solve(&lp.problem(), &DenseSettings::default()).unwrap();
        prop_assert!(matches!(sol.status, DenseStatus::Optimal | DenseStatus::Infeasible), "{:?}", sol);
        if sol.status == DenseStatus::Optimal {
            prop_assert!(lp.max_rel_violation(sol.y) <= DENSE_FEAS, "{:?}", sol);
            let s = obj_scale(&lp, sol.y);
            for p in &pts {
                if strictly_feasible(&lp, &p[..n]) {
                    prop_assert!(sol.objective <= lp.objective(&p[..n]) + 1e-10 * s);
                }
            }
        } else {
            for p in &pts {
                prop_assert!(!strictly_feasible(&lp, &p[..n]));
            }
        }
    }
}
