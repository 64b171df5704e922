//! Shared test helpers: fixture lookup, seeded random numbers, finite differences.

#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use tandem_path::Real;

/// The shared fixtures directory: `$TANDEM_FIXTURES`, `<workspace>/../shared/fixtures`, or
/// `/work/shared/fixtures`. Panics (the test fails) when none exists.
pub fn fixtures_dir() -> PathBuf {
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut candidates = Vec::new();
    if let Ok(p) = std::env::var("TANDEM_FIXTURES") {
        candidates.push(PathBuf::from(p));
    }
    candidates.push(workspace.join("../shared/fixtures"));
    candidates.push(PathBuf::from("/work/shared/fixtures"));
    for c in &candidates {
        if c.join("README.md").is_file() {
            return c.clone();
        }
    }
    panic!("shared fixtures not found (tried {candidates:?}); set TANDEM_FIXTURES");
}

/// Number of random cases: `TANDEM_RANDOM_CASES` (default `default`).
pub fn cases(default: usize) -> usize {
    std::env::var("TANDEM_RANDOM_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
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
