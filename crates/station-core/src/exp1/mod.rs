//! Experiment 1: d.c. contact-bounce cycles of mechanical (signal-circuit) and electrical
//! (load-circuit) make operations (thesis 3.5.1, 5.3).
//!
//! A campaign is `cycles` cycles; each cycle is `mechanical_per_cycle` recorded mechanical operations
//! followed by `electrical_per_cycle` recorded electrical ones (cycle mode 1 = 1:1, mode 2 = 5:5, any
//! N:M). Each recorded operation is preceded by `additional_ops` unrecorded operations on the same
//! circuit. Every operation runs the sequence of [`crate::operation`]; operations are
//! `cooldown` apart (from one power-off to the next lift). A recorded operation's two channel stores
//! are analysed ([`crate::analysis::analyse_make`]) with the mechanical or electrical analysis config
//! and emitted as an operation record; after the last operation of a cycle a cycle record with the
//! means and K, K1, K' follows.
//!
//! ```
//! use station_core::config::Exp1Config;
//! use station_core::exp1::{Exp1, Exp1Setup};
//! use station_core::recorder::{Channel, ChannelSettings, Settings, Slope};
//! use station_core::time::{Duration, Instant};
//! let profile = Settings {
//!     channels: [ChannelSettings { range_v: 20.0, offset_v: 0.0 }; 2],
//!     sample_period: Duration::from_micros(2),
//!     trigger_source: Channel::One,
//!     trigger_slope: Slope::Falling,
//!     trigger_level_v: 5.0,
//!     pretrigger_samples: 100,
//! };
//! let config = Exp1Config {
//!     cycles: 2, mechanical_per_cycle: 5, electrical_per_cycle: 5, additional_ops: 0,
//!     load_on: Duration::from_millis(130), cooldown: Duration::from_secs(90),
//! };
//! let exp = Exp1::new(Exp1Setup::new(config, profile, profile), Instant::ZERO)?;
//! assert_eq!(exp.ops_total(), 20);
//! assert_eq!(exp.poll_at(), Some(Instant::ZERO));
//! // The board's main loop: sleep until `exp.poll_at()`, then
//! // `match exp.poll(now, &mut io) { Ok(Wake::At(t)) => .., Ok(Wake::Finished) => .., Err(fault) => .. }`
//! # Ok::<(), station_core::station::ConfigError>(())
//! ```
//!
//! # Contract
//! - `poll` never blocks and does bounded work; `poll_at` tells when it next needs a poll.
//! - See [`crate::station`] for which outcomes stop the campaign. A stopping fault drives all outputs
//!   safe in the poll that detects it (or the first poll after [`Exp1::stop`]), then writes every
//!   pending record and the fault record before `poll` reports `Err(fault)`; later polls repeat it.
//! - The interlocks of [`crate::safety`] hold throughout.

use crate::analysis::{analyse_make, AnalysisConfig, CycleStats, MakeAnalysis};
use crate::config::Exp1Config;
use crate::hal::{ForceSensor, RecordSink};
use crate::operation::{Outcome, Plan, Sequencer, Step};
use crate::record::{
    CampaignEndRecord, CycleRecord, EndReason, FaultRecord, OpKind, OperationRecord, Record,
};
use crate::recorder::{Recorder, Settings, SAMPLES};
use crate::safety::Circuit;
use crate::station::{ConfigError, Fault, Io, Outbox, Timing, Wake};
use crate::time::Instant;
use embedded_hal::digital::{InputPin, OutputPin};

/// Everything Experiment 1 needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exp1Setup {
    /// The sequence.
    pub config: Exp1Config,
    /// Recorder profile of mechanical operations.
    pub mechanical: Settings,
    /// Recorder profile of electrical operations.
    pub electrical: Settings,
    /// Analysis of mechanical operations.
    pub mechanical_analysis: AnalysisConfig,
    /// Analysis of electrical operations.
    pub electrical_analysis: AnalysisConfig,
    /// Sequence timing and limits.
    pub timing: Timing,
    /// Read and check the static force before every operation.
    pub check_force: bool,
}

impl Exp1Setup {
    /// A setup with the default timing, signal/d.c. analysis configs and force checks.
    pub fn new(config: Exp1Config, mechanical: Settings, electrical: Settings) -> Self {
        Exp1Setup {
            config,
            mechanical,
            electrical,
            mechanical_analysis: AnalysisConfig::signal(),
            electrical_analysis: AnalysisConfig::dc(),
            timing: Timing::default(),
            check_force: true,
        }
    }
}

