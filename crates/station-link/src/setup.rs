//! The firmware's setup of a campaign from a [`Start`]: the station plan
//! (`station_core::setup::plan`, covering every stop setting) and the experiment's setup, as one
//! function for every board, so the native runner and a remote board build the same machine.
//!
//! ```
//! use station_link::msg::{Experiment, Start, WireSupply};
//! use station_core::config::Exp1Config;
//! use station_core::time::Duration;
//! let start = Start {
//!     experiment: Experiment::Exp1(Exp1Config {
//!         cycles: 1, mechanical_per_cycle: 1, electrical_per_cycle: 1, additional_ops: 0,
//!         load_on: Duration::from_millis(130), cooldown: Duration::from_secs(90),
//!     }),
//!     stops_mm: heapless::Vec::from_slice(&[0.75]).unwrap(),
//!     force_n: 2.7,
//!     force_range_n: (1.35, 4.55),
//!     supply: WireSupply { ac: false, voltage_v: 24.0, current_a: 12.0, frequency_hz: 0.0 },
//!     seed: 1,
//!     measure: false,
//!     limits: Default::default(),
//! };
//! use station_link::setup::Machine;
//! // The machine with stores of its own; a board with little RAM passes `&mut` stores of a
//! // `static` instead.
//! let mut slot: Option<Machine> = None;
//! Machine::build_into(&mut slot, &start, [[0u8; 4096]; 2]).unwrap();
//! assert!(matches!(slot, Some(Machine::Exp1(ref e)) if e.progress() == (0, 2)));
//! ```
//!
//! # Contract
//! - A pure function of the [`Start`]: the same start gives the same machine on every target.

use crate::msg::{Experiment, Start};
use core::borrow::BorrowMut;
use station_core::campaign::Campaign;
use station_core::capture::Stores;
use station_core::config::ConfigError;
use station_core::exp1::{BounceCycles, Exp1Setup};
use station_core::exp2::{Endurance, Exp2Setup};
use station_core::setup::{PlanError, RigConstants, StationPlan, StationSettings, Supply};
use station_core::timing::Timing;
use station_time::Instant;

/// Why a machine could not be built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BuildError {
    /// No stop setting in the start.
    NoStops,
    /// The planner refused the settings.
    Plan(PlanError),
    /// The experiment refused its setup.
    Config(ConfigError),
}

impl core::fmt::Display for BuildError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            BuildError::NoStops => f.write_str("no stop setting"),
            BuildError::Plan(e) => write!(f, "{e}"),
            BuildError::Config(e) => write!(f, "{e}"),
        }
    }
}

impl BuildError {
    /// What was refused, as a static name (a board reports this without formatting numbers).
    pub fn what(&self) -> &'static str {
        match self {
            BuildError::NoStops => "stops_mm: no stop setting",
            BuildError::Plan(PlanError::OutOfRange { setting, .. }) => setting,
            BuildError::Plan(_) => "plan: the settings cannot be measured",
            BuildError::Config(e) => e.0.field,
        }
    }
}

/// The settings of the station at stop `stop_mm`.
pub fn station_settings(start: &Start, stop_mm: f32) -> StationSettings {
    let s = &start.supply;
    StationSettings {
        stop_mm,
        force_n: start.force_n,
        supply: if s.ac {
            Supply::ac(s.voltage_v, s.current_a, s.frequency_hz)
        } else {
            Supply::dc(s.voltage_v, s.current_a)
        },
        load_on: match start.experiment {
            Experiment::Exp1(c) => c.load_on,
            Experiment::Exp2(c) => c.load_on,
        },
    }
}

/// The plan of the station: with several stop settings, the plan of the one that needs the
/// longest records.
pub fn plan(start: &Start) -> Result<StationPlan, BuildError> {
    plan_stops(start, &start.stops_mm)
}

/// [`plan`] over these stop settings instead of the start's own (a host with a longer stop
/// schedule than a [`Start`] holds). Not inlined: the plans' temporaries are gone once it
/// returns.
#[inline(never)]
pub fn plan_stops(start: &Start, stops_mm: &[f32]) -> Result<StationPlan, BuildError> {
    let at = |h: f32| {
        station_core::setup::plan(&station_settings(start, h), &RigConstants::MCBRIDE_1986)
            .map_err(BuildError::Plan)
    };
    let (first, rest) = stops_mm.split_first().ok_or(BuildError::NoStops)?;
    let mut plan = at(*first)?;
    for &h in rest {
        plan.include(&at(h)?);
    }
    Ok(plan)
}

fn timing(start: &Start, plan: &StationPlan) -> Timing {
    Timing {
        force_min_n: start.force_range_n.0,
        force_max_n: start.force_range_n.1,
        make_timeout: plan.make_timeout,
        ..Timing::default()
    }
}

