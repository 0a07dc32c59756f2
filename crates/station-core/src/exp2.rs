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
//! Each make operation is one cycle of the endurance test (the config's `cycles` are make
//! operations): the cycle number of its records is the operation number.
//!
//! # Contract
//! [`Exp2`] is the [`Campaign`] of [`Endurance`]: its API and contract are the campaign's
//! ([`crate::campaign`]). A resistance measurement that gives no usable volt drop stops the campaign
//! ([`Fault::ResistanceFailed`]).

use crate::analysis::{volt_drop, AnalysisConfig};
use crate::board::Board;
use crate::campaign::Wake;
use crate::campaign::{Books, Campaign, End, Experiment, LastOp};
use crate::capture::{Settings, Stores};
use crate::config::ConfigError;
use crate::config::{Exp2Config, InvalidField};
use crate::fault::Fault;
use crate::limits::Limits;
use crate::operation::{Outcome, Plan, Sequencer, Step, SupplyCheck};
use crate::position::{CampaignId, CampaignPosition, ExperimentPosition, Timebase};
use crate::record::{OpKind, ResistanceRecord};
use crate::safety::CircuitSelection;
use crate::time::{Duration, Instant};
use crate::timing::Timing;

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
    /// The generator's state: `SplitMix64::new(g.state())` continues where `g` is.
    pub const fn state(&self) -> u64 {
        self.state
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
    /// Sequence timing and the station's own bounds (load on-time, force, retries).
    pub timing: Timing,
    /// The pass/fail limits judged on the records, and when they stop the campaign.
    pub limits: Limits,
    /// Read and check the static force before every operation.
    pub check_force: bool,
    /// Seed of the random delay.
    pub seed: u64,
    /// The pre-make supply check of the recorded makes (`None`: not checked).
    pub make_check: Option<SupplyCheck>,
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
            limits: Limits::NONE,
            check_force: true,
            seed,
            make_check: None,
        }
    }
}

/// The recorder profiles of Experiment 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    /// The recorded make operations.
    Make,
    /// The contact-resistance measurement.
    Resistance,
}

#[derive(Clone, Debug)]
enum State {
    Idle { start_at: Instant },
    Making(Sequencer),
    Measuring { seq: Sequencer, then: Instant },
    Draining { then: Instant, measure: bool },
    Ended(End),
}

/// An Experiment 2 campaign.
pub type Exp2 = Campaign<Endurance>;

/// Experiment 2's own states (a.c. make-only endurance), next to the shared [`Books`] in a
/// [`Campaign`].
#[derive(Clone, Debug)]
pub struct Endurance {
    setup: Exp2Setup,
    state: State,
    resistance_done: u32,
    rng: SplitMix64,
    last: Option<LastOp>,
}

impl Endurance {
    /// Resistance measurements so far.
    pub fn resistance_measurements(&self) -> u32 {
        self.resistance_done
    }
}

impl Experiment for Endurance {
    type Setup = Exp2Setup;
    type Profile = Profile;
    const BETWEEN_OPS_FIELD: &'static str = "position.ops_done";

    fn validate(setup: &Exp2Setup) -> Result<(), ConfigError> {
        setup.config.validate()?;
        setup.timing.validate()?;
        setup.limits.validate()?;
        for a in [&setup.make_analysis, &setup.resistance_analysis] {
            a.validate().map_err(|e| InvalidField {
                field: e.field,
                expected: "usable",
            })?;
        }
        Ok(())
    }

    #[inline(always)]
    fn start(setup: Exp2Setup, start: Instant) -> Self {
        Endurance {
            setup,
            state: State::Idle { start_at: start },
            resistance_done: 0,
            rng: SplitMix64::new(setup.seed),
            last: None,
        }
    }

    fn campaign_id(setup: &Exp2Setup) -> CampaignId {
        CampaignId::exp2(setup)
    }

    fn setup(&self) -> &Exp2Setup {
        &self.setup
    }

