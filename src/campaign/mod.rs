//! Campaign files: the TOML description of a simulated test campaign, parsed and validated.
//!
//! ```
//! use contact_station::campaign::{CampaignFile, ExperimentPlan};
//! let text = r#"
//! name = "demo"
//! experiment = "exp1"
//! contacts = "rivet"
//! [rig]
//! stop_mm = 0.75
//! force_n = 2.7
//! [supply]
//! kind = "dc"
//! voltage_v = 120
//! current_a = 12
//! [sequence]
//! cycles = 2
//! mechanical_per_cycle = 5
//! electrical_per_cycle = 5
//! "#;
//! let c = CampaignFile::parse(text, "demo.toml").unwrap();
//! assert_eq!(c.sequence.cycles, 2);
//! assert_eq!(c.stop_mm(), &[0.75]);
//! assert_eq!(c.description().stop_at_cycle(2), 0.75);
//! let ExperimentPlan::Exp1(plan) = c.plan else { panic!("an exp1 campaign") };
//! assert_eq!(plan.mechanical_per_cycle, 5);
//! ```
//!
//! # Contract
//! - Every key is checked: unknown keys, wrong types, out-of-range values and keys that do not apply to the
//!   chosen experiment are errors. A [`CampaignError`] names the file, the line and column, the key, the
//!   offending value and the allowed range.
//! - Keys that are left out take the documented defaults (docs/campaigns.md), which are the thesis' values.
//! - A [`CampaignFile`] holds what its experiment uses and nothing else ([`ExperimentPlan`]); its stop
//!   settings are one list, run by the firmware description's rule
//!   ([`station_core::spec::Stops::at_cycle`]). Its JSON form (`summary.json`'s `campaign`, the
//!   output directory's marker, checkpoints) is flat (module `record`).
//! - [`CampaignFile::description`] is the firmware's description of it, built in one place.
//!
//! # Modules
//! - `parse`: the whole file, in the order it is checked (top-level keys, then one module per section:
//!   `rig`, `supply`, `sequence`, `[output]` in `parse`, `faults`, `limits`), and the firmware's
//!   plan check.
//! - `value`: turning one TOML value into the type its key needs, or into an error; `error`: the
//!   error; `file`: reading the file; `description`: the firmware's description; `record`: the JSON
//!   form.
//! - [`ranges`]: the allowed ranges, for the checks and the docs.
//! - `diff`: the first setting in which two campaigns differ ([`first_difference`]).
//! - [`duration`]: the longest a campaign can last in simulated time, against the clock's limit.

use serde::{Deserialize, Serialize};

mod description;
mod diff;
pub mod duration;
mod error;
mod faults;
mod file;
mod limits;
pub mod name;
mod parse;
pub mod ranges;
mod record;
mod rig;
mod sequence;
mod supply;
pub(crate) mod value;

pub use diff::{first_difference, Difference};
pub use error::CampaignError;
pub use faults::{Injection, InjectionKind};
pub use file::{read_campaign_file, text_of};
pub use limits::{describe_limits, firmware_limits, LimitAction, LimitSpec, LimitTable};
pub use rig::RigSettings;
pub use sequence::{Exp1Plan, Exp2Plan, ExperimentPlan, Sequence};
pub use supply::Supply;

/// Which experiment a campaign file runs (its `experiment` key), without settings: the key that
/// decides which of the file's sections apply. The firmware's choice, with its settings, is
/// [`station_core::spec::Experiment`] ([`CampaignFile::description`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ExperimentKind {
    /// Experiment 1: d.c. mechanical/electrical bounce cycles.
    Exp1,
    /// Experiment 2: a.c. make-only endurance with contact-resistance monitoring.
    Exp2,
}

/// Which contact pair is mounted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Contacts {
    /// Ag/Ni 80/20 overlay rivets on copper.
    Rivet,
    /// Copper pivot on a fine-silver-inlaid copper blade.
    Pivot,
}

/// A campaign file, parsed and validated: the host's campaign (the firmware's is
/// [`station_core::campaign::Campaign`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(into = "record::CampaignRecord", try_from = "record::CampaignRecord")]
pub struct CampaignFile {
    /// Name, used in the summary and the default output directory.
    pub name: String,
    /// Random seed of the simulation.
    pub seed: u64,
    /// Which contact pair.
    pub contacts: Contacts,
    /// The `[rig]` table: the stop settings and the static force.
    pub rig: RigSettings,
    /// The load supply.
    pub supply: Supply,
    /// The part of the operation sequence both experiments have.
    pub sequence: Sequence,
    /// What the experiment does per cycle (Experiment 1) or operation (Experiment 2).
    pub plan: ExperimentPlan,
    /// Operation numbers whose voltage and current traces are kept and plotted.
    pub trace_ops: Vec<u32>,
    /// Faults to inject.
    pub faults: Vec<Injection>,
    /// The pass/fail limits the firmware judges (`[limits]`), by key; empty: none.
    pub limits: LimitTable,
}

impl CampaignFile {
    /// Reads and validates a campaign file: a regular file of at most [`crate::input::MAX_BYTES`]
    /// of UTF-8 text ([`read_campaign_file`]).
    pub fn load(path: &std::path::Path) -> Result<CampaignFile, CampaignError> {
        let text = read_campaign_file(path)?;
        CampaignFile::parse(&text, &path.display().to_string())
    }

    /// Parses and validates campaign text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<CampaignFile, CampaignError> {
        parse::campaign(text, file, false)
    }

    /// Parses and validates the campaign part of a sweep file (its `[sweep]` table is read by
    /// [`crate::sweep`]).
    pub(crate) fn parse_sweep_base(text: &str, file: &str) -> Result<CampaignFile, CampaignError> {
        parse::campaign(text, file, true)
    }

    /// Checks a campaign changed from a validated one (a sweep's grid point) as a campaign file
    /// is checked where the change can matter (operation numbers, the firmware's plan, the
    /// simulated clock): errors name `file`, and `key` (the point and its swept values) before
    /// the key at fault.
    pub(crate) fn check_point(&self, file: &str, key: &str) -> Result<(), CampaignError> {
        let ctx = value::Ctx { file, text: "" };
        parse::check_derived(self, &ctx).map_err(|mut e| {
            e.key = Some(e.key.map_or(key.to_string(), |k| format!("{key} -> {k}")));
            e
        })
    }

    /// Which experiment the campaign runs.
    pub fn experiment(&self) -> ExperimentKind {
        self.plan.experiment()
    }

    /// Sets one stop setting for the whole campaign (a sweep's grid point).
    pub(crate) fn set_stop_mm(&mut self, h: f64) {
        self.rig.set_stop_mm(h);
    }

    /// The number of make operations the campaign performs (recorded or not).
    pub fn total_operations(&self) -> u64 {
        self.plan.total_operations(self.sequence.cycles)
    }
}

/// The built-in default campaign: Experiment 1, cycle mode 2, rivets, 12 A d.c. (thesis Table 5.3's settings).
pub const DEFAULT_CAMPAIGN: &str = include_str!("../../campaigns/default.toml");

#[cfg(test)]
mod robustness;

#[cfg(test)]
mod tests;
