//! The board's clock: a 64-bit monotonic [`Instant`] from a free-running 32-bit timer and a count
//! of its half periods.
//!
//! The timer counts up from 0 to `u32::MAX` and wraps. Its interrupt runs at every wrap (the
//! update event) and when the count passes `0x8000_0000` (a compare channel); each run calls
//! [`MonoClock::on_half_period`]. The clock reads the half-period count, then the timer, and
//! combines them so that a read is right even when the interrupt for the latest half period has
//! not run yet: an even count of half periods expects the counter in the lower half, an odd one in
//! the upper half, and a counter in the other half than expected means the pending event
//! (the scheme of embassy's STM32 time driver).
//!
//! ```
//! use core::cell::Cell;
//! use station_board::clock::{Clock, Counter32, MonoClock};
//! struct Timer(Cell<u32>);
//! impl Counter32 for Timer {
//!     fn count(&self) -> u32 { self.0.get() }
//! }
//! let clock = MonoClock::new(Timer(Cell::new(0)), 1_000_000); // 1 MHz: 1 us a tick
//! clock.timer().0.set(0x8000_0005); // past the half; its interrupt not yet run
//! assert_eq!(clock.ticks(), 0x8000_0005);
//! clock.on_half_period();
//! clock.timer().0.set(3); // wrapped; the wrap's interrupt not yet run
//! assert_eq!(clock.ticks(), (1 << 32) + 3);
//! clock.on_half_period();
//! assert_eq!(clock.ticks(), (1 << 32) + 3);
//! assert_eq!(clock.now().as_nanos(), ((1u64 << 32) + 3) * 1_000);
//! ```
//!
//! # Contract
//! - The interrupt runs within half a timer period of each event (35 minutes at 1 MHz); then
//!   [`MonoClock::ticks`] is exact and monotonic, from any context, interrupts included.
//! - [`MonoClock::now`] is `ticks * 1e9 / hz` rounded down, in nanoseconds: exact at any rate
//!   that divides 1 GHz.
//! - No `unsafe`, no locks: the count is an `AtomicU32` (Cortex-M3 and up).

use core::sync::atomic::{compiler_fence, AtomicU32, Ordering};
use station_time::Instant;

/// A free-running 32-bit up-counter (a timer's `CNT`).
pub trait Counter32 {
    /// The count now.
    fn count(&self) -> u32;
}

impl<T: Counter32 + ?Sized> Counter32 for &T {
    fn count(&self) -> u32 {
        T::count(self)
    }
}

/// What reads the time: the board's clock, or a test's.
pub trait Clock {
    /// The time since the clock started.
    fn now(&self) -> Instant;
}

impl<T: Clock + ?Sized> Clock for &T {
    fn now(&self) -> Instant {
        T::now(self)
    }
}

/// The 64-bit clock over a 32-bit timer counting at `hz`.
#[derive(Debug)]
pub struct MonoClock<T> {
    timer: T,
    halves: AtomicU32,
    hz: u32,
}

/// Ticks since the start from `halves` half periods counted and the counter's `count`.
pub const fn ticks_of(halves: u32, count: u32) -> u64 {
    ((halves as u64) << 31) + (count ^ ((halves & 1) << 31)) as u64
}

/// `ticks` of a timer at `hz` in nanoseconds, rounded down (saturating).
pub const fn nanos_of(ticks: u64, hz: u32) -> u64 {
    let hz = if hz == 0 { 1 } else { hz as u64 };
    let whole = (ticks / hz).saturating_mul(1_000_000_000);
    whole.saturating_add((ticks % hz) * 1_000_000_000 / hz)
}

impl<T: Counter32> MonoClock<T> {
    /// A clock over `timer` (counting from 0, its interrupt set up as the module says) at `hz`.
    pub const fn new(timer: T, hz: u32) -> Self {
        MonoClock {
            timer,
            halves: AtomicU32::new(0),
            hz,
        }
    }

    /// The timer's interrupt: one more half period (a wrap, or the count passing `0x8000_0000`).
    pub fn on_half_period(&self) {
        self.halves.fetch_add(1, Ordering::AcqRel);
    }

    /// Timer ticks since the start.
    pub fn ticks(&self) -> u64 {
        let halves = self.halves.load(Ordering::Acquire);
        compiler_fence(Ordering::SeqCst);
        ticks_of(halves, self.timer.count())
    }

    /// The tick rate, Hz.
    pub fn hz(&self) -> u32 {
        self.hz
    }

    /// The timer.
    pub fn timer(&self) -> &T {
        &self.timer
    }

    /// The instant `ticks` timer ticks after the start.
    pub fn instant_of(&self, ticks: u64) -> Instant {
        Instant::from_nanos(nanos_of(ticks, self.hz))
    }

    /// The first tick at or after `t` (for an alarm), saturating.
    pub fn ticks_at(&self, t: Instant) -> u64 {
        let hz = self.hz.max(1) as u128;
        let ticks = (t.as_nanos() as u128 * hz).div_ceil(1_000_000_000);
        u64::try_from(ticks).unwrap_or(u64::MAX)
    }
}

impl<T: Counter32> Clock for MonoClock<T> {
    fn now(&self) -> Instant {
        self.instant_of(self.ticks())
    }
}

#[cfg(test)]
mod tests;
