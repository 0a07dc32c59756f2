//! The contact-status input: the GPIO level as the firmware reads it, and the edges its EXTI
//! interrupt timestamps with the clock.
//!
//! The firmware reads the contact's level whenever a phase needs it, and the contract of
//! `station_core` asks for the level at the read, not debounced: the bounce is what the recorder
//! measures, and the sequencer's own waits (the lift's settling, the make timeout) take care of
//! the rest. [`ContactInput`] is therefore the bare pin. Beside it, the pin's edge interrupt
//! calls [`ContactEdges::on_edge`] with the clock's time: the main loop sleeps until the make
//! instead of polling every millisecond, and the edge's timestamp tells it how late its poll came
//! after the make (the load's on-time runs from the poll that sees the make).
//!
//! ```
//! use station_board::contact::ContactEdges;
//! use station_time::Instant;
//! static EDGES: ContactEdges = ContactEdges::new();
//! EDGES.on_edge(Instant::from_micros(1_250), true); // in the EXTI interrupt
//! let e = EDGES.latest().unwrap();                   // in the main loop
//! assert_eq!((e.at, e.closed, e.count), (Instant::from_micros(1_250), true, 1));
//! ```
//!
//! # Contract
//! - [`ContactEdges::on_edge`] is called from one interrupt only, which the main loop never
//!   preempts; [`ContactEdges::latest`] never returns a torn timestamp (a sequence count around
//!   the two halves, read again when an edge came in between).

use core::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use embedded_hal::digital::{ErrorType, InputPin};
use station_time::Instant;

/// The contact-status input (high = contact closed): the pin as it reads.
#[derive(Debug)]
pub struct ContactInput<P> {
    pin: P,
}

impl<P: InputPin> ContactInput<P> {
    /// The input on `pin` (high = closed: the opto-isolator's output as the rig drives it).
    pub fn new(pin: P) -> Self {
        ContactInput { pin }
    }

    /// The pin back.
    pub fn release(self) -> P {
        self.pin
    }
}

impl<P: InputPin> ErrorType for ContactInput<P> {
    type Error = P::Error;
}

impl<P: InputPin> InputPin for ContactInput<P> {
    fn is_high(&mut self) -> Result<bool, P::Error> {
        self.pin.is_high()
    }
    fn is_low(&mut self) -> Result<bool, P::Error> {
        self.pin.is_low()
    }
}

/// One edge as the interrupt saw it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Edge {
    /// When the interrupt ran (the clock's time in it).
    pub at: Instant,
    /// The level after the edge (`true` = closed).
    pub closed: bool,
    /// Edges since power-on, this one included.
    pub count: u32,
}

/// The edges of the contact input, written by its interrupt and read by the main loop.
#[derive(Debug, Default)]
pub struct ContactEdges {
    seq: AtomicU32,
    lo: AtomicU32,
    hi: AtomicU32,
    closed: AtomicBool,
}

impl ContactEdges {
    /// No edge yet.
    pub const fn new() -> Self {
        ContactEdges {
            seq: AtomicU32::new(0),
            lo: AtomicU32::new(0),
            hi: AtomicU32::new(0),
            closed: AtomicBool::new(false),
        }
    }

    /// The interrupt: an edge at `at`, after which the pin reads `closed`.
    pub fn on_edge(&self, at: Instant, closed: bool) {
        let ns = at.as_nanos();
        self.seq.fetch_add(1, Ordering::AcqRel); // odd: writing
        self.lo.store(ns as u32, Ordering::Release);
        self.hi.store((ns >> 32) as u32, Ordering::Release);
        self.closed.store(closed, Ordering::Release);
        self.seq.fetch_add(1, Ordering::AcqRel); // even: written
    }

    /// Edges so far.
    pub fn count(&self) -> u32 {
        self.seq.load(Ordering::Acquire) / 2
    }

    /// The latest edge (`None` before the first).
    pub fn latest(&self) -> Option<Edge> {
        loop {
            let before = self.seq.load(Ordering::Acquire);
            let lo = self.lo.load(Ordering::Acquire);
            let hi = self.hi.load(Ordering::Acquire);
            let closed = self.closed.load(Ordering::Acquire);
            let after = self.seq.load(Ordering::Acquire);
            if before == after && before.is_multiple_of(2) {
                return (before > 0).then(|| Edge {
                    at: Instant::from_nanos(((hi as u64) << 32) | lo as u64),
                    closed,
                    count: before / 2,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clock::{Clock, Counter32, MonoClock};
    use core::cell::Cell;

    struct Timer(Cell<u64>);
    impl Counter32 for Timer {
        fn count(&self) -> u32 {
            self.0.get() as u32
        }
    }

    #[test]
    fn an_edge_is_stamped_with_the_clock_also_just_after_a_wrap_whose_interrupt_waits() {
        // The EXTI interrupt has the higher priority: it runs while the timer's wrap is pending.
        let clock = MonoClock::new(Timer(Cell::new(0)), 1_000_000);
        let edges = ContactEdges::new();
        assert_eq!(edges.latest(), None);
        clock.timer().0.set((1 << 31) - 1);
        edges.on_edge(clock.now(), true);
        clock.timer().0.set((1 << 31) + 4); // half passed, compare interrupt pending
        edges.on_edge(clock.now(), false);
        assert_eq!(
            edges.latest().unwrap().at.as_nanos(),
            ((1u64 << 31) + 4) * 1_000
        );
        clock.on_half_period();
        clock.timer().0.set((1 << 32) + 2); // wrapped, update interrupt pending
        edges.on_edge(clock.now(), true);
        let e = edges.latest().unwrap();
        assert_eq!(e.at.as_nanos(), ((1u64 << 32) + 2) * 1_000);
        assert_eq!((e.closed, e.count), (true, 3));
        clock.on_half_period();
        assert_eq!(clock.now(), e.at);
        // A timestamp past 2^32 ns keeps its high half.
        edges.on_edge(Instant::from_nanos(0x1_2345_6789_abcd), false);
        assert_eq!(edges.latest().unwrap().at.as_nanos(), 0x1_2345_6789_abcd);
        assert_eq!(edges.count(), 4);
    }

    #[test]
    fn the_input_reads_the_pin_as_it_is() {
        use embedded_hal_mock_free::Pin;
        let mut c = ContactInput::new(Pin(vec![true, true, false]));
        assert!(c.is_high().unwrap());
        assert!(c.is_high().unwrap());
        assert!(c.is_low().unwrap());
    }

    /// A pin that reads a script of levels, one per read.
    mod embedded_hal_mock_free {
        pub struct Pin(pub Vec<bool>);
        impl embedded_hal::digital::ErrorType for Pin {
            type Error = core::convert::Infallible;
        }
        impl embedded_hal::digital::InputPin for Pin {
            fn is_high(&mut self) -> Result<bool, Self::Error> {
                Ok(self.0.remove(0))
            }
            fn is_low(&mut self) -> Result<bool, Self::Error> {
                Ok(!self.0.remove(0))
            }
        }
    }
}
