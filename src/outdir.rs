//! The output directory of a run: one run at a time, and no stale file from an earlier run.
//!
//! ```no_run
//! use contact_station::outdir::OutDir;
//! let dir = OutDir::prepare("out/demo".as_ref(), false)?; // locked until `dir` is dropped
//! # Ok::<(), contact_station::outdir::OutDirError>(())
//! ```
//!
//! # Contract
//! - [`OutDir::prepare`] creates the directory, then takes an advisory lock on `.station.lock` in it
//!   (`flock`/`LockFileEx` through `fs4`); a second run into the same directory is refused at once
//!   ([`OutDirError::Busy`]) while the first holds it. The lock goes with the process.
//! - A directory whose marker names the same campaign (its settings, as the run records them) is
//!   the same campaign run again: its old results are removed first, as with `replace`.
//! - A directory that holds an earlier run's results (the marker `.station-results`, or any file the
//!   station writes: [`is_station_file`]) is refused ([`OutDirError::Used`]) unless `replace` is set;
//!   with `replace`, exactly those files are removed first. Other files (the user's) are never touched,
//!   and a missing, empty or foreign-files-only directory is used as it is.
//! - The marker is written before any result, so even a killed run's directory is recognised.

use crate::path_error::{Action, PathError, WithPath};
use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::path::{Path, PathBuf};

/// The lock file in the output directory (kept after the run: removing it would race a waiting run).
pub const LOCK_FILE: &str = ".station.lock";
/// The marker that says "a station run writes here".
pub const MARKER_FILE: &str = ".station-results";

/// The result files a run writes, besides `trace_<op>.csv`/`.svg` and the temporaries `.NAME.tmp`.
pub const RESULT_FILES: [&str; 11] = [
    MARKER_FILE,
    crate::checkpoint::CHECKPOINT_FILE,
    "operations.csv",
    "truth.csv",
    "cycles.csv",
    "resistance.csv",
    "faults.csv",
    "summary.json",
    "bounce_times.svg",
    "subsequent_bounce.svg",
    "resistance.svg",
];

/// Whether `name` is a file the station writes into an output directory (the lock file aside).
pub fn is_station_file(name: &str) -> bool {
    if RESULT_FILES.contains(&name) || name == concat!(".station-checkpoint", ".tmp") {
        return true;
    }
    if let Some(inner) = name.strip_prefix('.').and_then(|n| n.strip_suffix(".tmp")) {
        return is_station_file(inner);
    }
    let trace = name
        .strip_prefix("trace_")
        .and_then(|n| n.strip_suffix(".csv").or_else(|| n.strip_suffix(".svg")));
    trace.is_some_and(|op| !op.is_empty() && op.bytes().all(|b| b.is_ascii_digit()))
}

/// Why the output directory cannot be used.
#[derive(Debug)]
pub enum OutDirError {
    /// Creating, listing, locking or cleaning the directory failed.
    Io(PathError),
    /// Another run holds the directory's lock.
    Busy {
        /// The directory.
        dir: PathBuf,
    },
    /// The directory holds another run's results and `replace` was not asked for.
    Used {
        /// The directory.
        dir: PathBuf,
        /// How many of the station's files are there.
        files: usize,
        /// One of them.
        example: String,
    },
}

impl fmt::Display for OutDirError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OutDirError::Io(e) => write!(f, "{e}"),
            OutDirError::Busy { dir } => write!(
                f,
                "{} is in use by another run (it holds the lock {LOCK_FILE}); wait for it to end or choose another --out",
                dir.display()
            ),
            OutDirError::Used {
                dir,
                files,
                example,
            } => write!(
                f,
                "{} holds the results of an earlier run ({files} files, {example} among them); \
                 pass --replace to remove them first, or choose another --out",
                dir.display()
            ),
        }
    }
}

impl std::error::Error for OutDirError {}

impl From<PathError> for OutDirError {
    fn from(e: PathError) -> Self {
        OutDirError::Io(e)
    }
}

/// A locked output directory, ready for a run's results.
#[derive(Debug)]
pub struct OutDir {
    dir: PathBuf,
    _lock: File,
}

impl OutDir {
    /// Creates and locks `dir`, and refuses or (with `replace`) removes an earlier run's results.
    pub fn prepare(dir: &Path, replace: bool) -> Result<OutDir, OutDirError> {
        OutDir::prepare_for(dir, replace, None)
    }

