//! `tandem batch <dir or glob>...`: plan many scenarios in parallel on all cores (rayon), with
//! one progress bar and a summary table.

use crate::exit::{CliError, ExitKind};
use crate::solve::{SolveOptions, Status};
use crate::solve_cmd::solve_file;
use rayon::prelude::*;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;
use tandem_scenario::Overrides;

/// Arguments of `tandem batch`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  tandem batch studies/
  tandem batch 'studies/**/*.toml' --out /tmp/batch --no-plots
  RAYON_NUM_THREADS=1 tandem batch studies/ --quiet      (one core)
  tandem batch studies/ --resume                        (after an interruption: plan the rest)

A folder means every .toml and .json file in it (not in subfolders), except model files
(with [[joint]] sections) and hidden files (names starting with '.'); a glob pattern is
expanded by Tandem (quote it). Each scenario writes its results to its own output folder, or
to <out>/<file name>/ with --out. Exit code 0 when every plan is found, 2 when some problem is
infeasible, 1 when some file is bad, 3 on an internal error.

With --resume, a scenario whose results are complete is not planned again: its summary.json
(written last, atomically) records the hash of the scenario file, and that hash is the file's
as it is now, and every result file it lists exists.")]
pub struct BatchArgs {
    /// Folders or glob patterns of scenario (.toml) and problem (.json) files.
    #[arg(required = true)]
    pub inputs: Vec<String>,
    /// Parent folder of the results (one subfolder per file).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write no plots.
    #[arg(long)]
    pub no_plots: bool,
    /// Threads (default: all cores, or RAYON_NUM_THREADS).
    #[arg(long, short)]
    pub jobs: Option<usize>,
    /// Print one JSON object on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
    /// Skip scenarios whose results are complete (summary.json of the unchanged scenario file,
    /// every result file it lists present); plan the others.
    #[arg(long)]
    pub resume: bool,
}

fn collect(inputs: &[String]) -> Result<Vec<PathBuf>, CliError> {
    let mut files = Vec::new();
    for input in inputs {
        let p = PathBuf::from(input);
        if p.is_dir() {
            let rd = std::fs::read_dir(&p)
                .map_err(|e| CliError::input(format!("{input}: cannot list: {e}")))?;
            // Model files (`[[joint]]`) next to the scenarios that use them are not plans, and
            // hidden files (an editor's, a script's temporary copy) are not the user's.
            let mut found: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.is_file()
                        && !f
                            .file_name()
                            .is_some_and(|n| n.to_string_lossy().starts_with('.'))
                        && f.extension().is_some_and(|e| e == "toml" || e == "json")
                        && !std::fs::read_to_string(f)
                            .is_ok_and(|t| tandem_scenario::is_model_file(&t))
                })
                .collect();
            found.sort();
            files.extend(found);
        } else if p.is_file() {
            files.push(p);
        } else {
            let paths = glob::glob(input).map_err(|e| {
                CliError::input(format!("{input}: not a folder, file or glob pattern: {e}"))
            })?;
            let mut found: Vec<PathBuf> = paths
                .filter_map(Result::ok)
                .filter(|f| f.is_file())
                .collect();
            if found.is_empty() {
                return Err(CliError::input(format!(
                    "{input}: no such folder or file, and no file matches it as a pattern"
                )));
            }
            found.sort();
            files.extend(found);
        }
    }
    if files.is_empty() {
        return Err(CliError::input(format!(
            "no scenario (.toml) or problem (.json) files in {}",
            inputs.join(", ")
        )));
    }
    Ok(files)
}

struct Row {
    file: PathBuf,
    kind: Option<ExitKind>,
    status: String,
    method: String,
    duration: f64,
    check: Option<f64>,
    solve_ms: f64,
    message: String,
    skipped: bool,
}

