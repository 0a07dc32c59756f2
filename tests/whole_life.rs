//! Whole-life property test: random long campaigns over every documented Experiment 2 key and
//! range (docs/campaigns.md), each run to 10^5 makes or to the switch's own end (a weld on worn
//! copper), no fault injected, no `[limits]`; and Experiment 1 at 30 A over thousands of cycles.
//! It checks what an endurance engineer relies on while the contact wears through:
//!
//! - no station fault: a campaign ends completed, or at its weld (which the rig's truth confirms);
//! - at least 99 % of the resistance records within 5 % of the rig's truth, none beyond 20 %, and
//!   no lower bound above the truth; a status other than `ok` is borne out by the truth;
//! - the recorded makes stay true as copper is exposed and films grow: every status other than
//!   `ok` confirmed, at least 99 % of the `ok` times within 2 sample periods and none beyond 5,
//!   the arc energies within the tolerance of `tests/settings_space.rs`, V_min between the
//!   material's minimum arc voltage and the arc's peak (within two recorder steps).
//!
//! `cargo test --test whole_life` runs a few campaigns; the ignored `whole_life_long` runs dozens
//! (`cargo test --release --test whole_life -- --ignored --nocapture`; `LIFE_CAMPAIGNS` sets how
//! many, default 36, `LIFE_SEED` the draw) and prints the figures quoted in docs/campaigns.md.

mod common;

use common::truth::{all_within, confirm, energy_within, time_pairs};
use contact_station::campaign::CampaignFile;
use contact_station::run::spec_of;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use station_core::fault::Fault;
use station_core::record::{Bound, OpKind, OpStatus, ResistanceStatus};
use station_sim::runner::{FinishStatus, SimEvent, Simulation};
use std::fmt::Write as _;

/// A value drawn log-uniformly between `lo` and `hi`.
fn log_uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    (lo.ln() + rng.random::<f64>() * (hi.ln() - lo.ln())).exp()
}

/// A random Experiment 2 campaign of `makes` makes, every key inside its documented range.
fn random_exp2(rng: &mut ChaCha8Rng, index: usize, makes: u32) -> String {
    let mut t = String::new();
    let contacts = if rng.random_bool(0.5) {
        "rivet"
    } else {
        "pivot"
    };
    let _ = writeln!(t, "name = \"life-{index}\"\nexperiment = \"exp2\"");
    let _ = writeln!(t, "seed = {}", rng.random_range(0..1_000_000u64));
    let _ = writeln!(t, "contacts = \"{contacts}\"\n[rig]");
    let _ = writeln!(t, "stop_mm = {:.3}", rng.random_range(0.1..=5.0));
    let _ = writeln!(t, "force_n = {:.3}", rng.random_range(0.5..=5.0));
    let _ = writeln!(t, "[supply]\nkind = \"ac\"");
    let _ = writeln!(t, "voltage_v = {:.2}", rng.random_range(50.0..=250.0));
    // The whole documented range one campaign in three, else the currents that wear a contact
    // through within 10^5 makes.
    let current = if index % 3 == 2 {
        log_uniform(rng, 0.1, 40.0)
    } else {
        log_uniform(rng, 4.0, 35.0)
    };
    let _ = writeln!(t, "current_a = {current:.3}");
    let _ = writeln!(t, "frequency_hz = {:.2}", rng.random_range(40.0..=70.0));
    let _ = writeln!(t, "[sequence]\ncycles = {makes}");
    // One make in tens to hundreds recorded, as an endurance engineer records (every make
    // recorded is what tests/settings_space.rs covers).
    let _ = writeln!(
        t,
        "record_every = {}",
        log_uniform(rng, 20.0, 1000.0) as u32
    );
    let _ = writeln!(
        t,
        "resistance_every = {}",
        log_uniform(rng, 1.0, 500.0) as u32
    );
    let _ = writeln!(t, "load_on_ms = {:.1}", log_uniform(rng, 60.0, 2000.0));
    let _ = writeln!(t, "cooldown_s = {:.2}", log_uniform(rng, 0.01, 3600.0));
    t
}

/// Experiment 1 at 30 A d.c. over `cycles` cycles of one mechanical and one electrical make.
fn exp1_30a(rng: &mut ChaCha8Rng, index: usize, cycles: u32) -> String {
    let contacts = if index.is_multiple_of(2) {
        "rivet"
    } else {
        "pivot"
    };
    format!(
        "name = \"life-exp1-{index}\"\nexperiment = \"exp1\"\nseed = {}\ncontacts = \"{contacts}\"\n\
         [rig]\nstop_mm = {:.3}\nforce_n = {:.3}\n[supply]\nkind = \"dc\"\nvoltage_v = {:.1}\n\
         current_a = 30\n[sequence]\ncycles = {cycles}\nmechanical_per_cycle = 1\n\
         electrical_per_cycle = 1\ncooldown_s = 90\n",
        rng.random_range(0..1_000_000u64),
        rng.random_range(0.2..=2.0),
        rng.random_range(0.8..=4.0),
        rng.random_range(50.0..=250.0),
    )
}

