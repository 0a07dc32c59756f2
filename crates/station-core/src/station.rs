//! The station's I/O bundle, its timing and limits, and the faults that stop a campaign.
//!
//! [`Io`] holds everything a board provides: the guarded output lines ([`crate::safety::Outputs`]),
//! the contact-status input, the transient recorder (the DL1080 over GP-IB, through
//! [`crate::recorder::Recorder`]), the static force sensor and the record sink. The experiment state
//! machines ([`crate::exp1::Exp1`], [`crate::exp2::Exp2`]) borrow it on every `poll`, so the board
//! code keeps ownership and can reach its peripherals between polls.
//!
//! ```
//! use station_core::station::{Timing, Fault};
//! use station_core::time::Duration;
//! let t = Timing::default();
//! assert!(t.lift_settle < t.open_timeout);
//! assert!(Fault::OperatorStop.stops_campaign());
//! assert_eq!(Fault::OperatorStop.code(), 8);
//! ```
//!
//! # Contract
//! Which outcomes stop a campaign and which do not:
//! - **Per operation** (recorded in the operation's record, the campaign goes on): the analysis
//!   statuses of a captured make: no impact in the record, still bouncing at its end, zero trace,
//!   arc beyond the record. They describe one transient, not the station. A GP-IB bus error within
//!   the operation's retry budget ([`Timing::bus_retries`]) is retried and leaves a retry record.
//! - **Campaign-stopping** ([`Fault`]): the contact did not open after the lift (a weld, or a
//!   solenoid that did not lift the arm: the load cell tells them apart), no supply or the wrong
//!   supply across the open contacts (a stuck relay), the contact did not close after the release,
//!   the recorder does not answer or errs (a bus error past the budget), the recorder did not
//!   trigger, the static force is out of range or unreadable, operator stop, a pin error, an
//!   interlock that had to act, a record that does not fit its frame, a failing record sink.
//!   Before the machine reports a `Fault` it has driven every output to the safe state (load first) and
//!   written a fault record (except when the sink itself failed).

use crate::config::InvalidField;
use crate::hal;
use crate::record::{FaultKind, Record};
use crate::recorder::{Recorder, RecorderErrorKind};
use crate::safety::{Circuit, Line, Outputs, SafetyError};
use crate::time::{Duration, Instant};
use core::fmt;
use embedded_hal::digital::{InputPin, OutputPin};

/// Everything a board provides to the experiments.
#[derive(Debug)]
pub struct Io<S, L, C, P, K, R, F, W> {
    /// The guarded output lines.
    pub outputs: Outputs<S, L, C, P>,
    /// The contact-status input (high = contact closed).
    pub contact: K,
    /// The transient recorder.
    pub recorder: R,
    /// The static force sensor.
    pub force: F,
    /// Where framed records go.
    pub sink: W,
}

/// An [`Io`] whose parts implement what the firmware drives: pins, recorder, force sensor, sink.
///
/// Implemented for every such `Io` (and nothing else), so generic firmware code can take one
/// `B: Board` instead of spelling out the eight bounds; [`Board::io`] gives the bundle back.
pub trait Board {
    /// The solenoid line.
    type S: OutputPin;
    /// The load relay line.
    type L: OutputPin;
    /// The change-over relay line.
    type C: OutputPin;
    /// The probe relay line.
    type P: OutputPin;
    /// The contact-status input.
    type K: InputPin;
    /// The transient recorder.
    type R: Recorder;
    /// The static force sensor.
    type F: hal::ForceSensor;
    /// The record sink.
    type W: hal::RecordSink;
    /// The bundle.
    fn io(&mut self) -> &mut BoardIo<Self>;
}

/// The [`Io`] type of a [`Board`].
pub type BoardIo<B> = Io<
    <B as Board>::S,
    <B as Board>::L,
    <B as Board>::C,
    <B as Board>::P,
    <B as Board>::K,
    <B as Board>::R,
    <B as Board>::F,
    <B as Board>::W,
>;

impl<S, L, C, P, K, R, F, W> Board for Io<S, L, C, P, K, R, F, W>
where
    S: OutputPin,
    L: OutputPin,
    C: OutputPin,
    P: OutputPin,
    K: InputPin,
    R: Recorder,
    F: hal::ForceSensor,
    W: hal::RecordSink,
{
    type S = S;
    type L = L;
    type C = C;
    type P = P;
    type K = K;
    type R = R;
    type F = F;
    type W = W;
    fn io(&mut self) -> &mut Self {
        self
    }
}

/// What `poll` asks for next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wake {
    /// Poll again at (or after) this instant; polling earlier is harmless.
    At(Instant),
    /// The campaign has completed; all outputs are safe and every record is written.
    Finished,
}

