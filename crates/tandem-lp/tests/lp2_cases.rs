//! Hand-made degenerate cases of the 2-variable LP.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use tandem_lp::{
    Active, Lp2Settings, Lp2Status, LpError, Real, Row2, Side, solve_lp2, solve_lp2_fixed,
    solve_lp2_warm,
};

const INF: Real = Real::INFINITY;
const FREE: [[Real; 2]; 2] = [[-INF, INF], [-INF, INF]];
const BOX: [[Real; 2]; 2] = [[-10.0, 10.0], [-10.0, 10.0]];

fn st() -> Lp2Settings {
    Lp2Settings::default()
}

fn close(a: [Real; 2], b: [Real; 2]) -> bool {
    (a[0] - b[0]).abs() <= 1e-12 * (1.0 + b[0].abs())
        && (a[1] - b[1]).abs() <= 1e-12 * (1.0 + b[1].abs())
}

fn row(index: usize, side: Side) -> Active {
    Active::Row { index, side }
}

fn bound(var: usize, side: Side) -> Active {
    Active::Bound { var, side }
}

#[test]
fn plain_vertex_and_active_set() {
    // max y0 + y1 s.t. y0 + 2 y1 <= 4, 3 y0 + y1 <= 6, y >= 0 -> (1.6, 1.2).
    let rows = [Row2::upper([1.0, 2.0], 4.0), Row2::upper([3.0, 1.0], 6.0)];
    let b = [[0.0, INF], [0.0, INF]];
    let s = solve_lp2([-1.0, -1.0], &rows, b, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Optimal);
    assert!(close(s.y, [1.6, 1.2]), "{s:?}");
    assert!((s.objective + 2.8).abs() < 1e-12);
    let mut act = s.active;
    act.sort_by_key(|a| a.row());
    assert_eq!(act, [row(0, Side::Upper), row(1, Side::Upper)]);
    assert_eq!(s.culprit, None);
}

#[test]
fn zero_rows() {
    let ok = [
        Row2::new([0.0, 0.0], -1.0, 1.0),
        Row2::new([0.0, 0.0], 0.0, 0.0),
    ];
    let s = solve_lp2([1.0, 1.0], &ok, BOX, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Optimal);
    assert!(close(s.y, [-10.0, -10.0]));
    // Within tolerance of 0 counts as feasible ...
    let tight = [Row2::new([0.0, 0.0], 1e-12, 1.0)];
    assert_eq!(
        solve_lp2([1.0, 1.0], &tight, BOX, &st()).unwrap().status,
        Lp2Status::Optimal
    );
    // ... beyond it does not, and the culprit is named.
    let bad = [
        Row2::upper([1.0, 0.0], 1.0),
        Row2::new([0.0, 0.0], 1e-6, 1.0),
    ];
    let s = solve_lp2([1.0, 1.0], &bad, BOX, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Infeasible);
    assert_eq!(s.culprit, Some(row(1, Side::Lower)));
    let bad = [Row2::new([0.0, 0.0], -2.0, -1.0)];
    let s = solve_lp2([1.0, 1.0], &bad, BOX, &st()).unwrap();
    assert_eq!(s.culprit, Some(row(0, Side::Upper)));
}

#[test]
fn parallel_strip_and_antiparallel_rows() {
    // 1 <= y0 + y1 <= 3 written as two anti-parallel rows, plus a parallel duplicate.
    let rows = [
        Row2::upper([1.0, 1.0], 3.0),
        Row2::upper([-1.0, -1.0], -1.0),
        Row2::upper([2.0, 2.0], 6.0),
    ];
    let b = [[0.0, 5.0], [0.0, 5.0]];
    let s = solve_lp2([-1.0, -2.0], &rows, b, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Optimal);
    assert!(close(s.y, [0.0, 3.0]), "{s:?}");
    // Anti-parallel rows that exclude each other.
    let rows = [
        Row2::upper([1.0, 1.0], 1.0),
        Row2::upper([-1.0, -1.0], -3.0),
    ];
    let s = solve_lp2([0.0, 1.0], &rows, b, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Infeasible);
    assert_eq!(s.culprit, Some(row(1, Side::Upper)));
    // Anti-parallel rows meeting in one line: an equality written as two rows.
    let rows = [
        Row2::upper([1.0, 1.0], 2.0),
        Row2::upper([-1.0, -1.0], -2.0),
    ];
    let s = solve_lp2([1.0, 0.0], &rows, b, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Optimal);
    assert!(close(s.y, [0.0, 2.0]), "{s:?}");
}

