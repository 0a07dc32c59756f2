//! The campaign book-keeping both experiments share: operation counters, the channel stores, the
//! record outbox, the recorder profile last loaded, operator stop, the fault path (safe state, fault
//! and campaign-end records, draining) and the normal end (campaign-end record, safe state,
//! finished).
//!
//! An experiment ([`crate::exp1::Exp1`], [`crate::exp2::Exp2`]) holds a [`Core`] next to its own
//! states and implements [`Experiment`]: one transition of those states per call. [`Core::poll`]
//! runs the experiment's transitions and turns any fault into the stop sequence, the same way for
//! both. For example, Experiment 1's poll is `self.core.poll(&mut self.m, now, io)`.
//!
//! # Contract
//! - [`Core::poll`] makes at most [`MAX_TRANSITIONS`] experiment transitions per call, after the
//!   interlock check of the outputs.
//! - A fault (or a requested stop before the campaign-end record is queued) drives every output safe
//!   in that poll, queues a fault record and a campaign-end record (not for a sink failure, and not
//!   when the outbox is full), then drains the outbox on this and later polls; `poll` returns
//!   `Err(fault)` once drained (at once for a sink failure) and on every poll after that.
//! - A normal end queues the completed campaign-end record, drains it, drives the outputs safe and
//!   returns `Wake::Finished` (then on every later poll).

use crate::analysis::{analyse_make, AnalysisConfig, MakeAnalysis, OpStatus};
use crate::operation::{Outcome, Sequencer, Step};
use crate::record::{
    CampaignEndRecord, EndReason, FaultKind, FaultRecord, OpHeader, OpKind, OperationRecord,
    Record, RetryRecord, TimebaseRecord,
};
use crate::recorder::{Settings, SAMPLES, ZERO_CODE};
use crate::setup::widen_settings;
use crate::station::{Board, Fault, Outbox, Timing, Wake};
use crate::time::{Duration, Instant};

/// Most experiment transitions one poll makes.
pub(crate) const MAX_TRANSITIONS: usize = 4;

/// How a campaign ends. An experiment keeps it as one variant of its own state enum (it replaces
/// the running states), so it costs no space beside them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum End {
    /// Stopped by a fault: outputs safe, draining the pending records.
    Stopping(Fault),
    /// Stopped, every record written (or the sink failed).
    Stopped(Fault),
    /// Completed normally.
    Finished,
}

impl End {
    /// The fault that stopped the campaign.
    pub(crate) fn fault(self) -> Option<Fault> {
        match self {
            End::Stopping(f) | End::Stopped(f) => Some(f),
            End::Finished => None,
        }
    }
}

/// One experiment's own states, driven by [`Core::poll`].
pub(crate) trait Experiment {
    /// What names a recorder profile of the experiment.
    type Profile: Copy + PartialEq;

    /// One transition at `now`: `Ok(Some(wake))` ends the poll with `wake`, `Ok(None)` when the
    /// state moved on and the next transition may follow in the same poll.
    fn advance<B: Board>(
        &mut self,
        core: &mut Core<Self::Profile>,
        now: Instant,
        io: &mut B,
    ) -> Result<Option<Wake>, Fault>;

    /// How the campaign ended, once it has (or is ending).
    fn end(&self) -> Option<End>;

    /// Records how the campaign ends; the running states are left behind.
    fn set_end(&mut self, end: End);

    /// The experiment's timing and limits.
    fn timing(&self) -> &Timing;

    /// The cycle a fault record names.
    fn fault_cycle(&self, core: &Core<Self::Profile>) -> u32;

    /// Completed cycles, as the campaign-end record counts them.
    fn cycles_done(&self, core: &Core<Self::Profile>) -> u32;
}

/// The state both experiments share.
#[derive(Clone, Debug)]
pub(crate) struct Core<K> {
    /// The current (or last) operation number, 1-based; 0 before the first.
    pub(crate) op: u32,
    /// Operations completed.
    pub(crate) ops_done: u64,
    /// Recorded operations so far.
    pub(crate) recorded: u32,
    /// Channel 1 and 2 stores of the last recorded operation.
    pub(crate) bufs: [[u8; SAMPLES]; 2],
    outbox: Outbox,
    loaded: Option<K>,
    stop_requested: bool,
    end_written: bool,
    wake: Option<Instant>,
    /// Longest sample period the auto-ranging widens to.
    max_period: Duration,
}

impl<K: Copy + PartialEq> Core<K> {
    /// A campaign that first needs a poll at `start`.
    pub(crate) fn new(start: Instant, max_period: Duration) -> Self {
        Core {
            op: 0,
            ops_done: 0,
            recorded: 0,
            bufs: [[ZERO_CODE; SAMPLES]; 2],
            outbox: Outbox::new(),
            loaded: None,
            stop_requested: false,
            end_written: false,
            wake: Some(start),
            max_period,
        }
    }

