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
mod tests {
    extern crate std;
    use super::*;
    use crate::config::Exp1Config;
    use crate::record::OpStatus;
    use crate::testkit::{self, names, Ev, Inject};
    use crate::time::Duration;
    use std::vec::Vec;

    fn cfg(cycles: u32, n: u16, m: u16, extra: u16) -> Exp1Config {
        Exp1Config {
            cycles,
            mechanical_per_cycle: n,
            electrical_per_cycle: m,
            additional_ops: extra,
            load_on: Duration::from_millis(130),
            cooldown: Duration::from_secs(90),
        }
    }

    fn exp(c: Exp1Config) -> Exp1 {
        Exp1::new(
            Exp1Setup::new(c, testkit::mech_settings(), testkit::elec_settings()),
            Instant::ZERO,
        )
        .unwrap()
    }

    const MECH: &[&str] = &[
        "force",
        "settings",
        "lift",
        "open",
        "power_on",
        "arm",
        "release",
        "open",
        "closed",
        "power_off",
        "captured",
        "read1",
        "read2",
        "record",
    ];

    #[test]
    fn mode1_cycle_follows_appendix4_order() {
        let (mut io, w) = testkit::io(Inject::default());
        let mut e = exp(cfg(1, 1, 1, 0));
        assert_eq!(
            testkit::run(&mut e, &mut io, &w, 10_000, None),
            Ok(Wake::Finished)
        );
        let mut expected: Vec<&str> = MECH.to_vec();
        expected.extend_from_slice(&[
            "force",
            "settings",
            "lift",
            "open",
            "load_supply",
            "power_on",
            "arm",
            "release",
            "open",
            "closed",
            "power_off",
            "captured",
            "read1",
            "read2",
            "record",
            "record",
            "record",
            "power_off",
            "probe_off",
            "signal_supply",
            "release",
        ]);
        let world = w.borrow();
        assert_eq!(names(&world.log), expected);
        // Timing: load off 130 ms after the impact, next lift one cool-down after the power-off.
        let t = |pred: &dyn Fn(&Ev) -> bool, nth: usize| {
            world
                .log
                .iter()
                .filter(|(_, e)| pred(e))
                .nth(nth)
                .map(|(t, _)| *t)
                .unwrap()
        };
        let closed = t(&|e| *e == Ev::Contact(true), 0);
        let released = t(&|e| *e == Ev::Set(crate::safety::Line::Solenoid, false), 0);
        let off = t(&|e| *e == Ev::Set(crate::safety::Line::Load, false), 0);
        let next = t(&|e| *e == Ev::Force, 1);
        assert_eq!(closed - released, testkit::FALL);
        assert_eq!(off - closed, Duration::from_millis(130));
        assert_eq!(next - off, Duration::from_secs(90));
        let recs = world.records();
        assert_eq!(recs.len(), 4);
        match (&recs[0], &recs[1], &recs[2], &recs[3]) {
            (
                Record::Operation(m),
                Record::Operation(el),
                Record::Cycle(c),
                Record::CampaignEnd(end),
            ) => {
                assert_eq!(
                    (m.op, m.kind, m.status),
                    (1, OpKind::Mechanical, OpStatus::Ok)
                );
                assert_eq!(
                    (el.op, el.kind, el.status),
                    (2, OpKind::Electrical, OpStatus::Ok)
                );
                assert_eq!(m.intervals[0], Duration::from_micros(600));
                assert_eq!(m.intervals[1], Duration::from_micros(1000));
                assert_eq!(m.arc_energy_j, 0.0);
                assert!(el.arc_energy_j > 0.0);
                assert!((m.force_n - 1.4).abs() < 1e-3);
                assert_eq!(c.cycle, 1);
                assert_eq!(c.k_ns, Some(0));
                assert_eq!(
                    (end.ops, end.cycles, end.reason),
                    (2, 1, EndReason::Completed)
                );
            }
            other => panic!("unexpected records {other:?}"),
        }
    }

