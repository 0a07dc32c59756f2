//! Wire forms of the firmware's own error types, which carry no serde derives (and are
//! `#[non_exhaustive]`): a fault crosses the link as [`WireFault`], a GP-IB error as
//! [`WireGpibError`].
//!
//! # Contract
//! `Fault -> WireFault -> Fault` is the identity for every fault this version knows; a fault
//! added to station-core later crosses as [`WireFault::Unknown`] and comes back as
//! `Fault::Recorder(RecorderErrorKind::Other)`.

use serde::{Deserialize, Serialize};
use station_core::capture::RecorderErrorKind;
use station_core::fault::Fault;
use station_core::hal::ErrorKind as HalKind;
use station_core::safety::{CircuitSelection, Line, SafetyError};

/// A [`Fault`] on the wire.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum WireFault {
    ContactDidNotOpen,
    SolenoidFailure,
    NoSupply {
        circuit: u8,
    },
    WrongSupply {
        circuit: u8,
        seen_mv: i32,
        expected_mv: i32,
    },
    NoMake,
    RecorderSilent,
    Recorder(u8),
    RecorderNotTriggered,
    ForceOutOfRange {
        millinewtons: i32,
    },
    ForceSensor(u8),
    OperatorStop,
    Pin(u8),
    Interlock(u8, u8),
    RecordTooLarge,
    Sink(u8),
    ResistanceFailed,
    /// A fault this protocol version does not know (the wire code of its record code,
    /// `Fault::code`).
    Unknown(u8),
    /// After the others so the variants before it keep their wire indices.
    OutboxFull,
    /// After the others so the variants before it keep their wire indices.
    LoadStuckClosed,
}

fn circuit(c: CircuitSelection) -> u8 {
    match c {
        CircuitSelection::Signal => 0,
        CircuitSelection::Load => 1,
        CircuitSelection::Resistance => 2,
    }
}

fn circuit_of(c: u8) -> CircuitSelection {
    match c {
        0 => CircuitSelection::Signal,
        1 => CircuitSelection::Load,
        _ => CircuitSelection::Resistance,
    }
}

fn line(l: Line) -> u8 {
    match l {
        Line::Solenoid => 0,
        Line::Load => 1,
        Line::ChangeOver => 2,
        Line::Probe => 3,
        Line::ContactStatus => 4,
    }
}

fn line_of(l: u8) -> Line {
    match l {
        0 => Line::Solenoid,
        1 => Line::Load,
        2 => Line::ChangeOver,
        3 => Line::Probe,
        _ => Line::ContactStatus,
    }
}

/// `station_core::hal::ErrorKind` as a wire code.
pub fn hal_kind(k: HalKind) -> u8 {
    match k {
        HalKind::NoResponse => 0,
        HalKind::Full => 1,
        _ => 2,
    }
}

/// A wire code back to `station_core::hal::ErrorKind` (unknown codes: `Other`).
pub fn hal_kind_of(k: u8) -> HalKind {
    match k {
        0 => HalKind::NoResponse,
        1 => HalKind::Full,
        _ => HalKind::Other,
    }
}

fn rec(k: RecorderErrorKind) -> u8 {
    match k {
        RecorderErrorKind::NoResponse => 0,
        RecorderErrorKind::Protocol => 1,
        RecorderErrorKind::Device => 2,
        RecorderErrorKind::Bus => 3,
        _ => 4,
    }
}

fn rec_of(k: u8) -> RecorderErrorKind {
    match k {
        0 => RecorderErrorKind::NoResponse,
        1 => RecorderErrorKind::Protocol,
        2 => RecorderErrorKind::Device,
        3 => RecorderErrorKind::Bus,
        _ => RecorderErrorKind::Other,
    }
}

