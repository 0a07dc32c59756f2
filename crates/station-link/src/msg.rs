//! The messages: what the board asks ([`Request`]) and what the host answers ([`Response`]).
//!
//! The board is the client: it sends one request and waits for its response. The host answers
//! every request with exactly one response carrying the request's sequence number. The firmware's
//! poll loop is part of the exchange: the board reports the end of a poll ([`Request::Polled`], or
//! [`Request::Ready`] once the machine is built), and the host's response is the next poll
//! ([`Response::Poll`], the virtual time to poll at) or the end ([`Response::Halt`]).
//!
//! # Contract
//! - Every message encodes into [`crate::frame::MAX_BODY`] bytes: data-carrying fields are bounded
//!   by [`CHUNK`] (longer GP-IB reads come in pieces, [`Request::ReadMore`]).
//! - Enums that may grow decode only the variants of this protocol version; an unknown variant is
//!   a [`crate::frame::FrameError::Body`] (a new variant means a new protocol version).

use serde::{Deserialize, Serialize};
use station_core::campaign::{Status, Wake};
use station_core::spec::{CampaignSpec, BOARD_STOPS};
use station_time::Instant;

pub use crate::wire::{WireFault, WireGpibError};

/// Most data bytes one message carries (a GP-IB write, a piece of a read, a record frame).
pub const CHUNK: usize = 256;

/// A request of the board.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Request<'a> {
    /// The board has booted; answered with [`Response::Start`].
    Hello {
        /// What the board is (free text, at most 64 bytes).
        board: &'a str,
    },
    /// The experiment is built and the outputs are safe; answered with the first poll.
    Ready(Report),
    /// The board could not build the experiment from [`Start`]; answered with [`Response::Ack`].
    SetupFailed {
        /// The field the firmware refused (or what else failed).
        field: &'a str,
    },
    /// Drive an output line; answered with [`Response::Pin`].
    SetPin {
        /// The line.
        line: OutLine,
        /// High (energised) or low.
        high: bool,
    },
    /// Read the contact-status input; answered with [`Response::Level`].
    ReadContact,
    /// One call of `gpib::Controller::poll_op`; answered with [`Response::Gpib`].
    Gpib {
        /// The firmware's `now`.
        now: Instant,
        /// The operation.
        op: GpibOp<'a>,
    },
    /// The bytes of the last completed read from `offset` on; answered with [`Response::Data`].
    ReadMore {
        /// Where the piece starts.
        offset: u32,
    },
    /// One call of `ForceSensor::read_force`; answered with [`Response::Force`].
    ReadForce {
        /// The firmware's `now`.
        now: Instant,
    },
    /// One call of `RecordSink::write_record` (a whole record frame); answered with
    /// [`Response::Record`].
    WriteRecord {
        /// The COBS record frame, terminating zero included.
        frame: &'a [u8],
    },
    /// The poll has ended; answered with the next [`Response::Poll`] or [`Response::Halt`].
    Polled(Report),
    /// What the board measured on itself (sent after [`Response::Halt`] when it measures);
    /// answered with [`Response::Ack`].
    Stats(BoardStats),
}

/// The host's answer.
///
/// `S` is what [`Response::Start`] holds: the [`Start`] itself (the host's side, and the board's
/// answer to `Hello`), or [`StartTag`], which parses the same bytes without the `Start`: the board
/// parses every other response so, and a response on its poll path is a few bytes, not the
/// `Start`'s few hundred (every temporary of one would be on the board's stack).
// `Start` is sent once; boxing it would need a heap on the board.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Response<'a, S = Start> {
    /// What to run.
    Start(S),
    /// Poll the machine at `now`.
    Poll {
        /// Virtual time.
        now: Instant,
        /// Press the operator stop before this poll.
        stop: bool,
        /// The GP-IB controller's `ready_at` now (the board's controller answers it from this).
        bus_ready_at: Option<Instant>,
    },
    /// The campaign is over on the host's side: stop polling.
    Halt,
    /// Acknowledged.
    Ack,
    /// The pin write's result.
    Pin(Result<(), PinError>),
    /// The contact-status level (high = closed).
    Level(Result<bool, PinError>),
    /// The GP-IB operation's result, and the controller's `ready_at` after it.
    Gpib {
        /// The result.
        result: GpibResult<'a>,
        /// `Controller::ready_at` after the call.
        ready_at: Option<Instant>,
    },
    /// A piece of the last read's data.
    Data(&'a [u8]),
    /// The force reading.
    Force(Nb<f32>),
    /// The record sink's result.
    Record(Nb<()>),
    /// The host could not use the request (a malformed frame, a request out of place): send it
    /// again, or give up.
    Nak(NakReason),
}

