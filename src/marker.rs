//! The marker `.station-results`: which command's results an output directory holds, and every
//! file the command wrote there, so a later run removes only those, unchanged.
//!
//! ```text
//! station results: the files below were written here by a station command; --replace removes those unchanged
//! {"name":"ci-short", ...}                  the identity: the campaign as run (or sweep:..., rocker ...:...)
//! file 4211 9c1f0e5a7b3d2e11 operations.csv the file's length and FNV-1a 64 hash
//! open 289 0b6ad3e6f2d1c0aa truth.csv       a file still being written: its first 289 bytes hash so
//! dir 000-rivet-h0.5-F2.7-12A               a directory with a marker of its own (a sweep's campaign)
//! ```
//!
//! ```
//! use contact_station::marker::Marker;
//! let mut m = Marker::new("c");
//! m.set("a.csv", contact_station::marker::Entry::File { len: 3, hash: 7 });
//! assert_eq!(Marker::parse(&m.render()).unwrap(), m);
//! ```
//!
//! # Contract
//! - A file is the run's to remove or overwrite only when the marker lists it and it still
//!   matches: a `file` entry by its whole length and hash, an `open` one (a CSV a killed run was
//!   appending to) by the length and hash of its first bytes. A file the user changed, or added,
//!   is not listed or does not match, and stays.
//! - The marker is written atomically (a temporary `.station-results.tmp` and a rename) each time
//!   an entry is added, so a killed run's marker lists every file it had finished.
//! - It is read with the input guards ([`crate::input::read_bounded`]): a regular file of at most
//!   [`MAX_BYTES`].

use crate::input::{read_bounded, InputError};
use crate::path_error::{Action, PathError, WithPath};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

/// The marker's file name.
pub const MARKER_FILE: &str = ".station-results";

/// The largest marker read (a line a file: tens of thousands of files).
pub const MAX_BYTES: u64 = 4 * 1024 * 1024;

const HEADER: &str = "station results: the files below were written here by a station command; \
                      --replace removes those unchanged";

/// How the markers of earlier versions of the station began (they listed no files).
const LEGACY_HEADER: &str = "This directory holds the results of a `station run`";

/// What the marker knows of one file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Entry {
    /// A finished file: its length and hash.
    File {
        /// Bytes.
        len: u64,
        /// FNV-1a 64 of all of them.
        hash: u64,
    },
    /// A file being appended to: the length and hash of its first bytes.
    Open {
        /// Bytes covered.
        len: u64,
        /// FNV-1a 64 of them.
        hash: u64,
    },
    /// A directory with a marker of its own.
    Dir,
}

/// The marker of one output directory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Marker {
    /// What wrote the directory (a campaign's settings as JSON, `sweep:...`, `rocker ...`).
    pub identity: String,
    entries: BTreeMap<String, Entry>,
}

/// FNV-1a 64 offset basis: the hash of no bytes, where [`fnv1a`] starts.
pub const FNV_START: u64 = 0xcbf2_9ce4_8422_2325;

/// Continues an FNV-1a 64 hash over `bytes`.
pub fn fnv1a(mut hash: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
    hash
}

/// FNV-1a 64 of the bytes of `r` from where it is, at most `limit` of them: (bytes read, hash),
/// continuing `hash`.
fn hash_stream(r: &mut impl Read, limit: u64, mut hash: u64) -> std::io::Result<(u64, u64)> {
    let mut buf = vec![0u8; 64 * 1024];
    let mut n = 0u64;
    let mut r = r.take(limit);
    loop {
        let got = r.read(&mut buf)?;
        if got == 0 {
            return Ok((n, hash));
        }
        hash = fnv1a(hash, &buf[..got]);
        n += got as u64;
    }
}

/// The regular file `dir/name` (a symbolic link or a special file is none), opened.
fn open_regular(path: &Path) -> Option<std::fs::File> {
    let meta = std::fs::symlink_metadata(path).ok()?;
    if !meta.is_file() {
        return None;
    }
    let f = crate::input::open_nonblocking(path).ok()?;
    f.metadata().ok()?.is_file().then_some(f)
}

