//! Hand-made cases of the dense LP: degenerate vertices, duplicated rows, equalities, zero
//! rows, infeasible and unbounded problems, limits, warm starts and bad input.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;
use common::*;
use tandem_lp::{
    Active, ConstraintState, DenseLp, DenseSettings, DenseStatus, LpError, Real, Side,
};

fn st() -> DenseSettings {
    DenseSettings::default()
}

fn lp(c: &[Real], rows: &[(&[Real], Real, Real)], vlo: &[Real], vhi: &[Real]) -> Lp {
    Lp {
        n: c.len(),
        c: c.to_vec(),
        a: rows.iter().flat_map(|r| r.0.iter().copied()).collect(),
        lo: rows.iter().map(|r| r.1).collect(),
        hi: rows.iter().map(|r| r.2).collect(),
        vlo: vlo.to_vec(),
        vhi: vhi.to_vec(),
    }
}

fn close(a: &[Real], b: &[Real]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - y).abs() <= 1e-10 * (1.0 + y.abs()))
}

#[test]
fn textbook_problem_with_duals() {
    // max 3x + 5y s.t. x <= 4, 2y <= 12, 3x + 2y <= 18, x, y >= 0 -> (2, 6), 36.
    let p = lp(
        &[-3.0, -5.0],
        &[
            (&[1.0, 0.0], -INF, 4.0),
            (&[0.0, 2.0], -INF, 12.0),
            (&[3.0, 2.0], -INF, 18.0),
        ],
        &[0.0, 0.0],
        &[INF, INF],
    );
    let mut ws = DenseLp::new(2, 3);
    let s = ws.solve(&p.problem(), &st()).unwrap();
    assert_eq!(s.status, DenseStatus::Optimal);
    assert!(close(s.y, &[2.0, 6.0]), "{s:?}");
    assert!((s.objective + 36.0).abs() < 1e-12);
    // Shadow prices of the classic problem: 0, 1.5 (per unit of 2y), 1.
    assert!(close(s.row_dual, &[0.0, -1.5, -1.0]), "{s:?}");
    assert_eq!(
        s.row_state,
        &[
            ConstraintState::Inactive,
            ConstraintState::AtUpper,
            ConstraintState::AtUpper
        ]
    );
    check_certificate(&p, &s, &|| format!("{p:?}"));
}

#[test]
fn many_rows_through_one_vertex_and_duplicates() {
    // 40 rows through (1, 1, 1) in R^3 plus duplicates (scaled copies), optimum there.
    let v = [1.0, 1.0, 1.0];
    let mut rows: Vec<(Vec<Real>, Real, Real)> = Vec::new();
    for i in 0..40 {
        let t = i as Real * 0.37;
        let g = vec![
            1.0 + 0.5 * t.sin(),
            1.0 + 0.5 * (1.3 * t).cos(),
            1.0 + 0.4 * (0.7 * t).sin(),
        ];
        let b: Real = g.iter().zip(&v).map(|(a, b)| a * b).sum();
        rows.push((g.clone(), -INF, b));
        if i % 4 == 0 {
            rows.push((g.iter().map(|x| 2.0 * x).collect(), -INF, 2.0 * b));
            rows.push((g, -INF, b));
        }
    }
    let rr: Vec<(&[Real], Real, Real)> = rows.iter().map(|r| (r.0.as_slice(), r.1, r.2)).collect();
    for c in [[-1.0, -1.0, -1.0], [-1.0, -0.9, -1.1], [-1.2, -1.0, -0.95]] {
        let p = lp(&c, &rr, &[0.0; 3], &[10.0; 3]);
        let mut ws = DenseLp::new(3, rows.len());
        let s = ws.solve(&p.problem(), &st()).unwrap();
        assert_eq!(s.status, DenseStatus::Optimal, "{c:?}: {s:?}");
        assert!(close(s.y, &v), "{c:?}: {s:?}");
        check_certificate(&p, &s, &|| format!("{c:?}"));
    }
}

