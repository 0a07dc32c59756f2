//! The checkpoint of a running campaign, so `station run --resume DIR` continues a killed run and
//! ends with the same files an uninterrupted run writes (docs/resume.md).
//!
//! The file is `DIR/.station-checkpoint`:
//!
//! ```text
//! "STATION-CHECKPOINT\n"  magic (19 bytes)
//! u32 LE                  FORMAT
//! postcard(Header)        the program version, the campaign, the CSV lengths
//! deflate(postcard(Body)) the simulation (station_sim::runner::SimSnapshot) and the host's
//!                         tally, deflated (raw DEFLATE, miniz_oxide): the tally's plot points
//!                         are most of it and shrink about 4x
//! u64 LE                  CRC-64/XZ of everything before it
//! ```
//!
//! # Contract
//! - [`write()`] is atomic: a temporary `.station-checkpoint.tmp` in the same directory is written,
//!   fsynced and renamed over the old checkpoint, then the directory is fsynced. A process killed
//!   at any moment leaves the old checkpoint or the new one, never a mix.
//! - [`read()`] refuses, naming the file and the reason, a file that is not a checkpoint, is cut
//!   short or corrupt (CRC), or was written by another format or program version, and one that is
//!   not a regular file or is over [`MAX_BYTES`] (read with [`crate::input::read_bounded`]: no
//!   endless read of `/dev/zero`, no hang on a FIFO).
//! - The CSV lengths in the header are each file's byte length when the checkpoint was taken,
//!   every row of events before it flushed.

use crate::path_error::{Action, PathError, WithPath};
use crate::tally::Tally;
use serde::{Deserialize, Serialize};
use station_sim::runner::SimSnapshot;
use std::fmt;
use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The checkpoint's file name in the output directory.
pub const CHECKPOINT_FILE: &str = ".station-checkpoint";

/// Format version of the file (after the magic). 2: the recorder's silence is the station's
/// fault injector's (`RunnerSnapshot::recorder_silent`), no longer a field of the recorder's state.
/// 3: the simulation's firmware position holds the limit judge's counters and the summary builder
/// the verdict. 4: the body (simulation and tally) is deflated after the header.
pub const FORMAT: u32 = 4;

/// The largest body a checkpoint inflates to (a corrupt or hostile file stops there).
pub const MAX_BODY_BYTES: usize = 256 * 1024 * 1024;

/// The deflate level of the body: fast (level 1 takes a few milliseconds for the largest
/// checkpoints and leaves them at most a few percent larger than level 6).
const DEFLATE_LEVEL: u8 = 1;

/// The program that writes and reads checkpoints: a checkpoint of another version is refused (the
/// simulation it continues could differ).
pub const PROGRAM: &str = concat!("station ", env!("CARGO_PKG_VERSION"));

/// The largest checkpoint read (one is tens of kilobytes; docs/resume.md, "Cost").
pub const MAX_BYTES: u64 = 64 * 1024 * 1024;

const MAGIC: &[u8] = b"STATION-CHECKPOINT\n";

const CRC64: crc::Crc<u64> = crc::Crc::<u64>::new(&crc::CRC_64_XZ);

/// The CSV files a checkpoint records the lengths of, in order.
pub const CSV_FILES: [&str; 5] = [
    "operations.csv",
    "truth.csv",
    "cycles.csv",
    "resistance.csv",
    "faults.csv",
];

/// What a checkpoint says about itself.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// [`PROGRAM`] of the writer.
    pub program: String,
    /// The campaign as run (JSON, as the directory's marker names it).
    pub campaign: String,
    /// Operations done at the checkpoint.
    pub ops_done: u64,
    /// Byte length of each of [`CSV_FILES`] at the checkpoint.
    pub csv_lengths: [u64; 5],
}

/// A whole checkpoint.
#[derive(Serialize, Deserialize)]
pub struct Checkpoint {
    /// About it.
    pub header: Header,
    /// The simulation.
    pub sim: SimSnapshot,
    /// The host's account of the events so far.
    pub tally: Tally,
}

/// A checkpoint to write, by reference.
#[derive(Serialize)]
pub struct CheckpointRef<'a> {
    /// About it.
    pub header: &'a Header,
    /// The simulation.
    pub sim: &'a SimSnapshot,
    /// The host's account of the events so far.
    pub tally: &'a Tally,
}

/// Why a checkpoint cannot be used.
#[derive(Debug)]
pub enum CheckpointError {
    /// It could not be read.
    Io(PathError),
    /// It is not a usable checkpoint of this program.
    Refused {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

impl fmt::Display for CheckpointError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CheckpointError::Io(e) => write!(f, "{e}"),
            CheckpointError::Refused { path, reason } => {
                write!(f, "cannot resume from {}: {reason}", path.display())
            }
        }
    }
}

impl std::error::Error for CheckpointError {}

