//! The transient recorder as the firmware sees it: settings, arming, capture, readout.
//!
//! [`Recorder`] is implemented by the DL1080 driver ([`crate::dl1080::Dl1080`]) over a GP-IB controller,
//! and by mocks in tests. The firmware's experiment state machines are generic over it, so the cycle
//! sequencing can be tested without a bus.
//!
//! # Contract
//! - All methods are non-blocking (`nb`): call again with a later `now` until `Ok` or an error; a call
//!   with a different method while one is pending abandons the pending one.
//! - [`Recorder::read_channel`] fills all [`SAMPLES`] raw 8-bit codes of one channel's store
//!   (128 = 0 V at the recorder input); [`Settings::volts`] scales a code to volts at the input.
//! - A recorder that does not answer within its timeout gives an error of kind
//!   [`RecorderErrorKind::NoResponse`].

use crate::time::{Duration, Instant};
use core::fmt;
use serde::{Deserialize, Serialize};

/// Samples per channel store.
pub const SAMPLES: usize = 4096;

/// Mid-scale code: 0 V at the recorder input.
pub const ZERO_CODE: u8 = 128;

/// The two channel stores of one record (channel 1, channel 2), as read back from the recorder.
pub type Stores = [[u8; SAMPLES]; 2];

/// One of the two input channels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Channel {
    /// Channel 1: in this rig the contact voltage through the 0.125 divider.
    One,
    /// Channel 2: in this rig the load current as the drop across the 0.1 ohm shunt.
    Two,
}

impl Channel {
    /// 1 or 2.
    pub const fn number(self) -> u8 {
        match self {
            Channel::One => 1,
            Channel::Two => 2,
        }
    }
    /// Index 0 or 1.
    pub const fn index(self) -> usize {
        match self {
            Channel::One => 0,
            Channel::Two => 1,
        }
    }
}

/// Trigger slope.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Slope {
    /// Trigger when the signal rises through the level.
    Rising,
    /// Trigger when the signal falls through the level.
    Falling,
}

/// One channel's input settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChannelSettings {
    /// Full-scale half span in volts: codes 0..=255 cover `-range_v..+range_v` around the offset.
    pub range_v: f32,
    /// Input offset in volts: the input voltage shown at mid-scale (code 128).
    pub offset_v: f32,
}

/// A complete front-panel settings profile (what the thesis kept as 8 text lines per profile).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Per-channel input settings, index 0 = channel 1.
    pub channels: [ChannelSettings; 2],
    /// Sample period (1-2-5 steps from 50 ns up).
    pub sample_period: Duration,
    /// The channel that triggers the capture.
    pub trigger_source: Channel,
    /// Trigger slope.
    pub trigger_slope: Slope,
    /// Trigger level in volts at the recorder input.
    pub trigger_level_v: f32,
    /// Samples kept before the trigger point (0..SAMPLES).
    pub pretrigger_samples: u16,
}

impl Settings {
    /// Volts at the recorder input for a raw code of channel `ch`.
    pub fn volts(&self, ch: Channel, code: u8) -> f32 {
        let c = &self.channels[ch.index()];
        c.offset_v + (code as f32 - ZERO_CODE as f32) * c.range_v / 128.0
    }
    /// Volts per least significant bit of channel `ch`.
    pub fn volts_per_lsb(&self, ch: Channel) -> f32 {
        self.channels[ch.index()].range_v / 128.0
    }
    /// Time of sample `index` relative to the trigger point.
    pub fn sample_offset_ns(&self, index: usize) -> i64 {
        (index as i64 - self.pretrigger_samples as i64) * self.sample_period.as_nanos() as i64
    }
}

/// Generic recorder error kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum RecorderErrorKind {
    /// The recorder did not answer (bus timeout, no listener).
    NoResponse,
    /// It answered with something that is not what the protocol says.
    Protocol,
    /// It reported an error status (bad command or setting).
    Device,
    /// A transfer failed on the bus (a transient GP-IB error: the method may be tried again).
    Bus,
    /// Anything else.
    Other,
}

impl fmt::Display for RecorderErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            RecorderErrorKind::NoResponse => "transient recorder does not answer",
            RecorderErrorKind::Protocol => "transient recorder answered out of protocol",
            RecorderErrorKind::Device => "transient recorder reported an error",
            RecorderErrorKind::Bus => "GP-IB bus error",
            RecorderErrorKind::Other => "transient recorder error",
        })
    }
}

/// An error of a [`Recorder`].
pub trait RecorderError: fmt::Debug {
    /// The generic kind.
    fn kind(&self) -> RecorderErrorKind;
}

impl RecorderError for RecorderErrorKind {
    fn kind(&self) -> RecorderErrorKind {
        *self
    }
}

/// A dual-channel transient recorder.
pub trait Recorder {
    /// Error type.
    type Error: RecorderError;

    /// Loads a settings profile.
    fn load_settings(&mut self, now: Instant, settings: &Settings) -> nb::Result<(), Self::Error>;
    /// Arms for one capture with the loaded settings.
    fn arm(&mut self, now: Instant) -> nb::Result<(), Self::Error>;
    /// `Ok(true)` once the armed capture is complete, `Ok(false)` while still waiting for the trigger
    /// or post-trigger samples (a cheap query, not a `WouldBlock` wait, so the caller can time out).
    fn capture_complete(&mut self, now: Instant) -> nb::Result<bool, Self::Error>;
    /// Reads one channel's whole store of raw codes.
    fn read_channel(
        &mut self,
        now: Instant,
        ch: Channel,
        buf: &mut [u8; SAMPLES],
    ) -> nb::Result<(), Self::Error>;
    /// The present input codes of both channels (one sample each, taken now, with the loaded
    /// settings): what the firmware checks the circuit across the contacts with before a make.
    fn levels(&mut self, now: Instant) -> nb::Result<[u8; 2], Self::Error>;
    /// When a pending operation may next make progress (a hint for `poll_at`).
    fn ready_at(&self) -> Option<Instant> {
        None
    }
}

impl<T: Recorder + ?Sized> Recorder for &mut T {
    type Error = T::Error;
    fn load_settings(&mut self, now: Instant, settings: &Settings) -> nb::Result<(), Self::Error> {
        T::load_settings(self, now, settings)
    }
    fn arm(&mut self, now: Instant) -> nb::Result<(), Self::Error> {
        T::arm(self, now)
    }
    fn capture_complete(&mut self, now: Instant) -> nb::Result<bool, Self::Error> {
        T::capture_complete(self, now)
    }
    fn read_channel(
        &mut self,
        now: Instant,
        ch: Channel,
        buf: &mut [u8; SAMPLES],
    ) -> nb::Result<(), Self::Error> {
        T::read_channel(self, now, ch, buf)
    }
    fn levels(&mut self, now: Instant) -> nb::Result<[u8; 2], Self::Error> {
        T::levels(self, now)
    }
    fn ready_at(&self) -> Option<Instant> {
        T::ready_at(self)
    }
}
