//! Property tests of the make-event model over the whole settings range: the bounce train is
//! well-formed, energies and resistances are finite and physical, and the rig is deterministic.

mod common;

use common::config;
use hal_sim::calibration::{Harness, OpKind};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn make_events_are_well_formed(
        pivot in any::<bool>(), h in 0.05f64..5.0, f in 0.3f64..5.0, i in 0.5f64..40.0,
        ac in any::<bool>(), seed in any::<u64>(), n in 1usize..6,
    ) {
        let mut hs = Harness::new(config(pivot, h, f, i, ac), seed);
        hs.cooldown = station_time::Duration::from_millis(1_111);
        for k in 0..n {
            let kind = if k % 2 == 0 { OpKind::Electrical } else { OpKind::Mechanical };
            let t = hs.op(kind);
            prop_assert!(t.impact_velocity_m_s > 0.0 && t.impact_velocity_m_s < 2.0);
            prop_assert!(t.impact > t.release);
            let mut last = 0.0;
            for iv in &t.intervals {
                prop_assert!(iv.open_ms > last && iv.close_ms > iv.open_ms, "{:?}", t.intervals);
                last = iv.close_ms;
            }
            prop_assert!(t.duration_ms >= last);
            prop_assert!(t.true_total_bounce_ms >= t.true_first_bounce_ms);
            prop_assert!(t.true_total_bounce_ms < 50.0);
            prop_assert!(t.true_arc_energy_j.is_finite() && t.true_arc_energy_j >= 0.0);
            if kind == OpKind::Mechanical {
                prop_assert_eq!(t.true_arc_energy_j, 0.0);
            }
            // Energy cannot exceed what the supply could deliver into an arc over the bounce.
            let v_pk = if ac { 240.0 * 2f64.sqrt() } else { 120.0 * 1.1 };
            let bound = v_pk * v_pk / (4.0 * (if ac { 240.0 } else { 120.0 } / i)) * (t.true_total_bounce_ms * 1e-3 + 1e-5);
            prop_assert!(t.true_arc_energy_j <= bound, "{} > {}", t.true_arc_energy_j, bound);
            prop_assert!(t.settled_resistance_ohm > 0.0 && t.settled_resistance_ohm < 0.01);
            prop_assert!(t.settled >= t.impact);
        }
        prop_assert_eq!(hs.rig.relay_switched_under_load(), 0);
    }

    #[test]
    fn same_seed_same_samples(seed in any::<u64>(), h in 0.3f64..3.0) {
        let run = || {
            let mut hs = Harness::new(config(false, h, 2.0, 12.0, false), seed);
            let t = hs.op(OpKind::Electrical);
            let s: Vec<[f64; 2]> = (0..64)
                .map(|k| hs.rig.inputs_at(t.impact + station_time::Duration::from_micros(37 * k)))
                .collect();
            (t, s)
        };
        prop_assert_eq!(run(), run());
    }
}
