//! Acceptance: at 12 A d.c., over settings that give mean T'_m from ~0.2 to ~1.5 ms, mean T'_e lies
//! within 0.1 ms of max(0, T'_m - 0.3 ms) (figs 5.15/5.16); in cycle mode 1 the mean K1 lies between 0
//! and +0.15 ms (fig 5.13: +66 us); in cycle mode 2 the first electrical bounce is the shorter
//! (Table 5.3: K1 about -0.06 to -0.09 ms).

use hal_sim::calibration::{mean, Harness, OpKind};
use hal_sim::{ContactKind, RigConfig, SupplyConfig};

fn rig(kind: ContactKind, h: f64, f: f64, i: f64) -> RigConfig {
    RigConfig {
        contacts: kind,
        stop_mm: h,
        force_n: f,
        supply: SupplyConfig::dc(120.0, i),
        ..RigConfig::default()
    }
}

/// Cycle mode 2 at one setting: (mean T'_m, mean T'_e, mean K1).
fn mode2(kind: ContactKind, h: f64, cycles: usize, seed: u64) -> (f64, f64, f64) {
    let mut hs = Harness::new(rig(kind, h, 2.7, 12.0), seed);
    for _ in 0..40 {
        hs.op(OpKind::Mechanical);
    }
    let (mut tpm, mut tpe, mut mb1, mut eb1) = (vec![], vec![], vec![], vec![]);
    for c in 0..cycles + 2 {
        let m: Vec<_> = (0..5).map(|_| hs.op(OpKind::Mechanical)).collect();
        let e: Vec<_> = (0..5).map(|_| hs.op(OpKind::Electrical)).collect();
        if c < 2 {
            continue;
        }
        tpm.extend(m.iter().map(|t| t.true_subsequent_bounce_ms));
        mb1.extend(m.iter().map(|t| t.true_first_bounce_ms));
        tpe.extend(e.iter().map(|t| t.true_subsequent_bounce_ms));
        eb1.extend(e.iter().map(|t| t.true_first_bounce_ms));
    }
    (mean(&tpm), mean(&tpe), mean(&eb1) - mean(&mb1))
}

#[test]
fn subsequent_electrical_bounce_is_mechanical_minus_0_3_ms() {
    let mut covered = (f64::MAX, f64::MIN);
    let mut bad = vec![];
    for (k, h) in [0.3, 0.4, 0.6, 0.75, 1.0, 1.5, 1.9].into_iter().enumerate() {
        let (tpm, tpe, _) = mode2(ContactKind::Rivet, h, 80, 700 + k as u64);
        let target = (tpm - 0.3).max(0.0);
        println!(
            "rivet h {h:.2}: T'm {tpm:.3} T'e {tpe:.3} target {target:.3} diff {:+.3}",
            tpe - target
        );
        covered = (covered.0.min(tpm), covered.1.max(tpm));
        if (tpe - target).abs() > 0.1 {
            bad.push(h);
        }
    }
    assert!(
        covered.0 < 0.3 && covered.1 > 1.3,
        "settings must span T'm 0.2..1.5: {covered:?}"
    );
    assert!(
        bad.is_empty(),
        "|T'e - max(0, T'm - 0.3)| > 0.1 ms at h = {bad:?}"
    );
}

#[test]
fn k1_positive_in_mode_1_negative_in_mode_2() {
    for (kind, seed) in [(ContactKind::Pivot, 11), (ContactKind::Rivet, 12)] {
        let mut hs = Harness::new(rig(kind, 1.0, 2.7, 12.0), seed);
        for _ in 0..40 {
            hs.op(OpKind::Mechanical);
        }
        let mut k1 = vec![];
        for _ in 0..100 {
            let m = hs.op(OpKind::Mechanical);
            let e = hs.op(OpKind::Electrical);
            k1.push(e.true_first_bounce_ms - m.true_first_bounce_ms);
        }
        let k1 = mean(&k1);
        println!("{kind:?} mode 1: mean K1 {k1:+.3} ms");
        assert!((0.0..=0.15).contains(&k1), "{kind:?} mode-1 K1 {k1}");
    }
    let (_, _, k1) = mode2(ContactKind::Rivet, 0.75, 20, 13);
    println!("rivet mode 2: mean K1 {k1:+.3} ms");
    assert!(k1 < 0.0, "mode-2 K1 {k1}");
}