    /// As [`OutDir::prepare`], for the run of `campaign` (its settings as JSON): a directory whose
    /// marker says it holds the results of this very campaign is replaced without `--replace`
    /// (running the same campaign again), another campaign's results are refused.
    pub fn prepare_for(
        dir: &Path,
        replace: bool,
        campaign: Option<&str>,
    ) -> Result<OutDir, OutDirError> {
        fs::create_dir_all(dir).at(Action::CreateDir, dir)?;
        let lock = lock(dir)?;
        let old = station_files(dir)?;
        let marker = dir.join(MARKER_FILE);
        let same_campaign = campaign.is_some_and(|c| {
            fs::read_to_string(&marker).is_ok_and(|m| m.lines().nth(1) == Some(c))
        });
        if let Some(first) = old.first() {
            if !replace && !same_campaign {
                return Err(OutDirError::Used {
                    dir: dir.to_path_buf(),
                    files: old.len(),
                    example: first.clone(),
                });
            }
            for name in &old {
                let p = dir.join(name);
                fs::remove_file(&p).at(Action::Remove, &p)?;
            }
        }
        let text = format!(
            "This directory holds the results of a `station run`; `station run --replace` removes them.\n{}\n",
            campaign.unwrap_or("")
        );
        fs::write(&marker, text).at(Action::Write, &marker)?;
        Ok(OutDir {
            dir: dir.to_path_buf(),
            _lock: lock,
        })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Takes the lock of an earlier run's directory without touching its files (a resume), and
    /// returns the campaign its marker names; `Ok(None)` when `dir` holds no marker.
    pub fn lock_existing(dir: &Path) -> Result<Option<(OutDir, String)>, OutDirError> {
        if !dir.join(MARKER_FILE).is_file() {
            return Ok(None);
        }
        let lock = lock(dir)?;
        let marker = dir.join(MARKER_FILE);
        let text = fs::read_to_string(&marker).at(Action::Read, &marker)?;
        let identity = text.lines().nth(1).unwrap_or("").to_string();
        Ok(Some((
            OutDir {
                dir: dir.to_path_buf(),
                _lock: lock,
            },
            identity,
        )))
    }

    /// Removes every result file but the marker (a resume that has to start from scratch).
    pub fn remove_results(&self) -> Result<(), OutDirError> {
        for name in station_files(&self.dir)? {
            if name != MARKER_FILE {
                let p = self.dir.join(&name);
                fs::remove_file(&p).at(Action::Remove, &p)?;
            }
        }
        Ok(())
    }
}

/// Creates `dir/.station.lock` and takes its advisory lock (refused at once when held).
fn lock(dir: &Path) -> Result<File, OutDirError> {
    let lock_path = dir.join(LOCK_FILE);
    let lock = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock_path)
        .at(Action::Create, &lock_path)?;
    // Fully qualified: std's own `File::try_lock` (Rust 1.89) is newer than the MSRV.
    match fs4::FileExt::try_lock(&lock) {
        Ok(()) => {}
        Err(fs4::TryLockError::WouldBlock) => {
            return Err(OutDirError::Busy {
                dir: dir.to_path_buf(),
            })
        }
        Err(fs4::TryLockError::Error(source)) => {
            return Err(OutDirError::Io(PathError {
                action: Action::Lock,
                path: lock_path,
                source,
            }))
        }
    }
    Ok(lock)
}

/// The station's files (not directories) in `dir`, sorted, hidden ones last.
fn station_files(dir: &Path) -> Result<Vec<String>, PathError> {
    let mut found = Vec::new();
    for entry in fs::read_dir(dir).at(Action::List, dir)? {
        let entry = entry.at(Action::List, dir)?;
        let Some(name) = entry.file_name().to_str().map(str::to_string) else {
            continue;
        };
        let is_file = entry.file_type().map(|t| !t.is_dir()).unwrap_or(false);
        if is_file && is_station_file(&name) {
            found.push(name);
        }
    }
    found.sort_by_key(|n| (n.starts_with('.'), n.clone()));
    Ok(found)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn station_files_are_recognised_and_others_are_not() {
        for n in [
            "operations.csv",
            "summary.json",
            ".summary.json.tmp",
            "trace_6.csv",
            "trace_120.svg",
            ".trace_6.csv.tmp",
            MARKER_FILE,
        ] {
            assert!(is_station_file(n), "{n}");
        }
        for n in [
            LOCK_FILE,
            "notes.txt",
            "trace_.csv",
            "trace_6a.csv",
            "operations.csv.bak",
            ".operations.csv",
            "my.toml",
        ] {
            assert!(!is_station_file(n), "{n}");
        }
    }

    #[test]
    fn used_directories_are_refused_then_replaced_keeping_other_files() {
        let dir = std::env::temp_dir().join(format!("outdir-test-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let first = OutDir::prepare(&dir, false).unwrap();
        assert!(matches!(
            OutDir::prepare(&dir, true),
            Err(OutDirError::Busy { .. })
        ));
        drop(first);
        fs::write(dir.join("trace_3.svg"), "old").unwrap();
        fs::write(dir.join("notes.txt"), "mine").unwrap();
        let e = OutDir::prepare(&dir, false).unwrap_err();
        assert!(matches!(e, OutDirError::Used { .. }), "{e}");
        assert!(e.to_string().contains("--replace"), "{e}");
        let again = OutDir::prepare(&dir, true).unwrap();
        assert!(!dir.join("trace_3.svg").exists());
        assert_eq!(fs::read_to_string(dir.join("notes.txt")).unwrap(), "mine");
        assert!(dir.join(MARKER_FILE).exists());
        drop(again);
        fs::remove_dir_all(&dir).unwrap();
    }
}
