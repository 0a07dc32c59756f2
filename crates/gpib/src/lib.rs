//! IEEE-488 (GP-IB) for the contact test station.
//!
//! - [`Controller`]: the controller-in-charge trait the firmware's instrument drivers are written against
//!   (embedded-hal style: [`ErrorType`], [`Error::kind`], a non-exhaustive [`ErrorKind`], one required
//!   method plus provided helpers, a blanket `&mut T` impl).
//! - [`bitbang`]: an IEEE-488.1 controller over embedded-hal GPIO pins, what a real board uses.
//! - `sim` (feature `sim`): a simulated bus on virtual time with simulated devices, and a line-level
//!   model of the 16 lines to test the bit-banged controller through its real handshake.
//!
//! # Contract of [`Controller`]
//! - Non-blocking: [`Controller::poll_op`] does a bounded amount of work and returns
//!   `Err(nb::Error::WouldBlock)` until the operation is complete. The caller repeats the *same* operation
//!   (same variant and arguments) with a later `now` until it returns `Ok` or an error. Starting a
//!   different operation while one is pending aborts the pending one (the bus is left idle: ATN
//!   asserted, addresses cleared where the implementation can).
//! - Every operation has a timeout, counted from the `now` of its first call; a stuck handshake, a silent
//!   talker or a missing listener is an error, never a hang.
//! - [`Controller::ready_at`] may tell when a pending operation can next make progress (a simulated bus
//!   knows when a transfer completes); a caller uses it to sleep, never for correctness.
#![cfg_attr(not(feature = "std"), no_std)]
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub use station_time::{Duration, Instant};

pub mod bitbang;
mod opkey;
pub use opkey::OpKey;
pub mod prologix;
#[cfg(feature = "sim")]
pub mod sim;

use core::fmt;

/// A primary GP-IB address, 0 to 30 (31 is reserved for "untalk/unlisten").
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Address(u8);

impl Address {
    /// The address, or `None` outside 0..=30.
    pub const fn new(pad: u8) -> Option<Self> {
        if pad <= 30 {
            Some(Address(pad))
        } else {
            None
        }
    }
    /// The primary address number.
    pub const fn get(self) -> u8 {
        self.0
    }
    /// My Listen Address command byte (0x20 + pad).
    pub const fn listen_command(self) -> u8 {
        0x20 | self.0
    }
    /// My Talk Address command byte (0x40 + pad).
    pub const fn talk_command(self) -> u8 {
        0x40 | self.0
    }
}

impl fmt::Display for Address {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "GPIB::{}", self.0)
    }
}

/// Interface command bytes, sent with ATN asserted (IEEE-488.1).
pub mod command {
    /// Go To Local.
    pub const GTL: u8 = 0x01;
    /// Selected Device Clear.
    pub const SDC: u8 = 0x04;
    /// Parallel Poll Configure.
    pub const PPC: u8 = 0x05;
    /// Group Execute Trigger.
    pub const GET: u8 = 0x08;
    /// Take Control.
    pub const TCT: u8 = 0x09;
    /// Local Lockout.
    pub const LLO: u8 = 0x11;
    /// Device Clear (universal).
    pub const DCL: u8 = 0x14;
    /// Parallel Poll Unconfigure.
    pub const PPU: u8 = 0x15;
    /// Serial Poll Enable.
    pub const SPE: u8 = 0x18;
    /// Serial Poll Disable.
    pub const SPD: u8 = 0x19;
    /// Unlisten.
    pub const UNL: u8 = 0x3F;
    /// Untalk.
    pub const UNT: u8 = 0x5F;
}

/// What went wrong, in terms every controller implementation shares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// An operation did not complete within its timeout (silent talker, stuck handshake).
    Timeout,
    /// Nobody accepted the bytes: no device listens at that address (NRFD and NDAC both high).
    NoListener,
    /// Nobody answers as talker at that address.
    NoTalker,
    /// The bus is in an illegal state (a line held by someone else, a protocol violation).
    BusError,
    /// More bytes arrived than the buffer holds before the terminator.
    Overrun,
    /// Anything else.
    Other,
}

impl fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ErrorKind::Timeout => "GP-IB operation timed out",
            ErrorKind::NoListener => "no listener on the GP-IB bus at that address",
            ErrorKind::NoTalker => "no talker on the GP-IB bus at that address",
            ErrorKind::BusError => "GP-IB bus error",
            ErrorKind::Overrun => "GP-IB read overran the buffer",
            ErrorKind::Other => "GP-IB error",
        })
    }
}

/// An error of a [`Controller`] implementation.
pub trait Error: fmt::Debug {
    /// The generic kind of this error.
    fn kind(&self) -> ErrorKind;
}

impl Error for ErrorKind {
    fn kind(&self) -> ErrorKind {
        *self
    }
}

impl core::error::Error for ErrorKind {}

/// The error type of a controller.
pub trait ErrorType {
    /// Error returned by the controller's operations.
    type Error: Error;
}

impl<T: ErrorType + ?Sized> ErrorType for &mut T {
    type Error = T::Error;
}

/// Where a read stops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Terminator {
    /// At the byte sent with EOI asserted (that byte is kept).
    Eoi,
    /// At EOI, or after this byte (kept in the buffer), whichever comes first.
    EoiOrByte(u8),
    /// When the buffer is full (EOI earlier also ends the read).
    Count,
}

