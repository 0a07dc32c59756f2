//! The state both experiments share ([`Shared`]): operation counters, the record outbox, the
//! recorder profile last loaded, operator stop, the fault path (safe state, fault and campaign-end
//! records, draining) and the normal end (campaign-end record, safe state, finished); and
//! [`Procedure`], what an experiment adds to it.
//!
//! An experiment ([`crate::exp1::BounceCycles`], [`crate::exp2::Endurance`]) keeps its own states
//! and implements [`Procedure`]: one transition of those states per call. [`Shared::poll`] runs the
//! experiment's transitions and turns any fault into the stop sequence, the same way for both;
//! [`super::Campaign`] holds the two side by side, with the channel stores, which it lends to each
//! poll (a recorded operation reads its traces into them, the analysis reads them).
//!
//! # Contract
//! - [`Shared::poll`] makes at most [`MAX_TRANSITIONS`] experiment transitions per call, after the
//!   interlock check of the outputs.
//! - A fault (or a requested stop before the campaign-end record is queued) drives every output safe
//!   in that poll, queues a fault record and a campaign-end record (not for a sink failure, and not
//!   when the outbox is full), then drains the outbox on this and later polls; `poll` returns
//!   `Err(fault)` once drained (at once for a sink failure) and on every poll after that.
//! - A normal end queues the verdict and the completed campaign-end record, drains them, drives the
//!   outputs safe and returns `Wake::Finished` (then on every later poll). A stop queues the fault
//!   record, the verdict and the campaign-end record in that order.
//! - Every operation and resistance record is judged against the campaign's limits before it is
//!   queued ([`crate::limits::Judge`]); a stop limit reached stops the campaign with
//!   [`Fault::LimitReached`] right after that record.

use crate::analysis::{analyse_make, AnalysisConfig, MakeAnalysis, OpStatus};
use crate::board::Board;
use crate::campaign::Wake;
use crate::capture::{Settings, Stores};
use crate::fault::Fault;
use crate::limits::{Judge, Limits, Verdict};
use crate::operation::{Idle, Outcome, Sequencer, Step};
use crate::outbox::Outbox;
use crate::record::{
    CampaignEndRecord, EndReason, FaultCode, FaultRecord, OpHeader, OpKind, OperationRecord,
    Record, ResistanceRecord, RetryRecord, TimebaseRecord, VerdictRecord,
};
use crate::setup::widen_settings;
use crate::time::{Duration, Instant};
use crate::timing::Timing;

mod procedure;
pub use procedure::Procedure;

/// Most experiment transitions one poll makes.
pub const MAX_TRANSITIONS: usize = 4;

/// How a campaign ends. An experiment keeps it as one variant of its own state enum (it replaces
/// the running states), so it costs no space beside them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// Stopped by a fault: outputs safe, draining the pending records.
    Stopping(Fault),
    /// Stopped, every record written (or the sink failed).
    Stopped(Fault),
    /// Completed normally.
    Finished,
}

impl End {
    /// The fault that stopped the campaign.
    pub fn fault(self) -> Option<Fault> {
        match self {
            End::Stopping(f) | End::Stopped(f) => Some(f),
            End::Finished => None,
        }
    }
}

/// The campaign state both experiments share (see the module docs); only this crate's experiments
/// change it.
#[derive(Clone, Debug)]
pub struct Shared<K> {
    /// The current (or last) operation number, 1-based; 0 before the first.
    pub(crate) op: u32,
    /// Operations completed.
    pub(crate) ops_done: u64,
    /// Recorded operations so far.
    pub(crate) recorded: u32,
    outbox: Outbox,
    loaded: Option<K>,
    stop_requested: bool,
    end_written: bool,
    wake: Option<Instant>,
    /// Longest sample period the auto-ranging widens to.
    max_period: Duration,
    /// Judges the records against the campaign's limits.
    pub(crate) judge: Judge,
}

impl<K: Copy + PartialEq> Shared<K> {
    /// A campaign that first needs a poll at `start`.
    #[inline(always)]
    pub(crate) fn new(start: Instant, max_period: Duration, limits: Limits) -> Self {
        Shared {
            op: 0,
            ops_done: 0,
            recorded: 0,
            outbox: Outbox::new(),
            loaded: None,
            stop_requested: false,
            end_written: false,
            wake: Some(start),
            max_period,
            judge: Judge::new(limits),
        }
    }