/// Timing of the per-operation sequence and the station's limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Wait after energising the solenoid before the contact-open check.
    pub lift_settle: Duration,
    /// Give up waiting for the contact to open after the lift (weld) after this long.
    pub open_timeout: Duration,
    /// Wait after a relay change before the load goes on.
    pub relay_settle: Duration,
    /// Wait after the load goes on before the recorder is armed.
    pub power_settle: Duration,
    /// Give up on the recorder (recorder silent) when arming takes longer than this.
    pub arm_timeout: Duration,
    /// Give up on the recorder (recorder silent) when loading settings, a status query or reading
    /// one channel takes longer than this.
    pub recorder_timeout: Duration,
    /// Give up on the force sensor when a reading takes longer than this.
    pub force_timeout: Duration,
    /// Give up waiting for the make after the release after this long.
    pub make_timeout: Duration,
    /// Give up waiting for the recorder's capture after the load went off after this long.
    pub capture_timeout: Duration,
    /// Interval of repeated checks (contact status, recorder status, busy peripherals).
    pub poll_interval: Duration,
    /// Extra load on-time allowed beyond the planned one before the interlock acts.
    pub load_margin: Duration,
    /// Length of the d.c. pulse of a contact-resistance measurement.
    pub resistance_pulse: Duration,
    /// Lowest accepted static contact force, newtons.
    pub force_min_n: f32,
    /// Highest accepted static contact force, newtons.
    pub force_max_n: f32,
    /// Longest sample period the auto-ranging widens a recorder profile to (default: the plan's
    /// longest, [`crate::setup::RigConstants::max_period`]).
    pub max_sample_period: Duration,
    /// Transient GP-IB errors retried per operation before the campaign stops (each retry is
    /// reported in a retry record).
    pub bus_retries: u8,
    /// Wait before a retried recorder call.
    pub retry_delay: Duration,
}

impl Default for Timing {
    fn default() -> Self {
        Timing {
            lift_settle: Duration::from_millis(150),
            open_timeout: Duration::from_millis(1_000),
            relay_settle: Duration::from_millis(20),
            power_settle: Duration::from_millis(10),
            arm_timeout: Duration::from_millis(100),
            force_timeout: Duration::from_millis(100),
            recorder_timeout: Duration::from_secs(5),
            make_timeout: Duration::from_millis(500),
            capture_timeout: Duration::from_millis(1_000),
            poll_interval: Duration::from_millis(1),
            load_margin: Duration::from_millis(200),
            resistance_pulse: Duration::from_millis(100),
            force_min_n: 0.2,
            force_max_n: 20.0,
            max_sample_period: crate::setup::RigConstants::MCBRIDE_1986.max_period,
            bus_retries: 3,
            retry_delay: Duration::from_millis(2),
        }
    }
}

impl Timing {
    /// Checks the fields.
    pub fn validate(&self) -> Result<(), InvalidField> {
        if self.poll_interval == Duration::ZERO {
            return Err(InvalidField {
                field: "poll_interval",
                expected: "above zero",
            });
        }
        if self.lift_settle > self.open_timeout {
            return Err(InvalidField {
                field: "lift_settle",
                expected: "at most open_timeout",
            });
        }
        let retrying = self.retry_delay.saturating_mul(self.bus_retries as u64);
        if self.arm_timeout.saturating_add(retrying) >= self.load_margin {
            return Err(InvalidField {
                field: "bus_retries",
                expected: "arm_timeout + bus_retries x retry_delay below load_margin",
            });
        }
        if self.arm_timeout >= self.load_margin {
            return Err(InvalidField {
                field: "arm_timeout",
                expected: "below load_margin",
            });
        }
        if self.make_timeout == Duration::ZERO || self.capture_timeout == Duration::ZERO {
            return Err(InvalidField {
                field: "make_timeout",
                expected: "above zero",
            });
        }
        if self.resistance_pulse == Duration::ZERO {
            return Err(InvalidField {
                field: "resistance_pulse",
                expected: "above zero",
            });
        }
        if self.force_min_n.is_nan()
            || self.force_max_n.is_nan()
            || self.force_min_n > self.force_max_n
        {
            return Err(InvalidField {
                field: "force_min_n",
                expected: "at most force_max_n",
            });
        }
        Ok(())
    }
}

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
        selected: Circuit,
    },
    /// The pre-make check read an open-circuit voltage that is not the selected circuit's: the
    /// other supply is across the contacts (the change-over relay is stuck).
    WrongSupply {
        /// The circuit the firmware selected.
        selected: Circuit,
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
    /// The record sink failed.
    Sink(hal::ErrorKind),
    /// A contact-resistance measurement gave no usable volt drop (no pulse current, off scale).
    ResistanceFailed,
}

impl Fault {
    /// Always true: every `Fault` stops the campaign (per-operation outcomes are analysis statuses).
    pub const fn stops_campaign(&self) -> bool {
        true
    }