    fn restore(
        &mut self,
        books: &mut Books<Profile>,
        p: &CampaignPosition,
        start: Instant,
    ) -> Result<(), InvalidField> {
        let bad = |field| InvalidField {
            field,
            expected: "consistent with this campaign",
        };
        let ExperimentPosition::Exp2 {
            resistance_done,
            rng_state,
            make,
            resistance,
        } = p.experiment
        else {
            return Err(bad("position.experiment"));
        };
        let c = self.setup.config;
        let ops = p.ops_done;
        if ops > c.cycles as u64
            || p.recorded as u64 != ops / c.record_every as u64
            || resistance_done as u64 != ops / c.resistance_every as u64
        {
            return Err(bad("position.ops_done"));
        }
        let max = self.setup.timing.max_sample_period;
        make.apply(&mut self.setup.make, max, "position.make")?;
        resistance.apply(&mut self.setup.resistance, max, "position.resistance")?;
        books.op = ops as u32;
        books.ops_done = ops;
        books.recorded = p.recorded;
        self.resistance_done = resistance_done;
        self.rng = SplitMix64::new(rng_state);
        // A finished campaign only writes its campaign-end record.
        self.state = if ops == c.cycles as u64 {
            State::Draining {
                then: start,
                measure: false,
            }
        } else {
            State::Idle { start_at: start }
        };
        Ok(())
    }

    fn position(&self) -> ExperimentPosition {
        ExperimentPosition::Exp2 {
            resistance_done: self.resistance_done,
            rng_state: self.rng.state(),
            make: Timebase::of(&self.setup.make),
            resistance: Timebase::of(&self.setup.resistance),
        }
    }

    fn next_start(&self) -> Option<Instant> {
        match self.state {
            State::Idle { start_at } => Some(start_at),
            _ => None,
        }
    }

    fn profile_code(profile: Profile) -> u8 {
        match profile {
            Profile::Make => 0,
            Profile::Resistance => 1,
        }
    }

    fn profile_of_code(code: u8) -> Option<Profile> {
        match code {
            0 => Some(Profile::Make),
            1 => Some(Profile::Resistance),
            _ => None,
        }
    }

    fn ops_total(&self) -> u64 {
        self.setup.config.cycles as u64
    }

    /// One make operation is one cycle: the running operation's number or, between operations,
    /// the next one's.
    fn cycle(&self, books: &Books<Profile>) -> u32 {
        match self.state {
            State::Idle { .. } => books.op.saturating_add(1),
            _ => books.op,
        }
    }

    fn last_op(&self) -> Option<&LastOp> {
        self.last.as_ref()
    }

    fn running(&self) -> Option<&Sequencer> {
        match &self.state {
            State::Making(seq) => Some(seq),
            _ => None,
        }
    }

    fn advance<B: Board>(
        &mut self,
        books: &mut Books<Profile>,
        stores: &mut Stores,
        now: Instant,
        io: &mut B,
    ) -> Result<Option<Wake>, Fault> {
        let cfg = self.setup.config;
        match &mut self.state {
            State::Idle { start_at } => {
                if let Some(w) = books.begin_op(now, *start_at) {
                    return Ok(Some(w));
                }
                let recorded = books.op.is_multiple_of(cfg.record_every);
                let settings = if recorded {
                    Some(self.profile(books, Profile::Make))
                } else {
                    None
                };
                let plan = Plan::Make {
                    circuit: CircuitSelection::Load,
                    settings,
                    load_on: cfg.load_on,
                    check_force: self.setup.check_force,
                    supply_check: self.setup.make_check,
                };
                self.state = State::Making(Sequencer::new(plan, now));
            }
            State::Making(seq) => {
                match books.run_op(seq, stores, now, io, &self.setup.timing, books.op)? {
                    Step::Wait(t) => return Ok(Some(Wake::At(t))),
                    Step::Done(outcome) => {
                        let recorded = seq.is_recorded_make();
                        self.complete_make(books, stores, now, outcome, recorded)?;
                        let off = outcome.power_off_at.unwrap_or(now);
                        let delay = Duration::from_nanos(
                            self.rng
                                .below(cfg.max_random_delay.as_nanos().saturating_add(1)),
                        );
                        let then = (off + cfg.cooldown + delay).max(now);
                        let measure = books.op.is_multiple_of(cfg.resistance_every);
                        self.state = State::Draining { then, measure };
                    }
                }
            }
            State::Measuring { seq, then } => {
                let then = *then;
                match books.run_op(seq, stores, now, io, &self.setup.timing, books.op)? {
                    Step::Wait(t) => return Ok(Some(Wake::At(t))),
                    Step::Done(_) => {
                        self.complete_resistance(books, stores, now)?;
                        self.state = State::Draining {
                            then,
                            measure: false,
                        };
                    }
                }
            }
            State::Draining { then, measure } => {
                let (then, measure) = (*then, *measure);
                if let Some(w) = books.drain(now, io, &self.setup.timing)? {
                    return Ok(Some(w));
                }
                if measure {
                    let plan = Plan::Resistance {
                        settings: self.profile(books, Profile::Resistance),
                        after: CircuitSelection::Load,
                    };
                    self.state = State::Measuring {
                        seq: Sequencer::new(plan, now),
                        then,
                    };
                } else if books.ops_done >= cfg.cycles as u64 {
                    return books.complete(now, io, self.cycles_done(books));
                } else {
                    self.state = State::Idle { start_at: then };
                }
            }
            // Not reached: `Books::poll` runs no transition once the campaign ends.
            State::Ended(_) => return Ok(Some(Wake::At(now))),
        }
        Ok(None)
    }