/// (length, hash) of the whole regular file at `path`.
pub fn hash_file(path: &Path) -> Result<(u64, u64), PathError> {
    let mut f = std::fs::File::open(path).at(Action::Read, path)?;
    hash_stream(&mut f, u64::MAX, FNV_START).at(Action::Read, path)
}

impl Marker {
    /// A marker of `identity` listing nothing yet.
    pub fn new(identity: &str) -> Marker {
        Marker {
            identity: identity.to_string(),
            entries: BTreeMap::new(),
        }
    }

    /// The marker's text.
    pub fn render(&self) -> String {
        let mut s = format!("{HEADER}\n{}\n", self.identity);
        for (name, e) in &self.entries {
            let line = match e {
                Entry::File { len, hash } => format!("file {len} {hash:016x} {name}\n"),
                Entry::Open { len, hash } => format!("open {len} {hash:016x} {name}\n"),
                Entry::Dir => format!("dir {name}\n"),
            };
            s.push_str(&line);
        }
        s
    }

    /// Parses a marker's text; `None` when it is not one. A marker of an earlier format (its
    /// identity, no entries) lists nothing.
    pub fn parse(text: &str) -> Option<Marker> {
        let mut lines = text.lines();
        lines.next()?;
        let mut m = Marker::new(lines.next().unwrap_or(""));
        for line in lines {
            if let Some(name) = line.strip_prefix("dir ") {
                m.entries.insert(name.to_string(), Entry::Dir);
                continue;
            }
            let mut f = line.splitn(4, ' ');
            let (Some(kind), Some(len), Some(hash), Some(name)) =
                (f.next(), f.next(), f.next(), f.next())
            else {
                return None;
            };
            let len = len.parse().ok()?;
            let hash = u64::from_str_radix(hash, 16).ok()?;
            let e = match kind {
                "file" => Entry::File { len, hash },
                "open" => Entry::Open { len, hash },
                _ => return None,
            };
            m.entries.insert(name.to_string(), e);
        }
        Some(m)
    }

    /// True when `dir`'s marker is one an earlier version of the station wrote: it names the
    /// campaign but lists none of the files, so none of them can be proven the station's.
    pub fn is_legacy(dir: &Path) -> bool {
        read_bounded(
            &dir.join(MARKER_FILE),
            "the marker of a station run",
            MAX_BYTES,
        )
        .map(|b| b.starts_with(LEGACY_HEADER.as_bytes()))
        .unwrap_or(false)
    }

    /// The marker in `dir`: `Ok(None)` when there is none.
    pub fn read(dir: &Path) -> Result<Option<Marker>, InputError> {
        let path = dir.join(MARKER_FILE);
        let bytes = match read_bounded(&path, "the marker of a station run", MAX_BYTES) {
            Ok(b) => b,
            Err(e) if e.is_not_found() => return Ok(None),
            Err(e) => return Err(e),
        };
        let text = String::from_utf8_lossy(&bytes);
        Ok(Some(Marker::parse(&text).unwrap_or_else(|| {
            // Not one this program wrote: its identity line (if any) and nothing it may remove.
            Marker::new(text.lines().nth(1).unwrap_or(""))
        })))
    }

    /// Writes the marker into `dir` atomically.
    pub fn save(&self, dir: &Path) -> Result<(), PathError> {
        let text = self.render();
        crate::output::write_atomically(&dir.join(MARKER_FILE), |w| {
            std::io::Write::write_all(w, text.as_bytes())
        })?;
        Ok(())
    }

    /// Sets the entry of `name`.
    pub fn set(&mut self, name: &str, entry: Entry) {
        self.entries.insert(name.to_string(), entry);
    }

    /// The entries, by name.
    pub fn entries(&self) -> impl Iterator<Item = (&str, Entry)> {
        self.entries.iter().map(|(n, e)| (n.as_str(), *e))
    }

    /// Lists `name` as about to be written (an open entry of no bytes yet), so a kill before it
    /// is listed in full leaves it recognised: the file was not there when the command started
    /// (it refuses a directory where it is), and only the command holding the lock writes it.
    pub fn expect(&mut self, name: &str) {
        self.set(
            name,
            Entry::Open {
                len: 0,
                hash: FNV_START,
            },
        );
    }

