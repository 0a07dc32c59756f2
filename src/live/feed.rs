//! What the run hands the live view: each event as a small [`Update`], offered to a bounded
//! channel without ever waiting ([`LiveFeed`]).
//!
//! # Contract
//! - [`LiveFeed`]'s calls return at once: an update that finds the channel full is dropped and
//!   counted (the page shows the count); progress is offered at most every
//!   [`PROGRESS_EVERY`], so it never fills the channel by itself.
//! - The rows of an update are the rows the run writes ([`crate::rows`]): the page shows what
//!   the files hold.
//! - Traces: the kept ones (`trace_<op>.csv`) as the run writes them, and the latest recorded
//!   make's, read back for the view whenever the hub sets the flag the feed hands the run
//!   ([`LiveFeed::wanting_traces`]).

use crate::rows;
use crate::run::{Observer, RunProgress, Summary};
use station_sim::runner::{LiveTrace, SimEvent, Trace};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{SyncSender, TrySendError};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Updates the channel holds before it drops them.
pub const CHANNEL_CAPACITY: usize = 16384;

/// The least wall time between two progress updates.
pub const PROGRESS_EVERY: Duration = Duration::from_millis(100);

/// The most samples of a trace the page is sent (a longer trace is thinned evenly).
pub const TRACE_POINTS: usize = 1024;

/// One thing the live view learns.
#[derive(Clone, Debug, PartialEq)]
pub enum Update {
    /// A recorded operation (`operations.csv`).
    Operation {
        /// Operation number.
        op: u32,
        /// Cycle number.
        cycle: u32,
        /// Whether it was an electrical make.
        electrical: bool,
        /// Total bounce time, ms (`None` for a failed make).
        total_ms: Option<f64>,
        /// Subsequent bounce time, ms.
        subsequent_ms: Option<f64>,
    },
    /// An Experiment 1 cycle's means (`cycles.csv`): T'_m and T'_e, ms.
    Cycle {
        /// Cycle number.
        cycle: u32,
        /// Mean subsequent mechanical bounce, ms.
        tp_m_ms: Option<f64>,
        /// Mean subsequent electrical bounce, ms.
        tp_e_ms: Option<f64>,
    },
    /// A resistance measurement (`resistance.csv`).
    Resistance {
        /// Operation number.
        op: u32,
        /// mOhm (`None` for contacts open at the probe).
        mohm: Option<f64>,
        /// Whether the value is only a lower bound.
        lower: bool,
        /// Whether it exceeded a limit.
        fail: bool,
    },
    /// A fault or a retry (`faults.csv`).
    Fault {
        /// Operation number.
        op: u32,
        /// Cycle number.
        cycle: u32,
        /// Virtual time, s.
        time_s: f64,
        /// The fault.
        fault: String,
        /// Whether it stopped the campaign.
        stopped: bool,
        /// `attempt/budget` for a retried call, empty otherwise.
        retry: String,
    },
    /// A recorded make's trace, thinned to [`TRACE_POINTS`].
    Trace {
        /// Operation number.
        op: u32,
        /// Whether the run keeps it (`trace_<op>.csv`), or it was read back for the view only.
        kept: bool,
        /// Sample times from the trigger, ms.
        t_ms: Vec<f64>,
        /// Contact volts.
        volts: Vec<f64>,
        /// Load amps.
        amps: Vec<f64>,
    },
    /// Where the run is.
    Progress(RunProgress),
    /// Where a run another process writes is, from its status file (`station serve`).
    Status {
        /// The status file.
        status: crate::run::status::Status,
        /// Wall time since it was written, s.
        age_s: f64,
    },
    /// The run continues the results in `dir` from its checkpoint after `ops_done` operations;
    /// the CSVs there hold their first `lengths` bytes ([`crate::checkpoint::CSV_FILES`]). The
    /// hub reads those rows before what comes after.
    Earlier {
        /// The run's directory.
        dir: PathBuf,
        /// The CSVs' lengths at the checkpoint.
        lengths: [u64; 5],
        /// Operations done at the checkpoint.
        ops_done: u64,
    },
    /// The firmware's verdict (as `summary.json` has it).
    Verdict(serde_json::Value),
    /// The run has ended: its `summary.json`.
    Finished(serde_json::Value),
}

