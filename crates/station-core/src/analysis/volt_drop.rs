//! Contact volt drop and resistance from a resistance record (probe position, 24 V battery pulse,
//! thesis 3.5.3/5.4): mean of the second half of the record, R = U / I.

use super::levels::Linear;
use super::{finite_pos, validate_settings, AnalysisConfig, InvalidConfig};
use crate::capture::{Channel, Settings, SAMPLES, ZERO_CODE};
use core::fmt;

/// The result of [`volt_drop`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VoltDrop {
    /// Magnitude of the mean four-wire contact volt drop, volts.
    pub volt_drop_v: f32,
    /// Magnitude of the mean current of the pulse, amps.
    pub current_a: f32,
    /// `volt_drop_v / current_a`, ohms.
    pub resistance_ohm: f32,
}

/// Why [`volt_drop`] gave no result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VoltDropError {
    /// The settings or config cannot be used.
    InvalidConfig(InvalidConfig),
    /// The pulse current is below `min_arc_current_a` (no current to divide by: battery or relay).
    NoCurrent {
        /// The mean current found, amps.
        current_a: f32,
    },
    /// A sample of the averaged half is at the end of the recorder's scale: the mean is not a
    /// measurement.
    Clipped {
        /// The channel that is off scale.
        channel: Channel,
    },
}

impl From<InvalidConfig> for VoltDropError {
    fn from(e: InvalidConfig) -> Self {
        VoltDropError::InvalidConfig(e)
    }
}

impl fmt::Display for VoltDropError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VoltDropError::InvalidConfig(e) => e.fmt(f),
            VoltDropError::NoCurrent { current_a } => {
                write!(f, "no current in the resistance pulse ({current_a} A)")
            }
            VoltDropError::Clipped { channel } => {
                write!(
                    f,
                    "channel {} off scale in the resistance record",
                    channel.number()
                )
            }
        }
    }
}

impl core::error::Error for VoltDropError {}

/// Contact volt drop, current and resistance of one resistance record.
///
/// `ch1` is the four-wire contact drop (scaled by `cfg.chain.probe_gain`, no divider), `ch2` the
/// current through `cfg.chain.shunt_ohm`. The mean of samples `SAMPLES/2..SAMPLES` is taken (the
/// pulse has settled by then); the sums are integer, so noise averages below one recorder step.
///
/// ```
/// use station_core::analysis::{volt_drop, AnalysisConfig};
/// use station_core::capture::{Channel, ChannelSettings, Settings, Slope, SAMPLES};
/// use station_core::time::Duration;
/// let settings = Settings {
///     channels: [
///         ChannelSettings { range_v: 0.01, offset_v: 0.0 }, // +-10 mV
///         ChannelSettings { range_v: 2.0, offset_v: 0.0 },  // +-20 A through 0.1 ohm
///     ],
///     sample_period: Duration::from_micros(20),
///     trigger_source: Channel::Two,
///     trigger_slope: Slope::Rising,
///     trigger_level_v: 0.5,
///     pretrigger_samples: 0,
/// };
/// let ch1 = [128 + 64; SAMPLES]; // 5 mV
/// let ch2 = [128 + 104; SAMPLES]; // 1.625 V = 16.25 A
/// let r = volt_drop(&settings, &ch1, &ch2, &AnalysisConfig::dc()).unwrap();
/// assert!((r.volt_drop_v - 0.005).abs() < 1e-6);
/// assert!((r.current_a - 16.25).abs() < 1e-3);
/// assert!((r.resistance_ohm * 1e3 - 0.3077).abs() < 1e-3);
/// ```
pub fn volt_drop(
    settings: &Settings,
    ch1: &[u8; SAMPLES],
    ch2: &[u8; SAMPLES],
    cfg: &AnalysisConfig,
) -> Result<VoltDrop, VoltDropError> {
    let m = pulse_means(settings, ch1, ch2, cfg)?;
    if let Some(channel) = m.clipped {
        return Err(VoltDropError::Clipped { channel });
    }
    let (u, i) = (m.volt_drop_v as f64, m.current_a as f64);
    if i.is_nan() || i <= cfg.min_arc_current_a as f64 || i == 0.0 {
        return Err(VoltDropError::NoCurrent {
            current_a: i as f32,
        });
    }
    Ok(VoltDrop {
        volt_drop_v: u as f32,
        current_a: i as f32,
        resistance_ohm: (u / i) as f32,
    })
}

/// The means of a resistance record's second half, whether or not a sample is off scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PulseMeans {
    /// Magnitude of the mean volt drop, volts: with a channel-1 sample off scale, a lower bound
    /// of the true mean (an off-scale sample reads at the end of the scale, short of its value).
    pub volt_drop_v: f32,
    /// Magnitude of the mean current, amps.
    pub current_a: f32,
    /// The first channel with a sample at the end of the recorder's scale.
    pub clipped: Option<Channel>,
    /// Highest minus lowest code of the current (channel 2) over the averaged half.
    pub current_spread_codes: u8,
}