/// A [`Response::Start`] whose [`Start`] was left unparsed (postcard reads nothing for it, and
/// the bytes after the variant are ignored): see [`Response`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub struct StartTag;

/// Why the host refused a request.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum NakReason {
    /// The frame did not decode (COBS, CRC, truncated, too long, body).
    BadFrame,
    /// The frame is of another protocol version.
    Version,
    /// A request that makes no sense now (e.g. a pin write before `Hello`).
    OutOfPlace,
}

/// A pin error (the pin reported one).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PinError;

/// A non-blocking result.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Nb<T> {
    /// Done.
    Ok(T),
    /// Not yet: call again.
    WouldBlock,
    /// Failed, with the peripheral's `station_core::hal::ErrorKind` as a wire code.
    Err(u8),
}

/// An output line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum OutLine {
    /// The solenoid.
    Solenoid,
    /// The load relays.
    Load,
    /// The change-over relay.
    ChangeOver,
    /// The probe relay.
    Probe,
}

/// Where a GP-IB read stops (`gpib::Terminator`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Until {
    /// EOI.
    Eoi,
    /// EOI or this byte.
    EoiOrByte(u8),
    /// A full buffer.
    Count,
}

/// Why a read stopped (`gpib::ReadEnd`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum End {
    /// EOI.
    Eoi,
    /// The terminator byte.
    Terminator,
    /// The buffer is full.
    Full,
}

/// A GP-IB operation (`gpib::Operation`; addresses are primary addresses 0..=30).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum GpibOp<'a> {
    /// IFC.
    InterfaceClear,
    /// REN.
    RemoteEnable(bool),
    /// Write `data` (at most [`CHUNK`] bytes) to `to`.
    Write {
        /// The board's buffer address: a repeated call of a pending operation names the same
        /// buffer, a new operation (most often) another one, as `gpib::Controller` tells them
        /// apart.
        buf: u32,
        /// Listener.
        to: u8,
        /// Bytes.
        data: &'a [u8],
        /// EOI with the last byte.
        eoi: bool,
    },
    /// Read at most `max` bytes from `from`.
    Read {
        /// The board's buffer address (see `Write`).
        buf: u32,
        /// Talker.
        from: u8,
        /// The board's buffer length.
        max: u32,
        /// Where to stop.
        until: Until,
    },
    /// Serial poll.
    SerialPoll {
        /// Device.
        of: u8,
    },
    /// SDC or DCL.
    DeviceClear(Option<u8>),
    /// GET to these (at most 15).
    Trigger {
        /// The board's list address (see `Write`).
        buf: u32,
        /// The devices.
        to: &'a [u8],
    },
    /// Sample SRQ.
    SrqState,
}

/// A GP-IB operation's result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum GpibResult<'a> {
    /// Done.
    Done,
    /// A read completed: `len` bytes in all, the first of them here (at most [`CHUNK`]); the rest
    /// with [`Request::ReadMore`].
    Read {
        /// Bytes read.
        len: u32,
        /// Why it stopped.
        end: End,
        /// The first bytes.
        first: &'a [u8],
    },
    /// Serial poll status byte.
    Status(u8),
    /// SRQ line.
    Srq(bool),
    /// Not complete yet.
    WouldBlock,
    /// Failed.
    Err(WireGpibError),
}

/// What to run: the campaign's description as the board takes it (at most
/// [`BOARD_STOPS`] stop settings), from which the board's firmware builds its machine
/// ([`station_core::machine`]) exactly as the native runner's firmware does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Start {
    /// The campaign.
    pub spec: CampaignSpec<BOARD_STOPS>,
    /// Measure polls on the board and send [`Request::Stats`] at the end.
    pub measure: bool,
}

