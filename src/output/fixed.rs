//! Fixed-point printing of the result files' numbers: the bytes of `format!("{v:.D$}")`, fast and
//! without an allocation.
//!
//! `format!("{v:.D$}")` prints the exact binary value of `v` rounded to `D` decimals, a tie (an exact
//! half) to even, with a `-` for every negative value (`-0.0`, and `-0.001` as `-0.00`). Core gets the
//! digits from grisu with a frequent bignum fallback (`dragon`), some 3,000 instructions a number, and
//! `format!` allocates a `String` for each.
//!
//! [`FixedBuf::format`] gets the same digits from one multiplication. With `a = |v|` and `D <= 15`,
//! `10^D` is exact in `f64`, so `s = a * 10^D` is the exact product `x` rounded once:
//! `|x - s| <= ulp(s) / 2 <= s * 2^-53`. The number to print is `x` rounded to an integer (then a
//! decimal point `D` digits from the right), and when `s < 2^50` no integer or half-integer but the
//! one nearest `s` lies within that error. So if `s`'s distance to its nearest half-integer exceeds
//! `s * 2^-52` (twice the bound), `x` lies on the same side of it as `s` and rounds to the same
//! integer `n`; `n < 2^50` then prints with integer arithmetic. Otherwise (`s` within that margin of a
//! half, an exact tie among them), and for `s >= 2^50`, more than 15 decimals, infinities and NaN, the
//! fast path declines and [`with_fixed`] and [`push_fixed`] fall back to `format!`/`write!`, which
//! are exact. The margin holds about `s * 2^-51` of each unit interval, so the fallback is rare
//! (never, in practice, for the values the result files hold).
//!
//! An `f32` (the trace samples) converts to `f64` exactly, so `format!("{:.3}", x as f64)` and
//! `format!("{x:.3}")` are the same bytes.

use std::io::Write;

/// The most decimals the fast path takes: `10^15` is exact in `f64` and `2^50` scaled units then
/// still cover magnitudes up to about 1.1.
const MAX_DECIMALS: usize = 15;

/// `10^k` for `k <= MAX_DECIMALS`, each exact in `f64`.
const POW10: [f64; MAX_DECIMALS + 1] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
];

/// The scaled magnitude `s = |v| * 10^D` below which the fast path works: `2^50`.
const LIMIT: f64 = (1u64 << 50) as f64;

/// `2^-52`: the distance from a half-integer, relative to `s`, inside which the fast path declines.
const MARGIN: f64 = f64::EPSILON;

/// Room for what the fast path prints: a sign, up to 16 digits (`n < 2^50`, or `D + 1` digits when
/// `n < 10^D`) and a decimal point.
const CAP: usize = 1 + (MAX_DECIMALS + 1) + 1;

/// A stack buffer that holds one number printed by the fast path.
#[derive(Clone, Copy, Debug)]
pub struct FixedBuf {
    bytes: [u8; CAP],
}

impl Default for FixedBuf {
    fn default() -> Self {
        FixedBuf::new()
    }
}

impl FixedBuf {
    /// An empty buffer.
    pub const fn new() -> FixedBuf {
        FixedBuf { bytes: [0; CAP] }
    }

    /// `v` with `decimals` decimals, the bytes of `format!("{v:.decimals$}")`; `None` when the fast
    /// path cannot be sure of the rounding or the number is out of its range (see the module docs),
    /// and the caller must use `format!`.
    pub fn format(&mut self, v: f64, decimals: usize) -> Option<&str> {
        let n = scaled(v.abs(), decimals)?;
        let start = self.write_digits(n, decimals, v.is_sign_negative());
        std::str::from_utf8(&self.bytes[start..]).ok()
    }

    /// Writes `n / 10^decimals` with its decimals (and a `-` when `negative`) at the end of the
    /// buffer; returns where it starts. `n < 2^50` and `decimals <= MAX_DECIMALS`, so it fits.
    fn write_digits(&mut self, mut n: u64, decimals: usize, negative: bool) -> usize {
        let mut at = CAP;
        let mut written = 0;
        loop {
            if written == decimals && decimals > 0 {
                at -= 1;
                self.bytes[at] = b'.';
            }
            at -= 1;
            self.bytes[at] = b'0' + (n % 10) as u8;
            n /= 10;
            written += 1;
            if n == 0 && written > decimals {
                break;
            }
        }
        if negative {
            at -= 1;
            self.bytes[at] = b'-';
        }
        at
    }
}

/// `a * 10^decimals` (for `a >= 0`) rounded to the nearest integer, when the one rounding of the
/// product in `f64` cannot have moved it across a half-integer (see the module docs).
fn scaled(a: f64, decimals: usize) -> Option<u64> {
    let s = a * *POW10.get(decimals)?;
    // Infinity is beyond the limit too.
    if s.is_nan() || s >= LIMIT {
        return None;
    }
    // Truncation is the floor for 0 <= s < 2^50, and s - floor is exact.
    let int = s as u64;
    let frac = s - int as f64;
    if (frac - 0.5).abs() <= s * MARGIN {
        return None;
    }
    Some(int + u64::from(frac > 0.5))
}

/// Calls `f` with `v` printed with `decimals` decimals, the bytes of `format!("{v:.decimals$}")`:
/// from a [`FixedBuf`] on the stack, or from `format!` where the fast path declines.
pub fn with_fixed<R>(v: f64, decimals: usize, f: impl FnOnce(&str) -> R) -> R {
    let mut buf = FixedBuf::new();
    match buf.format(v, decimals) {
        Some(text) => f(text),
        None => f(&format!("{v:.decimals$}")),
    }
}

/// Appends `v` printed with `decimals` decimals to `out`, the bytes of `format!("{v:.decimals$}")`.
pub fn push_fixed(out: &mut Vec<u8>, v: f64, decimals: usize) {
    let mut buf = FixedBuf::new();
    match buf.format(v, decimals) {
        Some(text) => out.extend_from_slice(text.as_bytes()),
        // Writing to a Vec cannot fail.
        None => {
            let _ = write!(out, "{v:.decimals$}");
        }
    }
}
