//! A fuzz campaign over the input files, run as an ordinary test: it mutates the bundled
//! scenarios, model files, URDFs and benchmark problems and runs `tandem solve` on each
//! mutated case in process (`tandem_cli::run`), asserting that the program never panics, never
//! reports an internal error, ends with an exit kind of solved / bad input / infeasible, writes
//! a complete `summary.json` when it succeeds, and finishes each case within a time limit.
//!
//! The mutations know the formats: on the parsed TOML or JSON tree (a number to NaN, infinity,
//! a huge, tiny, negative or zero value; a value to the wrong type: number to string, list to
//! scalar, scalar to list; keys deleted or renamed; list elements deleted, duplicated, swapped)
//! and on the text (numbers replaced, lines deleted, duplicated and swapped, truncation), for
//! URDFs on the text only. Each case applies one to three of them to one bundled file and
//! plans a scenario that uses the file, with few gridpoints (`--gridpoints 24`) so that a case
//! takes well under a second; one case in eight also draws the plots.
//!
//! The random choices come from proptest's generator (`TestRng`, ChaCha). Every case has its
//! own, seeded from the campaign seed and the case number, so any case is reproduced alone. Settings (environment variables):
//!
//! * `TANDEM_FUZZ_CASES` (default 400, about 30 s on two cores): how many cases;
//! * `TANDEM_FUZZ_SEED` (default 20261222): the campaign seed;
//! * `TANDEM_FUZZ_CASE`: run only this case number (to reproduce a failure);
//! * `TANDEM_FUZZ_TIMEOUT_S` (default 60): a case running longer fails as a hang;
//! * `TANDEM_FUZZ_SLOW_S` (default 2): cases longer than this are listed as slow (not a
//!   failure: the machine may be busy).
//!
//! A longer campaign: `TANDEM_FUZZ_CASES=20000 cargo test --release -p tandem-cli --test fuzz
//! -- --nocapture`. A failing case's inputs are kept in `<temp>/tandem-fuzz-failures/` and
//! the test prints the command that reproduces it.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use proptest::prelude::RngExt;
use proptest::test_runner::{RngAlgorithm, TestRng};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::mpsc;
use std::time::{Duration, Instant};
use tandem_cli::{Exit, ExitKind};

/// Gridpoints forced on every case that accepts `--gridpoints` (all but robot-and-table and
/// optimal control).
const GRIDPOINTS: usize = 24;
/// One case in this many also draws the plots.
const PLOTS_EVERY: u64 = 8;
/// The campaign stops after this many hung cases.
const MAX_HANGS: usize = 3;

fn env_u64(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("{name} = '{v}': expected a whole number")),
        Err(_) => default,
    }
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Toml,
    Json,
    Urdf,
}

/// A bundled file: its path relative to the repository root, its text, and the files to plan
/// when it is mutated (itself, or the scenarios and problems that use it).
struct Seed {
    rel: String,
    text: String,
    format: Format,
    runners: Vec<String>,
}

fn list(dir: &str, ext: &str) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root().join(dir))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(ext) && !n.starts_with('.'))
        .map(|n| format!("{dir}/{n}"))
        .collect();
    v.sort();
    v
}

fn is_model_file(text: &str) -> bool {
    text.lines()
        .any(|l| l.trim_start().starts_with("[[joint]]"))
}

/// An optimal-control scenario with less work per case: its first weight only, no payload
/// search, a node limit of 400 and 41 checked samples (its sweep and search take seconds where other kinds of
/// scenario take milliseconds on few gridpoints); other texts unchanged.
fn lighter(text: String) -> String {
    if !text.lines().any(|l| l.trim_start().starts_with("[[link]]")) {
        return text;
    }
    let mut out = Vec::new();
    let mut in_payload = false;
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with('[') {
            in_payload = t.starts_with("[payload]");
        }
        if in_payload {
            continue;
        }
        if let Some(rest) = t.strip_prefix("joint_speed_weight = [") {
            let first = rest.split([',', ']']).next().unwrap_or("1.0").trim();
            out.push(format!("joint_speed_weight = [{first}]"));
        } else if t.starts_with("max_nodes = ") {
            out.push("max_nodes = 400".to_string());
            out.push("samples = 41".to_string());
        } else {
            out.push(line.to_string());
        }
    }
    out.join("\n") + "\n"
}