    /// The wake and loaded profile, for a [`crate::position::Session`].
    pub(crate) fn session_parts(&self) -> (Option<Instant>, Option<K>) {
        (self.wake, self.loaded)
    }

    /// Restores what [`Shared::session_parts`] took.
    pub(crate) fn restore_session(&mut self, wake: Option<Instant>, loaded: Option<K>) {
        self.wake = wake;
        self.loaded = loaded;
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

    /// The campaign's idle wait (see [`super::Campaign::idle`]): the running operation's
    /// [`Sequencer::idle`], ending no later than the load's deadline (`load_deadline`, which a
    /// poll enforces); `None` with a stop requested, records still to write or the campaign ended.
    pub(crate) fn idle<X: Procedure<Profile = K>>(
        &self,
        x: &X,
        load_deadline: Option<Instant>,
    ) -> Option<Idle> {
        if self.stop_requested || !self.outbox.is_empty() || x.end().is_some() {
            return None;
        }
        let idle = x.running()?.idle()?;
        Some(load_deadline.map_or(idle, |d| idle.min(d)))
    }

    /// Makes progress at `now`: the experiment's transitions (into the channel stores `stores`),
    /// or the stop sequence.
    pub(crate) fn poll<X: Procedure<Profile = K>, B: Board>(
        &mut self,
        x: &mut X,
        stores: &mut Stores,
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
            None if self.stop_requested && !self.end_written => Err(Fault::OperatorStop),
            // Once the campaign end is queued only the draining is left: the campaign completed,
            // and the stop drives every output safe at once while its last records go out.
            None if self.stop_requested => {
                let _ = io.io().outputs.safe_state();
                self.transitions(x, stores, now, io)
            }
            None => self.transitions(x, stores, now, io),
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

    fn transitions<X: Procedure<Profile = K>, B: Board>(
        &mut self,
        x: &mut X,
        stores: &mut Stores,
        now: Instant,
        io: &mut B,
    ) -> Result<Wake, Fault> {
        io.io().outputs.check(now)?;
        for _ in 0..MAX_TRANSITIONS {
            if let Some(w) = x.advance(self, stores, now, io)? {
                return Ok(w);
            }
        }
        Ok(Wake::At(now))
    }

    fn enter_stop<X: Procedure<Profile = K>, B: Board>(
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
                fault: fault.code(),
            });
            let reason = match fault {
                Fault::OperatorStop => EndReason::OperatorStop,
                Fault::LimitReached(_) => EndReason::LimitReached,
                _ => EndReason::Fault,
            };
            let verdict = Record::Verdict(self.verdict(Some(fault)));
            let end = self.end_record(now, reason, 1, x.cycles_done(self));
            // A full outbox (a busy sink) cannot take them: the fault is still reported by `poll`.
            let _ = self
                .outbox
                .push(&rec)
                .and_then(|()| self.outbox.push(&verdict))
                .and_then(|()| self.outbox.push(&end));
        }
        x.set_end(End::Stopping(fault));
        self.finish_stop(x, now, io, fault)
    }

    fn finish_stop<X: Procedure<Profile = K>, B: Board>(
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

    /// The verdict of a campaign that completed (`None`) or was stopped by `fault`: a stop limit
    /// reached or welded contacts fail the switch; any other stop leaves it untested to the end.
    fn verdict(&self, fault: Option<Fault>) -> VerdictRecord {
        let state = self.judge.state();
        let (verdict, limit) = match fault {
            None => (Verdict::Pass, None),
            Some(Fault::LimitReached(kind)) => (Verdict::Fail, Some(kind)),
            Some(Fault::ContactDidNotOpen) => (Verdict::Fail, None),
            Some(_) => (Verdict::Incomplete, None),
        };
        VerdictRecord {
            verdict,
            limit,
            fault: fault.map(|f| f.code()),
            ops: self.ops_u32(),
            first_violation: state.first_violation,
            end_of_life: state.end_of_life,
            records_violating: state.records_violating,
        }
    }

    /// Operations done, as the verdict and campaign-end records count them.
    fn ops_u32(&self) -> u32 {
        self.ops_done.min(u32::MAX as u64) as u32
    }

    fn end_record(&self, now: Instant, reason: EndReason, faults: u32, cycles: u32) -> Record {
        Record::CampaignEnd(CampaignEndRecord {
            ops: self.ops_u32(),
            cycles,
            faults,
            time: now,
            reason,
        })
    }

    /// The next operation is due at `start_at`: `Some(wake)` while it is not, else it is counted
    /// ([`Shared::op`] moves on) and `None` is returned.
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

    /// The recorder no longer holds the profile last loaded (a profile's settings changed, or
    /// another was loaded in its place): the next use loads it.
    pub(crate) fn profile_changed(&mut self) {
        self.loaded = None;
    }

    /// Queues `record` for the sink.
    pub(crate) fn emit(&mut self, record: &Record) -> Result<(), Fault> {
        self.outbox.push(record)
    }

    /// Polls the operation's sequencer into the channel stores `stores`; a wait is cut short to
    /// the load on-time bound of the outputs.
    /// A bus-error retry of the sequencer is queued as a retry record of operation `op` in
    /// `cycle`.
    pub(crate) fn run_op<B: Board>(
        &mut self,
        seq: &mut Sequencer,
        stores: &mut Stores,
        now: Instant,
        io: &mut B,
        timing: &Timing,
        cycle: u32,
    ) -> Result<Step, Fault> {
        let io = io.io();
        let step = seq.poll(now, io, timing, stores);
        if let Some(r) = seq.take_retry() {
            let rec = Record::Retry(RetryRecord {
                op: self.op,
                cycle,
                time: r.at,
                fault: FaultCode::BusError,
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
    /// which [`Shared::poll`] ends the campaign).
    pub(crate) fn complete<B: Board>(
        &mut self,
        now: Instant,
        io: &mut B,
        cycles: u32,
    ) -> Result<Option<Wake>, Fault> {
        if !self.end_written {
            self.end_written = true;
            let verdict = Record::Verdict(self.verdict(None));
            let end = self.end_record(now, EndReason::Completed, 0, cycles);
            self.outbox.push(&verdict)?;
            self.outbox.push(&end)?;
            return Ok(None);
        }
        io.io().outputs.safe_state()?;
        Ok(Some(Wake::Finished))
    }

    /// Analyses the recorded make in `stores` with `settings`/`acfg` and queues its operation
    /// record (operation [`Shared::op`] of `cycle`); an analysis that fails becomes a zero-trace record,
    /// not a panic (settings and configs were validated at construction).
    ///
    /// Auto-ranging: when the record ended before the make did (still bouncing, arc beyond the
    /// record), `settings` gets the next longer timebase (up to `timing.max_sample_period`), the
    /// profile is loaded again before its next use and a [`TimebaseRecord`] says so.
    ///
    /// `use_analysis` sees the analysis once the records are queued and no stop limit was reached
    /// (a callback, not a return value: the analysis is not copied out through the frames of a
    /// board's stack).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn record_make(
        &mut self,
        stores: &Stores,
        now: Instant,
        outcome: &Outcome,
        cycle: u32,
        kind: OpKind,
        settings: &mut Settings,
        acfg: &AnalysisConfig,
        use_analysis: impl FnOnce(&MakeAnalysis),
    ) -> Result<(), Fault> {
        self.recorded += 1;
        let analysis = analyse_make(settings, &stores[0], &stores[1], acfg)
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
        let mut rec = OperationRecord::from_analysis(header, &analysis);
        let judged = self.judge.operation(&rec);
        rec.violations = judged.violations;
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
        match judged.stop {
            Some(kind) => Err(Fault::LimitReached(kind)),
            None => {
                use_analysis(&analysis);
                Ok(())
            }
        }
    }

    /// Judges a resistance measurement against the limits and queues its record; a stop limit
    /// reached stops the campaign after it.
    pub(crate) fn record_resistance(&mut self, mut rec: ResistanceRecord) -> Result<(), Fault> {
        let judged = self.judge.resistance(&rec);
        rec.violations = judged.violations;
        self.outbox.push(&Record::Resistance(rec))?;
        match judged.stop {
            Some(kind) => Err(Fault::LimitReached(kind)),
            None => Ok(()),
        }
    }
}
