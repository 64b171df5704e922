//! What the program's tests share: running `tandem` from the repository root, fresh temporary
//! folders, parsing its JSON, and a trajectory CSV played faster.

#![allow(dead_code)]

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root (where `scenarios/` is).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `tandem args` in the repository root: (exit code, stdout, stderr).
pub fn tandem(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_tandem"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// An empty folder of this test process named `name`, removed with everything in it when the
/// guard is dropped (some tests write trajectories of tens of megabytes).
pub fn temp_dir(name: &str) -> TempDir {
    let dir = std::env::temp_dir().join(format!("tandem-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    TempDir(dir)
}

/// A temporary folder that is deleted when dropped; dereferences to its path.
pub struct TempDir(PathBuf);

impl std::ops::Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The JSON object `tandem` printed.
pub fn json(stdout: &str) -> Value {
    serde_json::from_str(stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {stdout}"))
}

/// The trajectory CSV `text` played with its times scaled by `factor` (< 1: faster): speeds
/// divided by `factor`, accelerations by its square, positions unchanged.
pub fn played_faster(text: &str, factor: f64) -> String {
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let cols: Vec<&str> = header.split(',').collect();
    let mut out = String::from(header) + "\n";
    for l in lines {
        let vals: Vec<String> = l
            .split(',')
            .zip(&cols)
            .map(|(x, c)| {
                let x: f64 = x.parse().unwrap();
                let f = if *c == "t" {
                    factor
                } else if c.starts_with("qdot_") || *c == "sdot" {
                    1.0 / factor
                } else if c.starts_with("qddot_") || *c == "sddot" {
                    1.0 / (factor * factor)
                } else {
                    1.0
                };
                (x * f).to_string()
            })
            .collect();
        out += &(vals.join(",") + "\n");
    }
    out
}