#[test]
fn equality_rows() {
    // y0 - y1 == 0 and y0 + y1 == 2 meet at (1, 1).
    let rows = [Row2::equal([1.0, -1.0], 0.0), Row2::equal([1.0, 1.0], 2.0)];
    for c in [[1.0, 0.0], [-1.0, 3.0], [0.0, 0.0]] {
        let s = solve_lp2(c, &rows, FREE, &st()).unwrap();
        assert_eq!(s.status, Lp2Status::Optimal, "{c:?}");
        assert!(close(s.y, [1.0, 1.0]), "{c:?}: {s:?}");
    }
    // One equality in a free plane: unbounded along it unless c is perpendicular.
    let rows = [Row2::equal([1.0, -1.0], 0.0)];
    let s = solve_lp2([1.0, 0.0], &rows, FREE, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Unbounded);
    assert!(
        s.ray[0] < 0.0 && (s.ray[0] - s.ray[1]).abs() < 1e-15,
        "{s:?}"
    );
    let s = solve_lp2(
        [1.0, 1.0],
        &[Row2::equal([1.0, -1.0], 0.0), Row2::lower([1.0, 1.0], -4.0)],
        FREE,
        &st(),
    )
    .unwrap();
    assert!(close(s.y, [-2.0, -2.0]), "{s:?}");
    // Two parallel, different equalities: infeasible.
    let rows = [Row2::equal([1.0, -1.0], 0.0), Row2::equal([2.0, -2.0], 1.0)];
    assert_eq!(
        solve_lp2([0.0, 0.0], &rows, BOX, &st()).unwrap().status,
        Lp2Status::Infeasible
    );
}

#[test]
fn redundant_rows_do_not_matter() {
    let base = [Row2::upper([1.0, 2.0], 4.0), Row2::upper([3.0, 1.0], 6.0)];
    let b = [[0.0, INF], [0.0, INF]];
    let reference = solve_lp2([-1.0, -1.0], &base, b, &st()).unwrap();
    let mut rows = base.to_vec();
    rows.push(Row2::upper([1.0, 1.0], 100.0));
    rows.push(Row2::upper([2.0, 4.0], 8.0)); // duplicate of row 0, scaled
    rows.push(Row2::new([1.0, 0.0], -50.0, 50.0));
    rows.insert(0, Row2::lower([1.0, 1.0], -3.0));
    let s = solve_lp2([-1.0, -1.0], &rows, b, &st()).unwrap();
    assert!(close(s.y, reference.y), "{s:?}");
}

#[test]
fn zero_objective_returns_a_feasible_point() {
    let rows = [Row2::lower([1.0, 1.0], 3.0), Row2::upper([1.0, -1.0], 0.5)];
    let s = solve_lp2([0.0, 0.0], &rows, BOX, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Optimal);
    assert!(rows.iter().all(|r| r.violation(s.y) <= 1e-12), "{s:?}");
    assert_eq!(s.objective, 0.0);
    // Free box, no rows: the origin.
    let s = solve_lp2([0.0, 0.0], &[], FREE, &st()).unwrap();
    assert_eq!((s.status, s.y), (Lp2Status::Optimal, [0.0, 0.0]));
}

#[test]
fn ties_along_an_edge_give_a_deterministic_vertex() {
    // Minimize y0 + y1 over a square cut by y0 + y1 >= 1: the whole edge is optimal.
    let rows = [Row2::lower([1.0, 1.0], 1.0)];
    let b = [[0.0, 1.0], [0.0, 1.0]];
    let s = solve_lp2([1.0, 1.0], &rows, b, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Optimal);
    assert!((s.objective - 1.0).abs() < 1e-15);
    assert!(close(s.y, [1.0, 0.0]) || close(s.y, [0.0, 1.0]), "{s:?}");
    assert!(
        s.active[0].is_some() && s.active[1].is_some(),
        "a vertex: {s:?}"
    );
    for _ in 0..3 {
        assert_eq!(solve_lp2([1.0, 1.0], &rows, b, &st()).unwrap(), s);
    }
    // An optimal face without a vertex (a line): some point on it, objective exact.
    let rows = [Row2::lower([0.0, 1.0], 2.0)];
    let s = solve_lp2([0.0, 1.0], &rows, FREE, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Optimal);
    assert_eq!(s.y[1], 2.0);
    // An optimal ray (bounded objective, unbounded face): the vertex at its end.
    let rows = [Row2::lower([0.0, 1.0], 2.0)];
    let s = solve_lp2([0.0, 1.0], &rows, [[3.0, INF], [-INF, INF]], &st()).unwrap();
    assert!(close(s.y, [3.0, 2.0]), "{s:?}");
}

