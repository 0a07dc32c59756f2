//! `station run --resume DIR`: runs killed with SIGKILL at random moments
//! and at every step of a checkpoint write, in both experiments and during resumes, end with the
//! files of an uninterrupted run, byte for byte (summary.json but its wall-clock fields); and every
//! refusal names its file and reason.

mod common;

use common::{output, scratch, station, stderr};
use rand::{RngExt, SeedableRng};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Duration;

const EXP1: &str = r#"
name = "resume-exp1"
experiment = "exp1"
seed = 21
[rig]
stop_mm = [0.5, 1.0]
[sequence]
cycles = 6
mechanical_per_cycle = 2
electrical_per_cycle = 2
additional_ops = 1
cooldown_s = 0.5
[output]
trace_ops = [6, 30]
"#;

const EXP2: &str = r#"
name = "resume-exp2"
experiment = "exp2"
seed = 4
[sequence]
cycles = 600
record_every = 10
resistance_every = 25
cooldown_s = 0.5
# The limit judge's counters must survive a kill too: about half the rows are flagged, and the
# stop bound counts without being reached.
[limits]
arc_energy_j = { max = 0.3 }
total_bounce_ms = { max = 1.8, action = "stop", total = 1000 }
"#;

/// Every file of a finished run but the lock and the marker, summary.json without its wall-clock
/// fields; the marker (which hashes summary.json, wall clock and all) must list each file as it is.
fn results(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut m = BTreeMap::new();
    let marker = contact_station::marker::Marker::read(dir).unwrap().unwrap();
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        let bytes = std::fs::read(dir.join(&name)).unwrap();
        if name != ".station.lock" && name != ".station-results" {
            assert!(
                marker.proves(dir, &name),
                "{name} is not in the marker as it is"
            );
        }
        match name.as_str() {
            ".station.lock" | ".station-results" => {}
            "summary.json" => {
                let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
                let o = v.as_object_mut().unwrap();
                o.remove("wall_time_s");
                o.remove("speedup");
                m.insert(name, serde_json::to_vec(&v).unwrap());
            }
            _ => {
                m.insert(name, bytes);
            }
        }
    }
    m
}