/// Why a read stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReadEnd {
    /// The last byte came with EOI.
    Eoi,
    /// The terminator byte arrived.
    Terminator,
    /// The buffer is full.
    Full,
}

/// The result of a completed read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadDone {
    /// Bytes stored at the start of the buffer.
    pub len: usize,
    /// Why the read stopped.
    pub end: ReadEnd,
}

/// One controller operation, as passed to [`Controller::poll_op`].
#[derive(Debug)]
pub enum Operation<'a> {
    /// Pulse IFC (at least 100 us) and become controller-in-charge; the bus is unaddressed after it.
    InterfaceClear,
    /// Assert (true) or release (false) REN.
    RemoteEnable(bool),
    /// Address `to` as listener and send `data`; assert EOI with the last byte when `eoi`.
    Write {
        /// The listener.
        to: Address,
        /// The bytes.
        data: &'a [u8],
        /// Send EOI with the last byte.
        eoi: bool,
    },
    /// Address `from` as talker and read into `buf` until `until`.
    Read {
        /// The talker.
        from: Address,
        /// Where the bytes go.
        buf: &'a mut [u8],
        /// Where to stop.
        until: Terminator,
    },
    /// Serial-poll `of` and return its status byte.
    SerialPoll {
        /// The polled device.
        of: Address,
    },
    /// Selected Device Clear of one device, or the universal Device Clear (DCL) with `None`.
    DeviceClear(Option<Address>),
    /// Group Execute Trigger to the listed devices.
    Trigger(&'a [Address]),
    /// Sample the SRQ line (completes at once: `Completion::Srq`).
    SrqState,
}

/// What a completed operation gives back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Completion {
    /// Done, nothing to return.
    Done,
    /// A read finished.
    Read(ReadDone),
    /// A serial poll's status byte.
    Status(u8),
    /// The SRQ line: true when some device requests service.
    Srq(bool),
}

/// A GP-IB controller-in-charge (system controller).
///
/// One required method, [`Controller::poll_op`]; the rest are helpers over it. See the crate docs for
/// the contract.
pub trait Controller: ErrorType {
    /// Makes progress on `op` at time `now`; `WouldBlock` until it completes.
    fn poll_op(
        &mut self,
        now: Instant,
        op: &mut Operation<'_>,
    ) -> nb::Result<Completion, Self::Error>;

    /// When a pending operation may next make progress, if the implementation knows (a hint).
    fn ready_at(&self) -> Option<Instant> {
        None
    }

    /// Pulses IFC: become controller-in-charge and leave every device unaddressed.
    fn interface_clear(&mut self, now: Instant) -> nb::Result<(), Self::Error> {
        self.poll_op(now, &mut Operation::InterfaceClear)
            .map(|_| ())
    }

    /// Asserts or releases REN.
    fn remote_enable(&mut self, now: Instant, on: bool) -> nb::Result<(), Self::Error> {
        self.poll_op(now, &mut Operation::RemoteEnable(on))
            .map(|_| ())
    }

    /// Sends `data` to the listener `to`, with EOI on the last byte when `eoi`.
    fn write(
        &mut self,
        now: Instant,
        to: Address,
        data: &[u8],
        eoi: bool,
    ) -> nb::Result<(), Self::Error> {
        self.poll_op(now, &mut Operation::Write { to, data, eoi })
            .map(|_| ())
    }

    /// Reads from the talker `from` into `buf` until `until`.
    fn read(
        &mut self,
        now: Instant,
        from: Address,
        buf: &mut [u8],
        until: Terminator,
    ) -> nb::Result<ReadDone, Self::Error> {
        match self.poll_op(now, &mut Operation::Read { from, buf, until })? {
            Completion::Read(done) => Ok(done),
            _ => Ok(ReadDone {
                len: 0,
                end: ReadEnd::Eoi,
            }),
        }
    }

    /// Serial-polls `of` and returns its status byte (bit 6, RQS, set when it requested service).
    fn serial_poll(&mut self, now: Instant, of: Address) -> nb::Result<u8, Self::Error> {
        match self.poll_op(now, &mut Operation::SerialPoll { of })? {
            Completion::Status(s) => Ok(s),
            _ => Ok(0),
        }
    }

    /// Selected Device Clear (`Some`) or universal Device Clear (`None`).
    fn device_clear(&mut self, now: Instant, of: Option<Address>) -> nb::Result<(), Self::Error> {
        self.poll_op(now, &mut Operation::DeviceClear(of))
            .map(|_| ())
    }

    /// Group Execute Trigger to `to`.
    fn trigger(&mut self, now: Instant, to: &[Address]) -> nb::Result<(), Self::Error> {
        self.poll_op(now, &mut Operation::Trigger(to)).map(|_| ())
    }

    /// True when some device asserts SRQ.
    fn srq(&mut self, now: Instant) -> nb::Result<bool, Self::Error> {
        match self.poll_op(now, &mut Operation::SrqState)? {
            Completion::Srq(s) => Ok(s),
            _ => Ok(false),
        }
    }
}

impl<T: Controller + ?Sized> Controller for &mut T {
    fn poll_op(
        &mut self,
        now: Instant,
        op: &mut Operation<'_>,
    ) -> nb::Result<Completion, Self::Error> {
        T::poll_op(self, now, op)
    }
    fn ready_at(&self) -> Option<Instant> {
        T::ready_at(self)
    }
}