/// Where the campaign is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Position {
    /// Cycle, 1-based.
    pub cycle: u32,
    /// Recorded operation within the cycle, 0-based (mechanical first).
    pub slot: u16,
    /// Unrecorded operations done before this slot's recorded one.
    pub extra_done: u16,
}

#[derive(Clone, Debug)]
enum State {
    Idle { start_at: Instant },
    Running(Sequencer),
    Draining { then: Instant },
    Stopping(Fault),
    Stopped(Fault),
    Finished,
}

/// The Experiment 1 state machine.
pub struct Exp1 {
    setup: Exp1Setup,
    state: State,
    pos: Position,
    op: u32,
    ops_done: u64,
    recorded: u32,
    loaded: Option<OpKind>,
    stats: CycleStats,
    bufs: [[u8; SAMPLES]; 2],
    outbox: Outbox,
    stop_requested: bool,
    end_written: bool,
    last: Option<LastOp>,
    wake: Option<Instant>,
}

/// What the last completed operation was (for the host: traces, truth matching).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LastOp {
    /// Operation number (1-based, unrecorded ones counted).
    pub op: u32,
    /// Cycle.
    pub cycle: u32,
    /// Its kind.
    pub kind: OpKind,
    /// Whether it was recorded (the stores hold its traces).
    pub recorded: bool,
    /// Its times.
    pub outcome: Outcome,
}

impl core::fmt::Debug for Exp1 {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Exp1")
            .field("state", &self.state)
            .field("pos", &self.pos)
            .field("op", &self.op)
            .field("recorded", &self.recorded)
            .finish_non_exhaustive()
    }
}

impl Exp1 {
    /// A campaign that starts its first operation at `start`.
    pub fn new(setup: Exp1Setup, start: Instant) -> Result<Self, ConfigError> {
        setup.config.validate()?;
        setup.timing.validate()?;
        for a in [&setup.mechanical_analysis, &setup.electrical_analysis] {
            a.validate().map_err(|e| crate::config::InvalidField {
                field: e.field,
                expected: "usable",
            })?;
        }
        Ok(Exp1 {
            setup,
            state: State::Idle { start_at: start },
            pos: Position {
                cycle: 1,
                slot: 0,
                extra_done: 0,
            },
            op: 0,
            ops_done: 0,
            recorded: 0,
            loaded: None,
            stats: CycleStats::new(),
            bufs: [[crate::recorder::ZERO_CODE; SAMPLES]; 2],
            outbox: Outbox::new(),
            stop_requested: false,
            end_written: false,
            last: None,
            wake: Some(start),
        })
    }

    /// The setup.
    pub fn setup(&self) -> &Exp1Setup {
        &self.setup
    }

    /// Requests an operator stop: the next poll drives every output safe and stops the campaign.
    pub fn stop(&mut self) {
        self.stop_requested = true;
        self.wake = self.wake.map(|_| Instant::ZERO);
    }

    /// When the machine next needs a poll (`None` once finished or stopped).
    pub fn poll_at(&self) -> Option<Instant> {
        self.wake
    }

    /// The current (or last) operation number, 1-based; 0 before the first.
    pub fn op(&self) -> u32 {
        self.op
    }

    /// The current position.
    pub fn position(&self) -> Position {
        self.pos
    }

    /// Operations completed (recorded and unrecorded) and the campaign's total.
    pub fn progress(&self) -> (u64, u64) {
        (self.ops_done, self.ops_total())
    }

    /// Total operations of the campaign.
    pub fn ops_total(&self) -> u64 {
        let c = &self.setup.config;
        let per_cycle = (c.mechanical_per_cycle as u64 + c.electrical_per_cycle as u64)
            * (1 + c.additional_ops as u64);
        per_cycle * c.cycles as u64
    }

    /// Recorded operations so far.
    pub fn recorded(&self) -> u32 {
        self.recorded
    }

    /// The last completed operation.
    pub fn last_op(&self) -> Option<&LastOp> {
        self.last.as_ref()
    }

    /// The channel stores of the last recorded operation.
    pub fn stores(&self) -> &[[u8; SAMPLES]; 2] {
        &self.bufs
    }

    /// The fault that stopped the campaign, once stopped.
    pub fn fault(&self) -> Option<Fault> {
        match self.state {
            State::Stopping(f) | State::Stopped(f) => Some(f),
            _ => None,
        }
    }

