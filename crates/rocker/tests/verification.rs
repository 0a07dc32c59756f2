//! Verification against the thesis' computed and measured figures (docs/rocker.md has the table).
//! Run with `--nocapture` to see thesis vs model.
use rocker::blade::Blade;
use rocker::{
    report, run, statics, Actuator, Drive, NoTrace, Outcome, RunResult, Settings, SpringSeat,
    Start, Switch,
};

fn hand(sw: &Switch, alpha_dot: f64) -> RunResult {
    run(
        sw,
        &Drive::hand(alpha_dot),
        Start::Rest,
        &Settings::default(),
        &mut NoTrace,
    )
    .unwrap()
}

fn impact(sw: &Switch, alpha_dot: f64) -> (f64, f64, f64) {
    let r = hand(sw, alpha_dot);
    assert_eq!(r.outcome, Outcome::Impact, "{sw:?} at {alpha_dot}");
    (
        r.time_to_make_s().unwrap(),
        r.beta_dot_impact_rad_s().unwrap(),
        r.ke_impact_j().unwrap(),
    )
}

/// Verification 1 (Table 4.2): VERT switch, free actuator at rest, blade released at beta = 0 with the
/// film's 39 rad/s; alpha_0 = 0.08 rad (our choice, the text gives none: docs/rocker.md).
pub const VERIFICATION1_ALPHA0: f64 = 0.08;

#[test]
fn table_4_2_verification_1() {
    let sw = Switch::vert();
    let start = Start::At {
        alpha_rad: VERIFICATION1_ALPHA0,
        beta_rad: 0.0,
        beta_dot_rad_s: 39.0,
    };
    let r = run(
        &sw,
        &Drive::free(0.0),
        start,
        &Settings::default(),
        &mut NoTrace,
    )
    .unwrap();
    assert_eq!(r.outcome, Outcome::Impact);
    let t_ms = r.time_to_make_s().unwrap() * 1e3;
    let bd = r.beta_dot_impact_rad_s().unwrap();
    println!("Table 4.2: t at make {t_ms:.3} ms (thesis model 1.75, film 1.9), beta_dot_i {bd:.1} rad/s (167, film 140)");
    assert!((t_ms / 1.75 - 1.0).abs() < 0.03, "{t_ms}");
    assert!((bd / 167.0 - 1.0).abs() < 0.03, "{bd}");
    // "within 0.15 ms of the film" (4.5.4)
    assert!((t_ms - 1.9).abs() <= 0.15);
    // the actuator moves back up the blade while the blade closes (4.5.4)
    assert!(r.end.alpha_dot_rad_s < 0.0);
    // fig 4.15: a larger IB slows the blade and lowers the impact speed
    let mut heavy = sw;
    heavy.blade_inertia_kg_m2 *= 1.2;
    let r2 = run(
        &heavy,
        &Drive::free(0.0),
        start,
        &Settings::default(),
        &mut NoTrace,
    )
    .unwrap();
    assert!(r2.end.t_s > r.end.t_s && r2.end.beta_dot_rad_s < bd);
}

const TABLE_4_3: [(&str, &str, char, f64); 9] = [
    ("H", "H", 'v', 49.25),
    ("L", "L", 'v', 86.88),
    ("H", "L", 'v', 60.59),
    ("L", "H", 'v', 62.81),
    ("N", "N", 'c', 58.10),
    ("H", "H", 'c', 58.41),
    ("L", "L", 'c', 66.96),
    ("H", "L", 'c', 49.72),
    ("L", "H", 'c', 74.70),
];

/// A Table 4.3 variant. `K` is the listing's 1.308 N/mm: ENERGY was DYNAMICS looped over the
/// parameters, and the caption's "K = 1.3 N/mm" is that value to two figures (docs/rocker.md).
fn table_4_3_switch(r: &str, h: &str, e: char) -> Switch {
    let mut sw = Switch::standard();
    sw.k_n_per_m = 1.308e3;
    sw.tip_radius_m = match r {
        "H" => 2.0e-3,
        "N" => 1.82e-3,
        _ => 0.5e-3,
    };
    sw.h_m = match h {
        "H" => 15.0e-3,
        "N" => 14.35e-3,
        _ => 13.0e-3,
    };
    if e == 'c' {
        sw.seat = SpringSeat::Fixed { e_m: 5.76e-3 };
    }
    sw
}

