//! The result files of a plan and when they are complete.
//!
//! Every result file is written atomically (tandem-plot's [`tandem_plot::write_atomically`]:
//! a temporary file in the same folder, flushed, then renamed), so an interrupted run never
//! leaves a truncated file under a result's name. `summary.json` is the completion marker:
//! a run removes the old one before it writes anything ([`prepare_folder`]) and writes the new
//! one last ([`finish`]), with a `completion` record: the hash of the scenario file's content,
//! the outcome (status, method, duration, checker, compute time) and the files written.
//!
//! A scenario's results are complete when `summary.json` has a `completion` record whose
//! `scenario_hash` is the hash of the scenario file as it is now and every file it lists
//! exists; `tandem batch --resume` skips such scenarios ([`resumed`]).

use crate::exit::CliError;
use crate::solve::{SolveOptions, Solved, Status};
use serde_json::{Value, json};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The completion marker of a results folder.
pub const SUMMARY: &str = "summary.json";

/// The results a solve wrote, and the `summary.json` [`finish`] writes after them.
#[derive(Clone, Debug)]
pub struct ResultsFolder {
    /// The output folder.
    pub dir: PathBuf,
    /// The files written there so far (not `summary.json`).
    pub files: Vec<PathBuf>,
    /// The content of `summary.json` (the completion record is added to it).
    pub summary: Value,
}

impl ResultsFolder {
    /// The results in `dir`, with `summary` as `summary.json`'s content; `value` (the JSON the
    /// solve prints) gains the folder as `output_folder`.
    pub fn new(dir: &Path, files: Vec<PathBuf>, summary: Value, value: &mut Value) -> Self {
        if let Some(obj) = value.as_object_mut() {
            obj.insert("output_folder".into(), serde_json::json!(dir));
        }
        Self {
            dir: dir.to_path_buf(),
            files,
            summary,
        }
    }
}

/// The content hash recorded in `summary.json`: FNV-1a (64 bits) of the file's bytes, as
/// `"fnv1a64:<16 hex digits>"`. It tells an edited scenario from an unchanged one; it is not a
/// cryptographic hash.
pub fn content_hash(bytes: &[u8]) -> String {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let h = bytes
        .iter()
        .fold(OFFSET, |h, &b| (h ^ u64::from(b)).wrapping_mul(PRIME));
    format!("fnv1a64:{h:016x}")
}

fn write_error(file: &Path, e: std::io::Error) -> CliError {
    CliError::input(format!("cannot write '{}': {e}", file.display()))
}

/// Writes `file` atomically with `write` (see the module documentation).
pub fn write_with<F>(file: &Path, write: F) -> Result<(), CliError>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    tandem_plot::write_atomically(file, write).map_err(|e| write_error(file, e))
}

/// Writes `text` to `file` atomically.
pub fn write_text(file: &Path, text: &str) -> Result<(), CliError> {
    tandem_plot::write_bytes_atomically(file, text.as_bytes()).map_err(|e| write_error(file, e))
}

/// Writes `v` as pretty JSON to `dir/name` atomically; returns the file.
pub fn write_json(dir: &Path, name: &str, v: &Value) -> Result<PathBuf, CliError> {
    let file = dir.join(name);
    let text = serde_json::to_string_pretty(v).map_err(|e| CliError::internal(e.to_string()))?;
    write_text(&file, &(text + "\n"))?;
    Ok(file)
}

/// Creates the output folder and removes its old completion marker, so that results
/// interrupted from here on are never taken for complete ones.
pub fn prepare_folder(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| {
        CliError::input(format!(
            "cannot create the output folder '{}': {e}",
            dir.display()
        ))
    })?;
    let marker = dir.join(SUMMARY);
    match std::fs::remove_file(&marker) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(CliError::input(format!(
            "cannot remove the old '{}': {e}",
            marker.display()
        ))),
    }
}

fn status_name(status: Status) -> &'static str {
    match status {
        Status::Optimal => "optimal",
        Status::Infeasible => "infeasible",
    }
}

fn file_names(files: &[PathBuf]) -> Vec<String> {
    files
        .iter()
        .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect()
}

/// Writes the solve's `summary.json` last, with its completion record (`scenario_hash`, the
/// outcome and the files written). Nothing to do when the solve wrote no results.
pub fn finish(solved: &Solved, scenario_hash: Option<&str>) -> Result<(), CliError> {
    let Some(res) = &solved.results else {
        return Ok(());
    };
    let mut summary = res.summary.clone();
    let record = json!({
        "scenario_hash": scenario_hash,
        "status": status_name(solved.status),
        "method": solved.json["method"].as_str().unwrap_or(""),
        "duration": solved.duration.is_finite().then_some(solved.duration),
        "check_max_violation": solved.check,
        "solve_ms": solved.solve_ms.is_finite().then_some(solved.solve_ms),
        "message": solved.message,
        "files": file_names(&res.files),
    });
    match summary.as_object_mut() {
        Some(obj) => {
            obj.insert("completion".into(), record);
        }
        None => summary = json!({"summary": summary, "completion": record}),
    }
    write_json(&res.dir, SUMMARY, &summary)?;
    Ok(())
}

/// With `--resume` ([`SolveOptions::resume`]): the earlier outcome when `dir` holds complete
/// results of the scenario as it is now (see the module documentation), else None.
pub fn resumed(opts: &SolveOptions, dir: &Path) -> Option<Solved> {
    let hash = opts.scenario_hash.as_deref().filter(|_| opts.resume)?;
    let text = std::fs::read_to_string(dir.join(SUMMARY)).ok()?;
    let summary: Value = serde_json::from_str(&text).ok()?;
    let rec = summary.get("completion")?;
    if rec["scenario_hash"].as_str() != Some(hash) {
        return None;
    }
    let files = rec["files"].as_array()?;
    if !files
        .iter()
        .all(|f| f.as_str().is_some_and(|f| dir.join(f).is_file()))
    {
        return None;
    }
    let status = match rec["status"].as_str()? {
        "optimal" => Status::Optimal,
        "infeasible" => Status::Infeasible,
        _ => return None,
    };
    let name = summary["scenario"].as_str().unwrap_or("scenario");
    let mut json = json!({
        "status": status_name(status),
        "scenario": name,
        "method": rec["method"],
        "duration": rec["duration"],
        "resumed": true,
        "output_folder": dir,
    });
    if status == Status::Infeasible
        && let Some(obj) = json.as_object_mut()
    {
        obj.insert("message".into(), rec["message"].clone());
    }
    Some(Solved {
        status,
        json,
        summary: format!(
            "{name}: skipped (--resume): complete results of this scenario in {}/\n",
            dir.display()
        ),
        message: rec["message"].as_str().unwrap_or("").to_string(),
        duration: rec["duration"].as_f64().unwrap_or(f64::INFINITY),
        check: rec["check_max_violation"].as_f64(),
        solve_ms: rec["solve_ms"].as_f64().unwrap_or(f64::NAN),
        results: None,
        resumed: true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_content_hash_tells_edited_files_apart() {
        // FNV-1a's published test value for the empty input.
        assert_eq!(content_hash(b""), "fnv1a64:cbf29ce484222325");
        assert_eq!(
            content_hash(b"gridpoints = 100"),
            content_hash(b"gridpoints = 100")
        );
        assert_ne!(
            content_hash(b"gridpoints = 100"),
            content_hash(b"gridpoints = 101")
        );
    }
}
