//! Block synthesis against the one-sample oracle: `Rig::inputs_block` (what the recorder takes,
//! made in passes over arrays with the source's phase advanced by rotation) gives, at every sample,
//! what `Rig::inputs_at` gives (the direct expression at one instant), within the rotation's and
//! `f32`'s rounding, over the whole documented settings range: both contact kinds, stop heights,
//! forces, d.c. and a.c. supplies and currents, mechanical and electrical makes, the resistance
//! measurement's probe circuit, sample periods from 50 ns to 10 us, and blocks that straddle the
//! make's edges, its settling and the relays' circuit changes. The spans in which the rig says
//! the current input is steady (`Rig::steady_until_at`) are checked the same way, and every block
//! is the same bit for bit on the baseline path as with the vector unit chosen at run time
//! (`simd_dispatch`).

mod common;

use common::config;
use hal_sim::calibration::{Harness, OpKind};
use proptest::prelude::*;
use station_time::{Duration, Instant};

/// Largest difference allowed, V: the rotation's 1e-6 V and the rounding to `f32` at 20 V.
const TOLERANCE_V: f64 = 4e-6;

/// Checks one block of `n` samples from `t0`, `period_ns` apart; the first sample that differs.
fn check_block(hs: &Harness, t0: Instant, period_ns: u64, n: usize) -> Result<(), String> {
    let (mut a, mut b) = (vec![f32::NAN; n], vec![f32::NAN; n]);
    hs.rig.inputs_block(t0, period_ns, [&mut a, &mut b]);
    // the vector unit chosen at run time (AVX2 where the CPU has it) changes no bit
    let (mut a0, mut b0) = (vec![f32::NAN; n], vec![f32::NAN; n]);
    simd_dispatch::baseline_only(|| hs.rig.inputs_block(t0, period_ns, [&mut a0, &mut b0]));
    let bits = |x: &[f32]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    if bits(&a) != bits(&a0) || bits(&b) != bits(&b0) {
        return Err(format!(
            "block of {n} ({period_ns} ns from {t0:?}) differs on the baseline path"
        ));
    }
    for k in 0..n {
        let t = t0 + Duration::from_nanos(period_ns * k as u64);
        let want = hs.rig.inputs_at(t);
        for (ch, got) in [a[k], b[k]].into_iter().enumerate() {
            let err = (f64::from(got) - want[ch]).abs();
            if err.is_nan() || err > TOLERANCE_V {
                return Err(format!(
                    "sample {k} of {n} ({period_ns} ns from {t0:?}), input {}: block {got} \
                     against {}",
                    ch + 1,
                    want[ch]
                ));
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn blocks_match_single_samples(
        pivot in any::<bool>(), h in 0.25f64..2.0, f in 0.5f64..4.0, i in 1.0f64..30.0,
        ac in any::<bool>(), electrical in any::<bool>(), seed in any::<u64>(),
        blocks in proptest::collection::vec(
            (-3_000i64..160_000, prop::sample::select(vec![50u64, 500, 2_000, 5_000, 10_000]),
             1usize..600),
            8,
        ),
    ) {
        let mut hs = Harness::new(config(pivot, h, f, i, ac), seed);
        hs.cooldown = Duration::from_millis(300);
        let kind = if electrical { OpKind::Electrical } else { OpKind::Mechanical };
        let truth = hs.op(kind);
        let probe_from = hs.now;
        hs.measure_resistance();
        // around the make (first touch, bounces, arcs, settling, the load switched off) ...
        for &(offset_us, period_ns, n) in &blocks {
            let t0 = if offset_us >= 0 {
                truth.impact + Duration::from_micros(offset_us as u64)
            } else {
                truth.impact.saturating_sub(Duration::from_micros(offset_us.unsigned_abs()))
            };
            check_block(&hs, t0, period_ns, n).map_err(TestCaseError::fail)?;
        }
        // ... the edges themselves, each in the middle of a block ...
        for iv in &truth.intervals {
            for edge_ms in [iv.open_ms, iv.close_ms] {
                let edge = truth.impact + Duration::from_secs_f64(edge_ms * 1e-3);
                let t0 = edge.saturating_sub(Duration::from_nanos(37 * 500));
                check_block(&hs, t0, 500, 75).map_err(TestCaseError::fail)?;
            }
        }
        // the spans the rig calls steady for the current input hold: the current does not change
        // and neither input leaves the recorder's 20 V limit
        for &(offset_us, _, _) in &blocks {
            let t = truth.release + Duration::from_micros(offset_us.unsigned_abs() % 60_000);
            let q = hs.rig.steady_until_at(t, 1);
            prop_assert!(q >= t);
            let span = (q - t).as_nanos().min(80_000_000);
            let at_t = hs.rig.inputs_at(t);
            for j in 0..200u64 {
                let u = t + Duration::from_nanos(span * j / 200);
                let x = hs.rig.inputs_at(u);
                if q > t {
                    prop_assert_eq!(x[1], at_t[1], "current at {:?} in [{:?}, {:?})", u, t, q);
                    prop_assert!(x[0].abs() <= 20.0 && x[1].abs() <= 20.0);
                }
            }
        }
        // ... and the resistance measurement's probe circuit, its relays switching inside blocks
        for &(offset_us, period_ns, n) in &blocks {
            let t0 = probe_from + Duration::from_micros(offset_us.unsigned_abs() % 120_000);
            check_block(&hs, t0, period_ns, n).map_err(TestCaseError::fail)?;
        }
    }
}
