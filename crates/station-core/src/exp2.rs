//! Experiment 2: a.c. make-only endurance with contact-resistance monitoring (thesis 3.5.3, 5.4).
//!
//! `cycles` make operations on the load circuit (the a.c. supply). One operation in `record_every`
//! (operation numbers divisible by it) is recorded and analysed with the a.c. analysis; every
//! `resistance_every` operations the contact resistance is measured with the arm resting: resistance
//! circuit (probe relay) selected with the load off, recorder armed with the resistance profile, the
//! 24 V d.c. pulse for `Timing::resistance_pulse`, load off, probe back, both channels read,
//! [`crate::analysis::volt_drop`] -> a resistance record.
//!
//! Before each operation the pause is `cooldown` plus a random delay in `[0, max_random_delay]`,
//! drawn from a small seeded generator in the firmware state (SplitMix64), so the impact falls at a
//! random phase of the mains wave and a seed gives the same campaign every time.
//!
//! ```
//! use station_core::exp2::SplitMix64;
//! let mut a = SplitMix64::new(7);
//! let mut b = SplitMix64::new(7);
//! assert_eq!(a.next_u64(), b.next_u64());
//! assert!(a.below(10) < 10);
//! ```
//!
//! # Contract
//! As [`crate::exp1`]: `poll` never blocks, does bounded work; faults and operator stop drive all
//! outputs safe in the poll that sees them, then the pending records, a fault record and a
//! campaign-end record are written before `poll` returns `Err(fault)`. A resistance measurement that
//! gives no usable volt drop stops the campaign ([`Fault::ResistanceFailed`]).

use crate::analysis::{analyse_make, volt_drop, AnalysisConfig, MakeAnalysis, OpStatus};
use crate::config::{Exp2Config, InvalidField};
use crate::hal::{ForceSensor, RecordSink};
use crate::operation::{Outcome, Plan, Sequencer, Step};
use crate::record::{
    CampaignEndRecord, EndReason, FaultRecord, OpKind, OperationRecord, Record, ResistanceRecord,
};
use crate::recorder::{Recorder, Settings, SAMPLES};
use crate::safety::Circuit;
use crate::station::{ConfigError, Fault, Io, Outbox, Timing, Wake};
use crate::time::{Duration, Instant};
use embedded_hal::digital::{InputPin, OutputPin};

/// A small deterministic generator (SplitMix64, Steele et al. 2014): 8 bytes of state, no tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator from `seed`.
    pub const fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `0..n` (0 when `n` is 0), by the widening multiply (bias below 2^-32 for n < 2^32).
    pub fn below(&mut self, n: u64) -> u64 {
        ((self.next_u64() as u128 * n as u128) >> 64) as u64
    }
}

/// Everything Experiment 2 needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exp2Setup {
    /// The sequence.
    pub config: Exp2Config,
    /// Recorder profile of the recorded make operations.
    pub make: Settings,
    /// Recorder profile of the resistance measurement.
    pub resistance: Settings,
    /// Analysis of the make operations.
    pub make_analysis: AnalysisConfig,
    /// Circuit constants and minimum current of the volt-drop analysis.
    pub resistance_analysis: AnalysisConfig,
    /// Sequence timing and limits.
    pub timing: Timing,
    /// Read and check the static force before every operation.
    pub check_force: bool,
    /// Seed of the random delay.
    pub seed: u64,
}

