//! The DL1080 settings profile as its 8 fixed-format text lines (no_std, no alloc).
//!
//! [`encode`] turns a [`Settings`] into the lines the recorder loads; [`decode`] reads a
//! [`Settings`] back out of the lines the recorder reports (`SET?`), from the same fixed columns the
//! 1986 program used: channel A's zero code at columns 41-43, A's range at 46-47 and B's range at
//! 54-55 of line 2; B's zero at 5-7, the period exponent at 39 and mantissa at 44-47 of line 3. The
//! full layout is in `docs/dl1080.md`.
//!
//! ```
//! use station_core::dl1080::profile::{decode, encode, Options};
//! use station_core::capture::{Channel, ChannelSettings, Settings, Slope};
//! use station_core::time::Duration;
//! let s = Settings {
//!     channels: [
//!         ChannelSettings { range_v: 20.0, offset_v: 0.0 },
//!         ChannelSettings { range_v: 5.0, offset_v: 0.0 },
//!     ],
//!     sample_period: Duration::from_micros(2),
//!     trigger_source: Channel::One,
//!     trigger_slope: Slope::Falling,
//!     trigger_level_v: 10.0,
//!     pretrigger_samples: 256,
//! };
//! let lines = encode(&s, &Options::default()).unwrap();
//! assert_eq!(&lines[1][40..43], b"128");
//! assert_eq!(&lines[1][45..47], b"10");
//! assert_eq!(decode(lines.iter().map(|l| &l[..])).unwrap(), s);
//! ```
//!
//! # Contract
//! - [`encode`] refuses settings the recorder cannot hold exactly: a range not in [`RANGES_V`], an
//!   offset that is not a whole number of LSBs within the codes, a period that is not a 1-2-5 step
//!   from 50 ns to 1 s, a pre-trigger of 4096 or more. The trigger level is rounded to the nearest
//!   code and must lie within the trigger channel's span. [`quantise`] gives the nearest settings
//!   that [`encode`] accepts.
//! - [`decode`] never panics on any bytes; it checks the fields it reads.

use crate::capture::{Channel, ChannelSettings, Settings, Slope, SAMPLES, ZERO_CODE};
use crate::time::Duration;
use core::fmt;

/// Width of a settings line (without line end).
pub const LINE_LEN: usize = 64;

/// One settings line (no line end, no trailing blanks).
pub type Line = heapless::Vec<u8, LINE_LEN>;

/// The recorder's input ranges (full-scale half span, volts) by range index: codes 0..=255 cover
/// `-range..+range` around the channel's zero. The one table of them: the simulated recorder
/// (`dl1080-sim`) and the host use it too.
pub const RANGES_V: [f32; 11] = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0];

/// Fastest and slowest sample periods, ns.
pub const PERIOD_RANGE_NS: (u64, u64) = (50, 1_000_000_000);

/// Why settings cannot be encoded or decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SettingsError {
    /// The range of this channel is not one of [`RANGES_V`].
    Range(Channel),
    /// The offset of this channel is not a whole number of LSBs within the codes.
    Offset(Channel),
    /// The sample period is not a 1-2-5 step between 50 ns and 1 s.
    Period,
    /// The trigger level lies outside the trigger channel's span.
    TriggerLevel,
    /// Pre-trigger of 4096 samples or more.
    Pretrigger,
    /// A line (1-8) does not have the fixed format, or is missing.
    Malformed(u8),
}

impl fmt::Display for SettingsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SettingsError::Range(c) => {
                write!(f, "channel {} range is not a DL1080 range", c.number())
            }
            SettingsError::Offset(c) => {
                write!(
                    f,
                    "channel {} offset is not a whole number of LSBs in range",
                    c.number()
                )
            }
            SettingsError::Period => f.write_str("sample period is not a 1-2-5 step in 50 ns..1 s"),
            SettingsError::TriggerLevel => f.write_str("trigger level outside the channel's span"),
            SettingsError::Pretrigger => f.write_str("pre-trigger must be below 4096 samples"),
            SettingsError::Malformed(l) => write!(f, "settings line {l} is malformed"),
        }
    }
}

impl core::error::Error for SettingsError {}

