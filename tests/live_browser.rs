//! The live view in a real browser: headless Chromium, driven over WebDriver (Debian's
//! `chromium` and `chromium-driver`), loads the page during a run, watches it, presses Stop.
//!
//! Runs when `STATION_CHROMIUM` is set (`.ci/run` sets it); prints SKIPPED otherwise. With
//! `STATION_SCREENSHOTS=DIR` the screenshots it takes are saved there (docs/img holds those of
//! the docs).

mod common;
mod live_support;

use common::{campaign, scratch, station};
use live_support::*;
use serde_json::{json, Value};
use std::io::{Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A WebDriver session of chromedriver (killed when dropped).
struct Browser {
    driver: Child,
    addr: String,
    session: String,
}

impl Browser {
    fn start() -> Browser {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let driver = Command::new(var_or("STATION_CHROMEDRIVER", "chromedriver"))
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver (Debian: chromium-driver) runs");
        let addr = format!("127.0.0.1:{port}");
        let t = Instant::now();
        while call(&addr, "GET", "/status", None).is_none() {
            assert!(
                t.elapsed() < Duration::from_secs(30),
                "chromedriver never came up"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        let caps = json!({"capabilities": {"alwaysMatch": {"browserName": "chrome",
            "goog:chromeOptions": {"binary": var_or("STATION_CHROMIUM_BINARY", "/usr/bin/chromium"),
            "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=1400,1700", "--hide-scrollbars"]}}}});
        let v = call(&addr, "POST", "/session", Some(caps)).expect("a session");
        let session = v["value"]["sessionId"]
            .as_str()
            .expect("a session id")
            .to_string();
        Browser {
            driver,
            addr,
            session,
        }
    }

    fn cmd(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let path = format!("/session/{}{path}", self.session);
        let v = call(&self.addr, method, &path, body).expect("chromedriver answers");
        v["value"].clone()
    }

    fn open(&self, url: &str) {
        self.cmd("POST", "/url", Some(json!({ "url": url })));
    }

    /// Runs `script` (a function body) in the page; its result.
    fn js(&self, script: &str) -> Value {
        self.cmd(
            "POST",
            "/execute/sync",
            Some(json!({"script": script, "args": []})),
        )
    }

    /// Waits (at most `secs`) until `script` returns true.
    fn wait_for(&self, script: &str, secs: u64) {
        let t = Instant::now();
        while self.js(script) != json!(true) {
            assert!(t.elapsed() < Duration::from_secs(secs), "never: {script}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn click(&self, css: &str) {
        let el = self.cmd(
            "POST",
            "/element",
            Some(json!({"using": "css selector", "value": css})),
        );
        let id = el
            .as_object()
            .and_then(|o| o.values().next())
            .and_then(Value::as_str)
            .expect("the element")
            .to_string();
        self.cmd("POST", &format!("/element/{id}/click"), Some(json!({})));
    }

    /// A screenshot of the page, saved as `name` under `STATION_SCREENSHOTS` when it is set.
    fn screenshot(&self, name: &str) {
        let png = base64(
            self.cmd("GET", "/screenshot", None)
                .as_str()
                .expect("base64"),
        );
        assert_eq!(&png[1..4], b"PNG");
        if let Ok(dir) = std::env::var("STATION_SCREENSHOTS") {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(std::path::Path::new(&dir).join(name), png).unwrap();
        }
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = call(
            &self.addr,
            "DELETE",
            &format!("/session/{}", self.session),
            None,
        );
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

fn var_or(key: &str, default: &str) -> String {
    std::env::var(key).unwrap_or_else(|_| default.to_string())
}

/// One WebDriver call; its JSON answer (`None` when chromedriver is not there).
fn call(addr: &str, method: &str, path: &str, body: Option<Value>) -> Option<Value> {
    let mut s = TcpStream::connect(addr).ok()?;
    s.set_read_timeout(Some(Duration::from_secs(60))).ok()?;
    let body = body.map(|b| b.to_string()).unwrap_or_default();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\n\
         Content-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).ok()?;
    s.write_all(body.as_bytes()).ok()?;
    // The head, then as many bytes as it says (chromedriver may keep the connection open).
    let mut all = Vec::new();
    let mut byte = [0u8; 1];
    while !all.ends_with(b"\r\n\r\n") {
        s.read_exact(&mut byte).ok()?;
        all.push(byte[0]);
    }
    let head = String::from_utf8_lossy(&all).to_ascii_lowercase();
    let len: usize = head
        .lines()
        .find_map(|l| l.strip_prefix("content-length:"))?
        .trim()
        .parse()
        .ok()?;
    let mut body = vec![0u8; len];
    s.read_exact(&mut body).ok()?;
    serde_json::from_slice(&body).ok()
}

/// Standard base64 decoded.
fn base64(text: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        _ => 63,
    };
    let digits: Vec<u8> = text
        .bytes()
        .filter(|c| c.is_ascii_alphanumeric() || *c == b'+' || *c == b'/')
        .collect();
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        let n = chunk
            .iter()
            .fold(0u32, |n, c| (n << 6) | u32::from(val(*c)))
            << (6 * (4 - chunk.len()));
        let bytes = n.to_be_bytes();
        out.extend_from_slice(&bytes[1..chunk.len()]);
    }
    out
}

fn enabled() -> bool {
    if std::env::var_os("STATION_CHROMIUM").is_none() {
        println!("SKIPPED: set STATION_CHROMIUM=1 (chromium and chromium-driver installed)");
        return false;
    }
    true
}

#[test]
fn the_page_follows_a_run_and_its_stop_button_stops_it() {
    if !enabled() {
        return;
    }
    let base = scratch("live-browser", "run");
    let out = base.join("out");
    // Long enough for the page to be looked at in a release build, at a current too low to weld.
    let file = long_campaign(&base, 100_000);
    std::fs::write(
        &file,
        std::fs::read_to_string(&file)
            .unwrap()
            .replace("current_a = 12", "current_a = 2"),
    )
    .unwrap();
    let mut cmd = station();
    cmd.args([
        "run",
        &file,
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--serve",
    ]);
    let s = spawn_served(cmd);
    let browser = Browser::start();
    browser.open(&s.url);
    browser.wait_for(
        "return document.getElementById('name').textContent === 'live-long'",
        30,
    );
    let done = "return +document.getElementById('ops').dataset.done || 0";
    let plot = "return document.getElementById('plot-bounce').innerHTML.length";
    browser.wait_for(
        &format!("{{ {} }}", done.replace("return ", "return (") + ") > 100"),
        30,
    );
    let (ops1, plot1) = (browser.js(done), browser.js(plot));
    std::thread::sleep(Duration::from_millis(1500));
    let (ops2, plot2) = (browser.js(done), browser.js(plot));
    assert!(
        ops2.as_u64() > ops1.as_u64(),
        "operations rise: {ops1} then {ops2}"
    );
    assert_ne!(plot1, plot2, "the bounce plot is redrawn with new points");
    let trace = "return document.querySelectorAll('#plot-trace path').length >= 2";
    browser.wait_for(trace, 30);
    // The trace is the latest make's, read back for the view: it follows the run, past the
    // campaign's last kept trace (operation 406).
    let trace_op = "return +document.getElementById('trace-op').dataset.op || 0";
    browser.wait_for(
        &format!(
            "{{ {} }}",
            trace_op.replace("return ", "return (") + ") > 406"
        ),
        30,
    );
    let (op1, svg1) = (
        browser.js(trace_op),
        browser.js("return document.getElementById('plot-trace').innerHTML"),
    );
    std::thread::sleep(Duration::from_millis(1500));
    let (op2, svg2) = (
        browser.js(trace_op),
        browser.js("return document.getElementById('plot-trace').innerHTML"),
    );
    assert!(
        op2.as_u64() > op1.as_u64(),
        "the trace follows the run: operation {op1} then {op2}"
    );
    assert_ne!(svg1, svg2, "the trace plot is redrawn");
    let cycles = "return document.querySelectorAll('#plot-cycles path').length >= 2";
    browser.wait_for(cycles, 30);
    // A stop without the token is refused, from the page itself; the run goes on.
    let refused = browser.js(
        "const x = new XMLHttpRequest(); x.open('POST', '/stop', false); x.send(); return x.status;",
    );
    assert_eq!(refused, json!(401));
    browser.screenshot("live-running.png");
    browser.click("#stop");
    browser.click("#stop");
    let (code, err) = s.wait(120);
    assert_eq!(code, Some(3), "an operator stop: {err}");
    let summary = summary(&out);
    assert_eq!(summary["status"], "stopped: stopped by the operator");
    assert!(summary["operations"].as_u64().unwrap() < 1_000_000);
    for f in [
        "operations.csv",
        "truth.csv",
        "cycles.csv",
        "bounce_times.svg",
        "summary.json",
    ] {
        assert!(out.join(f).is_file(), "{f} kept");
    }
    browser.wait_for(
        "return document.getElementById('status').textContent.startsWith('stopped')",
        10,
    );

    // `station serve` shows the finished run.
    let mut cmd = station();
    cmd.args(["serve", out.to_str().unwrap()]);
    let served = spawn_served(cmd);
    browser.open(&served.url);
    browser.wait_for(
        "return document.getElementById('verdict').textContent === 'incomplete'",
        30,
    );
    browser.wait_for(
        "return document.querySelectorAll('#files li').length >= 5",
        10,
    );
    browser.screenshot("live-serve-stopped.png");
    signal(&served.child, "INT");
    assert_eq!(served.wait(20).0, Some(0));
}

#[test]
fn the_page_shows_an_endurance_runs_resistance_and_its_end_of_life() {
    if !enabled() {
        return;
    }
    let base = scratch("live-browser", "exp2");
    let out = base.join("out");
    let o = run_into(&campaign("exp2-pivot-end-of-life.toml"), &out, &[]);
    assert!(o.status.code().is_some(), "{}", common::stderr(&o));
    let mut cmd = station();
    cmd.args(["serve", out.to_str().unwrap()]);
    let served = spawn_served(cmd);
    let browser = Browser::start();
    browser.open(&served.url);
    browser.wait_for(
        "return document.getElementById('name').textContent !== 'connecting...'",
        30,
    );
    browser.wait_for(
        "return document.querySelectorAll('#plot-resistance path').length >= 2",
        30,
    );
    browser.screenshot("live-endurance.png");
    signal(&served.child, "INT");
    assert_eq!(served.wait(20).0, Some(0));
}