impl Exp2Setup {
    /// A setup with the default timing, the a.c. analysis and force checks.
    pub fn new(config: Exp2Config, make: Settings, resistance: Settings, seed: u64) -> Self {
        Exp2Setup {
            config,
            make,
            resistance,
            make_analysis: AnalysisConfig::ac(),
            resistance_analysis: AnalysisConfig::dc(),
            timing: Timing::default(),
            check_force: true,
            seed,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Profile {
    Make,
    Resistance,
}

#[derive(Clone, Debug)]
enum State {
    Idle { start_at: Instant },
    Making(Sequencer),
    Measuring { seq: Sequencer, then: Instant },
    Draining { then: Instant, measure: bool },
    Stopping(Fault),
    Stopped(Fault),
    Finished,
}

/// What the last completed make operation was.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LastOp {
    /// Operation number (1-based).
    pub op: u32,
    /// Whether it was recorded.
    pub recorded: bool,
    /// Its times.
    pub outcome: Outcome,
}

/// The Experiment 2 state machine.
pub struct Exp2 {
    setup: Exp2Setup,
    state: State,
    op: u32,
    ops_done: u64,
    recorded: u32,
    resistance_done: u32,
    loaded: Option<Profile>,
    rng: SplitMix64,
    bufs: [[u8; SAMPLES]; 2],
    outbox: Outbox,
    stop_requested: bool,
    end_written: bool,
    last: Option<LastOp>,
    wake: Option<Instant>,
}

impl core::fmt::Debug for Exp2 {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Exp2")
            .field("state", &self.state)
            .field("op", &self.op)
            .field("recorded", &self.recorded)
            .finish_non_exhaustive()
    }
}

impl Exp2 {
    /// A campaign that starts its first operation at `start`.
    pub fn new(setup: Exp2Setup, start: Instant) -> Result<Self, ConfigError> {
        setup.config.validate()?;
        setup.timing.validate()?;
        for a in [&setup.make_analysis, &setup.resistance_analysis] {
            a.validate().map_err(|e| InvalidField {
                field: e.field,
                expected: "usable",
            })?;
        }
        Ok(Exp2 {
            setup,
            state: State::Idle { start_at: start },
            op: 0,
            ops_done: 0,
            recorded: 0,
            resistance_done: 0,
            loaded: None,
            rng: SplitMix64::new(setup.seed),
            bufs: [[crate::recorder::ZERO_CODE; SAMPLES]; 2],
            outbox: Outbox::new(),
            stop_requested: false,
            end_written: false,
            last: None,
            wake: Some(start),
        })
    }