/// Fields of the profile that [`Settings`] does not carry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    /// Default readout format number (10, 20 or 30) on line 6.
    pub format: u8,
    /// Default decimation on line 6 (1..=4096).
    pub every: u16,
    /// SRQ enable mask on line 7 (default 0x09: capture complete and error).
    pub srq_mask: u8,
    /// The address shown on line 7 (the recorder ignores it on load).
    pub address: u8,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            format: 30,
            every: 1,
            srq_mask: 0x09,
            address: 16,
        }
    }
}

fn round(x: f32) -> f32 {
    if x >= 0.0 {
        (x + 0.5) as i64 as f32
    } else {
        -((-x + 0.5) as i64 as f32)
    }
}

fn range_index(range_v: f32) -> Option<usize> {
    RANGES_V
        .iter()
        .position(|&r| (r - range_v).abs() <= r * 1e-4)
}

/// The zero code of a channel (128 + offset in LSBs).
fn zero_code(c: &ChannelSettings) -> Option<u8> {
    let lsb = c.range_v / 128.0;
    let x = ZERO_CODE as f32 + c.offset_v / lsb;
    let r = round(x);
    ((x - r).abs() <= 0.01 && (0.0..=255.0).contains(&r)).then_some(r as u8)
}

fn period_ok(ns: u64) -> bool {
    if ns < PERIOD_RANGE_NS.0 || ns > PERIOD_RANGE_NS.1 {
        return false;
    }
    let mut m = ns;
    while m.is_multiple_of(10) {
        m /= 10;
    }
    matches!(m, 1 | 2 | 5)
}

/// Canonical exponent and mantissa (10, 20 or 50) of a valid period.
fn period_fields(ns: u64) -> (u8, u16) {
    let mut exp = 0u8;
    let mut v = ns;
    while v > 50 && v.is_multiple_of(10) {
        v /= 10;
        exp += 1;
    }
    (exp, v as u16)
}

fn trigger_code(s: &Settings) -> Option<u8> {
    let c = &s.channels[s.trigger_source.index()];
    let x = ZERO_CODE as f32 + (s.trigger_level_v - c.offset_v) / (c.range_v / 128.0);
    let r = round(x);
    (-0.5..=255.5)
        .contains(&x)
        .then_some(r.clamp(0.0, 255.0) as u8)
}

fn put(line: &mut [u8; LINE_LEN], col: usize, text: &[u8]) {
    line[col - 1..col - 1 + text.len()].copy_from_slice(text);
}

fn put_num(line: &mut [u8; LINE_LEN], col: usize, width: usize, mut v: u32) {
    for i in (0..width).rev() {
        line[col - 1 + i] = b'0' + (v % 10) as u8;
        v /= 10;
    }
}

fn finish(line: &[u8; LINE_LEN]) -> Line {
    let end = line.iter().rposition(|&b| b != b' ').map_or(0, |p| p + 1);
    Line::from_slice(&line[..end]).unwrap_or_default()
}

/// The 8 settings lines for `s`.
pub fn encode(s: &Settings, o: &Options) -> Result<[Line; 8], SettingsError> {
    let mut out: [Line; 8] = Default::default();
    encode_into(s, o, &mut out)?;
    Ok(out)
}