/// Runs `tandem batch`.
pub fn run(args: &BatchArgs) -> Result<serde_json::Value, CliError> {
    let files = collect(&args.inputs)?;
    let show = crate::progress::enabled(args.quiet, args.json);
    let pb = crate::progress::bar(show, files.len() as u64, "planning");
    let start = Instant::now();
    let work = || -> Vec<Row> {
        files
            .par_iter()
            .map(|file| {
                let stem = file
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "scenario".into());
                let over = Overrides {
                    out: args.out.as_ref().map(|o| o.join(&stem)),
                    no_plots: args.no_plots,
                    ..Default::default()
                };
                let opts = SolveOptions {
                    repeats: 1,
                    resume: args.resume,
                    ..Default::default()
                };
                let outcome = std::panic::catch_unwind(|| solve_file(file, &over, &opts))
                    .unwrap_or_else(|_| Err(CliError::internal("panicked (a bug)")));
                pb.inc(1);
                match outcome {
                    Ok(s) => Row {
                        file: file.clone(),
                        kind: (s.status == Status::Infeasible).then_some(ExitKind::Infeasible),
                        status: match s.status {
                            Status::Optimal => "optimal".into(),
                            Status::Infeasible => "infeasible".into(),
                        },
                        method: s.json["method"].as_str().unwrap_or("").to_string(),
                        duration: s.duration,
                        check: s.check,
                        solve_ms: s.solve_ms,
                        message: s.message,
                        skipped: s.resumed,
                    },
                    Err(e) => Row {
                        file: file.clone(),
                        kind: Some(e.kind),
                        status: match e.kind {
                            ExitKind::Input => "error".into(),
                            ExitKind::Infeasible => "infeasible".into(),
                            ExitKind::Internal => "internal error".into(),
                        },
                        method: String::new(),
                        duration: f64::NAN,
                        check: None,
                        solve_ms: f64::NAN,
                        message: e.message,
                        skipped: false,
                    },
                }
            })
            .collect()
    };
    let rows = match args.jobs {
        Some(0) => return Err(CliError::input("--jobs: must be at least 1")),
        Some(j) => rayon::ThreadPoolBuilder::new()
            .num_threads(j)
            .build()
            .map_err(|e| CliError::internal(format!("thread pool: {e}")))?
            .install(work),
        None => work(),
    };
    pb.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let threads = args.jobs.unwrap_or_else(rayon::current_num_threads);
    let solved = rows.iter().filter(|r| r.kind.is_none()).count();
    let skipped = rows.iter().filter(|r| r.skipped).count();
    if !args.json && !args.quiet {
        let width = rows
            .iter()
            .map(|r| r.file.display().to_string().len())
            .max()
            .unwrap_or(4)
            .max(4);
        println!(
            "{:<width$}  {:<10}  {:<6}  {:>12}  {:>12}  {:>10}",
            "file", "status", "method", "duration (s)", "check (max)", "solve (ms)"
        );
        for r in &rows {
            let check = r
                .check
                .map(|c| {
                    if c == 0.0 {
                        "0".to_string()
                    } else {
                        format!("{c:.2e}")
                    }
                })
                .unwrap_or_else(|| "-".into());
            let dur = if r.duration.is_finite() {
                format!("{:.4}", r.duration)
            } else {
                "-".into()
            };
            let ms = if r.skipped {
                "skipped".into()
            } else if r.solve_ms.is_finite() {
                format!("{:.2}", r.solve_ms)
            } else {
                "-".into()
            };
            println!(
                "{:<width$}  {:<10}  {:<6}  {:>12}  {:>12}  {:>10}",
                r.file.display(),
                r.status,
                r.method,
                dur,
                check,
                ms
            );
            if r.kind.is_some() && !r.message.is_empty() {
                println!("{:<width$}    {}", "", r.message);
            }
        }
        let resumed = if skipped > 0 {
            format!(
                " ({skipped} skipped: complete results of an earlier run, --resume; {} planned now)",
                rows.len() - skipped
            )
        } else {
            String::new()
        };
        println!(
            "{solved} of {} planned{resumed} in {wall:.2} s wall time on {threads} thread(s)",
            rows.len()
        );
    }
    let value = json!({
        "status": if solved == rows.len() { "optimal" } else { "partial" },
        "files": rows.len(),
        "solved": solved,
        "skipped": skipped,
        "planned": rows.len() - skipped,
        "wall_seconds": wall,
        "threads": threads,
        "results": rows.iter().map(|r| json!({
            "file": r.file,
            "status": r.status,
            "method": r.method,
            "duration": r.duration.is_finite().then_some(r.duration),
            "check_max_violation": r.check,
            "solve_ms": r.solve_ms.is_finite().then_some(r.solve_ms),
            "message": (!r.message.is_empty()).then_some(&r.message),
            "skipped": r.skipped,
        })).collect::<Vec<_>>(),
    });
    let worst = rows.iter().filter_map(|r| r.kind).max_by_key(|k| match k {
        ExitKind::Infeasible => 1,
        ExitKind::Input => 2,
        ExitKind::Internal => 3,
    });
    match worst {
        None => Ok(value),
        Some(kind) => Err(CliError {
            kind,
            message: format!(
                "{} of {} files were not planned",
                rows.len() - solved,
                rows.len()
            ),
            json: Some(value),
        }),
    }
}
