//! The firmware of a campaign as the runners drive it: [`build`] sets up
//! `station_core::exp1::Exp1` or `exp2::Exp2` from a campaign's description with the
//! firmware's own builder (`station_core::machine`), for the virtual-time [`crate::runner`] and
//! for real-time runs against real hardware alike; [`start_of`] is what a remote board is sent to
//! build the same machine.
//!
//! # Contract
//! - The same spec gives the same machine (profiles, analysis levels, timing), whatever the board.

use crate::spec::{SetupError, SimSpec};
use station_core::board::Board;
use station_core::campaign::Firmware;
use station_core::exp1::Exp1;
use station_core::exp2::Exp2;
use station_core::machine::{exp1_setup, exp2_setup};
use station_core::spec::CampaignSpec;
use station_link::msg::Start;
use station_time::Instant;

/// What a board is told to run for `spec`; `Err` when its stop settings do not fit a board.
pub fn start_of(spec: &SimSpec, measure: bool) -> Result<Start, SetupError> {
    Ok(Start {
        spec: spec.campaign.with_capacity().map_err(SetupError::Board)?,
        measure,
    })
}

/// The campaign of `campaign` (Experiment 1 or 2), started at time zero, as the firmware a
/// runner drives on board type `B`, and its number of cycles.
pub fn build<B: Board>(campaign: &CampaignSpec) -> Result<(Box<dyn Firmware<B>>, u32), SetupError> {
    let cycles = campaign.experiment.cycles();
    if let Some(s) = exp1_setup(campaign)? {
        return Ok((
            Box::new(Exp1::new(s, Instant::ZERO).map_err(SetupError::Config)?),
            cycles,
        ));
    }
    match exp2_setup(campaign)? {
        Some(s) => Ok((
            Box::new(Exp2::new(s, Instant::ZERO).map_err(SetupError::Config)?),
            cycles,
        )),
        None => Err(SetupError::Rig("experiment")),
    }
}
