//! The firmware of a campaign as the runners drive it: [`build`] sets up
//! `station_core::exp1::Exp1` or `exp2::Exp2` from a [`CampaignSpec`] exactly as the firmware's
//! own planner (`station_core::setup::plan`) chooses, for the virtual-time [`crate::runner`] and for
//! real-time runs against real hardware alike. The setup itself is `station_link::setup`, the same
//! code a remote board runs on the [`start_of`] the host sends it.
//!
//! # Contract
//! - The same spec gives the same machine (profiles, analysis levels, timing), whatever the board.

use crate::runner::{CampaignSpec, ExperimentSpec, SetupError};
use station_core::board::Board;
use station_core::campaign::Firmware;
use station_core::exp1::Exp1;
use station_core::exp2::Exp2;
use station_core::setup::SupplyType;
use station_link::msg::{Experiment, Start, WireSupply, MAX_STOPS};
use station_link::setup::BuildError;
use station_time::Instant;

/// The stop settings of `spec` as the firmware takes them (f32), every one in order.
pub fn stops_of(spec: &CampaignSpec) -> Vec<f32> {
    if spec.stop_schedule_mm.is_empty() {
        vec![spec.rig.stop_mm as f32]
    } else {
        spec.stop_schedule_mm.iter().map(|h| *h as f32).collect()
    }
}

/// What a board is told to run for `spec` (the distinct stop settings, in their first order:
/// the plan that covers them is the same); `Err` with more than `MAX_STOPS` distinct settings.
pub fn start_of(spec: &CampaignSpec, measure: bool) -> Result<Start, SetupError> {
    let rc = &spec.rig;
    let mut stops_mm = heapless::Vec::new();
    for h in stops_of(spec) {
        if !stops_mm.iter().any(|s: &f32| s.to_bits() == h.to_bits()) {
            stops_mm.push(h).map_err(|_| {
                SetupError::Rig("stop_schedule_mm: too many distinct stops for a board")
            })?;
        }
    }
    debug_assert!(stops_mm.len() <= MAX_STOPS);
    let s = &rc.supply;
    Ok(Start {
        experiment: match spec.experiment {
            ExperimentSpec::Exp1(c) => Experiment::Exp1(c),
            ExperimentSpec::Exp2(c) => Experiment::Exp2(c),
        },
        stops_mm,
        force_n: rc.force_n as f32,
        force_range_n: ((rc.force_n * 0.5) as f32, (rc.force_n * 1.5 + 0.5) as f32),
        supply: WireSupply {
            ac: matches!(s.kind, SupplyType::Ac),
            voltage_v: s.voltage_v as f32,
            current_a: s.current_a as f32,
            frequency_hz: match s.kind {
                SupplyType::Ac => s.frequency_hz as f32,
                SupplyType::Dc => 0.0,
            },
        },
        seed: spec.seed,
        measure,
        limits: spec.limits,
    })
}

fn setup_error(e: BuildError) -> SetupError {
    match e {
        BuildError::Plan(e) => SetupError::Plan(e),
        BuildError::Config(e) => SetupError::Config(e),
        BuildError::NoStops => SetupError::Rig("stop_mm"),
    }
}

/// The campaign of `spec` (Experiment 1 or 2), started at time zero, as the firmware a runner
/// drives on board type `B`, and its number of cycles.
pub fn build<B: Board>(spec: &CampaignSpec) -> Result<(Box<dyn Firmware<B>>, u32), SetupError> {
    let mut start = start_of(spec, false)?;
    // The whole schedule, as the board's distinct stops cover the same plan.
    let stops = stops_of(spec);
    start.stops_mm.clear();
    if let Some(s) = station_link::setup::exp1_setup(&start, &stops).map_err(setup_error)? {
        let cycles = s.config.cycles;
        let m = Exp1::new(s, Instant::ZERO).map_err(SetupError::Config)?;
        return Ok((Box::new(m), cycles));
    }
    match station_link::setup::exp2_setup(&start, &stops).map_err(setup_error)? {
        Some(s) => {
            let cycles = s.config.cycles;
            let m = Exp2::new(s, Instant::ZERO).map_err(SetupError::Config)?;
            Ok((Box::new(m), cycles))
        }
        None => Err(SetupError::Rig("experiment")),
    }
}