/// [`encode`] into `out` (written only when `s` encodes): the lines are built in place, not
/// returned by value (a board's stack holds one set of them, not three).
pub fn encode_into(s: &Settings, o: &Options, out: &mut [Line; 8]) -> Result<(), SettingsError> {
    let ra = range_index(s.channels[0].range_v).ok_or(SettingsError::Range(Channel::One))?;
    let rb = range_index(s.channels[1].range_v).ok_or(SettingsError::Range(Channel::Two))?;
    let za = zero_code(&s.channels[0]).ok_or(SettingsError::Offset(Channel::One))?;
    let zb = zero_code(&s.channels[1]).ok_or(SettingsError::Offset(Channel::Two))?;
    let ns = s.sample_period.as_nanos();
    if !period_ok(ns) {
        return Err(SettingsError::Period);
    }
    let (exp, val) = period_fields(ns);
    let level = trigger_code(s).ok_or(SettingsError::TriggerLevel)?;
    if s.pretrigger_samples as usize >= SAMPLES {
        return Err(SettingsError::Pretrigger);
    }
    let b = [b' '; LINE_LEN];
    let mut l = [b; 8];
    put(&mut l[0], 1, b"1 DL1080 TRANSIENT RECORDER");
    put(&mut l[0], 31, b"2 X 4096 X 8 BIT");
    put(&mut l[0], 50, b"REV 1.0");
    put(&mut l[1], 1, b"2 INPUT A CPL D  INPUT B CPL D  ZERO A");
    put_num(&mut l[1], 41, 3, za as u32);
    put(&mut l[1], 45, b"R");
    put_num(&mut l[1], 46, 2, ra as u32);
    put(&mut l[1], 50, b"B R");
    put_num(&mut l[1], 54, 2, rb as u32);
    put(&mut l[2], 1, b"3 B");
    put_num(&mut l[2], 5, 3, zb as u32);
    put(&mut l[2], 9, b"ZERO B  SAMPLE PERIOD EXP");
    put_num(&mut l[2], 39, 1, exp as u32);
    put(&mut l[2], 41, b"V");
    put_num(&mut l[2], 44, 4, val as u32);
    put(&mut l[2], 49, b"NS X 10^EXP");
    put(&mut l[3], 1, b"4 TRIG SRC");
    put(
        &mut l[3],
        14,
        if s.trigger_source == Channel::One {
            b"A"
        } else {
            b"B"
        },
    );
    put(&mut l[3], 16, b"SLOPE");
    put(
        &mut l[3],
        22,
        if s.trigger_slope == Slope::Rising {
            b"+"
        } else {
            b"-"
        },
    );
    put(&mut l[3], 24, b"LEVEL");
    put_num(&mut l[3], 30, 3, level as u32);
    put(&mut l[3], 34, b"PRETRIG");
    put_num(&mut l[3], 43, 4, s.pretrigger_samples as u32);
    put(&mut l[4], 1, b"5 RECORD LENGTH 4096 MODE SGL");
    put(&mut l[5], 1, b"6 OUTPUT FORMAT F");
    put_num(&mut l[5], 18, 2, o.format.min(99) as u32);
    put(&mut l[5], 21, b"EVERY");
    put_num(&mut l[5], 27, 4, o.every.min(9999) as u32);
    put(&mut l[6], 1, b"7 SRQ MASK");
    put_num(&mut l[6], 12, 3, o.srq_mask as u32);
    put(&mut l[6], 16, b"ADDRESS");
    put_num(&mut l[6], 24, 2, o.address.min(99) as u32);
    put(&mut l[7], 1, b"8 END OF SETTINGS");
    for (line, text) in out.iter_mut().zip(&l) {
        *line = finish(text);
    }
    Ok(())
}

/// Digits at 1-based columns `from..=to` (leading blanks allowed).
fn field(line: &[u8], from: usize, to: usize) -> Option<u32> {
    let f = line.get(from - 1..to)?;
    let mut v = 0u32;
    let mut any = false;
    for &c in f.iter().skip_while(|&&c| c == b' ') {
        if !c.is_ascii_digit() {
            return None;
        }
        v = v * 10 + (c - b'0') as u32;
        any = true;
    }
    any.then_some(v)
}

fn channel_from(range: u32, zero: u32, ch: Channel) -> Result<ChannelSettings, SettingsError> {
    let bad = SettingsError::Malformed(if ch == Channel::One { 2 } else { 3 });
    let range_v = *RANGES_V.get(range as usize).ok_or(bad)?;
    if zero > 255 {
        return Err(bad);
    }
    Ok(ChannelSettings {
        range_v,
        offset_v: (zero as f32 - ZERO_CODE as f32) * range_v / 128.0,
    })
}

