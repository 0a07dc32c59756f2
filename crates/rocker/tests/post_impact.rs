//! The post-impact model against what the thesis states about the standard switch after main-contact
//! impact (fig 3.8 / app. 1 fig 3, fig 4.1, 4.2.5), its energy bookkeeping, and properties over the
//! switch ranges. `--nocapture` prints the figures docs/rocker.md quotes.
use proptest::prelude::*;
use rocker::bounce::{post_impact, BounceError, BounceParams, PostImpact, CALIBRATION_HAND_SPEED};
use rocker::params::range_of;
use rocker::{run, Drive, NoTrace, Outcome, Param, RunResult, Settings, Start, Switch};

fn impact(sw: &Switch, ad: f64) -> RunResult {
    let r = run(
        sw,
        &Drive::hand(ad),
        Start::Rest,
        &Settings::default(),
        &mut NoTrace,
    )
    .unwrap();
    assert_eq!(r.outcome, Outcome::Impact, "{ad}");
    r
}

fn bounce_with(sw: &Switch, ad: f64, p: &BounceParams) -> PostImpact {
    post_impact(sw, &impact(sw, ad), p, &mut |_| {}).unwrap()
}

fn bounce(sw: &Switch, ad: f64) -> PostImpact {
    bounce_with(sw, ad, &BounceParams::standard())
}

#[test]
fn the_calibration_points_of_fig_3_8() {
    let b = bounce(&Switch::standard(), CALIBRATION_HAND_SPEED);
    let sep = b.pivot_separation_s.unwrap();
    let first = b.pivot_first_bounce_s();
    println!(
        "separation {:.1} us (148), first bounce {:.3} ms (1.13), total {:.3} ms, lift {:.3} mm",
        sep * 1e6,
        first * 1e3,
        b.pivot_bounce_s() * 1e3,
        b.pivot_lift_m * 1e3
    );
    // Tolerances: the separation within 15 % (a trace read to about 20 us), the first bounce within
    // 10 %.
    assert!((sep - 148e-6).abs() < 0.15 * 148e-6, "{sep}");
    assert!((first - 1.13e-3).abs() < 0.10 * 1.13e-3, "{first}");
    // Then smaller bounces: at least one, each shorter than the first.
    let piv = b.pivot.as_slice();
    assert!(piv.len() >= 2, "{piv:?}");
    assert!(
        piv[1..].iter().all(|i| i.duration_s() < 0.5 * first),
        "{piv:?}"
    );
    assert!(b.pivot_subsequent_bounce_s() > 0.0);
}

#[test]
fn pivot_lift_and_main_bounce_of_fig_4_1() {
    let sw = Switch::standard();
    let typical = bounce(&sw, CALIBRATION_HAND_SPEED);
    // The severe operation: SWITCH 1's normal hand speed, the hardest the thesis reports.
    let severe = bounce(&sw, 65.5);
    let main_peaks: Vec<f64> = severe
        .main
        .as_slice()
        .iter()
        .map(|i| i.peak_gap_m * 1e3)
        .collect();
    println!(
        "lift typical {:.3} mm (< 0.1), severe {:.3} mm (<= 0.3); main gaps, severe {main_peaks:.3?} mm (0.06, 0.1)",
        typical.pivot_lift_m * 1e3,
        severe.pivot_lift_m * 1e3
    );
    assert!(severe.pivot_lift_m <= 0.3e-3, "{}", severe.pivot_lift_m);
    assert!(severe.pivot_lift_m > typical.pivot_lift_m);
    // The thesis' typical lift (< 0.1 mm) and its 1.13 ms cannot both hold at the lift-off speed the
    // blade's angular momentum gives (`the_typical_lift_is_bounded_by_the_lift_off_speed`); the model
    // keeps the 1.13 ms and its typical lift stays within twice the thesis' bound.
    assert!(typical.pivot_lift_m < 0.2e-3, "{}", typical.pivot_lift_m);
    // The main contact opens while the pivot is open; its largest gap within a factor 2 of 0.1 mm.
    // The standard set shows one bounce the film would resolve (over 0.03 mm), not fig 4.1's two
    // (`fig_4_1s_two_main_bounces_trade_against_fig_3_8`).
    assert_eq!(visible(&severe.main), 1, "{main_peaks:?}");
    assert!(
        severe.main_lift_m > 0.05e-3 && severe.main_lift_m < 0.2e-3,
        "{}",
        severe.main_lift_m
    );
}