/// What a batch of campaigns gave.
#[derive(Default, Debug)]
struct Life {
    campaigns: usize,
    makes: u64,
    welded: usize,
    stopped: Vec<String>,
    resistance: usize,
    within_5: usize,
    beyond_20: Vec<String>,
    bounds: usize,
    bounds_above_truth: Vec<String>,
    unconfirmed: Vec<String>,
    max_true_mohm: f64,
    on_copper: usize,
    recorded: usize,
    ok: usize,
    timed: usize,
    within_2: usize,
    beyond_5: Vec<String>,
    energy: usize,
    energy_bad: Vec<String>,
    vmin: usize,
    vmin_bad: Vec<String>,
}

impl Life {
    fn report(&self) -> String {
        let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
        format!(
            "{} campaigns, {} makes, {} ended by a weld, {} stopped; resistance: {} records, {:.2} % within 5 % \
             of the truth, {} beyond 20 %, {} lower bounds ({} above the truth), true R up to {:.2} mOhm; \
             {} recorded makes ({} on exposed copper), {:.2} % ok, of ok {:.2} % within 2 periods, \
             {} beyond 5, arc energy {} of {} within tolerance, V_min {} of {} within the arc's voltages",
            self.campaigns,
            self.makes,
            self.welded,
            self.stopped.len(),
            self.resistance,
            pct(self.within_5, self.resistance),
            self.beyond_20.len(),
            self.bounds,
            self.bounds_above_truth.len(),
            self.max_true_mohm,
            self.recorded,
            self.on_copper,
            pct(self.ok, self.recorded),
            pct(self.within_2, self.timed),
            self.beyond_5.len(),
            self.energy - self.energy_bad.len(),
            self.energy,
            self.vmin - self.vmin_bad.len(),
            self.vmin
        )
    }
}

