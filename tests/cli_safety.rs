//! End-to-end tests of the `station` binary for issue 9, "runs that keep users' files safe": closed
//! terminals and pipes, exit codes, one run per output directory, no stale results, I/O errors that
//! name their path.

use contact_station::exit;
use contact_station::outdir::{is_station_file, OutDir, LOCK_FILE};
use std::collections::BTreeSet;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn station() -> Command {
    Command::new(env!("CARGO_BIN_EXE_station"))
}

fn output(args: &[&str]) -> Output {
    station().args(args).output().expect("station binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("station-safety-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn campaign(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("campaigns")
        .join(name)
        .display()
        .to_string()
}

/// ci-short.toml with `cycles = 2` replaced.
fn ci_short_with(dir: &Path, file: &str, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(campaign("ci-short.toml"))
        .unwrap()
        .replace(from, to);
    let p = dir.join(file);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn rows(path: &Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count() - 1
}

/// The files of `dir`, hidden ones (lock, marker) left out.
fn listing(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect()
}

#[test]
fn a_table_piped_into_a_reader_that_stops_still_completes_the_run() {
    let dir = scratch("pipe");
    let file = ci_short_with(&dir, "c.toml", "cycles = 2", "cycles = 20");
    let out = dir.join("o");
    let mut child = station()
        .args(["run", &file, "--table", "--out", out.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // What `| head -2` does: read two lines, then close the pipe while the run goes on.
    let mut reader = BufReader::new(child.stdout.take().unwrap());
    for _ in 0..2 {
        let mut line = String::new();
        reader.read_line(&mut line).unwrap();
        assert!(!line.is_empty());
    }
    drop(reader);
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked") && !err.contains("error"), "{err}");
    assert_eq!(summary(&out)["status"], "completed");
    assert_eq!(rows(&out.join("operations.csv")), 200, "every row written");
    assert!(out.join("bounce_times.svg").exists() && out.join("trace_6.svg").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_stdout_or_stderr_is_an_error_message_or_nothing_never_a_panic() {
    let full = || {
        std::fs::File::options()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    let o = station()
        .args(["check", &campaign("ci-short.toml")])
        .stdout(full())
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("error: writing to standard output: No space left on device"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");

    let dir = scratch("full");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "experiment = 1\n").unwrap();
    let o = station()
        .args(["check", bad.to_str().unwrap()])
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "bad file, stderr gone: still exit 2"
    );
    // A run whose summary cannot be printed still writes all its results, then reports exit 1.
    let out = dir.join("o");
    let o = station()
        .args([
            "run",
            &campaign("ci-short.toml"),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(full())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(summary(&out)["status"], "completed");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn exit_codes_are_documented_in_help_and_readme() {
    let o = output(&["--help"]);
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(help.contains(exit::HELP), "{help}");
    let o = output(&["run", "--help"]);
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(
        help.contains(exit::HELP) && help.contains("--replace"),
        "{help}"
    );
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    assert!(
        readme.contains("## Exit codes"),
        "README has an exit-code table"
    );
    for e in [
        exit::Exit::Completed,
        exit::Exit::Io,
        exit::Exit::BadInput,
        exit::Exit::Stopped,
        exit::Exit::Busy,
    ] {
        assert!(
            readme.contains(&format!("| {} |", e.code())),
            "README's table lacks code {}",
            e.code()
        );
    }
}

#[test]
fn a_second_run_into_a_directory_in_use_is_refused_at_once() {
    let dir = scratch("lock");
    let out = dir.join("o");
    // Held by this process, through the same lock a run takes.
    let held = OutDir::prepare(&out, false).unwrap();
    let start = Instant::now();
    let o = output(&[
        "run",
        &campaign("ci-short.toml"),
        "--out",
        out.to_str().unwrap(),
        "--replace",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(4), "{err}");
    assert!(
        err.contains(&format!("{} is in use by another run", out.display())),
        "{err}"
    );
    assert!(start.elapsed() < Duration::from_secs(20), "refused at once");
    assert!(!out.join("operations.csv").exists(), "nothing written");
    drop(held);

    // Two real runs: the second is refused while the first goes on, and the first is not disturbed.
    let long = ci_short_with(&dir, "long.toml", "cycles = 2", "cycles = 100000");
    let out = dir.join("two");
    let mut first = station()
        .args(["run", &long, "--out", out.to_str().unwrap(), "--quiet"])
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !out.join("operations.csv").exists() && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = output(&["run", &long, "--out", out.to_str().unwrap(), "--replace"]);
    first.kill().unwrap();
    first.wait().unwrap();
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    let ops = std::fs::read_to_string(out.join("operations.csv")).unwrap();
    let mut seen = BTreeSet::new();
    for l in ops.lines().skip(1) {
        assert!(
            seen.insert(l.split(',').next().unwrap().to_string()),
            "rows of one run only"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_used_directory_is_refused_and_replace_leaves_no_stale_file() {
    let dir = scratch("replace");
    let out = dir.join("o");
    let o_str = out.to_str().unwrap().to_string();
    let first = ci_short_with(&dir, "first.toml", "trace_ops = [6]", "trace_ops = [6, 12]");
    let o = output(&["run", &first, "--out", &o_str, "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(out.join("trace_12.svg").exists());
    std::fs::write(out.join("notes.txt"), "my notes").unwrap();
    std::fs::create_dir(out.join("trace_7.csv")).unwrap(); // a directory is never removed

    let before = std::fs::read(out.join("operations.csv")).unwrap();
    let o = output(&[
        "run",
        &campaign("ci-short.toml"),
        "--out",
        &o_str,
        "--quiet",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!("{o_str} holds the results of an earlier run"))
            && err.contains("--replace"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(out.join("operations.csv")).unwrap(),
        before,
        "untouched"
    );

    let o = output(&[
        "run",
        &campaign("ci-short.toml"),
        "--out",
        &o_str,
        "--quiet",
        "--replace",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!out.join("trace_12.svg").exists() && !out.join("trace_12.csv").exists());
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "my notes"
    );
    assert!(out.join("trace_7.csv").is_dir());
    // What is left is exactly what this run lists, plus the user's own entries.
    let listed: BTreeSet<String> = summary(&out)["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    let mut expect = listed.clone();
    expect.insert("notes.txt".into());
    expect.insert("trace_7.csv".into());
    assert_eq!(listing(&out), expect);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_file_a_run_writes_is_one_replace_removes() {
    let dir = scratch("known");
    for (file, out) in [
        (campaign("ci-short.toml"), dir.join("a")),
        (
            ci_short_with(
                &dir,
                "w.toml",
                "[output]",
                "[[fault]]\nkind = \"weld\"\nat_op = 3\n[output]",
            ),
            dir.join("b"),
        ),
    ] {
        let o = output(&["run", &file, "--out", out.to_str().unwrap(), "--quiet"]);
        assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
        for e in std::fs::read_dir(&out).unwrap() {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(
                name == LOCK_FILE || is_station_file(&name),
                "{name} is written by a run but not known to outdir::is_station_file"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_empty_existing_directory_is_used_as_it_is() {
    let dir = scratch("empty");
    let o = output(&[
        "run",
        &campaign("ci-short.toml"),
        "--out",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(summary(&dir)["status"], "completed");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn io_errors_name_their_path() {
    let dir = scratch("io");
    let blocker = dir.join("a-file");
    std::fs::write(&blocker, "").unwrap();
    let out = blocker.join("results");
    let o = output(&[
        "run",
        &campaign("ci-short.toml"),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.starts_with(&format!(
            "error: creating the directory {}: ",
            out.display()
        )),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn seeds_beyond_the_file_formats_range_are_refused() {
    let dir = scratch("seed");
    let out = dir.join("o");
    let o = output(&[
        "run",
        &campaign("ci-short.toml"),
        "--out",
        out.to_str().unwrap(),
        "--seed",
        "18446744073709551615",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--seed") && err.contains("0..=9223372036854775807"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");
    let o = output(&[
        "run",
        &campaign("ci-short.toml"),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--seed",
        "9223372036854775807",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(summary(&out)["campaign"]["seed"], 9223372036854775807u64);
    std::fs::remove_dir_all(&dir).unwrap();
}
