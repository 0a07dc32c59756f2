//! Unit tests of the campaign parser: defaults, ranges, positions, keys of the other experiment.

use super::*;
use station_core::spec::SupplyType;
use station_sim::injection::StuckPosition;

const BASE: &str = "experiment = \"exp1\"\n[sequence]\ncycles = 2\n";

fn err(text: &str) -> CampaignError {
    CampaignFile::parse(text, "c.toml").unwrap_err()
}

#[test]
fn default_campaign_is_valid() {
    let c = CampaignFile::parse(DEFAULT_CAMPAIGN, "default").unwrap();
    assert_eq!(c.experiment(), ExperimentKind::Exp1);
    assert_eq!(c.contacts, Contacts::Rivet);
    assert_eq!(c.supply.kind, SupplyType::Dc);
    assert_eq!(c.supply.current_a, 12.0);
    assert_eq!(
        c.plan,
        ExperimentPlan::Exp1(Exp1Plan {
            mechanical_per_cycle: 5,
            electrical_per_cycle: 5,
            additional_ops: 0
        })
    );
}

#[test]
fn defaults_are_the_thesis_values() {
    let c = CampaignFile::parse(BASE, "c.toml").unwrap();
    assert_eq!(c.sequence.load_on_ms, 130.0);
    assert_eq!(c.sequence.cooldown_s, 90.0);
    assert_eq!(c.supply.voltage_v, 120.0);
    assert_eq!(c.total_operations(), 20);
    let c = CampaignFile::parse("experiment = \"exp2\"\n", "c.toml").unwrap();
    assert_eq!(c.sequence.cycles, 10_000);
    assert_eq!(
        c.plan,
        ExperimentPlan::Exp2(Exp2Plan {
            record_every: 50,
            resistance_every: 50
        })
    );
    assert_eq!(c.supply.kind, SupplyType::Ac);
    assert_eq!(
        (
            c.supply.voltage_v,
            c.supply.current_a,
            c.supply.frequency_hz
        ),
        (200.0, 16.0, 50.0)
    );
}

#[test]
fn out_of_range_names_line_key_value_and_range() {
    let e = err("experiment = \"exp1\"\n[sequence]\ncycles = 0\n");
    assert_eq!(e.position, Some((3, 10)));
    assert_eq!(e.key.as_deref(), Some("sequence.cycles"));
    let s = e.to_string();
    assert!(
        s.starts_with("c.toml:3:10: key `sequence.cycles`: value 0"),
        "{s}"
    );
    assert!(s.contains("allowed 1 to 1000000"), "{s}");

    let e = err("experiment = \"exp1\"\n[rig]\nstop_mm = [0.5, 9]\n");
    assert_eq!(e.key.as_deref(), Some("rig.stop_mm"));
    assert!(e.message.contains("value 9"), "{}", e.message);
    assert_eq!(e.position.map(|p| p.0), Some(3));
}

#[test]
fn unknown_keys_and_bad_types_are_refused_with_position() {
    let e = err("experiment = \"exp1\"\n[rig]\nstop = 1\n");
    assert_eq!(e.position.map(|p| p.0), Some(3));
    assert!(e.message.contains("unknown field `stop`"), "{}", e.message);
    let e = err("experiment = \"exp1\"\n[sequence]\ncycles = \"ten\"\n");
    assert_eq!(e.position.map(|p| p.0), Some(3));
    let e = err("experiment = \"exp3\"\n");
    assert_eq!(e.key.as_deref(), Some("experiment"));
    assert!(e.message.contains("\"exp1\", \"exp2\""));
    let e = err("experiment = \"exp1\"\n[sequence\n");
    assert_eq!(e.position.map(|p| p.0), Some(2));
}

#[test]
fn keys_of_the_other_experiment_are_refused() {
    let e = err("experiment = \"exp1\"\n[sequence]\nrecord_every = 5\n");
    assert_eq!(e.key.as_deref(), Some("sequence.record_every"));
    let e = err("experiment = \"exp2\"\n[sequence]\nmechanical_per_cycle = 5\n");
    assert_eq!(e.key.as_deref(), Some("sequence.mechanical_per_cycle"));
    let e = err("experiment = \"exp1\"\n[supply]\nkind = \"ac\"\n");
    assert_eq!(e.key.as_deref(), Some("supply.kind"));
    let e = err("experiment = \"exp1\"\n[supply]\nfrequency_hz = 50\n");
    assert_eq!(e.key.as_deref(), Some("supply.frequency_hz"));
}

#[test]
fn integers_are_accepted_for_real_values_and_sweeps_parse() {
    let c = CampaignFile::parse(
        "experiment = \"exp1\"\n[rig]\nstop_mm = [1, 0.75, 2]\nforce_n = 3\n",
        "c.toml",
    )
    .unwrap();
    assert_eq!(c.stop_mm(), &[1.0, 0.75, 2.0]);
    assert_eq!(c.rig.force_n, 3.0);
}