#[test]
fn table_4_3_geometry_variants() {
    let mut reported = [0.0; 9];
    for (i, &(r, h, e, thesis)) in TABLE_4_3.iter().enumerate() {
        let sw = table_4_3_switch(r, h, e);
        let (_, _, located) = impact(&sw, 30.0);
        // as ENERGY reported it: the first 25-us output point after impact (rocker::report)
        let grid = report::energy_report(&sw, &Drive::hand(30.0), &Settings::default())
            .unwrap()
            .unwrap();
        reported[i] = grid.ke_j * 1e5;
        let err = |v: f64| (v / thesis - 1.0) * 100.0;
        println!(
            "Table 4.3 r={r} h={h} e={e}: thesis {thesis:.2}, reported {:.2} ({:+.2} %) at {:.3} ms, \
             located {:.2} ({:+.2} %) (1e-5 J)",
            reported[i],
            err(reported[i]),
            grid.t_s * 1e3,
            located * 1e5,
            err(located * 1e5)
        );
        // the tolerance on both; the thesis' convention reproduces every row within 1.1 %
        assert!(err(located * 1e5).abs() < 6.0, "row {i} located");
        assert!(err(reported[i]).abs() < 1.5, "row {i} reported");
    }
    // the same rank order, every pair, the near-ties HHv/HLc (0.9 %) and NNc/HHc (0.5 %) included
    for i in 0..9 {
        for j in 0..9 {
            if TABLE_4_3[i].3 < TABLE_4_3[j].3 {
                assert!(reported[i] < reported[j], "rank of rows {i} and {j}");
            }
        }
    }
    // "the maximum reduction of 18 percent occurs with r and h high" (4.7.3.1): the smallest value is
    // H,H,v, and the standard geometry N,N,c lies 18 % above it ((58.10 - 49.25) / 49.25)
    let min = reported.iter().cloned().fold(f64::INFINITY, f64::min);
    assert_eq!(reported[0], min);
    let excess = (reported[4] / reported[0] - 1.0) * 100.0;
    println!("Table 4.3: N,N,c above H,H,v by {excess:.1} % (thesis 18.0 %)");
    assert!((excess - 18.0).abs() < 2.0, "{excess}");
}

#[test]
fn table_4_4_static_forces() {
    // (alpha_s deg, K N/mm, F3, F2, F1)
    let rows = [
        (18.0, 3.0, 3.95, 1.5, 2.45),
        (15.01, 3.0, 5.1, 1.53, 3.57),
        (11.36, 3.0, 6.25, 1.25, 5.00),
        (18.0, 1.3, 1.8, 0.36, 1.44),
        (15.01, 1.3, 2.3, 0.46, 1.84),
        (11.36, 1.3, 2.9, 0.58, 2.32),
    ];
    let mut last = (0.0, 0.0);
    for (i, &(a, k, f3, f2, f1)) in rows.iter().enumerate() {
        let mut sw = Switch::standard();
        sw.k_n_per_m = k * 1e3;
        sw.static_angle_rad = f64::to_radians(a);
        let f = statics::forces(&sw).unwrap();
        let err = |model: f64, thesis: f64| (model / thesis - 1.0) * 100.0;
        println!(
            "Table 4.4 {a} deg K={k}: F3 {:.3}/{f3} ({:+.1} %) F2 {:.3}/{f2} ({:+.1} %) F1 {:.3}/{f1} ({:+.1} %)",
            f.f3_total_n,
            err(f.f3_total_n, f3),
            f.f2_main_n,
            err(f.f2_main_n, f2),
            f.f1_pivot_n,
            err(f.f1_pivot_n, f1),
        );
        if k == 3.0 {
            // SWITCH 1's column: the normal load F cos(alpha_s + B_MAX), split by moments about the pivot
            assert!(err(f.f3_total_n, f3).abs() < 1.5, "F3 row {i}");
            assert!(err(f.f2_main_n, f2).abs() < 3.5, "F2 row {i}");
            assert!(err(f.f1_pivot_n, f1).abs() < 1.5, "F1 row {i}");
        } else {
            // The K = 1.3 column is not K-proportional to the K = 3 one (docs/rocker.md): its F3 is
            // 4.7-6.6 % above ours, and its 20 % main-contact share at every angle is not reproduced.
            assert!((-7.0..-4.0).contains(&err(f.f3_total_n, f3)), "F3 row {i}");
        }
        // F3 rises as alpha_s falls (fig 4.24), and so does the pivot share (fig 4.25)
        if i % 3 != 0 {
            assert!(f.f3_total_n > last.0 && f.pivot_share() > last.1, "row {i}");
        }
        last = (f.f3_total_n, f.pivot_share());
        // the normal and tangential loads make up the spring force
        assert!((f.f3_total_n.hypot(f.f4_tangential_n) / f.spring_force_n - 1.0).abs() < 1e-12);
    }
}