    #[test]
    fn mode2_five_and_five_with_cycle_records() {
        let (mut io, w) = testkit::io(Inject::default());
        let mut e = exp(cfg(2, 5, 5, 0));
        assert_eq!(
            testkit::run(&mut e, &mut io, &w, 100_000, None),
            Ok(Wake::Finished)
        );
        let world = w.borrow();
        let recs = world.records();
        let kinds: Vec<char> = recs
            .iter()
            .map(|r| match r {
                Record::Operation(o) if o.kind == OpKind::Mechanical => 'M',
                Record::Operation(_) => 'E',
                Record::Cycle(_) => 'C',
                Record::CampaignEnd(_) => 'X',
                _ => '?',
            })
            .collect();
        assert_eq!(
            kinds.iter().collect::<std::string::String>(),
            "MMMMMEEEEECMMMMMEEEEECX"
        );
        let ops: Vec<u32> = recs
            .iter()
            .filter_map(|r| {
                if let Record::Operation(o) = r {
                    Some(o.op)
                } else {
                    None
                }
            })
            .collect();
        assert_eq!(ops, (1..=20).collect::<Vec<_>>());
        // Settings are loaded only when the profile changes: 4 loads in two cycles.
        assert_eq!(
            world
                .log
                .iter()
                .filter(|(_, e)| matches!(e, Ev::LoadSettings(_)))
                .count(),
            4
        );
        // The change-over relay moves only when the load is off (checked in `run`), 3 times + final.
        let n = names(&world.log);
        assert_eq!(n.iter().filter(|s| **s == "load_supply").count(), 2);
        assert_eq!(e.progress(), (20, 20));
    }

    #[test]
    fn additional_ops_are_unrecorded_and_same_circuit() {
        let (mut io, w) = testkit::io(Inject::default());
        let mut e = exp(cfg(2, 3, 2, 1));
        assert_eq!(e.ops_total(), 20);
        assert_eq!(
            testkit::run(&mut e, &mut io, &w, 100_000, None),
            Ok(Wake::Finished)
        );
        let world = w.borrow();
        let ops: Vec<(u32, OpKind)> = world
            .records()
            .iter()
            .filter_map(|r| {
                if let Record::Operation(o) = r {
                    Some((o.op, o.kind))
                } else {
                    None
                }
            })
            .collect();
        let expect: Vec<(u32, OpKind)> = (1..=10)
            .map(|k| {
                (
                    2 * k,
                    if (k - 1) % 5 < 3 {
                        OpKind::Mechanical
                    } else {
                        OpKind::Electrical
                    },
                )
            })
            .collect();
        assert_eq!(ops, expect);
        // An unrecorded operation: no settings, no arming, no readout.
        let n = names(&world.log);
        assert_eq!(
            &n[..9],
            &[
                "force",
                "lift",
                "open",
                "power_on",
                "release",
                "open",
                "closed",
                "power_off",
                "force"
            ]
        );
        assert_eq!(world.log.iter().filter(|(_, e)| *e == Ev::Arm).count(), 10);
        assert_eq!(world.lifts, 20);
    }

    fn fault_case(inject: Inject) -> (Result<Wake, Fault>, Vec<Record>) {
        let (mut io, w) = testkit::io(inject);
        let mut e = exp(cfg(3, 1, 1, 0));
        let r = testkit::run(&mut e, &mut io, &w, 100_000, None);
        let recs = w.borrow().records();
        (r, recs)
    }

    fn last_fault(recs: &[Record]) -> crate::record::FaultKind {
        let n = recs.len();
        match (&recs[n - 2], &recs[n - 1]) {
            (Record::Fault(f), Record::CampaignEnd(end)) => {
                assert_ne!(end.reason, EndReason::Completed);
                f.fault
            }
            other => panic!("no fault + end record at the end: {other:?}"),
        }
    }

    #[test]
    fn weld_stops_with_fault_record() {
        let (r, recs) = fault_case(Inject {
            weld_at_lift: Some(3),
            ..Inject::default()
        });
        assert_eq!(r, Err(Fault::ContactDidNotOpen));
        assert_eq!(last_fault(&recs), crate::record::FaultKind::Weld);
        // The two operations before the weld are recorded.
        assert_eq!(
            recs.iter()
                .filter(|r| matches!(r, Record::Operation(_)))
                .count(),
            2
        );
    }

    #[test]
    fn stuck_arm_is_no_make() {
        let (r, recs) = fault_case(Inject {
            stuck_at_release: Some(2),
            ..Inject::default()
        });
        assert_eq!(r, Err(Fault::NoMake));
        assert_eq!(last_fault(&recs), crate::record::FaultKind::RelayFault);
    }