#[test]
fn equalities_and_fixed_variables() {
    // x + y + z == 3, x - y == 0, z fixed at 0.5 -> x = y = 1.25.
    let p = lp(
        &[1.0, 2.0, 3.0],
        &[(&[1.0, 1.0, 1.0], 3.0, 3.0), (&[1.0, -1.0, 0.0], 0.0, 0.0)],
        &[-INF, -INF, 0.5],
        &[INF, INF, 0.5],
    );
    let mut ws = DenseLp::new(3, 2);
    let s = ws.solve(&p.problem(), &st()).unwrap();
    assert_eq!(s.status, DenseStatus::Optimal, "{s:?}");
    assert!(close(s.y, &[1.25, 1.25, 0.5]), "{s:?}");
    assert_eq!(
        s.row_state,
        &[ConstraintState::Equality, ConstraintState::Equality]
    );
    assert_eq!(s.var_state[2], ConstraintState::Equality);
    check_certificate(&p, &s, &|| format!("{p:?}"));
}

#[test]
fn zero_rows() {
    let ok = lp(
        &[1.0, 1.0],
        &[(&[0.0, 0.0], -1.0, 1.0), (&[1.0, 1.0], 1.0, INF)],
        &[0.0, 0.0],
        &[5.0, 5.0],
    );
    let mut ws = DenseLp::new(2, 2);
    let s = ws.solve(&ok.problem(), &st()).unwrap();
    assert_eq!(s.status, DenseStatus::Optimal);
    assert!((s.objective - 1.0).abs() < 1e-12);
    let bad = lp(
        &[1.0, 1.0],
        &[(&[0.0, 0.0], 0.5, 1.0), (&[1.0, 1.0], 1.0, INF)],
        &[0.0, 0.0],
        &[5.0, 5.0],
    );
    let s = ws.solve(&bad.problem(), &st()).unwrap();
    assert_eq!(s.status, DenseStatus::Infeasible);
    assert_eq!(
        s.culprit,
        Some(Active::Row {
            index: 0,
            side: Side::Lower
        })
    );
}

#[test]
fn infeasible_and_unbounded() {
    // x + y <= 1 and x + y >= 3 on the positive quadrant.
    let p = lp(
        &[1.0, 0.0],
        &[(&[1.0, 1.0], -INF, 1.0), (&[1.0, 1.0], 3.0, INF)],
        &[0.0, 0.0],
        &[INF, INF],
    );
    let mut ws = DenseLp::new(2, 2);
    let s = ws.solve(&p.problem(), &st()).unwrap();
    assert_eq!(s.status, DenseStatus::Infeasible);
    assert!(matches!(s.culprit, Some(Active::Row { .. })), "{s:?}");
    assert_eq!(s.objective, INF);
    // min -x - y s.t. x - y <= 1: unbounded along a ray in the feasible set.
    let p = lp(
        &[-1.0, -1.0],
        &[(&[1.0, -1.0], -INF, 1.0)],
        &[0.0, 0.0],
        &[INF, INF],
    );
    let s = ws.solve(&p.problem(), &st()).unwrap();
    assert_eq!(s.status, DenseStatus::Unbounded);
    assert_eq!(s.objective, Real::NEG_INFINITY);
    assert!(p.objective(s.ray) < 0.0);
    let far: Vec<Real> = s.y.iter().zip(s.ray).map(|(y, d)| y + 1e6 * d).collect();
    assert!(p.max_rel_violation(&far) <= 0.0, "{s:?}");
    // Crossed variable bounds.
    let p = lp(&[1.0, 0.0], &[], &[1.0, 0.0], &[0.0, 1.0]);
    let s = ws.solve(&p.problem(), &st()).unwrap();
    assert_eq!(
        s.culprit,
        Some(Active::Bound {
            var: 0,
            side: Side::Lower
        })
    );
}

#[test]
fn free_variables_and_optimal_face_without_vertex() {
    // min y over y >= x^... (a strip): rows -1 <= x - y <= 1, objective 0 in the strip
    // direction: the optimum is a whole line; any point on it will do.
    let p = lp(
        &[1.0, -1.0],
        &[(&[1.0, -1.0], -1.0, 1.0)],
        &[-INF, -INF],
        &[INF, INF],
    );
    let mut ws = DenseLp::new(2, 2);
    let s = ws.solve(&p.problem(), &st()).unwrap();
    assert_eq!(s.status, DenseStatus::Optimal, "{s:?}");
    assert!((s.objective + 1.0).abs() < 1e-12);
    check_certificate(&p, &s, &|| format!("{p:?}"));
    // c = 0: any feasible point.
    let p = lp(
        &[0.0, 0.0],
        &[(&[1.0, 1.0], 2.0, 3.0), (&[1.0, -1.0], 0.0, 0.5)],
        &[-INF, -INF],
        &[INF, INF],
    );
    let s = ws.solve(&p.problem(), &st()).unwrap();
    assert_eq!(s.status, DenseStatus::Optimal);
    assert!(p.max_rel_violation(s.y) <= 0.0, "{s:?}");
}

