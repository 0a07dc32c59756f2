//! What a board provides besides the embedded-hal pins and the GP-IB controller.
//!
//! Digital lines are embedded-hal 1.0 pins: solenoid, load relays, supply change-over relay and probe
//! relay are `OutputPin`s (high = energised), the contact status is an `InputPin` (high = contact
//! closed). The traits here follow embedded-hal's template.
//!
//! # Contract
//! - [`ForceSensor::read_force`] is non-blocking; a reading takes as long as the sensor needs.
//! - [`RecordSink::write_record`] takes one framed record; `WouldBlock` means "try again", an error means
//!   the record could not be stored (the firmware stops the campaign with a fault, no record is lost
//!   silently).

use crate::time::Instant;
use core::fmt;

/// Generic error kinds of the board peripherals here.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The peripheral does not answer.
    NoResponse,
    /// The storage is full.
    Full,
    /// Anything else.
    Other,
}

impl fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ErrorKind::NoResponse => "peripheral does not answer",
            ErrorKind::Full => "storage full",
            ErrorKind::Other => "peripheral error",
        })
    }
}

/// An error of a peripheral here.
pub trait Error: fmt::Debug {
    /// The generic kind.
    fn kind(&self) -> ErrorKind;
}

impl Error for ErrorKind {
    fn kind(&self) -> ErrorKind {
        *self
    }
}

/// The error type of a peripheral.
pub trait ErrorType {
    /// The error.
    type Error: Error;
}

impl<T: ErrorType + ?Sized> ErrorType for &mut T {
    type Error = T::Error;
}

/// The static load cell under the fixed contact (Sensotec 41 via its strain indicator).
pub trait ForceSensor: ErrorType {
    /// The static contact force in newtons.
    fn read_force(&mut self, now: Instant) -> nb::Result<f32, Self::Error>;
}

impl<T: ForceSensor + ?Sized> ForceSensor for &mut T {
    fn read_force(&mut self, now: Instant) -> nb::Result<f32, Self::Error> {
        T::read_force(self, now)
    }
}

/// Where framed records go (a UART, an SD card, the host).
pub trait RecordSink: ErrorType {
    /// Stores one framed record (COBS frame, terminating zero included).
    fn write_record(&mut self, frame: &[u8]) -> nb::Result<(), Self::Error>;
}

impl<T: RecordSink + ?Sized> RecordSink for &mut T {
    fn write_record(&mut self, frame: &[u8]) -> nb::Result<(), Self::Error> {
        T::write_record(self, frame)
    }
}