    /// A stable numeric code (as written in fault records).
    pub const fn code(&self) -> u8 {
        match self {
            Fault::ContactDidNotOpen => 1,
            Fault::NoMake => 2,
            Fault::RecorderSilent => 3,
            Fault::Recorder(_) => 4,
            Fault::RecorderNotTriggered => 5,
            Fault::ForceOutOfRange { .. } => 6,
            Fault::ForceSensor(_) => 7,
            Fault::OperatorStop => 8,
            Fault::Pin(_) => 9,
            Fault::Interlock(_) => 10,
            Fault::RecordTooLarge => 11,
            Fault::Sink(_) => 12,
            Fault::ResistanceFailed => 13,
            Fault::SolenoidFailure => 14,
            Fault::NoSupply { .. } => 15,
            Fault::WrongSupply { .. } => 16,
        }
    }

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
            Fault::Sink(_) => "sink_failure",
            Fault::ResistanceFailed => "resistance_failed",
            Fault::SolenoidFailure => "solenoid_failure",
            Fault::NoSupply { .. } => "no_supply",
            Fault::WrongSupply { .. } => "wrong_supply",
        }
    }

    /// The fault code of the record layer this fault is written as.
    pub const fn kind(&self) -> FaultKind {
        match self {
            Fault::ContactDidNotOpen => FaultKind::Weld,
            Fault::SolenoidFailure => FaultKind::SolenoidFailure,
            Fault::NoSupply { .. } => FaultKind::NoSupply,
            Fault::WrongSupply { .. } => FaultKind::ChangeOverStuck,
            Fault::NoMake => FaultKind::NoMake,
            Fault::RecorderSilent => FaultKind::RecorderSilent,
            Fault::RecorderNotTriggered => FaultKind::RecorderNotTriggered,
            Fault::Recorder(RecorderErrorKind::Bus) => FaultKind::BusError,
            Fault::Recorder(_) => FaultKind::RecorderError,
            Fault::ForceOutOfRange { .. } | Fault::ForceSensor(_) => FaultKind::ForceOutOfRange,
            Fault::OperatorStop => FaultKind::OperatorStop,
            Fault::Pin(_) => FaultKind::RelayFault,
            Fault::Interlock(_) => FaultKind::Interlock,
            Fault::RecordTooLarge | Fault::Sink(_) => FaultKind::SinkFailed,
            Fault::ResistanceFailed => FaultKind::ResistanceFailed,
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
                selected: Circuit::Resistance,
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
            Fault::Sink(k) => write!(f, "record sink: {k}"),
            Fault::ResistanceFailed => {
                f.write_str("the resistance measurement gave no usable volt drop")
            }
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

/// Why a constructor refused its arguments.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ConfigError(pub InvalidField);

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid configuration: {}", self.0)
    }
}

impl core::error::Error for ConfigError {}

impl From<InvalidField> for ConfigError {
    fn from(e: InvalidField) -> Self {
        ConfigError(e)
    }
}

/// Longest encoded record frame the experiments emit (COBS frame with its terminating zero).
pub const FRAME_LEN: usize = crate::record::MAX_FRAME;

/// Frames the experiments can hold for a sink that is busy.
pub const OUTBOX_FRAMES: usize = 6;

/// Encoded record frames waiting for the record sink, oldest first.
///
/// # Contract
/// Frames leave in the order they were pushed; [`Outbox::drain`] writes as many as the sink takes
/// and stops at the first `WouldBlock`; a sink error is a [`Fault::Sink`] and the frame stays queued.
#[derive(Clone, Debug, Default)]
pub struct Outbox {
    frames: heapless::Deque<heapless::Vec<u8, FRAME_LEN>, OUTBOX_FRAMES>,
}

impl Outbox {
    /// An empty outbox.
    pub const fn new() -> Self {
        Outbox {
            frames: heapless::Deque::new(),
        }
    }

    /// True when nothing waits.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Frames waiting.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Encodes one frame with `encode`, which writes into the buffer it is given and returns the
    /// length used, or `None` when the record does not fit.
    pub fn push_with(
        &mut self,
        encode: impl FnOnce(&mut [u8]) -> Option<usize>,
    ) -> Result<(), Fault> {
        if self.frames.is_full() {
            return Err(Fault::RecordTooLarge);
        }
        let mut buf = [0u8; FRAME_LEN];
        let n = encode(&mut buf).ok_or(Fault::RecordTooLarge)?;
        let frame = heapless::Vec::from_slice(buf.get(..n).ok_or(Fault::RecordTooLarge)?)
            .map_err(|_| Fault::RecordTooLarge)?;
        self.frames
            .push_back(frame)
            .map_err(|_| Fault::RecordTooLarge)
    }

    /// Encodes `record` into a frame at the back of the queue.
    pub fn push(&mut self, record: &Record) -> Result<(), Fault> {
        self.push_with(|buf| crate::record::encode(record, buf).ok().map(|f| f.len()))
    }

    /// Writes waiting frames into `sink`: `Ok(true)` when the outbox is empty afterwards,
    /// `Ok(false)` when the sink is busy.
    pub fn drain<W: hal::RecordSink>(&mut self, sink: &mut W) -> Result<bool, Fault> {
        while let Some(frame) = self.frames.front() {
            match sink.write_record(frame) {
                Ok(()) => {
                    self.frames.pop_front();
                }
                Err(nb::Error::WouldBlock) => return Ok(false),
                Err(nb::Error::Other(e)) => return Err(Fault::Sink(hal::Error::kind(&e))),
            }
        }
        Ok(true)
    }
}
