//! The firmware's Prologix controller against the gateway: `station run FILE --hardware
//! prologix://...` runs a short campaign in real time through `station gateway` and gives the same
//! statuses and, within sample periods, the same times as the simulated run of the same campaign.
mod common;

use common::{campaign, output, scratch, station, stderr};
use std::io::{BufRead, BufReader};
use std::process::Stdio;

struct Gateway(std::process::Child);

impl Drop for Gateway {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn rows(dir: &std::path::Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(dir.join("operations.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect()
}

#[test]
fn a_hardware_run_through_the_gateway_matches_the_simulation() {
    let file = campaign("gateway-short.toml");
    let mut child = station()
        .args(["gateway", &file, "--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let _gw = Gateway(child);
    let port = line.trim().rsplit(':').next().unwrap().to_string();
    let hw = scratch("gateway-hw", "hardware");
    let sim = scratch("gateway-hw", "sim");
    let url = format!("prologix://127.0.0.1:{port}");
    let o = output(&[
        "run",
        &file,
        "--hardware",
        &url,
        "--out",
        hw.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = output(&["run", &file, "--out", sim.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, s) = (rows(&hw), rows(&sim));
    assert_eq!(h.len(), 4);
    assert_eq!(h.len(), s.len());
    let header = std::fs::read_to_string(sim.join("operations.csv")).unwrap();
    let names: Vec<&str> = header.lines().next().unwrap().split(',').collect();
    let col = |n: &str| names.iter().position(|c| *c == n).unwrap();
    for (a, b) in h.iter().zip(&s) {
        for n in ["op", "kind", "status", "sample_period_us"] {
            assert_eq!(a[col(n)], b[col(n)], "{n}");
        }
        let period_ms: f64 = b[col("sample_period_us")].parse::<f64>().unwrap() * 1e-3;
        // The wall clock releases the arm a little later than virtual time does, so an electrical
        // make meets the d.c. supply's 100 Hz ripple at another phase: its arcing later bounces
        // (the molten pool deepens with the current, and the micrometre bounces after it meet the
        // ringing support at another phase) move by up to 0.15 ms (0.14 seen). B1 does not.
        let ripple_ms = if b[col("kind")] == "electrical" {
            0.2
        } else {
            0.0
        };
        for (n, extra) in [
            ("b1_ms", 0.0),
            ("total_bounce_ms", ripple_ms),
            ("duration_ms", ripple_ms),
        ] {
            let (x, y): (f64, f64) = (a[col(n)].parse().unwrap(), b[col(n)].parse().unwrap());
            assert!(
                (x - y).abs() <= 3.0 * period_ms + extra + 1e-9,
                "op {} {n}: hardware {x} ms, simulation {y} ms",
                a[0]
            );
        }
    }
    // the real-time run has no truth (a real rig has none)
    let truth = std::fs::read_to_string(hw.join("truth.csv")).unwrap();
    assert_eq!(truth.lines().count(), 1);
}

#[test]
fn a_bad_hardware_url_is_bad_input_and_an_absent_adapter_an_error() {
    let file = campaign("gateway-short.toml");
    let out = scratch("gateway-hw", "bad");
    let o = output(&[
        "run",
        &file,
        "--hardware",
        "gpib://x",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("prologix://HOST:PORT"),
        "{}",
        stderr(&o)
    );
    // nothing listens on port 1 of loopback
    let o = output(&[
        "run",
        &file,
        "--hardware",
        "prologix://127.0.0.1:1",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("cannot reach the adapter"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_stop_sweep_on_hardware_is_refused_before_the_adapter_is_opened() {
    // the real rig's stop is set by hand: one stop height per hardware campaign
    let file = campaign("exp1-mode2-rivet-stop-sweep.toml");
    let out = scratch("gateway-hw", "sweep");
    let o = output(&[
        "run",
        &file,
        "--hardware",
        "prologix://127.0.0.1:1",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("rig.stop_mm: a list of stop heights"),
        "{}",
        stderr(&o)
    );
    assert!(
        !stderr(&o).contains("cannot reach the adapter"),
        "{}",
        stderr(&o)
    );
}
