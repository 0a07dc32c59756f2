//! The closed-form current law (`hal_sim::current_law`) against the simulated rig: the cut `c` of
//! `T'_e = max(0, T'_m - c)`, fitted as a user fits it (14 Experiment 1 campaigns of rivets and
//! pivots, h 0.25..3 mm, 12 cycles of 5:5, the first 4 dropped, cycle means with T'_m up to
//! 2.5 ms, each campaign its own seed), at 12, 20 and 30 A and 2.7 and 1.4 N, over independent
//! replicates.

use hal_sim::calibration::{fit_subsequent_cut, mean, mode2_cycle_means};
use hal_sim::current_law::cut_s;
use hal_sim::{ContactKind, ModelParams, RigConfig, SupplyConfig};

/// The fitted cut of one replicate (its 14 campaigns on threads), ms.
fn fitted_cut(i: f64, f: f64, replicate: u64) -> f64 {
    let jobs: Vec<_> = [ContactKind::Rivet, ContactKind::Pivot]
        .into_iter()
        .flat_map(|k| [0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0].map(|h| (k, h)))
        .enumerate()
        .map(|(n, (contacts, h))| {
            let cfg = RigConfig {
                contacts,
                stop_mm: h,
                force_n: f,
                supply: SupplyConfig::dc(120.0, i),
                ..RigConfig::default()
            };
            let seed = 50_000 + replicate * 100 + n as u64;
            std::thread::spawn(move || mode2_cycle_means(cfg, (12, 4), seed))
        })
        .collect();
    let points: Vec<(f64, f64)> = jobs
        .into_iter()
        .flat_map(|j| j.join().expect("campaign thread"))
        .filter(|(m, _)| *m <= 2.5)
        .collect();
    fit_subsequent_cut(&points)
}

#[test]
fn closed_form_cut_follows_the_simulated_rig() {
    let p = ModelParams::default();
    let mut bad = vec![];
    for f in [2.7, 1.4] {
        for i in [12.0, 20.0, 30.0] {
            let cuts: Vec<f64> = (0..3).map(|r| fitted_cut(i, f, r)).collect();
            let sim = mean(&cuts);
            let law = cut_s(&p, ContactKind::Rivet, i, f) * 1e3;
            println!("F {f} N {i:>4} A: simulated c {sim:.3} ms ({cuts:.3?}), law {law:.3} ms");
            // Replicates scatter by about +-15 % (seed to seed); the law must sit within 20 % of
            // their mean.
            if (law / sim - 1.0).abs() > 0.20 {
                bad.push(format!(
                    "F {f} N {i} A: law {law:.3} vs simulated {sim:.3} ms"
                ));
            }
        }
    }
    assert!(bad.is_empty(), "{bad:?}");
}

#[test]
fn cut_at_the_calibration_point_matches_the_thesis_line() {
    // Fig 5.15/5.16: T'_e = T'_m - 0.3 ms at 12 A, 2.7 N, over independent replicates.
    let cuts: Vec<f64> = (10..14).map(|r| fitted_cut(12.0, 2.7, r)).collect();
    let c = mean(&cuts);
    println!("12 A, 2.7 N: c {c:.3} ms over {cuts:.3?}");
    assert!((c - 0.3).abs() <= 0.1, "cut {c:.3} ms, thesis 0.3 ms");
    let spread = cuts.iter().fold(0.0_f64, |m, x| m.max((x - c).abs()));
    assert!(
        spread <= 0.1,
        "replicates spread {spread:.3} ms: {cuts:.3?}"
    );
}
