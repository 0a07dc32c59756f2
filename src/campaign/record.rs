//! The JSON form of a [`CampaignFile`]: the flat layout of `summary.json`, the output directory's
//! marker and checkpoints. Its `sequence` lists every key of both experiments; the keys of the
//! other experiment hold fixed values (Experiment 1: `record_every` 1, `resistance_every` 0;
//! Experiment 2: `mechanical_per_cycle`, `electrical_per_cycle` and `additional_ops` 0), so a
//! campaign's identity, and its `summary.json`, match byte for byte the ones in the output
//! directories and checkpoints the station reads back.

use super::{
    CampaignFile, Contacts, Exp1Plan, Exp2Plan, ExperimentKind, ExperimentPlan, Injection,
    LimitTable, RigSettings, Sequence, Supply,
};
use serde::{Deserialize, Serialize};

#[derive(Serialize, Deserialize)]
pub(super) struct CampaignRecord {
    name: String,
    experiment: ExperimentKind,
    seed: u64,
    contacts: Contacts,
    /// `stop_mm` and `force_n`, in place.
    #[serde(flatten)]
    rig: RigSettings,
    supply: Supply,
    sequence: SequenceRecord,
    trace_ops: Vec<u32>,
    faults: Vec<Injection>,
    /// Left out when the campaign has none, so a campaign without limits has no `limits` key.
    #[serde(default, skip_serializing_if = "LimitTable::is_empty")]
    limits: LimitTable,
}

#[derive(Serialize, Deserialize)]
struct SequenceRecord {
    cycles: u32,
    mechanical_per_cycle: u16,
    electrical_per_cycle: u16,
    record_every: u32,
    resistance_every: u32,
    additional_ops: u16,
    load_on_ms: f64,
    cooldown_s: f64,
}

impl From<CampaignFile> for CampaignRecord {
    fn from(c: CampaignFile) -> Self {
        let s = c.sequence;
        let (exp1, exp2) = match c.plan {
            ExperimentPlan::Exp1(p) => (
                p,
                Exp2Plan {
                    record_every: 1,
                    resistance_every: 0,
                },
            ),
            ExperimentPlan::Exp2(p) => (
                Exp1Plan {
                    mechanical_per_cycle: 0,
                    electrical_per_cycle: 0,
                    additional_ops: 0,
                },
                p,
            ),
        };
        CampaignRecord {
            experiment: c.plan.experiment(),
            name: c.name,
            seed: c.seed,
            contacts: c.contacts,
            rig: c.rig,
            supply: c.supply,
            sequence: SequenceRecord {
                cycles: s.cycles,
                mechanical_per_cycle: exp1.mechanical_per_cycle,
                electrical_per_cycle: exp1.electrical_per_cycle,
                record_every: exp2.record_every,
                resistance_every: exp2.resistance_every,
                additional_ops: exp1.additional_ops,
                load_on_ms: s.load_on_ms,
                cooldown_s: s.cooldown_s,
            },
            trace_ops: c.trace_ops,
            faults: c.faults,
            limits: c.limits,
        }
    }
}

impl TryFrom<CampaignRecord> for CampaignFile {
    type Error = &'static str;

    /// The campaign of a record; the keys of the other experiment are not read.
    fn try_from(r: CampaignRecord) -> Result<Self, Self::Error> {
        r.rig.check()?;
        let s = r.sequence;
        let plan = match r.experiment {
            ExperimentKind::Exp1 => ExperimentPlan::Exp1(Exp1Plan {
                mechanical_per_cycle: s.mechanical_per_cycle,
                electrical_per_cycle: s.electrical_per_cycle,
                additional_ops: s.additional_ops,
            }),
            ExperimentKind::Exp2 => ExperimentPlan::Exp2(Exp2Plan {
                record_every: s.record_every,
                resistance_every: s.resistance_every,
            }),
        };
        Ok(CampaignFile {
            name: r.name,
            seed: r.seed,
            contacts: r.contacts,
            rig: r.rig,
            supply: r.supply,
            sequence: Sequence {
                cycles: s.cycles,
                load_on_ms: s.load_on_ms,
                cooldown_s: s.cooldown_s,
            },
            plan,
            trace_ops: r.trace_ops,
            faults: r.faults,
            limits: r.limits,
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::campaign::{CampaignFile, DEFAULT_CAMPAIGN};

    #[test]
    fn the_json_form_is_the_flat_one_and_reads_back() {
        let c = CampaignFile::parse(DEFAULT_CAMPAIGN, "default").unwrap();
        let json = serde_json::to_string(&c).unwrap();
        assert!(
            json.contains(
                "\"sequence\":{\"cycles\":20,\"mechanical_per_cycle\":5,\"electrical_per_cycle\":5,\
                 \"record_every\":1,\"resistance_every\":0,\"additional_ops\":0,"
            ),
            "{json}"
        );
        assert!(
            json.starts_with("{\"name\":\"default-exp1-mode2-rivet-12A\",\"experiment\":\"exp1\","),
            "{json}"
        );
        assert_eq!(serde_json::from_str::<CampaignFile>(&json).unwrap(), c);
        let e = CampaignFile::parse("experiment = \"exp2\"\n", "c.toml").unwrap();
        let json = serde_json::to_string(&e).unwrap();
        assert!(json.contains("\"mechanical_per_cycle\":0,\"electrical_per_cycle\":0,\"record_every\":50,\"resistance_every\":50,\"additional_ops\":0"), "{json}");
        assert_eq!(serde_json::from_str::<CampaignFile>(&json).unwrap(), e);
        let no_stops = json.replacen("\"stop_mm\":[0.75]", "\"stop_mm\":[]", 1);
        assert!(serde_json::from_str::<CampaignFile>(&no_stops).is_err());
    }
}