    /// True once the campaign has completed normally.
    pub fn is_finished(&self) -> bool {
        matches!(self.state, State::Finished)
    }

    /// The kind of the operation at the current position.
    pub fn current_kind(&self) -> OpKind {
        if self.pos.slot < self.setup.config.mechanical_per_cycle {
            OpKind::Mechanical
        } else {
            OpKind::Electrical
        }
    }

    fn end_record(&self, now: Instant, reason: EndReason, faults: u32) -> Record {
        Record::CampaignEnd(CampaignEndRecord {
            ops: self.ops_done.min(u32::MAX as u64) as u32,
            cycles: self.pos.cycle.saturating_sub(1),
            faults,
            time: now,
            reason,
        })
    }

    fn slots(&self) -> u16 {
        self.setup.config.mechanical_per_cycle + self.setup.config.electrical_per_cycle
    }

    fn plan(&mut self) -> Plan {
        let kind = self.current_kind();
        let recorded = self.pos.extra_done >= self.setup.config.additional_ops;
        let (circuit, profile) = match kind {
            OpKind::Mechanical => (Circuit::Signal, self.setup.mechanical),
            _ => (Circuit::Load, self.setup.electrical),
        };
        let settings = if recorded {
            let load = self.loaded != Some(kind);
            self.loaded = Some(kind);
            Some((profile, load))
        } else {
            None
        };
        Plan::Make {
            circuit,
            settings,
            load_on: self.setup.config.load_on,
            check_force: self.setup.check_force,
        }
    }

    /// Makes progress at `now`.
    pub fn poll<S, L, C, P, K, R, F, W>(
        &mut self,
        now: Instant,
        io: &mut Io<S, L, C, P, K, R, F, W>,
    ) -> Result<Wake, Fault>
    where
        S: OutputPin,
        L: OutputPin,
        C: OutputPin,
        P: OutputPin,
        K: InputPin,
        R: Recorder,
        F: ForceSensor,
        W: RecordSink,
    {
        let r = match self.state {
            State::Stopping(f) => return self.finish_stop(now, io, f),
            State::Stopped(f) => {
                self.wake = None;
                return Err(f);
            }
            State::Finished => {
                self.wake = None;
                return Ok(Wake::Finished);
            }
            // Once the campaign end is queued only the draining is left: a stop changes nothing.
            _ if self.stop_requested && !self.end_written => Err(Fault::OperatorStop),
            _ => self.step(now, io),
        };
        match r {
            Ok(w) => {
                self.wake = match w {
                    Wake::At(t) => Some(t),
                    Wake::Finished => None,
                };
                Ok(w)
            }
            Err(f) => self.enter_stop(now, io, f),
        }
    }

    fn enter_stop<S, L, C, P, K, R, F, W>(
        &mut self,
        now: Instant,
        io: &mut Io<S, L, C, P, K, R, F, W>,
        fault: Fault,
    ) -> Result<Wake, Fault>
    where
        S: OutputPin,
        L: OutputPin,
        C: OutputPin,
        P: OutputPin,
        W: RecordSink,
    {
        // Load first, every line, whatever happened.
        let _ = io.outputs.safe_state();
        if !matches!(fault, Fault::Sink(_)) {
            let rec = Record::Fault(FaultRecord {
                op: self.op,
                cycle: self.pos.cycle,
                time: now,
                fault: fault.kind(),
            });
            let reason = if fault == Fault::OperatorStop {
                EndReason::OperatorStop
            } else {
                EndReason::Fault
            };
            let end = self.end_record(now, reason, 1);
            // A full outbox (a busy sink) cannot take them: the fault is still reported by `poll`.
            let _ = self.outbox.push(&rec).and_then(|()| self.outbox.push(&end));
        }
        self.state = State::Stopping(fault);
        self.finish_stop(now, io, fault)
    }