impl From<Fault> for WireFault {
    fn from(f: Fault) -> Self {
        match f {
            Fault::ContactDidNotOpen => WireFault::ContactDidNotOpen,
            Fault::SolenoidFailure => WireFault::SolenoidFailure,
            Fault::NoSupply { selected } => WireFault::NoSupply {
                circuit: circuit(selected),
            },
            Fault::WrongSupply {
                selected,
                seen_mv,
                expected_mv,
            } => WireFault::WrongSupply {
                circuit: circuit(selected),
                seen_mv,
                expected_mv,
            },
            Fault::NoMake => WireFault::NoMake,
            Fault::RecorderSilent => WireFault::RecorderSilent,
            Fault::Recorder(k) => WireFault::Recorder(rec(k)),
            Fault::RecorderNotTriggered => WireFault::RecorderNotTriggered,
            Fault::ForceOutOfRange { millinewtons } => WireFault::ForceOutOfRange { millinewtons },
            Fault::ForceSensor(k) => WireFault::ForceSensor(hal_kind(k)),
            Fault::OperatorStop => WireFault::OperatorStop,
            Fault::Pin(l) => WireFault::Pin(line(l)),
            Fault::Interlock(e) => match e {
                SafetyError::Pin(l) => WireFault::Interlock(0, line(l)),
                SafetyError::RelayUnderLoad => WireFault::Interlock(1, 0),
                SafetyError::LoadOnTimeExceeded => WireFault::Interlock(2, 0),
                SafetyError::LoadBoundTooLong => WireFault::Interlock(3, 0),
            },
            Fault::RecordTooLarge => WireFault::RecordTooLarge,
            Fault::OutboxFull => WireFault::OutboxFull,
            Fault::Sink(k) => WireFault::Sink(hal_kind(k)),
            Fault::ResistanceFailed => WireFault::ResistanceFailed,
            Fault::LoadStuckClosed => WireFault::LoadStuckClosed,
            other => WireFault::Unknown(other.code().code()),
        }
    }
}

impl From<WireFault> for Fault {
    fn from(f: WireFault) -> Self {
        match f {
            WireFault::ContactDidNotOpen => Fault::ContactDidNotOpen,
            WireFault::SolenoidFailure => Fault::SolenoidFailure,
            WireFault::NoSupply { circuit } => Fault::NoSupply {
                selected: circuit_of(circuit),
            },
            WireFault::WrongSupply {
                circuit,
                seen_mv,
                expected_mv,
            } => Fault::WrongSupply {
                selected: circuit_of(circuit),
                seen_mv,
                expected_mv,
            },
            WireFault::NoMake => Fault::NoMake,
            WireFault::RecorderSilent => Fault::RecorderSilent,
            WireFault::Recorder(k) => Fault::Recorder(rec_of(k)),
            WireFault::RecorderNotTriggered => Fault::RecorderNotTriggered,
            WireFault::ForceOutOfRange { millinewtons } => Fault::ForceOutOfRange { millinewtons },
            WireFault::ForceSensor(k) => Fault::ForceSensor(hal_kind_of(k)),
            WireFault::OperatorStop => Fault::OperatorStop,
            WireFault::Pin(l) => Fault::Pin(line_of(l)),
            WireFault::Interlock(0, l) => Fault::Interlock(SafetyError::Pin(line_of(l))),
            WireFault::Interlock(1, _) => Fault::Interlock(SafetyError::RelayUnderLoad),
            WireFault::Interlock(2, _) => Fault::Interlock(SafetyError::LoadOnTimeExceeded),
            WireFault::Interlock(_, _) => Fault::Interlock(SafetyError::LoadBoundTooLong),
            WireFault::RecordTooLarge => Fault::RecordTooLarge,
            WireFault::OutboxFull => Fault::OutboxFull,
            WireFault::Sink(k) => Fault::Sink(hal_kind_of(k)),
            WireFault::ResistanceFailed => Fault::ResistanceFailed,
            WireFault::LoadStuckClosed => Fault::LoadStuckClosed,
            WireFault::Unknown(_) => Fault::Recorder(RecorderErrorKind::Other),
        }
    }
}

/// A `gpib::ErrorKind` on the wire.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum WireGpibError {
    Timeout,
    NoListener,
    NoTalker,
    BusError,
    Overrun,
    Other,
}

impl From<gpib::ErrorKind> for WireGpibError {
    fn from(k: gpib::ErrorKind) -> Self {
        match k {
            gpib::ErrorKind::Timeout => WireGpibError::Timeout,
            gpib::ErrorKind::NoListener => WireGpibError::NoListener,
            gpib::ErrorKind::NoTalker => WireGpibError::NoTalker,
            gpib::ErrorKind::BusError => WireGpibError::BusError,
            gpib::ErrorKind::Overrun => WireGpibError::Overrun,
            _ => WireGpibError::Other,
        }
    }
}

impl From<WireGpibError> for gpib::ErrorKind {
    fn from(k: WireGpibError) -> Self {
        match k {
            WireGpibError::Timeout => gpib::ErrorKind::Timeout,
            WireGpibError::NoListener => gpib::ErrorKind::NoListener,
            WireGpibError::NoTalker => gpib::ErrorKind::NoTalker,
            WireGpibError::BusError => gpib::ErrorKind::BusError,
            WireGpibError::Overrun => gpib::ErrorKind::Overrun,
            WireGpibError::Other => gpib::ErrorKind::Other,
        }
    }
}
