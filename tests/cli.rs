//! End-to-end tests of the `station` binary: campaign checks, runs, outputs, determinism.

mod common;

use common::{campaign, output, scratch, station};
use std::path::{Path, PathBuf};
use std::process::Output;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn check_accepts_every_shipped_campaign() {
    for name in [
        "default.toml",
        "ci-short.toml",
        "exp1-mode1-pivot-12a.toml",
        "exp1-mode2-rivet-stop-sweep.toml",
        "exp2-rivet-endurance.toml",
        "exp2-pivot-endurance.toml",
    ] {
        let out = output(&["check", &campaign(name)]);
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("ok"));
        // Experiment 2 says how its resistance measurement ranges, Experiment 1 has none.
        assert_eq!(
            text.contains(
                "resistance  the battery pulse, volt drop from +-20 mV auto-ranged to +-20 V"
            ),
            name.starts_with("exp2"),
            "{name}: {text}"
        );
    }
}

#[test]
fn malformed_or_out_of_range_files_exit_2_naming_the_problem() {
    let dir = scratch("cli", "bad");
    let cases = [
        (
            "range.toml",
            "experiment = \"exp1\"\n[rig]\nforce_n = 9.5\n",
            "range.toml:3:11: key `rig.force_n`: value 9.5 is out of range (allowed 0.5 to 5 N)",
        ),
        (
            "unknown.toml",
            "experiment = \"exp1\"\n[sequence]\ncycels = 3\n",
            "unknown.toml:3:1: unknown field `cycels`",
        ),
        (
            "syntax.toml",
            "experiment = \"exp1\"\n[rig\n",
            "syntax.toml:2:",
        ),
        (
            "missing.toml",
            "name = \"x\"\n",
            "missing field `experiment`",
        ),
        (
            "kind.toml",
            "experiment = \"exp2\"\n[supply]\nkind = \"rf\"\n",
            "key `supply.kind`: value \"rf\" is not one of \"dc\", \"ac\"",
        ),
    ];
    for (file, text, expect) in cases {
        let p = write(&dir, file, text);
        for cmd in ["check", "run"] {
            let out = output(
                &[
                    cmd,
                    p.to_str().unwrap(),
                    "--out",
                    dir.join("o").to_str().unwrap(),
                ][..if cmd == "check" { 2 } else { 4 }],
            );
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{cmd} {file}: {err}");
            assert!(
                err.contains(expect),
                "{cmd} {file}: expected {expect:?} in {err:?}"
            );
        }
    }
    let out = output(&["check", dir.join("nope.toml").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read the file"));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn run_campaign(file: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", file, "--out", out.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(extra);
    let o = output(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

const CSVS: [&str; 5] = [
    "operations.csv",
    "truth.csv",
    "cycles.csv",
    "resistance.csv",
    "faults.csv",
];

#[test]
fn same_seed_gives_byte_identical_csv_and_another_seed_does_not() {
    let dir = scratch("cli", "determinism");
    let c = campaign("ci-short.toml");
    run_campaign(&c, &dir.join("a"), &[]);
    run_campaign(&c, &dir.join("b"), &[]);
    run_campaign(&c, &dir.join("c"), &["--seed", "99"]);
    for f in CSVS.iter().chain(["trace_6.csv"].iter()) {
        let a = std::fs::read(dir.join("a").join(f)).unwrap();
        let b = std::fs::read(dir.join("b").join(f)).unwrap();
        assert_eq!(a, b, "{f} differs between two runs with the same seed");
    }
    let a = std::fs::read(dir.join("a/operations.csv")).unwrap();
    let c = std::fs::read(dir.join("c/operations.csv")).unwrap();
    assert_ne!(a, c, "--seed must change the results");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_run_writes_every_result_file_with_the_documented_columns() {
    let dir = scratch("cli", "outputs");
    let out = dir.join("o");
    run_campaign(&campaign("ci-short.toml"), &out, &[]);
    let ops = std::fs::read_to_string(out.join("operations.csv")).unwrap();
    let mut lines = ops.lines();
    assert_eq!(
        lines.next().unwrap(),
        "op,cycle,kind,supply,current_a,stop_mm,force_n,bounces,i1_ms,b1_ms,i2_ms,b2_ms,i3_ms,b3_ms,\
         total_bounce_ms,subsequent_bounce_ms,duration_ms,arc_energy_j,vmin_v,status,sample_period_us,\
         verdict,violations"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 20, "2 cycles of 5 + 5 recorded operations");
    let mech = rows.iter().filter(|r| r[2] == "mechanical").count();
    assert_eq!(mech, 10);
    for r in &rows {
        assert_eq!(r.len(), 23);
        assert_eq!(
            (r[21], r[22]),
            ("pass", ""),
            "no [limits]: every row passes"
        );
        let supply_ok = if r[2] == "mechanical" {
            r[3] == "signal"
        } else {
            r[3] == "dc"
        };
        assert!(supply_ok, "{r:?}");
        assert_eq!(r[5], "0.750");
        if r[19] == "ok" {
            let total: f64 = r[14].parse().unwrap();
            assert!(total > 0.2 && total < 10.0, "total bounce {total} ms");
            let arc: f64 = r[17].parse().unwrap();
            if r[2] == "electrical" {
                assert!(arc > 0.0, "electrical make without arc energy: {r:?}");
            } else {
                assert_eq!(arc, 0.0);
            }
        }
    }
    let truth = std::fs::read_to_string(out.join("truth.csv")).unwrap();
    assert_eq!(truth.lines().count(), 21);
    let cycles = std::fs::read_to_string(out.join("cycles.csv")).unwrap();
    assert_eq!(cycles.lines().count(), 3, "{cycles}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "completed");
    assert_eq!(summary["verdict"]["verdict"], "pass");
    assert_eq!(summary["operations"], 20);
    assert!(summary["simulated_time_s"].as_f64().unwrap() > 20.0 * 90.0 * 0.9);
    assert!(summary["wall_time_s"].as_f64().unwrap() > 0.0);
    for f in [
        "bounce_times.svg",
        "subsequent_bounce.svg",
        "resistance.svg",
        "trace_6.svg",
        "trace_6.csv",
    ] {
        let meta = std::fs::metadata(out.join(f)).unwrap_or_else(|_| panic!("{f} missing"));
        assert!(meta.len() > 500, "{f} is nearly empty");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_killed_run_keeps_every_row_it_finished_and_no_summary() {
    let dir = scratch("cli", "killed");
    // Far more operations than can finish before the kill.
    let text = std::fs::read_to_string(campaign("ci-short.toml"))
        .unwrap()
        .replace("cycles = 2", "cycles = 100000");
    let file = write(&dir, "long.toml", &text);
    let out = dir.join("o");
    let mut child = station()
        .args([
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .spawn()
        .unwrap();
    // Wait until some rows are on disk, then kill the process without warning.
    let start = std::time::Instant::now();
    loop {
        let rows = std::fs::read_to_string(out.join("operations.csv"))
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if rows > 30 || start.elapsed().as_secs() > 60 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let ops = std::fs::read_to_string(out.join("operations.csv")).unwrap();
    assert!(ops.ends_with('\n'), "last row is complete");
    let lines: Vec<&str> = ops.lines().collect();
    assert!(
        lines.len() > 30,
        "rows were written as the campaign ran ({} lines)",
        lines.len()
    );
    for l in &lines {
        assert_eq!(l.split(',').count(), 23, "half-written row: {l}");
    }
    assert!(
        !out.join("summary.json").exists(),
        "summary.json only appears when a run ends"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
#[test]
fn a_fault_that_stops_the_campaign_keeps_every_record_before_it() {
    let dir = scratch("cli", "fault");
    let text = std::fs::read_to_string(campaign("ci-short.toml")).unwrap()
        + "\n[[fault]]\nkind = \"weld\"\nat_op = 8\n";
    let file = write(&dir, "weld.toml", &text);
    let out = dir.join("o");
    let o = output(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(
        o.status.code(),
        Some(5),
        "a campaign whose contacts weld fails its verdict: exit 5: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let status = summary["status"].as_str().unwrap();
    assert!(
        status.starts_with("stopped") && status.contains("weld"),
        "{status}"
    );
    let ops = std::fs::read_to_string(out.join("operations.csv")).unwrap();
    let recorded: Vec<u32> = ops
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(
        recorded,
        (1..8).collect::<Vec<_>>(),
        "operations 1-7 recorded, none after the weld"
    );
    let faults = std::fs::read_to_string(out.join("faults.csv")).unwrap();
    assert!(
        faults.contains("weld") && faults.contains(",true"),
        "{faults}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_campaign_that_could_outlast_the_simulated_clock_is_refused_by_check_and_run() {
    let dir = scratch("cli", "clock");
    let long = write(
        &dir,
        "long.toml",
        "experiment = \"exp1\"\n[sequence]\ncycles = 6000\nmechanical_per_cycle = 1\n\
         electrical_per_cycle = 0\nadditional_ops = 1000\ncooldown_s = 3600\n",
    );
    let out = dir.join("o");
    for args in [
        vec!["check", long.to_str().unwrap()],
        vec![
            "run",
            long.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    ] {
        let o = output(&args);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        for part in [
            "long.toml:2:1: key `sequence`: the campaign could last up to 2.176e10 s",
            "6006000 operations",
            "cooldown_s 3600",
            "beyond the simulated clock's 1.845e10 s",
            "sequence.cycles, mechanical_per_cycle, electrical_per_cycle, additional_ops",
        ] {
            assert!(e.contains(part), "{part}: {e}");
        }
        assert!(!e.contains("panicked"), "{e}");
    }
    assert!(!out.exists(), "nothing runs");
    // The same campaign with a fifth of the cycles fits the clock.
    let fits = write(
        &dir,
        "fits.toml",
        "experiment = \"exp1\"\n[sequence]\ncycles = 1200\nmechanical_per_cycle = 1\n\
         electrical_per_cycle = 0\nadditional_ops = 1000\ncooldown_s = 3600\n",
    );
    assert!(output(&["check", fits.to_str().unwrap()]).status.success());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn two_faults_of_one_kind_at_one_operation_are_refused_naming_both() {
    let dir = scratch("cli", "twice");
    let fault = |kind: &str, at: u32, extra: &str| {
        format!("[[fault]]\nkind = \"{kind}\"\nat_op = {at}\n{extra}")
    };
    let file = |faults: &str| write(&dir, "f.toml", &format!("experiment = \"exp1\"\n{faults}"));
    let twice = file(&format!(
        "{}{}",
        fault("bus_errors", 80, "count = 1000000\n"),
        fault("bus_errors", 80, "count = 1\n")
    ));
    let o = output(&["check", twice.to_str().unwrap()]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains(
            "f.toml:8:9: key `fault[1].at_op`: fault[1] repeats fault[0] (line 4): both are \
             bus_errors at operation 80"
        ) && e.contains("with the counts added in one count"),
        "{e}"
    );
    let o = output(&[
        "run",
        twice.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let welds = file(&format!("{}{}", fault("weld", 9, ""), fault("weld", 9, "")));
    let o = output(&["check", welds.to_str().unwrap()]);
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("f.toml:7:9: key `fault[1].at_op`: fault[1] repeats fault[0] (line 4): both are weld at operation 9"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // Other kinds at one operation, or one kind at two, are faults of their own.
    for ok in [
        format!("{}{}", fault("bus_errors", 80, ""), fault("weld", 80, "")),
        format!(
            "{}{}",
            fault("bus_errors", 80, ""),
            fault("bus_errors", 81, "")
        ),
    ] {
        let f = file(&ok);
        let o = output(&["check", f.to_str().unwrap()]);
        assert!(
            o.status.success(),
            "{ok}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
