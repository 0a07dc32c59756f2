//! Levels as code ranges, and the scans over the stores.
//!
//! A channel's physical value is affine in its code, so `|value| < limit` holds on one contiguous
//! range of codes. Each level (slice, closed threshold, arc current, "no voltage") is turned into
//! such a range once per analysis, with a few evaluations of the same scaling the contract states;
//! the sample loops then compare raw codes and add integers, in chunks the compiler vectorises.

use crate::capture::{Channel, Settings, ZERO_CODE};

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

    /// `|value|` of one code in single precision: the one scaling every level compares with.
    pub fn abs_f32(&self, code: u8) -> f32 {
        abs(self.a as f32 + self.b as f32 * centred(code) as f32)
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

    /// The code nearest to zero value (clamped to the code range).
    fn zero_code(&self) -> u8 {
        let x = ZERO_CODE as f64 - self.a / self.b;
        if x.is_nan() {
            ZERO_CODE
        } else {
            libm::round(x).clamp(0.0, 255.0) as u8
        }
    }

    /// The codes whose `|value|` is below `limit` (`strict`) or at most `limit`.
    pub fn range_within(&self, limit: f32, strict: bool) -> CodeRange {
        // `|value| < limit` is `|value| <= ` the next float below `limit` (both false for a NaN
        // `|value|` or `limit`): one comparison in the search, whichever the level.
        let limit = if strict { limit.next_down() } else { limit };
        let ok = |c: u8| self.abs_f32(c) <= limit;
        // |value| is V-shaped in the code, lowest at the zero code (or a neighbour after rounding)
        let m = self.zero_code();
        let Some(seed) = [m, m.saturating_sub(1), m.saturating_add(1)]
            .into_iter()
            .find(|&c| ok(c))
        else {
            return CodeRange::EMPTY;
        };
        // largest code >= seed inside, smallest code <= seed inside (each side is monotone)
        let (mut inside, mut outside) = (seed as u16, 256u16);
        while outside - inside > 1 {
            let mid = (inside + outside) / 2;
            if ok(mid as u8) {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        let hi = inside as u8;
        let (mut inside, mut outside) = (seed as i16, -1i16);
        while inside - outside > 1 {
            let mid = (inside + outside) / 2;
            if ok(mid as u8) {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        let lo = inside as u8;
        CodeRange {
            lo,
            span: hi - lo,
            empty: false,
        }
    }
}

/// `|x|` (clears the sign bit).
#[inline]
pub(crate) fn abs(x: f32) -> f32 {
    f32::from_bits(x.to_bits() & 0x7fff_ffff)
}

/// A code relative to mid-scale: -128..=127.
pub(crate) const fn centred(code: u8) -> i32 {
    code as i32 - ZERO_CODE as i32
}

/// A contiguous range of codes `lo..=lo + span`, or none.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct CodeRange {
    pub lo: u8,
    pub span: u8,
    pub empty: bool,
}

impl CodeRange {
    /// No code.
    pub const EMPTY: CodeRange = CodeRange {
        lo: 0,
        span: 0,
        empty: true,
    };

    /// The highest code of a non-empty range.
    pub fn hi(self) -> u8 {
        self.lo.wrapping_add(self.span)
    }

    /// Whether `c` is in the range.
    #[inline]
    pub fn contains(self, c: u8) -> bool {
        !self.empty && c.wrapping_sub(self.lo) <= self.span
    }
}

/// Chunk length of the vectorised scans.
const CHUNK: usize = 32;

/// Index of the first code of `data` whose offset `c - lo` (wrapping) is at most `span` (`inside`)
/// or above it. Whole chunks are tested with a min/max reduction the compiler vectorises.
#[cfg_attr(not(feature = "std"), inline)]
#[cfg_attr(feature = "std", inline(always))]
fn first(data: &[u8], lo: u8, span: u8, inside: bool) -> usize {
    let hit = |c: u8| (c.wrapping_sub(lo) <= span) == inside;
    let mut chunks = data.chunks_exact(CHUNK);
    let mut base = 0;
    for ch in &mut chunks {
        // four codes a step (the loop's own instructions once per four, at any opt-level)
        let quads = ch.chunks_exact(4);
        let any = if inside {
            quads.fold(u8::MAX, |m, q| {
                let (a, b) = (q[0].wrapping_sub(lo), q[1].wrapping_sub(lo));
                let (c, d) = (q[2].wrapping_sub(lo), q[3].wrapping_sub(lo));
                m.min(a.min(b)).min(c.min(d))
            }) <= span
        } else {
            quads.fold(0, |m, q| {
                let (a, b) = (q[0].wrapping_sub(lo), q[1].wrapping_sub(lo));
                let (c, d) = (q[2].wrapping_sub(lo), q[3].wrapping_sub(lo));
                m.max(a.max(b)).max(c.max(d))
            }) > span
        };
        if any {
            return base + ch.iter().position(|&c| hit(c)).unwrap_or(CHUNK);
        }
        base += CHUNK;
    }
    let rest = chunks.remainder();
    base + rest.iter().position(|&c| hit(c)).unwrap_or(rest.len())
}

/// Index of the first code of `data` in `r` (`data.len()` if none).
#[cfg_attr(feature = "std", inline(always))]
pub(crate) fn find_in(r: CodeRange, data: &[u8]) -> usize {
    if r.empty {
        return data.len();
    }
    first(data, r.lo, r.span, true)
}

/// Index of the first code of `data` not in `r` (`data.len()` if none).
#[cfg_attr(feature = "std", inline(always))]
pub(crate) fn find_not_in(r: CodeRange, data: &[u8]) -> usize {
    if r.empty {
        return 0;
    }
    first(data, r.lo, r.span, false)
}

/// Integer sums over the samples whose ch2 code is outside `no_flow` (current flows): count, sums
/// of the centred ch1 and ch2 codes, sum of their products.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct ArcSums {
    pub n: u32,
    pub s1: i64,
    pub s2: i64,
    pub s12: i64,
}

impl ArcSums {
    /// Adds the arc samples of `ch1`/`ch2` (equal lengths, at most `SAMPLES`).
    pub fn add_span(&mut self, no_flow: CodeRange, ch1: &[u8], ch2: &[u8]) {
        let (lo, span, empty) = (no_flow.lo, no_flow.span, no_flow.empty);
        // 256 centred codes sum to -32768..=32512: 16-bit lanes per chunk, widened once per chunk
        for (c1, c2) in ch1.chunks(256).zip(ch2.chunks(256)) {
            let (mut n, mut s1, mut s2, mut s12) = (0i16, 0i16, 0i16, 0i32);
            for (&a, &b) in c1.iter().zip(c2) {
                // mask: all ones where current flows
                let m = -((empty || b.wrapping_sub(lo) > span) as i16);
                let x = (a as i16 - ZERO_CODE as i16) & m;
                let y = (b as i16 - ZERO_CODE as i16) & m;
                n = n.wrapping_sub(m);
                s1 = s1.wrapping_add(x);
                s2 = s2.wrapping_add(y);
                s12 += x as i32 * y as i32;
            }
            self.n += n as u16 as u32;
            self.s1 += s1 as i64;
            self.s2 += s2 as i64;
            self.s12 += s12 as i64;
        }
    }

    /// Sum of v * i over the samples (times the sample period = joules).
    pub fn power_sum(&self, v: &Linear, i: &Linear) -> f64 {
        let n = self.n as f64;
        n * v.a * i.a
            + v.a * i.b * self.s2 as f64
            + v.b * i.a * self.s1 as f64
            + v.b * i.b * self.s12 as f64
    }
}

/// How many of the `codes` lie outside `range` (an empty range: all of them).
pub(crate) fn count_outside(range: CodeRange, codes: &[u8]) -> u32 {
    let (lo, span, empty) = (range.lo, range.span, range.empty);
    codes
        .iter()
        .map(|&c| (empty || c.wrapping_sub(lo) > span) as u32)
        .sum()
}

/// The arc codes nearest to the closed range from either side: the highest code below
/// `closed.lo` and the lowest above `closed.hi()` among samples where current flows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct ArcExtremes {
    /// Highest code below the closed range, plus one (0: none).
    below: u8,
    /// Lowest code above the closed range, minus one (255: none).
    above: u8,
}

impl ArcExtremes {
    pub const NONE: ArcExtremes = ArcExtremes {
        below: 0,
        above: 255,
    };

    /// Takes in the samples of `ch1`/`ch2`; `closed` must not be empty.
    pub fn add_span(&mut self, closed: CodeRange, no_flow: CodeRange, ch1: &[u8], ch2: &[u8]) {
        let (clo, chi) = (closed.lo, closed.hi());
        let (lo, span, empty) = (no_flow.lo, no_flow.span, no_flow.empty);
        let (mut below, mut above) = (self.below, self.above);
        for (&a, &b) in ch1.iter().zip(ch2) {
            let f = empty || b.wrapping_sub(lo) > span;
            below = below.max(if f && a < clo { a + 1 } else { 0 });
            above = above.min(if f && a > chi { a - 1 } else { 255 });
        }
        self.below = below;
        self.above = above;
    }

    /// The lowest `|v|` of those codes.
    pub fn min_abs(&self, v: &Linear) -> Option<f32> {
        let b = (self.below > 0).then(|| v.abs_f32(self.below - 1));
        let a = (self.above < 255).then(|| v.abs_f32(self.above + 1));
        match (b, a) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, y) => x.or(y),
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;

    use super::*;
    use crate::capture::{ChannelSettings, Slope};
    use crate::time::Duration;
    use proptest::prelude::*;

    fn lin(range: f32, offset: f32, gain: f32) -> Linear {
        let s = Settings {
            channels: [ChannelSettings {
                range_v: range,
                offset_v: offset,
            }; 2],
            sample_period: Duration::from_micros(1),
            trigger_source: Channel::One,
            trigger_slope: Slope::Rising,
            trigger_level_v: 0.0,
            pretrigger_samples: 0,
        };
        Linear::new(&s, Channel::One, gain)
    }

    proptest! {
        #[test]
        fn code_ranges_are_exactly_the_codes_within_the_limit(
            range in prop_oneof![-40.0f32..-0.001, 0.001f32..40.0],
            offset in -30.0f32..30.0,
            gain in prop_oneof![Just(0.125f32), Just(1.0f32), Just(0.1f32)],
            limit in 0.0f32..200.0,
            strict in any::<bool>(),
        ) {
            let l = lin(range, offset, gain);
            let r = l.range_within(limit, strict);
            for c in 0..=255u8 {
                let v = l.abs_f32(c);
                let want = if strict { v < limit } else { v <= limit };
                prop_assert_eq!(r.contains(c), want, "code {} |v| {} limit {} {:?}", c, v, limit, r);
            }
        }

        #[test]
        fn scans_match_a_plain_search(data in prop::collection::vec(any::<u8>(), 0..200), lo in any::<u8>(), span in any::<u8>(), empty in any::<bool>()) {
            let r = CodeRange { lo, span, empty };
            let want_in = data.iter().position(|&c| r.contains(c)).unwrap_or(data.len());
            let want_out = data.iter().position(|&c| !r.contains(c)).unwrap_or(data.len());
            prop_assert_eq!(find_in(r, &data), want_in);
            prop_assert_eq!(find_not_in(r, &data), want_out);
        }

        #[test]
        fn span_sums_match_per_sample_sums(
            pairs in prop::collection::vec((any::<u8>(), any::<u8>()), 0..300),
            lo in any::<u8>(), span in any::<u8>(), empty in any::<bool>(), clo in any::<u8>(), cspan in any::<u8>(),
        ) {
            let no_flow = CodeRange { lo, span, empty };
            let closed = CodeRange { lo: clo, span: cspan.min(255 - clo), empty: false };
            let (a, b): (std::vec::Vec<u8>, std::vec::Vec<u8>) = pairs.iter().copied().unzip();
            let mut sums = ArcSums::default();
            sums.add_span(no_flow, &a, &b);
            let mut ext = ArcExtremes::NONE;
            ext.add_span(closed, no_flow, &a, &b);
            let mut want = ArcSums::default();
            let (mut below, mut above) = (None::<u8>, None::<u8>);
            for &(x, y) in &pairs {
                if !no_flow.contains(y) {
                    let (cx, cy) = (centred(x) as i64, centred(y) as i64);
                    want.n += 1;
                    want.s1 += cx;
                    want.s2 += cy;
                    want.s12 += cx * cy;
                    if x < closed.lo { below = Some(below.map_or(x, |m| m.max(x))); }
                    if x > closed.hi() { above = Some(above.map_or(x, |m| m.min(x))); }
                }
            }
            prop_assert_eq!(sums, want);
            let l = lin(10.0, 0.3, 0.125);
            let want_min = [below, above].into_iter().flatten().map(|c| l.abs_f32(c)).reduce(f32::min);
            prop_assert_eq!(ext.min_abs(&l), want_min);
        }
    }
}
