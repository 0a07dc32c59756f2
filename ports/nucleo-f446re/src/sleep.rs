//! The board's sleep: WFI until TIM2's alarm, a contact edge or a local stop, with the
//! independent watchdog fed on every wake; the operator's local stop inputs.

use core::cell::RefCell;
use core::sync::atomic::{AtomicBool, Ordering};
use critical_section::Mutex;
use station_board::contact::ContactEdges;
use station_board::station::{Sleep, Woke};
use station_time::Instant;
use stm32f4xx_hal::watchdog::IndependentWatchdog;

/// The contact input's edges, written by its EXTI interrupt.
pub static EDGES: ContactEdges = ContactEdges::new();
/// The local stop (the Nucleo's blue button B1, or the E-stop's auxiliary contact opening).
pub static LOCAL_STOP: AtomicBool = AtomicBool::new(false);
static WATCHDOG: Mutex<RefCell<Option<IndependentWatchdog>>> = Mutex::new(RefCell::new(None));

/// Hands the started watchdog to [`feed_watchdog`].
pub fn keep_watchdog(w: IndependentWatchdog) {
    critical_section::with(|cs| *WATCHDOG.borrow_ref_mut(cs) = Some(w));
}

/// Feeds the watchdog (the main loop is alive).
pub fn feed_watchdog() {
    critical_section::with(|cs| {
        if let Some(w) = WATCHDOG.borrow_ref_mut(cs).as_mut() {
            w.feed();
        }
    });
}

/// The longest sleep between watchdog feeds, ticks (the watchdog bites after 4 s).
const MAX_SLEEP_TICKS: u64 = 500_000;

/// The board's sleep.
pub struct BoardSleep;

impl Sleep for BoardSleep {
    fn sleep_until(&mut self, until: Instant, events: bool) -> Woke {
        let clock = &crate::timer::CLOCK;
        let edges = EDGES.count();
        let at = clock.ticks_at(until);
        loop {
            feed_watchdog();
            if LOCAL_STOP.load(Ordering::Acquire) || (events && EDGES.count() != edges) {
                return Woke::Event;
            }
            let now = clock.ticks();
            if now >= at {
                return Woke::Alarm;
            }
            let alarm = at.min(now + MAX_SLEEP_TICKS);
            crate::timer::set_alarm(alarm);
            // Interrupts masked around the last check and WFI: an edge or the alarm that comes
            // after the check still wakes it (pending), and its handler runs after. The check
            // comes after the alarm is set, so an alarm the counter has already passed (which
            // would not match until the wrap) is never slept on.
            cortex_m::interrupt::free(|_| {
                let quiet = !LOCAL_STOP.load(Ordering::Acquire)
                    && (!events || EDGES.count() == edges)
                    && clock.ticks() < alarm;
                if quiet {
                    cortex_m::asm::wfi();
                }
            });
        }
    }
}
