//! Test support for Tandem: finds the reference fixtures and reads them.
//!
//! The fixtures (Pinocchio dynamics references, TOPP benchmark problems, toppra results and the
//! URDFs they were made from) are kept in the repository, in this crate's `data/` folder; its
//! README says what each file is, which tool and version produced it, and how
//! `data/generate.py` regenerates it. `$TANDEM_FIXTURES` may point at another copy with the same
//! layout. A test that cannot find its data fails with a message that says what to do: a
//! fixture test that silently skips would check nothing.

use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The fixtures directory: `$TANDEM_FIXTURES` when set, else this crate's `data/` folder.
///
/// # Panics
/// When that directory has no `README.md` (a missing or incomplete copy): this crate is for
/// tests only, and a test without its data must fail, not skip.
#[allow(clippy::panic)]
pub fn fixtures_dir() -> PathBuf {
    let (dir, origin) = match std::env::var_os("TANDEM_FIXTURES") {
        Some(p) => (PathBuf::from(p), "TANDEM_FIXTURES"),
        None => (
            Path::new(env!("CARGO_MANIFEST_DIR")).join("data"),
            "the repository's copy",
        ),
    };
    if !dir.join("README.md").is_file() {
        panic!(
            "reference fixtures not found at {} ({origin}): restore crates/tandem-fixtures/data \
             from git (`git checkout -- crates/tandem-fixtures/data`) or point TANDEM_FIXTURES \
             at a directory with the same layout",
            dir.display()
        );
    }
    dir
}

/// How many random cases a randomized test draws: `$TANDEM_RANDOM_CASES` when set (to run a
/// longer campaign), else the test's own `default`.
pub fn random_cases(default: u64) -> u64 {
    std::env::var("TANDEM_RANDOM_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// The lines of the first ```` ```rust ```` block after the line `heading` of a README (a
/// program the README shows, which a test keeps identical to a doctest).
///
/// # Panics
/// When the heading or the block is missing (the test then fails, saying which).
#[allow(clippy::panic)]
pub fn readme_rust_block(readme: &str, heading: &str) -> Vec<String> {
    let mut lines = readme.lines().skip_while(|l| *l != heading);
    if lines.next().is_none() {
        panic!("the README has no '{heading}' section");
    }
    let mut lines = lines.skip_while(|l| *l != "```rust");
    if lines.next().is_none() {
        panic!("the README's '{heading}' section has no ```rust block");
    }
    lines
        .take_while(|l| *l != "```")
        .map(str::to_string)
        .collect()
}

/// The visible lines (hidden `# ` lines dropped) of the first code block of a crate's docs
/// (the leading `//!` lines of its `lib.rs` text).
///
/// # Panics
/// When the docs have no code block.
#[allow(clippy::panic)]
pub fn first_doctest(lib_rs: &str) -> Vec<String> {
    let docs = lib_rs
        .lines()
        .take_while(|l| l.starts_with("//!"))
        .map(|l| l.strip_prefix("//! ").unwrap_or(&l[3..]));
    let mut lines = docs.skip_while(|l| !l.starts_with("```"));
    if lines.next().is_none() {
        panic!("the crate docs have no code block");
    }
    lines
        .take_while(|l| *l != "```")
        .filter(|l| {
            let t = l.trim_start();
            !(t == "#" || t.starts_with("# "))
        })
        .map(str::to_string)
        .collect()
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
