//! The virtual clock of a simulation: one shared instant that only moves forward.
//!
//! The firmware never reads a clock (it is handed `now`), but the simulated peripherals need the time
//! of each pin change they forward to the rig; they read this clock, which the runner (`station_sim::runner`) sets before
//! every firmware poll.
//!
//! ```
//! use hal_sim::clock::SimClock;
//! use station_time::Instant;
//! let clock = SimClock::new();
//! let seen_by_pins = clock.clone();
//! clock.advance_to(Instant::from_millis(5));
//! assert_eq!(seen_by_pins.now(), Instant::from_millis(5));
//! clock.advance_to(Instant::from_millis(1)); // never backwards
//! assert_eq!(clock.now(), Instant::from_millis(5));
//! ```
//!
//! # Contract
//! Clones share one instant; [`SimClock::advance_to`] ignores earlier times, so the clock is
//! monotonic.

use station_time::Instant;
use std::cell::Cell;
use std::rc::Rc;

/// A shared, monotonic virtual clock.
#[derive(Clone, Debug, Default)]
pub struct SimClock(Rc<Cell<Instant>>);

impl SimClock {
    /// A clock at the epoch.
    pub fn new() -> Self {
        SimClock::default()
    }

    /// The current virtual time.
    pub fn now(&self) -> Instant {
        self.0.get()
    }

    /// Moves the clock to `t` (earlier times are ignored).
    pub fn advance_to(&self, t: Instant) {
        if t > self.0.get() {
            self.0.set(t);
        }
    }
}