/// Test hook: `STATION_CRASH_AT_CHECKPOINT=N:STAGE` aborts the process at the `N`-th checkpoint
/// this process writes (1-based), at `STAGE` = `tmp` (temporary file half written), `synced`
/// (temporary file complete), `renamed` (in place, directory not yet synced) or `done`.
fn crash_hook(count: u64, stage: &str) {
    let Ok(v) = std::env::var("STATION_CRASH_AT_CHECKPOINT") else {
        return;
    };
    if let Some((n, s)) = v.split_once(':') {
        if n.parse::<u64>().ok() == Some(count) && s == stage {
            std::process::abort();
        }
    }
}

/// Encodes and writes a checkpoint atomically into `dir` (see the module contract); `count` is
/// this process's checkpoint number (for the test hook).
pub fn write(dir: &Path, cp: &CheckpointRef<'_>, count: u64) -> Result<(), PathError> {
    let path = dir.join(CHECKPOINT_FILE);
    let tmp = dir.join(format!("{CHECKPOINT_FILE}.tmp"));
    let mut bytes = MAGIC.to_vec();
    bytes.extend_from_slice(&FORMAT.to_le_bytes());
    let encode = |e: postcard::Error| PathError {
        action: Action::Write,
        path: path.clone(),
        source: std::io::Error::other(e),
    };
    let mut bytes = postcard::to_extend(cp.header, bytes).map_err(encode)?;
    let body = postcard::to_allocvec(&(cp.sim, cp.tally)).map_err(encode)?;
    bytes.extend_from_slice(&miniz_oxide::deflate::compress_to_vec(&body, DEFLATE_LEVEL));
    let crc = CRC64.checksum(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    let mut f = crate::output::create_temporary(&tmp).at(Action::Create, &tmp)?;
    let half = bytes.len() / 2;
    f.write_all(&bytes[..half]).at(Action::Write, &tmp)?;
    crash_hook(count, "tmp");
    f.write_all(&bytes[half..]).at(Action::Write, &tmp)?;
    f.sync_all().at(Action::Write, &tmp)?;
    drop(f);
    crash_hook(count, "synced");
    fs::rename(&tmp, &path).at(Action::Rename, &path)?;
    crash_hook(count, "renamed");
    sync_dir(dir)?;
    crash_hook(count, "done");
    Ok(())
}

/// Fsyncs a directory, so a rename in it is durable (a no-op where directories cannot be opened).
pub fn sync_dir(dir: &Path) -> Result<(), PathError> {
    if cfg!(unix) {
        File::open(dir)
            .and_then(|d| d.sync_all())
            .at(Action::Write, dir)?;
    }
    Ok(())
}

/// Reads and checks the checkpoint in `dir`: `Ok(None)` when there is none.
pub fn read(dir: &Path) -> Result<Option<Checkpoint>, CheckpointError> {
    let path = dir.join(CHECKPOINT_FILE);
    let bytes = match crate::input::read_bounded(&path, "a checkpoint", MAX_BYTES) {
        Ok(b) => b,
        Err(e) if e.is_not_found() => return Ok(None),
        Err(crate::input::InputError::Io { path, source }) => {
            return Err(CheckpointError::Io(PathError {
                action: Action::Read,
                path,
                source,
            }))
        }
        Err(e) => {
            return Err(CheckpointError::Refused {
                path,
                reason: e.reason(),
            })
        }
    };
    decode(&bytes)
        .map(Some)
        .map_err(|reason| CheckpointError::Refused { path, reason })
}

/// Decodes and checks checkpoint bytes; the reason when they are refused.
pub fn decode(bytes: &[u8]) -> Result<Checkpoint, String> {
    let Some(rest) = bytes.strip_prefix(MAGIC) else {
        return Err("not a station checkpoint (no magic)".into());
    };
    if rest.len() < 4 + 8 {
        return Err("the file is cut short".into());
    }
    let format = u32::from_le_bytes([rest[0], rest[1], rest[2], rest[3]]);
    if format != FORMAT {
        return Err(format!(
            "checkpoint format {format}, this program reads format {FORMAT}"
        ));
    }
    let (body, crc) = bytes.split_at(bytes.len() - 8);
    let mut c = [0u8; 8];
    c.copy_from_slice(crc);
    if CRC64.checksum(body) != u64::from_le_bytes(c) {
        return Err("the file is corrupt or cut short (CRC mismatch)".into());
    }
    let payload = &body[MAGIC.len() + 4..];
    // The header first, so a checkpoint of another program is named as such even when its body
    // no longer decodes.
    let (header, deflated) = postcard::take_from_bytes::<Header>(payload)
        .map_err(|e| format!("the header does not decode: {e}"))?;
    if header.program != PROGRAM {
        return Err(format!(
            "written by {}, this is {PROGRAM}; run the campaign again (with --replace) or resume it with that version",
            header.program
        ));
    }
    let body = miniz_oxide::inflate::decompress_to_vec_with_limit(deflated, MAX_BODY_BYTES)
        .map_err(|e| format!("the body does not inflate: {e}"))?;
    let (sim, tally) =
        postcard::from_bytes(&body).map_err(|e| format!("the body does not decode: {e}"))?;
    Ok(Checkpoint { header, sim, tally })
}
