//! The static load cell through an HX711 (24-bit load-cell ADC, two wires: DOUT and PD_SCK) as
//! the firmware's `ForceSensor`.
//!
//! The HX711 converts continuously (10 or 80 samples a second, its RATE pin) and pulls DOUT low
//! when a conversion is ready. [`LoadCell::read_force`] asks the ADC ([`Adc24::retrieve`]): not
//! ready is `WouldBlock`; ready, the 24 bits are clocked out at once (about 50 us with the
//! `hx711` crate's 1 us half-cycles) and scaled: `newtons = (counts - zero) * newtons_per_count`.
//! A reading that stays not ready past [`LoadCell::timeout`] since the first ask of the same
//! reading is `NoResponse` (an unplugged or unpowered HX711 holds DOUT high).
//!
//! ```
//! use station_board::force::{Adc24, Calibration, LoadCell};
//! use station_core::hal::ForceSensor;
//! use station_time::{Duration, Instant};
//! struct Ready(i32);
//! impl Adc24 for Ready {
//!     type Error = ();
//!     fn retrieve(&mut self) -> nb::Result<i32, ()> { Ok(self.0) }
//! }
//! let cal = Calibration { zero: 1_000, newtons_per_count: 1.0e-4 };
//! let mut cell = LoadCell::new(Ready(28_000), cal, Duration::from_millis(250));
//! let n = cell.read_force(Instant::ZERO).unwrap();
//! assert!((n - 2.7).abs() < 1e-6);
//! ```
//!
//! # Contract
//! - Non-blocking but for the 24-bit read-out itself; an interrupt longer than 60 us during it
//!   powers the HX711 down (PD_SCK held high), so the board runs its interrupts short.
//! - ADC errors are `ErrorKind::Other`; a reading not ready within the timeout `NoResponse`.

use station_core::hal::{self, ErrorKind, ForceSensor};
use station_time::{Duration, Instant};

/// A 24-bit ADC whose conversion is read when ready.
pub trait Adc24 {
    /// A pin error.
    type Error;
    /// The latest conversion, sign-extended; `WouldBlock` while none is ready.
    fn retrieve(&mut self) -> nb::Result<i32, Self::Error>;
}

impl<D, IN, OUT, EIN, EOUT> Adc24 for hx711::Hx711<D, IN, OUT>
where
    D: embedded_hal::delay::DelayNs,
    IN: embedded_hal::digital::InputPin<Error = EIN>,
    OUT: embedded_hal::digital::OutputPin<Error = EOUT>,
{
    type Error = hx711::Error<EIN, EOUT>;
    fn retrieve(&mut self) -> nb::Result<i32, Self::Error> {
        hx711::Hx711::retrieve(self)
    }
}

/// The load cell's calibration: the counts at zero force and the newtons of one count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    /// Counts with nothing on the cell (tare).
    pub zero: i32,
    /// Newtons per count (from a known weight: `(weight_n) / (counts - zero)`).
    pub newtons_per_count: f32,
}

impl Calibration {
    /// The force of `counts`.
    pub fn newtons(&self, counts: i32) -> f32 {
        (counts as i64 - self.zero as i64) as f32 * self.newtons_per_count
    }
}

/// The load cell as a `ForceSensor`.
#[derive(Debug)]
pub struct LoadCell<A> {
    adc: A,
    calibration: Calibration,
    timeout: Duration,
    asked_at: Option<Instant>,
}

impl<A: Adc24> LoadCell<A> {
    /// The cell on `adc` with `calibration`; a reading not ready within `timeout` fails.
    pub fn new(adc: A, calibration: Calibration, timeout: Duration) -> Self {
        LoadCell {
            adc,
            calibration,
            timeout,
            asked_at: None,
        }
    }

    /// How long a reading may stay not ready.
    pub fn timeout(&self) -> Duration {
        self.timeout
    }

    /// The ADC.
    pub fn adc_mut(&mut self) -> &mut A {
        &mut self.adc
    }
}

/// The load cell's error: its kind.
pub type LoadCellError = ErrorKind;

impl<A: Adc24> hal::ErrorType for LoadCell<A> {
    type Error = ErrorKind;
}

impl<A: Adc24> ForceSensor for LoadCell<A> {
    fn read_force(&mut self, now: Instant) -> nb::Result<f32, ErrorKind> {
        match self.adc.retrieve() {
            Ok(counts) => {
                self.asked_at = None;
                Ok(self.calibration.newtons(counts))
            }
            Err(nb::Error::WouldBlock) => {
                let since = *self.asked_at.get_or_insert(now);
                if now.duration_since(since) > self.timeout {
                    self.asked_at = None;
                    return Err(nb::Error::Other(ErrorKind::NoResponse));
                }
                Err(nb::Error::WouldBlock)
            }
            Err(nb::Error::Other(_)) => {
                self.asked_at = None;
                Err(nb::Error::Other(ErrorKind::Other))
            }
        }
    }
}

#[cfg(test)]
mod tests;