impl Update {
    /// Hands each update of a run's event to `emit` (none for what the view does not show).
    pub fn each_of(event: &SimEvent, mut emit: impl FnMut(Update)) {
        if let SimEvent::Operation {
            record,
            trace: Some(tr),
            ..
        } = event
        {
            emit(Update::of_trace(record.op, tr, true));
        }
        if let Some(u) = Update::of_event(event) {
            emit(u);
        }
    }

    /// The update of a run's event, its trace aside (`None` for what the view does not show).
    fn of_event(event: &SimEvent) -> Option<Update> {
        Some(match event {
            SimEvent::Operation { record, .. } => Update::of_row(&rows::operation_row(record, 0.0)),
            SimEvent::Cycle(c) => {
                let row = rows::cycle_row(c, 0.0);
                Update::Cycle {
                    cycle: row.cycle,
                    tp_m_ms: row.tp_m_ms.0,
                    tp_e_ms: row.tp_e_ms.0,
                }
            }
            SimEvent::Resistance { record, .. } => {
                let row = rows::resistance_row(record);
                Update::Resistance {
                    op: row.op,
                    mohm: row.resistance_mohm.0.filter(|v| v.is_finite()),
                    lower: row.bound == "lower",
                    fail: row.verdict == crate::summary::VERDICT_FAIL,
                }
            }
            SimEvent::Fault(f) => Update::of_fault(rows::fault_row(f)),
            SimEvent::Retry(r) => Update::of_fault(rows::retry_row(r)),
            SimEvent::Verdict(v) => {
                let v = crate::summary::VerdictSummary::of(v, None);
                Update::Verdict(serde_json::to_value(v).ok()?)
            }
            _ => return None,
        })
    }

    /// The update of an `operations.csv` row.
    pub fn of_row(row: &crate::output::OperationRow) -> Update {
        Update::Operation {
            op: row.op,
            cycle: row.cycle,
            electrical: row.kind != rows::kind_name(station_core::record::OpKind::Mechanical),
            total_ms: row.total_bounce_ms.0,
            subsequent_ms: row.subsequent_bounce_ms.0,
        }
    }

    fn of_fault(row: crate::output::FaultRow) -> Update {
        Update::Fault {
            op: row.op,
            cycle: row.cycle,
            time_s: row.time_s.0.unwrap_or(0.0),
            fault: row.fault,
            stopped: row.stopped_campaign,
            retry: row.retry,
        }
    }

    /// The update of operation `op`'s trace `tr` (`kept`: the run writes it).
    pub fn of_trace(op: u32, tr: &Trace, kept: bool) -> Update {
        let dt_ms = tr.sample_period_s * 1e3;
        let t0 = tr.pretrigger as f64;
        let n = tr.volts.len().min(tr.amps.len());
        Update::trace(op, kept, n, |i| {
            (
                (i as f64 - t0) * dt_ms,
                tr.volts[i].into(),
                tr.amps[i].into(),
            )
        })
    }

    /// A trace of `n` samples, sample `i` being `(t_ms, volts, amps)`, thinned to
    /// [`TRACE_POINTS`].
    pub fn trace(
        op: u32,
        kept: bool,
        n: usize,
        sample: impl Fn(usize) -> (f64, f64, f64),
    ) -> Update {
        let stride = n.div_ceil(TRACE_POINTS).max(1);
        let (mut t_ms, mut volts, mut amps) = (Vec::new(), Vec::new(), Vec::new());
        // Rounded as the trace's CSV is (a shorter snapshot).
        let round = |x: f64, scale: f64| (x * scale).round() / scale;
        for i in (0..n).step_by(stride) {
            let (t, v, a) = sample(i);
            t_ms.push(round(t, 1e4));
            volts.push(round(v, 1e3));
            amps.push(round(a, 1e3));
        }
        Update::Trace {
            op,
            kept,
            t_ms,
            volts,
            amps,
        }
    }
}

