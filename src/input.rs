//! Reading the files the program is given or finds safely: a regular file, of bounded size.
//!
//! ```
//! let e = contact_station::input::read_bounded("/dev/zero".as_ref(), "a campaign file", 1024)
//!     .unwrap_err();
//! # #[cfg(unix)]
//! assert!(e.to_string().contains("not a regular file"), "{e}");
//! ```
//!
//! # Contract
//! - [`read_bounded`] reads every file the program reads (campaign and switch files, the output
//!   directory's marker, a checkpoint). The file's metadata is checked before it is opened, and it
//!   is opened non-blocking (`O_NONBLOCK`) and checked again on the open file: a directory, device
//!   (`/dev/zero`, also behind a symbolic link), FIFO or socket is refused at once (no read that
//!   never ends, no hang), and so is a file over its size cap. The read itself stops after the cap
//!   + 1 bytes, should the file grow.

use std::fmt;
use std::fs::{File, Metadata};
use std::io::{self, Read};
use std::path::{Path, PathBuf};

/// The largest campaign file read: 1 MiB (a campaign is a few hundred bytes).
pub const MAX_BYTES: u64 = 1024 * 1024;

/// Why a file cannot be read.
#[derive(Debug)]
pub enum InputError {
    /// Opening or reading it failed (it may not exist: [`InputError::is_not_found`]).
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: io::Error,
    },
    /// It is not a regular file.
    NotRegular {
        /// The file.
        path: PathBuf,
        /// What it is instead.
        what: &'static str,
        /// What it should be (`a campaign file`).
        role: &'static str,
    },
    /// It is larger than its cap.
    TooBig {
        /// The file.
        path: PathBuf,
        /// Its size (at least).
        len: u64,
        /// The cap.
        max: u64,
        /// What it should be.
        role: &'static str,
    },
}

impl InputError {
    /// Whether the file does not exist.
    pub fn is_not_found(&self) -> bool {
        matches!(self, InputError::Io { source, .. } if source.kind() == io::ErrorKind::NotFound)
    }

    /// The file.
    pub fn path(&self) -> &Path {
        match self {
            InputError::Io { path, .. }
            | InputError::NotRegular { path, .. }
            | InputError::TooBig { path, .. } => path,
        }
    }

    /// What is wrong, without the file's name.
    pub fn reason(&self) -> String {
        match self {
            InputError::Io { source, .. } => format!("cannot read the file: {source}"),
            InputError::NotRegular { what, role, .. } => {
                format!("not a regular file ({what}): {role} must be a regular file")
            }
            InputError::TooBig { len, max, role, .. } => {
                format!("the file is {len} bytes or more: {role} is at most {max} bytes")
            }
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path().display(), self.reason())
    }
}

impl std::error::Error for InputError {}

/// What a file that is not a regular one is.
fn kind_of(meta: &Metadata) -> Option<&'static str> {
    if meta.is_file() {
        None
    } else if meta.is_dir() {
        Some("a directory")
    } else {
        Some("a device, pipe or socket")
    }
}

/// Opens `path` for reading without blocking on a FIFO (`O_NONBLOCK`; a regular file reads as
/// usual).
pub(crate) fn open_nonblocking(path: &Path) -> io::Result<File> {
    let mut o = std::fs::OpenOptions::new();
    o.read(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut o, libc::O_NONBLOCK);
    o.open(path)
}

/// The bytes of the regular file at `path`, at most `max` of them; `role` names what the file is
/// for in errors (`a campaign file`).
pub fn read_bounded(path: &Path, role: &'static str, max: u64) -> Result<Vec<u8>, InputError> {
    let io_err = |source| InputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let check = |meta: &Metadata| match kind_of(meta) {
        Some(what) => Err(InputError::NotRegular {
            path: path.to_path_buf(),
            what,
            role,
        }),
        None if meta.len() > max => Err(InputError::TooBig {
            path: path.to_path_buf(),
            len: meta.len(),
            max,
            role,
        }),
        None => Ok(()),
    };
    check(&std::fs::metadata(path).map_err(io_err)?)?;
    let file = open_nonblocking(path).map_err(io_err)?;
    // The file opened may not be the one checked (replaced in between): check it again.
    check(&file.metadata().map_err(io_err)?)?;
    let mut bytes = Vec::new();
    file.take(max + 1).read_to_end(&mut bytes).map_err(io_err)?;
    if bytes.len() as u64 > max {
        return Err(InputError::TooBig {
            path: path.to_path_buf(),
            len: bytes.len() as u64,
            max,
            role,
        });
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::read_campaign_file;

    #[test]
    fn directories_and_oversized_files_are_refused_before_reading() {
        let dir = std::env::temp_dir().join(format!("input-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = read_campaign_file(&dir).unwrap_err();
        assert!(e.message.contains("a directory"), "{e}");
        let big = dir.join("big.toml");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(MAX_BYTES + 1).unwrap(); // sparse: nothing is written
        let e = read_campaign_file(&big).unwrap_err();
        assert!(e.message.contains("at most 1048576 bytes"), "{e}");
        #[cfg(unix)]
        {
            let fifo = dir.join("fifo");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            if made.is_ok_and(|s| s.success()) {
                let e = read_bounded(&fifo, "a test file", 10).unwrap_err();
                assert!(matches!(e, InputError::NotRegular { .. }), "{e}");
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
