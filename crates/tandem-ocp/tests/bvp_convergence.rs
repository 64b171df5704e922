//! 4th-order convergence of the collocation on uniform meshes without refinement.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use tandem_ocp::bvp::{BvpProblem, BvpSettings, solve_bvp};

/// Bratu `y'' + e^y = 0`, `y(0) = y(1) = 0`, lower branch: smooth, with a closed form.
struct Bratu;

impl BvpProblem for Bratu {
    fn n(&self) -> usize {
        2
    }
    fn f(&self, _t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[1];
        out[1] = -y[0].exp();
    }
    fn bc(&self, ya: &[f64], yb: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = ya[0];
        out[1] = yb[0];
    }
}

/// `theta` of the lower Bratu solution for `lambda = 1`: root of `theta = sqrt(2) cosh(theta/4)`.
fn theta() -> f64 {
    let g = |th: f64| th - 2f64.sqrt() * (th / 4.0).cosh();
    let (mut a, mut b) = (0.1, 4.0);
    for _ in 0..200 {
        let c = 0.5 * (a + b);
        if g(a) * g(c) <= 0.0 {
            b = c;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

#[test]
fn uniform_mesh_error_is_fourth_order() {
    let th = theta();
    let exact = |t: f64| -2.0 * (((t - 0.5) * th / 2.0).cosh() / (th / 4.0).cosh()).ln();
    let exact_d = |t: f64| -th * ((t - 0.5) * th / 2.0).tanh();
    let settings = BvpSettings {
        tol: 1e-12,
        refine: false,
        ..BvpSettings::default()
    };
    let mut errors = Vec::new();
    for intervals in [5usize, 10, 20, 40, 80] {
        let x: Vec<f64> = (0..=intervals)
            .map(|i| i as f64 / intervals as f64)
            .collect();
        let y = vec![0.0; 2 * x.len()];
        let sol = solve_bvp(&Bratu, &x, &y, &[], &settings).unwrap();
        assert_eq!(sol.nodes(), intervals + 1, "no refinement");
        let err = x
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                (sol.y[2 * i] - exact(t))
                    .abs()
                    .max((sol.y[2 * i + 1] - exact_d(t)).abs())
            })
            .fold(0.0, f64::max);
        errors.push((1.0 / intervals as f64, err));
    }
    for w in errors.windows(2) {
        let order = (w[0].1 / w[1].1).log2();
        eprintln!(
            "h {:.4} -> {:.4}: error {:.3e} -> {:.3e}, order {order:.3}",
            w[0].0, w[1].0, w[0].1, w[1].1
        );
        assert!((3.7..=4.3).contains(&order), "observed order {order}");
    }
}
