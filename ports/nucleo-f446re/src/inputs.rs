//! The inputs: the contact status on PB6 (D10, EXTI9_5, both edges), the Nucleo's button B1 on
//! PC13 (EXTI15_10, pressed = low) and the E-stop's auxiliary contact on PA4 (A2, EXTI4,
//! normally closed to ground: open = stop), both local stops; the HX711 on PA0/PA1 (A0/A1);
//! the host as the loop sees it (the link's stop or a local one).

use core::cell::RefCell;
use core::sync::atomic::Ordering;
use critical_section::Mutex;
use embedded_hal::digital::{ErrorType, InputPin};
use station_board::clock::Clock;
use station_board::force::Adc24;
use station_board::link::{Beat, BoardLink, LinkError};
use stm32f4xx_hal::gpio::{Edge, ExtiPin, Input, Output, PA0, PA1, PA4, PB6, PC13};
use stm32f4xx_hal::pac::{self, interrupt, EXTI};
use stm32f4xx_hal::syscfg::SysCfg;

use crate::sleep::{EDGES, LOCAL_STOP};

static CONTACT: Mutex<RefCell<Option<PB6<Input>>>> = Mutex::new(RefCell::new(None));
static BUTTON: Mutex<RefCell<Option<PC13<Input>>>> = Mutex::new(RefCell::new(None));
static ESTOP: Mutex<RefCell<Option<PA4<Input>>>> = Mutex::new(RefCell::new(None));

/// The input pins.
pub struct Pins {
    /// The contact status (high = closed).
    pub contact: PB6<Input>,
    /// B1.
    pub button: PC13<Input>,
    /// The E-stop's auxiliary contact.
    pub estop: PA4<Input>,
}

/// Sets the three interrupts up and hands the pins to them.
pub fn start(mut p: Pins, syscfg: &mut SysCfg, exti: &mut EXTI) {
    p.contact.make_interrupt_source(syscfg);
    p.contact.trigger_on_edge(exti, Edge::RisingFalling);
    p.contact.enable_interrupt(exti);
    p.button.make_interrupt_source(syscfg);
    p.button.trigger_on_edge(exti, Edge::Falling);
    p.button.enable_interrupt(exti);
    p.estop.make_interrupt_source(syscfg);
    p.estop.trigger_on_edge(exti, Edge::Rising);
    p.estop.enable_interrupt(exti);
    if p.estop.is_high() {
        LOCAL_STOP.store(true, Ordering::Release);
    }
    critical_section::with(|cs| {
        *CONTACT.borrow_ref_mut(cs) = Some(p.contact);
        *BUTTON.borrow_ref_mut(cs) = Some(p.button);
        *ESTOP.borrow_ref_mut(cs) = Some(p.estop);
    });
    crate::timer::unmask(pac::Interrupt::EXTI9_5);
    crate::timer::unmask(pac::Interrupt::EXTI4);
    crate::timer::unmask(pac::Interrupt::EXTI15_10);
}

#[interrupt]
fn EXTI9_5() {
    let at = crate::timer::CLOCK.now();
    critical_section::with(|cs| {
        if let Some(pin) = CONTACT.borrow_ref_mut(cs).as_mut() {
            pin.clear_interrupt_pending_bit();
            EDGES.on_edge(at, pin.is_high().unwrap_or(false));
        }
    });
}

#[interrupt]
fn EXTI4() {
    critical_section::with(|cs| {
        if let Some(pin) = ESTOP.borrow_ref_mut(cs).as_mut() {
            pin.clear_interrupt_pending_bit();
        }
    });
    LOCAL_STOP.store(true, Ordering::Release);
}

#[interrupt]
fn EXTI15_10() {
    critical_section::with(|cs| {
        if let Some(pin) = BUTTON.borrow_ref_mut(cs).as_mut() {
            pin.clear_interrupt_pending_bit();
        }
    });
    LOCAL_STOP.store(true, Ordering::Release);
}

/// The contact input as the firmware reads it (the pin lives with its interrupt).
pub struct SharedContact;

impl ErrorType for SharedContact {
    type Error = core::convert::Infallible;
}

impl InputPin for SharedContact {
    fn is_high(&mut self) -> Result<bool, Self::Error> {
        Ok(critical_section::with(|cs| {
            CONTACT
                .borrow_ref_mut(cs)
                .as_mut()
                .is_some_and(|p| p.is_high().unwrap_or(false))
        }))
    }
    fn is_low(&mut self) -> Result<bool, Self::Error> {
        self.is_high().map(|h| !h)
    }
}

/// The HX711, or none: the driver waits for a first conversion when it is made, so the board
/// makes it only once DOUT has gone low (a missing HX711 leaves DOUT pulled high, and every
/// reading times out: the first operation stops with a force-sensor fault).
pub enum Hx<D> {
    /// The HX711 answered.
    Present(hx711::Hx711<D, PA0<Input>, PA1<Output>>),
    /// No HX711.
    Absent,
}

impl<D: embedded_hal::delay::DelayNs> Adc24 for Hx<D> {
    type Error = ();
    fn retrieve(&mut self) -> nb::Result<i32, ()> {
        match self {
            Hx::Present(h) => h.retrieve().map_err(|e| e.map(|_| ())),
            Hx::Absent => Err(nb::Error::WouldBlock),
        }
    }
}

/// The HX711 on `dout` and `sck`, if DOUT goes low (a conversion ready) within 500 ms.
pub fn load_cell<D: embedded_hal::delay::DelayNs>(
    dout: PA0<Input>,
    sck: PA1<Output>,
    mut delay: D,
) -> Hx<D> {
    for _ in 0..500 {
        if dout.is_low() {
            return match hx711::Hx711::new(delay, dout, sck) {
                Ok(h) => Hx::Present(h),
                Err(_) => Hx::Absent,
            };
        }
        delay.delay_ms(1);
    }
    defmt::warn!("no HX711 on A0/A1: force readings will time out");
    Hx::Absent
}

/// The host as the loop reports to it: the link, and the local stops beside its stop.
pub struct PortHost<'a, T> {
    /// The link.
    pub link: &'a RefCell<BoardLink<T>>,
}

impl<T: embedded_io::Read + embedded_io::Write> station_board::station::Host for PortHost<'_, T> {
    type Error = LinkError;
    fn beat(&mut self, beat: &Beat) -> Result<bool, LinkError> {
        let mut h = self.link;
        let stop = station_board::station::Host::beat(&mut h, beat)?;
        Ok(stop || LOCAL_STOP.load(Ordering::Acquire))
    }
    fn stop_requested(&self) -> bool {
        LOCAL_STOP.load(Ordering::Acquire)
            || self.link.try_borrow().is_ok_and(|l| l.stop_requested())
    }
}
