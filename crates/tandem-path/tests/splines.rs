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
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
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
        assert_eq!(knots, uniform_knots(waypoints.len()), "{name}: knots = linspace");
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
                    assert!(d <= 1e-12, "{name}: c[{k}][{i}][{j}] = {g:e}, scipy {w:e}, diff {d:e}");
                }
            }
        }
        assert_eq!(got.len(), want.len());
        assert_eq!(got[0].len(), want[0].len());
        assert_eq!(spline.polynomial().breakpoint_values(), &floats(&p["path"]["breakpoints"])[..]);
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
        let (mut a, mut b) = (vec![0.0; 3 * n], vec![0.0; 3 * n]);
        for i in 0..=200 {
            let s = i as f64 / 200.0;
            let (q, r) = a.split_at_mut(n);
            let (dq, ddq) = r.split_at_mut(n);
            pp.eval(s, q, dq, ddq);
            let (q2, r2) = b.split_at_mut(n);
            let (dq2, ddq2) = r2.split_at_mut(n);
            spline.eval(s, q2, dq2, ddq2);
            assert_close("pp vs spline", &a, &b, 1e-11);
        }
        // Waypoints are interpolated.
        let mut q = vec![0.0; n];
        let (mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n]);
        for (k, w) in waypoints.iter().enumerate() {
            pp.eval(spline.knots()[k], &mut q, &mut dq, &mut ddq);
            assert_close("waypoint", &q, w, 1e-13);
        }
        assert!(pp.breakpoints().is_empty(), "a C2 spline has no q'/q'' jumps");
    }
}