/// Experiment 1's setup at these stop settings (`None` for an Experiment 2 start).
pub fn exp1_setup(start: &Start, stops_mm: &[f32]) -> Result<Option<Exp1Setup>, BuildError> {
    match start.experiment {
        Experiment::Exp1(_) => Ok(exp1_of(start, &plan_stops(start, stops_mm)?)),
        Experiment::Exp2(_) => Ok(None),
    }
}

/// Experiment 2's setup at these stop settings (`None` for an Experiment 1 start).
pub fn exp2_setup(start: &Start, stops_mm: &[f32]) -> Result<Option<Exp2Setup>, BuildError> {
    match start.experiment {
        Experiment::Exp2(_) => Ok(exp2_of(start, &plan_stops(start, stops_mm)?)),
        Experiment::Exp1(_) => Ok(None),
    }
}

/// Experiment 1's setup of `start` with the station plan `p` (`None` for an Experiment 2
/// start). Not inlined (nor is [`exp2_of`]): a board builds it in a frame of its own, beside the
/// plan's.
#[inline(never)]
fn exp1_of(start: &Start, p: &StationPlan) -> Option<Exp1Setup> {
    let Experiment::Exp1(c) = start.experiment else {
        return None;
    };
    let mut setup = Exp1Setup::new(c, p.mechanical.settings, p.electrical.settings);
    setup.mechanical_analysis = p.mechanical.analysis;
    setup.electrical_analysis = p.electrical.analysis;
    setup.mechanical_check = p.mechanical.supply_check;
    setup.electrical_check = p.electrical.supply_check;
    setup.timing = timing(start, p);
    setup.limits = start.limits;
    Some(setup)
}

/// Experiment 2's setup of `start` with the station plan `p` (`None` for an Experiment 1
/// start).
#[inline(never)]
fn exp2_of(start: &Start, p: &StationPlan) -> Option<Exp2Setup> {
    let Experiment::Exp2(c) = start.experiment else {
        return None;
    };
    let mut setup = Exp2Setup::new(
        c,
        p.electrical.settings,
        p.resistance.settings,
        start.seed ^ 0x5EED_F1A5,
    );
    setup.make_analysis = p.electrical.analysis;
    setup.make_check = p.electrical.supply_check;
    setup.resistance_analysis = p.resistance.analysis;
    setup.timing = timing(start, p);
    setup.limits = start.limits;
    Some(setup)
}

/// One experiment's machine (the board holds one at a time), with its channel stores held in
/// `S`: its own ([`Stores`], the default: about 10 KiB in all) or borrowed (`&mut Stores`: a
/// board with little RAM keeps the stores in a `static`, so they never move, and the machine
/// beside them is about 2 KiB).
// The variants are the two machines themselves; a board holds exactly one.
#[allow(clippy::large_enum_variant)]
pub enum Machine<S = Stores> {
    /// Experiment 1.
    Exp1(Campaign<BounceCycles, S>),
    /// Experiment 2.
    Exp2(Campaign<Endurance, S>),
}

impl<S: BorrowMut<Stores>> Machine<S> {
    /// Builds the machine of `start`, started at time zero, into `slot` (a board's `static`),
    /// with `stores` as its channel stores; the constructor's temporaries (the machine without
    /// its stores, about 2 KiB) are in the frames of this call, gone before the first poll.
    pub fn build_into(
        slot: &mut Option<Machine<S>>,
        start: &Start,
        stores: S,
    ) -> Result<(), BuildError> {
        *slot = None;
        match start.experiment {
            Experiment::Exp1(_) => build_exp1(slot, start, stores),
            Experiment::Exp2(_) => build_exp2(slot, start, stores),
        }
    }
}

/// Experiment 1's machine of `start` into `slot`. Not inlined (nor is [`build_exp2`]): one
/// experiment's construction at a time is on the stack.
#[inline(never)]
fn build_exp1<S: BorrowMut<Stores>>(
    slot: &mut Option<Machine<S>>,
    start: &Start,
    stores: S,
) -> Result<(), BuildError> {
    let p = plan(start)?;
    let setup = exp1_of(start, &p).ok_or(BuildError::NoStops)?;
    Campaign::start_into(slot, Machine::Exp1, setup, Instant::ZERO, stores)
        .map_err(BuildError::Config)?;
    Ok(())
}

/// Experiment 2's machine of `start` into `slot`.
#[inline(never)]
fn build_exp2<S: BorrowMut<Stores>>(
    slot: &mut Option<Machine<S>>,
    start: &Start,
    stores: S,
) -> Result<(), BuildError> {
    let p = plan(start)?;
    let setup = exp2_of(start, &p).ok_or(BuildError::NoStops)?;
    Campaign::start_into(slot, Machine::Exp2, setup, Instant::ZERO, stores)
        .map_err(BuildError::Config)?;
    Ok(())
}
