//! The measurement chain as the recorder and the strain indicator see the rig (fig 3.17, 3.4.6).
//!
//! - Input 1 in the signal and load positions: contact voltage through the divider (x 0.125), clipped
//!   by the back-to-back zeners at the recorder's 20 V limit. With the probe relay energised: the
//!   four-wire contact volt drop, undivided (still clipped).
//! - Input 2: load current through the 0.1 ohm shunt.
//! - Noise is a closed-form hash of (seed, time): the inputs stay pure functions of time (the
//!   `AnalogSource` contract) and identical on every run and platform. It is switched on only during
//!   make transients, so quiet spans stay exactly constant.
//! - The load cell reads the static force with Gaussian noise (again hashed from the read time).
//!
//! ```
//! use hal_sim::measurement::{divided_input, gauss_hash};
//! use hal_sim::params::CircuitParams;
//! let p = CircuitParams::default();
//! assert_eq!(divided_input(&p, 120.0), 15.0);
//! assert_eq!(divided_input(&p, 340.0), 20.0);
//! assert_eq!(gauss_hash(7, 1000), gauss_hash(7, 1000));
//! ```
//!
//! # Contract
//! - `gauss_hash` has zero mean and unit variance over its inputs (sum of four uniforms, rescaled).

use crate::params::CircuitParams;

/// Input 1 for a contact voltage `v` in the signal/load positions: divided, zener-clipped.
#[inline(always)]
pub fn divided_input(p: &CircuitParams, v: f64) -> f64 {
    (v * p.divider).clamp(-p.clip_v, p.clip_v)
}

/// Input 1 with the probe relay on: the undivided four-wire drop, clipped.
#[inline(always)]
pub fn probe_input(p: &CircuitParams, v: f64) -> f64 {
    v.clamp(-p.clip_v, p.clip_v)
}

/// Input 2 for a current `i`: the shunt drop.
#[inline(always)]
pub fn shunt_input(p: &CircuitParams, i: f64) -> f64 {
    (i * p.shunt_ohm).clamp(-p.clip_v, p.clip_v)
}

/// SplitMix64 finaliser.
#[inline(always)]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Approximately standard-normal value determined by `(key, x)` (Irwin-Hall of four 16-bit uniforms).
#[inline(always)]
pub fn gauss_hash(key: u64, x: u64) -> f64 {
    let h = mix64(key ^ mix64(x));
    let mut s = 0.0;
    for k in 0..4 {
        s += ((h >> (16 * k)) & 0xFFFF) as f64 / 65536.0;
    }
    (s - 2.0) * 3.0f64.sqrt()
}

/// Multiplier of [`noise_pair`]'s sample time (the SplitMix64 increment).
pub const NOISE_SPREAD: u64 = 0x9E37_79B9_7F4A_7C15;

/// Two cheap, approximately normal values (unit variance, triangular shape: sums of two 16-bit
/// uniforms) from one hash of `(key, x)`, for the two recorder inputs.
#[inline(always)]
pub fn noise_pair(key: u64, x: u64) -> [f64; 2] {
    noise_pair_spread(key, x.wrapping_mul(NOISE_SPREAD))
}

/// [`noise_pair`] from `x` already multiplied by [`NOISE_SPREAD`] (wrapping): a block of samples
/// `t0 + k period` steps this by `period x NOISE_SPREAD` (wrapping multiplication distributes over
/// wrapping addition), one addition a sample instead of two 64-bit multiplications.
#[inline(always)]
pub fn noise_pair_spread(key: u64, spread: u64) -> [f64; 2] {
    const SCALE: f64 = 2.449_489_742_783_178 / 65536.0; // sqrt(6) / 2^16
    const LOW_FIELDS: u64 = 0x0000_FFFF_0000_FFFF;
    let h = mix64(key ^ spread);
    // each pair of 16-bit fields summed (and centred) as integers: exact, so the same value as
    // summing them as floats, with one conversion a channel; both pairs in one 64-bit addition
    // (fields 0 + 1 in the low half, 2 + 3 in the high half: no carry crosses, each sum < 2^17)
    let sums = (h & LOW_FIELDS) + ((h >> 16) & LOW_FIELDS);
    [
        (sums as u32 as i32 - 65535) as f64 * SCALE,
        ((sums >> 32) as u32 as i32 - 65535) as f64 * SCALE,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_noise_statistics() {
        let n = 20_000u64;
        let (mut s, mut s2) = (0.0, 0.0);
        for i in 0..n {
            let g = gauss_hash(42, i);
            s += g;
            s2 += g * g;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }

    #[test]
    fn noise_pair_statistics() {
        let n = 20_000u64;
        let (mut s, mut s2, mut c) = ([0.0; 2], [0.0; 2], 0.0);
        for i in 0..n {
            let g = noise_pair(42, i * 2000);
            for k in 0..2 {
                s[k] += g[k];
                s2[k] += g[k] * g[k];
            }
            c += g[0] * g[1];
        }
        for k in 0..2 {
            let mean = s[k] / n as f64;
            assert!(mean.abs() < 0.03 && (s2[k] / n as f64 - 1.0).abs() < 0.05);
        }
        assert!((c / n as f64).abs() < 0.03, "channels independent");
    }

    proptest::proptest! {
        /// The paired-field sums are each channel's two 16-bit fields added one by one, and a
        /// sample time stepped in spread form is the time multiplied out.
        #[test]
        fn noise_pair_is_its_fields_and_steps(
            key: u64, t0: u64, period in 1u64..1_000_000, k in 0u64..100_000,
        ) {
            let x = t0.wrapping_add(period.wrapping_mul(k));
            let h = mix64(key ^ x.wrapping_mul(NOISE_SPREAD));
            let q = |s: u32| ((h >> s) & 0xFFFF) as f64;
            let scale = 6.0f64.sqrt() / 65536.0;
            let want = [(q(0) + q(16) - 65535.0) * scale, (q(32) + q(48) - 65535.0) * scale];
            proptest::prop_assert_eq!(noise_pair(key, x), want);
            let stepped = (0..k).fold(t0.wrapping_mul(NOISE_SPREAD), |s, _| {
                s.wrapping_add(period.wrapping_mul(NOISE_SPREAD))
            });
            proptest::prop_assert_eq!(noise_pair_spread(key, stepped), want);
        }
    }

    #[test]
    fn clipping_both_polarities() {
        let p = CircuitParams::default();
        assert_eq!(divided_input(&p, -400.0), -20.0);
        assert_eq!(probe_input(&p, 24.0), 20.0);
        assert!((shunt_input(&p, 16.0) - 1.6).abs() < 1e-12);
    }
}
