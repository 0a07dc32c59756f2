//! `output::fixed` prints what `format!("{v:.D$}")` prints, byte for byte: for every decimal count
//! the result files use (2 to 6; traces 3 and 4) and the rest up to where the fast path gives way,
//! over random bits (subnormal, huge, NaN, infinity), many magnitudes, integers, and the values the
//! fast path must not round itself: halves `(k + 1/2) / 10^D` and exact decimals `k / 10^D`, each a
//! few ulps either way. Removing the fast path's check for a product near a half makes
//! `near_halves_and_decimals` fail (exact ties such as 2.5 at 0 decimals, and `x.xx5` values whose
//! product rounds onto the half).

use contact_station::output::fixed::{push_fixed, with_fixed, FixedBuf};
use contact_station::output::Fixed;
use proptest::prelude::*;

/// The decimal counts tested: all the fast path takes (0 to 15) and two it gives way on.
const DECIMALS: std::ops::RangeInclusive<usize> = 0..=17;

fn check(v: f64, d: usize) {
    let want = format!("{v:.d$}");
    let got = with_fixed(v, d, str::to_owned);
    assert_eq!(got, want, "with_fixed({v:e} = {:#x}, {d})", v.to_bits());
    let mut out = b"x".to_vec();
    push_fixed(&mut out, v, d);
    assert_eq!(&out[1..], want.as_bytes(), "push_fixed({v:e}, {d})");
}

/// `v` moved by `steps` ulps (away from zero for positive steps), across zero and into the
/// subnormals as the bits go; NaN bit patterns just stay NaN.
fn nudge(v: f64, steps: i64) -> f64 {
    f64::from_bits(v.to_bits().wrapping_add_signed(steps))
}

#[test]
fn edge_values() {
    let values = [
        0.0,
        -0.0,
        -0.001,
        -0.004_999,
        0.125,
        0.375,
        -0.125,
        0.5,
        1.5,
        2.5,
        -2.5,
        0.05,
        0.005,
        0.000_5,
        1.7,
        999.999_95,
        9.999_999_5,
        1e-320,
        -1e-320,
        f64::MIN_POSITIVE,
        1e15,
        1.2e9,
        1.125e15,
        1e300,
        -1e300,
        f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    for v in values {
        for d in DECIMALS {
            check(v, d);
        }
    }
}

#[test]
fn known_bytes() {
    let f = |v: f64, d: usize| with_fixed(v, d, str::to_owned);
    assert_eq!(f(-0.001, 2), "-0.00");
    assert_eq!(f(-0.0, 4), "-0.0000");
    assert_eq!(f(0.0, 0), "0");
    assert_eq!(f(0.125, 2), "0.12"); // an exact tie: to even
    assert_eq!(f(0.375, 2), "0.38");
    assert_eq!(f(2.5, 0), "2");
    assert_eq!(f(1.7, 4), "1.7000");
    assert_eq!(f(0.000_001, 6), "0.000001");
    assert_eq!(f(-12_345.678_9, 3), "-12345.679");
}

/// The fast path does take the values the result files hold, and declines what it cannot be sure of.
#[test]
fn fast_path_takes_ordinary_values() {
    let mut buf = FixedBuf::new();
    assert_eq!(buf.format(1.7, 4), Some("1.7000"));
    assert_eq!(buf.format(-0.0, 3), Some("-0.000"));
    assert_eq!(buf.format(0.003_214_5, 5), Some("0.00321"));
    assert_eq!(buf.format(2.5, 0), None, "an exact tie");
    assert_eq!(buf.format(0.125, 2), None, "an exact tie");
    assert_eq!(buf.format(1e12, 4), None, "beyond 2^50 scaled");
    assert_eq!(buf.format(1.0, 16), None, "more decimals than 10^15");
    assert_eq!(buf.format(f64::NAN, 3), None);
    assert_eq!(buf.format(f64::INFINITY, 3), None);
}

/// `Fixed<D>` serialises to that text, and to an empty field when absent or not finite.
#[test]
fn fixed_serialises_as_format() {
    assert_eq!(json(&Fixed::<2>(Some(-0.001))), "\"-0.00\"");
    assert_eq!(json(&Fixed::<3>(Some(0.0005))), "\"0.001\"");
    assert_eq!(json(&Fixed::<4>(Some(1.7))), "\"1.7000\"");
    assert_eq!(json(&Fixed::<5>(Some(0.125))), "\"0.12500\"");
    assert_eq!(json(&Fixed::<6>(Some(1e-7))), "\"0.000000\"");
    assert_eq!(json(&Fixed::<4>(None)), "\"\"");
    assert_eq!(json(&Fixed::<4>(Some(f64::NAN))), "\"\"");
    assert_eq!(json(&Fixed::<4>(Some(f64::INFINITY))), "\"\"");
}

fn json<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap()
}

/// A finite value of any magnitude: mantissa in [1, 10) times 10^-330 to 10^20, either sign.
fn magnitudes() -> impl Strategy<Value = f64> {
    (1.0f64..10.0, -330i32..=20, any::<bool>()).prop_map(|(m, e, neg)| {
        let v = m * 10f64.powi(e);
        if neg {
            -v
        } else {
            v
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn random_bits(bits in any::<u64>(), d in DECIMALS) {
        check(f64::from_bits(bits), d);
    }

    #[test]
    fn many_magnitudes(v in magnitudes(), d in DECIMALS) {
        check(v, d);
    }

    #[test]
    fn integers(k in any::<i64>(), small in -100_000i64..100_000, d in DECIMALS) {
        check(k as f64, d);
        check(small as f64, d);
    }

    /// `(k + 1/2) / 10^D` and `k / 10^D`, for small and large `k`, each nudged a few ulps.
    #[test]
    fn near_halves_and_decimals(
        k in prop_oneof![0u64..1000, 0u64..10_000_000, 0u64..(1u64 << 50)],
        d in DECIMALS,
        steps in -4i64..=4,
        half in any::<bool>(),
        neg in any::<bool>(),
    ) {
        let scale = 10f64.powi(d as i32);
        let v = (k as f64 + if half { 0.5 } else { 0.0 }) / scale;
        let v = nudge(v, steps);
        check(if neg { -v } else { v }, d);
    }

    /// Trace samples: an f32 printed with 3 decimals, through f64.
    #[test]
    fn f32_samples(bits in any::<u32>(), m in -300.0f32..300.0) {
        for x in [f32::from_bits(bits), m] {
            let mut out = Vec::new();
            push_fixed(&mut out, f64::from(x), 3);
            prop_assert_eq!(String::from_utf8(out).unwrap(), format!("{x:.3}"));
        }
    }
}