#[test]
fn table_4_5_scaled_blades() {
    let rows = [
        (1.0, 21.01, 0.82, 4.1),
        (1.2, 17.50, 0.78, 2.37),
        (1.4, 15.00, 0.586, 1.49),
        (1.6, 13.13, 0.513, 1.00),
        (1.8, 11.67, 0.455, 0.703),
        (2.0, 10.50, 0.41, 0.51),
    ];
    let base = Blade::standard();
    for (x2, len, mass, ib) in rows {
        let b = base.scaled(x2);
        println!(
            "Table 4.5 X2={x2}: length {:.2}/{len} mm, mass {:.3}/{mass} g, IB {:.3}/{ib} e-8",
            b.length_m * 1e3,
            b.total_mass_kg() * 1e3,
            b.inertia_kg_m2() * 1e8
        );
        assert!((b.length_m * 1e3 / len - 1.0).abs() < 0.005);
        assert!((b.inertia_kg_m2() * 1e8 / ib - 1.0).abs() < 0.01);
        if x2 != 1.2 {
            // the X2 = 1.2 mass (0.78 g) is a thesis typo: 0.82 / 1.2 = 0.683
            assert!((b.total_mass_kg() * 1e3 / mass - 1.0).abs() < 0.01);
        }
    }
}

#[test]
fn fig_4_16_actuator_reversal_with_real_inertia() {
    let sw = Switch::standard();
    let r = run(
        &sw,
        &Drive::free(35.76),
        Start::Rest,
        &Settings::default(),
        &mut NoTrace,
    )
    .unwrap();
    println!(
        "fig 4.16: real I_R reverses at {:.3} ms (thesis 1.4 ms)",
        r.end.t_s * 1e3
    );
    assert_eq!(r.outcome, Outcome::ActuatorReversed);
    assert!((r.end.t_s * 1e3 - 1.4).abs() < 0.1);
    // IR-6 (x10) is almost constant and impacts; IR-5 and IR-2 constant
    for (factor, max_drop) in [(10.0, 0.35), (100.0, 0.05), (1e5, 1e-4)] {
        let d = Drive {
            alpha_dot_rad_s: 35.76,
            actuator: Actuator::Hand {
                inertia_factor: factor,
            },
        };
        let r = run(&sw, &d, Start::Rest, &Settings::default(), &mut NoTrace).unwrap();
        assert_eq!(r.outcome, Outcome::Impact, "factor {factor}");
        let drop = 1.0 - r.end.alpha_dot_rad_s / 35.76;
        assert!(drop.abs() < max_drop, "factor {factor}: {drop}");
    }
}