#[test]
fn unbounded_is_reported_not_a_huge_number() {
    let rows = [Row2::upper([1.0, 1.0], 1.0)];
    let s = solve_lp2([1.0, 0.0], &rows, FREE, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Unbounded);
    assert_eq!(s.objective, Real::NEG_INFINITY);
    assert!(s.y.iter().all(|v| v.abs() < 10.0), "{s:?}");
    assert!(s.ray[0] * 1.0 + s.ray[1] * 0.0 < 0.0);
    // Unbounded only in the box's open direction.
    let s = solve_lp2([0.0, -1.0], &[], [[0.0, 1.0], [0.0, INF]], &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Unbounded);
    assert_eq!(s.ray, [0.0, 1.0]);
    // A later row closes the ray.
    let rows = [Row2::upper([1.0, 1.0], 1.0), Row2::lower([1.0, -1.0], -5.0)];
    let s = solve_lp2([1.0, 0.0], &rows, FREE, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Unbounded, "{s:?}");
    let rows = [
        Row2::upper([1.0, 1.0], 1.0),
        Row2::lower([1.0, -1.0], -5.0),
        Row2::lower([1.0, 1.0], -3.0),
    ];
    let s = solve_lp2([1.0, 0.0], &rows, FREE, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Optimal, "{s:?}");
    assert!(close(s.y, [-4.0, 1.0]), "{s:?}");
    // A ray cut by a row that the ray base violates but whose half-plane the ray enters.
    let rows = [Row2::lower([0.0, 1.0], 7.0)];
    let s = solve_lp2([0.0, -1.0], &rows, [[0.0, 1.0], [0.0, INF]], &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Unbounded);
    assert!(s.y[1] >= 7.0 - 1e-12, "{s:?}");
}

#[test]
fn infeasible_reports_culprit_and_conflicting_pair() {
    let rows = [
        Row2::upper([1.0, 0.0], 1.0),
        Row2::upper([0.0, 1.0], 1.0),
        Row2::lower([1.0, 1.0], 3.0),
    ];
    let s = solve_lp2([1.0, 1.0], &rows, FREE, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Infeasible);
    assert_eq!(s.culprit, Some(row(2, Side::Lower)));
    let mut pair = s.active;
    pair.sort_by_key(|a| a.row());
    assert_eq!(pair, [row(0, Side::Upper), row(1, Side::Upper)]);
    assert_eq!(s.objective, INF);
    // Crossed variable bounds.
    let s = solve_lp2([1.0, 1.0], &[], [[1.0, 0.0], [0.0, 1.0]], &st()).unwrap();
    assert_eq!(s.culprit, Some(bound(0, Side::Lower)));
    // Crossed row bounds.
    let s = solve_lp2([1.0, 1.0], &[Row2::new([1.0, 0.0], 2.0, 1.0)], BOX, &st()).unwrap();
    assert_eq!(s.culprit, Some(row(0, Side::Lower)));
}

#[test]
fn exactly_tight_constraints_count_as_feasible() {
    // The feasible set is the single point (0.5, 0.5).
    let rows = [
        Row2::upper([1.0, 1.0], 1.0),
        Row2::lower([1.0, 0.0], 0.5),
        Row2::lower([0.0, 1.0], 0.5),
    ];
    for c in [[1.0, 0.0], [0.0, -1.0], [-1.0, -1.0], [0.0, 0.0]] {
        let s = solve_lp2(c, &rows, BOX, &st()).unwrap();
        assert_eq!(s.status, Lp2Status::Optimal, "{c:?}");
        assert!(close(s.y, [0.5, 0.5]), "{c:?}: {s:?}");
    }
    // Data with rounding in the last bits: 0.1 + 0.2 != 0.3 in binary.
    let rows = [
        Row2::upper([1.0, 1.0], 0.3),
        Row2::lower([1.0, 0.0], 0.1),
        Row2::lower([0.0, 1.0], 0.2),
    ];
    let s = solve_lp2([1.0, 1.0], &rows, BOX, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Optimal, "{s:?}");
    // A planner-style controllable-set row touching the velocity limit exactly.
    let rows = [
        Row2::upper([0.0, 1.0], 4.0),
        Row2::new([0.02, 1.0], 4.0, 9.0),
    ];
    let s = solve_lp2([0.0, -1.0], &rows, [[-1.0, 1.0], [0.0, INF]], &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Optimal, "{s:?}");
    assert_eq!(s.y[1], 4.0);
}

