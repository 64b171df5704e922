//! Tandem's BVP solver against scipy's `solve_bvp` (fixtures from `tests/data/bvp/generate.py`)
//! and, where known, the exact solution. Both solvers are 4th-order collocation with residual
//! control at `tol`, so their solutions should agree to about `tol` (relative to `1 + |y|`).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use serde_json::Value;
use tandem_ocp::bvp::{BvpProblem, BvpSettings, BvpSolution, solve_bvp};

struct Fixture {
    v: Value,
}

impl Fixture {
    fn load(name: &str) -> Self {
        let path = format!("{}/tests/data/bvp/{name}.json", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        Self {
            v: serde_json::from_str(&text).expect("fixture JSON"),
        }
    }
    fn num(&self, key: &str) -> f64 {
        self.v[key].as_f64().unwrap_or_else(|| panic!("{key}"))
    }
    fn param(&self, key: &str) -> f64 {
        self.v["params"][key]
            .as_f64()
            .unwrap_or_else(|| panic!("params.{key}"))
    }
    fn vec(&self, key: &str) -> Vec<f64> {
        self.v[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    }
    fn rows(&self, key: &str) -> Vec<Vec<f64>> {
        self.v[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                r.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect()
    }

    /// Solves `problem` from the fixture's initial mesh and guess with its settings.
    fn solve<P: BvpProblem>(&self, problem: &P) -> BvpSolution {
        let x = self.vec("initial_x");
        let y: Vec<f64> = self.rows("initial_y").concat();
        let p = self.vec("initial_p");
        let settings = BvpSettings {
            tol: self.num("tol"),
            max_nodes: self.num("max_nodes") as usize,
            ..BvpSettings::default()
        };
        solve_bvp(problem, &x, &y, &p, &settings).expect("valid input")
    }

    /// Checks the status, the node count and the samples against scipy; returns the largest
    /// relative difference `|y - y_scipy| / (1 + |y_scipy|)` over samples and components.
    fn compare(&self, sol: &BvpSolution) -> f64 {
        let name = self.v["name"].as_str().unwrap();
        assert_eq!(self.num("status"), 0.0, "{name}: scipy converged");
        assert!(sol.converged(), "{name}: {:?}", sol.status);
        let tol = self.num("tol");
        assert!(
            sol.max_residual() <= tol,
            "{name}: residual {}",
            sol.max_residual()
        );
        let scipy_nodes = self.num("nodes") as usize;
        let t = self.vec("t");
        let ys = self.rows("y");
        let mut worst = 0.0f64;
        for (ti, yi) in t.iter().zip(&ys) {
            let ours = sol.sol_vec(*ti);
            for (a, b) in ours.iter().zip(yi) {
                worst = worst.max((a - b).abs() / (1.0 + b.abs()));
            }
        }
        let p_diff = sol
            .p
            .iter()
            .zip(self.vec("p"))
            .fold(0.0f64, |w, (a, b)| w.max((a - b).abs() / (1.0 + b.abs())));
        eprintln!(
            "{name}: nodes {} (scipy {scipy_nodes}), iterations {} (scipy {}), max rms {:.2e} \
             (scipy {:.2e}), max rel. difference from scipy {worst:.2e}, p {:?} (rel. diff {p_diff:.1e})",
            sol.nodes(),
            sol.iterations,
            self.num("niter"),
            sol.max_residual(),
            self.num("max_rms_residual"),
            sol.p
        );
        assert!(worst <= tol, "{name}: differs from scipy by {worst:e}");
        assert!(p_diff <= tol, "{name}: p differs from scipy by {p_diff:e}");
        // The same method on the same initial mesh: the refinement should end in a mesh of
        // about the same size.
        let ratio = sol.nodes() as f64 / scipy_nodes as f64;
        assert!(
            (0.8..=1.25).contains(&ratio),
            "{name}: {} nodes, scipy {scipy_nodes}",
            sol.nodes()
        );
        worst
    }
}

/// Largest `|y0 - exact| / (1 + |exact|)` over the fixture's sample points.
fn error_vs_exact(sol: &BvpSolution, t: &[f64], exact: impl Fn(f64) -> f64) -> f64 {
    t.iter()
        .map(|&ti| {
            let e = exact(ti);
            (sol.sol_vec(ti)[0] - e).abs() / (1.0 + e.abs())
        })
        .fold(0.0, f64::max)
}

/// `eps y'' + y' = 0`, `y(0) = 0`, `y(1) = 1`.
struct BoundaryLayer {
    eps: f64,
}

impl BvpProblem for BoundaryLayer {
    fn n(&self) -> usize {
        2
    }
    fn f(&self, _t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[1];
        out[1] = -y[1] / self.eps;
    }
    fn bc(&self, ya: &[f64], yb: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = ya[0];
        out[1] = yb[0] - 1.0;
    }
}

#[test]
fn boundary_layer_matches_scipy_and_exact() {
    let fx = Fixture::load("boundary_layer");
    let eps = fx.param("eps");
    let sol = fx.solve(&BoundaryLayer { eps });
    fx.compare(&sol);
    let err = error_vs_exact(&sol, &fx.vec("t"), |t| {
        (1.0 - (-t / eps).exp()) / (1.0 - (-1.0 / eps).exp())
    });
    eprintln!("boundary_layer: max rel. error vs exact {err:.2e}");
    assert!(err <= fx.num("tol"));
}

/// Bratu: `y'' + lambda e^y = 0`, `y(0) = y(1) = 0`.
struct Bratu {
    lambda: f64,
}

impl BvpProblem for Bratu {
    fn n(&self) -> usize {
        2
    }
    fn f(&self, _t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[1];
        out[1] = -self.lambda * y[0].exp();
    }
    fn bc(&self, ya: &[f64], yb: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = ya[0];
        out[1] = yb[0];
    }
}

/// Bratu's exact solution `y = -2 ln(cosh((t - 1/2) theta / 2) / cosh(theta / 4))` with
/// `theta = sqrt(2 lambda) cosh(theta / 4)`, solved by bisection on the branch bracketed by
/// `[lo, hi]`.
fn bratu_exact(lambda: f64, lo: f64, hi: f64) -> impl Fn(f64) -> f64 {
    let g = |th: f64| th - (2.0 * lambda).sqrt() * (th / 4.0).cosh();
    let (mut a, mut b) = (lo, hi);
    assert!(g(a) * g(b) < 0.0);
    for _ in 0..200 {
        let c = 0.5 * (a + b);
        if g(a) * g(c) <= 0.0 {
            b = c;
        } else {
            a = c;
        }
    }
    let th = 0.5 * (a + b);
    move |t| -2.0 * (((t - 0.5) * th / 2.0).cosh() / (th / 4.0).cosh()).ln()
}

#[test]
fn bratu_both_branches_match_scipy_and_exact() {
    for (name, lo, hi) in [("bratu_lower", 0.1, 4.0), ("bratu_upper", 4.0, 12.0)] {
        let fx = Fixture::load(name);
        let lambda = fx.param("lambda");
        let sol = fx.solve(&Bratu { lambda });
        fx.compare(&sol);
        let err = error_vs_exact(&sol, &fx.vec("t"), bratu_exact(lambda, lo, hi));
        eprintln!(
            "{name}: max rel. error vs exact {err:.2e}, y(1/2) = {:.6}",
            sol.sol_vec(0.5)[0]
        );
        assert!(err <= fx.num("tol"));
    }
}

/// `y'' + k^2 y = 0`, `y(0) = y(1) = 0`, `y'(0) = k`, with `k` unknown.
struct Eigen;

impl BvpProblem for Eigen {
    fn n(&self) -> usize {
        2
    }
    fn k(&self) -> usize {
        1
    }
    fn f(&self, _t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = y[1];
        out[1] = -p[0] * p[0] * y[0];
    }
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = ya[0];
        out[1] = yb[0];
        out[2] = ya[1] - p[0];
    }
}

#[test]
fn eigenvalue_matches_scipy_and_two_pi() {
    let fx = Fixture::load("eigenvalue");
    let sol = fx.solve(&Eigen);
    fx.compare(&sol);
    let k = sol.p[0];
    let two_pi = 2.0 * std::f64::consts::PI;
    let err = error_vs_exact(&sol, &fx.vec("t"), |t| (two_pi * t).sin());
    eprintln!(
        "eigenvalue: k = {k:.9} (2 pi = {two_pi:.9}, scipy {:.9}), max rel. error of y vs exact {err:.2e}",
        fx.vec("p")[0]
    );
    assert!((k - two_pi).abs() / two_pi <= fx.num("tol"));
    assert!(err <= fx.num("tol"));
}

/// Emden: `y'' + (2/t) y' + y^5 = 0`, `y'(0) = 0`, `y(1) = sqrt(3/4)`, with the singular term.
struct Emden {
    s: [f64; 4],
}

impl BvpProblem for Emden {
    fn n(&self) -> usize {
        2
    }
    fn f(&self, _t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[1];
        out[1] = -y[0].powi(5);
    }
    fn bc(&self, ya: &[f64], yb: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = ya[1];
        out[1] = yb[0] - 0.75f64.sqrt();
    }
    fn singular_term(&self) -> Option<&[f64]> {
        Some(&self.s)
    }
}

#[test]
fn emden_singular_term_matches_scipy_and_exact() {
    let fx = Fixture::load("emden");
    let sol = fx.solve(&Emden {
        s: [0.0, 0.0, 0.0, -2.0],
    });
    fx.compare(&sol);
    let err = error_vs_exact(&sol, &fx.vec("t"), |t| (1.0 + t * t / 3.0).powf(-0.5));
    eprintln!("emden: max rel. error vs exact {err:.2e}");
    assert!(err <= fx.num("tol"));
}

/// `eps y'' + t y' = 0` on `[-1, 1]`, `y(-1) = -1`, `y(1) = 1`: a stiff interior layer.
struct TurningPoint {
    eps: f64,
}

impl BvpProblem for TurningPoint {
    fn n(&self) -> usize {
        2
    }
    fn f(&self, t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[1];
        out[1] = -t * y[1] / self.eps;
    }
    fn bc(&self, ya: &[f64], yb: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = ya[0] + 1.0;
        out[1] = yb[0] - 1.0;
    }
}

/// `erf` by its continued-fraction-free series / asymptotic split (accurate to ~1e-14 here).
fn erf(x: f64) -> f64 {
    if x < 0.0 {
        return -erf(-x);
    }
    if x < 3.0 {
        // Maclaurin series: erf x = 2/sqrt(pi) sum (-1)^n x^(2n+1) / (n! (2n+1)).
        let mut term = x;
        let mut sum = x;
        for n in 1..200 {
            term *= -x * x / n as f64;
            let add = term / (2 * n + 1) as f64;
            sum += add;
            if add.abs() < 1e-17 * sum.abs() {
                break;
            }
        }
        2.0 / std::f64::consts::PI.sqrt() * sum
    } else {
        // erfc x ~ e^(-x^2) / (x sqrt(pi)) (1 - 1/(2x^2) + 3/(4x^4) - ...).
        let x2 = x * x;
        let mut term = 1.0;
        let mut sum = 1.0;
        for n in 1..20 {
            let next = -term * (2 * n - 1) as f64 / (2.0 * x2);
            if next.abs() >= term.abs() {
                break;
            }
            term = next;
            sum += term;
        }
        1.0 - (-x2).exp() / (x * std::f64::consts::PI.sqrt()) * sum
    }
}

#[test]
fn stiff_turning_point_matches_scipy_and_exact() {
    let fx = Fixture::load("turning_point");
    let eps = fx.param("eps");
    let sol = fx.solve(&TurningPoint { eps });
    fx.compare(&sol);
    let scale = erf(1.0 / (2.0 * eps).sqrt());
    let err = error_vs_exact(&sol, &fx.vec("t"), |t| erf(t / (2.0 * eps).sqrt()) / scale);
    eprintln!("turning_point: max rel. error vs exact {err:.2e}");
    assert!(err <= fx.num("tol"));
}