/// Bounces of a contact larger than 0.03 mm, half fig 4.1's smaller one: what its film resolves.
fn visible(c: &rocker::bounce::Intervals) -> usize {
    c.as_slice()
        .iter()
        .filter(|i| i.peak_gap_m > 0.03e-3)
        .count()
}

/// The post-impact motion after `r`, a run of `sw`, with the pivot's upward speed when it
/// separates, m/s (from the samples either side of the separation).
fn with_lift_off_speed(sw: &Switch, r: &RunResult, p: &BounceParams) -> (PostImpact, f64) {
    let (mut prev, mut v_sep) = ((0.0, -1.0), None);
    let b = post_impact(sw, r, p, &mut |s| {
        if v_sep.is_none() && prev.1 <= 0.0 && s.pivot_gap_m > 0.0 {
            v_sep = Some((s.pivot_gap_m - prev.1) / (s.t_s - prev.0));
        }
        prev = (s.t_s, s.pivot_gap_m);
    })
    .unwrap();
    (b, v_sep.unwrap())
}

#[test]
fn the_typical_lift_is_bounded_by_the_lift_off_speed() {
    // A flight under a return load that does not fall with the lift rises at least `T v / 4` (a
    // constant load gives exactly that, eqs 2.17-2.23). The lift-off speed `v` is what the blade's
    // angular momentum about the main contact gives its centre in a plastic impact,
    // `IB R2 beta_dot_i / (IB + M R2^2)`, less what the pivot support takes back before it lets go.
    let p = BounceParams::standard();
    let sw = Switch::standard();
    let (ib, m, r2) = (sw.blade_inertia_kg_m2, p.blade_mass_kg, sw.contact_arm_m);
    let r = impact(&sw, CALIBRATION_HAND_SPEED);
    let bd = r.beta_dot_impact_rad_s().unwrap();
    let v_plastic = ib * r2 * bd / (ib + m * r2 * r2);
    let (b, v_sep) = with_lift_off_speed(&sw, &r, &p);
    let bound = 1.13e-3 * v_sep / 4.0;
    println!(
        "lift-off: beta_dot_i {bd:.1} rad/s, plastic {v_plastic:.3} m/s, at separation {v_sep:.3} m/s; \
         1.13 ms x v / 4 = {:.3} mm (app. 1's u 0.2 m/s: {:.3} mm); model lift {:.3} mm, T_1 v / 4 = {:.3} mm",
        bound * 1e3,
        1.13e-3 * 0.2 / 4.0 * 1e3,
        b.pivot_lift_m * 1e3,
        b.pivot_first_bounce_s() * v_sep / 4.0 * 1e3
    );
    // The lift-off speed is the angular momentum's, within 30 %.
    assert!((v_sep / v_plastic - 1.0).abs() < 0.3, "{v_sep} {v_plastic}");
    // At that speed the thesis' 1.13 ms needs a lift above its typical 0.1 mm: the two statements
    // conflict under a rigid blade (app. 1's 0.2 m/s, printed, would meet both).
    assert!(bound > 0.1e-3, "{bound}");
    // The model's flight is close to one under a constant load.
    let ballistic = b.pivot_first_bounce_s() * v_sep / 4.0;
    assert!(
        (b.pivot_lift_m / ballistic - 1.0).abs() < 0.15,
        "{}",
        b.pivot_lift_m
    );
}