fn corpus() -> Vec<Seed> {
    let read = |rel: &str| std::fs::read_to_string(root().join(rel)).unwrap();
    let scenarios = list("scenarios", ".toml");
    let problems = list("bench/problems", ".json");
    let plans: Vec<(String, String)> = scenarios
        .iter()
        .chain(&problems)
        .map(|r| (r.clone(), read(r)))
        .filter(|(_, t)| !is_model_file(t))
        .collect();
    let users = |rel: &str| -> Vec<String> {
        let name = Path::new(rel).file_name().unwrap().to_string_lossy();
        plans
            .iter()
            .filter(|(_, t)| t.contains(&*name))
            .map(|(r, _)| r.clone())
            .collect()
    };
    let mut seeds = Vec::new();
    for rel in scenarios
        .iter()
        .chain(&problems)
        .chain(&list("robots", ".urdf"))
    {
        let text = lighter(read(rel));
        let format = if rel.ends_with(".json") {
            Format::Json
        } else if rel.ends_with(".urdf") {
            Format::Urdf
        } else {
            Format::Toml
        };
        let runners = if format == Format::Urdf || is_model_file(&text) {
            users(rel)
        } else {
            vec![rel.clone()]
        };
        assert!(!runners.is_empty(), "{rel}: no bundled scenario uses it");
        seeds.push(Seed {
            rel: rel.clone(),
            text,
            format,
            runners,
        });
    }
    seeds
}

// ---------------------------------------------------------------------------------------
// Mutations
// ---------------------------------------------------------------------------------------

/// Stand-ins for the floats JSON cannot hold; replaced in the serialized TOML.
const NAN: &str = "__fuzz_nan__";
const INF: &str = "__fuzz_inf__";
const NINF: &str = "__fuzz_ninf__";

fn special_number(rng: &mut TestRng, old: f64) -> (Value, String) {
    let v = match rng.random_range(0..12) {
        0 => Value::from(NAN),
        1 => Value::from(INF),
        2 => Value::from(NINF),
        3 => Value::from(1e300),
        4 => Value::from(-1e300),
        5 => Value::from(0.0),
        6 => Value::from(-old),
        7 => Value::from(1e-300),
        8 => Value::from(i64::MAX),
        9 => Value::from(-1),
        10 => Value::from(0),
        _ => Value::from(old * 1e6),
    };
    let shown = match v.as_str() {
        Some(NAN) => "nan".to_string(),
        Some(INF) => "inf".to_string(),
        Some(NINF) => "-inf".to_string(),
        _ => v.to_string(),
    };
    (v, shown)
}

/// One change to the node at `path`; returns what it did.
fn mutate_node(rng: &mut TestRng, node: &mut Value, path: &str) -> String {
    match node {
        Value::Number(n) => {
            let old = n.as_f64().unwrap_or(1.0);
            match rng.random_range(0..4) {
                0 => {
                    *node = Value::from(old.to_string());
                    format!("{path}: number {old} to the string \"{old}\"")
                }
                1 => {
                    *node = Value::from(vec![old, old]);
                    format!("{path}: number {old} to the list [{old}, {old}]")
                }
                _ => {
                    let (v, shown) = special_number(rng, old);
                    *node = v;
                    format!("{path}: {old} to {shown}")
                }
            }
        }
        Value::String(s) => {
            let old = s.clone();
            match rng.random_range(0..4) {
                0 => {
                    *node = Value::from(1.5);
                    format!("{path}: string \"{old}\" to the number 1.5")
                }
                1 => {
                    *node = Value::from("");
                    format!("{path}: string \"{old}\" to \"\"")
                }
                2 => {
                    *node = Value::from(format!("{old}x"));
                    format!("{path}: string \"{old}\" to \"{old}x\"")
                }
                _ => {
                    *node = Value::from(vec![old.clone()]);
                    format!("{path}: string \"{old}\" to the list [\"{old}\"]")
                }
            }
        }
        Value::Bool(b) => {
            let old = *b;
            if rng.random_bool(0.5) {
                *node = Value::from(!old);
                format!("{path}: {old} to {}", !old)
            } else {
                *node = Value::from(1);
                format!("{path}: {old} to the number 1")
            }
        }
        Value::Array(a) if !a.is_empty() => {
            let n = a.len();
            let i = rng.random_range(0..n);
            match rng.random_range(0..6) {
                0 => {
                    a.remove(i);
                    format!("{path}: element {i} of {n} deleted")
                }
                1 => {
                    let e = a[i].clone();
                    a.insert(i, e);
                    format!("{path}: element {i} of {n} duplicated")
                }
                2 => {
                    let j = rng.random_range(0..n);
                    a.swap(i, j);
                    format!("{path}: elements {i} and {j} swapped")
                }
                3 => {
                    *node = a[0].clone();
                    format!("{path}: list of {n} to its first element")
                }
                4 => {
                    a.clear();
                    format!("{path}: list of {n} emptied")
                }
                _ => {
                    let e = a[n - 1].clone();
                    a.extend(std::iter::repeat_n(e, 30));
                    format!("{path}: last element repeated 30 more times")
                }
            }
        }
        Value::Array(_) => {
            *node = Value::from(0);
            format!("{path}: empty list to 0")
        }
        Value::Object(m) if !m.is_empty() => {
            let keys: Vec<String> = m.keys().cloned().collect();
            let k = keys[rng.random_range(0..keys.len())].clone();
            match rng.random_range(0..3) {
                0 => {
                    m.remove(&k);
                    format!("{path}: key '{k}' deleted")
                }
                1 => {
                    let v = m.remove(&k).unwrap_or(Value::Null);
                    m.insert(format!("{k}s"), v);
                    format!("{path}: key '{k}' renamed '{k}s'")
                }
                _ => {
                    *node = Value::from(2.0);
                    format!("{path}: table to the number 2.0")
                }
            }
        }
        other => {
            *other = Value::from(0);
            format!("{path}: to 0")
        }
    }
}

