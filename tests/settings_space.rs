//! Random campaigns over the whole documented settings space (docs/campaigns.md), both experiments,
//! both contacts, no injected fault: every campaign completes, the records are `ok`, and the
//! firmware's times and arc energies agree with the rig's truth; a status other than `ok` must be
//! borne out by the truth ([`confirm`]).
//!
//! `cargo test --test settings_space` runs a few dozen campaigns; the ignored
//! `settings_space_long` runs thousands (`cargo test --release --test settings_space -- --ignored
//! --nocapture`) and prints the figures quoted in docs/campaigns.md. `SPACE_CAMPAIGNS` sets how many
//! (default 2,000), `SPACE_SEED` the draw (default 86), `SPACE_LOG_BEYOND_2=1` prints every `ok`
//! operation more than 2 sample periods off.

mod common;

use common::truth::{all_within, confirm, energy_within, time_pairs};
use contact_station::campaign::CampaignFile;
use contact_station::run::spec_of;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use station_core::record::{OpKind, OpStatus};
use station_sim::runner::{FinishStatus, SimEvent, Simulation};
use std::fmt::Write as _;

/// A value drawn log-uniformly between `lo` and `hi`.
fn log_uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    (lo.ln() + rng.random::<f64>() * (hi.ln() - lo.ln())).exp()
}

/// One random campaign file inside the documented ranges, and its `load_on_ms`.
fn random_campaign(rng: &mut ChaCha8Rng, index: usize) -> (String, f64) {
    let exp1 = rng.random_bool(0.5);
    let contacts = if rng.random_bool(0.5) {
        "rivet"
    } else {
        "pivot"
    };
    let mut t = String::new();
    let _ = writeln!(t, "name = \"space-{index}\"");
    let _ = writeln!(t, "experiment = \"{}\"", if exp1 { "exp1" } else { "exp2" });
    let _ = writeln!(t, "seed = {}", rng.random_range(0..1_000_000u64));
    let _ = writeln!(t, "contacts = \"{contacts}\"");
    let _ = writeln!(t, "[rig]");
    let _ = writeln!(t, "stop_mm = {:.3}", rng.random_range(0.1..=5.0));
    let _ = writeln!(t, "force_n = {:.3}", rng.random_range(0.5..=5.0));
    let _ = writeln!(t, "[supply]");
    let current = log_uniform(rng, 0.1, 40.0);
    if exp1 {
        let _ = writeln!(t, "kind = \"dc\"");
        let _ = writeln!(t, "voltage_v = {:.3}", log_uniform(rng, 1.0, 250.0));
    } else {
        let _ = writeln!(t, "kind = \"ac\"");
        let _ = writeln!(t, "voltage_v = {:.3}", rng.random_range(50.0..=250.0));
        let _ = writeln!(t, "frequency_hz = {:.3}", rng.random_range(40.0..=70.0));
    }
    let _ = writeln!(t, "current_a = {current:.4}");
    let _ = writeln!(t, "[sequence]");
    // Mostly on-times that can work, some that the firmware must refuse (shorter than the make).
    let load_on = if rng.random_bool(0.15) {
        rng.random_range(1.0..=30.0)
    } else {
        log_uniform(rng, 30.0, 2000.0)
    };
    let _ = writeln!(t, "load_on_ms = {load_on:.3}");
    let cooldown = match rng.random_range(0..4) {
        0 => 0.0,
        1 => rng.random_range(0.0..=2.0),
        _ => log_uniform(rng, 0.01, 3600.0),
    };
    let _ = writeln!(t, "cooldown_s = {cooldown:.3}");
    if exp1 {
        let mech = rng.random_range(0..=6u32);
        let elec = if mech == 0 {
            rng.random_range(1..=6u32)
        } else {
            rng.random_range(0..=6u32)
        };
        let _ = writeln!(t, "cycles = {}", rng.random_range(1..=3u32));
        let _ = writeln!(t, "mechanical_per_cycle = {mech}");
        let _ = writeln!(t, "electrical_per_cycle = {elec}");
        let _ = writeln!(t, "additional_ops = {}", rng.random_range(0..=2u32));
    } else {
        let cycles = rng.random_range(10..=120u32);
        let _ = writeln!(t, "cycles = {cycles}");
        let _ = writeln!(t, "record_every = {}", rng.random_range(1..=cycles.min(8)));
        let _ = writeln!(t, "resistance_every = {}", rng.random_range(1..=cycles));
    }
    (t, load_on)
}

