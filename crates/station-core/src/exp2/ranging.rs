//! Auto-ranging of the contact-resistance measurement: which recorder range the four-wire volt
//! drop (channel 1) is measured on, so that a contact is followed from the fresh 0.2 mOhm to a
//! worn one of ohms.
//!
//! The volt drop is the 2,048-sample mean of the pulse's second half, without noise to dither it,
//! so its error is up to half a recorder step: `range / 256`. A reading kept between
//! [`LOW_FRACTION`] and [`HIGH_FRACTION`] of its range therefore has a quantisation error of at
//! most 2 % (at the low end) and room to grow before it clips. The policy:
//!
//! - a reading inside that band keeps the range;
//! - a reading above it is recorded, and the next measurement uses the narrowest range that puts
//!   it at or below [`TARGET_FRACTION`] (hysteresis: a contact at a band's edge does not flip
//!   ranges every measurement);
//! - a reading below it has too few recorder steps to be a measurement: it is made again at once
//!   on that narrowest range (on the bottom range it is recorded as it is);
//! - a clipped reading is not a measurement either: it is made again at once on a range
//!   [`CLIP_STEP`] steps wider (about 5x: a clipped drop is at least the old range, so it reads at
//!   least a fifth of the new one, inside or above the band, never below it);
//! - at most [`MAX_ATTEMPTS`] pulses make one measurement: the clips from the ladder's bottom to
//!   its top, and one narrowing;
//! - on the top range a clipped reading is an honest lower bound (the recorder's zeners cut the
//!   drop at 20 V).
//!
//! ```
//! use station_core::exp2::ranging::{after_clip, after_reading, RANGES_V};
//! // 19.7 mV on the 20 mV range: recorded, the next one on 50 mV.
//! assert_eq!(after_reading(1, 0.0197), Some(2));
//! // 5 mV on the 20 mV range (25 %): kept.
//! assert_eq!(after_reading(1, 0.005), None);
//! // Clipped on 20 mV: again on 100 mV.
//! assert_eq!(RANGES_V[after_clip(1).unwrap()], 0.1);
//! assert_eq!(after_clip(RANGES_V.len() - 1), None);
//! ```
//!
//! # Contract
//! - Every index returned is a valid index of [`RANGES_V`].
//! - [`after_reading`] returns `Some` only for a reading outside the band of its range, and the
//!   range it returns holds the reading within [`TARGET_FRACTION`] where any range can.
//! - [`after_clip`] returns a wider range, or `None` on the top one.

/// The DL1080's input ranges (half span, volts): the 1-2-5 ladder of its range indices 00-10.
pub use crate::dl1080::profile::RANGES_V;

/// Below this fraction of its range a reading moves the next measurement to a narrower range.
pub const LOW_FRACTION: f32 = 0.2;
/// Above this fraction of its range a reading moves the next measurement to a wider range.
pub const HIGH_FRACTION: f32 = 0.8;
/// A new range puts the last reading at or below this fraction of it.
pub const TARGET_FRACTION: f32 = 0.6;
/// Ladder steps a clipped reading widens the range by.
pub const CLIP_STEP: usize = 2;
/// Most pulses of one measurement: the first, the re-measurements after clips until the top
/// range, and one narrowing.
pub const MAX_ATTEMPTS: u8 = (RANGES_V.len() / CLIP_STEP + 2) as u8;

/// The ladder index of `range_v` (the nearest range at or above it; the top one beyond).
pub fn index_of(range_v: f32) -> usize {
    RANGES_V
        .iter()
        .position(|&r| r >= range_v * 0.999)
        .unwrap_or(RANGES_V.len() - 1)
}

/// The range for the next measurement after a reading of `volt_drop_v` on range `index`: `None`
/// to keep it.
pub fn after_reading(index: usize, volt_drop_v: f32) -> Option<usize> {
    let index = index.min(RANGES_V.len() - 1);
    let v = libm::fabsf(volt_drop_v);
    let range = RANGES_V[index];
    if v >= LOW_FRACTION * range && v <= HIGH_FRACTION * range {
        return None;
    }
    let fit = RANGES_V
        .iter()
        .position(|&r| v <= TARGET_FRACTION * r)
        .unwrap_or(RANGES_V.len() - 1);
    (fit != index).then_some(fit)
}

/// The wider range to measure again on after a clipped reading on range `index`: `None` on the
/// top range.
pub fn after_clip(index: usize) -> Option<usize> {
    let top = RANGES_V.len() - 1;
    (index < top).then(|| (index + CLIP_STEP).min(top))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn the_ladder_is_the_recorders() {
        for w in RANGES_V.windows(2) {
            let ratio = w[1] / w[0];
            assert!((1.9..=2.6).contains(&ratio), "{w:?}");
        }
        for (i, &r) in RANGES_V.iter().enumerate() {
            assert_eq!(index_of(r), i);
        }
    }

    #[test]
    fn from_the_bottom_the_top_is_reached_within_the_attempts() {
        let mut i = 0;
        let mut pulses = 1;
        while let Some(next) = after_clip(i) {
            i = next;
            pulses += 1;
        }
        assert_eq!(i, RANGES_V.len() - 1);
        assert!(pulses <= MAX_ATTEMPTS as usize, "{pulses}");
    }

    proptest! {
        /// A new range is chosen only outside the band, and holds the reading in the target part.
        #[test]
        fn a_new_range_fits_the_reading(index in 0usize..11, v in 1e-5f32..19.9) {
            let range = RANGES_V[index];
            match after_reading(index, v) {
                None => prop_assert!(
                    (LOW_FRACTION * range..=HIGH_FRACTION * range).contains(&v)
                        || RANGES_V.iter().position(|&r| v <= TARGET_FRACTION * r).unwrap_or(10) == index
                ),
                Some(next) => {
                    prop_assert!(next < RANGES_V.len());
                    prop_assert!(!(LOW_FRACTION * range..=HIGH_FRACTION * range).contains(&v));
                    if v <= TARGET_FRACTION * RANGES_V[10] {
                        prop_assert!(v <= TARGET_FRACTION * RANGES_V[next]);
                        // the narrowest such range: the next narrower one would not hold it
                        if next > 0 {
                            prop_assert!(v > TARGET_FRACTION * RANGES_V[next - 1]);
                        }
                        // and the reading is inside the new range's band, or below the bottom one's
                        prop_assert!(v <= HIGH_FRACTION * RANGES_V[next]);
                        prop_assert!(next == 0 || v >= LOW_FRACTION * RANGES_V[next]);
                    }
                }
            }
        }

        /// Once moved, a steady reading stays on its range (no flip-flop).
        #[test]
        fn a_steady_reading_settles(index in 0usize..11, v in 1e-4f32..12.0) {
            let first = after_reading(index, v).unwrap_or(index);
            prop_assert_eq!(after_reading(first, v), None);
        }
    }
}