    #[test]
    fn silent_recorder_stops() {
        for at in [0, 3, 5, 9, 14] {
            let (r, recs) = fault_case(Inject {
                recorder_silent_at_call: Some(at),
                ..Inject::default()
            });
            assert!(
                matches!(
                    r,
                    Err(Fault::RecorderSilent) | Err(Fault::RecorderNotTriggered)
                ),
                "at call {at}: {r:?}"
            );
            assert_eq!(last_fault(&recs), crate::record::FaultKind::RecorderSilent);
        }
    }

    #[test]
    fn analysis_statuses_are_recorded_and_the_campaign_goes_on() {
        use crate::testkit::BadTrace;
        for (bad, kind, status) in [
            (BadTrace::Zero, OpKind::Mechanical, OpStatus::ZeroTrace),
            (
                BadTrace::NeverClosed,
                OpKind::Mechanical,
                OpStatus::NoImpact,
            ),
            (
                BadTrace::OpenAtEnd,
                OpKind::Mechanical,
                OpStatus::StillBouncing,
            ),
            (
                BadTrace::ArcAtEnd,
                OpKind::Electrical,
                OpStatus::ArcBeyondRecord,
            ),
        ] {
            // From the third recorded operation on (cycle 2) every make fails the check.
            let (mut io, w) = testkit::io(Inject {
                bad_trace: Some((3, bad)),
                ..Inject::default()
            });
            let mut e = exp(cfg(3, 1, 1, 0));
            assert_eq!(
                testkit::run(&mut e, &mut io, &w, 100_000, None),
                Ok(Wake::Finished),
                "{bad:?}"
            );
            let recs = w.borrow().records();
            let ops: Vec<(u32, OpKind, OpStatus)> = recs
                .iter()
                .filter_map(|r| {
                    if let Record::Operation(o) = r {
                        Some((o.op, o.kind, o.status))
                    } else {
                        None
                    }
                })
                .collect();
            assert_eq!(ops.len(), 6, "{bad:?}");
            assert!(
                ops[..2].iter().all(|o| o.2 == OpStatus::Ok),
                "{bad:?}: {ops:?}"
            );
            let hit = ops[2..].iter().find(|o| o.1 == kind).unwrap();
            assert_eq!(hit.2, status, "{bad:?}: {ops:?}");
            // Non-Ok operations are left out of the cycle means.
            let skipped: u16 = recs
                .iter()
                .filter_map(|r| {
                    if let Record::Cycle(c) = r {
                        Some(c.skipped)
                    } else {
                        None
                    }
                })
                .sum();
            assert!(skipped >= 1, "{bad:?}");
        }
    }

    #[test]
    fn a_late_poll_with_the_load_on_trips_the_on_time_interlock() {
        let (mut io, w) = testkit::io(Inject::default());
        let mut e = exp(cfg(2, 1, 1, 0));
        // Run until the load is on, then sleep through the bound (a stalled main loop).
        for _ in 0..1000 {
            let t = e.poll_at().unwrap();
            w.borrow_mut().now = t;
            e.poll(t, &mut io).unwrap();
            if w.borrow().out.load {
                break;
            }
        }
        let deadline = io.outputs.load_deadline().expect("load on");
        w.borrow_mut().now = deadline + Duration::from_secs(5);
        let r = e.poll(deadline + Duration::from_secs(5), &mut io);
        assert_eq!(
            r,
            Err(Fault::Interlock(
                crate::safety::SafetyError::LoadOnTimeExceeded
            ))
        );
        assert!(w.borrow().out.is_safe());
        assert_eq!(
            last_fault(&w.borrow().records()),
            crate::record::FaultKind::Interlock
        );
    }

    #[test]
    fn force_out_of_range_stops_before_lifting() {
        let (mut io, w) = testkit::io(Inject {
            force_n: Some(40.0),
            ..Inject::default()
        });
        let mut e = exp(cfg(3, 1, 1, 0));
        let r = testkit::run(&mut e, &mut io, &w, 1000, None);
        assert_eq!(
            r,
            Err(Fault::ForceOutOfRange {
                millinewtons: 40_000
            })
        );
        assert_eq!(w.borrow().lifts, 0);
        assert_eq!(
            last_fault(&w.borrow().records()),
            crate::record::FaultKind::ForceOutOfRange
        );
    }

