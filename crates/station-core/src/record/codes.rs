//! Wire codes: the small enums of the records, each serialised as one `u8`. Codes that may grow
//! (statuses, faults, operation kinds, end reasons) decode an unlisted code as `Unknown(raw)`, so a
//! host reads records of a newer firmware; `Unknown(c)` is only ever made for a `c` not listed.

use crate::analysis::{OpStatus, SupplyKind};
use core::fmt;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

macro_rules! wire_code {
    ($ty:ident { $($var:ident = $code:literal => $name:literal),* $(,)? }) => {
        wire_code!($ty { $($var = $code),* });
        impl $ty {
            /// A short snake-case name (stable, for files and logs; `unknown` for an unlisted code).
            pub const fn name(self) -> &'static str {
                match self {
                    $($ty::$var => $name,)*
                    $ty::Unknown(_) => "unknown",
                }
            }
        }
    };
    ($ty:ident { $($var:ident = $code:literal),* $(,)? }) => {
        impl $ty {
            /// The wire code.
            pub const fn code(self) -> u8 {
                match self {
                    $($ty::$var => $code,)*
                    $ty::Unknown(c) => c,
                }
            }
            /// The value of a wire code (`Unknown` for an unlisted one).
            pub const fn from_code(c: u8) -> Self {
                match c {
                    $($code => $ty::$var,)*
                    c => $ty::Unknown(c),
                }
            }
        }
        impl Serialize for $ty {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_u8(self.code())
            }
        }
        impl<'de> Deserialize<'de> for $ty {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                u8::deserialize(d).map(Self::from_code)
            }
        }
    };
}

wire_code!(OpStatus {
    Ok = 0,
    NoImpact = 1,
    StillBouncing = 2,
    ZeroTrace = 3,
    ArcBeyondRecord = 4,
});

/// Which circuit a make operation closed onto.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OpKind {
    /// Signal circuit (the thesis' "mechanical" operation).
    Mechanical,
    /// Load circuit (the thesis' "electrical" operation), d.c. or a.c.
    Electrical,
    /// A code this firmware does not know.
    Unknown(u8),
}

wire_code!(OpKind { Mechanical = 0, Electrical = 1 });

impl fmt::Display for OpKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OpKind::Mechanical => f.write_str("mechanical"),
            OpKind::Electrical => f.write_str("electrical"),
            OpKind::Unknown(c) => write!(f, "unknown kind {c}"),
        }
    }
}

/// What the resistance probe found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ResistanceStatus {
    /// The volt drop and current of the closed contacts, within the recorder's range.
    Ok,
    /// The volt drop is beyond the top range (the recorder's zeners clip it) or the pulse current
    /// is too small to trigger on: the value is a lower bound.
    OverRange,
    /// The contact-status input reads the contacts open at the probe: no pulse is applied, the
    /// resistance is unbounded.
    Open,
    /// A code this firmware does not know.
    Unknown(u8),
}

wire_code!(ResistanceStatus {
    Ok = 0 => "ok",
    OverRange = 1 => "over_range",
    Open = 2 => "open",
});

/// Why the resistance measurement changed range.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RangeReason {
    /// The volt drop clipped: the measurement is made again on a wider range.
    Clipped,
    /// The volt drop used more than the upper part of the range: the next measurement widens it.
    NearTop,
    /// The volt drop used less than the lower part of the range: the next measurement narrows it.
    Small,
    /// The pulse did not trigger the recorder on its current: the measurement is made again
    /// triggering on the volt drop, on the top range.
    NoTrigger,
    /// A code this firmware does not know.
    Unknown(u8),
}

wire_code!(RangeReason {
    Clipped = 0 => "clipped",
    NearTop = 1 => "near_top",
    Small = 2 => "small",
    NoTrigger = 3 => "no_trigger",
});