    fn end(&self) -> Option<End> {
        match self.state {
            State::Ended(end) => Some(end),
            _ => None,
        }
    }

    fn set_end(&mut self, end: End) {
        self.state = State::Ended(end);
    }

    fn limits(&self) -> &Limits {
        &self.setup.limits
    }

    fn timing(&self) -> &Timing {
        &self.setup.timing
    }

    fn fault_cycle(&self, books: &Books<Profile>) -> u32 {
        books.op
    }

    fn cycles_done(&self, books: &Books<Profile>) -> u32 {
        books.ops_done.min(u32::MAX as u64) as u32
    }
}

impl Endurance {
    fn profile(&self, books: &mut Books<Profile>, p: Profile) -> (Settings, bool) {
        let load = books.use_profile(p);
        match p {
            Profile::Make => (self.setup.make, load),
            Profile::Resistance => (self.setup.resistance, load),
        }
    }

    fn complete_make(
        &mut self,
        books: &mut Books<Profile>,
        stores: &Stores,
        now: Instant,
        outcome: Outcome,
        recorded: bool,
    ) -> Result<(), Fault> {
        books.ops_done += 1;
        self.last = Some(LastOp {
            op: books.op,
            cycle: books.op,
            kind: OpKind::Electrical,
            recorded,
            outcome,
        });
        if !recorded {
            return Ok(());
        }
        let s = &mut self.setup;
        let op = books.op;
        books.record_make(
            stores,
            now,
            &outcome,
            op,
            OpKind::Electrical,
            &mut s.make,
            &s.make_analysis,
            |_| {},
        )
    }

