//! The output directory of a command (`station run`, `sweep`, `rocker run|optimise`): one at a
//! time, and no file removed or overwritten that the station cannot prove it wrote.
//!
//! ```no_run
//! use contact_station::outdir::OutDir;
//! let writes = ["runs.csv".to_string()];
//! let dir = OutDir::prepare_for("out/demo".as_ref(), false, "rocker run:demo", &writes)?;
//! // ... write runs.csv, then list it in the marker:
//! # let mut dir = dir;
//! dir.record(&writes)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Contract
//! - [`OutDir::prepare_for`] refuses a `--out` that is not a directory (a regular file, a symbolic
//!   link to nothing: [`OutDirError::NotDir`]), creates it, then takes an advisory lock on
//!   `.station.lock` in it (`flock`/`LockFileEx` through `fs4`; opened without following a
//!   symbolic link, and refused unless it is a regular file: [`OutDirError::BadLock`]); a second
//!   command into the same directory is refused at once ([`OutDirError::Busy`]) while the first
//!   holds it. The lock goes with the process.
//! - The directory's marker ([`crate::marker`]) says what wrote it. The same identity (the same
//!   campaign, sweep or switch file run again) replaces its own results; another one is refused
//!   ([`OutDirError::Used`]) unless `replace` is set. Replacing removes exactly the files the
//!   marker lists that still match it (and a checkpoint of the same campaign), and the
//!   directories it lists, cleaned the same way; nothing else is touched.
//! - A file the command is about to write that is still there after that (the user's, or one
//!   changed since it was written) is neither removed nor overwritten: the command is refused
//!   ([`OutDirError::Foreign`]).
//! - The marker is written before any result, and each result is listed in it once written
//!   ([`OutDir::record`]), so even a killed run's directory is recognised and cleaned.

use crate::input::InputError;
use crate::marker::{Entry, Marker};
use crate::path_error::{Action, PathError, WithPath};
use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::path::{Path, PathBuf};

pub use crate::marker::MARKER_FILE;

/// The lock file in the output directory (kept after the run: removing it would race a waiting run).
pub const LOCK_FILE: &str = ".station.lock";

/// Why the output directory cannot be used.
#[derive(Debug)]
pub enum OutDirError {
    /// Creating, listing, locking or cleaning the directory failed.
    Io(PathError),
    /// `--out` exists and is not a directory.
    NotDir {
        /// The path.
        dir: PathBuf,
        /// What it is.
        what: String,
    },
    /// The lock file is a symbolic link or not a regular file.
    BadLock {
        /// The lock file.
        path: PathBuf,
    },
    /// The marker cannot be read (a FIFO, a device, too large).
    Marker(InputError),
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
    /// A file the command writes is there, and the station did not write it (or it changed).
    Foreign {
        /// The file.
        path: PathBuf,
        /// The directory's marker is an earlier version's, which lists no files.
        legacy: bool,
    },
}

impl fmt::Display for OutDirError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OutDirError::Io(e) => write!(f, "{e}"),
            OutDirError::NotDir { dir, what } => write!(
                f,
                "--out {} is not a directory ({what}); choose another --out",
                dir.display()
            ),
            OutDirError::BadLock { path } => write!(
                f,
                "the lock file {} is a symbolic link or not a regular file; it is not followed: \
                 remove it (no run holds it) or choose another --out",
                path.display()
            ),
            OutDirError::Marker(e) => write!(f, "{e}"),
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
            OutDirError::Foreign { path, legacy } => {
                write!(
                    f,
                    "{} is in the way: the station did not write it there, or it has changed since, \
                     so it is neither removed nor overwritten; move it away or choose another --out",
                    path.display()
                )?;
                if *legacy {
                    f.write_str(
                        " (the directory's marker is from an earlier version of the station, which \
                         did not list the files it wrote: remove the directory yourself to reuse it)",
                    )?;
                }
                Ok(())
            }
        }
    }
}

