//! The run's status file, `.station-progress` in its output directory: where a running campaign
//! is, for a process that watches the directory (`station serve DIR`, [`crate::live`]).
//!
//! ```text
//! {"ops_done":1520,"ops_total":40000,"ops_start":0,"simulated_s":6843.2,"wall_s":12.5}
//! ```
//!
//! # Contract
//! - Written at most every [`STATUS_EVERY`] of wall time and replaced atomically (a temporary
//!   `.station-progress.tmp` renamed over it), so a reader sees a whole one or none.
//! - Removed when the campaign ends, before its plots and `summary.json` are written, and on
//!   any error that ends the run: a finished run's directory holds no status file. A killed
//!   run's stays, no longer rewritten.
//! - `ops_start` is where the run began (the checkpoint's operations of a resumed run); `wall_s`
//!   counts from then.
//! - Writing it never fails the run: it is a view, not a result.

use super::RunProgress;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The status file's name in the output directory.
pub const STATUS_FILE: &str = ".station-progress";

/// The least wall time between two writes.
pub const STATUS_EVERY: Duration = Duration::from_secs(1);

/// What the status file says.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Status {
    /// Operations done.
    pub ops_done: u64,
    /// Operations planned.
    pub ops_total: u64,
    /// Operations done when the run (or its resume) began.
    pub ops_start: u64,
    /// The station's time since the campaign began, s.
    pub simulated_s: f64,
    /// Wall time since the run began, s.
    pub wall_s: f64,
}

impl Status {
    /// The status file of `dir`, when there is a whole one.
    pub fn read(dir: &Path) -> Option<Status> {
        let text = crate::input::read_bounded(&dir.join(STATUS_FILE), "status file", 4096).ok()?;
        serde_json::from_slice(&text).ok()
    }
}

/// The status file of a run (removed when dropped).
pub(super) struct StatusFile {
    path: PathBuf,
    tmp: PathBuf,
    started: Instant,
    last: Option<Instant>,
    ops_start: u64,
    removed: bool,
}

impl StatusFile {
    /// The status file of the run into `dir` that begins after `ops_start` operations.
    pub(super) fn new(dir: &Path, ops_start: u64) -> Self {
        StatusFile {
            path: dir.join(STATUS_FILE),
            tmp: dir.join(format!("{STATUS_FILE}.tmp")),
            started: Instant::now(),
            last: None,
            ops_start,
            removed: false,
        }
    }

    /// Writes `p` when [`STATUS_EVERY`] has passed since the last write.
    pub(super) fn tick(&mut self, p: RunProgress) {
        let now = Instant::now();
        if self.removed
            || self
                .last
                .is_some_and(|t| now.duration_since(t) < STATUS_EVERY)
        {
            return;
        }
        self.last = Some(now);
        let status = Status {
            ops_done: p.ops_done,
            ops_total: p.ops_total,
            ops_start: self.ops_start,
            simulated_s: p.simulated_s,
            wall_s: now.duration_since(self.started).as_secs_f64(),
        };
        let Ok(text) = serde_json::to_string(&status) else {
            return;
        };
        if std::fs::write(&self.tmp, text).is_ok() {
            let _ = std::fs::rename(&self.tmp, &self.path);
        }
    }
}

impl StatusFile {
    /// Removes the file (the campaign has ended: its files say the rest); none is written after.
    pub(super) fn remove(&mut self) {
        let _ = std::fs::remove_file(&self.tmp);
        let _ = std::fs::remove_file(&self.path);
        self.removed = true;
    }
}

impl Drop for StatusFile {
    fn drop(&mut self) {
        self.remove();
    }
}
