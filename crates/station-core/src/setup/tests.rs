//! Property tests of the station plan: every plan resolves its analysis levels and encodes on the
//! DL1080, and widening a profile keeps the time before the trigger.

extern crate std;
use super::*;
use crate::dl1080::profile::{encode, Options};
use proptest::prelude::*;

fn settings() -> impl Strategy<Value = StationSettings> {
    let dc = (1.0f64..=250.0, 0.1f64..=40.0).prop_map(|(v, i)| Supply::dc(v, i));
    let ac =
        (50.0f64..=250.0, 0.1f64..=40.0, 40.0f64..=70.0).prop_map(|(v, i, f)| Supply::ac(v, i, f));
    (0.1f32..=5.0, 0.5f32..=5.0, prop_oneof![dc, ac], 1u64..=2000).prop_map(
        |(stop_mm, force_n, supply, ms)| StationSettings {
            stop_mm,
            force_n,
            supply,
            load_on: Duration::from_millis(ms),
        },
    )
}

proptest! {
    /// The contract: the make profiles resolve their analysis levels, every profile encodes on
    /// the DL1080; a refusal is only ever a load on-time below the plan's minimum.
    #[test]
    fn every_plan_resolves_and_encodes(s in settings()) {
        match plan(&s, &RigConstants::MCBRIDE_1986) {
            Ok(p) => {
                for op in [p.mechanical, p.electrical] {
                    prop_assert!(op.analysis.check_resolution(&op.settings).is_ok(), "{:?}", op);
                }
                for op in [p.mechanical, p.electrical, p.resistance] {
                    prop_assert!(encode(&op.settings, &Options::default()).is_ok(), "{:?}", op);
                }
                prop_assert!(p.min_load_on <= s.load_on);
                // after the trigger, the electrical record holds the make bound and the settle time
                let after = p.electrical.window() - p.electrical.pre();
                let need = p.make.duration_bound + RigConstants::MCBRIDE_1986.settle;
                prop_assert!(after >= need, "{:?} < {:?}", after, need);
            }
            Err(PlanError::LoadOnTooShort { load_on, min }) => prop_assert!(load_on < min),
            Err(e) => prop_assert!(false, "{e}"),
        }
    }

    #[test]
    fn widening_keeps_the_time_before_the_trigger(s in settings()) {
        let big = StationSettings { load_on: Duration::from_millis(2000), ..s };
        let p = plan(&big, &RigConstants::MCBRIDE_1986).unwrap();
        let op = p.electrical;
        if let Some(w) = widen_settings(&op.settings, RigConstants::MCBRIDE_1986.max_period) {
            prop_assert!(w.sample_period > op.settings.sample_period);
            let pre = |x: &Settings| x.sample_period.saturating_mul(x.pretrigger_samples as u64);
            prop_assert!(pre(&w) >= pre(&op.settings) || w.pretrigger_samples as usize == SAMPLES / 2);
            prop_assert!(encode(&w, &Options::default()).is_ok());
        }
    }
}
