//! What a simulated campaign is ([`CampaignSpec`]), the station settings and plan the firmware is
//! set up from for it, and why a simulation could not be set up.

use std::fmt;

use gpib::sim::AttachError;
use serde::Deserialize;
use station_core::config::{ConfigError, Exp1Config, Exp2Config};
use station_core::setup::{
    PlanError, RigConstants, StationPlan, StationSettings, Supply, SupplyType,
};

use crate::injection::Injection;
use hal_sim::rig::RigConfig;

/// A simulated campaign.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct CampaignSpec {
    /// Name (for the output).
    pub name: String,
    /// Seed of the rig's randomness and the firmware's random delay.
    pub seed: u64,
    /// The rig.
    pub rig: RigConfig,
    /// One stop height (mm) per block of cycles, the cycles split evenly; empty = `rig.stop_mm`.
    #[serde(default)]
    pub stop_schedule_mm: Vec<f64>,
    /// Experiment 1 or 2.
    pub experiment: ExperimentSpec,
    /// Faults to inject.
    #[serde(default)]
    pub faults: Vec<Injection>,
    /// Operation numbers whose raw traces are handed out with their events.
    #[serde(default)]
    pub trace_ops: Vec<u32>,
    /// The pass/fail limits the firmware judges.
    #[serde(default)]
    pub limits: station_core::limits::Limits,
}

impl CampaignSpec {
    /// The stop height (mm) of the first cycle: the schedule's first, or `rig.stop_mm` without one.
    pub fn first_stop_mm(&self) -> f64 {
        self.stop_schedule_mm
            .first()
            .copied()
            .unwrap_or(self.rig.stop_mm)
    }
}

/// Which experiment, with its settings.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
pub enum ExperimentSpec {
    /// Experiment 1 (d.c. cycles).
    Exp1(Exp1Config),
    /// Experiment 2 (a.c. endurance).
    Exp2(Exp2Config),
}

/// Why a simulation could not be set up.
#[derive(Clone, Debug, PartialEq)]
pub enum SetupError {
    /// The experiment config or timing is out of range.
    Config(ConfigError),
    /// A rig setting is out of range.
    Rig(&'static str),
    /// The recorder could not be attached to the bus.
    Bus(AttachError),
    /// The outputs could not be driven to the safe state.
    Pins,
    /// The firmware cannot set the station up for these settings.
    Plan(PlanError),
    /// The board at the other end of the link could not be started (`Simulation::remote`).
    Link(String),
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SetupError::Config(e) => write!(f, "{e}"),
            SetupError::Rig(what) => write!(f, "rig setting out of range: {what}"),
            SetupError::Bus(e) => write!(f, "cannot attach the recorder: {e:?}"),
            SetupError::Pins => f.write_str("cannot drive the outputs safe"),
            SetupError::Plan(e) => write!(f, "{e}"),
            SetupError::Link(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SetupError {}

/// The station settings the firmware is set up from for the rig of `spec` at stop `stop_mm`.
pub fn station_settings(spec: &CampaignSpec, stop_mm: f64) -> StationSettings {
    let rc = &spec.rig;
    let s = &rc.supply;
    let supply = match s.kind {
        SupplyType::Dc => Supply::dc(s.voltage_v as f32, s.current_a as f32),
        SupplyType::Ac => Supply::ac(
            s.voltage_v as f32,
            s.current_a as f32,
            s.frequency_hz as f32,
        ),
    };
    StationSettings {
        stop_mm: stop_mm as f32,
        force_n: rc.force_n as f32,
        supply,
        load_on: match spec.experiment {
            ExperimentSpec::Exp1(c) => c.load_on,
            ExperimentSpec::Exp2(c) => c.load_on,
        },
    }
}

/// The firmware's plan of the station for `spec` ([`station_core::setup::plan`]); with a stop
/// schedule, the plan of the stop setting that needs the longest records.
pub fn plan(spec: &CampaignSpec) -> Result<StationPlan, PlanError> {
    let at =
        |h: f64| station_core::setup::plan(&station_settings(spec, h), &RigConstants::MCBRIDE_1986);
    spec.stop_schedule_mm
        .iter()
        .skip(1)
        .try_fold(at(spec.first_stop_mm())?, |plan, &h| Ok(plan.cover(at(h)?)))
}
