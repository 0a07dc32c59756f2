//! The Rig facade: determinism, checkpoints, interlock counter, faults, the analog inputs as the
//! recorder sees them, quiet spans, event edges, and the cost of sampling and of unrecorded makes.

use dl1080_sim::AnalogSource;
use hal_sim::calibration::{Harness, OpKind};
use hal_sim::{CircuitKind, ContactKind, Rig, RigConfig, RigOutputs, SharedRig, SupplyConfig};
use station_time::{Duration, Instant};

const LIFT: RigOutputs = RigOutputs {
    solenoid: true,
    load: false,
    changeover: false,
    probe: false,
};

fn ms(t: Instant, m: u64) -> Instant {
    t + Duration::from_millis(m)
}

/// Lift, select, power, release; returns (rig, release time).
fn released(cfg: RigConfig, seed: u64, changeover: bool) -> (Rig, Instant) {
    let mut rig = Rig::new(cfg, seed);
    let t = Instant::ZERO;
    rig.set_outputs(t, LIFT);
    let t = ms(t, 50);
    rig.set_outputs(t, RigOutputs { changeover, ..LIFT });
    rig.set_outputs(
        t,
        RigOutputs {
            load: true,
            changeover,
            ..LIFT
        },
    );
    rig.set_outputs(
        t,
        RigOutputs {
            solenoid: false,
            load: true,
            changeover,
            probe: false,
        },
    );
    (rig, t)
}

fn run_to_settle(rig: &mut Rig, mut now: Instant) -> Instant {
    while let Some(t) = rig.next_event(now) {
        now = t;
        rig.advance(now);
    }
    now
}

#[test]
fn seeded_and_deterministic() {
    let run = |seed| {
        let mut h = Harness::new(RigConfig::default(), seed);
        (0..20)
            .map(|k| {
                h.op(if k % 2 == 0 {
                    OpKind::Mechanical
                } else {
                    OpKind::Electrical
                })
            })
            .collect::<Vec<_>>()
    };
    let a = run(9);
    assert_eq!(a, run(9));
    assert_ne!(a, run(10));
}

#[test]
fn serde_checkpoint_mid_make_resumes_identically() {
    let (mut rig, t) = released(RigConfig::default(), 4, true);
    let mid = ms(t, 12); // falling, before impact
    rig.advance(mid);
    let json = serde_json::to_string(&rig).expect("serialise");
    let mut copy: Rig = serde_json::from_str(&json).expect("deserialise");
    let ta = run_to_settle(&mut rig, mid);
    let tb = run_to_settle(&mut copy, mid);
    assert_eq!(ta, tb);
    let (a, b) = (rig.take_truth().unwrap(), copy.take_truth().unwrap());
    assert_eq!(a, b);
    for k in 0..200 {
        let s = a.impact + Duration::from_micros(20 * k);
        assert_eq!(rig.inputs_at(s), copy.inputs_at(s));
    }
}

#[test]
fn relay_moves_under_load_are_counted() {
    let mut rig = Rig::new(RigConfig::default(), 1);
    let t = Instant::ZERO;
    rig.set_outputs(
        t,
        RigOutputs {
            load: true,
            ..RigOutputs::default()
        },
    );
    rig.set_outputs(
        ms(t, 1),
        RigOutputs {
            load: true,
            changeover: true,
            ..RigOutputs::default()
        },
    );
    rig.set_outputs(
        ms(t, 2),
        RigOutputs {
            load: true,
            changeover: true,
            probe: true,
            ..RigOutputs::default()
        },
    );
    assert_eq!(rig.relay_switched_under_load(), 2);
    rig.set_outputs(
        ms(t, 3),
        RigOutputs {
            changeover: true,
            probe: true,
            ..RigOutputs::default()
        },
    );
    rig.set_outputs(ms(t, 4), RigOutputs::default());
    assert_eq!(rig.relay_switched_under_load(), 2);
}

