//! The firmware's machine for a [`CampaignSpec`]: the station plan ([`CampaignSpec::plan`],
//! covering every stop setting), the experiment's setup with the firmware's own policy (the
//! accepted force range, [`CampaignSpec::force_range_n`]) and the campaign built from it. One
//! function for every target, so the host's simulation and a board build the same machine.
//!
//! ```
//! use station_core::config::Exp1Config;
//! use station_core::machine::Machine;
//! use station_core::spec::{CampaignSpec, Experiment, Stops, Supply, BOARD_STOPS};
//! use station_core::time::Duration;
//! let spec: CampaignSpec<BOARD_STOPS> = CampaignSpec {
//!     experiment: Experiment::Exp1(Exp1Config {
//!         cycles: 1, mechanical_per_cycle: 1, electrical_per_cycle: 1, additional_ops: 0,
//!         load_on: Duration::from_millis(130), cooldown: Duration::from_secs(90),
//!     }),
//!     stops: Stops::one(0.75),
//!     force_n: 2.7,
//!     supply: Supply::dc(24.0, 12.0),
//!     seed: 1,
//!     limits: Default::default(),
//! };
//! // The machine with stores of its own; a board with little RAM passes `&mut` stores of a
//! // `static` instead.
//! let mut slot: Option<Machine> = None;
//! Machine::build_into(&mut slot, &spec, [[0u8; 4096]; 2]).unwrap();
//! assert!(matches!(slot, Some(Machine::Exp1(ref e)) if e.progress() == (0, 2)));
//! ```
//!
//! # Contract
//! - A pure function of the [`CampaignSpec`]: the same description gives the same machine on
//!   every target, whatever its capacity for stop settings.

use crate::campaign::Campaign;
use crate::capture::Stores;
use crate::config::{ConfigError, Exp1Config, Exp2Config};
use crate::exp1::{BounceCycles, Exp1Setup};
use crate::exp2::{Endurance, Exp2Setup};
use crate::setup::{PlanError, StationPlan};
use crate::spec::{CampaignSpec, Experiment};
use crate::time::Instant;
use crate::timing::Timing;
use core::borrow::BorrowMut;

/// Why a machine could not be built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BuildError {
    /// The planner refused the settings.
    Plan(PlanError),
    /// The experiment refused its setup.
    Config(ConfigError),
}

impl core::fmt::Display for BuildError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            BuildError::Plan(e) => write!(f, "{e}"),
            BuildError::Config(e) => write!(f, "{e}"),
        }
    }
}

impl core::error::Error for BuildError {}

impl BuildError {
    /// What was refused, as a static name (a board reports this without formatting numbers).
    pub fn what(&self) -> &'static str {
        match self {
            BuildError::Plan(PlanError::NoStops) => "stop_mm: no stop setting",
            BuildError::Plan(PlanError::OutOfRange { setting, .. }) => setting,
            BuildError::Plan(_) => "plan: the settings cannot be measured",
            BuildError::Config(e) => e.0.field,
        }
    }
}

fn timing<const N: usize>(spec: &CampaignSpec<N>, plan: &StationPlan) -> Timing {
    let (force_min_n, force_max_n) = spec.force_range_n();
    Timing {
        force_min_n,
        force_max_n,
        make_timeout: plan.make_timeout,
        ..Timing::default()
    }
}

/// Experiment 1's setup of `spec` (`None` for an Experiment 2 campaign).
pub fn exp1_setup<const N: usize>(spec: &CampaignSpec<N>) -> Result<Option<Exp1Setup>, BuildError> {
    match spec.experiment {
        Experiment::Exp1(c) => Ok(Some(exp1_of(
            spec,
            c,
            &spec.plan().map_err(BuildError::Plan)?,
        ))),
        Experiment::Exp2(_) => Ok(None),
    }
}