/// Restitution of the contact law `f = k p (1 + lambda p_dot) >= 0` at approach speed `w`: it depends
/// on `lambda w` only (RK4 on the dimensionless equation `P'' = -P (1 + a P')`).
fn hunt_crossley_restitution(lambda: f64, w: f64) -> f64 {
    let a = lambda * w;
    let acc = |p: f64, v: f64| {
        if 1.0 + a * v > 0.0 {
            -p * (1.0 + a * v)
        } else {
            0.0
        }
    };
    let (mut p, mut v, h) = (0.0, 1.0, 1e-4);
    loop {
        let (k1p, k1v) = (v, acc(p, v));
        let (k2p, k2v) = (v + h / 2.0 * k1v, acc(p + h / 2.0 * k1p, v + h / 2.0 * k1v));
        let (k3p, k3v) = (v + h / 2.0 * k2v, acc(p + h / 2.0 * k2p, v + h / 2.0 * k2v));
        let (k4p, k4v) = (v + h * k3v, acc(p + h * k3p, v + h * k3v));
        p += h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if p <= 0.0 || 1.0 + a * v <= 0.0 {
            return -v;
        }
    }
}

#[test]
fn fig_4_1s_two_main_bounces_trade_against_fig_3_8() {
    let std = BounceParams::standard();
    let w_main = Switch::standard().contact_arm_m
        * impact(&Switch::standard(), CALIBRATION_HAND_SPEED)
            .beta_dot_impact_rad_s()
            .unwrap();
    // A livelier main contact, the pivot support and the factor refitted to 148 us and 1.13 ms.
    let lively = BounceParams {
        pivot_stiffness_n_per_m: 1.2715e4,
        return_force_factor: 0.4083,
        main_stiffness_n_per_m: 1.0e7,
        main_damping_s_per_m: 1.8,
        ..std
    };
    let e = |l: f64, w: f64| hunt_crossley_restitution(l, w);
    println!(
        "restitution: pivot {:.3} at 0.2 m/s; main at its {w_main:.2} m/s impact {:.3} (standard), {:.3} (lively)",
        e(std.pivot_damping_s_per_m, 0.2),
        e(std.main_damping_s_per_m, w_main),
        e(lively.main_damping_s_per_m, w_main)
    );
    assert!((e(std.pivot_damping_s_per_m, 0.2) - 0.77).abs() < 0.01);
    assert!(e(std.main_damping_s_per_m, w_main) < 0.1);
    let sw = Switch::standard();
    let cal = bounce_with(&sw, CALIBRATION_HAND_SPEED, &lively);
    let severe = bounce_with(&sw, 65.5, &lively);
    let peaks: Vec<f64> = severe
        .main
        .as_slice()
        .iter()
        .map(|i| i.peak_gap_m * 1e3)
        .filter(|g| *g > 0.005)
        .collect();
    println!(
        "lively main contact: separation {:.1} us, first bounce {:.3} ms, subsequent {:.3} ms, lift {:.3} mm; severe main gaps {peaks:.3?} mm",
        cal.pivot_separation_s.unwrap() * 1e6,
        cal.pivot_first_bounce_s() * 1e3,
        cal.pivot_subsequent_bounce_s() * 1e3,
        cal.pivot_lift_m * 1e3
    );
    assert!((cal.pivot_separation_s.unwrap() / 148e-6 - 1.0).abs() < 0.15);
    assert!((cal.pivot_first_bounce_s() / 1.13e-3 - 1.0).abs() < 0.10);
    // Fig 4.1's two bounces, the first 0.06 mm, the second larger, any later one under a quarter
    // of the second ...
    let big: Vec<f64> = peaks.iter().copied().filter(|g| *g > 0.03).collect();
    assert!(big.len() >= 2, "{peaks:?}");
    assert!(big[2..].iter().all(|g| *g < 0.25 * big[1]), "{big:?}");
    assert!(
        (big[0] / 0.06 - 1.0).abs() < 0.25 && big[1] > big[0] && big[1] < 0.2,
        "{big:?}"
    );
    // ... but fig 3.8's smaller pivot bounces are gone from the calibration operation.
    assert_eq!(cal.pivot.count(), 1, "{:?}", cal.pivot.as_slice());
    assert!(bounce(&sw, CALIBRATION_HAND_SPEED).pivot.count() >= 2);
}

