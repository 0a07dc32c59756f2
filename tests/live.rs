//! The live view without a browser (`station run --serve`, `station serve`): raw HTTP over
//! TCP. What a browser sees: `tests/live_browser.rs`.

mod common;
mod live_support;

use common::{campaign, scratch, station, stderr};
use live_support::*;
use std::time::{Duration, Instant};

fn served_run(dir: &std::path::Path, file: &str, extra: &[&str]) -> Served {
    let mut cmd = station();
    cmd.args([
        "run",
        file,
        "--out",
        dir.join("out").to_str().unwrap(),
        "-q",
    ])
    .args(extra)
    .arg("--serve");
    spawn_served(cmd)
}

#[test]
fn every_request_needs_the_token() {
    let base = scratch("live", "token");
    let file = long_campaign(&base, 2000);
    let s = served_run(&base, &file, &[]);
    assert!(s.addr.starts_with("127.0.0.1:"), "{}", s.url);
    assert_eq!(s.token.len(), 32);
    for path in ["/", "/state", "/events", "/files/operations.csv"] {
        assert_eq!(request(&s.addr, "GET", path, &[]).0, 401, "{path}");
        let wrong = format!("{path}?token=0123456789abcdef0123456789abcdef");
        assert_eq!(request(&s.addr, "GET", &wrong, &[]).0, 403, "{path}");
    }
    assert_eq!(request(&s.addr, "POST", "/stop", &[]).0, 401);
    assert_eq!(request(&s.addr, "POST", "/stop?token=nope", &[]).0, 403);
    let (code, page) = request(&s.addr, "GET", &s.with_token("/"), &[]);
    assert_eq!(code, 200);
    assert!(page.contains("EventSource") && page.contains("id=\"plot-bounce\""));
    let (code, state) = request(&s.addr, "GET", "/state", &[("X-Station-Token", &s.token)]);
    assert_eq!(code, 200);
    let state: serde_json::Value = serde_json::from_str(&state).unwrap();
    assert_eq!(state["name"], "live-long");
    let (code, state) = request(&s.addr, "GET", &s.with_token("/state"), &[]);
    assert_eq!(code, 200);
    assert_eq!(
        serde_json::from_str::<serde_json::Value>(&state).unwrap()["status"],
        "running",
        "the refused stops stopped nothing"
    );
    let (code, _) = request(&s.addr, "POST", "/stop", &[("X-Station-Token", &s.token)]);
    assert_eq!(code, 202);
    assert_eq!(s.wait(120).0, Some(3));
}

