//! Acceptance: contact resistance of rivets at 1.4 N between 0.2 and 0.5 mOhm and stable over 10,000
//! a.c. make operations (200 V 16 A, h 0.5 mm; fig 5.22); pivots below 1 mOhm; resistance falls with
//! force (fig 5.25); re-seating raises it (0.24 -> 0.48 -> 0.9 mOhm).

use hal_sim::calibration::{mean, Harness, OpKind};
use hal_sim::{ContactKind, RigConfig, SupplyConfig};

fn endurance(kind: ContactKind, ops: usize) -> (Vec<f64>, Vec<f64>, Harness) {
    let cfg = RigConfig {
        contacts: kind,
        stop_mm: 0.5,
        force_n: 1.4,
        supply: SupplyConfig::ac(200.0, 16.0, 50.0),
        ..RigConfig::default()
    };
    let mut h = Harness::new(cfg, 52);
    h.cooldown = station_time::Duration::from_millis(1_237); // random-ish a.c. phase, fast
    let mut r = vec![];
    let mut bounce = vec![];
    for n in 0..ops {
        let t = h.op(OpKind::Electrical);
        bounce.push(t.true_total_bounce_ms);
        if n % 50 == 49 {
            r.push(h.measure_resistance());
        }
    }
    (r, bounce, h)
}

#[test]
fn rivet_resistance_stable_over_10000_ac_makes() {
    let (r, bounce, h) = endurance(ContactKind::Rivet, 10_000);
    let r_mohm: Vec<f64> = r.iter().map(|x| x * 1e3).collect();
    let (lo, hi) = r_mohm
        .iter()
        .fold((f64::MAX, f64::MIN), |a, x| (a.0.min(*x), a.1.max(*x)));
    let (first, last) = (mean(&r_mohm[..20]), mean(&r_mohm[r_mohm.len() - 20..]));
    println!(
        "rivet a.c. 10,000 ops: R {lo:.3}..{hi:.3} mOhm, first 1000 ops {first:.3}, last 1000 {last:.3}; mean bounce {:.3} ms; eroded {:.3} mm^3",
        mean(&bounce),
        h.rig.surface().eroded_m3 * 1e9
    );
    assert!(lo > 0.2 && hi < 0.5, "R out of 0.2..0.5 mOhm: {lo}..{hi}");
    assert!(
        (last / first - 1.0).abs() < 0.25,
        "not stable: {first} -> {last}"
    );
    assert_eq!(h.rig.relay_switched_under_load(), 0);
}

#[test]
fn pivot_resistance_below_1_mohm() {
    let (r, bounce, _) = endurance(ContactKind::Pivot, 2_000);
    let hi = r.iter().cloned().fold(f64::MIN, f64::max) * 1e3;
    println!(
        "pivot a.c. 2,000 ops: R max {hi:.3} mOhm, mean bounce {:.3} ms",
        mean(&bounce)
    );
    assert!(hi < 1.0);
}

#[test]
fn resistance_falls_with_force_and_rises_on_reseating() {
    let (_, _, mut h) = endurance(ContactKind::Rivet, 200);
    let mut by_force = vec![];
    for f in [0.5, 1.0, 1.4, 2.0, 3.0] {
        h.rig.set_force_n(f);
        by_force.push(h.measure_resistance());
    }
    println!(
        "R vs F (0.5..3 N), mOhm: {:?}",
        by_force
            .iter()
            .map(|r| (r * 1e4).round() / 10.0)
            .collect::<Vec<_>>()
    );
    assert!(
        by_force.windows(2).all(|w| w[1] < w[0]),
        "R must fall with force"
    );
    h.rig.set_force_n(2.0);
    let r0 = h.measure_resistance();
    h.rig.reseat();
    let r1 = h.measure_resistance();
    h.rig.reseat();
    let r2 = h.measure_resistance();
    println!(
        "re-seating at 2 N: {:.3} -> {:.3} -> {:.3} mOhm (thesis 0.24 -> 0.48 -> 0.9)",
        r0 * 1e3,
        r1 * 1e3,
        r2 * 1e3
    );
    assert!(r1 > 1.5 * r0 && r2 > 1.5 * r1);
}
