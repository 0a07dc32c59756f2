//! The firmware's description of a validated campaign ([`station_core::spec::CampaignSpec`]):
//! built here once, for the run, `station check` and the firmware's planner alike.

use super::{ranges, CampaignFile, ExperimentPlan};
use station_core::config::{Exp1Config, Exp2Config};
use station_core::spec::{CampaignSpec, Experiment, HOST_STOPS};
use station_core::time::Duration;

// A campaign file's stop schedule always fits the host's description.
const _: () = assert!(ranges::MAX_SWEEP <= HOST_STOPS);

impl CampaignFile {
    /// What the firmware is asked to do for this campaign: the thesis' description of its
    /// experiment, with each section's part set by the section.
    pub fn description(&self) -> CampaignSpec {
        let mut spec = CampaignSpec::new(self.experiment_config());
        self.rig.describe(&mut spec);
        spec.supply = self.supply;
        spec.seed = self.seed;
        spec.limits = super::firmware_limits(&self.limits);
        spec
    }

    /// The stop settings in the order they run, mm (one per block of cycles).
    pub fn stop_mm(&self) -> &[f64] {
        self.rig.stop_mm()
    }

    /// The stop setting the campaign starts with, mm.
    pub fn first_stop_mm(&self) -> f64 {
        self.rig.stop_mm().first().copied().unwrap_or(f64::NAN)
    }

    /// The firmware's configuration of the campaign's experiment.
    fn experiment_config(&self) -> Experiment {
        let s = &self.sequence;
        let load_on = Duration::from_secs_f64(s.load_on_ms * 1e-3);
        let cooldown = Duration::from_secs_f64(s.cooldown_s);
        match self.plan {
            ExperimentPlan::Exp1(p) => Experiment::Exp1(Exp1Config {
                cycles: s.cycles,
                mechanical_per_cycle: p.mechanical_per_cycle,
                electrical_per_cycle: p.electrical_per_cycle,
                additional_ops: p.additional_ops,
                load_on,
                cooldown,
            }),
            ExperimentPlan::Exp2(p) => Experiment::Exp2(Exp2Config {
                cycles: s.cycles,
                record_every: p.record_every,
                resistance_every: p.resistance_every,
                load_on,
                cooldown,
                // At least one mains period, so the impact phase is uniformly random.
                max_random_delay: Duration::from_secs_f64(1.0 / self.supply.frequency_hz.max(1.0)),
            }),
        }
    }
}
