//! Per-code tables: the float scaling of a channel done once per analysis (256 entries), so the
//! sample loops compare and add integers only.

use crate::recorder::{Channel, Settings, ZERO_CODE};

/// Channel class of a code: the contact is surely closed.
pub(crate) const CLOSED: u8 = 0;
/// Between the two thresholds: the state does not change.
pub(crate) const BAND: u8 = 1;
/// The contact is surely open.
pub(crate) const OPEN: u8 = 2;

/// A channel's linear scale: `value = a + b * (code - 128)`, in the physical unit after the gain.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Linear {
    pub a: f64,
    pub b: f64,
}

impl Linear {
    /// Physical value per input volt is `1 / gain` (contact volts through the divider, amps through
    /// the shunt). `gain` must be finite and positive, the settings validated.
    pub fn new(settings: &Settings, ch: Channel, gain: f32) -> Linear {
        let c = &settings.channels[ch.index()];
        let g = gain as f64;
        Linear {
            a: c.offset_v as f64 / g,
            b: c.range_v as f64 / 128.0 / g,
        }
    }

    /// The value of one code in single precision (table building).
    pub fn value_f32(&self, code: u8) -> f32 {
        self.a as f32 + self.b as f32 * centred(code) as f32
    }

    /// The value of the mean of `n` codes whose centred sum is `sum`.
    pub fn mean_value(&self, sum: i64, n: u32) -> f64 {
        if n == 0 {
            return 0.0;
        }
        self.a + self.b * (sum as f64 / n as f64)
    }

    /// Root mean square of `n` codes with centred sum `sum` and sum of squares `sum_sq`.
    pub fn rms_value(&self, sum: i64, sum_sq: i64, n: u32) -> f64 {
        if n == 0 {
            return 0.0;
        }
        let n = n as f64;
        let ms = self.a * self.a
            + 2.0 * self.a * self.b * (sum as f64 / n)
            + self.b * self.b * (sum_sq as f64 / n);
        libm::sqrt(ms.max(0.0))
    }
}

/// A code relative to mid-scale: -128..=127.
pub(crate) const fn centred(code: u8) -> i32 {
    code as i32 - ZERO_CODE as i32
}

/// Class of every code: [`OPEN`] when `|value| > open_above`, [`CLOSED`] when `|value| < closed_below`,
/// otherwise [`BAND`].
pub(crate) fn class_table(lin: &Linear, open_above: f32, closed_below: f32) -> [u8; 256] {
    let mut t = [BAND; 256];
    for (code, slot) in t.iter_mut().enumerate() {
        let v = libm::fabsf(lin.value_f32(code as u8));
        *slot = if v > open_above {
            OPEN
        } else if v < closed_below {
            CLOSED
        } else {
            BAND
        };
    }
    t
}

/// `true` for every code whose `|value|` is above `min`.
pub(crate) fn above_table(lin: &Linear, min: f32) -> [bool; 256] {
    let mut t = [false; 256];
    for (code, slot) in t.iter_mut().enumerate() {
        *slot = libm::fabsf(lin.value_f32(code as u8)) > min;
    }
    t
}

/// `|value|` of every code.
pub(crate) fn abs_table(lin: &Linear) -> [f32; 256] {
    let mut t = [0.0; 256];
    for (code, slot) in t.iter_mut().enumerate() {
        *slot = libm::fabsf(lin.value_f32(code as u8));
    }
    t
}
