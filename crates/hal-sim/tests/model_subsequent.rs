//! Acceptance: at 12 A d.c., over settings that give mean T'_m from ~0.2 to ~1.5 ms, mean T'_e lies
//! within 0.1 ms of max(0, T'_m - 0.3 ms) (figs 5.15/5.16), for rivets and pivots, in cycle modes 1
//! and 2; in cycle mode 1 the mean K1 lies between 0 and +0.15 ms (fig 5.13: +66 us); in cycle mode 2
//! K1 is smaller (Table 5.3: -0.06 to -0.09 ms; the model gets the direction, not the sign).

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

/// Cycle mode 1 at one setting: (mean T'_m, mean T'_e, mean K1).
fn mode1(kind: ContactKind, h: f64, cycles: usize, seed: u64) -> (f64, f64, f64) {
    let mut hs = Harness::new(rig(kind, h, 2.7, 12.0), seed);
    for _ in 0..40 {
        hs.op(OpKind::Mechanical);
    }
    let (mut tpm, mut tpe, mut k1) = (vec![], vec![], vec![]);
    for _ in 0..cycles {
        let m = hs.op(OpKind::Mechanical);
        let e = hs.op(OpKind::Electrical);
        tpm.push(m.true_subsequent_bounce_ms);
        tpe.push(e.true_subsequent_bounce_ms);
        k1.push(e.true_first_bounce_ms - m.true_first_bounce_ms);
    }
    (mean(&tpm), mean(&tpe), mean(&k1))
}

fn check_relation(name: &str, points: &[(f64, f64, f64)]) -> Vec<String> {
    let mut bad = vec![];
    let mut covered = (f64::MAX, f64::MIN);
    for &(h, tpm, tpe) in points {
        let target = (tpm - 0.3).max(0.0);
        println!(
            "{name} h {h:.2}: T'm {tpm:.3} T'e {tpe:.3} target {target:.3} diff {:+.3}",
            tpe - target
        );
        if tpm <= 1.6 {
            covered = (covered.0.min(tpm), covered.1.max(tpm));
            if (tpe - target).abs() > 0.1 {
                bad.push(format!("{name} h {h}: T'e {tpe:.3} vs {target:.3}"));
            }
        }
    }
    if !(covered.0 < 0.35 && covered.1 > 0.9) {
        bad.push(format!("{name}: settings span only T'm {covered:?}"));
    }
    bad
}

#[test]
fn subsequent_electrical_bounce_is_mechanical_minus_0_3_ms() {
    let mut bad = vec![];
    // Rivets, cycle mode 2 (Table 5.3's mode), T'm from ~0.2 to ~1.5 ms.
    let pts: Vec<_> = [0.3, 0.4, 0.6, 0.75, 1.0, 1.5, 1.75]
        .into_iter()
        .enumerate()
        .map(|(k, h)| {
            let (a, b, _) = mode2(ContactKind::Rivet, h, 150, 700 + k as u64);
            (h, a, b)
        })
        .collect();
    let span = pts
        .iter()
        .map(|p| p.1)
        .fold((f64::MAX, f64::MIN), |a, x| (a.0.min(x), a.1.max(x)));
    assert!(
        span.0 < 0.3 && span.1 > 1.4,
        "rivet mode-2 settings must span T'm 0.2..1.5: {span:?}"
    );
    bad.extend(check_relation("rivet mode 2", &pts));
    // Cycle mode 1 (fig 5.15) and pivots (fig 5.16): the same relation.
    for (kind, name, hs) in [
        (
            ContactKind::Rivet,
            "rivet mode 1",
            [0.3, 0.5, 0.75, 1.0, 1.5],
        ),
        (
            ContactKind::Pivot,
            "pivot mode 1",
            [0.5, 1.0, 1.75, 2.5, 3.0],
        ),
    ] {
        let pts: Vec<_> = hs
            .into_iter()
            .enumerate()
            .map(|(k, h)| {
                let (a, b, _) = mode1(kind, h, 500, 800 + k as u64);
                (h, a, b)
            })
            .collect();
        bad.extend(check_relation(name, &pts));
    }
    let pts: Vec<_> = [0.4, 0.75, 1.2, 2.0]
        .into_iter()
        .enumerate()
        .map(|(k, h)| {
            let (a, b, _) = mode2(ContactKind::Pivot, h, 120, 900 + k as u64);
            (h, a, b)
        })
        .collect();
    bad.extend(check_relation("pivot mode 2", &pts));
    assert!(bad.is_empty(), "{bad:#?}");
}

#[test]
fn k1_positive_in_mode_1_and_smaller_in_mode_2() {
    let mut k1_mode1 = 0.0;
    for (kind, seed) in [(ContactKind::Pivot, 11), (ContactKind::Rivet, 12)] {
        let (_, _, k1) = mode1(kind, 1.0, 100, seed);
        println!("{kind:?} mode 1: mean K1 {k1:+.3} ms");
        assert!((0.0..=0.15).contains(&k1), "{kind:?} mode-1 K1 {k1}");
        if kind == ContactKind::Rivet {
            k1_mode1 = k1;
        }
    }
    // Mode 2: the electrical operations mostly follow electrical ones (rough surface) while the
    // mechanical ones flatten theirs, so K1 is smaller (the thesis: negative, Table 5.3).
    let (_, _, k1) = mode2(ContactKind::Rivet, 1.0, 20, 13);
    println!("rivet mode 2: mean K1 {k1:+.3} ms");
    assert!(k1 < k1_mode1 - 0.03, "mode-2 K1 {k1} vs mode-1 {k1_mode1}");
}