    /// The wake and loaded profile, for a [`crate::position::Session`].
    pub(crate) fn session_parts(&self) -> (Option<Instant>, Option<K>) {
        (self.wake, self.loaded)
    }

    /// Restores what [`Core::session_parts`] and the stores took.
    pub(crate) fn restore_session(
        &mut self,
        wake: Option<Instant>,
        loaded: Option<K>,
        bufs: &[[u8; SAMPLES]; 2],
    ) {
        self.wake = wake;
        self.loaded = loaded;
        self.bufs = *bufs;
    }

    /// Requests an operator stop for the next poll.
    pub(crate) fn stop(&mut self) {
        self.stop_requested = true;
        self.wake = self.wake.map(|_| Instant::ZERO);
    }

    /// When the campaign next needs a poll (`None` once finished or stopped).
    pub(crate) fn poll_at(&self) -> Option<Instant> {
        self.wake
    }

    /// Makes progress at `now`: the experiment's transitions, or the stop sequence.
    pub(crate) fn poll<X: Experiment<Profile = K>, B: Board>(
        &mut self,
        x: &mut X,
        now: Instant,
        io: &mut B,
    ) -> Result<Wake, Fault> {
        let r = match x.end() {
            Some(End::Stopping(f)) => return self.finish_stop(x, now, io, f),
            Some(End::Stopped(f)) => {
                self.wake = None;
                return Err(f);
            }
            Some(End::Finished) => {
                self.wake = None;
                return Ok(Wake::Finished);
            }
            // Once the campaign end is queued only the draining is left: a stop changes nothing.
            None if self.stop_requested && !self.end_written => Err(Fault::OperatorStop),
            None => self.transitions(x, now, io),
        };
        match r {
            Ok(w) => {
                self.wake = match w {
                    Wake::At(t) => Some(t),
                    Wake::Finished => {
                        x.set_end(End::Finished);
                        None
                    }
                };
                Ok(w)
            }
            Err(f) => self.enter_stop(x, now, io, f),
        }
    }

    fn transitions<X: Experiment<Profile = K>, B: Board>(
        &mut self,
        x: &mut X,
        now: Instant,
        io: &mut B,
    ) -> Result<Wake, Fault> {
        io.io().outputs.check(now)?;
        for _ in 0..MAX_TRANSITIONS {
            if let Some(w) = x.advance(self, now, io)? {
                return Ok(w);
            }
        }
        Ok(Wake::At(now))
    }

    fn enter_stop<X: Experiment<Profile = K>, B: Board>(
        &mut self,
        x: &mut X,
        now: Instant,
        io: &mut B,
        fault: Fault,
    ) -> Result<Wake, Fault> {
        // Load first, every line, whatever happened.
        let _ = io.io().outputs.safe_state();
        if !matches!(fault, Fault::Sink(_)) {
            let rec = Record::Fault(FaultRecord {
                op: self.op,
                cycle: x.fault_cycle(self),
                time: now,
                fault: fault.kind(),
            });
            let reason = if fault == Fault::OperatorStop {
                EndReason::OperatorStop
            } else {
                EndReason::Fault
            };
            let end = self.end_record(now, reason, 1, x.cycles_done(self));
            // A full outbox (a busy sink) cannot take them: the fault is still reported by `poll`.
            let _ = self.outbox.push(&rec).and_then(|()| self.outbox.push(&end));
        }
        x.set_end(End::Stopping(fault));
        self.finish_stop(x, now, io, fault)
    }

    fn finish_stop<X: Experiment<Profile = K>, B: Board>(
        &mut self,
        x: &mut X,
        now: Instant,
        io: &mut B,
        fault: Fault,
    ) -> Result<Wake, Fault> {
        let io = io.io();
        if !io.outputs.state().is_safe() {
            let _ = io.outputs.safe_state();
        }
        let done = if matches!(fault, Fault::Sink(_)) {
            Ok(true)
        } else {
            self.outbox.drain(&mut io.sink)
        };
        match done {
            Ok(false) => {
                let t = now + x.timing().poll_interval;
                self.wake = Some(t);
                Ok(Wake::At(t))
            }
            _ => {
                x.set_end(End::Stopped(fault));
                self.wake = None;
                Err(fault)
            }
        }
    }

    fn end_record(&self, now: Instant, reason: EndReason, faults: u32, cycles: u32) -> Record {
        Record::CampaignEnd(CampaignEndRecord {
            ops: self.ops_done.min(u32::MAX as u64) as u32,
            cycles,
            faults,
            time: now,
            reason,
        })
    }

    /// The next operation is due at `start_at`: `Some(wake)` while it is not, else it is counted
    /// ([`Core::op`] moves on) and `None` is returned.
    pub(crate) fn begin_op(&mut self, now: Instant, start_at: Instant) -> Option<Wake> {
        if now < start_at {
            return Some(Wake::At(start_at));
        }
        self.op += 1;
        None
    }