impl OutDirError {
    /// Whether this is a refusal of the directory (exit 2: not a directory, a lock file or marker
    /// that is not a regular file, another run's results, a file in the way), not an I/O error
    /// or a directory in use.
    pub fn is_refusal(&self) -> bool {
        !matches!(self, OutDirError::Io(_) | OutDirError::Busy { .. })
    }
}

impl std::error::Error for OutDirError {}

impl From<PathError> for OutDirError {
    fn from(e: PathError) -> Self {
        OutDirError::Io(e)
    }
}

/// A locked output directory, ready for a command's results.
#[derive(Debug)]
pub struct OutDir {
    dir: PathBuf,
    marker: Marker,
    _lock: File,
}

impl OutDir {
    /// As [`OutDir::prepare_for`] with no identity (never the same as an earlier run's) and no
    /// file to write.
    pub fn prepare(dir: &Path, replace: bool) -> Result<OutDir, OutDirError> {
        OutDir::prepare_for(dir, replace, "", &[])
    }

    /// Creates and locks `dir` for a command of `identity` that writes the files `writes`:
    /// an earlier run of the same identity is replaced, another one's refused unless `replace`
    /// (see the module contract).
    pub fn prepare_for(
        dir: &Path,
        replace: bool,
        identity: &str,
        writes: &[String],
    ) -> Result<OutDir, OutDirError> {
        check_dir_path(dir)?;
        fs::create_dir_all(dir).at(Action::CreateDir, dir)?;
        let lock = lock(dir)?;
        if let Some(old) = Marker::read(dir).map_err(OutDirError::Marker)? {
            let same = !identity.is_empty() && old.identity == identity;
            if !same && !replace {
                let listed: Vec<&str> = old
                    .entries()
                    .map(|(n, _)| n)
                    .filter(|n| dir.join(n).exists())
                    .collect();
                return Err(OutDirError::Used {
                    dir: dir.to_path_buf(),
                    files: listed.len() + 1,
                    example: listed.first().copied().unwrap_or(MARKER_FILE).to_string(),
                });
            }
            remove_proven(dir, &old)?;
        }
        refuse_foreign(dir, writes)?;
        let marker = Marker::new(identity);
        marker.save(dir)?;
        Ok(OutDir {
            dir: dir.to_path_buf(),
            marker,
            _lock: lock,
        })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// The identity its marker names.
    pub fn identity(&self) -> &str {
        &self.marker.identity
    }

    /// Takes the lock of an earlier run's directory without touching its files (a resume);
    /// `Ok(None)` when `dir` holds no marker.
    pub fn lock_existing(dir: &Path) -> Result<Option<OutDir>, OutDirError> {
        let marker_path = dir.join(MARKER_FILE);
        if fs::symlink_metadata(&marker_path).is_err() {
            return Ok(None);
        }
        let lock = lock(dir)?;
        let Some(marker) = Marker::read(dir).map_err(OutDirError::Marker)? else {
            return Ok(None);
        };
        Ok(Some(OutDir {
            dir: dir.to_path_buf(),
            marker,
            _lock: lock,
        }))
    }

    /// Removes the results the marker proves (a resume that has to start from scratch), then
    /// refuses as [`OutDir::prepare_for`] does when one of `writes` is still in the way.
    pub fn remove_results(&mut self, writes: &[String]) -> Result<(), OutDirError> {
        remove_proven(&self.dir, &self.marker)?;
        refuse_foreign(&self.dir, writes)?;
        self.marker = Marker::new(&self.marker.identity);
        self.marker.save(&self.dir)?;
        Ok(())
    }

    /// Removes `name` when the marker proves it (see [`Marker::proves`]); whether it did.
    pub fn remove_if_proven(&mut self, name: &str) -> Result<bool, OutDirError> {
        if !self.marker.proves(&self.dir, name) {
            return Ok(false);
        }
        let p = self.dir.join(name);
        fs::remove_file(&p).at(Action::Remove, &p)?;
        Ok(true)
    }

    /// Lists the files `names` as about to be written ([`Marker::expect`]).
    pub fn expect(&mut self, names: &[String]) -> Result<(), PathError> {
        for n in names {
            self.marker.expect(n);
        }
        self.marker.save(&self.dir)
    }

    /// Lists the finished files `names` (written by this command) in the marker.
    pub fn record(&mut self, names: &[String]) -> Result<(), PathError> {
        for n in names {
            self.marker.record(&self.dir, n)?;
        }
        self.marker.save(&self.dir)
    }

    /// Lists the files `open` (name, length) as being appended to: their first bytes as now.
    pub fn record_open(&mut self, open: &[(&str, u64)]) -> Result<(), PathError> {
        for (n, len) in open {
            self.marker.record_open(&self.dir, n, *len)?;
        }
        self.marker.save(&self.dir)
    }

    /// Lists the sub-directories `names` (each with a marker of its own).
    pub fn record_dirs(&mut self, names: &[String]) -> Result<(), PathError> {
        for n in names {
            self.marker.set(n, Entry::Dir);
        }
        self.marker.save(&self.dir)
    }
}

/// Refuses a `--out` that exists and is no directory, or is a symbolic link to nothing.
fn check_dir_path(dir: &Path) -> Result<(), OutDirError> {
    let Ok(link) = fs::symlink_metadata(dir) else {
        return Ok(());
    };
    let what = match fs::metadata(dir) {
        Ok(m) if m.is_dir() => return Ok(()),
        Ok(m) if m.is_file() => "a regular file".to_string(),
        Ok(_) => "a device, pipe or socket".to_string(),
        Err(_) if link.file_type().is_symlink() => match fs::read_link(dir) {
            Ok(to) => format!("a symbolic link to {}, which does not exist", to.display()),
            Err(_) => "a symbolic link to nothing".to_string(),
        },
        Err(source) => {
            return Err(OutDirError::Io(PathError {
                action: Action::Read,
                path: dir.to_path_buf(),
                source,
            }))
        }
    };
    Err(OutDirError::NotDir {
        dir: dir.to_path_buf(),
        what,
    })
}

/// Removes the files `old` lists in `dir` that still match it, the same campaign's checkpoint,
/// and the directories it lists (each cleaned by its own marker, removed when then empty).
fn remove_proven(dir: &Path, old: &Marker) -> Result<(), OutDirError> {
    for (name, entry) in old.entries() {
        let p = dir.join(name);
        match entry {
            Entry::Dir => remove_dir_results(&p)?,
            _ if old.proves(dir, name) => fs::remove_file(&p).at(Action::Remove, &p)?,
            _ => {}
        }
    }
    let cp = dir.join(crate::checkpoint::CHECKPOINT_FILE);
    let own = crate::checkpoint::read(dir)
        .ok()
        .flatten()
        .is_some_and(|c| c.header.campaign == old.identity);
    if own {
        fs::remove_file(&cp).at(Action::Remove, &cp)?;
    }
    Ok(())
}

/// Cleans the sub-directory `sub` of an earlier command (a sweep's campaign) by its own marker:
/// its proven files, then its marker and lock, then the directory if nothing else is left (a
/// directory without a marker is left as it is).
fn remove_dir_results(sub: &Path) -> Result<(), OutDirError> {
    let is_dir = fs::symlink_metadata(sub).is_ok_and(|m| m.is_dir());
    if !is_dir {
        return Ok(());
    }
    let lock = lock(sub)?;
    let Some(m) = Marker::read(sub).map_err(OutDirError::Marker)? else {
        return Ok(()); // not a station directory (any more): left as it is
    };
    remove_proven(sub, &m)?;
    for name in [MARKER_FILE, LOCK_FILE] {
        let p = sub.join(name);
        fs::remove_file(&p).at(Action::Remove, &p)?;
    }
    drop(lock);
    let empty = fs::read_dir(sub).at(Action::List, sub)?.next().is_none();
    if empty {
        fs::remove_dir(sub).at(Action::Remove, sub)?;
    }
    Ok(())
}

/// Refuses when one of `writes` is in `dir` (after the proven files were removed).
fn refuse_foreign(dir: &Path, writes: &[String]) -> Result<(), OutDirError> {
    match writes
        .iter()
        .map(|n| dir.join(n))
        .find(|p| fs::symlink_metadata(p).is_ok())
    {
        Some(path) => Err(OutDirError::Foreign {
            path,
            legacy: Marker::is_legacy(dir),
        }),
        None => Ok(()),
    }
}

/// Opens `path` to write without following a symbolic link and without blocking on a FIFO.
fn open_lock_file(path: &Path) -> std::io::Result<File> {
    let mut o = OpenOptions::new();
    o.create(true).truncate(false).write(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut o, libc::O_NOFOLLOW | libc::O_NONBLOCK);
    o.open(path)
}

/// Whether opening a lock file failed because it is a symbolic link (`ELOOP`) or a FIFO without
/// a reader (`ENXIO`).
fn not_a_plain_file(e: &std::io::Error) -> bool {
    #[cfg(unix)]
    return matches!(e.raw_os_error(), Some(libc::ELOOP | libc::ENXIO));
    #[cfg(not(unix))]
    return false;
}

/// Creates `dir/.station.lock` and takes its advisory lock (refused at once when held).
fn lock(dir: &Path) -> Result<File, OutDirError> {
    let lock_path = dir.join(LOCK_FILE);
    let bad_lock = || OutDirError::BadLock {
        path: lock_path.clone(),
    };
    if fs::symlink_metadata(&lock_path).is_ok_and(|m| !m.is_file()) {
        return Err(bad_lock());
    }
    let lock = match open_lock_file(&lock_path) {
        Ok(f) => f,
        Err(e) if not_a_plain_file(&e) => return Err(bad_lock()),
        Err(source) => {
            return Err(OutDirError::Io(PathError {
                action: Action::Create,
                path: lock_path,
                source,
            }))
        }
    };
    if !lock.metadata().is_ok_and(|m| m.is_file()) {
        return Err(bad_lock());
    }
    // Fully qualified: std's own `File::try_lock` (Rust 1.89) is newer than the MSRV.
    match fs4::FileExt::try_lock(&lock) {
        Ok(()) => Ok(lock),
        Err(fs4::TryLockError::WouldBlock) => Err(OutDirError::Busy {
            dir: dir.to_path_buf(),
        }),
        Err(fs4::TryLockError::Error(source)) => Err(OutDirError::Io(PathError {
            action: Action::Lock,
            path: lock_path,
            source,
        })),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn used_directories_are_refused_then_replaced_keeping_other_files() {
        let dir = std::env::temp_dir().join(format!("outdir-test-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let writes = ["trace_3.svg".to_string()];
        let mut first = OutDir::prepare_for(&dir, false, "a", &writes).unwrap();
        assert!(matches!(
            OutDir::prepare(&dir, true),
            Err(OutDirError::Busy { .. })
        ));
        fs::write(dir.join("trace_3.svg"), "old").unwrap();
        first.record(&writes).unwrap();
        drop(first);
        fs::write(dir.join("notes.txt"), "mine").unwrap();
        fs::write(dir.join("trace_4.svg"), "mine too").unwrap();
        let e = OutDir::prepare_for(&dir, false, "b", &writes).unwrap_err();
        assert!(matches!(e, OutDirError::Used { .. }), "{e}");
        assert!(e.to_string().contains("--replace"), "{e}");
        let again = OutDir::prepare_for(&dir, true, "b", &writes).unwrap();
        assert!(!dir.join("trace_3.svg").exists());
        assert_eq!(fs::read_to_string(dir.join("notes.txt")).unwrap(), "mine");
        assert_eq!(
            fs::read_to_string(dir.join("trace_4.svg")).unwrap(),
            "mine too"
        );
        assert_eq!(again.identity(), "b");
        drop(again);
        // A file in the way that the marker does not list: refused, even with `replace`.
        fs::write(dir.join("trace_3.svg"), "the user's").unwrap();
        let e = OutDir::prepare_for(&dir, true, "c", &writes).unwrap_err();
        assert!(matches!(e, OutDirError::Foreign { .. }), "{e}");
        assert_eq!(
            fs::read_to_string(dir.join("trace_3.svg")).unwrap(),
            "the user's"
        );
        fs::remove_dir_all(&dir).unwrap();
    }
}
