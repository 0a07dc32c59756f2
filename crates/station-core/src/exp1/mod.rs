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

use crate::analysis::{AnalysisConfig, CycleStats};
use crate::campaign::{Core, End, Experiment};
use crate::config::{Exp1Config, InvalidField};
use crate::operation::{Outcome, Plan, Sequencer, Step, SupplyCheck};
use crate::position::{CampaignId, CampaignPosition, ExperimentPosition, Session, Timebase};
use crate::record::{CycleRecord, OpKind, Record};
use crate::recorder::{Settings, SAMPLES};
use crate::safety::Circuit;
use crate::station::{Board, ConfigError, Fault, Timing, Wake};
use crate::time::Instant;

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
    /// The pre-make supply check of recorded mechanical operations (`None`: not checked).
    pub mechanical_check: Option<SupplyCheck>,
    /// The pre-make supply check of recorded electrical operations (`None`: not checked).
    pub electrical_check: Option<SupplyCheck>,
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
            mechanical_check: None,
            electrical_check: None,
        }
    }
}

/// Where the campaign is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct Position {
    /// Cycle, 1-based.
    pub cycle: u32,
    /// Recorded operation within the cycle, 0-based (mechanical first).
    pub slot: u16,
    /// Unrecorded operations done before this slot's recorded one.
    pub extra_done: u16,
}

// No heap in the firmware: the running operation's sequencer lives in the state itself (boxing
// it is not an option), and the machine is one value either way.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
enum State {
    Idle { start_at: Instant },
    Running(Sequencer),
    Draining { then: Instant },
    Ended(End),
}

/// The Experiment 1 state machine.
pub struct Exp1 {
    core: Core<OpKind>,
    m: Machine,
    id: CampaignId,
}

