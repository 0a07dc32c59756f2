//! End-to-end tests of the `station` binary: runs that keep users' files safe: closed
//! terminals and pipes, exit codes, one run per output directory, no stale results, I/O errors that
//! name their path, and campaign files that are refused (with file:line:col, key, type and range)
//! rather than read forever, run differently from what they say, or written outside `out/`.

mod common;

use common::{campaign, output, scratch, station, stderr};
use contact_station::exit;
use contact_station::marker::{Entry, Marker};
use contact_station::outdir::{OutDir, LOCK_FILE, MARKER_FILE};
use std::collections::BTreeSet;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// ci-short.toml with `cycles = 2` replaced.
fn ci_short_with(dir: &Path, file: &str, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(campaign("ci-short.toml"))
        .unwrap()
        .replace(from, to);
    let p = dir.join(file);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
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
    let dir = scratch("safety", "pipe");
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

    let dir = scratch("safety", "full");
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
    let dir = scratch("safety", "lock");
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
    let dir = scratch("safety", "replace");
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
fn every_file_a_run_writes_is_listed_in_its_marker() {
    let dir = scratch("safety", "known");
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
        assert!(matches!(o.status.code(), Some(0 | 5)), "{}", stderr(&o));
        let marker = Marker::read(&out).unwrap().unwrap();
        for e in std::fs::read_dir(&out).unwrap() {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            if name == LOCK_FILE || name == MARKER_FILE {
                continue;
            }
            assert!(
                marker
                    .entries()
                    .any(|(n, e)| n == name && matches!(e, Entry::File { .. }))
                    && marker.proves(&out, &name),
                "{name} is written by a run but its marker does not list it as it is"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_empty_existing_directory_is_used_as_it_is() {
    let dir = scratch("safety", "empty");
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
    let dir = scratch("safety", "io");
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
    let dir = scratch("safety", "seed");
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

/// `station check` on `text`, which must fail with exit 2; returns the message.
fn check_fails(dir: &Path, name: &str, text: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    let o = output(&["check", p.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{name}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn a_name_that_is_not_one_path_component_is_refused_before_anything_is_written() {
    let dir = scratch("safety", "name");
    let file = dir.join("up.toml");
    std::fs::write(
        &file,
        "experiment = \"exp1\"\nname = \"..\"\n[sequence]\ncycles = 1\n",
    )
    .unwrap();
    let cwd = dir.join("cwd");
    std::fs::create_dir(&cwd).unwrap();
    let o = station()
        .args(["run", file.to_str().unwrap(), "--quiet"])
        .current_dir(&cwd)
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("up.toml:2:8: key `name`: value \"..\" is not a valid name"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_dir(&cwd).unwrap().count(),
        0,
        "nothing written"
    );
    assert!(!dir.join("operations.csv").exists());
    check_fails(&dir, "dot.toml", b"experiment = \"exp1\"\nname = \".\"\n");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn settings_that_cannot_run_as_written_are_refused_with_the_reason() {
    let dir = scratch("safety", "as-written");
    let err = check_fails(
        &dir,
        "sweep.toml",
        b"experiment = \"exp1\"\n[rig]\nstop_mm = [0.5, 1, 2]\n[sequence]\ncycles = 2\n",
    );
    assert!(
        err.contains("sweep.toml:3:11: key `rig.stop_mm`: a sweep of 3 stop settings needs at least as many cycles, not 2"),
        "{err}"
    );
    for key in ["record_every", "resistance_every"] {
        let err = check_fails(
            &dir,
            "every.toml",
            format!("experiment = \"exp2\"\n[sequence]\ncycles = 10\n{key} = 50\n").as_bytes(),
        );
        assert!(
            err.contains(&format!(
                "every.toml:4:{}: key `sequence.{key}`: value 50 is out of range (allowed 1 to 10",
                key.len() + 4
            )),
            "{err}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn type_errors_name_the_key_the_type_and_the_range_and_cut_long_values() {
    let dir = scratch("safety", "types");
    let err = check_fails(
        &dir,
        "t.toml",
        b"experiment = \"exp1\"\n[sequence]\ncycles = 2.5\n",
    );
    assert!(
        err.contains("t.toml:3:10: key `sequence.cycles`: expected an integer (allowed 1 to 1000000), found float 2.5"),
        "{err}"
    );
    let err = check_fails(&dir, "r.toml", b"experiment = \"exp1\"\nrig = 3\n");
    assert!(
        err.contains("r.toml:2:7: key `rig`: expected a table [rig]"),
        "{err}"
    );
    let huge = format!(
        "experiment = \"exp1\"\nname = \"{}\"\n",
        "x".repeat(1_000_000)
    );
    let err = check_fails(&dir, "huge.toml", huge.as_bytes());
    assert!(
        err.len() < 400 && err.contains("xxxx…"),
        "{} chars",
        err.len()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn only_regular_files_under_the_size_cap_are_read() {
    let dir = scratch("safety", "input");
    let start = Instant::now();
    #[cfg(unix)]
    {
        let o = output(&["check", "/dev/zero"]);
        assert_eq!(o.status.code(), Some(2));
        assert!(
            stderr(&o).contains("/dev/zero: not a regular file"),
            "{}",
            stderr(&o)
        );
        let fifo = dir.join("fifo.toml");
        let made = Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let mut child = station()
                .args(["check", fifo.to_str().unwrap()])
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            let t = Instant::now();
            while child.try_wait().unwrap().is_none() && t.elapsed() < Duration::from_secs(20) {
                std::thread::sleep(Duration::from_millis(20));
            }
            let hung = child.try_wait().unwrap().is_none();
            if hung {
                child.kill().unwrap();
            }
            let o = child.wait_with_output().unwrap();
            assert!(!hung, "station check on a FIFO hangs");
            assert_eq!(o.status.code(), Some(2));
            assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
        }
    }
    let o = output(&["check", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("not a regular file (a directory)"),
        "{}",
        stderr(&o)
    );
    let big = dir.join("big.toml");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(contact_station::input::MAX_BYTES + 1)
        .unwrap();
    let o = output(&[
        "run",
        big.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("a campaign file is at most 1048576 bytes"),
        "{}",
        stderr(&o)
    );
    assert!(start.elapsed() < Duration::from_secs(30));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn garbage_files_exit_2_with_file_line_and_column() {
    let dir = scratch("safety", "garbage");
    let all_bytes: Vec<u8> = (0..=255u8).cycle().take(2000).collect();
    let mut lcg = 0x2545_f491_4f6c_dd1du64;
    let noise: Vec<u8> = (0..3000)
        .map(|_| {
            lcg = lcg
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (lcg >> 56) as u8
        })
        .collect();
    let cases: [(&str, &[u8]); 8] = [
        ("bytes.toml", &all_bytes),
        ("noise.toml", &noise),
        ("brackets.toml", b"experiment = \"exp1\"\n[[[[\n"),
        ("equals.toml", b"= = =\n"),
        ("nul.toml", b"experiment = \"exp1\"\n\0\0\0\n"),
        ("utf8.toml", b"experiment = \"exp1\"\nname = \"\xc3\x28\"\n"),
        ("unterminated.toml", b"experiment = \"exp1\n"),
        ("binary.toml", b"\x7fELF\x02\x01\x01\0\0\0\0\0\0\0\0\0"),
    ];
    for (name, bytes) in cases {
        let err = check_fails(&dir, name, bytes);
        let path = dir.join(name).display().to_string();
        let rest = err
            .strip_prefix(&format!("error: {path}:"))
            .unwrap_or_else(|| panic!("{name}: {err}"));
        let mut parts = rest.splitn(3, ':');
        let line = parts.next().unwrap();
        let col = parts.next().unwrap_or("");
        assert!(
            line.parse::<u32>().is_ok() && col.parse::<u32>().is_ok(),
            "{name}: no file:line:col in {err}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn result_file_errors_name_the_file() {
    use contact_station::output::Results;
    let dir = scratch("safety", "vanished");
    let out = dir.join("o");
    let r = Results::create(&out).unwrap();
    std::fs::remove_dir_all(&out).unwrap(); // the directory goes away under a running campaign
    let e = r.trace(6, 1e-6, 0, &[1.0], &[2.0]).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "creating {}: ",
            out.join(".trace_6.csv.tmp").display()
        )),
        "{e}"
    );
    let e = r.summary(&1).unwrap_err().to_string();
    assert!(
        e.contains(&out.join(".summary.json.tmp").display().to_string()),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_same_campaign_run_again_replaces_its_own_results() {
    let dir = scratch("safety", "rerun");
    let out = dir.join("o");
    let o_str = out.to_str().unwrap().to_string();
    let args = [
        "run",
        &campaign("ci-short.toml"),
        "--out",
        &o_str,
        "--quiet",
    ];
    let o = output(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let first = std::fs::read(out.join("operations.csv")).unwrap();
    // Named like a trace, but the station did not write it: it stays.
    std::fs::write(out.join("trace_99.csv"), "mine").unwrap();
    let o = output(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read(out.join("operations.csv")).unwrap(), first);
    assert_eq!(std::fs::read(out.join("trace_99.csv")).unwrap(), b"mine");
    // another seed is another campaign: refused without --replace
    let o = output(&[
        "run",
        &campaign("ci-short.toml"),
        "--out",
        &o_str,
        "--quiet",
        "--seed",
        "8",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