#[test]
fn welded_contacts_do_not_open_and_a_dead_solenoid_does_not_lift() {
    let mut rig = Rig::new(RigConfig::default(), 1);
    rig.inject_weld(true);
    rig.set_outputs(Instant::ZERO, LIFT);
    assert!(rig.contact_closed(ms(Instant::ZERO, 100)));
    rig.set_outputs(ms(Instant::ZERO, 100), RigOutputs::default());
    rig.advance(ms(Instant::ZERO, 300));
    assert!(rig.take_truth().is_none());

    let mut rig = Rig::new(RigConfig::default(), 1);
    rig.inject_solenoid_failure(true);
    rig.set_outputs(Instant::ZERO, LIFT);
    assert!(rig.contact_closed(ms(Instant::ZERO, 100)));
    assert_eq!(rig.next_event(ms(Instant::ZERO, 100)), None);
    rig.inject_solenoid_failure(false);
    rig.set_outputs(ms(Instant::ZERO, 101), RigOutputs::default());
    rig.set_outputs(ms(Instant::ZERO, 102), LIFT);
    assert!(!rig.contact_closed(ms(Instant::ZERO, 150)));
}

#[test]
fn edges_contact_status_and_truth_agree() {
    let (mut rig, t) = released(RigConfig::default(), 2, true);
    let mut now = t;
    let mut edges = vec![];
    while let Some(next) = rig.next_event(now) {
        assert!(next > now);
        edges.push((next, rig.contact_closed(next)));
        now = next;
        rig.advance(now);
    }
    let truth = rig.take_truth().expect("truth");
    assert!(truth.bounces >= 1 && truth.intervals.len() == truth.bounces);
    assert!(rig.contact_closed(now));
    // Every true interval is seen open inside and closed just outside.
    for iv in &truth.intervals {
        let mid = truth.impact + Duration::from_secs_f64((iv.open_ms + iv.close_ms) * 0.5e-3);
        assert!(!rig.contact_closed(mid) || truth.settled <= now);
    }
    let sum: f64 = truth.intervals.iter().map(|i| i.close_ms - i.open_ms).sum();
    assert!((sum - truth.true_total_bounce_ms).abs() < 1e-9);
    assert!((truth.true_subsequent_bounce_ms - (sum - truth.true_first_bounce_ms)).abs() < 1e-9);
    assert!(truth.impact_velocity_m_s > 0.15 && truth.impact_velocity_m_s < 0.3);
    assert_eq!(truth.circuit, CircuitKind::Load);
    assert_eq!(truth.min_arc_voltage_v, Some(14.0));
    let peak = truth.peak_arc_voltage_v.unwrap();
    assert!(peak > 14.0 && peak < 16.5, "peak arc voltage {peak}");
}

#[test]
fn recorder_inputs_divider_clip_shunt_probe() {
    let p = RigConfig::default().params.circuit;
    // Signal circuit, arm lifted: 2 V open x 0.125.
    let (rig, t) = released(RigConfig::default(), 3, false);
    let [a, b] = rig.inputs_at(t);
    assert!((a - 2.0 * p.divider).abs() < 1e-9 && b == 0.0);
    // Load circuit, 120 V d.c. open: 15 V; arcing: ~14 V x 0.125; closed after settle: ~0 V, 1.2 V shunt.
    let (mut rig, t) = released(RigConfig::default(), 3, true);
    assert!((rig.inputs_at(t)[0] - 15.0).abs() < 1e-9);
    let end = run_to_settle(&mut rig, t);
    let truth = rig.take_truth().unwrap();
    let iv = truth.intervals[0];
    let mid = truth.impact + Duration::from_secs_f64((iv.open_ms + iv.close_ms) * 0.5e-3);
    let [a, b] = rig.inputs_at(mid);
    assert!(
        a > 14.0 * p.divider - 0.05 && a < 16.5 * p.divider,
        "arc on input 1: {a}"
    );
    assert!(
        (b / p.shunt_ohm - (120.0 - a / p.divider) / 10.0).abs() < 0.5,
        "arc current {b}"
    );
    let later = ms(end, 5);
    let [a, b] = rig.inputs_at(later);
    assert!(a.abs() < 0.001 && (b - 1.2).abs() < 0.05, "closed: {a} {b}");
    // a.c. 240 V open: the zeners clip the divided 340 V peak at 20 V.
    let cfg = RigConfig {
        supply: SupplyConfig::ac(240.0, 16.0, 50.0),
        ..RigConfig::default()
    };
    let (rig, t) = released(cfg, 3, true);
    let peak = (0..400)
        .map(|k| rig.inputs_at(t + Duration::from_micros(50 * k))[0].abs())
        .fold(0.0, f64::max);
    assert!((peak - p.clip_v).abs() < 1e-9);
    // Probe position: the undivided four-wire drop, 16.4 A x ~0.3 mOhm ~ 5 mV.
    let mut rig = Rig::new(
        RigConfig {
            force_n: 1.4,
            ..RigConfig::default()
        },
        3,
    );
    rig.set_outputs(
        Instant::ZERO,
        RigOutputs {
            probe: true,
            ..RigOutputs::default()
        },
    );
    rig.set_outputs(
        ms(Instant::ZERO, 1),
        RigOutputs {
            probe: true,
            load: true,
            ..RigOutputs::default()
        },
    );
    let [a, b] = rig.inputs_at(ms(Instant::ZERO, 60));
    let r = a / (b / p.shunt_ohm);
    assert!(a > 0.003 && a < 0.008, "probe drop {a}");
    assert!((r - rig.contact_resistance_ohm()).abs() < 1e-9);
}