    fn complete_resistance(
        &mut self,
        books: &mut Books<Profile>,
        stores: &Stores,
        now: Instant,
    ) -> Result<(), Fault> {
        self.resistance_done += 1;
        let s = &self.setup;
        let v = volt_drop(
            &s.resistance,
            &stores[0],
            &stores[1],
            &s.resistance_analysis,
        )
        .map_err(|_| Fault::ResistanceFailed)?;
        let rec = ResistanceRecord::from_volt_drop(books.op, books.op, now, &v);
        books.record_resistance(rec)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::record::Record;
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
    fn a_stop_limit_ends_the_campaign_after_its_record_with_a_fail_verdict() {
        use crate::limits::{Action, Limit, LimitKind, Limits, Verdict};
        let (mut io, w) = testkit::io(Inject::default());
        let mut setup = Exp2Setup::new(
            cfg(12, 3, 2),
            testkit::elec_settings(),
            testkit::resistance_settings(),
            1,
        );
        // The test world's contacts measure 0.31 mOhm: a 0.2 mOhm bound fails every measurement,
        // the third in a row ends the campaign.
        setup.limits = Limits::NONE.with(
            LimitKind::ResistanceMohm,
            Limit {
                max: 0.2,
                action: Action::Stop {
                    consecutive: 3,
                    total: 0,
                },
            },
        );
        let mut e = Exp2::new(setup, Instant::ZERO).unwrap();
        assert_eq!(
            testkit::run(&mut e, &mut io, &w, 100_000, None),
            Err(Fault::LimitReached(LimitKind::ResistanceMohm))
        );
        let recs = w.borrow().records();
        let n = recs.len();
        let flagged: Vec<u32> = recs
            .iter()
            .filter_map(|r| match r {
                Record::Resistance(r) if r.violations.contains(LimitKind::ResistanceMohm) => {
                    Some(r.op)
                }
                _ => None,
            })
            .collect();
        assert_eq!(flagged, [2, 4, 6]);
        assert!(matches!(recs[n - 4], Record::Resistance(r) if r.op == 6));
        match (&recs[n - 3], &recs[n - 2], &recs[n - 1]) {
            (Record::Fault(f), Record::Verdict(v), Record::CampaignEnd(end)) => {
                assert_eq!(f.fault, crate::record::FaultCode::LimitReached);
                assert_eq!(v.verdict, Verdict::Fail);
                assert_eq!(v.limit, Some(LimitKind::ResistanceMohm));
                assert_eq!(v.first_violation.map(|x| x.op), Some(2));
                assert_eq!(v.end_of_life.map(|x| (x.op, x.cycle)), Some((6, 6)));
                assert_eq!((v.ops, v.records_violating), (6, 3));
                assert_eq!(end.reason, crate::record::EndReason::LimitReached);
            }
            other => panic!("{other:?}"),
        }
        assert!(io.outputs.state().is_safe());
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
                Record::Verdict(v) => ('V', v.ops),
                Record::CampaignEnd(end) => ('X', end.ops),
                _ => ('?', 0),
            })
            .collect();
        assert_eq!(
            seq,
            [
                ('R', 2),
                ('O', 3),
                ('R', 4),
                ('O', 6),
                ('R', 6),
                ('V', 6),
                ('X', 6)
            ]
        );
        if let Record::Resistance(r) = &recs[0] {
            assert!((r.volt_drop_mv - 5.0).abs() < 0.05, "{r:?}");
            assert!((r.current_a - 16.0).abs() < 0.1, "{r:?}");
        }
        assert_eq!(world.lifts, 6);
        assert_eq!(e.experiment().resistance_measurements(), 3);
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

    /// One make operation is one cycle: while an operation runs (and its resistance measurement)
    /// the cycle is its number; between operations it is the next one's.
    #[test]
    fn cycle_is_the_running_or_next_operation() {
        let (mut io, w) = testkit::io(Inject::default());
        let mut e = exp(cfg(4, 2, 2), 5);
        assert_eq!(e.cycle(), 1);
        let mut seen = Vec::new();
        while let Some(t) = e.poll_at() {
            let now = t.max(w.borrow().now);
            w.borrow_mut().now = now;
            if e.poll(now, &mut io).is_err() {
                break;
            }
            let between = e.session().is_some();
            let expected = if between { e.op() + 1 } else { e.op() };
            assert_eq!(e.cycle(), expected, "between operations: {between}");
            seen.push((between, e.cycle()));
        }
        assert!(e.is_finished());
        assert!(seen.contains(&(false, 3)) && seen.contains(&(true, 4)));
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
            matches!(recs[recs.len() - 3], Record::Fault(f) if f.fault == crate::record::FaultCode::ResistanceFailed)
        );
    }
}

#[cfg(test)]
mod proptests {
    extern crate std;
    use super::*;
    use crate::record::{EndReason, Record};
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
                    prop_assert_eq!(e.experiment().resistance_measurements(), 2);
                }
                Err(f) => {
                    prop_assert!(matches!(recs[n - 3], Record::Fault(fr) if fr.fault == f.code()), "{:?}", &recs[n - 3]);
                    prop_assert!(matches!(recs[n - 2], Record::Verdict(v) if v.fault == Some(f.code())), "{:?}", &recs[n - 2]);
                    prop_assert!(matches!(recs[n - 1], Record::CampaignEnd(c) if c.reason != EndReason::Completed));
                }
                Ok(Wake::At(_)) => prop_assert!(false, "run returned while running"),
            }
        }
    }
}
