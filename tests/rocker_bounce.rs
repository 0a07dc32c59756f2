//! End-to-end tests of the post-impact and load outputs of `station rocker run` and of the arc and wear
//! objectives of `station rocker optimise`.
mod common;

use common::{root, scratch, station};
use std::collections::HashMap;
use std::path::Path;

/// runs.csv as one map of column to value per run.
fn runs(dir: &Path) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            let cells = l.split(',').map(String::from);
            header.iter().cloned().zip(cells).collect()
        })
        .collect()
}

fn num(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key} = {:?}", row[key]))
}

fn run_file(name: &str, text: &str) -> (std::process::Output, common::Scratch) {
    run_file_with(name, text, &["-q"])
}

/// `station rocker run` of a switch file written from `text`, with `flags`, into `o/` of a scratch
/// directory.
fn run_file_with(
    name: &str,
    text: &str,
    flags: &[&str],
) -> (std::process::Output, common::Scratch) {
    let out = scratch("rocker-bounce", name);
    let f = out.join(format!("{name}.toml"));
    std::fs::write(&f, text).unwrap();
    let o = station()
        .args(["rocker", "run"])
        .args(flags)
        .arg(&f)
        .arg("--out")
        .arg(out.join("o"))
        .output()
        .unwrap();
    (o, out)
}

#[test]
fn the_standard_switch_gets_its_bounce_columns_and_figures() {
    let out = scratch("rocker-bounce", "std");
    let o = station()
        .args(["rocker", "run", "-q"])
        .arg(root().join("switches/standard.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["bounce_t.svg", "pivot_bounce_vs_ke.svg"] {
        let svg = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(svg.contains("<svg") && svg.contains("<polyline"), "{f}");
    }
    let r = &runs(&out)[0];
    assert!(
        !r.contains_key("arc_energy_j"),
        "no [load]: no load columns"
    );
    let (first, total) = (num(r, "pivot_first_bounce_ms"), num(r, "pivot_bounce_ms"));
    let sub = num(r, "pivot_subsequent_bounce_ms");
    assert!(first > 0.2 && first <= total, "{first} {total}");
    assert!(
        (first + sub - total).abs() < 1e-4,
        "{first} + {sub} vs {total}"
    );
    assert!(num(r, "pivot_lift_mm") > 0.0 && num(r, "pivot_lift_mm") < 0.3);
    assert!(num(r, "main_bounce_ms") > 0.0);
    assert_eq!(r["post_impact"], "followed");
}

#[test]
fn a_blade_thrown_clear_of_the_plunger_is_reported_not_left_blank() {
    // A 4.3 mm contact arm operated at 355 rad/s: the blade leaves the plunger's reach 2.7 ms after
    // impact. The run still gives its snap results; the bounce and load cells are empty and say why.
    let text = "[spring]\nk_n_per_mm = 1.545\n[geometry]\ncontact_arm_mm = 4.29\nstatic_angle_deg = 19.59\n\
                h_mm = 12.57\ntip_radius_mm = 0.35\n[drive]\nalpha_dot_rad_s = [50, 355.2]\n\
                [load]\nkind = \"ac\"\nvoltage_v = 240\ncurrent_a = 16\n";
    let (o, out) = run_file_with("thrown", text, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains("after impact: the blade was thrown out of the plunger's reach"),
        "{said}"
    );
    let rows = runs(&out.join("o"));
    assert_eq!(rows[0]["post_impact"], "followed");
    assert!(num(&rows[0], "arc_energy_j") > 0.0);
    assert_eq!(rows[1]["outcome"], "impact");
    assert_eq!(rows[1]["post_impact"], "thrown");
    for key in [
        "pivot_bounce_ms",
        "pivot_lift_mm",
        "arc_energy_j",
        "makes_to_wear_through",
    ] {
        assert_eq!(rows[1][key], "", "{key}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("o/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["post_impact"]["thrown"], 1);
    assert_eq!(summary["post_impact"]["followed"], 1);
}

#[test]
fn a_design_whose_plunger_rests_beyond_the_main_contact_is_refused() {
    // At a static angle of 20 degrees the standard tip rests 4.14 mm from the pivot: a 4 mm contact
    // arm (each value in range on its own) would leave the pivot without load, and the blade would
    // tip off it.
    let (o, _dir) = run_file(
        "offpivot",
        "[geometry]\ncontact_arm_mm = 4.0\nstatic_angle_deg = 20\n",
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("offpivot.toml:2:18: geometry.contact_arm_mm"),
        "{err}"
    );
    assert!(err.contains("tip off its pivot"), "{err}");
}

#[test]
fn a_load_gives_the_electrical_bounce_arc_energy_and_wear() {
    let text = "[drive]\nalpha_dot_rad_s = [50, 65.5]\n[load]\nkind = \"dc\"\nvoltage_v = 120\ncurrent_a = [1, 12]\n";
    let (o, dir) = run_file("dc", text);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = runs(&dir.join("o"));
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let (mech, elec) = (
            num(r, "pivot_bounce_ms"),
            num(r, "electrical_pivot_bounce_ms"),
        );
        assert!(elec <= mech + 1e-9 && elec >= num(r, "pivot_first_bounce_ms") - 1e-9);
        let (arc, eq) = (num(r, "arc_energy_j"), num(r, "arc_energy_eq226_j"));
        // On d.c. the rig's arc model and eq. 2.26 differ only by the arc voltage's rise with the
        // gap and the ripple: within 25 %.
        assert!(arc > 0.0 && (arc / eq - 1.0).abs() < 0.25, "{arc} vs {eq}");
        let erosion = num(r, "erosion_mm3_per_make");
        let makes = num(r, "makes_to_wear_through");
        // The blade's inlay: 0.06 mm over 9 mm^2, copper showing at 2/3 of it (docs/model.md 6a).
        assert!(
            (makes * erosion - 0.06 * 9.0 / 1.5).abs() < 0.01 * 0.36,
            "{makes} {erosion}"
        );
        assert!(r.contains_key("main_arc_energy_j"));
    }
    // More current: more arc energy per make, fewer makes to wear through (rows 1-2 at 1 A, 12 A).
    assert!(num(&rows[1], "arc_energy_j") > num(&rows[0], "arc_energy_j"));
    assert!(num(&rows[1], "makes_to_wear_through") < num(&rows[0], "makes_to_wear_through"));
    // Harder operation: more pivot bounce, more arc energy (rows 2 and 4, both at 12 A).
    assert!(num(&rows[3], "pivot_bounce_ms") > num(&rows[1], "pivot_bounce_ms"));
    assert!(num(&rows[3], "arc_energy_j") > num(&rows[1], "arc_energy_j"));
}

#[test]
fn load_tables_are_checked_key_by_key() {
    let cases = [
        (
            "[load]\nkind = \"dc\"\nvoltage_v = 120\n",
            "load.current_a is missing",
        ),
        (
            "[load]\nkind = \"dx\"\nvoltage_v = 120\ncurrent_a = 12\n",
            "s.toml:2:8: load.kind = \"dx\" is not one of \"dc\", \"ac\"",
        ),
        (
            "[load]\nkind = \"ac\"\nvoltage_v = 2000\ncurrent_a = 12\n",
            "s.toml:3:13: load.voltage_v = 2000 is outside the allowed range [1, 1000]",
        ),
        (
            "[load]\nkind = \"dc\"\nvoltage_v = 120\ncurrent_a = 12\nfrequency_hz = 50\n",
            "s.toml:5:16: load.frequency_hz must be 0 (or left out) for a d.c. load",
        ),
        (
            "[load]\nkind = \"ac\"\nvoltage_v = 200\ncurrent_a = 16\nfrequency_hz = 0\n",
            "s.toml:5:16: load.frequency_hz must be at least 1 Hz for an a.c. load",
        ),
        (
            "[load]\nkind = \"dc\"\nvoltage_v = 120\ncurrent_a = 12\nphase = 1\n",
            "s.toml:5:9: load.phase is not a known key",
        ),
        (
            "[optimise]\nobjective = \"pivot_arc_energy\"\n",
            "s.toml:2:13: optimise.objective needs a [load] table",
        ),
    ];
    for (text, want) in cases {
        let e = contact_station::rocker::file::SwitchFile::parse(text, "s.toml").unwrap_err();
        assert!(e.to_string().contains(want), "{text}: {e}");
    }
    let (o, _) = run_file("bad", "[load]\nkind = \"ac\"\nvoltage_v = 200\n");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("load.current_a is missing"));
}

