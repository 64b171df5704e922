//! Test support for Tandem: finds the shared reference fixtures and reads them.
//!
//! The fixtures (Pinocchio dynamics references, TOPP benchmark problems and toppra results)
//! live outside the repository, read-only, in `shared/fixtures` next to the checkout. They are
//! looked up, in order, at `$TANDEM_FIXTURES`, `<workspace>/../shared/fixtures` and
//! `/work/shared/fixtures`. Tests that need them fail with a clear message when none exists:
//! a fixture test that silently skips would check nothing.

use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The fixtures directory (see the crate docs for the search order).
///
/// # Panics
/// When no fixtures directory exists: this crate is for tests only.
#[allow(clippy::panic)]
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
    panic!(
        "shared fixtures not found (tried {candidates:?}); set TANDEM_FIXTURES to the fixtures directory"
    );
}

/// Path of a file inside the fixtures directory, e.g. `fixture("robots/panda.urdf")`.
pub fn fixture(rel: &str) -> PathBuf {
    fixtures_dir().join(rel)
}

/// Reads and parses a JSON fixture.
///
/// # Panics
/// When the file is missing or malformed (tests only).
#[allow(clippy::panic)]
pub fn read_json<T: for<'de> Deserialize<'de>>(rel: &str) -> T {
    let path = fixture(rel);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read fixture {}: {e}", path.display()));
    serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("cannot parse fixture {}: {e}", path.display()))
}

/// `dynamics/<robot>.json`: Pinocchio references at seeded states.
#[derive(Debug, Deserialize)]
pub struct DynamicsFixture {
    /// Robot name.
    pub robot: String,
    /// URDF path relative to the dynamics directory.
    pub urdf: String,
    /// Degrees of freedom.
    pub dof: usize,
    /// Movable joints in order.
    pub joint_names: Vec<String>,
    /// The frame of `frame_position`, `frame_rotation` and `jacobian`.
    pub frame_name: String,
    /// The states.
    pub states: Vec<DynamicsState>,
}

/// One state of a [`DynamicsFixture`].
#[derive(Debug, Deserialize)]
pub struct DynamicsState {
    /// Joint positions (rad).
    pub q: Vec<f64>,
    /// Joint velocities (rad/s).
    pub v: Vec<f64>,
    /// Joint accelerations (rad/s^2).
    pub a: Vec<f64>,
    /// `rnea(q, v, a)` (N m).
    pub tau: Vec<f64>,
    /// Mass matrix, row-major.
    #[serde(rename = "M")]
    pub mass_matrix: Vec<Vec<f64>>,
    /// Nonlinear effects.
    pub nle: Vec<f64>,
    /// Generalized gravity.
    pub g: Vec<f64>,
    /// Frame origin in world coordinates (m).
    pub frame_position: Vec<f64>,
    /// Frame rotation, row-major, frame -> world.
    pub frame_rotation: Vec<Vec<f64>>,
    /// 6 x dof world-aligned Jacobian, linear rows first.
    pub jacobian: Vec<Vec<f64>>,
}

/// Loads `dynamics/<robot>.json`.
pub fn dynamics_fixture(robot: &str) -> DynamicsFixture {
    read_json(&format!("dynamics/{robot}.json"))
}

/// `true` when `got` agrees with `want` to `rel` relative tolerance with absolute floor `abs`.
pub fn close(got: f64, want: f64, rel: f64, abs: f64) -> bool {
    (got - want).abs() <= abs.max(rel * want.abs())
}