impl PulseMeans {
    /// The current is the battery's steady d.c.: its codes spread by at most 4 recorder steps,
    /// or a quarter of their mean distance from zero. A current that swings more is not the
    /// battery pulse (an a.c. load current through the contacts).
    pub fn current_is_steady(&self, settings: &Settings, shunt_ohm: f32) -> bool {
        let step_a = settings.volts_per_lsb(Channel::Two) / shunt_ohm;
        let mean_codes = self.current_a / step_a;
        (self.current_spread_codes as f32) <= (0.25 * mean_codes).max(4.0)
    }
}

/// The means of samples `SAMPLES/2..SAMPLES` of both channels of a resistance record (see
/// [`volt_drop`]), with the first channel that is off scale.
pub fn pulse_means(
    settings: &Settings,
    ch1: &[u8; SAMPLES],
    ch2: &[u8; SAMPLES],
    cfg: &AnalysisConfig,
) -> Result<PulseMeans, VoltDropError> {
    validate_settings(settings)?;
    if !finite_pos(cfg.chain.probe_gain) {
        return Err(InvalidConfig {
            field: "chain.probe_gain",
        }
        .into());
    }
    if !finite_pos(cfg.chain.shunt_ohm) {
        return Err(InvalidConfig {
            field: "chain.shunt_ohm",
        }
        .into());
    }
    if !(cfg.min_arc_current_a.is_finite() && cfg.min_arc_current_a >= 0.0) {
        return Err(InvalidConfig {
            field: "min_arc_current_a",
        }
        .into());
    }
    let half = SAMPLES / 2;
    let mut sums = [0i64; 2];
    let mut clipped = None;
    let mut current_spread_codes = 0;
    for (ch, (store, sum)) in [ch1, ch2].into_iter().zip(sums.iter_mut()).enumerate() {
        let tail = &store[half..];
        // three plain reductions, each vectorised
        let lo = tail.iter().fold(u8::MAX, |m, &c| m.min(c));
        let hi = tail.iter().fold(0u8, |m, &c| m.max(c));
        let total: u32 = tail.iter().map(|&c| c as u32).sum();
        if (lo == 0 || hi == u8::MAX) && clipped.is_none() {
            clipped = Some(if ch == 0 { Channel::One } else { Channel::Two });
        }
        *sum = total as i64 - ZERO_CODE as i64 * tail.len() as i64;
        current_spread_codes = hi - lo;
    }
    let n = (SAMPLES - half) as u32;
    let u = libm::fabs(
        Linear::new(settings, Channel::One, cfg.chain.probe_gain).mean_value(sums[0], n),
    );
    let i =
        libm::fabs(Linear::new(settings, Channel::Two, cfg.chain.shunt_ohm).mean_value(sums[1], n));
    Ok(PulseMeans {
        volt_drop_v: u as f32,
        current_a: i as f32,
        clipped,
        current_spread_codes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capture::{ChannelSettings, Slope};
    use crate::time::Duration;

    fn settings() -> Settings {
        Settings {
            channels: [
                ChannelSettings {
                    range_v: 0.02,
                    offset_v: 0.0,
                },
                ChannelSettings {
                    range_v: 5.0,
                    offset_v: 0.0,
                },
            ],
            sample_period: Duration::from_micros(20),
            trigger_source: Channel::Two,
            trigger_slope: Slope::Rising,
            trigger_level_v: 0.2,
            pretrigger_samples: 0,
        }
    }

    #[test]
    fn a_battery_pulse_is_steady_and_a_mains_current_is_not() {
        let s = settings();
        let cfg = AnalysisConfig::dc();
        let ch1 = [128 + 40; SAMPLES];
        let dc = [128 + 42; SAMPLES]; // 1.64 V: 16.4 A through 0.1 ohm
        let m = pulse_means(&s, &ch1, &dc, &cfg).unwrap();
        assert!(m.current_is_steady(&s, cfg.chain.shunt_ohm));
        assert_eq!(m.clipped, None);
        // 16 A r.m.s. at 50 Hz sampled every 20 us: +-58 codes around zero
        let mut ac = [0u8; SAMPLES];
        for (k, c) in ac.iter_mut().enumerate() {
            let phase = k as f64 * 20e-6 * 50.0 * core::f64::consts::TAU;
            *c = (128.0 + 58.0 * libm::sin(phase)).round() as u8;
        }
        let m = pulse_means(&s, &ch1, &ac, &cfg).unwrap();
        assert!(!m.current_is_steady(&s, cfg.chain.shunt_ohm), "{m:?}");
    }
}
