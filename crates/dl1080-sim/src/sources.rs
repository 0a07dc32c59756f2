//! Simple analog sources for tests and benchmarks (the rig model provides the real one).
//!
//! # Contract
//! Each source is a pure function of time and reports its quiet spans exactly.

use crate::AnalogSource;
use station_time::Instant;

/// Both inputs constant for ever.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constant(pub [f32; 2]);

impl AnalogSource for Constant {
    fn sample(&self, _t: Instant) -> [f32; 2] {
        self.0
    }
    fn quiet_until(&self, _t: Instant) -> Instant {
        Instant::MAX
    }
}

/// `before` until `at`, `after` from then on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The step time.
    pub at: Instant,
    /// Values before the step.
    pub before: [f32; 2],
    /// Values from the step on.
    pub after: [f32; 2],
}

impl Step {
    /// A step at `at`.
    pub fn new(at: Instant, before: [f32; 2], after: [f32; 2]) -> Self {
        Step { at, before, after }
    }
}

impl AnalogSource for Step {
    fn sample(&self, t: Instant) -> [f32; 2] {
        if t < self.at {
            self.before
        } else {
            self.after
        }
    }
    fn quiet_until(&self, t: Instant) -> Instant {
        if t < self.at {
            self.at
        } else {
            Instant::MAX
        }
    }
}

/// `idle` until `start`, then `f(ns since start)` until `end`, then `idle` again. Quiet outside
/// `[start, end)`.
#[derive(Clone, Copy, Debug)]
pub struct Transient<F> {
    /// Start of the transient.
    pub start: Instant,
    /// End of the transient.
    pub end: Instant,
    /// Values outside the transient.
    pub idle: [f32; 2],
    /// The waveform, as a function of nanoseconds since `start`.
    pub f: F,
}

impl<F: Fn(u64) -> [f32; 2]> AnalogSource for Transient<F> {
    fn sample(&self, t: Instant) -> [f32; 2] {
        if t >= self.start && t < self.end {
            (self.f)((t - self.start).as_nanos())
        } else {
            self.idle
        }
    }
    fn quiet_until(&self, t: Instant) -> Instant {
        if t < self.start {
            self.start
        } else if t < self.end {
            t
        } else {
            Instant::MAX
        }
    }
}

/// A sine on both inputs, never quiet (like an a.c. supply): `amplitude * sin(2 pi f t + phase)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sine {
    /// Peak volts per input.
    pub amplitude: [f32; 2],
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Phase per input, radians.
    pub phase: [f64; 2],
}

impl AnalogSource for Sine {
    fn sample(&self, t: Instant) -> [f32; 2] {
        let w = 2.0 * std::f64::consts::PI * self.frequency_hz * t.as_nanos() as f64 * 1e-9;
        [
            self.amplitude[0] * (w + self.phase[0]).sin() as f32,
            self.amplitude[1] * (w + self.phase[1]).sin() as f32,
        ]
    }
    fn quiet_until(&self, t: Instant) -> Instant {
        t
    }
}