#[test]
fn iteration_limit_is_reported() {
    let mut ws = DenseLp::new(10, 40);
    // The first seeded instance that is optimal after several pivots.
    let p = (0..)
        .map(|seed| random_lp(&mut rng(seed), 10, 40, Kind::Boxed))
        .find(|p| {
            let s = ws.solve(&p.problem(), &st()).unwrap();
            s.status == DenseStatus::Optimal && s.iterations > 2
        })
        .unwrap();
    let limited = DenseSettings {
        max_iterations: 1,
        ..st()
    };
    let s = ws.solve(&p.problem(), &limited).unwrap();
    assert_eq!(s.status, DenseStatus::IterationLimit);
    assert_eq!(s.iterations, 1);
}

#[test]
fn saved_basis_warm_starts_another_problem() {
    let mut r = rng(11);
    let p1 = random_lp(&mut r, 6, 30, Kind::Boxed);
    let mut p2 = p1.clone();
    for b in p2.hi.iter_mut() {
        if b.is_finite() {
            *b += 0.01;
        }
    }
    let mut ws = DenseLp::new(6, 30);
    assert!(ws.basis().is_empty());
    let s1 = ws.solve(&p1.problem(), &st()).unwrap();
    let (status1, f1, it1) = (s1.status, s1.objective, s1.iterations);
    let saved = ws.basis().clone();
    assert_eq!(saved.dims(), (6, 30));
    let s2 = ws.solve(&p2.problem(), &st()).unwrap();
    let f2 = s2.objective;
    // Restore the first basis and warm-start the first problem again: no pivots needed.
    ws.set_basis(&saved).unwrap();
    let w = ws.solve_warm(&p1.problem(), &st()).unwrap();
    assert!(w.warm_started);
    assert_eq!(w.status, status1);
    assert_eq!(w.iterations, 0, "cold took {it1}");
    assert!((w.objective - f1).abs() < 1e-12);
    let w2 = ws.solve_warm(&p2.problem(), &st()).unwrap();
    assert!((w2.objective - f2).abs() < 1e-10);
    // A basis of another size is ignored (cold start).
    let small = random_lp(&mut r, 3, 5, Kind::Boxed);
    let w3 = ws.solve_warm(&small.problem(), &st()).unwrap();
    assert!(!w3.warm_started);
    let mut tiny = DenseLp::new(2, 2);
    assert!(matches!(
        tiny.set_basis(&saved),
        Err(LpError::Capacity { .. })
    ));
}

#[test]
fn bad_input_is_an_error() {
    let mut ws = DenseLp::new(2, 2);
    let p = lp(
        &[1.0, 1.0],
        &[(&[1.0, Real::NAN], 0.0, 1.0)],
        &[0.0, 0.0],
        &[1.0, 1.0],
    );
    let e = ws.solve(&p.problem(), &st()).unwrap_err();
    assert!(
        matches!(
            e,
            LpError::InvalidValue {
                field: "a",
                index: 0,
                col: 1,
                ..
            }
        ),
        "{e}"
    );
    let mut p = lp(
        &[1.0, 1.0],
        &[(&[1.0, 1.0], 0.0, 1.0)],
        &[0.0, 0.0],
        &[1.0, 1.0],
    );
    p.hi.push(1.0);
    let e = ws.solve(&p.problem(), &st()).unwrap_err();
    assert!(
        matches!(
            e,
            LpError::Dimension {
                field: "row_hi",
                got: 2,
                expected: 1
            }
        ),
        "{e}"
    );
    let p = lp(&[1.0, 1.0, 1.0], &[], &[0.0; 3], &[1.0; 3]);
    let e = ws.solve(&p.problem(), &st()).unwrap_err();
    assert!(
        matches!(
            e,
            LpError::Capacity {
                what: "variables",
                got: 3,
                capacity: 2
            }
        ),
        "{e}"
    );
    let p = lp(&[1.0, 1.0], &[], &[Real::NAN, 0.0], &[1.0; 2]);
    let e = ws.solve(&p.problem(), &st()).unwrap_err();
    assert!(
        matches!(
            e,
            LpError::InvalidValue {
                field: "var_lo",
                index: 0,
                ..
            }
        ),
        "{e}"
    );
}