/// Experiment 1's own states, next to the shared [`Core`].
#[derive(Clone, Debug)]
struct Machine {
    setup: Exp1Setup,
    state: State,
    pos: Position,
    stats: CycleStats,
    last: Option<LastOp>,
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
            .field("state", &self.m.state)
            .field("pos", &self.m.pos)
            .field("op", &self.core.op)
            .field("recorded", &self.core.recorded)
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
            id: CampaignId::exp1(&setup),
            core: Core::new(start, setup.timing.max_sample_period),
            m: Machine {
                setup,
                state: State::Idle { start_at: start },
                pos: Position {
                    cycle: 1,
                    slot: 0,
                    extra_done: 0,
                },
                stats: CycleStats::new(),
                last: None,
            },
        })
    }

    /// A campaign that continues at `position` (a [`Exp1::checkpoint`] of the same campaign, e.g.
    /// loaded from flash after a power cut): its next operation starts at `start`. The recorder
    /// profiles are loaded again before their first use.
    ///
    /// Refuses (naming the field) a position of another campaign ([`CampaignId::exp1`] of `setup`)
    /// or experiment, or one whose counters do not fit the setup together.
    pub fn resume(
        setup: Exp1Setup,
        start: Instant,
        position: &CampaignPosition,
    ) -> Result<Self, ConfigError> {
        let mut exp = Exp1::new(setup, start)?;
        exp.restore(position, start)?;
        Ok(exp)
    }

    fn restore(&mut self, p: &CampaignPosition, start: Instant) -> Result<(), InvalidField> {
        let bad = |field| InvalidField {
            field,
            expected: "consistent with this campaign",
        };
        if p.campaign != self.id {
            return Err(bad("position.campaign"));
        }
        let ExperimentPosition::Exp1 {
            position,
            cycle_stats,
            mechanical,
            electrical,
        } = p.experiment
        else {
            return Err(bad("position.experiment"));
        };
        let c = self.m.setup.config;
        let slots = self.m.slots() as u64;
        let finished = position.cycle == c.cycles.saturating_add(1)
            && position.slot == 0
            && position.extra_done == 0;
        let running = (1..=c.cycles).contains(&position.cycle)
            && (position.slot as u64) < slots
            && position.extra_done <= c.additional_ops;
        if !(finished || running) {
            return Err(bad("position.position"));
        }
        let recorded = (position.cycle as u64 - 1) * slots + position.slot as u64;
        let ops = recorded * (1 + c.additional_ops as u64) + position.extra_done as u64;
        if p.ops_done != ops || p.recorded as u64 != recorded || u32::try_from(ops).is_err() {
            return Err(bad("position.ops_done"));
        }
        let max = self.m.setup.timing.max_sample_period;
        mechanical.apply(&mut self.m.setup.mechanical, max, "position.mechanical")?;
        electrical.apply(&mut self.m.setup.electrical, max, "position.electrical")?;
        self.core.op = ops as u32;
        self.core.ops_done = ops;
        self.core.recorded = p.recorded;
        self.m.pos = position;
        self.m.stats = cycle_stats;
        // A finished campaign only writes its campaign-end record.
        self.m.state = if finished {
            State::Draining { then: start }
        } else {
            State::Idle { start_at: start }
        };
        Ok(())
    }

    /// Where the campaign is, at an operation boundary (between operations, every record of the
    /// last one written, and once completed): what a board saves to resume after a power cut
    /// ([`crate::position::PositionStore`]). `None` while an operation runs and once stopped.
    pub fn checkpoint(&self) -> Option<CampaignPosition> {
        match self.m.state {
            State::Idle { .. } | State::Ended(End::Finished) => Some(CampaignPosition {
                campaign: self.id,
                ops_done: self.core.ops_done,
                recorded: self.core.recorded,
                experiment: ExperimentPosition::Exp1 {
                    position: self.m.pos,
                    cycle_stats: self.m.stats,
                    mechanical: Timebase::of(&self.m.setup.mechanical),
                    electrical: Timebase::of(&self.m.setup.electrical),
                },
            }),
            _ => None,
        }
    }

    /// The rest of the state, beside [`Exp1::checkpoint`] and [`Exp1::stores`], that continues
    /// this machine exactly ([`crate::position::session`]); `None` but between operations.
    pub fn session(&self) -> Option<Session> {
        let State::Idle { start_at } = self.m.state else {
            return None;
        };
        let (wake, loaded) = self.core.session_parts();
        Some(Session {
            start_at,
            wake,
            loaded: loaded.map(|k| k.code()),
        })
    }

    /// The machine at `position` with `session` and the last `stores`, exactly as it was when they
    /// were taken ([`Exp1::session`]); refuses what [`Exp1::resume`] refuses, a finished position
    /// and an unknown profile code.
    pub fn resume_session(
        setup: Exp1Setup,
        position: &CampaignPosition,
        session: &Session,
        stores: &[[u8; SAMPLES]; 2],
    ) -> Result<Self, ConfigError> {
        let mut exp = Exp1::resume(setup, session.start_at, position)?;
        let bad = |field| InvalidField {
            field,
            expected: "a session between operations",
        };
        if !matches!(exp.m.state, State::Idle { .. }) {
            return Err(bad("position.position").into());
        }
        let loaded = match session.loaded {
            None => None,
            Some(c) => match OpKind::from_code(c) {
                k @ (OpKind::Mechanical | OpKind::Electrical) => Some(k),
                _ => return Err(bad("session.loaded").into()),
            },
        };
        exp.core.restore_session(session.wake, loaded, stores);
        Ok(exp)
    }

    /// The identity of this campaign, as its positions carry it.
    pub fn campaign_id(&self) -> CampaignId {
        self.id
    }

    /// The setup.
    pub fn setup(&self) -> &Exp1Setup {
        &self.m.setup
    }

    /// Requests an operator stop: the next poll drives every output safe and stops the campaign.
    pub fn stop(&mut self) {
        self.core.stop()
    }

    /// When the machine next needs a poll (`None` once finished or stopped).
    pub fn poll_at(&self) -> Option<Instant> {
        self.core.poll_at()
    }

    /// The current (or last) operation number, 1-based; 0 before the first.
    pub fn op(&self) -> u32 {
        self.core.op
    }

    /// The current position.
    pub fn position(&self) -> Position {
        self.m.pos
    }

    /// Operations completed (recorded and unrecorded) and the campaign's total.
    pub fn progress(&self) -> (u64, u64) {
        (self.core.ops_done, self.ops_total())
    }

    /// Total operations of the campaign.
    pub fn ops_total(&self) -> u64 {
        let c = &self.m.setup.config;
        let per_cycle = (c.mechanical_per_cycle as u64 + c.electrical_per_cycle as u64)
            * (1 + c.additional_ops as u64);
        per_cycle * c.cycles as u64
    }

    /// Recorded operations so far.
    pub fn recorded(&self) -> u32 {
        self.core.recorded
    }

    /// The last completed operation.
    pub fn last_op(&self) -> Option<&LastOp> {
        self.m.last.as_ref()
    }

    /// The channel stores of the last recorded operation.
    pub fn stores(&self) -> &[[u8; SAMPLES]; 2] {
        &self.core.bufs
    }

    /// The fault that stopped the campaign, once stopped.
    pub fn fault(&self) -> Option<Fault> {
        self.m.end().and_then(End::fault)
    }

    /// True once the campaign has completed normally.
    pub fn is_finished(&self) -> bool {
        self.m.end() == Some(End::Finished)
    }

    /// The kind of the operation at the current position.
    pub fn current_kind(&self) -> OpKind {
        self.m.current_kind()
    }

    /// Makes progress at `now`.
    pub fn poll<B: Board>(&mut self, now: Instant, io: &mut B) -> Result<Wake, Fault> {
        self.core.poll(&mut self.m, now, io)
    }
}