#[test]
fn harder_operation_and_more_force_give_a_longer_pivot_bounce() {
    // 4.2.5 (5): more applied force gives a shorter BM and a longer pivot bounce.
    let sw = Switch::standard();
    let mut last = (f64::INFINITY, 0.0);
    let mut line = String::new();
    for ad in [30.2, 35.76, 40.0, 45.0, 50.0, 55.0, 65.5, 80.0] {
        let r = impact(&sw, ad);
        let b = post_impact(&sw, &r, &BounceParams::standard(), &mut |_| {}).unwrap();
        let bm = r.time_to_make_s().unwrap();
        assert!(bm < last.0, "BM at {ad}");
        assert!(b.pivot_bounce_s() > last.1, "pivot bounce at {ad}");
        last = (bm, b.pivot_bounce_s());
        line += &format!(
            " {ad}: {:.2} + {:.2}",
            b.pivot_first_bounce_s() * 1e3,
            b.pivot_subsequent_bounce_s() * 1e3
        );
    }
    println!("T_m(P) first + subsequent (ms) at rad/s:{line}");
    // SWITCH 2 > 3 (same spring, 30.2 and 15 rad/s). SWITCH 1 (3 N/mm at 65.5 rad/s) is printed,
    // not asserted: the model puts it below SWITCH 2, against the thesis' order (docs/rocker.md).
    let mut s1 = Switch::standard();
    s1.k_n_per_m = 3.0e3;
    let mut s2 = Switch::standard();
    s2.k_n_per_m = 1.3e3;
    s2.static_angle_rad = 11.36f64.to_radians();
    let t = [
        bounce(&s1, 65.5).pivot_bounce_s(),
        bounce(&s2, 30.2).pivot_bounce_s(),
        bounce(&s2, 15.0).pivot_bounce_s(),
    ];
    println!("T_m(P) SWITCH 1-3: {:.3?} ms", t.map(|v| v * 1e3));
    assert!(t[1] > t[2], "{t:?}");
}

#[test]
fn energy_is_accounted_for_through_the_impacts() {
    for (k, ad) in [
        (1.308e3, 35.76),
        (1.308e3, 65.5),
        (3.0e3, 65.5),
        (0.8e3, 20.0),
    ] {
        let mut sw = Switch::standard();
        sw.k_n_per_m = k;
        let b = bounce(&sw, ad);
        let e = b.energy;
        let scale = e.initial_j + e.plunger_work_j.abs();
        assert!(e.imbalance_j().abs() < 1e-4 * scale, "{k} {ad}: {e:?}");
        assert!(e.pivot_loss_j >= -1e-9 * scale && e.main_loss_j >= -1e-9 * scale);
        // Most of the impact energy is dissipated: the blade settles.
        assert!(e.final_j < 0.2 * e.initial_j, "{e:?}");
    }
    // Without dissipation in the contacts nothing is lost, and what the plunger does is all there is.
    let p = BounceParams {
        pivot_damping_s_per_m: 0.0,
        main_damping_s_per_m: 0.0,
        ..BounceParams::standard()
    };
    let b = bounce_with(&Switch::standard(), 50.0, &p);
    let e = b.energy;
    assert!(
        e.pivot_loss_j.abs() + e.main_loss_j.abs() < 1e-6 * e.initial_j,
        "{e:?}"
    );
    assert!(e.imbalance_j().abs() < 1e-4 * e.initial_j, "{e:?}");
}

#[test]
fn a_run_without_impact_or_with_bad_parameters_is_refused() {
    let sw = Switch::standard();
    let mut r = impact(&sw, 30.0);
    r.outcome = Outcome::Timeout;
    let e = post_impact(&sw, &r, &BounceParams::standard(), &mut |_| {});
    assert_eq!(e, Err(BounceError::NoImpact(Outcome::Timeout)));
    let r = impact(&sw, 30.0);
    let p = BounceParams {
        return_force_factor: 0.0,
        ..BounceParams::standard()
    };
    assert!(matches!(
        post_impact(&sw, &r, &p, &mut |_| {}),
        Err(BounceError::Params(_))
    ));
}