/// All node paths of `v` (JSON pointers), the root excluded.
fn node_paths(v: &Value, at: &str, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            for (k, c) in m {
                let p = format!("{at}/{}", k.replace('~', "~0").replace('/', "~1"));
                out.push(p.clone());
                node_paths(c, &p, out);
            }
        }
        Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                let p = format!("{at}/{i}");
                out.push(p.clone());
                node_paths(c, &p, out);
            }
        }
        _ => {}
    }
}

/// A change on the parsed tree of a TOML or JSON file; None when the text does not parse (or
/// the result cannot be written in the format).
fn mutate_tree(rng: &mut TestRng, text: &str, format: Format) -> Option<(String, String)> {
    let mut tree: Value = match format {
        Format::Toml => toml::from_str(text).ok()?,
        Format::Json => serde_json::from_str(text).ok()?,
        Format::Urdf => return None,
    };
    let mut paths = Vec::new();
    node_paths(&tree, "", &mut paths);
    if paths.is_empty() {
        return None;
    }
    let path = paths[rng.random_range(0..paths.len())].clone();
    let what = mutate_node(rng, tree.pointer_mut(&path)?, &path);
    let text = match format {
        Format::Toml => toml::to_string(&tree)
            .ok()?
            .replace(&format!("\"{NAN}\""), "nan")
            .replace(&format!("\"{INF}\""), "inf")
            .replace(&format!("\"{NINF}\""), "-inf"),
        _ => serde_json::to_string_pretty(&tree)
            .ok()?
            .replace(&format!("\"{NAN}\""), "1e308")
            .replace(&format!("\"{INF}\""), "1e308")
            .replace(&format!("\"{NINF}\""), "-1e308"),
    };
    Some((text, what))
}