    fn finish_stop<S, L, C, P, K, R, F, W>(
        &mut self,
        now: Instant,
        io: &mut Io<S, L, C, P, K, R, F, W>,
        fault: Fault,
    ) -> Result<Wake, Fault>
    where
        S: OutputPin,
        L: OutputPin,
        C: OutputPin,
        P: OutputPin,
        W: RecordSink,
    {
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
                let t = now + self.setup.timing.poll_interval;
                self.wake = Some(t);
                Ok(Wake::At(t))
            }
            _ => {
                self.state = State::Stopped(fault);
                self.wake = None;
                Err(fault)
            }
        }
    }

    fn step<S, L, C, P, K, R, F, W>(
        &mut self,
        now: Instant,
        io: &mut Io<S, L, C, P, K, R, F, W>,
    ) -> Result<Wake, Fault>
    where
        S: OutputPin,
        L: OutputPin,
        C: OutputPin,
        P: OutputPin,
        K: InputPin,
        R: Recorder,
        F: ForceSensor,
        W: RecordSink,
    {
        io.outputs.check(now)?;
        for _ in 0..4 {
            match &mut self.state {
                State::Idle { start_at } => {
                    let start_at = *start_at;
                    if now < start_at {
                        return Ok(Wake::At(start_at));
                    }
                    self.op += 1;
                    let plan = self.plan();
                    self.state = State::Running(Sequencer::new(plan, now));
                }
                State::Running(seq) => {
                    match seq.poll(now, io, &self.setup.timing, &mut self.bufs)? {
                        Step::Wait(t) => {
                            let t = io.outputs.load_deadline().map_or(t, |d| d.min(t));
                            return Ok(Wake::At(t));
                        }
                        Step::Done(outcome) => {
                            let recorded = matches!(
                                seq.plan(),
                                Plan::Make {
                                    settings: Some(_),
                                    ..
                                }
                            );
                            self.complete(now, outcome, recorded)?;
                            let off = outcome.power_off_at.unwrap_or(now);
                            let then = (off + self.setup.config.cooldown).max(now);
                            self.state = State::Draining { then };
                        }
                    }
                }
                State::Draining { then } => {
                    let then = *then;
                    if !self.outbox.drain(&mut io.sink)? {
                        return Ok(Wake::At(now + self.setup.timing.poll_interval));
                    }
                    if self.pos.cycle > self.setup.config.cycles {
                        if !self.end_written {
                            self.end_written = true;
                            let end = self.end_record(now, EndReason::Completed, 0);
                            self.outbox.push(&end)?;
                            continue;
                        }
                        io.outputs.safe_state()?;
                        self.state = State::Finished;
                        return Ok(Wake::Finished);
                    }
                    self.state = State::Idle { start_at: then };
                }
                State::Stopping(_) | State::Stopped(_) | State::Finished => {
                    return Ok(Wake::At(now))
                }
            }
        }
        Ok(Wake::At(now))
    }

    /// Book-keeping of a completed operation: analysis and records of a recorded one, the position.
    fn complete(&mut self, now: Instant, outcome: Outcome, recorded: bool) -> Result<(), Fault> {
        let kind = self.current_kind();
        self.ops_done += 1;
        self.last = Some(LastOp {
            op: self.op,
            cycle: self.pos.cycle,
            kind,
            recorded,
            outcome,
        });
        if !recorded {
            self.pos.extra_done += 1;
            return Ok(());
        }
        self.recorded += 1;
        let (settings, acfg) = match kind {
            OpKind::Mechanical => (&self.setup.mechanical, &self.setup.mechanical_analysis),
            _ => (&self.setup.electrical, &self.setup.electrical_analysis),
        };
        let analysis: MakeAnalysis =
            match analyse_make(settings, &self.bufs[0], &self.bufs[1], acfg) {
                Ok(a) => a,
                // Settings and configs were validated at construction; a failure here still becomes a
                // record (zero trace) rather than a panic.
                Err(_) => MakeAnalysis::empty(crate::analysis::OpStatus::ZeroTrace),
            };
        match kind {
            OpKind::Mechanical => self.stats.push_mechanical(&analysis),
            _ => self.stats.push_electrical(&analysis),
        };
        let (op, cycle) = (self.op, self.pos.cycle);
        let force_n = outcome.force_mn.map_or(f32::NAN, |mn| mn as f32 / 1000.0);
        let time = outcome.impact_at.unwrap_or(now);
        let rec =
            OperationRecord::from_analysis(op, cycle, kind, acfg.supply, time, force_n, &analysis);
        self.outbox.push(&Record::Operation(rec))?;
        self.pos.extra_done = 0;
        self.pos.slot += 1;
        if self.pos.slot >= self.slots() {
            let means = self.stats.means();
            self.outbox
                .push(&Record::Cycle(CycleRecord::from_means(cycle, now, &means)))?;
            self.stats.reset();
            self.pos.slot = 0;
            self.pos.cycle += 1;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