fn write_campaign(dir: &Path, text: &str) -> String {
    let p = dir.join("campaign.toml");
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn reference(base: &Path, file: &str) -> BTreeMap<String, Vec<u8>> {
    let out = base.join("reference");
    let o = output(&["run", file, "--out", out.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = results(&out);
    assert!(
        !r.contains_key(".station-checkpoint"),
        "a finished run keeps no checkpoint"
    );
    r
}

/// `station run` (or `--resume`) in `out`, killed (SIGKILL) after `kill_ms`; true when it ran
/// to its end first.
fn run_killed(file: &str, out: &Path, resume: bool, kill_ms: u64, every: &str) -> bool {
    let mut cmd = station();
    if resume {
        cmd.args(["run", "--resume", out.to_str().unwrap()]);
    } else {
        cmd.args(["run", file, "--out", out.to_str().unwrap()]);
    }
    let mut child = cmd
        .args(["-q", "--checkpoint-every", every])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(kill_ms));
    if let Ok(Some(status)) = child.try_wait() {
        return status.success();
    }
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();
    false
}

/// Resumes until the run has finished (a fresh run when it was killed before its marker).
fn finish(file: &str, out: &Path) {
    if out.join("summary.json").exists() {
        return;
    }
    let o = if out.join(".station-results").exists() {
        output(&["run", "--resume", out.to_str().unwrap(), "-q"])
    } else {
        output(&["run", file, "--out", out.to_str().unwrap(), "-q"])
    };
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Random SIGKILLs: `trials` runs, each killed at a random moment, then resumed and killed again
/// at random (sometimes during the resume), until a resume completes. Returns the kills.
fn random_kills(name: &str, text: &str, min_kills: u32, seed: u64) -> u32 {
    let base = scratch("resume", name);
    let file = write_campaign(&base, text);
    let started = std::time::Instant::now();
    let want = reference(&base, &file);
    // Kill moments spread over the uninterrupted run's own wall time (a busy machine runs slower,
    // so trials go on until enough kills have landed, within a bound).
    let run_ms = (started.elapsed().as_millis() as u64).max(20);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut kills = 0;
    let mut t = 0;
    while kills < min_kills && t < 6 * min_kills {
        let out = base.join(format!("trial-{t}"));
        t += 1;
        let mut resume = false;
        for _ in 0..3 {
            let ms = rng.random_range(1..=run_ms.saturating_mul(9) / 10 + 1);
            if run_killed(
                &file,
                &out,
                resume && out.join(".station-results").exists(),
                ms,
                "7",
            ) {
                break;
            }
            kills += 1;
            resume = true;
            if !rng.random_bool(0.5) {
                break;
            }
        }
        finish(&file, &out);
        assert_eq!(results(&out), want, "{name} trial {t}");
    }
    let _ = std::fs::remove_dir_all(&base);
    kills
}

/// Deterministic kills at each step of the `n`-th checkpoint write, then again during the resume.
fn hook_kills(name: &str, text: &str) {
    let base = scratch("resume", name);
    let file = write_campaign(&base, text);
    let want = reference(&base, &file);
    for (i, stage) in ["tmp", "synced", "renamed", "done"].iter().enumerate() {
        let out = base.join(format!("hook-{stage}"));
        let n = format!("{}:{stage}", i + 2);
        let o = station()
            .args(["run", &file, "--out", out.to_str().unwrap(), "-q"])
            .args(["--checkpoint-every", "5"])
            .env("STATION_CRASH_AT_CHECKPOINT", &n)
            .output()
            .unwrap();
        assert!(!o.status.success(), "{stage}: the hook aborts");
        assert!(!out.join("summary.json").exists());
        // Killed again while resuming, at its first checkpoint's rename.
        let o = station()
            .args(["run", "--resume", out.to_str().unwrap(), "-q"])
            .args(["--checkpoint-every", "5"])
            .env("STATION_CRASH_AT_CHECKPOINT", "1:renamed")
            .output()
            .unwrap();
        assert!(!o.status.success(), "{stage}: the resume is aborted too");
        finish(&file, &out);
        assert_eq!(results(&out), want, "{name} {stage}");
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn exp1_killed_at_random_resumes_byte_for_byte() {
    let kills = random_kills("rand1", EXP1, 10, 1);
    assert!(kills >= 10, "{kills} kills");
}

#[test]
fn exp2_killed_at_random_resumes_byte_for_byte() {
    let kills = random_kills("rand2", EXP2, 10, 2);
    assert!(kills >= 10, "{kills} kills");
}

#[test]
fn killed_while_writing_a_checkpoint_resumes_byte_for_byte() {
    hook_kills("hook1", EXP1);
    hook_kills("hook2", EXP2);
}

#[test]
fn killed_before_the_first_checkpoint_starts_again() {
    let base = scratch("resume", "early");
    let file = write_campaign(&base, EXP1);
    let want = reference(&base, &file);
    let out = base.join("early");
    let o = station()
        .args(["run", &file, "--out", out.to_str().unwrap(), "-q"])
        .args(["--checkpoint-every", "10"])
        .env("STATION_CRASH_AT_CHECKPOINT", "1:tmp")
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(!out.join(".station-checkpoint").exists());
    finish(&file, &out);
    assert_eq!(results(&out), want);
    let _ = std::fs::remove_dir_all(&base);
}

/// A killed run in `out` with a checkpoint.
fn killed_run(base: &Path, file: &str) -> std::path::PathBuf {
    let out = base.join("killed");
    let o = station()
        .args(["run", file, "--out", out.to_str().unwrap(), "-q"])
        .args(["--checkpoint-every", "3"])
        .env("STATION_CRASH_AT_CHECKPOINT", "2:done")
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(out.join(".station-checkpoint").exists());
    out
}

fn refused(args: &[&str], code: i32, says: &str) {
    let o = output(args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {e}");
    assert!(e.contains(says), "{args:?}: {e}");
}

#[test]
fn resume_refuses_what_it_cannot_continue() {
    let base = scratch("resume", "refuse");
    let file = write_campaign(&base, EXP1);
    let out = killed_run(&base, &file);
    let dir = out.to_str().unwrap();
    // Another campaign (another seed) than the directory's.
    refused(
        &["run", &file, "--seed", "5", "--resume", dir],
        2,
        "holds a run of campaign",
    );
    // A directory that holds no run.
    let empty = base.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    refused(
        &["run", "--resume", empty.to_str().unwrap()],
        2,
        "holds no run to resume",
    );
    // In use by another run: exit 4.
    let lock = std::fs::File::create(out.join(".station.lock")).unwrap();
    fs4::FileExt::try_lock(&lock).unwrap();
    refused(&["run", "--resume", dir], 4, "in use by another run");
    drop(lock);
    // A corrupt checkpoint, and one of another program version.
    let cp = out.join(".station-checkpoint");
    let good = std::fs::read(&cp).unwrap();
    let mut bad = good.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 0x40;
    std::fs::write(&cp, &bad).unwrap();
    refused(
        &["run", "--resume", dir],
        2,
        ".station-checkpoint: the file is corrupt",
    );
    std::fs::write(&cp, &good[..good.len() / 3]).unwrap();
    refused(&["run", "--resume", dir], 2, "corrupt or cut short");
    let version = other_version(&good);
    std::fs::write(&cp, version).unwrap();
    refused(&["run", "--resume", dir], 2, "written by station 9.");
    // The good one continues, and then the run has finished.
    std::fs::write(&cp, &good).unwrap();
    let o = output(&["run", "--resume", dir, "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!cp.exists());
    refused(&["run", "--resume", dir], 2, "has finished");
    let _ = std::fs::remove_dir_all(&base);
}

/// `bytes` as written by program version 9.x (same length, CRC recomputed).
fn other_version(bytes: &[u8]) -> Vec<u8> {
    let me = format!("station {}", env!("CARGO_PKG_VERSION"));
    let at = bytes
        .windows(me.len())
        .position(|w| w == me.as_bytes())
        .expect("the program version is in the header");
    let mut v = bytes[..bytes.len() - 8].to_vec();
    v[at + "station ".len()] = b'9';
    let crc = crc::Crc::<u64>::new(&crc::CRC_64_XZ).checksum(&v);
    v.extend_from_slice(&crc.to_le_bytes());
    v
}

/// A run of `file` in `base/name` killed (by the test hook) after its `n`-th checkpoint.
fn killed_at(base: &Path, name: &str, file: &str, n: u32) -> std::path::PathBuf {
    let out = base.join(name);
    let o = station()
        .args(["run", file, "--out", out.to_str().unwrap(), "-q"])
        .args(["--checkpoint-every", "3"])
        .env("STATION_CRASH_AT_CHECKPOINT", format!("{n}:done"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    out
}

#[test]
fn a_resume_refused_for_its_files_exits_2_naming_the_file() {
    let base = scratch("resume", "codes");
    let file = write_campaign(&base, EXP1);
    // A checkpoint of a later point of the same campaign than the CSVs.
    let early = killed_at(&base, "early", &file, 1);
    let late = killed_at(&base, "late", &file, 4);
    let cp = ".station-checkpoint";
    std::fs::copy(late.join(cp), early.join(cp)).unwrap();
    let dir = early.to_str().unwrap();
    refused(&["run", "--resume", dir], 2, "shorter than the");
    // The CSVs cut short, or deleted.
    let dir = late.to_str().unwrap();
    let ops = late.join("operations.csv");
    let text = std::fs::read(&ops).unwrap();
    std::fs::write(&ops, &text[..40]).unwrap();
    refused(&["run", "--resume", dir], 2, "operations.csv is 40 bytes");
    std::fs::remove_file(&ops).unwrap();
    refused(&["run", "--resume", dir], 2, "operations.csv is missing");
    std::fs::write(&ops, &text).unwrap();
    // A checkpoint that is a directory, /dev/zero or a FIFO: refused at once.
    let good = std::fs::read(late.join(cp)).unwrap();
    std::fs::remove_file(late.join(cp)).unwrap();
    std::fs::create_dir(late.join(cp)).unwrap();
    refused(
        &["run", "--resume", dir],
        2,
        "not a regular file (a directory)",
    );
    std::fs::remove_dir(late.join(cp)).unwrap();
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("/dev/zero", late.join(cp)).unwrap();
        refused(
            &["run", "--resume", dir],
            2,
            ".station-checkpoint: not a regular file",
        );
        std::fs::remove_file(late.join(cp)).unwrap();
        if common::mkfifo(&late.join(cp)) {
            let (o, hung) = common::output_within(&["run", "--resume", dir, "-q"], 30);
            assert!(!hung, "a FIFO checkpoint hangs the resume");
            assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
            assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
            std::fs::remove_file(late.join(cp)).unwrap();
        }
    }
    // Put back, the run continues.
    std::fs::write(late.join(cp), good).unwrap();
    let o = output(&["run", "--resume", dir, "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&base);
}

/// Waits for `path` to appear (at most 60 s).
fn wait_for(path: &Path) {
    let t = std::time::Instant::now();
    while !path.exists() {
        assert!(
            t.elapsed() < Duration::from_secs(60),
            "{} never appeared",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[cfg(unix)]
#[test]
fn a_stop_signal_is_an_operator_stop_that_resumes_byte_for_byte() {
    let base = scratch("resume", "signal");
    let file = write_campaign(&base, &EXP1.replace("cycles = 6", "cycles = 400"));
    let expect = reference(&base, &file);
    for sig in ["INT", "TERM"] {
        let out = base.join(sig);
        let child = station()
            .args(["run", &file, "--out", out.to_str().unwrap(), "-q"])
            .args(["--checkpoint-every", "20"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        wait_for(&out.join(".station-checkpoint"));
        let killed = std::process::Command::new("kill")
            .args([&format!("-{sig}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(3), "SIG{sig}: {}", stderr(&o));
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(
            summary["status"], "stopped: stopped by the operator",
            "SIG{sig}"
        );
        assert_eq!(summary["verdict"]["verdict"], "incomplete");
        assert!(summary["operations"].as_u64().unwrap() < 1600);
        assert!(
            out.join(".station-checkpoint").exists(),
            "kept for --resume"
        );
        let o = output(&["run", "--resume", out.to_str().unwrap(), "-q"]);
        assert!(o.status.success(), "SIG{sig}: {}", stderr(&o));
        assert!(
            results(&out) == expect,
            "SIG{sig}: not the uninterrupted run's files"
        );
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_checkpoint_is_small() {
    // docs/resume.md, "Cost": about 4 KB for the default campaign.
    let base = scratch("resume", "size");
    let out = base.join("o");
    let o = station()
        .args([
            "run",
            "--out",
            out.to_str().unwrap(),
            "-q",
            "--checkpoint-every",
            "150",
        ])
        .env("STATION_CRASH_AT_CHECKPOINT", "1:done")
        .output()
        .unwrap();
    assert!(!o.status.success());
    let len = std::fs::metadata(out.join(".station-checkpoint"))
        .unwrap()
        .len();
    assert!((1_000..8_000).contains(&len), "{len} bytes");
    let _ = std::fs::remove_dir_all(&base);
}
