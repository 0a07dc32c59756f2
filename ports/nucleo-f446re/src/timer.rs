//! TIM2 (32 bits, on APB1) as the board's clock: counting at 1 MHz from 0 to `u32::MAX`, its
//! update interrupt at the wrap and compare channel 1 at `0x8000_0000` are the half periods of
//! `station_board::clock::MonoClock`; compare channel 2 is the sleep's alarm.

use station_board::clock::{Counter32, MonoClock};
use stm32f4xx_hal::pac::{self, interrupt};
use stm32f4xx_hal::rcc::Rcc;
use stm32f4xx_hal::timer::Timer;

/// The tick rate.
pub const HZ: u32 = 1_000_000;

/// TIM2's counter.
pub struct Tim2;

impl Counter32 for Tim2 {
    fn count(&self) -> u32 {
        tim2().cnt().read().bits()
    }
}

/// The board's clock.
pub static CLOCK: MonoClock<Tim2> = MonoClock::new(Tim2, HZ);

// Reading and writing TIM2's registers from the clock, the alarm and the interrupt: TIM2 is
// owned by this module from `start` on (its `pac::TIM2` is consumed there).
#[allow(unsafe_code)]
fn tim2() -> &'static pac::tim2::RegisterBlock {
    // SAFETY: a fixed MMIO address; the clock only reads CNT, the alarm writes CCR2 and DIER
    // from the main loop, the interrupt only clears SR flags.
    unsafe { &*pac::TIM2::ptr() }
}

const UIF: u32 = 1 << 0;
const CC1IF: u32 = 1 << 1;
const CC2IF: u32 = 1 << 2;

/// Clears the status flags of `mask` and no other: the flags are rc_w0 (a 0 clears, a 1 leaves
/// the flag as it is), so one write without a read cannot lose a flag set in between.
#[allow(unsafe_code)]
fn clear_flags(mask: u32) {
    // SAFETY: every bit of TIM2_SR written 1 is left as it is; only the flags of `mask` clear.
    tim2().sr().write(|w| unsafe { w.bits(!mask) });
}

/// Starts TIM2 at [`HZ`] with its half-period interrupts.
pub fn start(tim: pac::TIM2, rcc: &mut Rcc) {
    let clk = rcc.clocks.timclk1().raw();
    let tim = Timer::new(tim, rcc).release();
    tim.cr1().write(|w| w.cen().clear_bit());
    tim.psc().write(|w| w.psc().set((clk / HZ - 1) as u16));
    tim.arr().write(|w| w.arr().set(u32::MAX));
    tim.ccr1().write(|w| w.ccr().set(0x8000_0000));
    tim.egr().write(|w| w.ug().set_bit());
    clear_flags(UIF | CC1IF | CC2IF);
    tim.dier().write(|w| w.uie().set_bit().cc1ie().set_bit());
    tim.cr1().write(|w| w.cen().set_bit());
    unmask(pac::Interrupt::TIM2);
}

/// Wakes the board at tick `at` (its low 32 bits: at most a half period ahead).
pub fn set_alarm(at: u64) {
    let t = tim2();
    t.ccr2().write(|w| w.ccr().set(at as u32));
    clear_flags(CC2IF);
    t.dier().modify(|_, w| w.cc2ie().set_bit());
}

/// Unmasks `irq` in the NVIC.
#[allow(unsafe_code)]
pub fn unmask(irq: pac::Interrupt) {
    // SAFETY: the handlers touch only atomics and their own flags; no critical section relies
    // on this interrupt being masked.
    unsafe { cortex_m::peripheral::NVIC::unmask(irq) }
}

#[interrupt]
fn TIM2() {
    let t = tim2();
    let sr = t.sr().read();
    if sr.uif().bit_is_set() {
        clear_flags(UIF);
        CLOCK.on_half_period();
    }
    if sr.cc1if().bit_is_set() {
        clear_flags(CC1IF);
        CLOCK.on_half_period();
    }
    if sr.cc2if().bit_is_set() {
        clear_flags(CC2IF);
        t.dier().modify(|_, w| w.cc2ie().clear_bit());
    }
}
