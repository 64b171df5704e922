//! Splines against the benchmark problem files (scipy's CubicSpline coefficients), end
//! conditions, and derivatives against central finite differences on random waypoints.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use serde_json::Value;
use tandem_path::*;

fn problem(name: &str) -> Value {
    let p = fixtures_dir().join(format!("topp/problems/{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(floats).collect()
}

const PROBLEMS: [&str; 3] = ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"];

#[test]
fn not_a_knot_spline_reproduces_scipy_coefficients() {
    for name in PROBLEMS {
        let p = problem(name);
        let waypoints = rows(&p["waypoints"]);
        let knots = floats(&p["path"]["ss_waypoints"]);
        assert_eq!(
            knots,
            uniform_knots(waypoints.len()),
            "{name}: knots = linspace"
        );
        let spline = CubicSpline::not_a_knot(&knots, &waypoints).unwrap();
        let want: Vec<Vec<Vec<f64>>> = p["path"]["coefficients"]
            .as_array()
            .unwrap()
            .iter()
            .map(rows)
            .collect();
        let got = spline.polynomial().to_scipy();
        let mut worst: f64 = 0.0;
        for (k, (gk, wk)) in got.iter().zip(&want).enumerate() {
            for (i, (gi, wi)) in gk.iter().zip(wk).enumerate() {
                for (j, (g, w)) in gi.iter().zip(wi).enumerate() {
                    let d = (g - w).abs();
                    worst = worst.max(d);
                    assert!(
                        d <= 1e-12,
                        "{name}: c[{k}][{i}][{j}] = {g:e}, scipy {w:e}, diff {d:e}"
                    );
                }
            }
        }
        assert_eq!(got.len(), want.len());
        assert_eq!(got[0].len(), want[0].len());
        assert_eq!(
            spline.polynomial().breakpoint_values(),
            &floats(&p["path"]["breakpoints"])[..]
        );
        eprintln!("{name}: max |coefficient - scipy| = {worst:.2e}");
    }
}

#[test]
fn piecewise_polynomial_from_problem_file_matches_spline() {
    for name in PROBLEMS {
        let p = problem(name);
        let coefficients: Vec<Vec<Vec<f64>>> = p["path"]["coefficients"]
            .as_array()
            .unwrap()
            .iter()
            .map(rows)
            .collect();
        let pp = PiecewisePolynomial::from_scipy(&floats(&p["path"]["breakpoints"]), &coefficients)
            .unwrap();
        let waypoints = rows(&p["waypoints"]);
        let spline = CubicSpline::not_a_knot(&uniform_knots(waypoints.len()), &waypoints).unwrap();
        let n = pp.dof();
        for i in 0..=200 {
            let s = i as f64 / 200.0;
            let (a, b) = (eval_stacked(&pp, s, false), eval_stacked(&spline, s, false));
            assert_close("pp vs spline", &a, &b, 1e-11);
        }
        // Waypoints are interpolated.
        let mut q = vec![0.0; n];
        let (mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n]);
        for (k, w) in waypoints.iter().enumerate() {
            pp.eval(spline.knots()[k], &mut q, &mut dq, &mut ddq);
            assert_close("waypoint", &q, w, 1e-13);
        }
        assert!(
            pp.breakpoints().is_empty(),
            "a C2 spline has no q'/q'' jumps"
        );
    }
}

fn random_waypoints(r: &mut rand_chacha::ChaCha8Rng, m: usize, n: usize) -> Vec<Vec<f64>> {
    (0..m)
        .map(|_| (0..n).map(|_| uniform(r, -2.0, 2.0)).collect())
        .collect()
}

fn random_knots(r: &mut rand_chacha::ChaCha8Rng, m: usize) -> Vec<f64> {
    let mut k = vec![0.0];
    for _ in 1..m {
        let last = k[k.len() - 1];
        k.push(last + uniform(r, 0.2, 1.0));
    }
    let total = k[m - 1];
    k.iter().map(|x| x / total).collect()
}

#[test]
fn random_splines_match_finite_differences_and_their_end_conditions() {
    let mut r = rng(5);
    let h = 1e-5;
    for case in 0..cases(20) {
        let m = 2 + case % 7;
        let n = 1 + case % 7;
        let w = random_waypoints(&mut r, m, n);
        let knots = if case % 2 == 0 {
            uniform_knots(m)
        } else {
            random_knots(&mut r, m)
        };
        let d0: Vec<f64> = (0..n).map(|_| uniform(&mut r, -1.0, 1.0)).collect();
        let d1: Vec<f64> = (0..n).map(|_| uniform(&mut r, -1.0, 1.0)).collect();
        let conditions = [
            (EndCondition::NotAKnot, EndCondition::NotAKnot),
            (EndCondition::Natural, EndCondition::Natural),
            (
                EndCondition::FirstDerivative(d0.clone()),
                EndCondition::FirstDerivative(d1.clone()),
            ),
            (
                EndCondition::SecondDerivative(d0.clone()),
                EndCondition::NotAKnot,
            ),
            (
                EndCondition::NotAKnot,
                EndCondition::SecondDerivative(d1.clone()),
            ),
        ];
        for (start, end) in conditions {
            let sp = CubicSpline::new(&knots, &w, start.clone(), end.clone()).unwrap();
            for (k, wk) in w.iter().enumerate() {
                assert_close("waypoint", &eval(&sp, knots[k]).0, wk, 1e-12);
            }
            for s in smooth_parameters(&knots, 10, h, case as u64) {
                let e = path_fd_error(&sp, s, h);
                assert!(
                    e < 1e-6,
                    "case {case} {start:?}/{end:?} s {s}: fd error {e:e}"
                );
            }
            // C2 at interior knots.
            for &k in &knots[1..m - 1] {
                let (a, b) = (eval_stacked(&sp, k, true), eval_stacked(&sp, k, false));
                assert_close("C2", &a, &b, 1e-9);
            }
            let (_, dqa, ddqa) = eval(&sp, 0.0);
            let (_, dqb, ddqb) = eval(&sp, 1.0);
            match &start {
                EndCondition::Natural => assert_close("natural start", &ddqa, &vec![0.0; n], 1e-10),
                EndCondition::FirstDerivative(v) => assert_close("clamped start", &dqa, v, 1e-12),
                EndCondition::SecondDerivative(v) => assert_close("q'' start", &ddqa, v, 1e-10),
                EndCondition::NotAKnot => {}
            }
            match &end {
                EndCondition::Natural => assert_close("natural end", &ddqb, &vec![0.0; n], 1e-10),
                EndCondition::FirstDerivative(v) => assert_close("clamped end", &dqb, v, 1e-12),
                EndCondition::SecondDerivative(v) => assert_close("q'' end", &ddqb, v, 1e-10),
                EndCondition::NotAKnot => {}
            }
            if m >= 4 && start == EndCondition::NotAKnot {
                // Third derivative continuous at the first interior knot.
                let c = sp.polynomial();
                for j in 0..n {
                    assert!(
                        (c.coefficient(0, 0, j) - c.coefficient(0, 1, j)).abs()
                            < 1e-8 * c.coefficient(0, 0, j).abs().max(1.0)
                    );
                }
            }
        }
    }
}

#[test]
fn piecewise_polynomials_of_any_degree_match_finite_differences() {
    let mut r = rng(6);
    let h = 1e-5;
    for case in 0..cases(20) {
        let degree = case % 8;
        let m = 1 + case % 4;
        let n = 1 + case % 3;
        let bps = random_knots(&mut r, m + 1);
        let coefs: Vec<Vec<Vec<f64>>> = (0..=degree)
            .map(|_| {
                (0..m)
                    .map(|_| (0..n).map(|_| uniform(&mut r, -1.0, 1.0)).collect())
                    .collect()
            })
            .collect();
        let pp = PiecewisePolynomial::from_scipy(&bps, &coefs).unwrap();
        assert_eq!(pp.degree(), degree);
        for s in smooth_parameters(&bps, 10, h, case as u64) {
            assert!(path_fd_error(&pp, s, h) < 1e-6);
        }
        // Random coefficients jump at every interior breakpoint (for degree >= 1).
        if degree >= 2 {
            assert_eq!(pp.breakpoints(), bps[1..m].to_vec());
        }
        // eval_grid equals eval, and eval_left differs only at breakpoints.
        let grid: Vec<f64> = (0..=50)
            .map(|i| i as f64 / 50.0)
            .chain(bps.iter().copied())
            .collect::<Vec<_>>();
        let mut grid = grid;
        grid.sort_by(|a, b| a.total_cmp(b));
        let mut out = PathSamples::new(n);
        pp.eval_grid(&grid, &mut out);
        assert_eq!(out.len(), grid.len());
        for (i, &s) in grid.iter().enumerate() {
            let (q, dq, ddq) = eval(&pp, s);
            assert_eq!(
                (out.q(i), out.dq(i), out.ddq(i)),
                (&q[..], &dq[..], &ddq[..])
            );
        }
    }
}

#[test]
fn evaluation_clamps_outside_the_domain_and_survives_nan() {
    let sp = CubicSpline::natural(&[0.0, 0.5, 1.0], &[[0.0], [1.0], [0.0]]).unwrap();
    assert_eq!(eval(&sp, -3.0), eval(&sp, 0.0));
    assert_eq!(eval(&sp, 7.0), eval(&sp, 1.0));
    assert!(eval(&sp, f64::NAN).0[0].is_nan());
    let mut out = PathSamples::with_capacity(1, 10);
    let cap = out.q.capacity();
    sp.eval_grid(&[0.0, f64::NAN, 0.3, 2.0], &mut out);
    assert_eq!(out.len(), 4);
    assert_eq!(out.q.capacity(), cap, "no reallocation within capacity");
    assert_eq!(out.q(3), &eval(&sp, 1.0).0[..]);
    // Two waypoints: a straight line for not-a-knot.
    let line = CubicSpline::not_a_knot(&[0.0, 1.0], &[[1.0, 2.0], [3.0, -2.0]]).unwrap();
    let (q, dq, ddq) = eval(&line, 0.25);
    assert_close("line", &q, &[1.5, 1.0], 1e-15);
    assert_close("line'", &dq, &[2.0, -4.0], 1e-15);
    assert_close("line''", &ddq, &[0.0, 0.0], 1e-15);
    // Three waypoints, not-a-knot: the parabola.
    let par = CubicSpline::not_a_knot(&[0.0, 0.3, 1.0], &[[0.0], [0.09], [1.0]]).unwrap();
    for s in [0.1, 0.5, 0.9] {
        let (q, dq, ddq) = eval(&par, s);
        assert_close(
            "parabola",
            &[q[0], dq[0], ddq[0]],
            &[s * s, 2.0 * s, 2.0],
            1e-13,
        );
    }
}

#[test]
fn bad_spline_input_is_an_error() {
    let w = [vec![0.0, 1.0], vec![1.0, 2.0], vec![2.0, 0.0]];
    assert!(matches!(
        CubicSpline::not_a_knot(&[0.0], &w[..1]),
        Err(PathError::TooFewPoints {
            what: "waypoints",
            got: 1,
            min: 2
        })
    ));
    assert!(matches!(
        CubicSpline::not_a_knot(&[0.0, 0.5, 0.5], &w),
        Err(PathError::NotIncreasing {
            what: "knots",
            index: 2,
            ..
        })
    ));
    assert!(matches!(
        CubicSpline::not_a_knot(&[0.0, 0.7, 0.5], &w),
        Err(PathError::NotIncreasing { index: 2, .. })
    ));
    assert!(matches!(
        CubicSpline::not_a_knot(&[0.0, 1.0], &w),
        Err(PathError::LengthMismatch {
            what: "knots",
            expected: 3,
            got: 2,
            ..
        })
    ));
    let ragged = [vec![0.0, 1.0], vec![1.0], vec![2.0, 0.0]];
    assert!(matches!(
        CubicSpline::not_a_knot(&uniform_knots(3), &ragged),
        Err(PathError::LengthMismatch {
            what: "waypoints",
            index: 1,
            expected: 2,
            got: 1
        })
    ));
    let nan = [vec![0.0, 1.0], vec![1.0, f64::NAN], vec![2.0, 0.0]];
    assert!(matches!(
        CubicSpline::not_a_knot(&uniform_knots(3), &nan),
        Err(PathError::NonFinite {
            what: "waypoints",
            index: 1,
            component: 1,
            ..
        })
    ));
    assert!(matches!(
        CubicSpline::not_a_knot(&[0.0, f64::NAN, 1.0], &w),
        Err(PathError::NonFinite {
            what: "knots",
            index: 1,
            ..
        })
    ));
    assert!(matches!(
        CubicSpline::clamped(&uniform_knots(3), &w, &[0.0], &[0.0, 0.0]),
        Err(PathError::LengthMismatch {
            what: "start condition",
            expected: 2,
            got: 1,
            ..
        })
    ));
    assert!(matches!(
        CubicSpline::clamped(&uniform_knots(3), &w, &[0.0, f64::INFINITY], &[0.0, 0.0]),
        Err(PathError::NonFinite {
            what: "start condition",
            component: 1,
            ..
        })
    ));
    let c: Vec<Vec<Vec<f64>>> = vec![vec![vec![1.0]], vec![vec![0.0], vec![1.0]]];
    assert!(matches!(
        PiecewisePolynomial::from_scipy(&[0.0, 1.0], &c),
        Err(PathError::LengthMismatch {
            what: "coefficients",
            index: 1,
            expected: 1,
            got: 2
        })
    ));
    assert!(PiecewisePolynomial::from_scipy(&[0.0], &c[..1]).is_err());
    assert!(PiecewisePolynomial::from_scipy(&[1.0, 0.0], &c[..1]).is_err());
    let msg = CubicSpline::not_a_knot(&[0.0, 0.5, 0.5], &w)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("knots[2]") && msg.contains("0.5"), "{msg}");
}
