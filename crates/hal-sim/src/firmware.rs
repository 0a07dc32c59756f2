//! The firmware of a campaign as the runners drive it: [`Firmware::build`] sets up
//! `station_core::exp1::Exp1` or `exp2::Exp2` from a [`CampaignSpec`] exactly as the firmware's
//! own planner (`station_core::setup::plan`) chooses, for the virtual-time [`crate::runner`] and for
//! real-time runs against real hardware alike.
//!
//! # Contract
//! - The same spec gives the same machine (profiles, analysis levels, timing), whatever the board.

use crate::runner::{plan, CampaignSpec, ExperimentSpec, SetupError};
use station_core::exp1::{Exp1, Exp1Setup};
use station_core::exp2::{Exp2, Exp2Setup};
use station_core::station::{Board, Fault, Timing, Wake};
use station_time::Instant;

/// The firmware of one campaign: Experiment 1 or 2.
pub enum Firmware {
    /// Experiment 1.
    Exp1(Box<Exp1>),
    /// Experiment 2.
    Exp2(Box<Exp2>),
}

impl Firmware {
    /// The machine of `spec`, started at time zero, and its number of cycles.
    pub fn build(spec: &CampaignSpec) -> Result<(Firmware, u32), SetupError> {
        let rc = &spec.rig;
        let station = plan(spec).map_err(SetupError::Plan)?;
        let (mech, elec, res) = (station.mechanical, station.electrical, station.resistance);
        let timing = Timing {
            force_min_n: (rc.force_n * 0.5) as f32,
            force_max_n: (rc.force_n * 1.5 + 0.5) as f32,
            make_timeout: station.make_timeout,
            ..Timing::default()
        };
        Ok(match spec.experiment {
            ExperimentSpec::Exp1(c) => {
                let mut setup = Exp1Setup::new(c, mech.settings, elec.settings);
                setup.mechanical_analysis = mech.analysis;
                setup.electrical_analysis = elec.analysis;
                setup.mechanical_check = mech.supply_check;
                setup.electrical_check = elec.supply_check;
                setup.timing = timing;
                (
                    Firmware::Exp1(Box::new(
                        Exp1::new(setup, Instant::ZERO).map_err(SetupError::Config)?,
                    )),
                    c.cycles,
                )
            }
            ExperimentSpec::Exp2(c) => {
                let mut setup =
                    Exp2Setup::new(c, elec.settings, res.settings, spec.seed ^ 0x5EED_F1A5);
                setup.make_analysis = elec.analysis;
                setup.make_check = elec.supply_check;
                setup.resistance_analysis = res.analysis;
                setup.timing = timing;
                (
                    Firmware::Exp2(Box::new(
                        Exp2::new(setup, Instant::ZERO).map_err(SetupError::Config)?,
                    )),
                    c.cycles,
                )
            }
        })
    }
    /// Polls the machine (see `station_core::exp1::Exp1::poll`).
    pub fn poll<B: Board>(&mut self, now: Instant, io: &mut B) -> Result<Wake, Fault> {
        match self {
            Firmware::Exp1(e) => e.poll(now, io),
            Firmware::Exp2(e) => e.poll(now, io),
        }
    }
    /// When to poll next.
    pub fn poll_at(&self) -> Option<Instant> {
        match self {
            Firmware::Exp1(e) => e.poll_at(),
            Firmware::Exp2(e) => e.poll_at(),
        }
    }
    /// The operation number now.
    pub fn op(&self) -> u32 {
        match self {
            Firmware::Exp1(e) => e.op(),
            Firmware::Exp2(e) => e.op(),
        }
    }
    /// The cycle now (Experiment 2: the operation).
    pub fn cycle(&self) -> u32 {
        match self {
            Firmware::Exp1(e) => e.position().cycle,
            Firmware::Exp2(e) => e.op().saturating_add(1),
        }
    }
    /// The operator stop.
    pub fn stop(&mut self) {
        match self {
            Firmware::Exp1(e) => e.stop(),
            Firmware::Exp2(e) => e.stop(),
        }
    }
    /// The fault that stopped it, if any.
    pub fn fault(&self) -> Option<Fault> {
        match self {
            Firmware::Exp1(e) => e.fault(),
            Firmware::Exp2(e) => e.fault(),
        }
    }
    /// Operations recorded so far.
    pub fn recorded(&self) -> u32 {
        match self {
            Firmware::Exp1(e) => e.recorded(),
            Firmware::Exp2(e) => e.recorded(),
        }
    }
    /// Operations done and planned.
    pub fn progress(&self) -> (u64, u64) {
        match self {
            Firmware::Exp1(e) => e.progress(),
            Firmware::Exp2(e) => e.progress(),
        }
    }
    /// The last raw traces.
    pub fn stores(&self) -> &[[u8; station_core::recorder::SAMPLES]; 2] {
        match self {
            Firmware::Exp1(e) => e.stores(),
            Firmware::Exp2(e) => e.stores(),
        }
    }
}