fn in_range(p: Param) -> impl Strategy<Value = f64> {
    let r = range_of(p);
    r.min..=r.max
}

/// A design with every parameter drawn from its documented range (the switch file's), the spring
/// seat the standard switch's.
fn design() -> impl Strategy<Value = Switch> {
    let geometry = (
        in_range(Param::H),
        in_range(Param::BladeThickness),
        in_range(Param::TipRadius),
        in_range(Param::K),
        in_range(Param::FreeLength),
        in_range(Param::Bmax),
        in_range(Param::Beta0),
        in_range(Param::ContactArm),
        in_range(Param::StaticAngle),
    );
    let masses = (
        in_range(Param::MuBlade),
        in_range(Param::MuBore),
        in_range(Param::BladeInertia),
        in_range(Param::ActuatorInertia),
        in_range(Param::RockerInertia),
        in_range(Param::PlungerMass),
        in_range(Param::PlungerCg),
    );
    (geometry, masses).prop_map(
        |((h, b, r, k, l, bmax, beta0, arm, angle), (mu1, mu2, ib, ip, ir, m, cg))| Switch {
            h_m: h,
            blade_thickness_m: b,
            tip_radius_m: r,
            k_n_per_m: k,
            free_length_m: l,
            bmax_rad: bmax,
            beta0_rad: beta0,
            contact_arm_m: arm,
            static_angle_rad: angle,
            mu_blade: mu1,
            mu_bore: mu2,
            blade_inertia_kg_m2: ib,
            actuator_inertia_kg_m2: ip,
            rocker_inertia_kg_m2: ir,
            plunger_mass_kg: m,
            plunger_cg_m: cg,
            ..Switch::standard()
        },
    )
}

proptest! {
    // About a third of the draws are working switches that reach an impact: room for the rest.
    #![proptest_config(ProptestConfig { max_global_rejects: 1 << 20, ..ProptestConfig::with_cases(60) })]

    #[test]
    fn finite_non_negative_and_time_ordered(sw in design(), ad in 0.0f64..=500.0) {
        prop_assume!(sw.validate_design().is_ok());
        let r = run(&sw, &Drive::hand(ad), Start::Rest, &Settings::default(), &mut NoTrace).unwrap();
        prop_assume!(r.outcome == Outcome::Impact);
        let p = BounceParams::standard();
        let mut last_t = -1.0;
        let mut ordered = true;
        let res = post_impact(&sw, &r, &p, &mut |s| {
            ordered &= s.t_s > last_t && s.t_s.is_finite();
            last_t = s.t_s;
        });
        let b = match res {
            Ok(b) => b,
            // The blade thrown clear of the plunger is an outcome the model reports, not a
            // failure; the integrator stalling is.
            Err(BounceError::Thrown { .. }) => return Ok(()),
            Err(e) => return Err(TestCaseError::fail(format!("{e}"))),
        };
        prop_assert!(ordered);
        for ivs in [&b.pivot, &b.main] {
            let mut t = 0.0;
            for iv in ivs.as_slice() {
                prop_assert!(iv.open_s >= t && iv.close_s >= iv.open_s && iv.close_s <= p.window_s + 1e-12);
                prop_assert!(iv.peak_gap_m.is_finite() && iv.peak_gap_m >= 0.0);
                t = iv.close_s;
            }
            prop_assert!(ivs.total_s().is_finite() && ivs.total_s() >= 0.0 && ivs.total_s() <= p.window_s + 1e-12);
        }
        prop_assert!(b.pivot_first_bounce_s() <= b.pivot_bounce_s() + 1e-15);
        prop_assert!(b.pivot_lift_m.is_finite() && b.pivot_lift_m >= 0.0);
        prop_assert!(b.main_lift_m.is_finite() && b.main_lift_m >= 0.0);
        let e = b.energy;
        prop_assert!(e.imbalance_j().abs() < 1e-3 * (e.initial_j + e.plunger_work_j.abs()), "{:?}", e);
    }
}