/// What one batch of campaigns gave.
#[derive(Default, Debug)]
struct Tally {
    campaigns: usize,
    refused: usize,
    stopped: Vec<String>,
    recorded: usize,
    ok: usize,
    not_ok: Vec<String>,
    unconfirmed: Vec<String>,
    timed: usize,
    within_2: usize,
    beyond_5: Vec<String>,
    energy: usize,
    energy_ok: usize,
    energy_bad: Vec<String>,
}

fn run_one(text: &str, load_on_ms: f64, tally: &mut Tally) {
    let c = match CampaignFile::parse(text, "random.toml") {
        Ok(c) => c,
        Err(e) => {
            // Settings the firmware cannot plan for are refused before a run (station check).
            assert!(
                e.key.as_deref() == Some("sequence.load_on_ms") && load_on_ms < 60.0,
                "random campaign refused for another reason: {e}\n{text}"
            );
            tally.refused += 1;
            return;
        }
    };
    let spec = spec_of(&c);
    let mut sim = Simulation::new(spec).unwrap_or_else(|e| panic!("setup: {e}\n{text}"));
    tally.campaigns += 1;
    let label = c.name.clone();
    while let Some(ev) = sim.next_event() {
        match ev {
            SimEvent::Operation { record, truth, .. } => {
                tally.recorded += 1;
                let period_ms = record.sample_period.as_millis_f64();
                let Some(truth) = truth else {
                    tally
                        .unconfirmed
                        .push(format!("{label} op {}: no truth", record.op));
                    continue;
                };
                if record.status != OpStatus::Ok {
                    if let Err(why) = confirm(&record, &truth) {
                        tally.unconfirmed.push(format!(
                            "{label} op {} {:?}: {why}",
                            record.op, record.status
                        ));
                    }
                    if std::env::var_os("SPACE_DUMP").is_some() && tally.not_ok.len() < 2 {
                        eprintln!("--- {text}\nmeasured {:?}\ntruth {:?}", record, truth);
                    }
                    tally.not_ok.push(format!(
                        "{label} op {} {:?}: {:?} (true T {:.3} ms, {} bounces, duration {:.3} ms)",
                        record.op,
                        record.kind,
                        record.status,
                        truth.true_total_bounce_ms,
                        truth.bounces,
                        truth.duration_ms
                    ));
                    continue;
                }
                tally.ok += 1;
                tally.timed += 1;
                let pairs = time_pairs(&record, &truth);
                let [(b1, _), (t, _), (ts, _)] = pairs;
                if all_within(&record, &pairs, 2.0) {
                    tally.within_2 += 1;
                } else if std::env::var_os("SPACE_LOG_BEYOND_2").is_some() {
                    // SPACE_LOG_BEYOND_2=1: every ok time off by more than 2 periods, one line each
                    let off: Vec<String> = pairs
                        .iter()
                        .map(|(m, w)| format!("{:+.1}", (m - w) / period_ms))
                        .collect();
                    eprintln!(
                        "beyond-2 {label} op {} {:?} {:?}: B1/T/T' off {} periods (period {period_ms} ms, {} vs {} bounces)",
                        record.op, record.kind, c.supply.kind, off.join(" "), record.bounces, truth.bounces
                    );
                }
                if !all_within(&record, &pairs, 5.0) {
                    if std::env::var_os("SPACE_DUMP").is_some() && tally.beyond_5.len() < 3 {
                        eprintln!("--- {text}\nmeasured {:?}\ntruth {:?}", record, truth);
                    }
                    tally.beyond_5.push(format!(
                        "{label} op {} {:?}: B1 {b1:.4}/{:.4} T {t:.4}/{:.4} T' {ts:.4}/{:.4} ms (period {period_ms} ms, {} vs {} bounces)",
                        record.op,
                        record.kind,
                        truth.true_first_bounce_ms,
                        truth.true_total_bounce_ms,
                        truth.true_subsequent_bounce_ms,
                        record.bounces,
                        truth.bounces
                    ));
                }
                if record.kind == OpKind::Electrical {
                    tally.energy += 1;
                    let ac = c.supply.kind == station_core::spec::SupplyType::Ac;
                    let (m, w) = (record.arc_energy_j as f64, truth.true_arc_energy_j);
                    if energy_within(&record, &truth, ac, c.supply.current_a) {
                        tally.energy_ok += 1;
                    } else {
                        tally.energy_bad.push(format!(
                            "{label} op {}: arc energy {m:.5} J vs true {w:.5} J",
                            record.op
                        ));
                    }
                }
            }
            SimEvent::Finished(FinishStatus::Stopped(f)) => {
                tally
                    .stopped
                    .push(format!("{label}: stopped by {f:?}\n{text}"));
            }
            _ => {}
        }
    }
}

