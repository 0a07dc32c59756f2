//! `station run --resume DIR`: continue an interrupted run in its own directory (docs/resume.md).
//!
//! # Contract
//! - The directory's lock is taken first and held to the end, as for any run (a directory in use
//!   is refused, [`ResumeError::OutDir`] with `Busy`).
//! - Refused, naming the file and the reason: a directory without a run's marker, a run that has
//!   finished (`summary.json` is there, no checkpoint: a run stopped by a signal keeps its
//!   checkpoint and continues), a campaign file (with `--seed`) other than the one the
//!   directory's run was started with, and a checkpoint that is corrupt or of another format,
//!   program version or campaign, not a regular file or too large, and CSVs that are missing or
//!   shorter than the checkpoint counts (cut short, or the checkpoint is of a later point).
//! - With a checkpoint the run continues from it: every CSV is cut back to its length at the
//!   checkpoint and the simulation and the host's tally are restored, so the files end byte for
//!   byte as an uninterrupted run writes them (`summary.json` but its wall-clock fields). Without
//!   one (killed before its first checkpoint) the run starts again from scratch in the directory.

use crate::campaign::CampaignFile;
use crate::checkpoint::{self, CheckpointError, CHECKPOINT_FILE};
use crate::outdir::{OutDir, OutDirError, MARKER_FILE};
use crate::run::{identity_of, RunError, RunOptions, Summary};
use std::fmt;
use std::path::{Path, PathBuf};

