//! Acceptance: 1000 mechanical operations on new pivot contacts (h 1 mm, F 2.7 N, fig 5.8): first
//! bounce consistent (CV under 10 %), total bounce scattered, first bounce rising over the first ~30
//! operations (work hardening).

use hal_sim::calibration::{cv, mean, Harness, OpKind};
use hal_sim::{ContactKind, RigConfig, SupplyConfig};

#[test]
fn thousand_mechanical_operations_on_new_pivots() {
    let cfg = RigConfig {
        contacts: ContactKind::Pivot,
        stop_mm: 1.0,
        force_n: 2.7,
        supply: SupplyConfig::dc(120.0, 16.0),
        ..RigConfig::default()
    };
    let mut h = Harness::new(cfg, 58);
    let ops: Vec<_> = (0..1000).map(|_| h.op(OpKind::Mechanical)).collect();
    let b1: Vec<f64> = ops.iter().map(|t| t.true_first_bounce_ms).collect();
    let tot: Vec<f64> = ops.iter().map(|t| t.true_total_bounce_ms).collect();
    let sub: Vec<f64> = ops.iter().map(|t| t.true_subsequent_bounce_ms).collect();
    let i1: Vec<f64> = ops.iter().map(|t| t.first_impact_ms).collect();
    let early = mean(&b1[0..5]);
    let later = mean(&b1[30..60]);
    println!(
        "B1 mean {:.3} ms CV {:.1} %; I1 CV {:.1} %; T mean {:.3} CV {:.1} %; T' mean {:.3} CV {:.1} %",
        mean(&b1),
        cv(&b1) * 100.0,
        cv(&i1) * 100.0,
        mean(&tot),
        cv(&tot) * 100.0,
        mean(&sub),
        cv(&sub) * 100.0
    );
    println!(
        "B1 ops 1-5 {early:.3} ms, ops 31-60 {later:.3} ms ({:+.1} %)",
        (later / early - 1.0) * 100.0
    );
    assert!(cv(&b1) < 0.10, "first bounce CV {}", cv(&b1));
    assert!(cv(&i1) < 0.10, "first impact CV {}", cv(&i1));
    assert!(
        cv(&tot) > 2.0 * cv(&b1),
        "total bounce should scatter more than the first bounce"
    );
    assert!(
        cv(&sub) > 0.25,
        "subsequent bounce should be random: CV {}",
        cv(&sub)
    );
    assert!(
        later > early * 1.05,
        "first bounce should rise over the first ~30 ops: {early} -> {later}"
    );
    // ... and then stay level: ops 100-1000 drift less than 3 %.
    let (a, b) = (mean(&b1[100..300]), mean(&b1[800..1000]));
    assert!(
        (b / a - 1.0).abs() < 0.03,
        "first bounce drifts after hardening: {a} -> {b}"
    );
}

#[test]
fn electrical_operations_shorten_following_mechanical_bounces() {
    // Fig 5.10: two 120 V 20 A operations inside a run of mechanical ones shorten the next ones.
    let cfg = RigConfig {
        contacts: ContactKind::Pivot,
        stop_mm: 1.0,
        force_n: 2.7,
        supply: SupplyConfig::dc(120.0, 20.0),
        ..RigConfig::default()
    };
    let mut h = Harness::new(cfg, 510);
    let before: Vec<f64> = (0..40)
        .map(|_| h.op(OpKind::Mechanical).true_total_bounce_ms)
        .collect();
    h.op(OpKind::Electrical);
    h.op(OpKind::Electrical);
    let after: Vec<f64> = (0..3)
        .map(|_| h.op(OpKind::Mechanical).true_total_bounce_ms)
        .collect();
    println!(
        "T_m before {:.3} ms, just after two 20 A ops {:.3} ms",
        mean(&before[20..]),
        mean(&after)
    );
    assert!(mean(&after) < mean(&before[20..]));
}