/// Experiment 2's setup of `spec` (`None` for an Experiment 1 campaign).
pub fn exp2_setup<const N: usize>(spec: &CampaignSpec<N>) -> Result<Option<Exp2Setup>, BuildError> {
    match spec.experiment {
        Experiment::Exp2(c) => Ok(Some(exp2_of(
            spec,
            c,
            &spec.plan().map_err(BuildError::Plan)?,
        ))),
        Experiment::Exp1(_) => Ok(None),
    }
}

/// Experiment 1's setup of `spec`, whose sequence is `c`, with the station plan `p`. Not
/// inlined (nor is [`exp2_of`]): a board builds it in a frame of its own, beside the plan's.
#[inline(never)]
fn exp1_of<const N: usize>(spec: &CampaignSpec<N>, c: Exp1Config, p: &StationPlan) -> Exp1Setup {
    let mut setup = Exp1Setup::new(c, p.mechanical.settings, p.electrical.settings);
    setup.mechanical_analysis = p.mechanical.analysis;
    setup.electrical_analysis = p.electrical.analysis;
    setup.mechanical_check = p.mechanical.supply_check;
    setup.electrical_check = p.electrical.supply_check;
    setup.timing = timing(spec, p);
    setup.limits = spec.limits;
    setup
}

/// Experiment 2's setup of `spec`, whose sequence is `c`, with the station plan `p`.
#[inline(never)]
fn exp2_of<const N: usize>(spec: &CampaignSpec<N>, c: Exp2Config, p: &StationPlan) -> Exp2Setup {
    let mut setup = Exp2Setup::new(
        c,
        p.electrical.settings,
        p.resistance.settings,
        spec.seed ^ 0x5EED_F1A5,
    );
    setup.make_analysis = p.electrical.analysis;
    setup.make_check = p.electrical.supply_check;
    setup.resistance_analysis = p.resistance.analysis;
    setup.timing = timing(spec, p);
    setup.limits = spec.limits;
    setup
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
    /// Builds the machine of `spec`, started at time zero, into `slot` (a board's `static`), with
    /// `stores` as its channel stores; the constructor's temporaries (the machine without its
    /// stores, about 2 KiB) are in the frames of this call, gone before the first poll.
    pub fn build_into<const N: usize>(
        slot: &mut Option<Machine<S>>,
        spec: &CampaignSpec<N>,
        stores: S,
    ) -> Result<(), BuildError> {
        *slot = None;
        match spec.experiment {
            Experiment::Exp1(c) => build_exp1(slot, spec, c, stores),
            Experiment::Exp2(c) => build_exp2(slot, spec, c, stores),
        }
    }
}

/// Experiment 1's machine of `spec` into `slot`. Not inlined (nor is [`build_exp2`]): one
/// experiment's construction at a time is on the stack.
#[inline(never)]
fn build_exp1<S: BorrowMut<Stores>, const N: usize>(
    slot: &mut Option<Machine<S>>,
    spec: &CampaignSpec<N>,
    c: Exp1Config,
    stores: S,
) -> Result<(), BuildError> {
    let p = spec.plan().map_err(BuildError::Plan)?;
    let setup = exp1_of(spec, c, &p);
    Campaign::start_into(slot, Machine::Exp1, setup, Instant::ZERO, stores)
        .map_err(BuildError::Config)?;
    Ok(())
}

/// Experiment 2's machine of `spec` into `slot`.
#[inline(never)]
fn build_exp2<S: BorrowMut<Stores>, const N: usize>(
    slot: &mut Option<Machine<S>>,
    spec: &CampaignSpec<N>,
    c: Exp2Config,
    stores: S,
) -> Result<(), BuildError> {
    let p = spec.plan().map_err(BuildError::Plan)?;
    let setup = exp2_of(spec, c, &p);
    Campaign::start_into(slot, Machine::Exp2, setup, Instant::ZERO, stores)
        .map_err(BuildError::Config)?;
    Ok(())
}