/// Why a run cannot be resumed, or the resumed run failed.
#[derive(Debug)]
pub enum ResumeError {
    /// The directory holds no run (no marker).
    NoRun(PathBuf),
    /// The run in the directory has finished.
    Finished(PathBuf),
    /// The campaign given is not the directory's, or the marker names none this program reads.
    Campaign {
        /// The file that says which campaign the directory holds.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The checkpoint cannot be used.
    Checkpoint(CheckpointError),
    /// A result file the checkpoint counts is missing, not a regular file, or shorter than it
    /// was at the checkpoint.
    Results {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The directory cannot be locked (in use, I/O).
    OutDir(OutDirError),
    /// The resumed run failed.
    Run(RunError),
}

impl fmt::Display for ResumeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ResumeError::NoRun(dir) => write!(
                f,
                "{} holds no run to resume (no {MARKER_FILE}); start it with `station run FILE --out DIR`",
                dir.display()
            ),
            ResumeError::Finished(p) => write!(
                f,
                "the run in {} has finished ({} is written); there is nothing to resume",
                p.parent().unwrap_or(Path::new(".")).display(),
                p.display()
            ),
            ResumeError::Campaign { path, reason } => {
                write!(f, "cannot resume from {}: {reason}", path.display())
            }
            ResumeError::Checkpoint(e) => write!(f, "{e}"),
            ResumeError::Results { path, reason } => write!(
                f,
                "cannot resume: {} {reason}; run the campaign again (with --replace)",
                path.display()
            ),
            ResumeError::OutDir(e) => write!(f, "{e}"),
            ResumeError::Run(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for ResumeError {}

/// Refuses a resume whose CSVs are not all there, regular files, at least as long as at the
/// checkpoint (a deleted or cut-short file, or a checkpoint of a later point of the campaign).
fn check_results(dir: &Path, lengths: &[u64; 5]) -> Result<(), ResumeError> {
    for (name, &want) in checkpoint::CSV_FILES.iter().zip(lengths) {
        let path = dir.join(name);
        let reason = match std::fs::symlink_metadata(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                "is missing, and the checkpoint counts its rows".to_string()
            }
            Err(e) => format!("cannot be read: {e}"),
            Ok(m) if !m.is_file() => "is not a regular file".to_string(),
            Ok(m) if m.len() < want => format!(
                "is {} bytes, shorter than the {want} the checkpoint counts (cut short, or the \
                 checkpoint is of a later point of the run)",
                m.len()
            ),
            Ok(_) => continue,
        };
        return Err(ResumeError::Results { path, reason });
    }
    Ok(())
}

fn describe(identity: &str) -> String {
    match serde_json::from_str::<CampaignFile>(identity) {
        Ok(c) => format!("`{}` (seed {})", c.name, c.seed),
        Err(_) => "an unreadable one".into(),
    }
}

/// The first setting in which two campaign identities differ, in words.
fn differing(first: &str, second: &str) -> String {
    crate::campaign::first_difference(first, second)
        .map_or_else(|| "the same settings".into(), |d| d.to_string())
}

/// The campaign a resume of `dir` runs: `given`, or the one the directory's marker names (`None`
/// when there is none: [`resume_dir`] then says why).
pub fn campaign_to_resume(dir: &Path, given: Option<&CampaignFile>) -> Option<CampaignFile> {
    match given {
        Some(c) => Some(c.clone()),
        None => {
            let marker = crate::marker::Marker::read(dir).ok()??;
            serde_json::from_str(&marker.identity).ok()
        }
    }
}

/// Resumes the run in `dir` (`opts.out` is `dir`). `given` is the campaign named on the command
/// line (with `--seed` applied), checked against the directory's; without one the directory's own
/// campaign is run. Returns the campaign and the summary.
pub fn resume_dir(
    dir: &Path,
    given: Option<CampaignFile>,
    opts: &RunOptions,
) -> Result<(CampaignFile, Summary), ResumeError> {
    resume_dir_observed(dir, given, opts, None)
}

/// [`resume_dir`], with `observer` watching the resumed run (the live view: it is first shown
/// the records from before the resume, [`crate::run::Observer::resumed`]).
pub fn resume_dir_observed(
    dir: &Path,
    given: Option<CampaignFile>,
    opts: &RunOptions,
    observer: Option<&mut dyn crate::run::Observer>,
) -> Result<(CampaignFile, Summary), ResumeError> {
    let Some(mut out_dir) = OutDir::lock_existing(dir).map_err(ResumeError::OutDir)? else {
        return Err(ResumeError::NoRun(dir.to_path_buf()));
    };
    let identity = out_dir.identity().to_string();
    let summary = dir.join("summary.json");
    // A run stopped by a signal has its summary and keeps its checkpoint: it continues.
    let finished = std::fs::symlink_metadata(&summary).is_ok();
    if finished && std::fs::symlink_metadata(dir.join(CHECKPOINT_FILE)).is_err() {
        return Err(ResumeError::Finished(summary));
    }
    let marker = dir.join(MARKER_FILE);
    let campaign = match given {
        Some(c) if identity_of(&c) != identity => {
            return Err(ResumeError::Campaign {
                path: marker,
                reason: format!(
                    "the directory holds a run of campaign {}, not {}: {}",
                    describe(&identity),
                    describe(&identity_of(&c)),
                    differing(&identity, &identity_of(&c))
                ),
            })
        }
        Some(c) => c,
        None => serde_json::from_str(&identity).map_err(|e| ResumeError::Campaign {
            path: marker.clone(),
            reason: format!(
                "it names no campaign this program reads ({e}); give the campaign file"
            ),
        })?,
    };
    let cp = checkpoint::read(dir).map_err(ResumeError::Checkpoint)?;
    if let Some(cp) = &cp {
        if cp.header.campaign != identity {
            return Err(ResumeError::Checkpoint(CheckpointError::Refused {
                path: dir.join(CHECKPOINT_FILE),
                reason: format!(
                    "it was written by campaign {}, the directory holds {}: {}",
                    describe(&cp.header.campaign),
                    describe(&identity),
                    differing(&cp.header.campaign, &identity)
                ),
            }));
        }
    }
    if let Some(cp) = &cp {
        check_results(dir, &cp.header.csv_lengths)?;
    }
    // The stopped run's summary.json (the station's, unchanged) goes until the resumed run
    // writes its own.
    if finished
        && !out_dir
            .remove_if_proven("summary.json")
            .map_err(ResumeError::OutDir)?
    {
        return Err(ResumeError::Finished(summary));
    }
    let summary =
        crate::run::resume(&campaign, opts, out_dir, cp, observer).map_err(ResumeError::Run)?;
    Ok((campaign, summary))
}