/// The machine's state after a poll: its [`Status`] (what the host's runner asks the firmware
/// between polls), the poll's result and the relay changes the board's output guard refused.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The poll's result (`None` for [`Request::Ready`]).
    pub result: Option<PollResult>,
    /// `poll_at()` after the poll.
    pub poll_at: Option<Instant>,
    /// Operations done.
    pub ops_done: u64,
    /// Operations planned.
    pub ops_total: u64,
    /// The operation number now.
    pub op: u32,
    /// The cycle now.
    pub cycle: u32,
    /// Operations recorded.
    pub recorded: u32,
    /// The fault that stopped the machine.
    pub fault: Option<WireFault>,
    /// Relay changes the output guard refused.
    pub refused: u32,
}

impl Report {
    /// The report of a poll that returned `result` (`None` for [`Request::Ready`]), with the
    /// campaign at `status` and `refused` relay changes refused so far.
    pub fn new(result: Option<PollResult>, status: &Status, refused: u32) -> Self {
        Report {
            result,
            poll_at: status.poll_at,
            ops_done: status.ops_done,
            ops_total: status.ops_total,
            op: status.op,
            cycle: status.cycle,
            recorded: status.recorded,
            fault: status.fault.map(Into::into),
            refused,
        }
    }

    /// The campaign's status as the board reported it.
    pub fn status(&self) -> Status {
        Status {
            poll_at: self.poll_at,
            ops_done: self.ops_done,
            ops_total: self.ops_total,
            op: self.op,
            cycle: self.cycle,
            recorded: self.recorded,
            fault: self.fault.map(Into::into),
        }
    }
}

/// What `poll` returned.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum PollResult {
    /// `Ok(Wake::At(t))`.
    At(Instant),
    /// `Ok(Wake::Finished)`.
    Finished,
    /// `Err(fault)`.
    Fault(WireFault),
}

impl PollResult {
    /// From the firmware's result.
    pub fn from_poll(r: &Result<Wake, station_core::fault::Fault>) -> Self {
        match r {
            Ok(Wake::At(t)) => PollResult::At(*t),
            Ok(Wake::Finished) => PollResult::Finished,
            Err(f) => PollResult::Fault(WireFault::from(*f)),
        }
    }
    /// Back to the firmware's result.
    pub fn to_poll(self) -> Result<Wake, station_core::fault::Fault> {
        match self {
            PollResult::At(t) => Ok(Wake::At(t)),
            PollResult::Finished => Ok(Wake::Finished),
            PollResult::Fault(f) => Err(f.into()),
        }
    }
}

/// What the board measured on itself, in its own clock's ticks (see [`BoardStats::tick_hz`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BoardStats {
    /// Tick rate of the board's timer, Hz (0: the board has none).
    pub tick_hz: u32,
    /// Polls.
    pub polls: u64,
    /// Ticks inside polls, link round trips excluded.
    pub poll_ticks: u64,
    /// Polls that analysed a make (the recorded count went up).
    pub analysis_polls: u32,
    /// Ticks of those polls, link round trips excluded.
    pub analysis_ticks: u64,
    /// Most ticks of one analysis poll.
    pub analysis_max_ticks: u32,
    /// Idle polls: polls that made no request at all, or only contact reads.
    pub idle_polls: u64,
    /// Ticks of the idle polls, link round trips excluded.
    pub idle_ticks: u64,
    /// Record frames written.
    pub records: u32,
    /// Ticks of encoding one operation record into its frame, measured once at start.
    pub record_encode_ticks: u32,
    /// Requests sent.
    pub requests: u64,
    /// Requests sent again after a bad or missing response.
    pub resent: u32,
    /// Peak stack use while running (after the machine was built), bytes (painted stack; 0 when
    /// not measured).
    pub stack_peak: u32,
    /// Peak stack use up to the machine's construction (its constructor's temporaries), bytes.
    pub build_stack_peak: u32,
    /// Static RAM (`.data` + `.bss`), bytes.
    pub static_ram: u32,
}
