//! Shared test helpers: fixture lookup, seeded random numbers, finite differences.

#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;
use tandem_path::Real;

/// The reference fixtures directory (`tandem_fixtures::fixtures_dir`: the repository's copy
/// or `$TANDEM_FIXTURES`). Panics (the test fails) when it is missing.
pub fn fixtures_dir() -> PathBuf {
    tandem_fixtures::fixtures_dir()
}

/// Number of random cases: `TANDEM_RANDOM_CASES` (default `default`).
pub fn cases(default: usize) -> usize {
    tandem_fixtures::random_cases(default as u64) as usize
}

/// A seeded generator.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Uniform number in [lo, hi).
pub fn uniform(rng: &mut ChaCha8Rng, lo: Real, hi: Real) -> Real {
    rng.random_range(lo..hi)
}

/// Asserts `|got - want| <= tol * max(1, |want|)` componentwise.
pub fn assert_close(what: &str, got: &[Real], want: &[Real], tol: Real) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * w.abs().max(1.0),
            "{what}[{i}]: got {g:.15e}, want {w:.15e} (diff {:.3e}, tol {tol:.1e})",
            (g - w).abs()
        );
    }
}

use tandem_path::{CartesianPath, Path};

/// `q`, `q'`, `q''` (each length dof) of `path` at `s`.
pub fn eval(path: &dyn Path, s: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = path.dof();
    let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    path.eval(s, &mut q, &mut dq, &mut ddq);
    (q, dq, ddq)
}

/// `q`, `q'` and `q''` of `path` at `s` in one vector (length 3 dof), the limits from the left
/// when `left`.
pub fn eval_stacked(path: &dyn Path, s: f64, left: bool) -> Vec<f64> {
    let n = path.dof();
    let mut v = vec![0.0; 3 * n];
    let (q, rest) = v.split_at_mut(n);
    let (dq, ddq) = rest.split_at_mut(n);
    if left {
        path.eval_left(s, q, dq, ddq);
    } else {
        path.eval(s, q, dq, ddq);
    }
    v
}

/// Worst relative disagreement of `q'` and `q''` with central differences of `q` and `q'` at `s`
/// (step `h`), staying inside one smooth piece (the caller avoids breakpoints).
pub fn path_fd_error(path: &dyn Path, s: f64, h: f64) -> f64 {
    let (_, dq, ddq) = eval(path, s);
    let (qp, dqp, _) = eval(path, s + h);
    let (qm, dqm, _) = eval(path, s - h);
    let mut worst: f64 = 0.0;
    for j in 0..path.dof() {
        let fd1 = (qp[j] - qm[j]) / (2.0 * h);
        let fd2 = (dqp[j] - dqm[j]) / (2.0 * h);
        worst = worst.max((fd1 - dq[j]).abs() / dq[j].abs().max(1.0));
        worst = worst.max((fd2 - ddq[j]).abs() / ddq[j].abs().max(1.0));
    }
    worst
}

/// The same for a Cartesian path (`p'` vs differences of `p`, `p''` vs differences of `p'`),
/// relative to `max(1, |p'|)` and `max(1, |p''|)`.
pub fn cartesian_fd_error(path: &dyn CartesianPath, s: f64, h: f64) -> f64 {
    let x = path.eval(s);
    let xp = path.eval(s + h);
    let xm = path.eval(s - h);
    let fd1 = (xp.p - xm.p) / (2.0 * h);
    let fd2 = (xp.dp - xm.dp) / (2.0 * h);
    ((fd1 - x.dp).norm() / x.dp.norm().max(1.0)).max((fd2 - x.ddp).norm() / x.ddp.norm().max(1.0))
}

/// Parameters in (h, 1 - h) at least `2 h` away from every breakpoint, `count` of them, seeded.
pub fn smooth_parameters(breakpoints: &[f64], count: usize, h: f64, seed: u64) -> Vec<f64> {
    let mut r = rng(seed);
    let mut out = Vec::new();
    while out.len() < count {
        let s = uniform(&mut r, 3.0 * h, 1.0 - 3.0 * h);
        if breakpoints.iter().all(|b| (s - b).abs() > 3.0 * h) {
            out.push(s);
        }
    }
    out
}