fn report(t: &Tally) -> String {
    let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
    format!(
        "{} campaigns ({} refused by check), {} stopped; {} recorded, {} ok ({:.2} %); of ok: {:.2} % within 2 periods, {} beyond 5; \
         arc energy {:.2} % within tolerance ({} of {})",
        t.campaigns,
        t.refused,
        t.stopped.len(),
        t.recorded,
        t.ok,
        pct(t.ok, t.recorded),
        pct(t.within_2, t.timed),
        t.beyond_5.len(),
        pct(t.energy_ok, t.energy),
        t.energy_ok,
        t.energy
    )
}

fn sweep(seed: u64, n: usize) -> Tally {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut tally = Tally::default();
    // SPACE_ONLY=space-37 runs (and with SPACE_DUMP prints) one campaign of the sequence.
    let only = std::env::var("SPACE_ONLY").ok();
    for i in 0..n {
        let (text, load_on_ms) = random_campaign(&mut rng, i);
        if only
            .as_ref()
            .is_some_and(|o| !text.contains(&format!("name = \"{o}\"")))
        {
            continue;
        }
        if only.is_some() {
            eprintln!("{text}");
        }
        run_one(&text, load_on_ms, &mut tally);
    }
    tally
}

fn assert_trustworthy(t: &Tally) {
    let show = |v: &[String]| v.iter().take(8).cloned().collect::<Vec<_>>().join("\n");
    eprintln!("{}", report(t));
    if std::env::var_os("SPACE_DUMP").is_some() {
        for (what, v) in [
            ("stopped", &t.stopped),
            ("unconfirmed", &t.unconfirmed),
            ("not ok", &t.not_ok),
            ("beyond 5", &t.beyond_5),
            ("energy", &t.energy_bad),
        ] {
            eprintln!("== {what}: {}", v.len());
            for line in v.iter().take(40) {
                eprintln!("{line}");
            }
        }
    }
    assert!(
        t.refused * 5 <= t.campaigns,
        "check refuses too much: {}",
        report(t)
    );
    assert!(
        t.stopped.is_empty(),
        "campaigns stopped:\n{}",
        show(&t.stopped)
    );
    assert!(
        t.unconfirmed.is_empty(),
        "unconfirmed statuses:\n{}",
        show(&t.unconfirmed)
    );
    assert!(
        t.ok as f64 >= 0.99 * t.recorded as f64,
        "too few ok: {}\n{}",
        report(t),
        show(&t.not_ok)
    );
    assert!(
        t.within_2 as f64 >= 0.99 * t.timed as f64,
        "times off: {}",
        report(t)
    );
    // The residual (docs/campaigns.md): a.c. makes at a low voltage and current whose contact
    // edge falls in a supply zero's blind window, placed in its middle: at most half the window
    // off, a few periods. None may be off by more than 5.
    assert!(
        t.beyond_5.is_empty(),
        "times beyond 5 periods:\n{}",
        show(&t.beyond_5)
    );
    assert!(
        t.energy_bad.is_empty(),
        "arc energy off:\n{}",
        show(&t.energy_bad)
    );
}

#[test]
fn settings_space() {
    assert_trustworthy(&sweep(8, 32));
}

#[test]
#[ignore = "long: thousands of campaigns; run with --release -- --ignored --nocapture"]
fn settings_space_long() {
    let n = std::env::var("SPACE_CAMPAIGNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let seed = std::env::var("SPACE_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(86);
    assert_trustworthy(&sweep(seed, n));
}