#[test]
fn parameter_effects_stated_in_chapter_4() {
    let sw = Switch::standard();
    let (t0, bd0, ke0) = impact(&sw, 35.76);
    let with = |f: &dyn Fn(&mut Switch)| {
        let mut s = sw;
        f(&mut s);
        impact(&s, 35.76)
    };
    // IB up: blade slower, beta_dot_i down, KE_i up (figs 4.15, 4.21)
    let (t, bd, ke) = with(&|s| s.blade_inertia_kg_m2 *= 1.3);
    assert!(t > t0 && bd < bd0 && ke > ke0);
    // K up: shorter time, higher KE_i (4.5.3, fig 4.20)
    let (t, _, ke) = with(&|s| s.k_n_per_m *= 1.5);
    assert!(t < t0 && ke > ke0);
    // mu_1 0.01 -> 0.1 -> 0.2: shorter time, faster impact (fig 4.19a/b)
    let mut prev = (f64::INFINITY, 0.0);
    for mu in [0.01, 0.1, 0.2] {
        let (t, bd, _) = with(&|s| s.mu_blade = mu);
        assert!(t < prev.0 && bd > prev.1, "mu {mu}");
        prev = (t, bd);
    }
    // alpha_dot up: shorter BM, higher beta_dot_i and KE_i (figs 4.19d, 4.22, 4.23)
    let (t, bd, ke) = impact(&sw, 50.0);
    assert!(t < t0 && bd > bd0 && ke > ke0);
    // smaller B_MAX: shorter time, lower beta_dot_i and KE_i (4.7.3.3)
    let (t, bd, ke) = with(&|s| s.bmax_rad = 0.18);
    assert!(t < t0 && bd < bd0 && ke < ke0);
    // IR-2 -> IR-6 (fig 4.19c): the thesis reads "only a small influence on reducing the time to
    // impact". Here the lighter actuator is slowed by the blade reaction and impacts later; the change
    // is under 2 %, and on DYNAMICS' 0.1-ms output grid both runs impact in the same interval, so the
    // thesis' printout could not tell them apart (docs/rocker.md: no reading gives the direction).
    let d6 = Drive {
        alpha_dot_rad_s: 35.76,
        actuator: Actuator::Hand {
            inertia_factor: 10.0,
        },
    };
    let r6 = run(&sw, &d6, Start::Rest, &Settings::default(), &mut NoTrace).unwrap();
    assert_eq!(r6.outcome, Outcome::Impact);
    let t6 = r6.end.t_s;
    println!("IR-6: {:.4} ms vs IR-2 {:.4} ms", t6 * 1e3, t0 * 1e3);
    assert!((t6 / t0 - 1.0).abs() < 0.02);
    assert_eq!((t6 / 1e-4).floor(), (t0 / 1e-4).floor());
}

/// The integral contact (4.7.3.4): `IB` 41 -> 28.85e-9 "produced a reduction of approximately 20
/// percent" in `KE_i`, at a hand speed the text does not give. The cut falls as the hand speed rises;
/// about 20 % holds at the low speeds of the redesigned switches, not at the verification-2 speed
/// (docs/rocker.md has the conventions and parameters tried).
#[test]
fn integral_contact_cuts_the_impact_energy() {
    let cut = |alpha_dot: f64| {
        let sw = Switch::standard();
        let mut light = sw;
        light.blade_inertia_kg_m2 = 28.85e-9;
        1.0 - impact(&light, alpha_dot).2 / impact(&sw, alpha_dot).2
    };
    let speeds = [12.0, 15.0, 30.0, 35.76, 50.0, 65.5];
    let cuts = speeds.map(cut);
    for (a, c) in speeds.iter().zip(cuts) {
        println!(
            "integral contact at {a} rad/s: KE_i {:.1} % lower (thesis about 20 %)",
            c * 100.0
        );
    }
    // SWITCH 3's 15 rad/s: within 3 points of "approximately 20 %" (18.2 %)
    assert!((cuts[1] - 0.20).abs() < 0.03, "{}", cuts[1]);
    // the verification-2 speed: 13.9 %, the gap that stays open
    assert!(cuts[3] > 0.12 && cuts[3] < 0.16, "{}", cuts[3]);
    // the cut shrinks as the hand speed rises
    assert!(cuts.windows(2).all(|w| w[1] < w[0]));
}

#[test]
fn the_three_switches_in_normal_operation() {
    // SWITCH 1: K 3 N/mm at 65.5 rad/s; SWITCH 2: K 1.3 at 30.2; SWITCH 3: SWITCH 2 at 15.0 rad/s.
    let mut s1 = Switch::standard();
    s1.k_n_per_m = 3.0e3;
    let mut s2 = Switch::standard();
    s2.k_n_per_m = 1.3e3;
    s2.static_angle_rad = f64::to_radians(11.36);
    let (t1, _, ke1) = impact(&s1, 65.5);
    let (t2, _, ke2) = impact(&s2, 30.2);
    let (t3, _, ke3) = impact(&s2, 15.0);
    println!(
        "switches: BM {:.2} / {:.2} / {:.2} ms, KE_i {:.2} / {:.2} / {:.2} e-4 J",
        t1 * 1e3,
        t2 * 1e3,
        t3 * 1e3,
        ke1 * 1e4,
        ke2 * 1e4,
        ke3 * 1e4
    );
    // KE_i falls as the spring and the hand speed fall (app. 1 figs 6/7); BM grows
    assert!(ke1 > ke2 && ke2 > ke3);
    assert!(t1 < t2 && t2 < t3);
}
