//! A watcher of a run: what the run loop hands to something looking on (the live view,
//! [`crate::live`]) besides writing its files.
//!
//! # Contract
//! - The run calls [`Observer::event`] with every event before it writes the event's rows,
//!   [`Observer::progress`] about every 50 ms of wall time and once more when the campaign has
//!   ended, [`Observer::tables_written`] once every row is written (the CSVs and kept traces
//!   complete, the plots, `summary.json` and the marker still to come), and [`Observer::ended`]
//!   once with the summary written to `summary.json`.
//! - A resumed run calls [`Observer::resumed`] first, once its CSVs are cut back to the
//!   checkpoint, so the observer can take in what they held before the resume.
//! - An observer that sets the flag of [`Observer::trace_wanted`] is handed the trace of the next
//!   recorded make through [`Observer::trace`] (at most one per setting; none when the source
//!   cannot read a capture back). Those traces are the observer's only: the result files are
//!   those of a run nobody watches.
//! - An observer never blocks and never fails the run: each call returns at once (an observer
//!   that cannot keep up drops or coalesces what it was handed, it does not wait).

use super::Summary;
use station_sim::runner::{LiveTrace, SimEvent};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Where a run is: operations done and planned, virtual time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunProgress {
    /// Operations done (recorded or not).
    pub ops_done: u64,
    /// Operations planned.
    pub ops_total: u64,
    /// The station's time since the run began, s.
    pub simulated_s: f64,
}

/// Something that watches a run (see the module docs); each call does nothing unless the
/// observer says otherwise.
pub trait Observer {
    /// An event of the run, before its rows are written.
    fn event(&mut self, event: &SimEvent) {
        let _ = event;
    }
    /// Where the run is now.
    fn progress(&mut self, progress: RunProgress) {
        let _ = progress;
    }
    /// Every row of the run is written: the CSVs and the kept traces are complete (the plots,
    /// `summary.json` and the marker follow). A reader may parse them while the run draws.
    fn tables_written(&mut self) {}
    /// The run has ended and written `summary`.
    fn ended(&mut self, summary: &Summary) {
        let _ = summary;
    }
    /// The run continues the results in `dir` from its checkpoint after `ops_done` operations;
    /// the CSVs there ([`crate::checkpoint::CSV_FILES`]) hold their first `lengths` bytes.
    fn resumed(&mut self, dir: &Path, lengths: &[u64; 5], ops_done: u64) {
        let _ = (dir, lengths, ops_done);
    }
    /// The flag that asks the run for a recorded make's trace (`None`: no traces wanted).
    fn trace_wanted(&self) -> Option<Arc<AtomicBool>> {
        None
    }
    /// A recorded make's trace, read back because the flag of [`Observer::trace_wanted`] was set.
    fn trace(&mut self, trace: &LiveTrace) {
        let _ = trace;
    }
}