    /// The setup.
    pub fn setup(&self) -> &Exp2Setup {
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

    /// Operations completed and the campaign's total.
    pub fn progress(&self) -> (u64, u64) {
        (self.ops_done, self.setup.config.cycles as u64)
    }

    /// Recorded operations so far.
    pub fn recorded(&self) -> u32 {
        self.recorded
    }

    /// Resistance measurements so far.
    pub fn resistance_measurements(&self) -> u32 {
        self.resistance_done
    }

    /// The current (or last) operation number.
    pub fn op(&self) -> u32 {
        self.op
    }

    /// The last completed make operation.
    pub fn last_op(&self) -> Option<&LastOp> {
        self.last.as_ref()
    }

    /// The channel stores of the last recorded operation or resistance measurement.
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

    fn profile(&mut self, p: Profile) -> (Settings, bool) {
        let load = self.loaded != Some(p);
        self.loaded = Some(p);
        match p {
            Profile::Make => (self.setup.make, load),
            Profile::Resistance => (self.setup.resistance, load),
        }
    }

    fn end_record(&self, now: Instant, reason: EndReason, faults: u32) -> Record {
        Record::CampaignEnd(CampaignEndRecord {
            ops: self.ops_done.min(u32::MAX as u64) as u32,
            cycles: self.ops_done.min(u32::MAX as u64) as u32,
            faults,
            time: now,
            reason,
        })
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
            Err(f) => {
                let _ = io.outputs.safe_state();
                if !matches!(f, Fault::Sink(_)) {
                    let rec = Record::Fault(FaultRecord {
                        op: self.op,
                        cycle: self.op,
                        time: now,
                        fault: f.kind(),
                    });
                    let reason = if f == Fault::OperatorStop {
                        EndReason::OperatorStop
                    } else {
                        EndReason::Fault
                    };
                    let end = self.end_record(now, reason, 1);
                    let _ = self.outbox.push(&rec).and_then(|()| self.outbox.push(&end));
                }
                self.state = State::Stopping(f);
                self.finish_stop(now, io, f)
            }
        }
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
        let cfg = self.setup.config;
        for _ in 0..4 {
            match &mut self.state {
                State::Idle { start_at } => {
                    let start_at = *start_at;
                    if now < start_at {
                        return Ok(Wake::At(start_at));
                    }
                    self.op += 1;
                    let recorded = self.op % cfg.record_every == 0;
                    let settings = if recorded {
                        Some(self.profile(Profile::Make))
                    } else {
                        None
                    };
                    let plan = Plan::Make {
                        circuit: Circuit::Load,
                        settings,
                        load_on: cfg.load_on,
                        check_force: self.setup.check_force,
                    };
                    self.state = State::Making(Sequencer::new(plan, now));
                }
                State::Making(seq) => {
                    match seq.poll(now, io, &self.setup.timing, &mut self.bufs)? {
                        Step::Wait(t) => {
                            return Ok(Wake::At(io.outputs.load_deadline().map_or(t, |d| d.min(t))))
                        }
                        Step::Done(outcome) => {
                            let recorded = matches!(
                                seq.plan(),
                                Plan::Make {
                                    settings: Some(_),
                                    ..
                                }
                            );
                            self.complete_make(now, outcome, recorded)?;
                            let off = outcome.power_off_at.unwrap_or(now);
                            let delay = Duration::from_nanos(
                                self.rng
                                    .below(cfg.max_random_delay.as_nanos().saturating_add(1)),
                            );
                            let then = (off + cfg.cooldown + delay).max(now);
                            let measure = self.op % cfg.resistance_every == 0;
                            self.state = State::Draining { then, measure };
                        }
                    }
                }
                State::Measuring { seq, then } => {
                    let then = *then;
                    match seq.poll(now, io, &self.setup.timing, &mut self.bufs)? {
                        Step::Wait(t) => {
                            return Ok(Wake::At(io.outputs.load_deadline().map_or(t, |d| d.min(t))))
                        }
                        Step::Done(_) => {
                            self.complete_resistance(now)?;
                            self.state = State::Draining {
                                then,
                                measure: false,
                            };
                        }
                    }
                }
                State::Draining { then, measure } => {
                    let (then, measure) = (*then, *measure);
                    if !self.outbox.drain(&mut io.sink)? {
                        return Ok(Wake::At(now + self.setup.timing.poll_interval));
                    }
                    if measure {
                        let plan = Plan::Resistance {
                            settings: self.profile(Profile::Resistance),
                            after: Circuit::Load,
                        };
                        self.state = State::Measuring {
                            seq: Sequencer::new(plan, now),
                            then,
                        };
                    } else if self.ops_done >= cfg.cycles as u64 {
                        if !self.end_written {
                            self.end_written = true;
                            let end = self.end_record(now, EndReason::Completed, 0);
                            self.outbox.push(&end)?;
                            continue;
                        }
                        io.outputs.safe_state()?;
                        self.state = State::Finished;
                        return Ok(Wake::Finished);
                    } else {
                        self.state = State::Idle { start_at: then };
                    }
                }
                State::Stopping(_) | State::Stopped(_) | State::Finished => {
                    return Ok(Wake::At(now))
                }
            }
        }
        Ok(Wake::At(now))
    }

    fn complete_make(
        &mut self,
        now: Instant,
        outcome: Outcome,
        recorded: bool,
    ) -> Result<(), Fault> {
        self.ops_done += 1;
        self.last = Some(LastOp {
            op: self.op,
            recorded,
            outcome,
        });
        if !recorded {
            return Ok(());
        }
        self.recorded += 1;
        let acfg = &self.setup.make_analysis;
        let analysis: MakeAnalysis =
            analyse_make(&self.setup.make, &self.bufs[0], &self.bufs[1], acfg)
                .unwrap_or_else(|_| MakeAnalysis::empty(OpStatus::ZeroTrace));
        let force_n = outcome.force_mn.map_or(f32::NAN, |mn| mn as f32 / 1000.0);
        let time = outcome.impact_at.unwrap_or(now);
        let rec = OperationRecord::from_analysis(
            self.op,
            self.op,
            OpKind::Electrical,
            acfg.supply,
            time,
            force_n,
            &analysis,
        );
        self.outbox.push(&Record::Operation(rec))
    }

