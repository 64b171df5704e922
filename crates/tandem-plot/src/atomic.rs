//! Result files that are either complete or absent: write to a temporary file in the same
//! folder, flush it to disk, then rename it over the target.
//!
//! A rename within one folder replaces the target in one step, so a reader (or a later
//! `tandem batch --resume`) sees the old file or the new one, never a truncated one. When the
//! writing fails, or panics, the temporary file is removed; when the process is killed in the
//! middle (Ctrl-C, a crash), what remains is the hidden temporary file
//! (`.<name>.<pid>-<k>.tmp`), never a file under the target's name.

use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Temporary files made by this process so far (part of their names).
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Removes the temporary file unless it was renamed.
struct Temporary {
    path: PathBuf,
    keep: bool,
}

impl Drop for Temporary {
    fn drop(&mut self) {
        if !self.keep {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// Writes `path` atomically: `write` fills a buffered temporary file in the same folder, which
/// is flushed, synced to disk and renamed to `path`. On any error of `write` (or a panic in it),
/// of the flush or of the rename, `path` is left as it was (absent, or its old content) and the
/// temporary file is removed. The folder must exist.
pub fn write_atomically<F>(path: &Path, write: F) -> io::Result<()>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("'{}' is not a file name", path.display()),
        )
    })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let k = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}-{k}.tmp", std::process::id()));
    let mut guard = Temporary {
        path: dir.join(tmp_name),
        keep: false,
    };
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&guard.path)?;
    let mut w = BufWriter::new(file);
    write(&mut w)?;
    let file: File = w.into_inner().map_err(io::IntoInnerError::into_error)?;
    file.sync_all()?;
    drop(file);
    std::fs::rename(&guard.path, path)?;
    guard.keep = true;
    Ok(())
}

/// Writes `bytes` to `path` atomically (see [`write_atomically`]).
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomically(path, |w| w.write_all(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("tandem-plot-atomic-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_complete_write_replaces_the_file_and_leaves_nothing_else() {
        let dir = temp_dir("complete");
        let f = dir.join("summary.json");
        write_bytes_atomically(&f, b"old\n").unwrap();
        write_atomically(&f, |w| {
            w.write_all(b"new ")?;
            w.write_all(b"content\n")
        })
        .unwrap();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "new content\n");
        assert_eq!(entries(&dir), vec!["summary.json".to_string()]);
    }

    #[test]
    fn a_writer_failing_midway_leaves_no_partial_file() {
        let dir = temp_dir("failing");
        let fresh = dir.join("trajectory.csv");
        let err = write_atomically(&fresh, |w| {
            // More than the buffer holds, so that part of it reaches the temporary file.
            w.write_all(&vec![b'1'; 100_000])?;
            Err(io::Error::other("the writer failed midway"))
        })
        .unwrap_err();
        assert_eq!(err.to_string(), "the writer failed midway");
        assert!(entries(&dir).is_empty(), "{:?}", entries(&dir));
        // An existing file keeps its old content.
        let old = dir.join("profile.json");
        write_bytes_atomically(&old, b"complete\n").unwrap();
        assert!(
            write_atomically(&old, |w| {
                w.write_all(b"trunc")?;
                Err(io::Error::other("stop"))
            })
            .is_err()
        );
        assert_eq!(std::fs::read_to_string(&old).unwrap(), "complete\n");
        assert_eq!(entries(&dir), vec!["profile.json".to_string()]);
    }

    #[test]
    fn a_writer_panicking_midway_leaves_no_partial_file() {
        let dir = temp_dir("panicking");
        let f = dir.join("phase_plane.svg");
        let outcome = std::panic::catch_unwind(|| {
            write_atomically(&f, |w| {
                w.write_all(&vec![b'<'; 100_000])?;
                panic!("drawing panicked");
            })
        });
        assert!(outcome.is_err());
        assert!(entries(&dir).is_empty(), "{:?}", entries(&dir));
    }

    #[test]
    fn a_missing_folder_is_an_error() {
        let dir = temp_dir("missing");
        let f = dir.join("no/such/folder/summary.json");
        assert!(write_bytes_atomically(&f, b"x").is_err());
        assert!(!f.exists());
    }
}