/// The run's side of the live view (see the module docs).
pub struct LiveFeed {
    tx: SyncSender<Update>,
    dropped: Arc<AtomicU64>,
    last_progress: Option<Instant>,
    trace_wanted: Option<Arc<AtomicBool>>,
}

impl LiveFeed {
    /// A feed into `tx`, counting what it drops in `dropped`.
    pub fn new(tx: SyncSender<Update>, dropped: Arc<AtomicU64>) -> Self {
        LiveFeed {
            tx,
            dropped,
            last_progress: None,
            trace_wanted: None,
        }
    }

    /// The same feed, handing the run `wanted`: when it is set, the run reads the next recorded
    /// make's trace back for the view.
    pub fn wanting_traces(self, wanted: Arc<AtomicBool>) -> Self {
        LiveFeed {
            trace_wanted: Some(wanted),
            ..self
        }
    }

    /// Offers `update`; drops and counts it when the channel is full.
    fn offer(&self, update: Update) {
        if let Err(TrySendError::Full(_)) = self.tx.try_send(update) {
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }
}

impl Observer for LiveFeed {
    fn event(&mut self, event: &SimEvent) {
        Update::each_of(event, |u| self.offer(u));
    }

    fn progress(&mut self, progress: RunProgress) {
        let now = Instant::now();
        let due = self
            .last_progress
            .is_none_or(|t| now.duration_since(t) >= PROGRESS_EVERY);
        if due || progress.ops_done == progress.ops_total {
            self.last_progress = Some(now);
            self.offer(Update::Progress(progress));
        }
    }

    fn resumed(&mut self, dir: &Path, lengths: &[u64; 5], ops_done: u64) {
        self.offer(Update::Earlier {
            dir: dir.to_path_buf(),
            lengths: *lengths,
            ops_done,
        });
    }

    fn trace_wanted(&self) -> Option<Arc<AtomicBool>> {
        self.trace_wanted.clone()
    }

    fn trace(&mut self, trace: &LiveTrace) {
        self.offer(Update::of_trace(trace.op, &trace.trace, false));
    }

    fn ended(&mut self, summary: &Summary) {
        // The run is over: the last update may wait a little for room, never long.
        let Ok(value) = serde_json::to_value(summary) else {
            return;
        };
        let mut update = Update::Finished(value);
        for _ in 0..100 {
            match self.tx.try_send(update) {
                Err(TrySendError::Full(u)) => update = u,
                _ => return,
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        self.dropped.fetch_add(1, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_channel_drops_and_counts_and_never_waits() {
        let (tx, rx) = std::sync::mpsc::sync_channel(2);
        let dropped = Arc::new(AtomicU64::new(0));
        let mut feed = LiveFeed::new(tx, Arc::clone(&dropped));
        let p = |ops_done| RunProgress {
            ops_done,
            ops_total: 10,
            simulated_s: 0.0,
        };
        feed.progress(p(1));
        feed.progress(p(2)); // within 100 ms: coalesced away
        feed.progress(p(10)); // the last one always goes
        feed.progress(p(10)); // full: dropped
        assert_eq!(dropped.load(Ordering::Relaxed), 1);
        assert_eq!(rx.try_recv().unwrap(), Update::Progress(p(1)));
        assert_eq!(rx.try_recv().unwrap(), Update::Progress(p(10)));
    }

    #[test]
    fn a_trace_is_thinned_to_its_cap() {
        let Update::Trace { t_ms, .. } = Update::trace(1, true, 4096, |i| (i as f64, 0.0, 0.0))
        else {
            panic!()
        };
        assert_eq!(t_ms.len(), TRACE_POINTS);
        assert_eq!(t_ms[1], 4.0);
    }
}