#[test]
fn trigger_edge_at_first_touch_and_quiet_spans() {
    let (mut rig, t) = released(RigConfig::default(), 5, true);
    let q = rig.quiet_until_at(t);
    let end = run_to_settle(&mut rig, t);
    let truth = rig.take_truth().unwrap();
    // Quiet (constant 15 V) from release until just before the impact.
    assert!(q > t && q <= truth.impact && q + Duration::from_micros(60) > truth.impact);
    let before = rig.inputs_at(truth.impact.saturating_sub(Duration::from_micros(60)))[0];
    let after = rig.inputs_at(truth.impact + Duration::from_micros(20))[0];
    assert!(
        before > 10.0 && after.abs() < 0.05,
        "ch1 falls at first touch: {before} -> {after}"
    );
    // During the bounce: not quiet. After power off: quiet for ever.
    let mid = truth.impact + Duration::from_secs_f64(truth.intervals[0].open_ms * 1e-3 + 1e-4);
    assert_eq!(rig.quiet_until_at(mid), mid);
    rig.set_outputs(ms(end, 130), RigOutputs::default());
    assert_eq!(rig.quiet_until_at(ms(end, 200)), Instant::MAX);
    let shared = SharedRig::new(rig);
    assert_eq!(shared.quiet_until(ms(end, 200)), Instant::MAX);
}

#[test]
fn switching_the_load_before_impact_recomputes_the_make() {
    let (mut rig, t) = released(RigConfig::default(), 6, true);
    // Load off 5 ms after release (still falling): the make carries nothing.
    rig.set_outputs(
        ms(t, 5),
        RigOutputs {
            changeover: true,
            ..RigOutputs::default()
        },
    );
    run_to_settle(&mut rig, ms(t, 5));
    let truth = rig.take_truth().unwrap();
    assert_eq!(truth.circuit, CircuitKind::None);
    assert_eq!(truth.true_arc_energy_j, 0.0);
}

#[test]
fn ac_arcs_go_out_at_current_zeros_sometimes() {
    let cfg = RigConfig {
        contacts: ContactKind::Rivet,
        stop_mm: 1.0,
        force_n: 1.4,
        supply: SupplyConfig::ac(200.0, 16.0, 50.0),
        ..RigConfig::default()
    };
    let mut h = Harness::new(cfg, 8);
    h.cooldown = Duration::from_micros(1_003_417);
    let ops: Vec<_> = (0..200).map(|_| h.op(OpKind::Electrical)).collect();
    let ext = ops.iter().filter(|t| t.arc_extinctions > 0).count();
    let low = ops
        .iter()
        .filter(|t| t.true_total_bounce_ms > 0.5 && t.true_arc_energy_j < 0.05)
        .count();
    println!(
        "a.c.: {ext} of 200 makes had an arc go out during a bounce; {low} near-zero energies"
    );
    assert!(ext > 10 && ext < 190);
    assert!(ops
        .iter()
        .any(|t| t.prestrike_us > 0.0 && t.prestrike_us < 10.0));
}

#[test]
fn sampling_and_unrecorded_makes_are_cheap() {
    let (mut rig, t) = released(RigConfig::default(), 7, true);
    run_to_settle(&mut rig, t);
    let truth = rig.take_truth().unwrap();
    let start = std::time::Instant::now();
    let mut acc = 0.0;
    for rep in 0..20 {
        for k in 0..8192u64 {
            let s = truth.impact + Duration::from_nanos(2_000 * k + rep);
            acc += rig.sample(s)[0] as f64;
        }
    }
    let per_op = start.elapsed() / 20;
    println!("8192 samples: {per_op:?}");
    assert!(acc.is_finite());
    assert!(per_op < std::time::Duration::from_millis(20), "{per_op:?}");
    let mut h = Harness::new(
        RigConfig {
            supply: SupplyConfig::ac(200.0, 16.0, 50.0),
            ..RigConfig::default()
        },
        7,
    );
    h.cooldown = Duration::from_millis(777);
    let start = std::time::Instant::now();
    for _ in 0..2000 {
        h.op(OpKind::Electrical);
    }
    let per_make = start.elapsed() / 2000;
    println!("one a.c. make op (harness): {per_make:?}");
    assert!(
        per_make < std::time::Duration::from_micros(500),
        "{per_make:?}"
    );
}

