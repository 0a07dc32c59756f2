use super::*;
use core::cell::Cell;
use proptest::prelude::*;

/// A 32-bit timer whose true tick count the test sets.
struct Timer(Cell<u64>);
impl Counter32 for Timer {
    fn count(&self) -> u32 {
        self.0.get() as u32
    }
}

/// The clock and its timer at `ticks`, with the interrupt for every half period up to there run.
fn clock_at(ticks: u64, hz: u32) -> MonoClock<Timer> {
    let c = MonoClock::new(Timer(Cell::new(ticks)), hz);
    for _ in 0..ticks >> 31 {
        c.on_half_period();
    }
    c
}

#[test]
fn reads_are_exact_on_both_sides_of_every_event_with_the_interrupt_pending_or_run() {
    let c = MonoClock::new(Timer(Cell::new(0)), 1_000_000);
    let half = 1u64 << 31;
    for event in 1..=9u64 {
        let at = event * half;
        for t in [at - 2, at - 1] {
            c.timer().0.set(t);
            assert_eq!(c.ticks(), t);
        }
        // The counter has passed the event; its interrupt has not run yet.
        for t in [at, at + 1, at + 1_000, at + half / 2] {
            c.timer().0.set(t);
            assert_eq!(c.ticks(), t, "event {event}, pending");
        }
        c.on_half_period();
        for t in [at, at + 1, at + half - 1] {
            c.timer().0.set(t);
            assert_eq!(c.ticks(), t, "event {event}, run");
        }
        c.timer().0.set(at + 1);
    }
}

#[test]
fn nanoseconds_at_the_usual_rates() {
    assert_eq!(nanos_of(1, 1_000_000), 1_000);
    assert_eq!(nanos_of(90, 90_000_000), 1_000);
    assert_eq!(nanos_of(1, 90_000_000), 11);
    assert_eq!(nanos_of(u32::MAX as u64 + 1, 1_000_000), 4_294_967_296_000);
    assert_eq!(nanos_of(123_456_789, 1_000_000_000), 123_456_789);
    assert_eq!(nanos_of(u64::MAX, 1_000_000), u64::MAX);
    let c = clock_at(0, 1_000_000);
    assert_eq!(c.ticks_at(Instant::from_nanos(1_001)), 2);
    assert_eq!(c.ticks_at(Instant::from_micros(7)), 7);
}

#[test]
fn a_day_at_one_megahertz_wraps_twenty_times_and_stays_monotonic() {
    let c = MonoClock::new(Timer(Cell::new(0)), 1_000_000);
    let mut last = Instant::ZERO;
    let mut next_event = 1u64 << 31;
    let day = 86_400_000_000u64;
    let mut t = 0;
    while t < day {
        t += 997_000_003; // a little under 17 minutes a step
        c.timer().0.set(t);
        let now = c.now();
        assert!(now >= last);
        assert_eq!(now.as_nanos(), t * 1_000);
        last = now;
        while next_event <= t {
            c.on_half_period();
            next_event += 1 << 31;
        }
    }
    assert_eq!(c.ticks() >> 32, day >> 32);
}

proptest! {
    /// Any timeline in which each interrupt runs less than half a period after its event reads
    /// the true tick count at every step.
    #[test]
    fn late_interrupts_within_half_a_period_never_show(
        steps in proptest::collection::vec((1u64..(1 << 30), 0u64..(1 << 30)), 1..200)
    ) {
        let c = MonoClock::new(Timer(Cell::new(0)), 1_000_000_000);
        let mut t = 0u64;
        let mut next_event = 1u64 << 31;
        let mut pending: Option<u64> = None;
        for (dt, delay) in steps {
            t += dt;
            c.timer().0.set(t);
            prop_assert_eq!(c.ticks(), t);
            prop_assert_eq!(c.now().as_nanos(), t);
            if let Some(run_at) = pending {
                if t >= run_at {
                    c.on_half_period();
                    pending = None;
                    next_event += 1 << 31;
                }
            }
            if pending.is_none() && t >= next_event {
                // The event passed during this step: its interrupt runs `delay` after it (less
                // than half a period, as the contract asks).
                pending = Some(next_event + delay.min((1 << 31) - 1));
                prop_assert_eq!(c.ticks(), t);
            }
        }
    }
}