#[test]
fn optimise_for_the_pivot_arc_energy() {
    let out = scratch("rocker-bounce", "opt");
    let f = out.join("o.toml");
    std::fs::write(
        &f,
        "[drive]\nalpha_dot_rad_s = 50\n[load]\nkind = \"ac\"\nvoltage_v = 200\ncurrent_a = 16\n[optimise]\nobjective = \"pivot_arc_energy\"\nk_n_per_mm = [0.8, 3.0]\nstatic_angle_deg = [10.0, 20.0]\n",
    )
    .unwrap();
    let o = station()
        .args(["rocker", "optimise", "-q"])
        .arg(&f)
        .arg("--out")
        .arg(out.join("r"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("r/optimise.json")).unwrap())
            .unwrap();
    assert_eq!(j["objective"], "pivot_arc_energy");
    let (best, std) = (&j["optimised"], &j["standard"]);
    let e = |d: &serde_json::Value| d["pivot_arc_energy_j"].as_f64().unwrap();
    assert!(e(best) <= e(std), "{} vs {}", e(best), e(std));
    assert!(best["f1_pivot_n"].as_f64().unwrap() >= std["f1_pivot_n"].as_f64().unwrap() * 0.999);
    assert!(best["f2_main_n"].as_f64().unwrap() >= std["f2_main_n"].as_f64().unwrap() * 0.999);
}