impl Experiment for Machine {
    type Profile = OpKind;

    fn advance<B: Board>(
        &mut self,
        core: &mut Core<OpKind>,
        now: Instant,
        io: &mut B,
    ) -> Result<Option<Wake>, Fault> {
        match &mut self.state {
            State::Idle { start_at } => {
                if let Some(w) = core.begin_op(now, *start_at) {
                    return Ok(Some(w));
                }
                let plan = self.plan(core);
                self.state = State::Running(Sequencer::new(plan, now));
            }
            State::Running(seq) => {
                match core.run_op(seq, now, io, &self.setup.timing, self.pos.cycle)? {
                    Step::Wait(t) => return Ok(Some(Wake::At(t))),
                    Step::Done(outcome) => {
                        let recorded = seq.is_recorded_make();
                        self.complete(core, now, outcome, recorded)?;
                        let off = outcome.power_off_at.unwrap_or(now);
                        let then = (off + self.setup.config.cooldown).max(now);
                        self.state = State::Draining { then };
                    }
                }
            }
            State::Draining { then } => {
                let then = *then;
                if let Some(w) = core.drain(now, io, &self.setup.timing)? {
                    return Ok(Some(w));
                }
                if self.pos.cycle > self.setup.config.cycles {
                    return core.complete(now, io, self.cycles_done(core));
                }
                self.state = State::Idle { start_at: then };
            }
            // Not reached: `Core::poll` runs no transition once the campaign ends.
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

    fn timing(&self) -> &Timing {
        &self.setup.timing
    }

    fn fault_cycle(&self, _: &Core<OpKind>) -> u32 {
        self.pos.cycle
    }

    fn cycles_done(&self, _: &Core<OpKind>) -> u32 {
        self.pos.cycle.saturating_sub(1)
    }
}

impl Machine {
    fn current_kind(&self) -> OpKind {
        if self.pos.slot < self.setup.config.mechanical_per_cycle {
            OpKind::Mechanical
        } else {
            OpKind::Electrical
        }
    }

    fn slots(&self) -> u16 {
        self.setup.config.mechanical_per_cycle + self.setup.config.electrical_per_cycle
    }

    fn plan(&self, core: &mut Core<OpKind>) -> Plan {
        let kind = self.current_kind();
        let recorded = self.pos.extra_done >= self.setup.config.additional_ops;
        let (circuit, profile, supply_check) = match kind {
            OpKind::Mechanical => (
                Circuit::Signal,
                self.setup.mechanical,
                self.setup.mechanical_check,
            ),
            _ => (
                Circuit::Load,
                self.setup.electrical,
                self.setup.electrical_check,
            ),
        };
        let settings = if recorded {
            Some((profile, core.use_profile(kind)))
        } else {
            None
        };
        Plan::Make {
            circuit,
            settings,
            load_on: self.setup.config.load_on,
            check_force: self.setup.check_force,
            supply_check,
        }
    }

    /// Book-keeping of a completed operation: analysis and records of a recorded one, the position.
    fn complete(
        &mut self,
        core: &mut Core<OpKind>,
        now: Instant,
        outcome: Outcome,
        recorded: bool,
    ) -> Result<(), Fault> {
        let kind = self.current_kind();
        core.ops_done += 1;
        self.last = Some(LastOp {
            op: core.op,
            cycle: self.pos.cycle,
            kind,
            recorded,
            outcome,
        });
        if !recorded {
            self.pos.extra_done += 1;
            return Ok(());
        }
        let (settings, acfg) = match kind {
            OpKind::Mechanical => (&mut self.setup.mechanical, &self.setup.mechanical_analysis),
            _ => (&mut self.setup.electrical, &self.setup.electrical_analysis),
        };
        let cycle = self.pos.cycle;
        let analysis = core.record_make(now, &outcome, cycle, kind, settings, acfg)?;
        match kind {
            OpKind::Mechanical => self.stats.push_mechanical(&analysis),
            _ => self.stats.push_electrical(&analysis),
        };
        self.pos.extra_done = 0;
        self.pos.slot += 1;
        if self.pos.slot >= self.slots() {
            let means = self.stats.means();
            core.emit(&Record::Cycle(CycleRecord::from_means(cycle, now, &means)))?;
            self.stats.reset();
            self.pos.slot = 0;
            self.pos.cycle += 1;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