    fn complete_resistance(&mut self, now: Instant) -> Result<(), Fault> {
        self.resistance_done += 1;
        let v = volt_drop(
            &self.setup.resistance,
            &self.bufs[0],
            &self.bufs[1],
            &self.setup.resistance_analysis,
        )
        .map_err(|_| Fault::ResistanceFailed)?;
        let rec = ResistanceRecord::from_volt_drop(self.op, self.op, now, &v);
        self.outbox.push(&Record::Resistance(rec))
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::testkit::{self, names, Ev, Inject};
    use std::vec::Vec;

    fn cfg(cycles: u32, record_every: u32, resistance_every: u32) -> Exp2Config {
        Exp2Config {
            cycles,
            record_every,
            resistance_every,
            load_on: Duration::from_millis(130),
            cooldown: Duration::from_secs(2),
            max_random_delay: Duration::from_millis(20),
        }
    }

    fn exp(c: Exp2Config, seed: u64) -> Exp2 {
        Exp2::new(
            Exp2Setup::new(
                c,
                testkit::elec_settings(),
                testkit::resistance_settings(),
                seed,
            ),
            Instant::ZERO,
        )
        .unwrap()
    }

    #[test]
    fn one_in_n_recorded_and_resistance_every_m() {
        let (mut io, w) = testkit::io(Inject::default());
        let mut e = exp(cfg(6, 3, 2), 1);
        assert_eq!(
            testkit::run(&mut e, &mut io, &w, 100_000, None),
            Ok(Wake::Finished)
        );
        let world = w.borrow();
        let recs = world.records();
        let seq: Vec<(char, u32)> = recs
            .iter()
            .map(|r| match r {
                Record::Operation(o) => ('O', o.op),
                Record::Resistance(r) => ('R', r.op),
                Record::CampaignEnd(end) => ('X', end.ops),
                _ => ('?', 0),
            })
            .collect();
        assert_eq!(
            seq,
            [('R', 2), ('O', 3), ('R', 4), ('O', 6), ('R', 6), ('X', 6)]
        );
        if let Record::Resistance(r) = &recs[0] {
            assert!((r.volt_drop_mv - 5.0).abs() < 0.05, "{r:?}");
            assert!((r.current_a - 16.0).abs() < 0.1, "{r:?}");
        }
        assert_eq!(world.lifts, 6);
        assert_eq!(e.resistance_measurements(), 3);
        // Resistance measurement order (after operation 2): settings, probe with the load off, arm,
        // pulse, load off, probe back, readout.
        let n = names(&world.log);
        let first_probe = n.iter().position(|s| *s == "probe_on").unwrap();
        assert_eq!(
            &n[first_probe - 1..first_probe + 8],
            &[
                "settings",
                "probe_on",
                "arm",
                "power_on",
                "power_off",
                "probe_off",
                "captured",
                "read1",
                "read2"
            ]
        );
        // Pulse length.
        let on: Vec<Instant> = world
            .log
            .iter()
            .filter(|(_, e)| *e == Ev::Set(crate::safety::Line::Load, true))
            .map(|(t, _)| *t)
            .collect();
        let off: Vec<Instant> = world
            .log
            .iter()
            .filter(|(_, e)| *e == Ev::Set(crate::safety::Line::Load, false))
            .map(|(t, _)| *t)
            .collect();
        // Third load-on is the first resistance pulse (ops 1 and 2 came before).
        assert_eq!(off[2] - on[2], Duration::from_millis(100));
    }

    #[test]
    fn random_delay_is_seeded_and_bounded() {
        let starts = |seed| {
            let (mut io, w) = testkit::io(Inject::default());
            let mut e = exp(cfg(20, 50, 50), seed);
            assert_eq!(
                testkit::run(&mut e, &mut io, &w, 100_000, None),
                Ok(Wake::Finished)
            );
            let w = w.borrow();
            let lifts: Vec<Instant> = w
                .log
                .iter()
                .filter(|(_, e)| *e == Ev::Set(crate::safety::Line::Solenoid, true))
                .map(|(t, _)| *t)
                .collect();
            let offs: Vec<Instant> = w
                .log
                .iter()
                .filter(|(_, e)| *e == Ev::Set(crate::safety::Line::Load, false))
                .map(|(t, _)| *t)
                .collect();
            lifts
                .iter()
                .skip(1)
                .zip(offs.iter())
                .map(|(l, o)| *l - *o)
                .collect::<Vec<Duration>>()
        };
        let a = starts(11);
        assert_eq!(a, starts(11));
        assert_ne!(a, starts(12));
        for d in &a {
            assert!(
                *d >= Duration::from_secs(2) && *d <= Duration::from_millis(2_020),
                "{d}"
            );
        }
        // Not all the same: the phase is random.
        assert!(a.iter().any(|d| *d != a[0]));
    }

    #[test]
    fn stop_during_resistance_pulse_is_safe() {
        for stop_at in 0..60 {
            let (mut io, w) = testkit::io(Inject::default());
            let mut e = exp(cfg(4, 2, 1), 3);
            let r = testkit::run(&mut e, &mut io, &w, 100_000, Some(stop_at));
            assert_eq!(r, Err(Fault::OperatorStop));
        }
    }

    #[test]
    fn no_pulse_current_is_resistance_failed() {
        let (mut io, w) = testkit::io(Inject::default());
        let mut setup = Exp2Setup::new(
            cfg(4, 2, 1),
            testkit::elec_settings(),
            testkit::resistance_settings(),
            3,
        );
        setup.resistance_analysis.min_arc_current_a = 100.0;
        let mut e = Exp2::new(setup, Instant::ZERO).unwrap();
        assert_eq!(
            testkit::run(&mut e, &mut io, &w, 100_000, None),
            Err(Fault::ResistanceFailed)
        );
        let recs = w.borrow().records();
        assert!(
            matches!(recs[recs.len() - 2], Record::Fault(f) if f.fault == crate::record::FaultKind::ResistanceFailed)
        );
    }
}

#[cfg(test)]
mod proptests {
    extern crate std;
    use super::*;
    use crate::testkit::{self, Inject};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 150, .. ProptestConfig::default() })]

        /// As Experiment 1's property, through the resistance measurements (probe relay) too.
        #[test]
        fn faults_stop_safely_and_lose_no_record(
            weld in proptest::option::of(1u32..8),
            silent in proptest::option::of(0u32..80),
            pin in proptest::option::of(0u32..80),
            stop in proptest::option::of(0usize..500),
            seed in 0u64..100,
        ) {
            let inj = Inject { weld_at_lift: weld, recorder_silent_at_call: silent, pin_error_at_write: pin, sink_busy: seed % 2 == 0, ..Inject::default() };
            let (mut io, w) = testkit::io(inj);
            let cfg = Exp2Config {
                cycles: 8, record_every: 2, resistance_every: 3,
                load_on: Duration::from_millis(130), cooldown: Duration::from_secs(2),
                max_random_delay: Duration::from_millis(20),
            };
            let setup = Exp2Setup::new(cfg, testkit::elec_settings(), testkit::resistance_settings(), seed);
            let mut e = Exp2::new(setup, Instant::ZERO).unwrap();
            let r = testkit::run(&mut e, &mut io, &w, 1_000_000, stop);
            let recs = w.borrow().records();
            let ops = recs.iter().filter(|r| matches!(r, Record::Operation(_))).count() as u32;
            prop_assert_eq!(ops, e.recorded());
            let n = recs.len();
            match r {
                Ok(Wake::Finished) => {
                    prop_assert!(matches!(recs[n - 1], Record::CampaignEnd(c) if c.reason == EndReason::Completed));
                    prop_assert_eq!(e.resistance_measurements(), 2);
                }
                Err(f) => {
                    prop_assert!(matches!(recs[n - 2], Record::Fault(fr) if fr.fault == f.kind()), "{:?}", &recs[n - 2]);
                    prop_assert!(matches!(recs[n - 1], Record::CampaignEnd(c) if c.reason != EndReason::Completed));
                }
                Ok(Wake::At(_)) => prop_assert!(false, "run returned while running"),
            }
        }
    }
}