    #[test]
    fn sink_failure_stops_without_fault_record() {
        let (r, recs) = fault_case(Inject {
            sink_error_at: Some(1),
            ..Inject::default()
        });
        assert_eq!(r, Err(Fault::Sink(crate::hal::ErrorKind::Full)));
        assert_eq!(recs.len(), 1);
    }

    #[test]
    fn pin_error_stops() {
        let (r, recs) = fault_case(Inject {
            pin_error_at_write: Some(4),
            ..Inject::default()
        });
        assert!(matches!(r, Err(Fault::Pin(_))), "{r:?}");
        assert_eq!(last_fault(&recs), crate::record::FaultKind::RelayFault);
    }

    #[test]
    fn operator_stop_with_load_on_is_safe_in_one_poll() {
        for stop_at in [1, 3, 5, 7, 9, 12, 20, 40, 60] {
            let (mut io, w) = testkit::io(Inject::default());
            let mut e = exp(cfg(3, 1, 1, 0));
            let r = testkit::run(&mut e, &mut io, &w, 100_000, Some(stop_at));
            assert_eq!(r, Err(Fault::OperatorStop), "stop at poll {stop_at}");
            assert_eq!(
                last_fault(&w.borrow().records()),
                crate::record::FaultKind::OperatorStop
            );
            // Later polls keep reporting the stop and touch nothing.
            let writes = w.borrow().pin_writes;
            assert_eq!(e.poll(Instant::MAX, &mut io), Err(Fault::OperatorStop));
            assert_eq!(w.borrow().pin_writes, writes);
            assert_eq!(e.poll_at(), None);
        }
    }
}

#[cfg(test)]
mod proptests {
    extern crate std;
    use super::*;
    use crate::config::Exp1Config;
    use crate::testkit::{self, Inject};
    use crate::time::Duration;
    use proptest::prelude::*;

    fn inject() -> impl Strategy<Value = Inject> {
        (
            proptest::option::of(1u32..8),
            proptest::option::of(1u32..8),
            proptest::option::of(0u32..60),
            proptest::option::of(0u32..60),
            proptest::option::of(0u32..12),
            proptest::option::weighted(0.2, prop_oneof![Just(0.05f32), Just(50.0f32)]),
            proptest::option::weighted(
                0.3,
                (
                    1u32..6,
                    prop_oneof![
                        Just(testkit::BadTrace::Zero),
                        Just(testkit::BadTrace::NeverClosed),
                        Just(testkit::BadTrace::OpenAtEnd),
                        Just(testkit::BadTrace::ArcAtEnd)
                    ],
                ),
            ),
        )
            .prop_map(
                |(weld, stuck, silent, pin, sink, force, bad_trace)| Inject {
                    sink_busy: sink.is_some_and(|k| k % 2 == 0) || weld.is_some_and(|k| k % 2 == 0),
                    weld_at_lift: weld,
                    stuck_at_release: stuck,
                    recorder_silent_at_call: silent,
                    pin_error_at_write: pin,
                    sink_error_at: sink,
                    force_n: force,
                    bad_trace,
                },
            )
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, .. ProptestConfig::default() })]

        /// Random faults and stops: the relays never move under load, a stopped machine has every
        /// output safe after the poll that stopped it (checked after every poll by `testkit::run`), the
        /// stop is named in a fault record followed by the campaign end (unless the sink itself
        /// failed), and every recorded operation's record reached the sink.
        #[test]
        fn faults_stop_safely_and_lose_no_record(inj in inject(), stop in proptest::option::of(0usize..400),
                                                 n in 1u16..4, m in 1u16..4, extra in 0u16..2) {
            let (mut io, w) = testkit::io(inj);
            let cfg = Exp1Config {
                cycles: 2, mechanical_per_cycle: n, electrical_per_cycle: m, additional_ops: extra,
                load_on: Duration::from_millis(130), cooldown: Duration::from_secs(90),
            };
            let mut e = Exp1::new(Exp1Setup::new(cfg, testkit::mech_settings(), testkit::elec_settings()), Instant::ZERO).unwrap();
            let r = testkit::run(&mut e, &mut io, &w, 1_000_000, stop);
            let recs = w.borrow().records();
            let ops = recs.iter().filter(|r| matches!(r, Record::Operation(_))).count() as u32;
            // A failed sink takes the records after it with it (the machine reports the first cause).
            let sink_failed = inj.sink_error_at.is_some_and(|k| recs.len() as u32 == k);
            match r {
                _ if sink_failed => prop_assert!(ops <= e.recorded()),
                Ok(Wake::Finished) => {
                    prop_assert_eq!(ops, e.recorded());
                    let last_is_completed_end =
                        matches!(recs.last(), Some(Record::CampaignEnd(c)) if c.reason == EndReason::Completed);
                    prop_assert!(last_is_completed_end);
                }
                Err(f) => {
                    prop_assert!(!matches!(f, Fault::Sink(_)));
                    prop_assert_eq!(ops, e.recorded());
                    let n = recs.len();
                    prop_assert!(n >= 2);
                    prop_assert!(matches!(recs[n - 2], Record::Fault(fr) if fr.fault == f.kind()), "{:?}", &recs[n - 2]);
                    prop_assert!(matches!(recs[n - 1], Record::CampaignEnd(c) if c.reason != EndReason::Completed));
                }
                Ok(Wake::At(_)) => prop_assert!(false, "run returned while running"),
            }
        }
    }
}

