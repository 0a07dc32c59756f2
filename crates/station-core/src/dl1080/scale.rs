//! Raw codes to rig quantities: contact volts through the 0.125 divider, load amps from the 0.1 ohm
//! shunt, or the four-wire probe's volts (no divider).
//!
//! ```
//! use station_core::dl1080::scale::RigScaling;
//! use station_core::recorder::{Channel, ChannelSettings, Settings, Slope};
//! use station_core::time::Duration;
//! let s = Settings {
//!     channels: [ChannelSettings { range_v: 20.0, offset_v: 0.0 }; 2],
//!     sample_period: Duration::from_micros(2),
//!     trigger_source: Channel::One,
//!     trigger_slope: Slope::Falling,
//!     trigger_level_v: 0.0,
//!     pretrigger_samples: 0,
//! };
//! let rig = RigScaling::RIG;
//! // Code 192 = +10 V at the input = 80 V at the contacts; on channel 2 = 100 A.
//! assert_eq!(rig.contact_volts(&s, 192), 80.0);
//! assert_eq!(rig.load_amps(&s, 192), 100.0);
//! ```
//!
//! # Contract
//! Pure arithmetic on [`Settings::volts`]; no rounding, no clipping.

use crate::recorder::{Channel, Settings, SAMPLES};

/// The measurement chain between the rig and the recorder inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigScaling {
    /// Channel 1 input volts per contact volt (0.125 divider, or 1 for the four-wire probe).
    pub ch1_divider: f32,
    /// Channel 2 shunt, ohms (input volts per load amp).
    pub shunt_ohm: f32,
}

impl RigScaling {
    /// The rig's normal chain: 0.125 divider on channel 1, 0.1 ohm shunt on channel 2.
    pub const RIG: RigScaling = RigScaling {
        ch1_divider: 0.125,
        shunt_ohm: 0.1,
    };
    /// The resistance circuit: channel 1 is the four-wire contact drop, no divider.
    pub const PROBE: RigScaling = RigScaling {
        ch1_divider: 1.0,
        shunt_ohm: 0.1,
    };

    /// Contact volts for a channel 1 code.
    pub fn contact_volts(&self, s: &Settings, code: u8) -> f32 {
        s.volts(Channel::One, code) / self.ch1_divider
    }
    /// Load amps for a channel 2 code.
    pub fn load_amps(&self, s: &Settings, code: u8) -> f32 {
        s.volts(Channel::Two, code) / self.shunt_ohm
    }
    /// Contact volts per channel 1 LSB.
    pub fn volts_per_lsb(&self, s: &Settings) -> f32 {
        s.volts_per_lsb(Channel::One) / self.ch1_divider
    }
    /// Load amps per channel 2 LSB.
    pub fn amps_per_lsb(&self, s: &Settings) -> f32 {
        s.volts_per_lsb(Channel::Two) / self.shunt_ohm
    }
    /// A whole store of channel `ch` scaled to contact volts (channel 1) or load amps (channel 2).
    pub fn scale_store(
        &self,
        s: &Settings,
        ch: Channel,
        raw: &[u8; SAMPLES],
        out: &mut [f32; SAMPLES],
    ) {
        for (o, &c) in out.iter_mut().zip(raw.iter()) {
            *o = match ch {
                Channel::One => self.contact_volts(s, c),
                Channel::Two => self.load_amps(s, c),
            };
        }
    }
}
