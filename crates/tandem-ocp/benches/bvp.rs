//! Speed of the collocation BVP solver on standard problems, from the same initial meshes and
//! guesses as the scipy fixtures (`tests/data/bvp`).
//!
//! `cargo bench -p tandem-ocp --bench bvp`
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tandem_ocp::bvp::{BvpProblem, BvpSettings, solve_bvp};

/// Bratu `y'' + e^y = 0`, `y(0) = y(1) = 0`, with or without exact Jacobians.
struct Bratu {
    exact: bool,
}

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
    fn jacobian_f(
        &self,
        _t: f64,
        y: &[f64],
        _p: &[f64],
        df_dy: &mut [f64],
        _df_dp: &mut [f64],
    ) -> bool {
        df_dy.copy_from_slice(&[0.0, 1.0, -y[0].exp(), 0.0]);
        self.exact
    }
}

/// `eps y'' + y' = 0` (layer at 0) or `eps y'' + t y' = 0` (turning point at 0).
struct Layer {
    eps: f64,
    turning: bool,
}

impl BvpProblem for Layer {
    fn n(&self) -> usize {
        2
    }
    fn f(&self, t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[1];
        out[1] = -if self.turning { t } else { 1.0 } * y[1] / self.eps;
    }
    fn bc(&self, ya: &[f64], yb: &[f64], _p: &[f64], out: &mut [f64]) {
        if self.turning {
            out[0] = ya[0] + 1.0;
        } else {
            out[0] = ya[0];
        }
        out[1] = yb[0] - 1.0;
    }
}

fn linspace(a: f64, b: f64, m: usize) -> Vec<f64> {
    (0..m)
        .map(|i| a + (b - a) * i as f64 / (m - 1) as f64)
        .collect()
}

fn bench(c: &mut Criterion) {
    let s = BvpSettings::default();
    let x5 = linspace(0.0, 1.0, 5);
    let upper: Vec<f64> = x5.iter().flat_map(|_| [3.0, 0.0]).collect();
    for exact in [false, true] {
        let name = if exact {
            "bratu_upper_exact_jacobian"
        } else {
            "bratu_upper_fd_jacobian"
        };
        let p = Bratu { exact };
        assert!(solve_bvp(&p, &x5, &upper, &[], &s).unwrap().converged());
        c.bench_function(name, |b| {
            b.iter(|| solve_bvp(&p, black_box(&x5), black_box(&upper), &[], &s).unwrap())
        });
    }
    let x11 = linspace(0.0, 1.0, 11);
    let y11: Vec<f64> = x11.iter().flat_map(|&t| [t, 1.0]).collect();
    let bl = Layer {
        eps: 0.01,
        turning: false,
    };
    assert!(solve_bvp(&bl, &x11, &y11, &[], &s).unwrap().converged());
    c.bench_function("boundary_layer_eps_1e-2", |b| {
        b.iter(|| solve_bvp(&bl, black_box(&x11), black_box(&y11), &[], &s).unwrap())
    });
    let xt = linspace(-1.0, 1.0, 11);
    let yt: Vec<f64> = xt.iter().flat_map(|&t| [t, 1.0]).collect();
    let tp = Layer {
        eps: 1e-4,
        turning: true,
    };
    let st = BvpSettings {
        max_nodes: 5000,
        ..BvpSettings::default()
    };
    assert!(solve_bvp(&tp, &xt, &yt, &[], &st).unwrap().converged());
    c.bench_function("turning_point_eps_1e-4", |b| {
        b.iter(|| solve_bvp(&tp, black_box(&xt), black_box(&yt), &[], &st).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