/// Settings from the recorder's 8 lines (line ends and trailing blanks allowed).
pub fn decode<'a>(lines: impl IntoIterator<Item = &'a [u8]>) -> Result<Settings, SettingsError> {
    let mut got: [&[u8]; 8] = [&[]; 8];
    let mut n = 0;
    for l in lines {
        let mut l = l;
        while let [rest @ .., b'\n' | b'\r' | b' '] = l {
            l = rest;
        }
        if n >= 8 || l.first() != Some(&(b'1' + n as u8)) {
            return Err(SettingsError::Malformed((n as u8 + 1).min(8)));
        }
        got[n] = l;
        n += 1;
    }
    if n < 8 {
        return Err(SettingsError::Malformed(n as u8 + 1));
    }
    let m = SettingsError::Malformed;
    if got[0].get(..8) != Some(&b"1 DL1080"[..]) {
        return Err(m(1));
    }
    let (l2, l3, l4) = (got[1], got[2], got[3]);
    let za = field(l2, 41, 43).ok_or(m(2))?;
    let ra = field(l2, 46, 47).ok_or(m(2))?;
    let rb = field(l2, 54, 55).ok_or(m(2))?;
    let zb = field(l3, 5, 7).ok_or(m(3))?;
    let exp = field(l3, 39, 39).ok_or(m(3))?;
    let val = field(l3, 44, 47).ok_or(m(3))?;
    let channels = [
        channel_from(ra, za, Channel::One)?,
        channel_from(rb, zb, Channel::Two)?,
    ];
    let ns = (val as u64).checked_mul(10u64.pow(exp)).ok_or(m(3))?;
    if !period_ok(ns) {
        return Err(m(3));
    }
    let trigger_source = match l4.get(13) {
        Some(b'A') => Channel::One,
        Some(b'B') => Channel::Two,
        _ => return Err(m(4)),
    };
    let trigger_slope = match l4.get(21) {
        Some(b'+') => Slope::Rising,
        Some(b'-') => Slope::Falling,
        _ => return Err(m(4)),
    };
    let level = field(l4, 30, 32).filter(|&v| v <= 255).ok_or(m(4))?;
    let pre = field(l4, 43, 46)
        .filter(|&v| (v as usize) < SAMPLES)
        .ok_or(m(4))?;
    let tc = &channels[trigger_source.index()];
    Ok(Settings {
        channels,
        sample_period: Duration::from_nanos(ns),
        trigger_source,
        trigger_slope,
        trigger_level_v: tc.offset_v + (level as f32 - ZERO_CODE as f32) * tc.range_v / 128.0,
        pretrigger_samples: pre as u16,
    })
}

