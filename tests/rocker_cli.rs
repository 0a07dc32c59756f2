//! End-to-end tests of `station rocker`.
mod common;

use common::{root, scratch, station};

#[test]
fn run_writes_every_file() {
    let out = scratch("rocker", "std");
    let o = station()
        .args(["rocker", "run"])
        .arg(root().join("switches/standard.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "runs.csv",
        "summary.json",
        "trajectory.csv",
        "ke_vs_alpha_dot.svg",
        "bm_vs_alpha_dot.svg",
        "ke_vs_alpha_dot_ib.svg",
        "ke_vs_bm.svg",
        "actuator_speed.svg",
        "beta_t.svg",
    ] {
        assert!(
            out.join(f).metadata().map(|m| m.len() > 0).unwrap_or(false),
            "{f}"
        );
    }
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let header = runs.lines().next().unwrap();
    assert!(header.starts_with(
        "run,k_n_per_mm,alpha_dot_rad_s,time_to_make_ms,beta_dot_impact_rad_s,ke_impact_j,outcome"
    ));
    let row: Vec<&str> = runs.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[6], "impact");
    let t: f64 = row[3].parse().unwrap();
    assert!(t > 2.0 && t < 4.0, "{t}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["runs"], 1);
    assert_eq!(s["outcomes"]["impact"], 1);
}

#[test]
fn a_list_makes_a_sweep_with_its_columns() {
    let out = scratch("rocker", "sweep");
    let f = out.join("s.toml");
    std::fs::write(&f, "[spring]\nk_n_per_mm = [1.3, 3.0]\n[drive]\nalpha_dot_rad_s = [15, 30, 65.5]\n[geometry]\nh_mm = 14.35\n").unwrap();
    let o = station()
        .args(["rocker", "run", "-q"])
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let lines: Vec<&str> = runs.lines().collect();
    assert_eq!(lines.len(), 7);
    assert!(lines[0]
        .starts_with("run,spring_k_n_per_mm,drive_alpha_dot_rad_s,k_n_per_mm,alpha_dot_rad_s"));
    // last axis fastest; KE_i rises with the hand speed at each spring
    let ke = |l: &str| l.split(',').nth(7).unwrap().parse::<f64>().unwrap();
    assert!(ke(lines[1]) < ke(lines[2]) && ke(lines[2]) < ke(lines[3]));
    assert!(
        ke(lines[2]) < ke(lines[5]),
        "a stiffer spring gives more KE_i"
    );
}

fn bad(text: &str) -> String {
    // A directory of its own per call: the tests that call this run in parallel.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let d = scratch("rocker", &format!("bad-{n}"));
    let f = d.join("bad.toml");
    std::fs::write(&f, text).unwrap();
    let o = station()
        .args(["rocker", "run"])
        .arg(&f)
        .arg("--out")
        .arg(&d)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{text}");
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(e.starts_with(&format!("error: {}:", f.display())), "{e}");
    e
}

#[test]
fn bad_files_say_where_and_what() {
    let e = bad("[spring]\nk_n_per_mm = 9\n");
    assert!(
        e.contains("bad.toml:2:14: spring.k_n_per_mm = 9 is outside the allowed range [0.3, 6]"),
        "{e}"
    );
    let e = bad("[spring]\nk_nn = 1\n");
    assert!(e.contains(":2:8: spring.k_nn is not a known key"), "{e}");
    let e = bad("[sprung]\nk = 1\n");
    assert!(e.contains("sprung"), "{e}");
    let e = bad("[drive]\nalpha_dot_rad_s = \"fast\"\n");
    assert!(e.contains("drive.alpha_dot_rad_s must be a number"), "{e}");
    let e = bad("[drive]\nactuator = \"foot\"\n");
    assert!(e.contains("drive.actuator = \"foot\" is not one of"), "{e}");
    let e = bad("[spring]\nfree_length_mm = [8.73, 5.1]\n");
    assert!(
        e.contains(":2:18: spring.free_length_mm gives an invalid switch"),
        "{e}"
    );
    let e = bad("[optimise]\nk_n_per_mm = [3, 1]\n");
    assert!(e.contains("optimise.k_n_per_mm must be [min, max]"), "{e}");
    let e = bad("[spring\n");
    assert!(e.contains("bad.toml:1:"), "{e}");
}

#[test]
fn io_errors_exit_1_naming_the_path() {
    let d = scratch("rocker", "io");
    let blocker = d.join("file");
    std::fs::write(&blocker, "x").unwrap();
    let o = station()
        .args(["rocker", "run", "-q"])
        .arg(root().join("switches/switch1.toml"))
        .arg("--out")
        .arg(blocker.join("sub"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains(&blocker.display().to_string()));
    let o = station()
        .args(["rocker", "run"])
        .arg(d.join("missing.toml"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.toml: cannot read the file"));
}

#[test]
fn optimise_beats_the_standard_switch_and_writes_a_switch_file() {
    let out = scratch("rocker", "opt");
    let o = station()
        .args(["rocker", "optimise", "-q"])
        .arg(root().join("switches/optimise.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("optimise.json")).unwrap()).unwrap();
    let best = &j["optimised"];
    let std = &j["standard"];
    assert!(best["ke_impact_j"].as_f64().unwrap() < std["ke_impact_j"].as_f64().unwrap());
    assert!(
        best["f1_pivot_n"].as_f64().unwrap()
            >= j["constraints"]["f1_pivot_n_min"].as_f64().unwrap() - 1e-9
    );
    assert!(
        best["f2_main_n"].as_f64().unwrap()
            >= j["constraints"]["f2_main_n_min"].as_f64().unwrap() - 1e-9
    );
    assert_eq!(best["outcome"], "impact");
    // optimised.toml is a switch file that runs to the same KE_i
    let run_out = scratch("rocker", "opt-run");
    let o = station()
        .args(["rocker", "run", "-q"])
        .arg(out.join("optimised.toml"))
        .arg("--out")
        .arg(&run_out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let runs = std::fs::read_to_string(run_out.join("runs.csv")).unwrap();
    let ke: f64 = runs
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .nth(5)
        .unwrap()
        .parse()
        .unwrap();
    assert!((ke / best["ke_impact_j"].as_f64().unwrap() - 1.0).abs() < 1e-3);
    // deterministic
    let out2 = scratch("rocker", "opt2");
    station()
        .args(["rocker", "optimise", "-q"])
        .arg(root().join("switches/optimise.toml"))
        .arg("--out")
        .arg(&out2)
        .status()
        .unwrap();
    assert_eq!(
        std::fs::read_to_string(out.join("optimised.toml")).unwrap(),
        std::fs::read_to_string(out2.join("optimised.toml")).unwrap()
    );
}

#[test]
fn the_shipped_switch_files_run() {
    for f in [
        "switch1.toml",
        "switch2.toml",
        "switch3.toml",
        "sweep-spring-speed.toml",
    ] {
        let out = scratch("rocker", f);
        let o = station()
            .args(["rocker", "run", "-q"])
            .arg(root().join("switches").join(f))
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{f}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

#[test]
fn sweep_sizes_are_counted_without_overflow_and_bounded() {
    use contact_station::rocker::file::{key_defs, Target};
    // 16 keys of 16 values each: 2^64 runs, which a usize product wraps to 0.
    let mut sections: std::collections::BTreeMap<&str, String> = Default::default();
    let defs = key_defs();
    let keys = defs
        .iter()
        .filter(|d| !matches!(d.target, Target::EFixed | Target::Stack))
        .take(16);
    for d in keys {
        let (sec, key) = d.name.split_once('.').unwrap();
        let values: Vec<String> = (0..16)
            .map(|i| {
                format!(
                    "{:e}",
                    d.min
                        + (d.max - d.min) * f64::from(i) / 15.0 * 0.999
                        + (d.max - d.min) * 0.0005
                )
            })
            .collect();
        let entry = sections.entry(sec).or_default();
        entry.push_str(&format!("{key} = [{}]\n", values.join(", ")));
    }
    let text: String = sections
        .iter()
        .map(|(s, body)| format!("[{s}]\n{body}"))
        .collect();
    assert_eq!(text.matches(" = [").count(), 16, "{text}");
    let e = bad(&text);
    assert!(
        e.contains("the sweep has more than 1.8e19 runs; at most 100000 are allowed"),
        "{e}"
    );
    assert!(!e.contains("panicked"), "{e}");
    // Within usize but above the bound: named with its count.
    let e = bad("[spring]\nk_n_per_mm = [1, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2]\n[drive]\nalpha_dot_rad_s = [10, 11, 12, 13, 14, 15, 16, 17, 18, 19]\n[friction]\nmu_blade = [0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1]\nmu_bore = [0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1]\n[solver]\nrtol = [1e-8, 1e-9, 1e-10, 1e-11, 1e-7, 1e-6, 1e-5, 2e-8, 3e-8, 4e-8]\n");
    assert!(
        e.contains("the sweep has 110000 runs; at most 100000 are allowed"),
        "{e}"
    );
}

/// `(min, max)` of a range as docs/rocker.md writes it: `10-20`, `-0.05 … -0.002`, `5e-9 … 1e-7`.
fn doc_range(text: &str) -> Option<(f64, f64)> {
    let text = text.split([',', ';']).next()?.trim();
    let (lo, hi) = match text.split_once('…') {
        Some(pair) => pair,
        None => {
            // The separating hyphen: not a leading sign, not an exponent's.
            let b = text.as_bytes();
            let at = (1..b.len()).find(|&i| b[i] == b'-' && b[i - 1] != b'e')?;
            (&text[..at], &text[at + 1..])
        }
    };
    Some((lo.trim().parse().ok()?, hi.trim().parse().ok()?))
}

/// Every `key (range)` of docs/rocker.md's key table, as `section.key` and its range.
fn documented_ranges() -> Vec<(String, (f64, f64))> {
    let doc = std::fs::read_to_string(root().join("docs/rocker.md")).unwrap();
    let mut out = Vec::new();
    for row in doc.lines().filter(|l| l.starts_with("| `[")) {
        let mut cols = row.split('|').map(str::trim).filter(|c| !c.is_empty());
        let section = cols.next().unwrap().trim_matches(['`', '[', ']']);
        let keys = cols.next().unwrap();
        // `a`, `b` (range) `c` (range) ...: the keys before a parenthesis share its range.
        let mut pending: Vec<String> = Vec::new();
        let mut rest = keys;
        while let Some(i) = rest.find(['`', '(']) {
            if rest.as_bytes()[i] == b'`' {
                let after = &rest[i + 1..];
                let end = after.find('`').unwrap();
                let name = &after[..end];
                if name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                    pending.push(format!("{section}.{name}"));
                }
                rest = &after[end + 1..];
            } else {
                let after = &rest[i + 1..];
                let end = after.find(')').unwrap();
                if let Some(r) = doc_range(&after[..end]) {
                    out.extend(pending.drain(..).map(|k| (k, r)));
                }
                pending.clear();
                rest = &after[end + 1..];
            }
        }
    }
    out
}

#[test]
fn the_documented_ranges_are_the_parsers() {
    use contact_station::rocker::file::key_defs;
    let documented = documented_ranges();
    let defs = key_defs();
    for d in &defs {
        let Some((_, (lo, hi))) = documented.iter().find(|(k, _)| k == d.name) else {
            panic!("{} is not in docs/rocker.md's key table", d.name);
        };
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
        assert!(
            same(*lo, d.min) && same(*hi, d.max),
            "{}: docs/rocker.md says {lo} to {hi}, the parser takes {} to {}",
            d.name,
            d.min,
            d.max
        );
    }
    for (k, _) in &documented {
        assert!(
            defs.iter().any(|d| d.name == k),
            "docs/rocker.md documents {k}, which the parser does not know"
        );
    }
    assert_eq!(documented.len(), defs.len());
    // Both ends of every range are accepted, just outside refused (at its place, with the range).
    for d in &defs {
        let (sec, key) = d.name.split_once('.').unwrap();
        for v in [d.min, d.max] {
            let text = format!("[{sec}]\n{key} = {v:e}\n");
            if let Err(e) = contact_station::rocker::file::SwitchFile::parse(&text, "s.toml") {
                // A bound of one key may not make a valid switch with the standard one's others:
                // that is the combination check, never the range.
                assert!(
                    !e.to_string().contains("outside the allowed range"),
                    "{text}: {e}"
                );
            }
        }
        let out = if d.max > 0.0 {
            d.max * 1.01
        } else {
            d.max * 0.99
        };
        let text = format!("[{sec}]\n{key} = {out:e}\n");
        let e = contact_station::rocker::file::SwitchFile::parse(&text, "s.toml").unwrap_err();
        assert!(
            e.to_string().contains("outside the allowed range"),
            "{text}: {e}"
        );
    }
}

#[test]
fn a_documented_bound_is_accepted_and_alternatives_are_refused_together() {
    let out = scratch("rocker", "bounds");
    for angle in ["5.7", "22.9"] {
        let f = out.join("a.toml");
        std::fs::write(&f, format!("[geometry]\nstatic_angle_deg = {angle}\n")).unwrap();
        let o = station()
            .args(["rocker", "run", "-q"])
            .arg(&f)
            .arg("--out")
            .arg(out.join(format!("o-{angle}")))
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{angle}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let e = bad("[spring]\ne_mm = 5.76\nstack_mm = 7.78\n");
    assert!(
        e.contains("bad.toml:3:12: spring.stack_mm and spring.e_mm (line 2) are alternatives"),
        "{e}"
    );
    let e = bad("[spring]\nstack_mm = [7, 7.78]\ne_mm = 5.76\n");
    assert!(
        e.contains("bad.toml:3:8: spring.e_mm and spring.stack_mm (line 2) are alternatives"),
        "{e}"
    );
}
