//! Acceptance: Table 5.3 (rivets, h 0.75 mm, F 2.7 N, 12 A d.c., cycle mode 2): means of T_m, t(mb1),
//! T'_m, T_e, t(eb1), T'_e within 20 % of the table.

use hal_sim::calibration::{mean, Harness, OpKind};
use hal_sim::{ContactKind, RigConfig, SupplyConfig};

#[test]
fn table_5_3_cycle_mode_2_means() {
    let cfg = RigConfig {
        contacts: ContactKind::Rivet,
        stop_mm: 0.75,
        force_n: 2.7,
        supply: SupplyConfig::dc(120.0, 12.0),
        ..RigConfig::default()
    };
    let mut h = Harness::new(cfg, 53);
    for _ in 0..40 {
        h.op(OpKind::Mechanical);
    }
    let (mut tm, mut mb1, mut tpm, mut te, mut eb1, mut tpe) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    for cycle in 0..30 {
        let m: Vec<_> = (0..5).map(|_| h.op(OpKind::Mechanical)).collect();
        let e: Vec<_> = (0..5).map(|_| h.op(OpKind::Electrical)).collect();
        if cycle < 5 {
            continue; // let the mode-2 surface cycle establish itself
        }
        for t in &m {
            tm.push(t.true_total_bounce_ms);
            mb1.push(t.true_first_bounce_ms);
            tpm.push(t.true_subsequent_bounce_ms);
        }
        for t in &e {
            te.push(t.true_total_bounce_ms);
            eb1.push(t.true_first_bounce_ms);
            tpe.push(t.true_subsequent_bounce_ms);
        }
    }
    let rows = [
        ("T_m", 2.55, mean(&tm)),
        ("t(mb1)", 1.78, mean(&mb1)),
        ("T'_m", 0.768, mean(&tpm)),
        ("T_e", 2.244, mean(&te)),
        ("t(eb1)", 1.692, mean(&eb1)),
        ("T'_e", 0.552, mean(&tpe)),
    ];
    let mut bad = Vec::new();
    for (name, thesis, model) in rows {
        let err = model / thesis - 1.0;
        println!(
            "{name:>7}: thesis {thesis:.3} ms, model {model:.3} ms ({:+.1} %)",
            err * 100.0
        );
        if err.abs() > 0.20 {
            bad.push(name);
        }
    }
    println!("K1 (mean) = {:+.3} ms", mean(&eb1) - mean(&mb1));
    assert!(bad.is_empty(), "outside 20 %: {bad:?}");
}