    /// Recorder profile `key` is about to be used: true when it must be loaded first (the recorder
    /// holds another one, or none yet).
    pub(crate) fn use_profile(&mut self, key: K) -> bool {
        let load = self.loaded != Some(key);
        self.loaded = Some(key);
        load
    }

    /// Queues `record` for the sink.
    pub(crate) fn emit(&mut self, record: &Record) -> Result<(), Fault> {
        self.outbox.push(record)
    }

    /// Polls the operation's sequencer into the channel stores; a wait is cut short to the load
    /// on-time bound of the outputs.
    /// A bus-error retry of the sequencer is queued as a retry record of operation `op` in
    /// `cycle`.
    pub(crate) fn run_op<B: Board>(
        &mut self,
        seq: &mut Sequencer,
        now: Instant,
        io: &mut B,
        timing: &Timing,
        cycle: u32,
    ) -> Result<Step, Fault> {
        let io = io.io();
        let step = seq.poll(now, io, timing, &mut self.bufs);
        if let Some(r) = seq.take_retry() {
            let rec = Record::Retry(RetryRecord {
                op: self.op,
                cycle,
                time: r.at,
                fault: FaultKind::BusError,
                attempt: r.attempt,
                budget: r.budget,
            });
            // Log only: a full outbox (a busy sink) loses the note, never the measurement.
            let _ = self.outbox.push(&rec);
        }
        Ok(match step? {
            Step::Wait(t) => Step::Wait(io.outputs.load_deadline().map_or(t, |d| d.min(t))),
            done => done,
        })
    }

    /// Writes the pending records: `Ok(None)` once all are out, `Ok(Some(wake))` while the sink is
    /// busy.
    pub(crate) fn drain<B: Board>(
        &mut self,
        now: Instant,
        io: &mut B,
        timing: &Timing,
    ) -> Result<Option<Wake>, Fault> {
        if self.outbox.drain(&mut io.io().sink)? {
            Ok(None)
        } else {
            Ok(Some(Wake::At(now + timing.poll_interval)))
        }
    }

    /// The normal end, once every record is out: queues the completed campaign-end record
    /// (`Ok(None)`: drain it), then drives the outputs safe and returns `Wake::Finished` (upon
    /// which [`Core::poll`] ends the campaign).
    pub(crate) fn complete<B: Board>(
        &mut self,
        now: Instant,
        io: &mut B,
        cycles: u32,
    ) -> Result<Option<Wake>, Fault> {
        if !self.end_written {
            self.end_written = true;
            let end = self.end_record(now, EndReason::Completed, 0, cycles);
            self.outbox.push(&end)?;
            return Ok(None);
        }
        io.io().outputs.safe_state()?;
        Ok(Some(Wake::Finished))
    }

    /// Analyses the recorded make in the stores with `settings`/`acfg` and queues its operation
    /// record (operation [`Core::op`] of `cycle`); an analysis that fails becomes a zero-trace record,
    /// not a panic (settings and configs were validated at construction).
    ///
    /// Auto-ranging: when the record ended before the make did (still bouncing, arc beyond the
    /// record), `settings` gets the next longer timebase (up to `timing.max_sample_period`), the
    /// profile is loaded again before its next use and a [`TimebaseRecord`] says so.
    pub(crate) fn record_make(
        &mut self,
        now: Instant,
        outcome: &Outcome,
        cycle: u32,
        kind: OpKind,
        settings: &mut Settings,
        acfg: &AnalysisConfig,
    ) -> Result<MakeAnalysis, Fault> {
        self.recorded += 1;
        let analysis = analyse_make(settings, &self.bufs[0], &self.bufs[1], acfg)
            .unwrap_or_else(|_| MakeAnalysis::empty(OpStatus::ZeroTrace));
        let force_n = outcome.force_mn.map_or(f32::NAN, |mn| mn as f32 / 1000.0);
        let time = outcome.impact_at.unwrap_or(now);
        let header = OpHeader {
            op: self.op,
            cycle,
            kind,
            supply: acfg.supply,
            time,
            sample_period: settings.sample_period,
            force_n,
        };
        let rec = OperationRecord::from_analysis(header, &analysis);
        self.outbox.push(&Record::Operation(rec))?;
        if matches!(
            analysis.status,
            OpStatus::StillBouncing | OpStatus::ArcBeyondRecord
        ) {
            if let Some(wider) = widen_settings(settings, self.max_period) {
                let rec = Record::Timebase(TimebaseRecord {
                    op: self.op,
                    cycle,
                    kind,
                    status: analysis.status,
                    from: settings.sample_period,
                    to: wider.sample_period,
                });
                self.outbox.push(&rec)?;
                *settings = wider;
                self.loaded = None;
            }
        }
        Ok(analysis)
    }
}