/// Byte ranges of the numbers in `text` (not parts of names such as `joint1`).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || ((b[i] == b'-' || b[i] == b'.') && b.get(i + 1).is_some_and(|c| c.is_ascii_digit()));
        let after_name = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !after_name {
            let s = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || b[i] == b'.'
                    || ((b[i] == b'e' || b[i] == b'E')
                        && b.get(i + 1)
                            .is_some_and(|c| c.is_ascii_digit() || *c == b'-')))
            {
                i += if b[i] == b'e' || b[i] == b'E' { 2 } else { 1 };
            }
            if b[i - 1].is_ascii_alphabetic() || b.get(i).is_some_and(|c| c.is_ascii_alphabetic()) {
                continue;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// A change on the text: a number replaced, a line deleted, duplicated or swapped, the text
/// truncated, a list turned into a scalar.
fn mutate_text(rng: &mut TestRng, text: &str, format: Format) -> (String, String) {
    let lines: Vec<&str> = text.lines().collect();
    let nums = numbers(text);
    let pick = rng.random_range(0..7);
    match pick {
        0 | 1 if !nums.is_empty() => {
            let (s, e) = nums[rng.random_range(0..nums.len())];
            let old = &text[s..e];
            let line = text[..s].matches('\n').count() + 1;
            let new = match (rng.random_range(0..10), format) {
                (0, Format::Json) => "NaN".to_string(),
                (0, _) => "nan".to_string(),
                (1, Format::Json) => "1e999".to_string(),
                (1, _) => "inf".to_string(),
                (2, Format::Json) => "-1e999".to_string(),
                (2, _) => "-inf".to_string(),
                (3, _) => "1e300".to_string(),
                (4, _) => "0".to_string(),
                (5, _) => format!("-{old}"),
                (6, _) => "1e-300".to_string(),
                (7, Format::Urdf) => "abc".to_string(),
                (7, _) => format!("\"{old}\""),
                (8, Format::Urdf) => String::new(),
                (8, _) => format!("[{old}]"),
                _ => "99999999999999999999".to_string(),
            };
            (
                format!("{}{new}{}", &text[..s], &text[e..]),
                format!("line {line}: {old} to {new}"),
            )
        }
        2 if lines.len() > 1 => {
            let i = rng.random_range(0..lines.len());
            let mut l = lines.clone();
            let gone = l.remove(i);
            (
                l.join("\n") + "\n",
                format!("line {} deleted: {}", i + 1, gone.trim()),
            )
        }
        3 if !lines.is_empty() => {
            let i = rng.random_range(0..lines.len());
            let mut l = lines.clone();
            l.insert(i, lines[i]);
            (
                l.join("\n") + "\n",
                format!("line {} duplicated: {}", i + 1, lines[i].trim()),
            )
        }
        4 if lines.len() > 1 => {
            let i = rng.random_range(0..lines.len());
            let j = if rng.random_bool(0.5) {
                (i + 1).min(lines.len() - 1)
            } else {
                rng.random_range(0..lines.len())
            };
            let mut l = lines.clone();
            l.swap(i, j);
            (
                l.join("\n") + "\n",
                format!("lines {} and {} swapped", i + 1, j + 1),
            )
        }
        5 => {
            let mut cut = rng.random_range(0..text.len().max(1));
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            (
                text[..cut].to_string(),
                format!("truncated to {cut} of {} bytes", text.len()),
            )
        }
        _ => {
            // A list to a scalar: `[...]` (matching brackets) to its first number.
            let opens: Vec<usize> = text.match_indices('[').map(|(i, _)| i).collect();
            let Some(&s) = (!opens.is_empty()).then(|| &opens[rng.random_range(0..opens.len())])
            else {
                return (text.to_string(), "unchanged (no list)".into());
            };
            let mut depth = 0;
            let mut end = None;
            for (k, c) in text[s..].char_indices() {
                match c {
                    '[' => depth += 1,
                    ']' => {
                        depth -= 1;
                        if depth == 0 {
                            end = Some(s + k + 1);
                            break;
                        }
                    }
                    _ => {}
                }
            }
            let Some(e) = end else {
                return (text.to_string(), "unchanged (unclosed list)".into());
            };
            let first = numbers(&text[s..e])
                .first()
                .map(|&(a, b)| text[s + a..s + b].to_string())
                .unwrap_or_else(|| "1.0".into());
            let line = text[..s].matches('\n').count() + 1;
            (
                format!("{}{first}{}", &text[..s], &text[e..]),
                format!("line {line}: a list to its first number {first}"),
            )
        }
    }
}

/// The mutated text and what was done.
fn mutate(rng: &mut TestRng, seed: &Seed) -> (String, Vec<String>) {
    let mut text = seed.text.clone();
    let mut done = Vec::new();
    let count = if rng.random_bool(0.6) {
        1
    } else {
        rng.random_range(2..=3)
    };
    for _ in 0..count {
        let tree = if seed.format != Format::Urdf && rng.random_bool(0.6) {
            mutate_tree(rng, &text, seed.format)
        } else {
            None
        };
        let (t, what) = tree.unwrap_or_else(|| mutate_text(rng, &text, seed.format));
        text = t;
        done.push(what);
    }
    (text, done)
}

// ---------------------------------------------------------------------------------------
// Running a case
// ---------------------------------------------------------------------------------------

/// Panic messages of the current case (the hook records them instead of printing).
static PANICS: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// The innermost Tandem function on the stack and its source line (where a panic in the
/// standard library, such as a capacity overflow, was called from).
fn tandem_frame() -> String {
    let trace = std::backtrace::Backtrace::force_capture().to_string();
    let lines: Vec<&str> = trace.lines().map(str::trim).collect();
    for (k, l) in lines.iter().enumerate() {
        let symbol = l.split_once(": ").map(|(_, s)| s).unwrap_or("");
        if symbol.starts_with("tandem_") && !symbol.starts_with("tandem_cli::run") {
            let at = lines
                .get(k + 1)
                .and_then(|n| n.strip_prefix("at "))
                .unwrap_or("");
            let at = at.rsplit_once("crates/").map_or(at, |(_, p)| p);
            return format!("{symbol} ({at})");
        }
    }
    "no Tandem frame".into()
}

struct Case {
    number: u64,
    file: String,
    runner: String,
    mutations: Vec<String>,
    text: String,
    args: Vec<String>,
}

#[derive(Debug)]
enum Failure {
    Panic(String),
    Internal(String),
    Hang,
    Contract(String),
}

impl Failure {
    /// The kind and the message without numbers, to tell distinct failures apart.
    fn signature(&self) -> String {
        // Numbers (with their decimal points) become one '#'.
        let strip = |m: &str| -> String {
            let mut out = String::new();
            for c in m.lines().next().unwrap_or("").chars() {
                let digit = c.is_ascii_digit() || (c == '.' && out.ends_with('#'));
                if !digit {
                    out.push(c);
                } else if !out.ends_with('#') {
                    out.push('#');
                }
            }
            out
        };
        match self {
            Failure::Panic(m) => format!("panic: {}", strip(m)),
            Failure::Internal(m) => format!("internal error: {}", strip(m)),
            Failure::Hang => "hang".into(),
            Failure::Contract(m) => format!("contract: {}", strip(m)),
        }
    }
}

/// Writes the case into the work folder, runs it, and restores the file.
fn run_case(work: &Path, case: &Case, timeout: Duration) -> (Result<Exit, Failure>, Duration) {
    let target = work.join(&case.file);
    std::fs::write(&target, &case.text).unwrap();
    PANICS.lock().unwrap().clear();
    let (tx, rx) = mpsc::channel();
    let args = case.args.clone();
    let start = Instant::now();
    std::thread::Builder::new()
        .name(format!("fuzz-case-{}", case.number))
        .spawn(move || {
            let mut out = Vec::new();
            let mut err = Vec::new();
            let exit = tandem_cli::run(args, &mut out, &mut err);
            let _ = tx.send((exit, out, err));
        })
        .unwrap();
    let got = rx.recv_timeout(timeout);
    let elapsed = start.elapsed();
    let original = root().join(&case.file);
    std::fs::copy(original, &target).unwrap();
    let Ok((exit, out, err)) = got else {
        return (Err(Failure::Hang), elapsed);
    };
    let panics = std::mem::take(&mut *PANICS.lock().unwrap());
    if let Some(p) = panics.first() {
        return (Err(Failure::Panic(p.clone())), elapsed);
    }
    let out = String::from_utf8_lossy(&out).into_owned();
    let err = String::from_utf8_lossy(&err).into_owned();
    let json: Value = match serde_json::from_str(&out) {
        Ok(v) => v,
        Err(e) => {
            return (
                Err(Failure::Contract(format!(
                    "--json printed no JSON ({e}): {out}"
                ))),
                elapsed,
            );
        }
    };
    let message = json["message"].as_str().unwrap_or("").to_string();
    let status = json["status"].as_str();
    let verdict = match exit {
        Exit::Failure(ExitKind::Internal) => Err(Failure::Internal(if message.is_empty() {
            err.clone()
        } else {
            message.clone()
        })),
        Exit::Failure(ExitKind::Input) if message.trim().is_empty() => {
            Err(Failure::Contract("bad input without a message".to_string()))
        }
        Exit::Failure(ExitKind::Input) if status != Some("error") => Err(Failure::Contract(
            format!("bad input with JSON status {status:?}"),
        )),
        Exit::Failure(ExitKind::Infeasible) if status.is_some_and(|s| s != "infeasible") => Err(
            Failure::Contract(format!("infeasible with JSON status {status:?}")),
        ),
        Exit::Success if status.is_some_and(|s| s != "optimal") => Err(Failure::Contract(format!(
            "exit 0 with JSON status {status:?}"
        ))),
        Exit::Success | Exit::Failure(ExitKind::Infeasible) => {
            complete_results(&json).map(|()| exit)
        }
        Exit::Failure(ExitKind::Input) => Ok(exit),
    };
    (verdict, elapsed)
}

/// A planned (or infeasible) case wrote a complete `summary.json`: it parses and every file
/// its completion record lists exists.
fn complete_results(json: &Value) -> Result<(), Failure> {
    let Some(dir) = json["output_folder"].as_str() else {
        return Ok(());
    };
    let dir = Path::new(dir);
    let text = std::fs::read_to_string(dir.join("summary.json"))
        .map_err(|e| Failure::Contract(format!("no summary.json: {e}")))?;
    let summary: Value = serde_json::from_str(&text)
        .map_err(|e| Failure::Contract(format!("summary.json is not JSON: {e}")))?;
    let files = summary["completion"]["files"]
        .as_array()
        .ok_or_else(|| Failure::Contract("summary.json without a completion record".into()))?;
    for f in files {
        let f = f.as_str().unwrap_or("");
        if !dir.join(f).is_file() {
            return Err(Failure::Contract(format!(
                "summary.json lists {f}, not written"
            )));
        }
    }
    Ok(())
}

/// The generator of case `number`: proptest's ChaCha generator, seeded from the campaign seed
/// and the case number alone, so that a case is reproduced without the ones before it.
fn case_rng(campaign: u64, number: u64) -> TestRng {
    let mut seed = [0u8; 32];
    seed[..8].copy_from_slice(&campaign.to_le_bytes());
    seed[8..16].copy_from_slice(&number.to_le_bytes());
    TestRng::from_seed(RngAlgorithm::ChaCha, &seed)
}

fn build_case(seeds: &[Seed], campaign: u64, number: u64, work: &Path) -> Case {
    let mut rng = case_rng(campaign, number);
    let seed = &seeds[rng.random_range(0..seeds.len())];
    let runner = seed.runners[rng.random_range(0..seed.runners.len())].clone();
    let (text, mutations) = mutate(&mut rng, seed);
    let out = work.join(format!("out-{number}"));
    let mut args: Vec<String> = vec![
        "tandem".into(),
        "solve".into(),
        work.join(&runner).display().to_string(),
        "--json".into(),
        "--out".into(),
        out.display().to_string(),
    ];
    // Robot-and-table and optimal-control scenarios have no grid to coarsen.
    let gridless = seeds.iter().find(|s| s.rel == runner).is_some_and(|s| {
        s.text.contains("[split]") || s.text.contains("[table]") || s.text.contains("[[link]]")
    });
    if !gridless {
        args.extend(["--gridpoints".into(), GRIDPOINTS.to_string()]);
    }
    if !number.is_multiple_of(PLOTS_EVERY) {
        args.push("--no-plots".into());
    }
    Case {
        number,
        file: seed.rel.clone(),
        runner,
        mutations,
        text,
        args,
    }
}

/// Copies the bundled scenarios, robots and problems into `work`, as laid out in the
/// repository, so that relative paths between them hold.
fn prepare_work(work: &Path, seeds: &[Seed]) {
    let _ = std::fs::remove_dir_all(work);
    for s in seeds {
        let to = work.join(&s.rel);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::write(&to, &s.text).unwrap();
    }
}

#[test]
fn mutated_inputs_never_crash_the_program() {
    let cases = env_u64("TANDEM_FUZZ_CASES", 400);
    let campaign = env_u64("TANDEM_FUZZ_SEED", 20_261_222);
    let only = std::env::var("TANDEM_FUZZ_CASE")
        .ok()
        .map(|v| v.parse::<u64>().expect("TANDEM_FUZZ_CASE: a case number"));
    let timeout = Duration::from_secs(env_u64("TANDEM_FUZZ_TIMEOUT_S", 60));
    let slow = Duration::from_secs_f64(env_u64("TANDEM_FUZZ_SLOW_S", 2) as f64);
    std::panic::set_hook(Box::new(|info| {
        let payload = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let place = info
            .location()
            .map(|l| format!("{}:{}", l.file(), l.line()))
            .unwrap_or_default();
        if let Ok(mut p) = PANICS.lock() {
            p.push(format!("{payload} at {place}, in {}", tandem_frame()));
        }
    }));
    let seeds = corpus();
    let work = std::env::temp_dir().join(format!("tandem-fuzz-{}", std::process::id()));
    prepare_work(&work, &seeds);
    let numbers: Vec<u64> = match only {
        Some(k) => vec![k],
        None => (0..cases).collect(),
    };
    let start = Instant::now();
    let mut failures: Vec<(String, Case, Failure)> = Vec::new();
    let mut slow_cases: Vec<(u64, Duration)> = Vec::new();
    let mut kinds = [0usize; 3];
    let mut ran = 0;
    for &k in &numbers {
        ran += 1;
        let case = build_case(&seeds, campaign, k, &work);
        let (verdict, took) = run_case(&work, &case, timeout);
        if !matches!(verdict, Err(Failure::Hang)) {
            let _ = std::fs::remove_dir_all(work.join(format!("out-{k}")));
        }
        if took > slow {
            slow_cases.push((k, took));
        }
        match verdict {
            Ok(Exit::Success) => kinds[0] += 1,
            Ok(Exit::Failure(ExitKind::Infeasible)) => kinds[1] += 1,
            Ok(_) => kinds[2] += 1,
            Err(f) => {
                let sig = f.signature();
                let keep = std::env::temp_dir()
                    .join("tandem-fuzz-failures")
                    .join(format!("{campaign}-{k}"));
                let _ = std::fs::create_dir_all(&keep);
                let name = Path::new(&case.file).file_name().unwrap();
                let _ = std::fs::write(keep.join(name), &case.text);
                eprintln!(
                    "FAILURE case {k} ({sig}): {} mutated [{}], planned {} ({:.2} s)\n  {f:?}\n  input kept in {}\n  reproduce: TANDEM_FUZZ_SEED={campaign} TANDEM_FUZZ_CASE={k} cargo test -p tandem-cli --test fuzz -- --nocapture",
                    case.file,
                    case.mutations.join("; "),
                    case.runner,
                    took.as_secs_f64(),
                    keep.display(),
                );
                failures.push((sig, case, f));
                // A hung case keeps its thread (and a core) busy: stop after a few.
                if failures
                    .iter()
                    .filter(|(_, _, f)| matches!(f, Failure::Hang))
                    .count()
                    >= MAX_HANGS
                {
                    eprintln!("fuzz: stopped after {MAX_HANGS} hung cases");
                    break;
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&work);
    eprintln!(
        "fuzz: {} cases in {:.1} s (seed {campaign}): {} planned, {} infeasible, {} bad input, {} failures; {} slower than {:.0} s{}",
        ran,
        start.elapsed().as_secs_f64(),
        kinds[0],
        kinds[1],
        kinds[2],
        failures.len(),
        slow_cases.len(),
        slow.as_secs_f64(),
        slow_cases
            .iter()
            .map(|(k, d)| format!(" case {k} {:.1} s", d.as_secs_f64()))
            .collect::<String>()
    );
    let mut distinct: Vec<&str> = failures.iter().map(|(s, _, _)| s.as_str()).collect();
    distinct.sort();
    distinct.dedup();
    assert!(
        failures.is_empty(),
        "{} failing cases, {} distinct:\n{}",
        failures.len(),
        distinct.len(),
        distinct.join("\n")
    );
    // The campaign reached every outcome: it is not stuck on bad input.
    if only.is_none() && cases >= 100 {
        assert!(kinds[0] > 0 && kinds[2] > 0, "{kinds:?}");
    }
}

#[test]
fn number_scanner_skips_names_and_mutations_are_reproducible() {
    let t = "joint1 = [0.5, -2e-3, 7]\nname = \"a1\"";
    let found: Vec<&str> = numbers(t).iter().map(|&(a, b)| &t[a..b]).collect();
    assert_eq!(found, vec!["0.5", "-2e-3", "7"]);
    let seeds = corpus();
    let work = Path::new("work");
    let a = build_case(&seeds, 7, 3, work);
    let b = build_case(&seeds, 7, 3, work);
    assert_eq!((a.text, a.mutations), (b.text, b.mutations));
}
