//! Property tests over the documented parameter ranges: never a panic, always a named outcome, finite
//! times and energies; energy is conserved without friction and plunger mass.
use proptest::prelude::*;
use rocker::params::range_of;
use rocker::{run, Actuator, Drive, Outcome, Param, Sample, Settings, Start, Switch, TipArm};

fn in_range(p: Param) -> impl Strategy<Value = f64> {
    let r = range_of(p);
    r.min..=r.max
}

prop_compose! {
    fn switch()(h in in_range(Param::H), b in in_range(Param::BladeThickness), r in in_range(Param::TipRadius),
                k in in_range(Param::K), l in in_range(Param::FreeLength), e in in_range(Param::SpringLengthAtZero),
                bmax in in_range(Param::Bmax), beta0 in in_range(Param::Beta0), mu1 in in_range(Param::MuBlade),
                mu2 in in_range(Param::MuBore), ib in in_range(Param::BladeInertia), ip in in_range(Param::ActuatorInertia),
                ir in in_range(Param::RockerInertia), m in in_range(Param::PlungerMass), p in in_range(Param::PlungerCg),
                eq45 in any::<bool>()) -> Switch {
        Switch {
            h_m: h, blade_thickness_m: b, tip_radius_m: r, k_n_per_m: k, free_length_m: l,
            seat: rocker::SpringSeat::Fixed { e_m: e }, bmax_rad: bmax, beta0_rad: beta0, mu_blade: mu1,
            mu_bore: mu2, blade_inertia_kg_m2: ib, actuator_inertia_kg_m2: ip, rocker_inertia_kg_m2: ir,
            plunger_mass_kg: m, plunger_cg_m: p, tip_arm: if eq45 { TipArm::Eq45 } else { TipArm::Listing },
            ..Switch::standard()
        }
    }
}

fn actuator() -> impl Strategy<Value = Actuator> {
    prop_oneof![
        Just(Actuator::Free),
        Just(Actuator::Prescribed),
        (1.0f64..1e6).prop_map(|f| Actuator::Hand { inertia_factor: f }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn every_run_ends_in_a_named_outcome(sw in switch(), ad in 0.0f64..200.0, act in actuator()) {
        let drive = Drive { alpha_dot_rad_s: ad, actuator: act };
        let mut n = 0usize;
        let mut last_t = -1.0;
        let mut obs = |s: &Sample| { assert!(s.t_s >= last_t); last_t = s.t_s; n += 1; };
        match run(&sw, &drive, Start::Rest, &Settings::default(), &mut obs) {
            Err(_) => prop_assert!(sw.validate().is_err()),
            Ok(r) => {
                prop_assert!(Outcome::ALL.contains(&r.outcome));
                prop_assert!(r.end.t_s.is_finite() && r.end.t_s >= 0.0);
                prop_assert!(r.end.ke_j.is_finite() && r.end.ke_j >= 0.0);
                prop_assert!(n >= 2);
                if r.outcome == Outcome::Impact {
                    prop_assert!(r.time_to_make_s().unwrap() > 0.0);
                    prop_assert!((r.end.beta_rad - sw.bmax_rad).abs() < 1e-6);
                    prop_assert!(r.ke_impact_j().unwrap().is_finite());
                }
            }
        }
    }

    #[test]
    fn energy_is_conserved_without_losses(k in 0.5e3f64..5e3, ad in 5.0f64..80.0, ib in 10e-9f64..80e-9) {
        let mut sw = Switch::standard();
        sw.k_n_per_m = k;
        sw.blade_inertia_kg_m2 = ib;
        sw.mu_blade = 0.0;
        sw.mu_bore = 0.0;
        sw.plunger_mass_kg = 0.0;
        sw.tip_arm = TipArm::Eq45; // the listing's `- r` term is not a force moment: it drains energy
        let drive = Drive::free(ad);
        let ip = sw.actuator_inertia_kg_m2;
        let energy = |s: &Sample| {
            let f = s.spring_force_n;
            0.5 * ib * s.beta_dot_rad_s.powi(2) + 0.5 * ip * s.alpha_dot_rad_s.powi(2) + 0.5 * f * f / k
        };
        let mut trace: Vec<Sample> = Vec::new();
        let mut push = |s: &Sample| trace.push(*s);
        // A tolerance tighter than the default: the check is of the equations, not the integrator.
        let settings = Settings { rtol: Settings::default().rtol * 1e-2, ..Settings::default() };
        let r = run(&sw, &drive, Start::Rest, &settings, &mut push).unwrap();
        let e0 = energy(&trace[0]);
        // (the equations are singular at s = 0, so points within 10 um of it are left out)
        for s in trace.iter().filter(|s| s.s_m > 1e-5) {
            prop_assert!((energy(s) / e0 - 1.0).abs() < 1e-6, "{} vs {e0} ({:?})", energy(s), r.outcome);
        }
    }
}