/// The nearest settings the recorder holds exactly: each range rounded up to the next DL1080
/// range (capped at 20 V), each offset to the nearest LSB within the codes, the period to the
/// nearest 1-2-5 step (in ratio), the trigger level to the nearest code, the pre-trigger capped at
/// 4095.
pub fn quantise(s: &Settings) -> Settings {
    let mut out = *s;
    for c in out.channels.iter_mut() {
        let r = RANGES_V
            .iter()
            .copied()
            .find(|&r| r >= c.range_v * (1.0 - 1e-4))
            .unwrap_or(RANGES_V[RANGES_V.len() - 1]);
        let lsb = r / 128.0;
        let code = round(ZERO_CODE as f32 + c.offset_v / lsb).clamp(0.0, 255.0);
        *c = ChannelSettings {
            range_v: r,
            offset_v: (code - ZERO_CODE as f32) * lsb,
        };
    }
    let ns = s
        .sample_period
        .as_nanos()
        .clamp(PERIOD_RANGE_NS.0, PERIOD_RANGE_NS.1);
    let mut best = PERIOD_RANGE_NS.0;
    let mut decade = 10u64;
    while decade <= PERIOD_RANGE_NS.1 {
        for m in [1u64, 2, 5] {
            let p = m * decade;
            if period_ok(p) {
                let ratio = |a: u64, b: u64| {
                    if a > b {
                        a as f64 / b as f64
                    } else {
                        b as f64 / a as f64
                    }
                };
                if ratio(p, ns) < ratio(best, ns) {
                    best = p;
                }
            }
        }
        decade *= 10;
    }
    out.sample_period = Duration::from_nanos(best);
    out.pretrigger_samples = out.pretrigger_samples.min(SAMPLES as u16 - 1);
    let c = out.channels[out.trigger_source.index()];
    let lsb = c.range_v / 128.0;
    let code = round(ZERO_CODE as f32 + (out.trigger_level_v - c.offset_v) / lsb).clamp(0.0, 255.0);
    out.trigger_level_v = c.offset_v + (code - ZERO_CODE as f32) * lsb;
    out
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    fn settings() -> Settings {
        Settings {
            channels: [
                ChannelSettings {
                    range_v: 20.0,
                    offset_v: 20.0 * 8.0 / 128.0,
                },
                ChannelSettings {
                    range_v: 0.05,
                    offset_v: -0.05 * 3.0 / 128.0,
                },
            ],
            sample_period: Duration::from_nanos(500),
            trigger_source: Channel::Two,
            trigger_slope: Slope::Rising,
            trigger_level_v: 0.01,
            pretrigger_samples: 4095,
        }
    }

    #[test]
    fn encode_decode_round_trip() {
        let s = settings();
        let lines = encode(&s, &Options::default()).unwrap();
        assert_eq!(&lines[1][40..43], b"136");
        assert_eq!(&lines[2][4..7], b"125");
        assert_eq!(&lines[2][43..47], b"0050");
        assert_eq!(lines[2][38], b'1');
        let d = decode(lines.iter().map(|l| &l[..])).unwrap();
        assert_eq!(d.channels, s.channels);
        assert_eq!(d.sample_period, s.sample_period);
        assert_eq!(d.pretrigger_samples, 4095);
        // The level is rounded to a code: within half an LSB.
        assert!((d.trigger_level_v - s.trigger_level_v).abs() <= 0.05 / 256.0 + 1e-7);
    }

    #[test]
    fn encode_refuses_what_the_recorder_cannot_hold() {
        let mut s = settings();
        s.channels[0].range_v = 16.0;
        assert_eq!(
            encode(&s, &Options::default()),
            Err(SettingsError::Range(Channel::One))
        );
        let mut s = settings();
        s.channels[1].offset_v = 0.0001;
        assert_eq!(
            encode(&s, &Options::default()),
            Err(SettingsError::Offset(Channel::Two))
        );
        let mut s = settings();
        s.sample_period = Duration::from_nanos(300);
        assert_eq!(encode(&s, &Options::default()), Err(SettingsError::Period));
        let mut s = settings();
        s.trigger_level_v = 1.0;
        assert_eq!(
            encode(&s, &Options::default()),
            Err(SettingsError::TriggerLevel)
        );
        let mut s = settings();
        s.pretrigger_samples = 4096;
        assert_eq!(
            encode(&s, &Options::default()),
            Err(SettingsError::Pretrigger)
        );
    }

    #[test]
    fn quantise_gives_encodable_settings() {
        let mut s = settings();
        s.channels[0].range_v = 16.0;
        s.channels[1].offset_v = 0.0001;
        s.sample_period = Duration::from_nanos(300);
        s.trigger_level_v = 1.0;
        let q = quantise(&s);
        assert_eq!(q.channels[0].range_v, 20.0);
        assert_eq!(q.sample_period, Duration::from_nanos(200));
        assert!(encode(&q, &Options::default()).is_ok());
    }

    #[test]
    fn decode_rejects_damaged_lines() {
        let lines = encode(&settings(), &Options::default()).unwrap();
        let mut v: [&[u8]; 8] = core::array::from_fn(|i| &lines[i][..]);
        v[2] = b"3 B 1x5";
        assert_eq!(decode(v), Err(SettingsError::Malformed(3)));
        assert_eq!(
            decode(lines[..7].iter().map(|l| &l[..])),
            Err(SettingsError::Malformed(8))
        );
        v.swap(0, 1);
        assert_eq!(decode(v), Err(SettingsError::Malformed(1)));
    }

    proptest::proptest! {
        #[test]
        fn decode_never_panics(
            lines in proptest::collection::vec(proptest::collection::vec(proptest::prelude::any::<u8>(), 0..70), 0..10),
            tags in proptest::prelude::any::<bool>(),
        ) {
            // With `tags`, give the lines their expected line numbers so the field checks are reached.
            let lines: std::vec::Vec<std::vec::Vec<u8>> = lines
                .into_iter()
                .enumerate()
                .map(|(i, mut l)| {
                    if tags && l.len() >= 2 {
                        l[0] = b'1' + i as u8;
                        l[1] = b' ';
                    }
                    l
                })
                .collect();
            let _ = decode(lines.iter().map(|l| &l[..]));
        }

        #[test]
        fn quantise_is_always_encodable(
            r in 0.001f32..30.0, off in -40.0f32..40.0, ns in 1u64..3_000_000_000, lvl in -50.0f32..50.0,
            pre in 0u16..=u16::MAX,
        ) {
            let c = ChannelSettings { range_v: r, offset_v: off };
            let s = Settings {
                channels: [c, c],
                sample_period: Duration::from_nanos(ns),
                trigger_source: Channel::One,
                trigger_slope: Slope::Rising,
                trigger_level_v: lvl,
                pretrigger_samples: pre,
            };
            proptest::prop_assert!(encode(&quantise(&s), &Options::default()).is_ok());
        }
    }
}