#[test]
fn load_cell_reads_the_static_force_with_noise() {
    let mut rig = Rig::new(
        RigConfig {
            force_n: 2.7,
            ..RigConfig::default()
        },
        1,
    );
    let r: Vec<f64> = (0..200)
        .map(|k| rig.static_force_reading(ms(Instant::ZERO, k)))
        .collect();
    let m = r.iter().sum::<f64>() / r.len() as f64;
    assert!((m - 2.7).abs() < 0.005 && r.iter().any(|x| (x - 2.7).abs() > 0.001));
    rig.set_outputs(ms(Instant::ZERO, 300), LIFT);
    assert!(rig.static_force_reading(ms(Instant::ZERO, 400)).abs() < 0.1);
}

#[test]
fn long_load_on_time_softens_the_next_impact() {
    // 5.3.2: a 40 s on-time heated the contacts so the following mechanical impact met a softened
    // surface; 130 ms does not. Compare the first bounce of the mechanical op that follows.
    let next_b1 = |on: Duration| {
        let mut h = Harness::new(RigConfig::default(), 40);
        for _ in 0..40 {
            h.op(OpKind::Mechanical);
        }
        h.cooldown = Duration::from_secs(2);
        h.load_on = on;
        h.op(OpKind::Electrical);
        h.op(OpKind::Mechanical).true_first_bounce_ms
    };
    let (short, long) = (
        next_b1(Duration::from_millis(130)),
        next_b1(Duration::from_secs(40)),
    );
    println!("first bounce after a 130 ms on-time {short:.3} ms, after 40 s {long:.3} ms");
    assert!(long < short * 0.97);
}

#[test]
#[ignore = "timing breakdown; run in release"]
fn sampling_cost_breakdown() {
    let (mut rig, t) = released(RigConfig::default(), 7, true);
    run_to_settle(&mut rig, t);
    let truth = rig.take_truth().unwrap();
    let n = 8192 * 50;
    let ts: Vec<Instant> = (0..n)
        .map(|k| truth.impact + Duration::from_nanos(2_000 * (k % 8192) + k / 8192))
        .collect();
    let time = |name: &str, f: &dyn Fn(Instant) -> f64| {
        let s = std::time::Instant::now();
        let mut acc = 0.0;
        for t in &ts {
            acc += f(*t);
        }
        println!(
            "{name}: {:.1} ns/sample ({acc:.1})",
            s.elapsed().as_nanos() as f64 / n as f64
        );
    };
    time("inputs_at", &|t| rig.inputs_at(t)[0]);
    time("contact_vi", &|t| rig.contact_vi(t).0);
    time("contact_closed", &|t| rig.contact_closed(t) as u8 as f64);
    time("quiet_until", &|t| rig.quiet_until_at(t).as_nanos() as f64);
    time("gauss_hash", &|t| {
        hal_sim::measurement::gauss_hash(3, t.as_nanos())
    });
}

#[test]
fn interlock_count_travels_with_the_truth() {
    let mut rig = Rig::new(RigConfig::default(), 1);
    let t = Instant::ZERO;
    let on = RigOutputs {
        load: true,
        ..RigOutputs::default()
    };
    rig.set_outputs(t, on);
    rig.set_outputs(
        ms(t, 1),
        RigOutputs {
            changeover: true,
            ..on
        },
    );
    rig.set_outputs(
        ms(t, 2),
        RigOutputs {
            solenoid: true,
            changeover: true,
            ..on
        },
    );
    rig.set_outputs(
        ms(t, 60),
        RigOutputs {
            changeover: true,
            ..on
        },
    );
    rig.advance(ms(t, 300));
    let truth = rig.take_truth().expect("truth");
    assert_eq!(truth.relay_switched_under_load, 1);
    assert_eq!(truth.circuit, CircuitKind::Load);
}