fn run_one(text: &str, life: &mut Life) {
    let c = CampaignFile::parse(text, "life.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    let mut sim = Simulation::new(spec_of(&c)).unwrap_or_else(|e| panic!("setup: {e}\n{text}"));
    life.campaigns += 1;
    let label = c.name.clone();
    let ac = c.supply.kind == station_core::spec::SupplyType::Ac;
    while let Some(ev) = sim.next_event() {
        match ev {
            SimEvent::Resistance { record, truth } => {
                let Some(truth) = truth else {
                    life.unconfirmed
                        .push(format!("{label} op {}: no probe truth", record.op));
                    continue;
                };
                let true_mohm = truth.resistance_ohm * 1e3;
                life.max_true_mohm = life.max_true_mohm.max(true_mohm);
                let value = record.resistance_mohm as f64;
                match (record.status, record.bound()) {
                    (ResistanceStatus::Ok, Bound::Exact) => {
                        life.resistance += 1;
                        let e = (value - true_mohm).abs() / true_mohm;
                        if e <= 0.05 {
                            life.within_5 += 1;
                        }
                        if e > 0.20 {
                            life.beyond_20.push(format!(
                                "{label} op {}: {value} mOhm, true {true_mohm}",
                                record.op
                            ));
                        }
                    }
                    (status, _) => {
                        life.bounds += 1;
                        let confirmed = match status {
                            ResistanceStatus::Open => !truth.closed,
                            _ => truth.closed,
                        };
                        if !confirmed {
                            life.unconfirmed.push(format!(
                                "{label} op {}: {status:?} but the contacts were {}",
                                record.op,
                                if truth.closed { "closed" } else { "open" }
                            ));
                        }
                        if truth.closed && value > true_mohm * (1.0 + 1e-6) {
                            life.bounds_above_truth.push(format!(
                                "{label} op {}: at least {value} mOhm, true {true_mohm}",
                                record.op
                            ));
                        }
                    }
                }
            }
            SimEvent::Operation { record, truth, .. } => {
                life.recorded += 1;
                if sim.rig().surface().copper_exposed > 0.0 {
                    life.on_copper += 1;
                }
                let Some(truth) = truth else {
                    life.unconfirmed
                        .push(format!("{label} op {}: no truth", record.op));
                    continue;
                };
                if record.status != OpStatus::Ok {
                    if let Err(why) = confirm(&record, &truth) {
                        life.unconfirmed.push(format!(
                            "{label} op {} {:?}: {why}",
                            record.op, record.status
                        ));
                    }
                    continue;
                }
                life.ok += 1;
                life.timed += 1;
                let pairs = time_pairs(&record, &truth);
                if all_within(&record, &pairs, 2.0) {
                    life.within_2 += 1;
                }
                if !all_within(&record, &pairs, 5.0) {
                    life.beyond_5
                        .push(format!("{label} op {}: {pairs:?}", record.op));
                }
                if let (Some(v), Some(lo), Some(hi)) = (
                    record.vmin_v,
                    truth.min_arc_voltage_v,
                    truth.peak_arc_voltage_v,
                ) {
                    // between the material's minimum arc voltage and the arc's peak, give or
                    // take two steps of channel 1 at the contact (+-20 V range over the 0.125
                    // divider: 2.5 V) and its noise
                    life.vmin += 1;
                    let tol = 2.0 * 20.0 / 128.0 / 0.125 + 0.2;
                    if (v as f64) < lo - tol || (v as f64) > hi + tol {
                        life.vmin_bad.push(format!(
                            "{label} op {}: V_min {v} V, the arc burned at {lo}-{hi} V",
                            record.op
                        ));
                    }
                }
                if record.kind == OpKind::Electrical {
                    life.energy += 1;
                    if !energy_within(&record, &truth, ac, c.supply.current_a) {
                        life.energy_bad.push(format!(
                            "{label} op {}: arc energy {} J vs true {} J",
                            record.op, record.arc_energy_j, truth.true_arc_energy_j
                        ));
                    }
                }
            }
            SimEvent::Finished(FinishStatus::Stopped(Fault::ContactDidNotOpen))
                if sim.rig().welded() =>
            {
                life.welded += 1;
            }
            SimEvent::Finished(FinishStatus::Stopped(f)) => {
                life.stopped
                    .push(format!("{label}: stopped by {f:?}\n{text}"));
            }
            _ => {}
        }
    }
    life.makes += sim.progress().ops_done;
}

fn assert_true_over_life(life: &Life) {
    let show = |v: &[String]| v.iter().take(8).cloned().collect::<Vec<_>>().join("\n");
    eprintln!("{}", life.report());
    assert!(
        life.stopped.is_empty(),
        "station faults:\n{}",
        show(&life.stopped)
    );
    assert!(
        life.unconfirmed.is_empty(),
        "statuses the truth does not bear out:\n{}",
        show(&life.unconfirmed)
    );
    assert!(
        life.within_5 as f64 >= 0.99 * life.resistance as f64,
        "resistance off: {}",
        life.report()
    );
    assert!(
        life.beyond_20.is_empty(),
        "resistance beyond 20 %:\n{}",
        show(&life.beyond_20)
    );
    assert!(
        life.bounds_above_truth.is_empty(),
        "lower bounds above the truth:\n{}",
        show(&life.bounds_above_truth)
    );
    assert!(
        life.ok as f64 >= 0.99 * life.recorded as f64,
        "too few ok: {}",
        life.report()
    );
    assert!(
        life.within_2 as f64 >= 0.99 * life.timed as f64,
        "times off: {}",
        life.report()
    );
    assert!(
        life.beyond_5.is_empty(),
        "times beyond 5 periods:\n{}",
        show(&life.beyond_5)
    );
    assert!(
        life.energy_bad.is_empty(),
        "arc energy off:\n{}",
        show(&life.energy_bad)
    );
    assert!(
        life.vmin_bad.is_empty(),
        "V_min off:\n{}",
        show(&life.vmin_bad)
    );
}

/// `n` Experiment 2 campaigns of `makes` makes and `exp1` Experiment 1 ones of `cycles` cycles.
fn batch(seed: u64, n: usize, makes: u32, exp1: usize, cycles: u32) -> Life {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut life = Life::default();
    let only = std::env::var("LIFE_ONLY").ok();
    let mut texts: Vec<String> = (0..n).map(|i| random_exp2(&mut rng, i, makes)).collect();
    texts.extend((0..exp1).map(|i| exp1_30a(&mut rng, i, cycles)));
    for text in texts {
        if only
            .as_ref()
            .is_some_and(|o| !text.contains(&format!("name = \"{o}\"")))
        {
            continue;
        }
        run_one(&text, &mut life);
    }
    life
}

#[test]
fn whole_life() {
    let life = batch(25, 3, 100_000, 1, 3_000);
    assert_true_over_life(&life);
    // The campaigns reach worn contacts: copper shows in at least one of them.
    assert!(
        life.on_copper > 0,
        "no campaign wore through: {}",
        life.report()
    );
}

#[test]
#[ignore = "long: dozens of campaigns of 10^5 makes; run with --release -- --ignored --nocapture"]
fn whole_life_long() {
    let env = |k: &str, d: u64| {
        std::env::var(k)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let n = env("LIFE_CAMPAIGNS", 36) as usize;
    let life = batch(env("LIFE_SEED", 1986), n, 100_000, 2, 1_000_000);
    assert_true_over_life(&life);
}

/// Contacts of milliohms to tens of ohms (the rig's contact resistivity scaled up, as a tarnished
/// or contaminated pair would be) measured end to end: each record is within 5 % of the rig's
/// truth, or a lower bound below it once the drop is beyond the recorder's top range (past
/// about 7 ohm) or the current below the trigger (past about 10 ohm).
#[test]
fn ohms_are_measured_or_bounded_end_to_end() {
    let text = "name = \"ohms\"\nexperiment = \"exp2\"\nseed = 4\ncontacts = \"rivet\"\n\
                [sequence]\ncycles = 6\nrecord_every = 6\nresistance_every = 1\n";
    let c = CampaignFile::parse(text, "ohms.toml").unwrap();
    let mut seen = std::collections::BTreeSet::new();
    for scale in [1.0, 30.0, 1e3, 1e4, 3e4, 1e5, 1e6] {
        let mut spec = spec_of(&c);
        spec.model.rivet.resistance.resistivity_ohm_m *= scale;
        let mut sim = Simulation::new(spec).unwrap();
        while let Some(ev) = sim.next_event() {
            match ev {
                SimEvent::Resistance { record, truth } => {
                    let t = truth.unwrap().resistance_ohm * 1e3;
                    let v = record.resistance_mohm as f64;
                    seen.insert(format!("{:?}", record.status));
                    match record.bound() {
                        Bound::Exact => assert!(
                            (v - t).abs() <= 0.05 * t,
                            "x{scale}: {record:?} against {t} mOhm"
                        ),
                        Bound::Lower => {
                            assert!(v <= t && v > 0.0, "x{scale}: {record:?} against {t} mOhm")
                        }
                    }
                }
                SimEvent::Finished(f) => assert_eq!(f, FinishStatus::Completed, "x{scale}"),
                _ => {}
            }
        }
    }
    assert!(
        seen.contains("Ok") && seen.contains("OverRange"),
        "{seen:?}"
    );
}

/// A campaign snapshotted after its resistance measurement has changed range (a contact worn
/// through at 30 A) and restored goes on exactly as the uninterrupted one: the range is part of
/// the firmware's position.
#[test]
fn a_worn_contact_resumes_on_its_range() {
    use station_sim::runner::Polled;
    let text = "name = \"worn\"\nexperiment = \"exp2\"\nseed = 2\ncontacts = \"pivot\"\n\
                [supply]\nkind = \"ac\"\nvoltage_v = 200\ncurrent_a = 30\n\
                [sequence]\ncycles = 12000\nrecord_every = 100\nresistance_every = 50\n";
    let c = CampaignFile::parse(text, "worn.toml").unwrap();
    let whole: Vec<String> = {
        let mut sim = Simulation::new(spec_of(&c)).unwrap();
        std::iter::from_fn(|| sim.next_event())
            .map(|e| format!("{e:?}"))
            .collect()
    };
    let mut sim = Simulation::new(spec_of(&c)).unwrap();
    let mut before = Vec::new();
    let snap = loop {
        match sim
            .poll_event()
            .expect("the campaign runs past the snapshot")
        {
            Polled::Event(e) => before.push(format!("{e:?}")),
            // on a range the campaign file's profile does not start on (20 mV)
            Polled::Boundary
                if before
                    .iter()
                    .rfind(|e| e.starts_with("Range"))
                    .is_some_and(|e| !e.contains("to_mv: 20.0"))
                    && sim.progress().ops_done % 50 == 10 =>
            {
                break sim.snapshot().expect("a snapshot at a boundary");
            }
            Polled::Boundary => {}
        }
    };
    let mut resumed = Simulation::restore(spec_of(&c), &snap).unwrap();
    let after: Vec<String> = std::iter::from_fn(|| resumed.next_event())
        .map(|e| format!("{e:?}"))
        .collect();
    assert_eq!(whole.len(), before.len() + after.len());
    assert_eq!(&whole[..before.len()], &before[..]);
    assert_eq!(&whole[before.len()..], &after[..]);
    assert!(after.iter().any(|e| e.starts_with("Resistance")));
}
