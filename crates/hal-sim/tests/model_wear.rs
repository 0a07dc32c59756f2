//! Acceptance: wear-out against what the thesis reports. After 10,000 a.c. makes at
//! 200 V 16 A (h 0.5 mm, F 1.4 N) neither the rivets' Ag/Ni overlay (fig 5.23) nor the blade's
//! silver inlay (fig 5.24) is worn through to copper; the thin inlay wears through soon after
//! (the rig's arcs alone; a hand-operated switch, about ten times as severe per make (4.9.1),
//! reaches copper within about 1,000 to 2,000 makes, fig 4.29h); once copper shows, the contact
//! resistance rises.

use hal_sim::calibration::{Harness, OpKind};
use hal_sim::{ContactKind, RigConfig, SupplyConfig};

fn harness(kind: ContactKind, current_a: f64) -> Harness {
    let cfg = RigConfig {
        contacts: kind,
        stop_mm: 0.5,
        force_n: 1.4,
        supply: SupplyConfig::ac(200.0, current_a, 50.0),
        ..RigConfig::default()
    };
    let mut h = Harness::new(cfg, 52);
    h.cooldown = station_time::Duration::from_millis(1_237);
    h
}

/// Makes until copper shows (at most `limit`), with the resistance before and the harness.
fn to_copper(kind: ContactKind, limit: usize) -> (Option<usize>, f64, Harness) {
    let mut h = harness(kind, 16.0);
    let r0 = h.measure_resistance();
    for n in 1..=limit {
        h.op(OpKind::Electrical);
        if h.rig.surface().copper_exposed > 0.0 {
            return (Some(n), r0, h);
        }
    }
    (None, r0, h)
}

#[test]
fn neither_layer_is_through_after_10000_makes_at_16_a() {
    for kind in [ContactKind::Rivet, ContactKind::Pivot] {
        let (n, _, h) = to_copper(kind, 10_000);
        let s = h.rig.surface();
        println!(
            "{kind:?}: 10,000 makes at 16 A, eroded {:.3} mm^3, copper {}",
            s.eroded_m3 * 1e9,
            n.map_or("not exposed".to_string(), |n| format!(
                "exposed at make {n}"
            ))
        );
        assert_eq!(n, None, "{kind:?} worn to copper within 10,000 makes");
    }
}

#[test]
fn the_thin_inlay_wears_through_and_then_the_resistance_rises() {
    let (n, r0, mut h) = to_copper(ContactKind::Pivot, 30_000);
    let n = n.expect("the 0.06 mm inlay wears through within 30,000 makes at 16 A");
    let hand = n as f64 / 10.0;
    println!("pivot inlay through at make {n} (about {hand:.0} hand makes at 10x severity)");
    assert!((10_000..20_000).contains(&n), "{n}");
    // A few thousand makes on: the copper's film raises the resistance.
    for _ in 0..3_000 {
        h.op(OpKind::Electrical);
    }
    let r1 = h.measure_resistance();
    let x = h.rig.surface().copper_exposed;
    println!(
        "3,000 makes later: {:.0} % of the footprint copper, R {:.3} -> {:.3} mOhm",
        x * 100.0,
        r0 * 1e3,
        r1 * 1e3
    );
    assert!(x > 0.1 && r1 > 1.2 * r0, "x {x}, R {r0} -> {r1}");
}