/// Why the firmware stopped the campaign (the record code of a [`crate::fault::Fault`]), or, in a
/// retry record, what it retried. Codes 1 to 4 and 15 (the analysis statuses and an invalid
/// configuration, which are never written as fault records) are retired and read as `Unknown`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FaultCode {
    /// The contact did not open when the arm was lifted (welded).
    Weld,
    /// The transient recorder did not answer or never completed a capture.
    RecorderSilent,
    /// The transient recorder answered out of protocol or reported an error.
    RecorderError,
    /// The static contact force is outside the allowed range, or the force sensor failed.
    ForceOutOfRange,
    /// The operator stopped the test.
    OperatorStop,
    /// A GP-IB bus error.
    BusError,
    /// A relay or pin did not switch.
    RelayFault,
    /// The record sink refused a record.
    SinkFailed,
    /// The resistance pulse gave no usable volt drop (no current, off scale).
    ResistanceFailed,
    /// The load stayed on longer than allowed, or a relay would have moved under load.
    Interlock,
    /// The transient recorder answered but never triggered.
    RecorderNotTriggered,
    /// The solenoid did not lift the arm.
    SolenoidFailure,
    /// The change-over relay is stuck: the other supply is across the contacts.
    ChangeOverStuck,
    /// No supply across the contacts: the load relays did not close.
    NoSupply,
    /// The contact did not close after the release (the arm did not drop).
    NoMake,
    /// A stop limit of the campaign was reached: the switch's end of life ([`crate::limits`]).
    LimitReached,
    /// A code this firmware does not know.
    Unknown(u8),
}

wire_code!(FaultCode {
    Weld = 5,
    RecorderSilent = 6,
    RecorderError = 7,
    ForceOutOfRange = 8,
    OperatorStop = 9,
    BusError = 10,
    RelayFault = 11,
    SinkFailed = 12,
    ResistanceFailed = 13,
    Interlock = 14,
    RecorderNotTriggered = 16,
    SolenoidFailure = 17,
    ChangeOverStuck = 18,
    NoSupply = 19,
    NoMake = 20,
    LimitReached = 21,
});

impl fmt::Display for FaultCode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FaultCode::Weld => "contact welded (did not open)",
            FaultCode::RecorderSilent => "transient recorder silent",
            FaultCode::RecorderError => "transient recorder error",
            FaultCode::ForceOutOfRange => "contact force out of range",
            FaultCode::OperatorStop => "stopped by the operator",
            FaultCode::BusError => "GP-IB bus error",
            FaultCode::RelayFault => "relay fault",
            FaultCode::SinkFailed => "record sink failed",
            FaultCode::ResistanceFailed => "resistance measurement failed",
            FaultCode::Interlock => "interlock tripped",
            FaultCode::RecorderNotTriggered => "transient recorder did not trigger",
            FaultCode::SolenoidFailure => "solenoid did not lift the arm",
            FaultCode::ChangeOverStuck => {
                "change-over relay stuck (wrong supply across the contacts)"
            }
            FaultCode::NoSupply => "no supply across the contacts (load relays did not close)",
            FaultCode::NoMake => "contact did not close (the arm did not drop)",
            FaultCode::LimitReached => "a stop limit was reached (end of life)",
            FaultCode::Unknown(c) => return write!(f, "unknown fault {c}"),
        })
    }
}

/// Why a campaign ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EndReason {
    /// All cycles done.
    Completed,
    /// The operator stopped it.
    OperatorStop,
    /// A fault stopped it (the last [`FaultCode`] record says which).
    Fault,
    /// A stop limit was reached: the switch's end of life (the verdict record says which).
    LimitReached,
    /// A code this firmware does not know.
    Unknown(u8),
}

wire_code!(EndReason {
    Completed = 0,
    OperatorStop = 1,
    Fault = 2,
    LimitReached = 3,
});

impl SupplyKind {
    /// The wire code (0 signal, 1 d.c., 2 a.c.).
    pub const fn code(self) -> u8 {
        match self {
            SupplyKind::Signal => 0,
            SupplyKind::Dc => 1,
            SupplyKind::Ac => 2,
        }
    }
    /// The supply of a wire code; `None` for an unlisted code (the set of supplies is closed).
    pub const fn from_code(c: u8) -> Option<Self> {
        match c {
            0 => Some(SupplyKind::Signal),
            1 => Some(SupplyKind::Dc),
            2 => Some(SupplyKind::Ac),
            _ => None,
        }
    }
}

impl Serialize for SupplyKind {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u8(self.code())
    }
}

impl<'de> Deserialize<'de> for SupplyKind {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let c = u8::deserialize(d)?;
        SupplyKind::from_code(c).ok_or_else(|| {
            serde::de::Error::invalid_value(
                serde::de::Unexpected::Unsigned(c as u64),
                &"a supply code 0..=2",
            )
        })
    }
}

impl fmt::Display for SupplyKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SupplyKind::Signal => "signal",
            SupplyKind::Dc => "dc",
            SupplyKind::Ac => "ac",
        })
    }
}