#[test]
fn faults_are_checked() {
    let c = CampaignFile::parse(
        "experiment = \"exp1\"\n[sequence]\ncycles = 2\n[[fault]]\nkind = \"bus_errors\"\nat_op = 3\ncount = 2\n",
        "c.toml",
    )
    .unwrap();
    assert_eq!(
        c.faults,
        vec![Injection {
            kind: InjectionKind::BusErrors,
            at_op: 3,
            count: 2,
            position: None,
        }]
    );
    let c = CampaignFile::parse(
        "experiment = \"exp2\"\n[sequence]\ncycles = 4\n[[fault]]\nkind = \"stuck_changeover\"\nat_op = 2\n[[fault]]\nkind = \"stuck_load\"\nat_op = 3\nposition = \"energised\"\n",
        "c.toml",
    )
    .unwrap();
    assert_eq!(c.faults[0].position, Some(StuckPosition::Released));
    assert_eq!(c.faults[1].position, Some(StuckPosition::Energised));
    let e = err("experiment = \"exp1\"\n[sequence]\ncycles = 2\n[[fault]]\nkind = \"weld\"\nat_op = 2\nposition = \"released\"\n").to_string();
    assert!(
        e.contains("fault[0].position") && e.contains("stuck_changeover"),
        "{e}"
    );
    let e = err("experiment = \"exp1\"\n[sequence]\ncycles = 2\n[[fault]]\nkind = \"stuck_load\"\nat_op = 2\nposition = \"open\"\n").to_string();
    assert!(
        e.contains("fault[0].position") && e.contains("\"released\", \"energised\""),
        "{e}"
    );
    let e = err(
        "experiment = \"exp1\"\n[sequence]\ncycles = 2\n[[fault]]\nkind = \"weld\"\nat_op = 21\n",
    );
    assert_eq!(e.key.as_deref(), Some("fault[0].at_op"));
    assert!(e.message.contains("allowed 1 to 20"), "{}", e.message);
    let e = err("experiment = \"exp1\"\n[[fault]]\nkind = \"melt\"\nat_op = 1\n");
    assert_eq!(e.key.as_deref(), Some("fault[0].kind"));
}

#[test]
fn limits_are_parsed_and_every_bad_one_is_named() {
    const EXP2: &str = "experiment = \"exp2\"\n[sequence]\ncycles = 100\n";
    let c = CampaignFile::parse(
        &format!(
            "{EXP2}[limits]\nresistance_mohm = {{ max = 0.75, action = \"stop\", consecutive = 3 }}\n\
             total_bounce_ms = {{ max = 5 }}\nfailed_makes = {{ action = \"stop\", total = 5 }}\n\
             [limits.arc_energy_j]\nmax = 1.5\naction = \"stop\"\n"
        ),
        "c.toml",
    )
    .unwrap();
    let spec = |k: &str| c.limits.get(k).copied().unwrap();
    assert_eq!(
        spec("resistance_mohm"),
        LimitSpec {
            max: 0.75,
            action: LimitAction::Stop,
            consecutive: 3,
            total: 0
        }
    );
    assert_eq!(spec("total_bounce_ms").action, LimitAction::Flag);
    assert_eq!(
        (spec("failed_makes").max, spec("failed_makes").total),
        (0.0, 5)
    );
    // A stop with neither count stops at the first violation.
    assert_eq!(spec("arc_energy_j").consecutive, 1);
    let fw = firmware_limits(&c.limits);
    assert!(fw.validate().is_ok());
    // The JSON form (summary.json, checkpoints) carries them and reads them back.
    let back: CampaignFile = serde_json::from_value(serde_json::to_value(&c).unwrap()).unwrap();
    assert_eq!(back, c);
    // A campaign without limits writes no `limits` key.
    let plain = CampaignFile::parse(EXP2, "c.toml").unwrap();
    assert!(serde_json::to_value(&plain)
        .unwrap()
        .get("limits")
        .is_none());

    let bad = |body: &str, key: &str, says: &str| {
        let e = err(&format!("{EXP2}[limits]\n{body}\n"));
        assert_eq!(e.key.as_deref(), Some(key), "{e}");
        assert!(e.to_string().contains(says), "{e}");
        assert!(e.position.is_some(), "{e}");
    };
    let e = err(&format!("{EXP2}[limits]\nresistance = {{ max = 1 }}\n"));
    assert_eq!(e.position.map(|p| p.0), Some(5), "{e}");
    assert!(e.message.contains("unknown field `resistance`"), "{e}");
    bad(
        "bounces = { max = -1 }",
        "limits.bounces.max",
        "out of range",
    );
    bad(
        "bounces = { max = \"3\" }",
        "limits.bounces.max",
        "a number",
    );
    bad(
        "bounces = { action = \"stop\" }",
        "limits.bounces.max",
        "missing",
    );
    bad(
        "bounces = { max = 3, action = \"halt\" }",
        "limits.bounces.action",
        "\"flag\", \"stop\"",
    );
    bad(
        "bounces = { max = 3, consecutive = 2 }",
        "limits.bounces.consecutive",
        "applies to action = \"stop\" only",
    );
    bad(
        "bounces = { max = 3, action = \"stop\", total = 0 }",
        "limits.bounces.total",
        "allowed 1 to 65535",
    );
    bad(
        "failed_makes = { max = 1, action = \"stop\" }",
        "limits.failed_makes.max",
        "does not apply",
    );
    bad("bounces = 3", "limits.bounces", "expected a table");
    let e = err("experiment = \"exp1\"\n[limits]\nresistance_mohm = { max = 1 }\n");
    assert_eq!(e.key.as_deref(), Some("limits.resistance_mohm"), "{e}");
    assert!(e.message.contains("exp2"), "{e}");
}

#[test]
fn every_shipped_campaign_is_valid() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            CampaignFile::load(&path).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 5, "only {n} campaign files");
}
