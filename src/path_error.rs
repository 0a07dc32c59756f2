//! I/O errors that name the file or directory they happened on.
//!
//! ```
//! use contact_station::path_error::{Action, WithPath};
//! let e = std::fs::read("/nonexistent/x.csv")
//!     .at(Action::Read, "/nonexistent/x.csv".as_ref())
//!     .unwrap_err();
//! assert!(e.to_string().starts_with("reading /nonexistent/x.csv: "));
//! ```
//!
//! # Contract
//! - Every file-system error the CLI reports is a [`PathError`]: its `Display` is
//!   `<action> <path>: <OS message>`, so no message leaves the user guessing which file failed.

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};

/// What was being done to the path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Creating a directory (and its parents).
    CreateDir,
    /// Creating (or truncating) a file.
    Create,
    /// Writing to a file.
    Write,
    /// Reading a file or its metadata.
    Read,
    /// Listing a directory.
    List,
    /// Renaming a temporary file into place.
    Rename,
    /// Removing a file.
    Remove,
    /// Locking a file.
    Lock,
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Action::CreateDir => "creating the directory",
            Action::Create => "creating",
            Action::Write => "writing",
            Action::Read => "reading",
            Action::List => "listing the directory",
            Action::Rename => "renaming into",
            Action::Remove => "removing",
            Action::Lock => "locking",
        })
    }
}

/// An I/O error on a named path.
#[derive(Debug)]
pub struct PathError {
    /// What was being done.
    pub action: Action,
    /// The file or directory.
    pub path: PathBuf,
    /// The operating system's error.
    pub source: io::Error,
}

impl fmt::Display for PathError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} {}: {}",
            self.action,
            self.path.display(),
            self.source
        )
    }
}

impl std::error::Error for PathError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.source)
    }
}

/// Attaches the path (and what was being done to it) to an I/O result.
pub trait WithPath<T> {
    /// The result with its error as a [`PathError`] on `path`.
    fn at(self, action: Action, path: &Path) -> Result<T, PathError>;
}

impl<T> WithPath<T> for io::Result<T> {
    fn at(self, action: Action, path: &Path) -> Result<T, PathError> {
        self.map_err(|source| PathError {
            action,
            path: path.to_path_buf(),
            source,
        })
    }
}

impl<T> WithPath<T> for Result<T, csv::Error> {
    fn at(self, action: Action, path: &Path) -> Result<T, PathError> {
        self.map_err(|e| {
            if e.is_io_error() {
                if let csv::ErrorKind::Io(io) = e.into_kind() {
                    return io;
                }
                return io::Error::other("I/O error");
            }
            io::Error::other(e.to_string())
        })
        .at(action, path)
    }
}
