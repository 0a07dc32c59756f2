//! The faults that stop a campaign ([`Fault`]) and the record code each is written as
//! ([`crate::record::FaultCode`], [`Fault::code`]).
//!
//! ```
//! use station_core::fault::Fault;
//! use station_core::record::FaultCode;
//! assert_eq!(Fault::OperatorStop.code(), FaultCode::OperatorStop);
//! assert_eq!(Fault::OperatorStop.name(), "operator_stop");
//! ```
//!
//! # Contract
//! Which outcomes stop a campaign and which do not:
//! - **Per operation** (recorded in the operation's record, the campaign goes on): the analysis
//!   statuses of a captured make: no impact in the record, still bouncing at its end, zero trace,
//!   arc beyond the record. They describe one transient, not the station. A GP-IB bus error within
//!   the operation's retry budget ([`crate::timing::Timing::bus_retries`]) is retried and leaves a retry record.
//! - **Campaign-stopping** (every [`Fault`]; a per-operation outcome is never a `Fault`): the contact did not open after the lift (a weld, or a
//!   solenoid that did not lift the arm: the load cell tells them apart), no supply or the wrong
//!   supply across the open contacts (a stuck relay), the contact did not close after the release,
//!   the recorder does not answer or errs (a bus error past the budget), the recorder did not
//!   trigger, the static force is out of range or unreadable, operator stop, a pin error, an
//!   interlock that had to act, a record that does not fit its frame, a full record outbox (the
//!   sink does not keep up), a failing record sink, and a stop limit of the campaign reached (the
//!   switch's end of life, [`crate::limits`]: not a fault of the station, but it stops the campaign
//!   the same way and its verdict says fail).
//!   Before the machine reports a `Fault` it has driven every output to the safe state (load first) and
//!   written a fault record (except when the sink itself failed).

use crate::capture::RecorderErrorKind;
use crate::hal;
use crate::limits::LimitKind;
use crate::record::FaultCode;
use crate::safety::{CircuitSelection, Line, SafetyError};
use core::fmt;

/// Why a campaign stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Fault {
    /// The contact did not open after the arm was lifted although the solenoid pulled the arm up
    /// (the load cell no longer reads the static force): welded contacts.
    ContactDidNotOpen,
    /// The contact did not open after the lift and the load cell still reads the static force:
    /// the solenoid did not lift the arm.
    SolenoidFailure,
    /// The pre-make check read no voltage across the open contacts, or a resistance pulse drew no
    /// current: no supply reaches the contacts (the load relays did not close).
    NoSupply {
        /// The circuit the firmware selected.
        selected: CircuitSelection,
    },
    /// The pre-make check read an open-circuit voltage that is not the selected circuit's: the
    /// other supply is across the contacts (the change-over relay is stuck).
    WrongSupply {
        /// The circuit the firmware selected.
        selected: CircuitSelection,
        /// The open-circuit voltage seen across the contacts, mV (at the channel's full scale when
        /// it was off scale).
        seen_mv: i32,
        /// The open-circuit voltage of the selected circuit, mV.
        expected_mv: i32,
    },
    /// The contact did not close after the arm was released.
    NoMake,
    /// The recorder does not answer.
    RecorderSilent,
    /// The recorder answered with an error or out of protocol.
    Recorder(RecorderErrorKind),
    /// The recorder did not complete a capture in time (no trigger).
    RecorderNotTriggered,
    /// The static contact force is outside the accepted range (reading in millinewtons).
    ForceOutOfRange {
        /// The reading, mN.
        millinewtons: i32,
    },
    /// The force sensor failed.
    ForceSensor(hal::ErrorKind),
    /// The operator stopped the campaign.
    OperatorStop,
    /// A digital line reported an error.
    Pin(Line),
    /// An interlock had to act (a relay change refused under load, the load on-time bound).
    Interlock(SafetyError),
    /// A record did not fit its frame buffer.
    RecordTooLarge,
    /// The record outbox was full: the sink did not take the records as fast as they came.
    OutboxFull,
    /// The record sink failed.
    Sink(hal::ErrorKind),
    /// A contact-resistance measurement gave no usable volt drop: a volt drop on the closed
    /// contacts with no current, or a current beyond the battery's.
    ResistanceFailed,
    /// The resistance pulse's current is not the battery's steady d.c. but swings: load current
    /// flows through the contacts with the load switched off (the load relays are stuck closed).
    LoadStuckClosed,
    /// A stop limit of the campaign was reached: the switch's end of life ([`crate::limits`]).
    LimitReached(LimitKind),
}

