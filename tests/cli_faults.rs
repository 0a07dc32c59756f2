//! Injected faults end to end, as docs/campaigns.md's fault table says: each is named as itself,
//! faults.csv and summary.json agree, the exit status tells a stopped campaign, bus errors within
//! the retry budget are retried and logged while the campaign goes on.
mod common;

use common::*;
use std::path::Path;

const EXP1: &str =
    "experiment = \"exp1\"\nseed = 7\ncontacts = \"rivet\"\n[rig]\nstop_mm = 0.75\nforce_n = 2.7\n\
[supply]\nkind = \"dc\"\nvoltage_v = 120\ncurrent_a = 12\n\
[sequence]\ncycles = 2\nmechanical_per_cycle = 5\nelectrical_per_cycle = 5\ncooldown_s = 1\n";

const EXP2: &str =
    "experiment = \"exp2\"\nseed = 7\ncontacts = \"rivet\"\n[rig]\nstop_mm = 0.75\nforce_n = 2.7\n\
[supply]\nkind = \"ac\"\nvoltage_v = 200\ncurrent_a = 16\n\
[sequence]\ncycles = 20\nrecord_every = 2\nresistance_every = 5\n";

/// Runs `base` with one `[[fault]]` table; exit code, faults.csv rows (split), summary.json.
fn run(name: &str, base: &str, fault: &str) -> (i32, Vec<Vec<String>>, serde_json::Value) {
    let dir = scratch("faults", name);
    let file = dir.join("c.toml");
    std::fs::write(
        &file,
        format!("name = \"{name}\"\n{base}[[fault]]\n{fault}\n"),
    )
    .unwrap();
    let out = dir.join("out");
    let o = output(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let rows = read_faults(&out);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    (o.status.code().unwrap_or(-1), rows, summary)
}

fn read_faults(out: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(out.join("faults.csv")).unwrap();
    assert_eq!(
        r.headers().unwrap().iter().collect::<Vec<_>>(),
        [
            "op",
            "cycle",
            "time_s",
            "fault",
            "stopped_campaign",
            "retry"
        ]
    );
    r.records()
        .map(|x| x.unwrap().iter().map(str::to_string).collect())
        .collect()
}

/// A campaign stopped by `fault` at `op`: exit 3 and verdict incomplete (a station fault) or exit
/// 5 and verdict fail (welded contacts: the switch failed), one stopping row naming it, the same
/// words in summary.json's status.
fn assert_stopped(name: &str, base: &str, fault: &str, op: &str, named: &str) {
    let (code, rows, summary) = run(name, base, fault);
    let weld = fault.contains("\"weld\"");
    assert_eq!(code, if weld { 5 } else { 3 }, "{name}: {rows:?}");
    let verdict = &summary["verdict"];
    assert_eq!(
        verdict["verdict"],
        if weld { "fail" } else { "incomplete" },
        "{name}"
    );
    if weld {
        assert_eq!(
            verdict["end_of_life"]["op"].as_u64().unwrap().to_string(),
            op
        );
        assert_eq!(verdict["end_of_life"]["limit"], "weld");
    }
    let last = rows.last().expect("a fault row");
    assert_eq!(last[0], op, "{name}: {rows:?}");
    assert_eq!(last[3], named, "{name}");
    assert_eq!(last[4], "true", "{name}");
    assert_eq!(
        summary["status"].as_str().unwrap(),
        format!("stopped: {named}"),
        "{name}"
    );
    assert!(summary["stop_detail"]
        .as_str()
        .is_some_and(|s| !s.is_empty()));
}

#[test]
fn a_weld_and_a_solenoid_failure_are_told_apart() {
    assert_stopped(
        "weld",
        EXP1,
        "kind = \"weld\"\nat_op = 4",
        "4",
        "contact welded (did not open)",
    );
    assert_stopped(
        "solenoid",
        EXP1,
        "kind = \"solenoid_failure\"\nat_op = 4",
        "4",
        "solenoid did not lift the arm",
    );
}

#[test]
fn a_stuck_change_over_relay_is_found_in_both_experiments() {
    let named = "change-over relay stuck (wrong supply across the contacts)";
    // Released during the mechanical operations: the first electrical one (op 6) sees 2 V.
    assert_stopped(
        "co-exp1",
        EXP1,
        "kind = \"stuck_changeover\"\nat_op = 3",
        "6",
        named,
    );
    // Energised during the electrical operations: the next mechanical one sees the load supply.
    assert_stopped(
        "co-exp1-on",
        EXP1,
        "kind = \"stuck_changeover\"\nat_op = 8\nposition = \"energised\"",
        "11",
        named,
    );
    // Experiment 2 records every second make: the first recorded one from op 3 on.
    assert_stopped(
        "co-exp2",
        EXP2,
        "kind = \"stuck_changeover\"\nat_op = 3",
        "4",
        named,
    );
}

#[test]
fn load_relays_that_do_not_close_leave_no_supply() {
    let named = "no supply across the contacts (load relays did not close)";
    assert_stopped(
        "load-exp1",
        EXP1,
        "kind = \"stuck_load\"\nat_op = 2",
        "2",
        named,
    );
    assert_stopped(
        "load-exp2",
        EXP2,
        "kind = \"stuck_load\"\nat_op = 2",
        "2",
        named,
    );
}

#[test]
fn load_relays_stuck_closed_run_on_in_exp1_and_stop_exp2_at_its_resistance_pulse() {
    // Experiment 1 has no check with the load off: it runs on.
    let (code, _, summary) = run(
        "load-on-exp1",
        EXP1,
        "kind = \"stuck_load\"\nat_op = 2\nposition = \"energised\"",
    );
    assert_eq!(code, 0);
    assert_eq!(summary["status"], "completed");
    // Experiment 2's resistance pulse (after op 5) carries the a.c. load current: a relay fault.
    assert_stopped(
        "load-on-exp2",
        EXP2,
        "kind = \"stuck_load\"\nat_op = 2\nposition = \"energised\"",
        "5",
        "relay fault",
    );
    let (_, _, summary) = run(
        "load-on-exp2",
        EXP2,
        "kind = \"stuck_load\"\nat_op = 2\nposition = \"energised\"",
    );
    assert!(summary["stop_detail"]
        .as_str()
        .unwrap()
        .contains("load relays stuck closed"));
}

#[test]
fn bus_errors_within_the_budget_are_retried_and_the_campaign_goes_on() {
    for count in 1..=3u32 {
        let (code, rows, summary) = run(
            &format!("bus{count}"),
            EXP1,
            &format!("kind = \"bus_errors\"\nat_op = 4\ncount = {count}"),
        );
        assert_eq!(code, 0, "{rows:?}");
        assert_eq!(summary["status"], "completed");
        assert_eq!(summary["bus_retries"], count as u64);
        assert_eq!(rows.len(), count as usize);
        for (k, r) in rows.iter().enumerate() {
            assert_eq!(r[0], "4");
            assert_eq!(r[3], "GP-IB bus error");
            assert_eq!(r[4], "false");
            assert_eq!(r[5], format!("{}/3", k + 1));
        }
        // Nothing lost: every recorded operation of the campaign is there.
        assert_eq!(summary["recorded"]["mechanical"], 10);
        assert_eq!(summary["recorded"]["electrical"], 10);
    }
    // Past the budget: three retries, then the stop.
    let (code, rows, summary) = run("bus9", EXP1, "kind = \"bus_errors\"\nat_op = 4\ncount = 9");
    assert_eq!(code, 3);
    assert_eq!(rows.len(), 4, "{rows:?}");
    assert_eq!(rows[3][3], "GP-IB bus error");
    assert_eq!(rows[3][4], "true");
    assert_eq!(summary["status"], "stopped: GP-IB bus error");
}