#[cfg(test)]
mod early_polls {
    extern crate std;
    use super::*;
    use crate::config::Exp1Config;
    use crate::testkit::{self, Inject};
    use crate::time::Duration;
    use proptest::prelude::*;
    use std::vec::Vec;

    fn run(extra_polls: &[u16]) -> (Vec<Record>, u32) {
        let (mut io, w) = testkit::io(Inject::default());
        let cfg = Exp1Config {
            cycles: 2,
            mechanical_per_cycle: 2,
            electrical_per_cycle: 1,
            additional_ops: 1,
            load_on: Duration::from_millis(130),
            cooldown: Duration::from_secs(1),
        };
        let setup = Exp1Setup::new(cfg, testkit::mech_settings(), testkit::elec_settings());
        let mut e = Exp1::new(setup, Instant::ZERO).unwrap();
        let mut k = 0;
        let mut now = Instant::ZERO;
        while let Some(at) = e.poll_at() {
            // Sometimes poll before the machine asked to be woken: a fraction of the way there.
            // Every other poll may be early; the one after it is on time, so time moves on.
            let frac = if k % 2 == 0 {
                extra_polls
                    .get(k / 2 % extra_polls.len().max(1))
                    .copied()
                    .unwrap_or(0)
            } else {
                0
            };
            k += 1;
            let t = if frac > 0 && at > now {
                now + Duration::from_nanos((at - now).as_nanos() / 1000 * frac as u64)
            } else {
                at
            };
            now = t.max(now);
            w.borrow_mut().now = now;
            match e.poll(now, &mut io) {
                Ok(Wake::At(_)) => {}
                Ok(Wake::Finished) => break,
                Err(f) => panic!("{f:?}"),
            }
            assert!(k < 1_000_000);
        }
        let recs = w.borrow().records();
        let violations = w.borrow().violations;
        (recs, violations)
    }

    fn without_times(recs: &[Record]) -> Vec<Record> {
        recs.iter()
            .map(|r| match *r {
                Record::Operation(mut o) => {
                    o.time = Instant::ZERO;
                    Record::Operation(o)
                }
                Record::Cycle(mut c) => {
                    c.time = Instant::ZERO;
                    Record::Cycle(c)
                }
                Record::CampaignEnd(mut c) => {
                    c.time = Instant::ZERO;
                    Record::CampaignEnd(c)
                }
                other => other,
            })
            .collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

        /// Polling before `poll_at` changes nothing but the instants things are noticed at.
        #[test]
        fn polling_early_is_harmless(fracs in proptest::collection::vec(0u16..1000, 1..20)) {
            let (base, v0) = run(&[]);
            let (early, v1) = run(&fracs);
            prop_assert_eq!((v0, v1), (0, 0));
            prop_assert_eq!(without_times(&base), without_times(&early));
        }
    }
}