impl Fault {
    /// A short snake-case name (stable, for files and logs).
    pub const fn name(&self) -> &'static str {
        match self {
            Fault::ContactDidNotOpen => "contact_did_not_open",
            Fault::NoMake => "no_make",
            Fault::RecorderSilent => "recorder_silent",
            Fault::Recorder(_) => "recorder_error",
            Fault::RecorderNotTriggered => "recorder_not_triggered",
            Fault::ForceOutOfRange { .. } => "force_out_of_range",
            Fault::ForceSensor(_) => "force_sensor",
            Fault::OperatorStop => "operator_stop",
            Fault::Pin(_) => "pin_error",
            Fault::Interlock(_) => "interlock",
            Fault::RecordTooLarge => "record_too_large",
            Fault::OutboxFull => "outbox_full",
            Fault::Sink(_) => "sink_failure",
            Fault::ResistanceFailed => "resistance_failed",
            Fault::LoadStuckClosed => "load_stuck_closed",
            Fault::SolenoidFailure => "solenoid_failure",
            Fault::NoSupply { .. } => "no_supply",
            Fault::WrongSupply { .. } => "wrong_supply",
            Fault::LimitReached(_) => "limit_reached",
        }
    }

    /// The code this fault is written as in its fault record (several faults share one code:
    /// both force faults, a full outbox and a failing sink, a too-large record and a failing sink).
    pub const fn code(&self) -> FaultCode {
        match self {
            Fault::ContactDidNotOpen => FaultCode::Weld,
            Fault::SolenoidFailure => FaultCode::SolenoidFailure,
            Fault::NoSupply { .. } => FaultCode::NoSupply,
            Fault::WrongSupply { .. } => FaultCode::ChangeOverStuck,
            Fault::NoMake => FaultCode::NoMake,
            Fault::RecorderSilent => FaultCode::RecorderSilent,
            Fault::RecorderNotTriggered => FaultCode::RecorderNotTriggered,
            Fault::Recorder(RecorderErrorKind::Bus) => FaultCode::BusError,
            Fault::Recorder(_) => FaultCode::RecorderError,
            Fault::ForceOutOfRange { .. } | Fault::ForceSensor(_) => FaultCode::ForceOutOfRange,
            Fault::OperatorStop => FaultCode::OperatorStop,
            Fault::Pin(_) => FaultCode::RelayFault,
            Fault::Interlock(_) => FaultCode::Interlock,
            Fault::RecordTooLarge | Fault::OutboxFull | Fault::Sink(_) => FaultCode::SinkFailed,
            Fault::ResistanceFailed => FaultCode::ResistanceFailed,
            Fault::LoadStuckClosed => FaultCode::RelayFault,
            Fault::LimitReached(_) => FaultCode::LimitReached,
        }
    }

    pub(crate) fn from_recorder(kind: RecorderErrorKind) -> Fault {
        match kind {
            RecorderErrorKind::NoResponse => Fault::RecorderSilent,
            k => Fault::Recorder(k),
        }
    }

    pub(crate) fn from_safety(e: SafetyError) -> Fault {
        match e {
            SafetyError::Pin(line) => Fault::Pin(line),
            e => Fault::Interlock(e),
        }
    }
}

impl From<SafetyError> for Fault {
    fn from(e: SafetyError) -> Self {
        Fault::from_safety(e)
    }
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::ContactDidNotOpen => f.write_str(
                "the contact did not open after the lift although the arm pulled (welded contacts)",
            ),
            Fault::SolenoidFailure => f.write_str(
                "the solenoid did not lift the arm (the load cell still reads the static force)",
            ),
            Fault::NoSupply {
                selected: CircuitSelection::Resistance,
            } => f.write_str(
                "no current in the resistance pulse: the recorder never triggered (load relays did not close)",
            ),
            Fault::NoSupply { selected } => write!(
                f,
                "no voltage across the open contacts with the {selected} circuit selected (load relays did not close)"
            ),
            Fault::WrongSupply {
                selected,
                seen_mv,
                expected_mv,
            } => write!(
                f,
                "{} V across the open contacts, the selected {selected} circuit gives {} V (change-over relay stuck)",
                Millis(*seen_mv),
                Millis(*expected_mv)
            ),
            Fault::NoMake => f.write_str("the contact did not close after the release"),
            Fault::RecorderSilent => f.write_str("the transient recorder does not answer"),
            Fault::Recorder(k) => write!(f, "{k}"),
            Fault::RecorderNotTriggered => f.write_str("the transient recorder did not trigger"),
            Fault::ForceOutOfRange { millinewtons } => {
                write!(f, "static contact force {} mN out of range", millinewtons)
            }
            Fault::ForceSensor(k) => write!(f, "force sensor: {k}"),
            Fault::OperatorStop => f.write_str("stopped by the operator"),
            Fault::Pin(line) => write!(f, "the {line} line reported an error"),
            Fault::Interlock(e) => write!(f, "interlock: {e}"),
            Fault::RecordTooLarge => f.write_str("a record does not fit its frame buffer"),
            Fault::OutboxFull => {
                f.write_str("the record outbox is full (the record sink does not keep up)")
            }
            Fault::LimitReached(kind) => {
                write!(f, "the {kind} limit was reached (end of life)")
            }
            Fault::Sink(k) => write!(f, "record sink: {k}"),
            Fault::ResistanceFailed => {
                f.write_str("the resistance measurement gave no usable volt drop")
            }
            Fault::LoadStuckClosed => f.write_str(
                "the resistance pulse carried a swinging load current with the load off (load relays stuck closed)",
            ),
        }
    }
}

impl core::error::Error for Fault {}

/// Millis as a decimal with three places (no float formatting in the firmware).
struct Millis(i32);

impl fmt::Display for Millis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sign = if self.0 < 0 { "-" } else { "" };
        let m = self.0.unsigned_abs();
        write!(f, "{sign}{}.{:03}", m / 1000, m % 1000)
    }
}
