//! End of life: the shipped endurance campaign runs its pivot contacts until the
//! resistance limit stops it; the verdict, the row verdicts and the operations to end of life are
//! deterministic per seed and move the right way with the current (sooner) and the force (later).

mod common;

use common::{campaign, output, scratch, stderr};
use std::path::Path;

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// Runs `file` into `out`: its exit code and summary.
fn run(file: &str, out: &Path) -> (i32, serde_json::Value) {
    let o = output(&[
        "run",
        file,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--replace",
    ]);
    (o.status.code().unwrap_or(-1), summary(out))
}

/// The shipped campaign with another current and force (and room to reach end of life).
fn variant(dir: &Path, current_a: u32, force_n: f64) -> String {
    let text = std::fs::read_to_string(campaign("exp2-pivot-end-of-life.toml")).unwrap();
    let text = text
        .replace("current_a = 25", &format!("current_a = {current_a}"))
        .replace("force_n = 1.4", &format!("force_n = {force_n}"))
        .replace("cycles = 30000", "cycles = 60000");
    let p = dir.join(format!("eol-{current_a}-{force_n}.toml"));
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn ops_to_end_of_life(s: &serde_json::Value) -> u64 {
    assert_eq!(s["verdict"]["verdict"], "fail", "{}", s["verdict"]);
    assert_eq!(s["verdict"]["end_of_life"]["limit"], "resistance_mohm");
    s["verdict"]["operations_to_end_of_life"].as_u64().unwrap()
}

#[test]
fn the_shipped_campaign_fails_at_its_resistance_limit_the_same_way_every_time() {
    let dir = scratch("eol", "shipped");
    let file = campaign("exp2-pivot-end-of-life.toml");
    // `check` says what the firmware will judge.
    let o = output(&["check", &file]);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        said.contains("resistance_mohm <= 0.75: stop after 3 in a row"),
        "{said}"
    );
    assert!(
        said.contains("total_bounce_ms <= 5: flag the row"),
        "{said}"
    );
    let (code, s) = run(&file, &dir.join("a"));
    assert_eq!(code, 5, "a failed verdict exits 5: {s}");
    let n = ops_to_end_of_life(&s);
    assert!((5_000..20_000).contains(&n), "end of life at {n}");
    assert_eq!(s["operations"].as_u64(), Some(n), "stopped at end of life");
    assert_eq!(
        s["status"],
        "stopped: a stop limit was reached (end of life)"
    );
    // The firmware's word in the rows: the last three measurements exceed 0.75 mOhm, none before.
    let res = std::fs::read_to_string(dir.join("a/resistance.csv")).unwrap();
    let rows: Vec<Vec<&str>> = res
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let failing: Vec<&Vec<&str>> = rows.iter().filter(|r| r[5] == "fail").collect();
    assert_eq!(failing.len(), 3, "{res}");
    for r in &failing {
        assert_eq!(r[6], "resistance_mohm");
        assert!(r[4].parse::<f64>().unwrap() > 0.75);
    }
    assert_eq!(rows.last().unwrap()[0], n.to_string());
    assert_eq!(s["verdict"]["first_failure"]["op"].as_u64(), Some(n - 100));
    // The plot shows the limit and the failure point.
    let svg = std::fs::read_to_string(dir.join("a/resistance.svg")).unwrap();
    assert!(svg.contains("limit 0.750 mOhm"), "no limit line");
    assert!(
        svg.contains(&format!("end of life: operation {n}")),
        "no failure point"
    );
    // Same seed, same end of life, byte for byte; another seed, another one.
    let (_, again) = run(&file, &dir.join("b"));
    assert_eq!(again["verdict"], s["verdict"]);
    for f in ["operations.csv", "resistance.csv"] {
        assert_eq!(
            std::fs::read(dir.join("a").join(f)).unwrap(),
            std::fs::read(dir.join("b").join(f)).unwrap(),
            "{f}"
        );
    }
    let o = output(&[
        "run",
        &file,
        "--out",
        dir.join("c").to_str().unwrap(),
        "--quiet",
        "--seed",
        "8",
    ]);
    assert_eq!(o.status.code(), Some(5), "{}", stderr(&o));
    let other = summary(&dir.join("c"));
    assert!(ops_to_end_of_life(&other) > 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Operations to the resistance end of life of `file` at each of `seeds`, the runs that end at it
/// (a make on exposed copper may weld first: a random end, 2 of 12 seeds at 25 A).
fn resistance_ends(file: &str, out: &Path, seeds: &[u64]) -> Vec<u64> {
    let runs: Vec<_> = seeds
        .iter()
        .map(|seed| {
            let (file, out) = (file.to_string(), out.join(format!("s{seed}")));
            let seed = seed.to_string();
            std::thread::spawn(move || {
                let o = output(&[
                    "run",
                    &file,
                    "--out",
                    out.to_str().unwrap(),
                    "--quiet",
                    "--replace",
                    "--seed",
                    &seed,
                ]);
                assert_eq!(o.status.code(), Some(5), "{}", stderr(&o));
                summary(&out)
            })
        })
        .collect();
    runs.into_iter()
        .map(|r| r.join().expect("run thread"))
        .filter(|s| s["verdict"]["end_of_life"]["limit"] == "resistance_mohm")
        .map(|s| ops_to_end_of_life(&s))
        .collect()
}

#[test]
fn more_current_fails_sooner_and_more_force_later() {
    let dir = scratch("eol", "direction");
    let seeds = [1, 2, 3, 4, 5];
    let at = |current_a, force_n| {
        let file = variant(&dir, current_a, force_n);
        let mut ends =
            resistance_ends(&file, &dir.join(format!("o-{current_a}-{force_n}")), &seeds);
        assert!(ends.len() >= 3, "{current_a} A {force_n} N: {ends:?}");
        ends.sort_unstable();
        ends[ends.len() / 2]
    };
    let by_current: Vec<u64> = [20, 25, 30].iter().map(|&i| at(i, 1.4)).collect();
    println!("median ops to end of life at 20, 25, 30 A (1.4 N): {by_current:?}");
    assert!(by_current.windows(2).all(|w| w[1] < w[0]), "{by_current:?}");
    let stiff = at(25, 2.7);
    println!("at 25 A: 1.4 N {}, 2.7 N {stiff}", by_current[1]);
    assert!(stiff > by_current[1], "{stiff} vs {}", by_current[1]);
    std::fs::remove_dir_all(&dir).unwrap();
}
