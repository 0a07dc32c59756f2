//! What a simulated campaign is ([`SimSpec`]): the firmware's campaign description
//! (`station_core::spec::CampaignSpec`) plus the rig's physics, the faults to inject and the
//! operations whose traces are kept; and why a simulation could not be set up.

use std::fmt;

use gpib::sim::AttachError;
use hal_sim::rig::RigConfig;
use hal_sim::{ContactKind, ModelParams};
use station_core::config::ConfigError;
use station_core::machine::BuildError;
use station_core::setup::PlanError;
use station_core::spec::{CampaignSpec, TooManyStops};

use crate::injection::Injection;
use crate::remote::HostError;

/// A simulated campaign.
#[derive(Clone, Debug, PartialEq)]
pub struct SimSpec {
    /// Name (for the output).
    pub name: String,
    /// What the firmware is asked to do; its seed seeds the rig's randomness too.
    pub campaign: CampaignSpec,
    /// The mounted contact pair.
    pub contacts: ContactKind,
    /// The rig's model parameters (default: calibrated).
    pub model: ModelParams,
    /// Faults to inject.
    pub faults: Vec<Injection>,
    /// Operation numbers whose raw traces are handed out with their events.
    pub trace_ops: Vec<u32>,
}

impl SimSpec {
    /// A campaign on the calibrated rig with these contacts, no faults and no kept traces.
    pub fn new(name: impl Into<String>, campaign: CampaignSpec, contacts: ContactKind) -> Self {
        SimSpec {
            name: name.into(),
            campaign,
            contacts,
            model: ModelParams::default(),
            faults: Vec::new(),
            trace_ops: Vec::new(),
        }
    }

    /// The rig as the campaign starts: its contacts and model, set to the first stop setting, the
    /// force and the supply of the description.
    pub fn rig(&self) -> RigConfig {
        RigConfig::for_campaign(self.contacts, &self.campaign, self.model.clone())
    }
}

/// Why a simulation could not be set up.
#[derive(Debug)]
pub enum SetupError {
    /// The experiment config or timing is out of range.
    Config(ConfigError),
    /// A rig setting the simulation cannot run (the setting's name).
    Rig(&'static str),
    /// The recorder could not be attached to the bus.
    Bus(AttachError),
    /// The outputs could not be driven to the safe state.
    Pins,
    /// The firmware cannot set the station up for these settings.
    Plan(PlanError),
    /// The campaign does not fit a board (`Simulation::remote`).
    Board(TooManyStops),
    /// The board at the other end of the link could not be started (`Simulation::remote`).
    Link(HostError),
}

impl From<BuildError> for SetupError {
    fn from(e: BuildError) -> Self {
        match e {
            BuildError::Plan(e) => SetupError::Plan(e),
            BuildError::Config(e) => SetupError::Config(e),
        }
    }
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SetupError::Config(e) => write!(f, "{e}"),
            SetupError::Rig(what) => write!(f, "rig setting out of range: {what}"),
            SetupError::Bus(e) => write!(f, "cannot attach the recorder: {e:?}"),
            SetupError::Pins => f.write_str("cannot drive the outputs safe"),
            SetupError::Plan(e) => write!(f, "{e}"),
            SetupError::Board(e) => write!(f, "{e}"),
            SetupError::Link(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SetupError {}
