//! Acceptance: the mean bounce of Experiment 2's a.c. make-only endurance (thesis 5.4.2): 200 V 16 A
//! 50 Hz, h = 0.5 mm, F = 1.4 N; rivets 2.13 ms, pivots 1.52 ms over the run, within 25 %, and the
//! rivets bounce clearly longer than the pivots.
//!
//! At this small gap and low force the first impact (about 0.09 m/s) reaches the first impact's
//! elastic limit, and the cold-weld adhesion is that of a 1.4 N junction (adhesion work proportional
//! to the Holm load-bearing area). The elastic limit is set to the largest value the d.c. figures
//! allow (figs 5.15/5.16 at h 0.3 mm); this figure only told which way to look (docs/model.md, 2).

use hal_sim::calibration::{mean, Harness, OpKind};
use hal_sim::{ContactKind, RigConfig, SupplyConfig};

/// Mean total bounce (ms) of `ops` a.c. make operations on new contacts.
fn ac_mean_bounce(kind: ContactKind, ops: usize, seed: u64) -> (f64, f64) {
    let cfg = RigConfig {
        contacts: kind,
        stop_mm: 0.5,
        force_n: 1.4,
        supply: SupplyConfig::ac(200.0, 16.0, 50.0),
        ..RigConfig::default()
    };
    let mut h = Harness::new(cfg, seed);
    // Not a whole number of 20 ms periods: the impact phase on the a.c. wave wanders.
    h.cooldown = station_time::Duration::from_millis(1_237);
    let mut total = Vec::with_capacity(ops);
    let mut first = Vec::with_capacity(ops);
    for _ in 0..ops {
        let t = h.op(OpKind::Electrical);
        total.push(t.true_total_bounce_ms);
        first.push(t.true_first_bounce_ms);
    }
    (mean(&total), mean(&first))
}

#[test]
fn ac_endurance_mean_bounce_rivet_and_pivot() {
    let mut bad = vec![];
    let mut means = vec![];
    for (kind, thesis) in [(ContactKind::Rivet, 2.13), (ContactKind::Pivot, 1.52)] {
        let mut per_seed = vec![];
        for seed in [52, 53] {
            let (t, b1) = ac_mean_bounce(kind, 3_000, seed);
            println!(
                "{kind:?} a.c. h 0.5 F 1.4, 3,000 ops, seed {seed}: mean bounce {t:.3} ms (first bounce {b1:.3}); thesis {thesis} ms ({:+.1} %)",
                (t / thesis - 1.0) * 100.0
            );
            if (t / thesis - 1.0).abs() > 0.25 {
                bad.push(format!("{kind:?} seed {seed}: {t:.3} vs {thesis}"));
            }
            per_seed.push(t);
        }
        // The mean is a property of the run, not of the seed.
        let spread = (per_seed[0] - per_seed[1]).abs() / mean(&per_seed);
        assert!(spread < 0.05, "{kind:?}: seeds disagree by {spread:.3}");
        means.push(mean(&per_seed));
    }
    assert!(bad.is_empty(), "outside 25 %: {bad:?}");
    let ratio = means[0] / means[1];
    println!("rivet / pivot = {ratio:.2} (thesis 1.40)");
    assert!(
        ratio > 1.15,
        "rivets must bounce clearly longer: {ratio:.2}"
    );
}