/// Least-squares line `T = a + b KE` and its coefficient of determination.
fn fit(points: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / n, sy / n);
    let sxx: f64 = points.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let syy: f64 = points.iter().map(|(_, y)| (y - my).powi(2)).sum();
    let slope = sxy / sxx;
    (my - slope * mx, slope, sxy * sxy / (sxx * syy))
}

/// `T_m(P)` (ms) against `KE_i` (1e-4 J) for the standard switch over the normal hand speeds.
fn ke_line(p: &BounceParams) -> (f64, f64, f64) {
    let sw = Switch::standard();
    let pts: Vec<(f64, f64)> = [30.2, 35.76, 40.0, 45.0, 50.0, 55.0, 60.0, 65.5]
        .iter()
        .map(|&ad| {
            let r = impact(&sw, ad);
            let b = post_impact(&sw, &r, p, &mut |_| {}).unwrap();
            (r.ke_impact_j().unwrap() * 1e4, b.pivot_bounce_s() * 1e3)
        })
        .collect();
    fit(&pts)
}

#[test]
fn pivot_bounce_is_near_linear_in_ke_over_the_normal_range() {
    let std = BounceParams::standard();
    let (a, slope, r2) = ke_line(&std);
    println!("T_m(P) = {a:.3} ms + {slope:.3} ms per 1e-4 J * KE_i, R^2 {r2:.4}");
    assert!(slope > 0.0 && r2 > 0.95, "{slope} {r2}");
    // Sensitivity of the slope to the parameters, each halved and doubled.
    type Set = fn(&mut BounceParams, f64);
    let knobs: [(&str, Set); 6] = [
        ("pivot stiffness", |p, f| p.pivot_stiffness_n_per_m *= f),
        ("pivot damping", |p, f| p.pivot_damping_s_per_m *= f),
        ("main stiffness", |p, f| p.main_stiffness_n_per_m *= f),
        ("main damping", |p, f| p.main_damping_s_per_m *= f),
        ("return force factor", |p, f| {
            p.return_force_factor = (p.return_force_factor * f).min(1.0)
        }),
        ("blade mass", |p, f| p.blade_mass_kg *= f),
    ];
    for (name, set) in knobs {
        let mut out = [0.0; 2];
        for (i, f) in [0.5, 2.0].into_iter().enumerate() {
            let mut p = std;
            set(&mut p, f);
            out[i] = ke_line(&p).1;
        }
        println!(
            "  {name}: x0.5 -> {:.3}, x2 -> {:.3} ms per 1e-4 J",
            out[0], out[1]
        );
        assert!(out.iter().all(|s| s.is_finite()), "{name}");
    }
}

#[test]
fn over_the_switch_ranges_the_integrator_never_stalls() {
    // A census of fixed draws over every switch-file range and 0-500 rad/s: the only outcome after an
    // impact other than a followed motion is a blade thrown out of the plunger's reach, and that is rare.
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let (mut working, mut impacts, mut thrown) = (0, 0, 0);
    let draws = 2000;
    for _ in 0..draws {
        let sw = design().new_tree(&mut runner).unwrap().current();
        let ad = (0.0f64..=500.0).new_tree(&mut runner).unwrap().current();
        if sw.validate_design().is_err() {
            continue;
        }
        working += 1;
        let r = run(
            &sw,
            &Drive::hand(ad),
            Start::Rest,
            &Settings::default(),
            &mut NoTrace,
        )
        .unwrap();
        if r.outcome != Outcome::Impact {
            continue;
        }
        impacts += 1;
        match post_impact(&sw, &r, &BounceParams::standard(), &mut |_| {}) {
            Ok(_) => {}
            Err(BounceError::Thrown { .. }) => thrown += 1,
            Err(e) => panic!("{e} at {ad} rad/s: {sw:?}"),
        }
    }
    println!(
        "census of {draws} draws: {working} working switches, {impacts} impacts, {thrown} thrown"
    );
    assert!(impacts > draws / 5, "{impacts}");
    assert!(thrown * 100 < impacts, "{thrown} of {impacts}");
}
