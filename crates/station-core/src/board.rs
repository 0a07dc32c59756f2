//! The station's I/O bundle: [`Io`] holds everything a board provides: the guarded output lines
//! ([`crate::safety::Outputs`]), the contact-status input, the transient recorder (the DL1080 over
//! GP-IB, through [`crate::capture::Recorder`]), the static force sensor and the record sink. A
//! campaign ([`crate::campaign::Campaign`]) borrows it on every `poll`, so the board code keeps
//! ownership and can reach its peripherals between polls. [`Board`] names such a bundle in one
//! bound.

use crate::capture::Recorder;
use crate::hal;
use crate::safety::Outputs;
use embedded_hal::digital::{InputPin, OutputPin};

/// Everything a board provides to the experiments.
#[derive(Debug)]
pub struct Io<S, L, C, P, K, R, F, W> {
    /// The guarded output lines.
    pub outputs: Outputs<S, L, C, P>,
    /// The contact-status input (high = contact closed).
    pub contact: K,
    /// The transient recorder.
    pub recorder: R,
    /// The static force sensor.
    pub force: F,
    /// Where framed records go.
    pub sink: W,
}

/// An [`Io`] whose parts implement what the firmware drives: pins, recorder, force sensor, sink.
///
/// Implemented for every such `Io` (and nothing else), so generic firmware code can take one
/// `B: Board` instead of spelling out the eight bounds; [`Board::io`] gives the bundle back.
pub trait Board {
    /// The solenoid line.
    type S: OutputPin;
    /// The load relay line.
    type L: OutputPin;
    /// The change-over relay line.
    type C: OutputPin;
    /// The probe relay line.
    type P: OutputPin;
    /// The contact-status input.
    type K: InputPin;
    /// The transient recorder.
    type R: Recorder;
    /// The static force sensor.
    type F: hal::ForceSensor;
    /// The record sink.
    type W: hal::RecordSink;
    /// The bundle.
    fn io(&mut self) -> &mut BoardIo<Self>;
}

/// The [`Io`] type of a [`Board`].
pub type BoardIo<B> = Io<
    <B as Board>::S,
    <B as Board>::L,
    <B as Board>::C,
    <B as Board>::P,
    <B as Board>::K,
    <B as Board>::R,
    <B as Board>::F,
    <B as Board>::W,
>;

impl<S, L, C, P, K, R, F, W> Board for Io<S, L, C, P, K, R, F, W>
where
    S: OutputPin,
    L: OutputPin,
    C: OutputPin,
    P: OutputPin,
    K: InputPin,
    R: Recorder,
    F: hal::ForceSensor,
    W: hal::RecordSink,
{
    type S = S;
    type L = L;
    type C = C;
    type P = P;
    type K = K;
    type R = R;
    type F = F;
    type W = W;
    fn io(&mut self) -> &mut Self {
        self
    }
}
