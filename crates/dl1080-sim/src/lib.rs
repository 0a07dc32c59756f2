//! The simulated DL1080 transient recorder (to be written: issue 2).
//!
//! The recorder samples an [`AnalogSource`]: two voltages at its inputs as functions of time. It knows
//! nothing of the physics; the rig model in `hal-sim` implements the trait.

use station_time::Instant;

/// Two analog input voltages as functions of (virtual) time.
///
/// # Contract
/// - [`AnalogSource::sample`] is a pure function of `t` for times at or after the last
///   [`AnalogSource::quiet_until`] query the recorder made (the source may drop history before that).
/// - [`AnalogSource::quiet_until`] returns a time `q >= t` such that both inputs are constant on `[t, q)`
///   (`Instant::MAX` when nothing is scheduled); a recorder waiting for a trigger skips that span.
pub trait AnalogSource {
    /// Volts at inputs 1 and 2 at time `t`.
    fn sample(&self, t: Instant) -> [f32; 2];
    /// The end of the quiet span that starts at `t`.
    fn quiet_until(&self, t: Instant) -> Instant;
}