#[test]
fn only_the_runs_own_files_are_served() {
    let base = scratch("live", "files");
    let s = served_run(&base, &long_campaign(&base, 2000), &[]);
    let get = |p: &str| request(&s.addr, "GET", &s.with_token(p), &[]);
    for bad in [
        "/files/../Cargo.toml",
        "/files/%2e%2e%2fCargo.toml",
        "/files/..%2f..%2fetc%2fpasswd",
        "/files//etc/passwd",
        "/files/.station-results",
        "/files/.station.lock",
        "/files/.station-checkpoint",
        "/files/",
        "/etc/passwd",
        "/../Cargo.toml",
    ] {
        assert_eq!(get(bad).0, 404, "{bad}");
    }
    let t = Instant::now();
    loop {
        let (code, body) = get("/files/operations.csv");
        if code == 200 {
            assert!(body.starts_with("op,cycle,kind"));
            break;
        }
        assert!(t.elapsed() < Duration::from_secs(30), "{code}");
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(request(&s.addr, "POST", &s.with_token("/stop"), &[]).0, 202);
    assert_eq!(s.wait(60).0, Some(3));
}

#[test]
fn an_address_beyond_loopback_needs_the_public_flag() {
    let base = scratch("live", "public");
    let out = base.join("out");
    let o = run_into(&campaign("ci-short.toml"), &out, &["--serve", "0.0.0.0:0"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--serve-public"), "{}", stderr(&o));
    assert!(!out.join("operations.csv").exists(), "nothing ran");
    let mut cmd = station();
    cmd.args([
        "run",
        &campaign("ci-short.toml"),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ])
    .args(["--serve=0.0.0.0:0", "--serve-public"]);
    let s = spawn_served(cmd);
    assert!(
        s.addr.starts_with("127.0.0.1:"),
        "reachable here: {}",
        s.url
    );
    let (code, err) = s.wait(60);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("warning: the live view listens on 0.0.0.0"),
        "{err}"
    );
    let o = station()
        .args(["serve", out.to_str().unwrap(), "--bind", "0.0.0.0"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn the_event_stream_carries_rising_operation_counts_to_the_end() {
    let base = scratch("live", "events");
    let file = long_campaign(&base, 500);
    let s = served_run(&base, &file, &[]);
    let mut events = Events::open(&s);
    let mut counts = Vec::new();
    let mut last = None;
    while let Some(snap) = events.next() {
        counts.push(snap["progress"]["ops_done"].as_u64().unwrap());
        let done = snap["finished"].as_bool().unwrap();
        last = Some(snap);
        if done {
            break;
        }
    }
    let last = last.expect("snapshots");
    assert!(last["finished"].as_bool().unwrap(), "the end is sent");
    assert_eq!(last["status"], "completed");
    assert_eq!(last["progress"]["ops_done"], 5000);
    assert!(counts.windows(2).all(|w| w[0] <= w[1]), "{counts:?}");
    let distinct: std::collections::BTreeSet<_> = counts.iter().collect();
    assert!(distinct.len() >= 3, "rising while it ran: {counts:?}");
    assert!(!last["bounce"]["electrical"].as_array().unwrap().is_empty());
    assert!(!last["cycles"].as_array().unwrap().is_empty());
    assert!(last["trace"]["volts"].as_array().unwrap().len() > 100);
    assert_eq!(s.wait(60).0, Some(0));
}

#[test]
fn post_stop_is_the_operator_stop() {
    let base = scratch("live", "stop");
    let file = long_campaign(&base, 2000);
    let s = served_run(&base, &file, &[]);
    let mut events = Events::open(&s);
    while let Some(snap) = events.next() {
        if snap["progress"]["ops_done"].as_u64().unwrap() > 50 {
            break;
        }
    }
    let (code, _) = request(&s.addr, "POST", &s.with_token("/stop"), &[]);
    assert_eq!(code, 202);
    let (code, err) = s.wait(120);
    assert_eq!(code, Some(3), "{err}");
    let out = base.join("out");
    let summary = summary(&out);
    assert_eq!(summary["status"], "stopped: stopped by the operator");
    assert_eq!(summary["verdict"]["verdict"], "incomplete");
    let ops = summary["operations"].as_u64().unwrap();
    assert!(ops > 50 && ops < 20_000, "{ops}");
    let rows = std::fs::read_to_string(out.join("operations.csv")).unwrap();
    assert!(rows.lines().count() > 50);
    assert!(out.join("bounce_times.svg").exists());
}

#[test]
fn a_client_that_stops_reading_does_not_stall_the_run() {
    let base = scratch("live", "slow");
    let file = long_campaign(&base, 300);
    let s = served_run(&base, &file, &[]);
    // Clients that open the stream and never read it, more of them than are served.
    let stuck: Vec<_> = (0..24)
        .filter_map(|_| {
            let mut c = std::net::TcpStream::connect(&s.addr).ok()?;
            let target = s.with_token("/events");
            std::io::Write::write_all(&mut c, format!("GET {target} HTTP/1.1\r\n\r\n").as_bytes())
                .ok()?;
            Some(c)
        })
        .collect();
    let t = Instant::now();
    let (code, err) = s.wait(120);
    assert_eq!(code, Some(0), "{err}");
    let summary = summary(&base.join("out"));
    assert_eq!(summary["operations"], 3000);
    assert!(t.elapsed() < Duration::from_secs(60), "{:?}", t.elapsed());
    drop(stuck);
}

#[test]
fn station_serve_shows_a_finished_run() {
    let base = scratch("live", "serve");
    let out = base.join("out");
    let o = run_into(&campaign("ci-short.toml"), &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut cmd = station();
    cmd.args(["serve", out.to_str().unwrap(), "--port", "0"]);
    let s = spawn_served(cmd);
    let t = Instant::now();
    let state = loop {
        let (code, body) = request(&s.addr, "GET", &s.with_token("/state"), &[]);
        assert_eq!(code, 200);
        let state: serde_json::Value = serde_json::from_str(&body).unwrap();
        if state["finished"].as_bool().unwrap() {
            break state;
        }
        assert!(t.elapsed() < Duration::from_secs(20));
        std::thread::sleep(Duration::from_millis(100));
    };
    assert_eq!(state["name"], "ci-short");
    assert_eq!(state["status"], "completed");
    assert_eq!(state["progress"]["ops_done"], 20);
    assert_eq!(state["can_stop"], false);
    assert_eq!(state["trace"]["op"], 6);
    assert!(state["files"]
        .as_array()
        .unwrap()
        .iter()
        .any(|f| f == "summary.json"));
    assert_eq!(request(&s.addr, "POST", &s.with_token("/stop"), &[]).0, 409);
    assert_eq!(request(&s.addr, "GET", "/state", &[]).0, 401);
    signal(&s.child, "INT");
    assert_eq!(s.wait(20).0, Some(0));
    let o = station()
        .args(["serve", base.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "no run there: {}", stderr(&o));
}

/// Follows the event stream of `s` to its final snapshot: the operation counts seen, it, and the
/// operations of the traces read back for the view (not kept by the run) it showed.
fn follow_to_end(s: &Served) -> (Vec<u64>, serde_json::Value, Vec<u64>) {
    let mut events = Events::open(s);
    let (mut counts, mut read_back) = (Vec::new(), Vec::new());
    while let Some(snap) = events.next() {
        counts.push(snap["progress"]["ops_done"].as_u64().unwrap());
        let tr = &snap["trace"];
        if tr["kept"] == false && read_back.last() != tr["op"].as_u64().as_ref() {
            assert!(tr["volts"].as_array().unwrap().len() > 100, "{tr}");
            read_back.push(tr["op"].as_u64().unwrap());
        }
        if snap["finished"].as_bool().unwrap() {
            return (counts, snap, read_back);
        }
    }
    panic!("the stream ended before the run: {counts:?}");
}

#[test]
fn a_hardware_run_feeds_the_same_view() {
    let file = campaign("gateway-short.toml");
    let mut gw = station()
        .args(["gateway", &file, "--port", "0"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(gw.stdout.take().unwrap()),
        &mut line,
    )
    .unwrap();
    let port = line.trim().rsplit(':').next().unwrap().to_string();
    let base = scratch("live", "hardware");
    let url = format!("prologix://127.0.0.1:{port}");
    let s = served_run(&base, &file, &["--hardware", &url]);
    let (counts, last, read_back) = follow_to_end(&s);
    let _ = gw.kill();
    let _ = gw.wait();
    assert_eq!(last["status"], "completed", "{counts:?}");
    assert_eq!(last["progress"]["ops_done"], 4);
    assert_eq!(last["bounce"]["electrical"].as_array().unwrap().len(), 2);
    assert!(counts.first() < counts.last(), "rising: {counts:?}");
    // The firmware's copy of the captures it read from the DL1080, each make's in real time.
    assert!(read_back.len() >= 2, "{read_back:?}");
    assert_eq!(s.wait(60).0, Some(0));
}

#[test]
fn a_firmware_under_qemu_feeds_the_same_view() {
    let image = std::env::var_os("STATION_QEMU_IMAGE")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| common::root().join(contact_station::firmware_target::DEFAULT_IMAGE));
    if !image.is_file() || !contact_station::firmware_target::qemu_available() {
        println!(
            "SKIPPED: no qemu-system-arm or no image at {}",
            image.display()
        );
        return;
    }
    let base = scratch("live", "qemu");
    let firmware = format!("qemu:{}", image.display());
    let s = served_run(
        &base,
        &campaign("ci-short.toml"),
        &["--firmware", &firmware],
    );
    let (counts, last, read_back) = follow_to_end(&s);
    assert_eq!(last["status"], "completed", "{counts:?}");
    assert_eq!(last["progress"]["ops_done"], 20);
    assert_eq!(last["cycles"].as_array().unwrap().len(), 2);
    // The board keeps its stores; the host's simulated recorder holds the same captures.
    assert!(!read_back.is_empty(), "{read_back:?}");
    assert!(read_back.iter().all(|&op| op != 6), "{read_back:?}");
    assert_eq!(s.wait(60).0, Some(0));
}

#[test]
fn station_serve_follows_a_run_another_process_writes() {
    let base = scratch("live", "follow");
    let out = base.join("out");
    let file = long_campaign(&base, 2000);
    let mut run = station()
        .args(["run", &file, "--out", out.to_str().unwrap(), "-q"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while !out.join(".station-results").exists() {
        assert!(t.elapsed() < Duration::from_secs(30), "the run never began");
        std::thread::sleep(Duration::from_millis(20));
    }
    let mut cmd = station();
    cmd.args(["serve", out.to_str().unwrap()]);
    let s = spawn_served(cmd);
    let state = || -> serde_json::Value {
        let (code, body) = request(&s.addr, "GET", &s.with_token("/state"), &[]);
        assert_eq!(code, 200);
        serde_json::from_str(&body).unwrap()
    };
    let ops = |v: &serde_json::Value| v["progress"]["ops_done"].as_u64().unwrap();
    let mut seen = Vec::new();
    let mut clocks = Vec::new();
    while seen.len() < 3 || seen.first() == seen.last() {
        let v = state();
        seen.push(ops(&v));
        clocks.push(v["progress"].clone());
        assert!(t.elapsed() < Duration::from_secs(60), "{seen:?}");
        std::thread::sleep(Duration::from_millis(600));
    }
    // The clocks come from the run's status file, as the run's own view has them.
    let p = clocks.last().unwrap();
    assert_eq!(p["timed"], true, "{p}");
    assert!(p["simulated_s"].as_f64().unwrap() > 0.0, "{p}");
    assert!(p["eta_s"].as_f64().unwrap() > 0.0, "{p}");
    let wall = |p: &serde_json::Value| p["wall_s"].as_f64().unwrap();
    assert!(wall(p) > 0.0 && wall(p) < t.elapsed().as_secs_f64(), "{p}");
    assert!(
        wall(p) > wall(&clocks[0]),
        "the wall clock runs: {clocks:?}"
    );
    assert!(out.join(".station-progress").is_file());
    signal(&run, "INT");
    assert_eq!(run.wait().unwrap().code(), Some(3));
    let end = loop {
        let v = state();
        if v["finished"].as_bool().unwrap() {
            break v;
        }
        assert!(t.elapsed() < Duration::from_secs(90));
        std::thread::sleep(Duration::from_millis(100));
    };
    assert_eq!(end["status"], "stopped: stopped by the operator");
    assert!(ops(&end) >= *seen.last().unwrap());
    assert!(
        !out.join(".station-progress").exists(),
        "removed at the end"
    );
    signal(&s.child, "INT");
    assert_eq!(s.wait(20).0, Some(0));
}

/// A finished ci-short run in `base/out` made to look as if it still ran: no summary, and
/// `status` as its status file.
fn seemingly_running(base: &std::path::Path, status: &str) -> std::path::PathBuf {
    let out = base.join("out");
    let o = run_into(&campaign("ci-short.toml"), &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_file(out.join("summary.json")).unwrap();
    std::fs::write(out.join(".station-progress"), status).unwrap();
    out
}

#[test]
fn station_serve_takes_the_clocks_from_the_status_file_and_stops_them_when_it_goes_quiet() {
    let base = scratch("live", "status");
    let out = seemingly_running(
        &base,
        r#"{"ops_done":20,"ops_total":40,"ops_start":10,"simulated_s":1234.5,"wall_s":30.0}"#,
    );
    let mut cmd = station();
    cmd.args(["serve", out.to_str().unwrap()]);
    let s = spawn_served(cmd);
    let progress = |pred: &dyn Fn(&serde_json::Value) -> bool| {
        let t = Instant::now();
        loop {
            let (code, body) = request(&s.addr, "GET", &s.with_token("/state"), &[]);
            assert_eq!(code, 200);
            let v: serde_json::Value = serde_json::from_str(&body).unwrap();
            if pred(&v["progress"]) {
                return v["progress"].clone();
            }
            assert!(t.elapsed() < Duration::from_secs(20), "{v}");
            std::thread::sleep(Duration::from_millis(100));
        }
    };
    let p = progress(&|p| p["timed"] == true);
    assert_eq!(p["ops_total"], 40);
    assert_eq!(p["simulated_s"], 1234.5);
    assert_eq!(p["quiet"], false);
    let wall = p["wall_s"].as_f64().unwrap();
    assert!((30.0..40.0).contains(&wall), "{p}");
    // 10 operations in 30 s, 20 to go: about a minute left.
    let eta = p["eta_s"].as_f64().unwrap();
    assert!((55.0..80.0).contains(&eta), "{p}");
    // The writer is gone: the file is not rewritten.
    let ok = std::process::Command::new("touch")
        .args(["-d", "2 minutes ago"])
        .arg(out.join(".station-progress"))
        .status()
        .unwrap();
    assert!(ok.success());
    let p = progress(&|p| p["quiet"] == true);
    assert_eq!(p["wall_s"], 30.0, "the clock stopped: {p}");
    assert!(p["eta_s"].is_null(), "{p}");
    assert!(p["quiet_s"].as_f64().unwrap() >= 119.0, "{p}");
    signal(&s.child, "INT");
    assert_eq!(s.wait(20).0, Some(0));
}

/// The trace operations of `LONG_EXP1`.
const KEPT: [u64; 9] = [6, 16, 26, 36, 46, 106, 206, 306, 406];

/// The files of a finished run in `dir`, summary.json without its wall-clock fields (the marker,
/// which hashes those, and the lock left out).
fn results(dir: &std::path::Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    let mut files = common::snapshot(dir);
    files.remove(".station.lock");
    files.remove(".station-results");
    let summary = files.get_mut("summary.json").expect("summary.json");
    *summary = String::from_utf8_lossy(summary)
        .lines()
        .filter(|l| {
            let key = l.trim_start();
            !(key.starts_with("\"wall_time_s\":") || key.starts_with("\"speedup\":"))
        })
        .collect::<Vec<_>>()
        .join("\n")
        .into_bytes();
    files
}

#[test]
fn a_served_run_shows_its_latest_make_and_writes_what_an_unserved_run_writes() {
    let base = scratch("live", "same");
    let file = long_campaign(&base, 500);
    let o = run_into(&file, &base.join("plain"), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = served_run(&base, &file, &[]);
    let (_, _, read_back) = follow_to_end(&s);
    assert_eq!(s.wait(60).0, Some(0));
    assert!(
        read_back.len() >= 3,
        "the trace follows the run: {read_back:?}"
    );
    assert!(read_back.windows(2).all(|w| w[0] < w[1]), "{read_back:?}");
    assert!(
        read_back.iter().all(|op| !KEPT.contains(op)),
        "{read_back:?}"
    );
    let (plain, served) = (results(&base.join("plain")), results(&base.join("out")));
    assert_eq!(
        plain.keys().collect::<Vec<_>>(),
        served.keys().collect::<Vec<_>>()
    );
    for (name, bytes) in &plain {
        assert!(served[name] == *bytes, "{name} differs");
    }
}

#[test]
fn a_resumed_run_serves_its_view_with_the_records_from_before_the_resume() {
    let base = scratch("live", "resume");
    let out = base.join("out");
    let file = long_campaign(&base, 600);
    let mut run = station()
        .args(["run", &file, "--out", out.to_str().unwrap(), "-q"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t = Instant::now();
    let rows =
        || std::fs::read_to_string(out.join("operations.csv")).map_or(0, |t| t.lines().count());
    while rows() < 1500 {
        assert!(
            t.elapsed() < Duration::from_secs(60),
            "the run never got far"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    signal(&run, "INT");
    assert_eq!(run.wait().unwrap().code(), Some(3));
    let stopped = summary(&out)["operations"].as_u64().unwrap();
    assert!(stopped < 5000, "{stopped}");
    let mut cmd = station();
    cmd.args(["run", "--resume", out.to_str().unwrap(), "-q", "--serve"]);
    let s = spawn_served(cmd);
    let (counts, last, _) = follow_to_end(&s);
    assert_eq!(s.wait(60).0, Some(0));
    assert_eq!(last["status"], "completed", "{counts:?}");
    assert_eq!(last["progress"]["ops_done"], 6000);
    // Before its first update a page sees nothing yet; from then on, the operations before the
    // resume are counted.
    assert!(
        counts.iter().all(|&c| c == 0 || c >= stopped),
        "{stopped}: {counts:?}"
    );
    // Every cycle's point, those before the resume included.
    assert_eq!(last["cycles"].as_array().unwrap().len(), 600);
    let first_op = last["bounce"]["mechanical"][0][0].as_f64().unwrap();
    assert_eq!(first_op, 1.0);
    assert_eq!(summary(&out)["operations"], 6000);
}
