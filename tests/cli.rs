//! End-to-end tests of the `station` binary: campaign checks, runs, outputs, determinism.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn station(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_station"))
        .args(args)
        .output()
        .expect("station binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("station-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn campaign(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("campaigns")
        .join(name)
        .display()
        .to_string()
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
        let out = station(&["check", &campaign(name)]);
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stdout).contains("ok"));
    }
}

#[test]
fn malformed_or_out_of_range_files_exit_2_naming_the_problem() {
    let dir = scratch("bad");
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
            let out = station(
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
    let out = station(&["check", dir.join("nope.toml").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read the file"));
    std::fs::remove_dir_all(&dir).unwrap();
}
