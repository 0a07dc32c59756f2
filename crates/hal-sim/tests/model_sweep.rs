//! Calibration explorer (ignored by default): prints every calibration figure for a parameter set.
//!
//! `RIG_PARAMS_JSON=/path/params.json cargo test -p hal-sim --test model_sweep -- --ignored --nocapture`
//! loads a `ModelParams` (serde JSON) instead of the calibrated defaults; used to fit the defaults.

use hal_sim::calibration::{fit_subsequent_cut, mean, mode2_cycle_means, Harness, OpKind};
use hal_sim::{ContactKind, ModelParams, RigConfig, SupplyConfig};

fn params() -> ModelParams {
    match std::env::var("RIG_PARAMS_JSON") {
        Ok(path) => serde_json::from_str(&std::fs::read_to_string(path).expect("read params"))
            .expect("parse params"),
        Err(_) => ModelParams::default(),
    }
}

fn cfg(p: &ModelParams, kind: ContactKind, h: f64, f: f64, i: f64) -> RigConfig {
    RigConfig {
        contacts: kind,
        stop_mm: h,
        force_n: f,
        supply: SupplyConfig::dc(120.0, i),
        params: p.clone(),
    }
}

#[test]
#[ignore]
fn print_calibration_figures() {
    let p = params();
    if let Ok(path) = std::env::var("RIG_DUMP_JSON") {
        std::fs::write(path, serde_json::to_string_pretty(&p).expect("json")).expect("write");
        return;
    }
    // Table 5.1
    let films = [
        (20.0, 3.0, 2.7, 3.488, &[(OpKind::Electrical, 5)][..]),
        (20.0, 3.0, 1.4, 4.87, &[(OpKind::Electrical, 5)][..]),
        (
            20.0,
            3.0,
            1.4,
            5.376,
            &[(OpKind::Electrical, 5), (OpKind::Mechanical, 3)][..],
        ),
        (0.0, 3.5, 1.4, 5.429, &[(OpKind::Mechanical, 5)][..]),
        (30.0, 2.0, 1.4, 4.326, &[(OpKind::Electrical, 5)][..]),
    ];
    let mut line = String::from("T1err%:");
    for (i, h, f, t1, hist) in films {
        let mut v = vec![];
        for rep in 0..4 {
            let mut hs = Harness::new(
                cfg(&p, ContactKind::Rivet, h, f, f64::max(i, 1.0)),
                900 + rep,
            );
            for _ in 0..40 {
                hs.op(OpKind::Mechanical);
            }
            for (k, n) in hist {
                for _ in 0..*n {
                    hs.op(*k);
                }
            }
            let k = if i > 0.0 {
                OpKind::Electrical
            } else {
                OpKind::Mechanical
            };
            v.push(hs.op(k).true_first_bounce_ms);
        }
        line += &format!(" {:+.0}", (mean(&v) / t1 - 1.0) * 100.0);
    }
    println!("{line}");
    // Table 5.3 and the subsequent-bounce relation, mode 2, rivets, F 2.7, 12 A.
    for h in [0.4, 0.6, 0.75, 1.0, 1.5, 2.0] {
        let mut hs = Harness::new(cfg(&p, ContactKind::Rivet, h, 2.7, 12.0), 53);
        for _ in 0..40 {
            hs.op(OpKind::Mechanical);
        }
        let (mut tm, mut mb1, mut tpm, mut te, mut eb1, mut tpe) =
            (vec![], vec![], vec![], vec![], vec![], vec![]);
        for c in 0..32 {
            let m: Vec<_> = (0..5).map(|_| hs.op(OpKind::Mechanical)).collect();
            let e: Vec<_> = (0..5).map(|_| hs.op(OpKind::Electrical)).collect();
            if c < 2 {
                continue;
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
        let (a, b) = (mean(&tpm), mean(&tpe));
        let nb = |v: &Vec<f64>| v.iter().filter(|x| **x > 0.0).count() as f64 / v.len() as f64;
        println!(
            "   frac with subsequent: mech {:.2} elec {:.2}",
            nb(&tpm),
            nb(&tpe)
        );
        println!(
            "h {h:.2}: Tm {:.3} mb1 {:.3} T'm {a:.3} | Te {:.3} eb1 {:.3} T'e {b:.3} | target T'e {:.3} (d {:+.3}) K1 {:+.3}",
            mean(&tm),
            mean(&mb1),
            mean(&te),
            mean(&eb1),
            (a - 0.3).max(0.0),
            b - (a - 0.3).max(0.0),
            mean(&eb1) - mean(&mb1)
        );
    }
    // Mode 1 K1.
    let mut hs = Harness::new(cfg(&p, ContactKind::Pivot, 1.0, 2.7, 12.0), 11);
    for _ in 0..40 {
        hs.op(OpKind::Mechanical);
    }
    let mut k1 = vec![];
    for _ in 0..60 {
        let m = hs.op(OpKind::Mechanical);
        let e = hs.op(OpKind::Electrical);
        k1.push(e.true_first_bounce_ms - m.true_first_bounce_ms);
    }
    println!("mode 1 pivot K1 {:+.3} ms", mean(&k1));
    for kind in [ContactKind::Rivet, ContactKind::Pivot] {
        let mut c = cfg(&p, kind, 0.5, 1.4, 16.0);
        c.supply = SupplyConfig::ac(200.0, 16.0, 50.0);
        let mut hs = Harness::new(c, 21);
        hs.cooldown = station_time::Duration::from_millis(1_237);
        let v: Vec<f64> = (0..300)
            .map(|_| hs.op(OpKind::Electrical).true_total_bounce_ms)
            .collect();
        let mut hs = Harness::new(cfg(&p, kind, 1.0, 2.7, 16.0), 22);
        let m: Vec<f64> = (0..300)
            .map(|_| hs.op(OpKind::Mechanical).true_total_bounce_ms)
            .collect();
        println!("{kind:?}: a.c. h0.5 F1.4 mean T_e {:.3} ms (thesis rivet 2.13, pivot 1.52); mech h1 F2.7 T_m {:.3}", mean(&v[50..]), mean(&m[50..]));
    }
}

/// Prediction (not fitted): the subsequent-bounce cut T'_m - T'_e at 12, 20 and 30 A.
#[test]
#[ignore]
fn print_current_dependence() {
    let p = params();
    let kind = if std::env::var("RIG_PIVOT").is_ok() {
        ContactKind::Pivot
    } else {
        ContactKind::Rivet
    };
    for i in [12.0, 20.0, 30.0] {
        for h in [0.5, 0.75, 1.0, 1.5, 2.0] {
            let mut hs = Harness::new(cfg(&p, kind, h, 2.7, i), 77);
            for _ in 0..40 {
                hs.op(OpKind::Mechanical);
            }
            let (mut tpm, mut tpe) = (vec![], vec![]);
            for c in 0..42 {
                let m: Vec<_> = (0..5).map(|_| hs.op(OpKind::Mechanical)).collect();
                let e: Vec<_> = (0..5).map(|_| hs.op(OpKind::Electrical)).collect();
                if c >= 2 {
                    tpm.extend(m.iter().map(|t| t.true_subsequent_bounce_ms));
                    tpe.extend(e.iter().map(|t| t.true_subsequent_bounce_ms));
                }
            }
            println!(
                "{i:>4} A h {h:.2}: T'm {:.3} T'e {:.3} cut {:.3} ms",
                mean(&tpm),
                mean(&tpe),
                mean(&tpm) - mean(&tpe)
            );
        }
    }
}

/// The T'_e relation for pivots in cycle mode 1.
#[test]
#[ignore]
fn print_pivot_mode1_relation() {
    let p = params();
    for (kind, h) in [
        (ContactKind::Rivet, 0.5),
        (ContactKind::Rivet, 1.0),
        (ContactKind::Rivet, 1.5),
        (ContactKind::Pivot, 0.75),
        (ContactKind::Pivot, 1.5),
        (ContactKind::Pivot, 2.5),
    ] {
        let mut hs = Harness::new(cfg(&p, kind, h, 2.7, 12.0), 91);
        for _ in 0..40 {
            hs.op(OpKind::Mechanical);
        }
        let (mut tpm, mut tpe) = (vec![], vec![]);
        for _ in 0..200 {
            tpm.push(hs.op(OpKind::Mechanical).true_subsequent_bounce_ms);
            tpe.push(hs.op(OpKind::Electrical).true_subsequent_bounce_ms);
        }
        let (a, b) = (mean(&tpm), mean(&tpe));
        println!(
            "{kind:?} mode 1 h {h:.2}: T'm {a:.3} T'e {b:.3} target {:.3} diff {:+.3}",
            (a - 0.3).max(0.0),
            b - (a - 0.3).max(0.0)
        );
    }
}

/// One-line objective for automated fitting: worst normalised violation over the acceptance figures.
#[test]
#[ignore]
fn print_objective() {
    let p = params();
    let mut worst: f64 = 0.0;
    let mut line = String::new();
    // Table 5.3 (mode 2, rivet, h 0.75).
    let mode2 = |kind: ContactKind, h: f64, cycles: usize| {
        let mut hs = Harness::new(cfg(&p, kind, h, 2.7, 12.0), 53);
        for _ in 0..40 {
            hs.op(OpKind::Mechanical);
        }
        let mut v = vec![vec![]; 6];
        for c in 0..cycles + 2 {
            let m: Vec<_> = (0..5).map(|_| hs.op(OpKind::Mechanical)).collect();
            let e: Vec<_> = (0..5).map(|_| hs.op(OpKind::Electrical)).collect();
            if c < 2 {
                continue;
            }
            for t in &m {
                v[0].push(t.true_total_bounce_ms);
                v[1].push(t.true_first_bounce_ms);
                v[2].push(t.true_subsequent_bounce_ms);
            }
            for t in &e {
                v[3].push(t.true_total_bounce_ms);
                v[4].push(t.true_first_bounce_ms);
                v[5].push(t.true_subsequent_bounce_ms);
            }
        }
        v.iter().map(|x| mean(x)).collect::<Vec<f64>>()
    };
    let t53 = mode2(ContactKind::Rivet, 0.75, 20);
    for (m, t) in t53.iter().zip([2.55, 1.78, 0.768, 2.244, 1.692, 0.552]) {
        worst = worst.max((m / t - 1.0).abs() / 0.2);
    }
    line += &format!(
        "T53 {:?} ",
        t53.iter()
            .map(|x| (x * 100.0).round() / 100.0)
            .collect::<Vec<_>>()
    );
    for kind in [ContactKind::Rivet, ContactKind::Pivot] {
        for h in [0.4, 0.75, 1.2, 2.0] {
            let v = mode2(kind, h, 20);
            let d = v[5] - (v[2] - 0.3).max(0.0);
            if v[2] < 1.6 {
                worst = worst.max(d.abs() / 0.1);
            }
            line += &format!("m2{:?}{h}:{:.2}/{:+.2} ", kind, v[2], d);
        }
        for h in [0.5, 1.0, 1.75, 2.5] {
            let mut hs = Harness::new(cfg(&p, kind, h, 2.7, 12.0), 91);
            for _ in 0..40 {
                hs.op(OpKind::Mechanical);
            }
            let (mut tpm, mut tpe, mut k1) = (vec![], vec![], vec![]);
            for _ in 0..100 {
                let m = hs.op(OpKind::Mechanical);
                let e = hs.op(OpKind::Electrical);
                tpm.push(m.true_subsequent_bounce_ms);
                tpe.push(e.true_subsequent_bounce_ms);
                k1.push(e.true_first_bounce_ms - m.true_first_bounce_ms);
            }
            let (a, b) = (mean(&tpm), mean(&tpe));
            let d = b - (a - 0.3).max(0.0);
            if a < 1.6 {
                worst = worst.max(d.abs() / 0.1);
            }
            let k = mean(&k1);
            worst = worst.max(((k - 0.075).abs()) / 0.075);
            line += &format!("m1{:?}{h}:{a:.2}/{d:+.2}/K1{k:+.3} ", kind);
        }
    }
    println!("OBJ {worst:.2} {line}");
}

/// The cut fitted as a user fits it: 14 Experiment 1 campaigns (rivets and pivots, h 0.25..3 mm),
/// 12 cycles of 5:5, the first 4 dropped, cycle means with T'_m up to 2.5 ms, each campaign with
/// its own seed; 3 replicates at each current (12, 20, 30 A) and force (2.7, 1.4 N).
/// `RIG_CUT_REPLICATES` sets the replicates, `RIG_CUT_FORCES` and `RIG_CUT_CURRENTS` (comma lists)
/// the conditions.
#[test]
#[ignore]
fn print_cut_fit() {
    let p = params();
    let reps: u64 = std::env::var("RIG_CUT_REPLICATES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let list = |key: &str, default: &[f64]| -> Vec<f64> {
        std::env::var(key)
            .ok()
            .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
            .unwrap_or_else(|| default.to_vec())
    };
    for f in list("RIG_CUT_FORCES", &[2.7, 1.4]) {
        for i in list("RIG_CUT_CURRENTS", &[12.0, 20.0, 30.0]) {
            let mut cuts = vec![];
            for rep in 0..reps {
                let jobs: Vec<_> = [ContactKind::Rivet, ContactKind::Pivot]
                    .into_iter()
                    .flat_map(|k| [0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0].map(|h| (k, h)))
                    .enumerate()
                    .map(|(n, (k, h))| {
                        let p = p.clone();
                        let seed = 10_000 + rep * 100 + n as u64;
                        std::thread::spawn(move || {
                            mode2_cycle_means(cfg(&p, k, h, f, i), (12, 4), seed)
                        })
                    })
                    .collect();
                let points: Vec<(f64, f64)> = jobs
                    .into_iter()
                    .flat_map(|j| j.join().expect("campaign thread"))
                    .filter(|(m, _)| *m <= 2.5)
                    .collect();
                cuts.push(fit_subsequent_cut(&points));
            }
            let s: Vec<String> = cuts.iter().map(|c| format!("{c:.3}")).collect();
            println!("F {f} N, {i:>4} A: c = {} ms", s.join(" "));
        }
    }
}
