//! What every subcommand prints, and how: a closed standard output (`| head -1`) lets the work go
//! on quietly with the command's own exit code, a full one (`> /dev/full`) is reported once at
//! the end (exit 1) after every result is written, and no path ever panics.
mod common;

use common::{root, scratch, station, stderr};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

/// A small sweep: two campaigns of two cycles.
const SWEEP: &str = "name = \"msg-sweep\"\nexperiment = \"exp1\"\nseed = 5\n\
[sequence]\ncycles = 2\nmechanical_per_cycle = 1\nelectrical_per_cycle = 1\n\
[sweep]\nstop_mm = [0.5, 1.5]\n";

/// The commands that print on standard output, with the result file each must still write.
fn commands(dir: &Path) -> Vec<(Vec<String>, Option<&'static str>)> {
    let sweep = dir.join("s.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let s = |p: &Path| p.display().to_string();
    let at = |name: &str| s(&dir.join(name));
    vec![
        (
            vec!["check".into(), s(&root().join("campaigns/ci-short.toml"))],
            None,
        ),
        (
            vec![
                "run".into(),
                s(&root().join("campaigns/ci-short.toml")),
                "--table".into(),
                "--out".into(),
                at("run"),
            ],
            Some("summary.json"),
        ),
        (
            vec!["sweep".into(), s(&sweep), "--out".into(), at("sweep")],
            Some("sweep.csv"),
        ),
        (
            vec![
                "rocker".into(),
                "run".into(),
                s(&root().join("switches/sweep-spring-speed.toml")),
                "--out".into(),
                at("rocker"),
            ],
            Some("summary.json"),
        ),
        (
            vec![
                "rocker".into(),
                "optimise".into(),
                s(&root().join("switches/optimise.toml")),
                "--out".into(),
                at("optimise"),
            ],
            Some("optimise.json"),
        ),
    ]
}

fn spawn(args: &[String], stdout: Stdio) -> Child {
    station()
        .args(args)
        .stdout(stdout)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The result file a command writes into its `--out` (the argument after it).
fn written(args: &[String], file: Option<&str>) -> bool {
    let Some(file) = file else { return true };
    let out = args.iter().position(|a| a == "--out").unwrap() + 1;
    let path = Path::new(&args[out]).join(file);
    path.metadata().map(|m| m.len() > 0).unwrap_or(false)
}

fn no_panic(o: &Output, what: &str) {
    let err = stderr(o);
    assert!(
        !err.contains("panicked") && !err.contains("internal error"),
        "{what}: {err}"
    );
}

#[test]
fn a_reader_that_goes_away_leaves_the_work_and_the_exit_code_alone() {
    let dir = scratch("messages", "closed");
    for (args, file) in commands(&dir) {
        // `| head -1`: one line read, then the pipe closed while the command goes on.
        let mut child = spawn(&args, Stdio::piped());
        let mut reader = BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        reader.read_line(&mut line).unwrap();
        assert!(!line.is_empty(), "{args:?} printed nothing");
        drop(reader);
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        no_panic(&o, &format!("{args:?}"));
        assert!(written(&args, file), "{args:?}: {file:?} not written");

        // The pipe closed before the first line: every line the command prints meets it.
        let mut child = spawn(&args, Stdio::piped());
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        no_panic(&o, &format!("{args:?}, closed at once"));
        assert!(
            stderr(&o).lines().all(|l| !l.starts_with("error")),
            "{}",
            stderr(&o)
        );
        assert!(written(&args, file), "{args:?}: {file:?} not written");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(target_os = "linux")]
fn full() -> std::fs::File {
    std::fs::File::options()
        .write(true)
        .open("/dev/full")
        .unwrap()
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_standard_output_is_exit_1_once_after_the_results_are_written() {
    let dir = scratch("messages", "full");
    for (args, file) in commands(&dir) {
        let o = spawn(&args, full().into()).wait_with_output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        no_panic(&o, &format!("{args:?}"));
        assert_eq!(
            err.matches("error: writing to standard output: No space left on device")
                .count(),
            1,
            "{args:?}: {err}"
        );
        assert!(written(&args, file), "{args:?}: {file:?} not written");
    }
    for args in [
        &["--help"][..],
        &["--version"],
        &["run", "--help"],
        &["rocker", "run", "--help"],
        &["gateway", "--help"],
        &["help", "sweep"],
    ] {
        let o = station().args(args).stdout(full()).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        no_panic(&o, &format!("{args:?}"));
        assert!(
            stderr(&o).contains("error: writing to standard output"),
            "{args:?}: {}",
            stderr(&o)
        );
        let o = station().args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}");
        assert!(!o.stdout.is_empty(), "{args:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(target_os = "linux")]
#[test]
fn a_bad_file_with_standard_error_gone_is_still_exit_2() {
    let dir = scratch("messages", "stderr");
    let switch = dir.join("bad-switch.toml");
    std::fs::write(&switch, "[spring]\nk_n_per_mm = 90\n").unwrap();
    let campaign = dir.join("bad.toml");
    std::fs::write(&campaign, "experiment = 1\n").unwrap();
    let (sw, ca) = (switch.to_str().unwrap(), campaign.to_str().unwrap());
    for args in [
        &["rocker", "run", sw][..],
        &["rocker", "optimise", sw],
        &["sweep", ca],
        &["gateway", ca],
        &["run", ca],
        &["run", "--bogus-flag"],
    ] {
        let o = station().args(args).stderr(full()).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Waits up to `secs` for the child to end.
fn wait_for(child: &mut Child, secs: u64) -> Option<std::process::ExitStatus> {
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(secs) {
        if let Some(s) = child.try_wait().unwrap() {
            return Some(s);
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    None
}

#[test]
fn the_gateway_serves_on_when_its_reader_goes_away() {
    let mut child = spawn(
        &["gateway".into(), "--port".into(), "0".into()],
        Stdio::piped(),
    );
    let mut reader = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    reader.read_line(&mut line).unwrap();
    drop(reader);
    let addr = line
        .trim()
        .strip_prefix("listening on ")
        .unwrap_or_else(|| panic!("{line}"))
        .to_string();
    std::thread::sleep(Duration::from_millis(200));
    assert!(child.try_wait().unwrap().is_none(), "the gateway ended");
    assert!(std::net::TcpStream::connect(&addr).is_ok(), "{addr}");
    child.kill().unwrap();
    let o = child.wait_with_output().unwrap();
    no_panic(&o, "gateway");
}

#[cfg(target_os = "linux")]
#[test]
fn a_gateway_that_cannot_say_where_it_listens_ends_with_exit_1() {
    let mut child = spawn(
        &["gateway".into(), "--port".into(), "0".into()],
        full().into(),
    );
    let status = wait_for(&mut child, 30);
    if status.is_none() {
        child.kill().unwrap();
    }
    let o = child.wait_with_output().unwrap();
    assert_eq!(status.and_then(|s| s.code()), Some(1), "{}", stderr(&o));
    no_panic(&o, "gateway");
    assert!(
        stderr(&o).contains("error: writing to standard output"),
        "{}",
        stderr(&o)
    );
}

/// Runs `station ARGS...` on a file holding `text`; its standard error.
fn refused(dir: &Path, args: &[&str], name: &str, text: &str) -> String {
    let f = dir.join(name);
    std::fs::write(&f, text).unwrap();
    let o = station()
        .args(args)
        .arg(&f)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{args:?} {text}: {}", stderr(&o));
    no_panic(&o, text);
    stderr(&o)
}

#[test]
fn numbers_in_messages_are_cut_to_a_readable_length() {
    let dir = scratch("messages", "numbers");
    let e = refused(
        &dir,
        &["run"],
        "c.toml",
        "experiment = \"exp1\"\n[rig]\nstop_mm = 1e308\n",
    );
    assert!(
        e.contains("key `rig.stop_mm`: value 1e308 is out of range (allowed 0.1 to 5 mm)"),
        "{e}"
    );
    assert!(e.len() < 200, "{e}");
    let e = refused(
        &dir,
        &["rocker", "run"],
        "s.toml",
        "[spring]\nk_n_per_mm = 1e308\n",
    );
    assert!(
        e.contains("spring.k_n_per_mm = 1e308 is outside the allowed range [0.3, 6]"),
        "{e}"
    );
    let o = station()
        .args(["run", "--checkpoint-secs", "1e300"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("error: --checkpoint-secs 1e300 is out of range"),
        "{}",
        stderr(&o)
    );
    // A float is shown as one, whatever its value.
    let e = refused(
        &dir,
        &["run"],
        "f.toml",
        "experiment = \"exp1\"\n[sequence]\ncycles = 2.0\n",
    );
    assert!(
        e.contains("expected an integer (allowed 1 to 1000000), found float 2.0"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn control_characters_of_the_users_input_are_escaped_in_every_message() {
    let dir = scratch("messages", "control");
    let clear = "\u{1b}[2J";
    let no_escape = |e: &str| {
        assert!(!e.contains('\u{1b}'), "{e:?}");
        assert!(e.contains("\\u{1b}[2J"), "{e:?}");
    };
    no_escape(&refused(
        &dir,
        &["run"],
        "c.toml",
        "experiment = \"exp1\"\nname = \"\\u001b[2J\"\n",
    ));
    no_escape(&refused(
        &dir,
        &["sweep"],
        "s.toml",
        "experiment = \"exp1\"\n[sweep]\ncontacts = [\"\\u001b[2J\"]\n",
    ));
    no_escape(&refused(
        &dir,
        &["rocker", "run"],
        "r.toml",
        "[drive]\nactuator = \"\\u001b[2J\"\n",
    ));
    // A file name on the command line.
    let o = station()
        .args(["check", &format!("{clear}.toml")])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    no_escape(&stderr(&o));
    // A switch file's name: not a name the station takes, and refused without the escape.
    let f = dir.join("n.toml");
    std::fs::write(&f, "name = \"\\u001b[2J\"\n").unwrap();
    let o = station()
        .args(["rocker", "run"])
        .arg(&f)
        .arg("--out")
        .arg(dir.join("n"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    no_escape(&stderr(&o));
    assert!(!String::from_utf8_lossy(&o.stdout).contains('\u{1b}'));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_key_or_table_given_twice_is_named_with_both_lines() {
    let dir = scratch("messages", "duplicate");
    let e = refused(
        &dir,
        &["run"],
        "c.toml",
        "experiment = \"exp1\"\n[rig]\nstop_mm = 0.75\n[rig]\nforce_n = 2\n",
    );
    assert!(
        e.contains("c.toml:4:2: key `rig`: the table [rig] is defined twice, on lines 2 and 4"),
        "{e}"
    );
    let e = refused(
        &dir,
        &["run"],
        "k.toml",
        "experiment = \"exp1\"\n[rig]\nstop_mm = 0.75\nforce_n = 2\nstop_mm = 1\n",
    );
    assert!(
        e.contains("k.toml:5:1: key `rig.stop_mm`: the key is given twice, on lines 3 and 5"),
        "{e}"
    );
    let e = refused(
        &dir,
        &["rocker", "run"],
        "r.toml",
        "[spring]\nk_n_per_mm = 1\n[spring]\nfree_length_mm = 8\n",
    );
    assert!(
        e.contains("r.toml:3:2: spring is defined twice as a table, on lines 1 and 3"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_gateway_takes_the_seeds_of_a_campaign_with_the_same_error() {
    let too_big = "9223372036854775808";
    let run = station().args(["run", "--seed", too_big]).output().unwrap();
    // A gateway that took the seed would serve until killed.
    let mut child = spawn(
        &["gateway", "--port", "0", "--seed", too_big].map(String::from),
        Stdio::null(),
    );
    let status = wait_for(&mut child, 10);
    if status.is_none() {
        child.kill().unwrap();
    }
    let gateway = child.wait_with_output().unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert_eq!(
        status.and_then(|s| s.code()),
        Some(2),
        "{}",
        stderr(&gateway)
    );
    let want = format!("error: invalid value '{too_big}' for '--seed <N>': {too_big} is not in 0..=9223372036854775807");
    assert!(stderr(&run).starts_with(&want), "{}", stderr(&run));
    assert_eq!(stderr(&gateway), stderr(&run));
}

#[test]
fn a_hardware_run_that_cannot_start_says_the_hardware_refused_not_the_simulator() {
    let dir = scratch("messages", "hardware");
    // Nothing listens on port 1 of the loopback: the adapter cannot be reached.
    let o = station()
        .args(["run", &common::campaign("ci-short.toml"), "--hardware"])
        .arg("prologix://127.0.0.1:1")
        .arg("--out")
        .arg(dir.join("o"))
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("error: the hardware run cannot start: cannot reach the adapter"),
        "{e}"
    );
    assert!(!e.contains("simulator"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_resume_with_another_campaign_names_the_setting_that_differs() {
    let dir = scratch("messages", "resume");
    let out = dir.join("o");
    let o = station()
        .args(["run", "-q", &common::campaign("ci-short.toml"), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    // As if the run had been killed before its end.
    std::fs::remove_file(out.join("summary.json")).unwrap();
    let text = std::fs::read_to_string(root().join("campaigns/ci-short.toml")).unwrap();
    let other = dir.join("other.toml");
    std::fs::write(
        &other,
        text.replace(
            "electrical_per_cycle = 5",
            "electrical_per_cycle = 5\ncooldown_s = 30",
        ),
    )
    .unwrap();
    let o = station()
        .args(["run", "-q"])
        .arg(&other)
        .arg("--resume")
        .arg(&out)
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains(
            "the directory holds a run of campaign `ci-short` (seed 7), not `ci-short` (seed 7): \
             `sequence.cooldown_s` differs: 90.0, not 30.0"
        ),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