#[test]
fn many_rows_through_one_vertex() {
    // 20 rows through (1, 2), all with the origin on their feasible side.
    let mut rows = Vec::new();
    for i in 0..20 {
        let t = 0.1 + i as Real * 0.07;
        let g = [t.cos(), t.sin()];
        rows.push(Row2::upper(g, g[0] * 1.0 + g[1] * 2.0));
    }
    for c in [[-1.0, -1.0], [-0.3, -1.0], [-1.0, -0.2]] {
        let s = solve_lp2(c, &rows, BOX, &st()).unwrap();
        assert_eq!(s.status, Lp2Status::Optimal);
        assert!(close(s.y, [1.0, 2.0]), "{c:?}: {s:?}");
    }
}

#[test]
fn nearly_parallel_rows() {
    // Two rows at an angle of 1e-9 rad: their vertex is far but exact.
    let e = 1e-9;
    let rows = [
        Row2::upper([0.0, 1.0], 1.0),
        Row2::upper([-e, 1.0], 1.0 - 1e-6 * e),
    ];
    let s = solve_lp2([-1.0, -1.0], &rows, [[-INF, 100.0], [-INF, INF]], &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Optimal);
    assert!(rows.iter().all(|r| r.violation(s.y) <= 1e-10), "{s:?}");
    assert!((s.y[0] - 100.0).abs() < 1e-9, "{s:?}");
}

#[test]
fn warm_hint_and_fixed_variable() {
    let rows = [
        Row2::upper([1.0, 2.0], 4.0),
        Row2::upper([3.0, 1.0], 6.0),
        Row2::upper([1.0, 1.0], 10.0),
    ];
    let b = [[0.0, INF], [0.0, INF]];
    let cold = solve_lp2([-1.0, -1.0], &rows, b, &st()).unwrap();
    for hint in [
        cold.active,
        [row(2, Side::Upper), Active::None],
        [row(1, Side::Upper), row(0, Side::Upper)],
        [row(7, Side::Upper), bound(0, Side::Lower)],
        [row(1, Side::Upper), row(1, Side::Upper)],
    ] {
        let w = solve_lp2_warm([-1.0, -1.0], &rows, b, hint, &st()).unwrap();
        assert!(close(w.y, cold.y), "{hint:?}: {w:?}");
    }
    // y1 fixed at 1: maximize y0 -> min(4 - 2, (6 - 1) / 3) = 5/3.
    let s = solve_lp2_fixed([-1.0, 0.0], &rows, b, 1, 1.0, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Optimal);
    assert!(close(s.y, [5.0 / 3.0, 1.0]), "{s:?}");
    assert_eq!(s.active, [row(1, Side::Upper), Active::None]);
    let s = solve_lp2_fixed([-1.0, 0.0], &rows, b, 1, -1.0, &st()).unwrap();
    assert_eq!(s.culprit, Some(bound(1, Side::Lower)));
    let s = solve_lp2_fixed([-1.0, 0.0], &rows, b, 1, 5.0, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Infeasible);
    let s = solve_lp2_fixed([0.0, 1.0], &[], FREE, 0, 5.0, &st()).unwrap();
    assert_eq!(s.status, Lp2Status::Unbounded);
}

#[test]
fn bad_input_is_an_error_naming_the_field() {
    let rows = [
        Row2::upper([1.0, 1.0], 1.0),
        Row2::upper([Real::NAN, 1.0], 1.0),
    ];
    let e = solve_lp2([1.0, 1.0], &rows, BOX, &st()).unwrap_err();
    assert!(
        matches!(
            e,
            LpError::InvalidValue {
                field: "rows.coef",
                index: 1,
                col: 0,
                ..
            }
        ),
        "{e}"
    );
    // Even when infeasibility is found before the bad row is reached.
    let rows = [
        Row2::new([1.0, 0.0], 3.0, 1.0),
        Row2::upper([1.0, 1.0], Real::NAN),
    ];
    let e = solve_lp2([1.0, 1.0], &rows, BOX, &st()).unwrap_err();
    assert!(
        matches!(
            e,
            LpError::InvalidValue {
                field: "rows.hi",
                index: 1,
                ..
            }
        ),
        "{e}"
    );
    let e = solve_lp2([INF, 1.0], &[], BOX, &st()).unwrap_err();
    assert!(
        matches!(
            e,
            LpError::InvalidValue {
                field: "c",
                index: 0,
                ..
            }
        ),
        "{e}"
    );
    let e = solve_lp2([1.0, 1.0], &[], [[0.0, Real::NAN], [0.0, 1.0]], &st()).unwrap_err();
    assert!(
        matches!(
            e,
            LpError::InvalidValue {
                field: "bounds",
                index: 0,
                col: 1,
                ..
            }
        ),
        "{e}"
    );
    assert!(solve_lp2_fixed([1.0, 1.0], &[], BOX, 2, 0.0, &st()).is_err());
    assert!(e.to_string().contains("bounds"));
}