    /// Lists the finished file `dir/name` as it is now (a file that was expected but not written
    /// is no longer listed).
    pub fn record(&mut self, dir: &Path, name: &str) -> Result<(), PathError> {
        let path = dir.join(name);
        if std::fs::symlink_metadata(&path).is_err() {
            self.entries.remove(name);
            return Ok(());
        }
        let (len, hash) = match self.entries.get(name) {
            // A CSV the run appended to: hash only what came after its open entry.
            Some(Entry::Open { len, hash }) => {
                let mut f = std::fs::File::open(&path).at(Action::Read, &path)?;
                std::io::Seek::seek(&mut f, std::io::SeekFrom::Start(*len))
                    .at(Action::Read, &path)?;
                let (more, h) = hash_stream(&mut f, u64::MAX, *hash).at(Action::Read, &path)?;
                (len + more, h)
            }
            _ => hash_file(&path)?,
        };
        self.set(name, Entry::File { len, hash });
        Ok(())
    }

    /// Lists `dir/name` as being appended to, its first `len` bytes as they are now (hashing only
    /// those after an earlier open entry's).
    pub fn record_open(&mut self, dir: &Path, name: &str, len: u64) -> Result<(), PathError> {
        let path = dir.join(name);
        let (from, start) = match self.entries.get(name) {
            Some(Entry::Open { len: l, hash }) if *l <= len => (*l, *hash),
            _ => (0, FNV_START),
        };
        let mut f = std::fs::File::open(&path).at(Action::Read, &path)?;
        std::io::Seek::seek(&mut f, std::io::SeekFrom::Start(from)).at(Action::Read, &path)?;
        let (got, hash) = hash_stream(&mut f, len - from, start).at(Action::Read, &path)?;
        self.set(
            name,
            Entry::Open {
                len: from + got,
                hash,
            },
        );
        Ok(())
    }

    /// Whether `dir/name` is a regular file this marker lists and it still matches its entry.
    pub fn proves(&self, dir: &Path, name: &str) -> bool {
        let path = dir.join(name);
        let (want_len, want_hash, whole) = match self.entries.get(name) {
            Some(Entry::File { len, hash }) => (*len, *hash, true),
            Some(Entry::Open { len, hash }) => (*len, *hash, false),
            Some(Entry::Dir) | None => return false,
        };
        let Some(mut f) = open_regular(&path) else {
            return false;
        };
        let Ok(meta) = f.metadata() else {
            return false;
        };
        if (whole && meta.len() != want_len) || meta.len() < want_len {
            return false;
        }
        hash_stream(&mut f, want_len, FNV_START).is_ok_and(|(n, h)| n == want_len && h == want_hash)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_is_the_reference_hash() {
        // FNV-1a 64 test vectors.
        assert_eq!(fnv1a(FNV_START, b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(FNV_START, b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(FNV_START, b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn only_unchanged_listed_files_are_proven() {
        let dir = std::env::temp_dir().join(format!("marker-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.csv"), "h\n1\n").unwrap();
        std::fs::write(dir.join("b.csv"), "head\n").unwrap();
        std::fs::write(dir.join("mine.txt"), "x").unwrap();
        let mut m = Marker::new("id");
        m.record(&dir, "a.csv").unwrap();
        m.record_open(&dir, "b.csv", 5).unwrap();
        assert!(m.proves(&dir, "a.csv") && m.proves(&dir, "b.csv"));
        assert!(!m.proves(&dir, "mine.txt"), "not listed");
        std::fs::write(dir.join("b.csv"), "head\nrow\n").unwrap();
        assert!(m.proves(&dir, "b.csv"), "an open file may have grown");
        m.record(&dir, "b.csv").unwrap();
        assert_eq!(
            m.entries.get("b.csv"),
            Some(&Entry::File {
                len: 9,
                hash: fnv1a(FNV_START, b"head\nrow\n")
            })
        );
        std::fs::write(dir.join("a.csv"), "h\n2\n").unwrap();
        assert!(!m.proves(&dir, "a.csv"), "changed by the user");
        m.save(&dir).unwrap();
        assert_eq!(Marker::read(&dir).unwrap().unwrap(), m);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
