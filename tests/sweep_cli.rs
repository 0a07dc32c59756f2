//! `station sweep` end to end: the same results for any thread count, the thesis' analysis in the
//! summary, and bad sweep files refused with the key and its place.
mod common;

use common::*;
use std::path::Path;

const SMALL: &str = "name = \"small\"\nexperiment = \"exp1\"\nseed = 5\n\
[rig]\nstop_mm = 0.75\nforce_n = 2.7\n[supply]\nkind = \"dc\"\nvoltage_v = 120\ncurrent_a = 12\n\
[sequence]\ncycles = 2\nmechanical_per_cycle = 5\nelectrical_per_cycle = 5\n\
[sweep]\ncontacts = [\"rivet\", \"pivot\"]\nstop_mm = [0.5, 1.5]\ncurrent_a = [12, 30]\n";

fn sweep_into(file: &Path, out: &Path, jobs: &str) -> std::process::Output {
    output(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        jobs,
        "--quiet",
    ])
}

/// Every file under `dir` (relative path, bytes), sorted; summary files without their wall-clock
/// fields, no lock files and no markers (a marker hashes its summary.json, wall clock and all).
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let name = p.strip_prefix(dir).unwrap().display().to_string();
            if p.is_dir() {
                stack.push(p);
            } else if name.ends_with(".json") {
                let mut v: serde_json::Value =
                    serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
                for k in ["wall_time_s", "speedup"] {
                    v.as_object_mut().unwrap().remove(k);
                }
                out.push((name, v.to_string().into_bytes()));
            } else if !name.ends_with(".lock") && !name.ends_with(".station-results") {
                out.push((name, std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn one_and_two_threads_give_byte_identical_sweeps() {
    let dir = scratch("sweep", "threads");
    let file = dir.join("small.toml");
    std::fs::write(&file, SMALL).unwrap();
    let (a, b) = (dir.join("one"), dir.join("two"));
    let o = sweep_into(&file, &a, "1");
    assert!(o.status.success(), "{}", stderr(&o));
    let o = sweep_into(&file, &b, "2");
    assert!(o.status.success(), "{}", stderr(&o));
    let (ta, tb) = (tree(&a), tree(&b));
    assert_eq!(
        ta.iter().map(|f| &f.0).collect::<Vec<_>>(),
        tb.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for (fa, fb) in ta.iter().zip(&tb) {
        assert!(fa.1 == fb.1, "{} differs between 1 and 2 threads", fa.0);
    }
    // 2 x 2 x 2 campaigns, each in its own directory with the usual files, and the sweep's own.
    let csv = std::fs::read_to_string(a.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 8, "{csv}");
    assert!(a
        .join("000-rivet-h0.5-F2.7-12A-m2/operations.csv")
        .is_file());
    assert!(a.join("007-pivot-h1.5-F2.7-30A-m2/cycles.csv").is_file());
    for f in [
        "sweep-summary.json",
        "subsequent_bounce.svg",
        "bounce_vs_stop.svg",
    ] {
        assert!(a.join(f).is_file(), "{f}");
    }
    // Each campaign has its own seed, derived from the base seed and its grid position.
    let seeds: std::collections::BTreeSet<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(8).unwrap())
        .collect();
    assert_eq!(seeds.len(), 8);
}

#[test]
fn the_thesis_grid_fits_a_reduction_that_grows_with_the_current() {
    let dir = scratch("sweep", "thesis");
    let out = dir.join("out");
    let file = root().join("sweeps/thesis-grid.toml");
    let o = output(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep-summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["campaigns"], 84);
    assert_eq!(s["by_status"]["completed"], 84);
    let fits = s["reduction"].as_array().unwrap();
    let c: Vec<f64> = fits.iter().map(|f| f["c_ms"].as_f64().unwrap()).collect();
    let currents: Vec<f64> = fits
        .iter()
        .map(|f| f["current_a"].as_f64().unwrap())
        .collect();
    assert_eq!(currents, [12.0, 20.0, 30.0]);
    // The arc's molten pool deepens with the current: so does the cut of the subsequent bounce.
    assert!(c[0] > 0.1 && c[0] < c[1] && c[1] < c[2], "{c:?}");
    for f in fits {
        let sd = f["c_sd_ms"].as_f64().unwrap();
        assert!(sd > 0.0 && sd < 0.25 * f["c_ms"].as_f64().unwrap(), "{f}");
        assert_eq!(f["cycles"], 280);
    }
    // Eq. 2.26 within the thesis' own agreement (152.05 J measured against 155.07 J: 2 %) x 5.
    let ratio = s["energy"]["ratio"].as_f64().unwrap();
    assert!((ratio - 1.0).abs() < 0.1, "{ratio}");
}

fn refused(text: &str, expect: &[&str]) {
    // A directory of its own per call: the tests that call this run in parallel.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = scratch("sweep", &format!("bad-{n}"));
    let file = dir.join("bad.toml");
    std::fs::write(&file, text).unwrap();
    let o = output(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    for x in expect {
        assert!(e.contains(x), "{e}\nexpected {x}");
    }
    assert!(
        !dir.join("o").exists(),
        "nothing is written for a bad sweep"
    );
}

#[test]
fn bad_sweep_files_are_refused_with_key_and_place() {
    let base = SMALL.split("[sweep]").next().unwrap();
    refused(
        &format!("{base}[sweep]\nstop_mm = [0.5, 9]\n"),
        &[
            "bad.toml:16:17:",
            "key `sweep.stop_mm`",
            "value 9 is out of range",
            "0.1 to 5",
        ],
    );
    refused(
        &format!("{base}[sweep]\nheight = [1]\n"),
        &["unknown field `height`"],
    );
    refused(
        &format!("{base}[sweep]\nforce_n = []\n"),
        &["sweep.force_n", "a list of 1 to"],
    );
    refused(
        &format!("{base}[sweep]\ncurrent_a = 12\n"),
        &["sweep.current_a", "a list of values"],
    );
    refused(
        &format!("{base}[sweep]\nmode = [3]\n"),
        &["sweep.mode", "allowed 1 to 2"],
    );
    refused(base, &["a sweep file needs a [sweep] table"]);
    // A grid point the station cannot be set up for is named.
    refused(
        &format!(
            "{}[sweep]\nstop_mm = [0.5, 5.0]\nforce_n = [0.5]\n",
            base.replace("cycles = 2", "cycles = 2\nload_on_ms = 14")
        ),
        &["sweep point 1", "sequence.load_on_ms"],
    );
    // And a [sweep] table is not a campaign: `station run` says what to do.
    let dir = scratch("sweep", "run");
    let file = dir.join("s.toml");
    std::fs::write(&file, SMALL).unwrap();
    let o = output(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("station sweep FILE"), "{}", stderr(&o));
}

#[test]
fn every_grid_point_gets_the_checks_of_a_campaign_file() {
    // Mode 2 makes 100 operations; the mode-1 point has 20, without operation 80.
    let base = "name = \"m\"\nexperiment = \"exp1\"\n[sequence]\ncycles = 10\n";
    refused(
        &format!("{base}[output]\ntrace_ops = [80]\n[[fault]]\nkind = \"weld\"\nat_op = 80\n[sweep]\nmode = [2, 1]\n"),
        &[
            "bad.toml: key `sweep point 1 (mode = 1) -> output.trace_ops`: value 80 is out of \
             range (allowed 1 to 20, the campaign's operations)",
        ],
    );
    refused(
        &format!("{base}[[fault]]\nkind = \"weld\"\nat_op = 80\n[sweep]\nstop_mm = [0.5, 1]\nmode = [2, 1]\n"),
        &["key `sweep point 1 (stop_mm = 0.5, mode = 1) -> fault[0].at_op`: value 80 is out of range"],
    );
    // The same values in a campaign file are refused the same way.
    let dir = scratch("sweep", "mode1");
    let file = dir.join("c.toml");
    std::fs::write(
        &file,
        format!(
            "{}[output]\ntrace_ops = [80]\n",
            base.replace(
                "cycles = 10",
                "cycles = 10\nmechanical_per_cycle = 1\nelectrical_per_cycle = 1"
            )
        ),
    )
    .unwrap();
    let o = output(&["check", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("value 80 is out of range (allowed 1 to 20"),
        "{}",
        stderr(&o)
    );
    // A point whose mode makes it outlast the simulated clock.
    refused(
        "name = \"m\"\nexperiment = \"exp1\"\n[sequence]\ncycles = 2000\nmechanical_per_cycle = 1\n\
         electrical_per_cycle = 1\nadditional_ops = 1000\ncooldown_s = 3600\n[sweep]\nmode = [1, 2]\n",
        &[
            "key `sweep point 1 (mode = 2) -> sequence`: the campaign could last up to",
            "beyond the simulated clock's",
        ],
    );
}
