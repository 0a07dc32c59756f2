//! The host side of the remote HAL link (`station_link`): the firmware runs on a board (QEMU, or a
//! real MCU on a serial port) and this serves its peripherals from the simulation: the output pins
//! (behind their [`crate::faults::StuckRelay`]s) and contact input of [`hal_sim::pins::SimPins`], the simulated GP-IB bus with the DL1080, the load
//! cell and the record sink, all at the virtual instants the runner chooses.
//!
//! [`RemoteFirmware`] stands in for the in-process [`station_core::campaign::Firmware`] inside
//! [`crate::runner::Simulation`] (`Simulation::remote`): each runner step answers the board's
//! outstanding "poll ended" request with the next poll, serves the board's peripheral calls until
//! it reports the end of that poll, and hands the report to the runner. The runner's own order of
//! rig, bus and fault steps is unchanged, so a remote run gives the native run's events.
//!
//! # Contract
//! - Every request gets exactly one response with its sequence number; a request repeated with
//!   the sequence number just answered gets the same response again and is not executed twice.
//! - A frame that does not decode is answered with a NAK; more than [`MAX_BAD_FRAMES`] in a row,
//!   a transport error or no frame for the read timeout of the transport is a [`HostError`],
//!   never a hang or a panic.

use std::fmt;
use std::io::{ErrorKind as IoKind, Read, Write};

use embedded_hal::digital::{InputPin, OutputPin};
use gpib::Controller;
use station_core::campaign::Wake;
use station_core::capture::{Channel, ChannelSettings, Settings, SAMPLES};
use station_core::fault::Fault;
use station_core::hal::{ForceSensor, RecordSink};
use station_link::frame::{self, Accumulator, Fed, FrameError, MAX_FRAME};
use station_link::msg::{
    BoardStats, End, GpibOp, GpibResult, NakReason, Nb, OutLine, Report, Request, Response, Start,
    Until, CHUNK,
};
use station_link::wire::hal_kind;
use station_time::Instant;

use crate::faults::StuckRelay;
use crate::sink::SimSink;
use crate::wiring::{SimRecorder, StationBus};
use hal_sim::load_cell::SimLoadCell;
use hal_sim::pins::SimContact;

/// Bad frames in a row before the host gives up on the board.
pub const MAX_BAD_FRAMES: u32 = 16;

/// Longest GP-IB read the host stages for the board.
pub const MAX_READ: usize = 65_536;

/// A serial transport to a board (a TCP stream to QEMU, a serial port): reads time out with an
/// error of kind `TimedOut` or `WouldBlock`.
pub trait Transport: Read + Write + Send {}
impl<T: Read + Write + Send> Transport for T {}

/// Why the link to the board failed.
#[derive(Debug)]
pub enum HostError {
    /// The transport failed or closed.
    Io(std::io::Error),
    /// No frame came within the transport's read timeout.
    Timeout,
    /// Too many bad frames in a row; the last one's error.
    BadFrames(FrameError),
    /// The board sent a request that does not fit the exchange (what was expected, what came).
    Protocol(String),
    /// The board could not build the campaign's machine.
    Refused(String),
}

impl fmt::Display for HostError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HostError::Io(e) => write!(f, "the link to the board failed: {e}"),
            HostError::Timeout => f.write_str("the board did not answer within the link's timeout"),
            HostError::BadFrames(e) => write!(
                f,
                "the board sent {MAX_BAD_FRAMES} bad frames in a row (last: {e})"
            ),
            HostError::Protocol(what) => write!(f, "link protocol error: {what}"),
            HostError::Refused(what) => write!(f, "the board refused the campaign: {what}"),
        }
    }
}

impl std::error::Error for HostError {}

/// The host's simulated peripherals the board's calls reach.
pub struct HostIo {
    /// Solenoid, load, change-over, probe.
    pub pins: [StuckRelay; 4],
    /// The contact-status input.
    pub contact: SimContact,
    /// The GP-IB bus.
    pub bus: StationBus,
    /// The load cell.
    pub force: SimLoadCell,
    /// The record sink.
    pub sink: SimSink,
}

/// Staging buffers whose address changes exactly when the board's does (the simulated bus tells
/// a repeated call of a pending operation from a new one by the buffer's address).
struct Twin {
    bufs: [Vec<u8>; 2],
    which: usize,
    board: Option<u32>,
}

impl Twin {
    fn new(cap: usize) -> Self {
        Twin {
            bufs: [Vec::with_capacity(cap), Vec::with_capacity(cap)],
            which: 0,
            board: None,
        }
    }
    fn select(&mut self, board_buf: u32, len: usize) -> &mut Vec<u8> {
        if self.board != Some(board_buf) {
            self.board = Some(board_buf);
            self.which ^= 1;
        }
        let b = &mut self.bufs[self.which];
        b.resize(len, 0);
        b
    }
}

/// What one served request was.
enum Served {
    /// A peripheral call, answered.
    Call,
    /// The board ended a poll (or finished setting up).
    Polled(Report),
}

/// The firmware running on a board at the other end of a link.
pub struct RemoteFirmware {
    transport: Box<dyn Transport>,
    io: HostIo,
    rx: Accumulator,
    inbox: std::collections::VecDeque<u8>,
    trigger_lists: [Vec<gpib::Address>; 2],
    measure: bool,
    pending: Vec<u8>,
    /// Sequence number of the request awaiting the next poll.
    poll_seq: u16,
    /// The last response: its sequence number and frame.
    last: Option<(u16, Vec<u8>)>,
    report: Report,
    read: Vec<u8>,
    reads: Twin,
    writes: Twin,
    triggers: Twin,
    stop: bool,
    halted: bool,
    bad: u32,
    stats: Option<BoardStats>,
    board: String,
    error: Option<String>,
}

impl fmt::Debug for RemoteFirmware {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("RemoteFirmware")
            .field("board", &self.board)
            .field("report", &self.report)
            .finish_non_exhaustive()
    }
}

impl RemoteFirmware {
    /// Waits for the board's `Hello`, sends it `start`, and serves its setup until it is ready.
    pub fn connect(
        transport: Box<dyn Transport>,
        start: Start,
        io: HostIo,
    ) -> Result<RemoteFirmware, HostError> {
        let mut fw = RemoteFirmware {
            transport,
            io,
            rx: Accumulator::new(),
            inbox: std::collections::VecDeque::new(),
            trigger_lists: [Vec::with_capacity(16), Vec::with_capacity(16)],
            measure: start.measure,
            pending: Vec::new(),
            poll_seq: 0,
            last: None,
            report: Report {
                result: None,
                poll_at: None,
                ops_done: 0,
                ops_total: 0,
                op: 0,
                cycle: 0,
                recorded: 0,
                fault: None,
                refused: 0,
            },
            read: Vec::new(),
            reads: Twin::new(MAX_READ),
            writes: Twin::new(CHUNK),
            triggers: Twin::new(16),
            stop: false,
            halted: false,
            bad: 0,
            stats: None,
            board: String::new(),
            error: None,
        };
        // Hello first (a board that was already running is told to start over by the Start).
        loop {
            let len = fw.next_frame()?;
            let mut frame = fw.pending[..len].to_vec();
            match frame::decode::<Request<'_>>(&mut frame) {
                Ok((seq, Request::Hello { board })) => {
                    fw.board = board.chars().take(64).collect();
                    fw.respond(seq, &Response::Start(start.clone()))?;
                    break;
                }
                Ok((seq, _)) => {
                    // Anything but Hello before the start: refused, and counted like a bad frame.
                    fw.bad += 1;
                    if fw.bad > MAX_BAD_FRAMES {
                        return Err(HostError::Protocol(
                            "the board sends requests but never Hello".into(),
                        ));
                    }
                    fw.respond(seq, &Response::Nak(NakReason::OutOfPlace))?
                }
                Err(e) => fw.nak(0, e)?,
            }
        }
        loop {
            match fw.serve_one()? {
                Served::Call => {}
                Served::Polled(report) => {
                    fw.report = report;
                    return Ok(fw);
                }
            }
        }
    }

    /// What the board said it is.
    pub fn board(&self) -> &str {
        &self.board
    }

    /// The board's state after its last poll.
    pub fn report(&self) -> &Report {
        &self.report
    }

    /// What the board measured on itself (after [`RemoteFirmware::halt`], when the start asked).
    pub fn stats(&self) -> Option<&BoardStats> {
        self.stats.as_ref()
    }

    /// The link failure that ended the run, if any.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// Presses the operator stop (sent with the next poll).
    pub fn stop(&mut self) {
        self.stop = true;
    }

    /// Polls the board's machine at `now`: the board runs one poll against the host's peripherals.
    /// A link failure is remembered ([`RemoteFirmware::error`]) and ends the machine (no wake).
    pub fn poll(&mut self, now: Instant, bus_ready_at: Option<Instant>) -> Result<Wake, Fault> {
        match self.poll_inner(now, bus_ready_at) {
            Ok(r) => r,
            Err(e) => {
                self.error.get_or_insert(e.to_string());
                self.report.poll_at = None;
                Ok(Wake::Finished)
            }
        }
    }

    fn poll_inner(
        &mut self,
        now: Instant,
        bus_ready_at: Option<Instant>,
    ) -> Result<Result<Wake, Fault>, HostError> {
        if self.error.is_some() || self.halted {
            return Err(HostError::Protocol("the link is closed".into()));
        }
        let stop = std::mem::take(&mut self.stop);
        let seq = self.poll_seq;
        self.respond(
            seq,
            &Response::Poll {
                now,
                stop,
                bus_ready_at,
            },
        )?;
        loop {
            if let Served::Polled(report) = self.serve_one()? {
                self.report = report;
                return match report.result {
                    Some(r) => Ok(r.to_poll()),
                    None => Err(HostError::Protocol("a second Ready".into())),
                };
            }
        }
    }

    /// Tells the board the campaign is over (and collects its measurements when it sends them).
    pub fn halt(&mut self) {
        if self.halted || self.error.is_some() {
            return;
        }
        self.halted = true;
        let seq = self.poll_seq;
        if let Err(e) = self.respond(seq, &Response::Halt) {
            self.error.get_or_insert(e.to_string());
            return;
        }
        // A measuring board sends its statistics; others send nothing more.
        if self.stats_expected() {
            match self.serve_one() {
                Ok(_) => {}
                Err(e) => {
                    self.error.get_or_insert(e.to_string());
                }
            }
        }
    }

    fn stats_expected(&self) -> bool {
        self.measure
    }

    /// Reads the next frame into `pending`; returns its length (0 for an overlong run).
    fn next_frame(&mut self) -> Result<usize, HostError> {
        let mut byte = [0u8; 256];
        loop {
            // Bytes already buffered first.
            while let Some(b) = self.take_buffered() {
                match self.rx.feed(b) {
                    Fed::More => {}
                    Fed::Frame(n) => {
                        self.pending.clear();
                        self.pending.extend_from_slice(self.rx.frame(n));
                        return Ok(n);
                    }
                    Fed::Overflow => {
                        self.pending.clear();
                        return Ok(0);
                    }
                }
            }
            let n = match self.transport.read(&mut byte) {
                Ok(0) => {
                    return Err(HostError::Io(std::io::Error::new(
                        IoKind::UnexpectedEof,
                        "the board closed the link",
                    )))
                }
                Ok(n) => n,
                Err(e) if matches!(e.kind(), IoKind::TimedOut | IoKind::WouldBlock) => {
                    return Err(HostError::Timeout)
                }
                Err(e) if e.kind() == IoKind::Interrupted => continue,
                Err(e) => return Err(HostError::Io(e)),
            };
            self.inbox.extend(&byte[..n]);
        }
    }

    fn take_buffered(&mut self) -> Option<u8> {
        self.inbox.pop_front()
    }

    fn respond(&mut self, seq: u16, resp: &Response<'_>) -> Result<(), HostError> {
        let mut buf = [0u8; MAX_FRAME];
        let frame = frame::encode(resp, seq, &mut buf)
            .map_err(|e| HostError::Protocol(format!("response does not fit a frame: {e}")))?;
        self.transport.write_all(frame).map_err(HostError::Io)?;
        self.transport.flush().map_err(HostError::Io)?;
        self.last = Some((seq, frame.to_vec()));
        Ok(())
    }

    fn nak(&mut self, seq: u16, e: FrameError) -> Result<(), HostError> {
        self.bad += 1;
        if self.bad > MAX_BAD_FRAMES {
            return Err(HostError::BadFrames(e));
        }
        let reason = match e {
            FrameError::Version { .. } => NakReason::Version,
            _ => NakReason::BadFrame,
        };
        self.respond(seq, &Response::Nak(reason))
    }

    /// Reads one request and answers it (or, for the end of a poll, keeps it for the next poll).
    fn serve_one(&mut self) -> Result<Served, HostError> {
        loop {
            let len = self.next_frame()?;
            let mut frame = std::mem::take(&mut self.pending);
            frame.truncate(len);
            let r = if len == 0 {
                Err(FrameError::TooLong)
            } else {
                frame::decode::<Request<'_>>(&mut frame)
            };
            let served = match r {
                Err(e) => {
                    self.nak(0, e)?;
                    None
                }
                Ok((seq, req)) => {
                    self.bad = 0;
                    if let Some((last, bytes)) = &self.last {
                        if *last == seq {
                            // A repeat: the board did not get our answer.
                            let bytes = bytes.clone();
                            self.transport.write_all(&bytes).map_err(HostError::Io)?;
                            self.transport.flush().map_err(HostError::Io)?;
                            self.pending = frame;
                            continue;
                        }
                    }
                    Some(self.execute(seq, req)?)
                }
            };
            self.pending = frame;
            if let Some(s) = served {
                return Ok(s);
            }
        }
    }

    fn execute(&mut self, seq: u16, req: Request<'_>) -> Result<Served, HostError> {
        let resp = match req {
            Request::Hello { .. } => {
                return Err(HostError::Protocol(
                    "the board started over (Hello in the middle of a campaign)".into(),
                ))
            }
            Request::SetupFailed { field } => {
                self.respond(seq, &Response::Ack)?;
                return Err(HostError::Refused(field.chars().take(64).collect()));
            }
            Request::Ready(report) | Request::Polled(report) => {
                self.poll_seq = seq;
                return Ok(Served::Polled(report));
            }
            Request::Stats(s) => {
                self.stats = Some(s);
                Response::Ack
            }
            Request::SetPin { line, high } => {
                let pin = &mut self.io.pins[match line {
                    OutLine::Solenoid => 0,
                    OutLine::Load => 1,
                    OutLine::ChangeOver => 2,
                    OutLine::Probe => 3,
                }];
                let r = if high { pin.set_high() } else { pin.set_low() };
                Response::Pin(r.map_err(|_| station_link::msg::PinError))
            }
            Request::ReadContact => Response::Level(
                self.io
                    .contact
                    .is_high()
                    .map_err(|_| station_link::msg::PinError),
            ),
            Request::ReadForce { now } => Response::Force(match self.io.force.read_force(now) {
                Ok(f) => Nb::Ok(f),
                Err(nb::Error::WouldBlock) => Nb::WouldBlock,
                Err(nb::Error::Other(k)) => Nb::Err(hal_kind(k)),
            }),
            Request::WriteRecord { frame } => {
                Response::Record(match self.io.sink.write_record(frame) {
                    Ok(()) => Nb::Ok(()),
                    Err(nb::Error::WouldBlock) => Nb::WouldBlock,
                    Err(nb::Error::Other(k)) => Nb::Err(hal_kind(k)),
                })
            }
            Request::ReadMore { offset } => {
                let from = (offset as usize).min(self.read.len());
                let to = (from + CHUNK).min(self.read.len());
                let data = self.read[from..to].to_vec();
                return self
                    .respond(seq, &Response::Data(&data))
                    .map(|_| Served::Call);
            }
            Request::Gpib { now, op } => {
                let (result, first) = self.gpib(now, op);
                let ready_at = self.io.bus.ready_at();
                let result = match result {
                    GpibResult::Read { len, end, .. } => GpibResult::Read {
                        len,
                        end,
                        first: &first,
                    },
                    other => other,
                };
                return self
                    .respond(seq, &Response::Gpib { result, ready_at })
                    .map(|_| Served::Call);
            }
        };
        self.respond(seq, &resp)?;
        Ok(Served::Call)
    }

    /// Runs one `poll_op` on the host's bus; a completed read's data is kept for `ReadMore`.
    fn gpib(&mut self, now: Instant, op: GpibOp<'_>) -> (GpibResult<'static>, Vec<u8>) {
        let addr = |a: u8| gpib::Address::new(a);
        let bus = |s: &mut Self, mut op: gpib::Operation<'_>| Some(s.io.bus.poll_op(now, &mut op));
        let result = match op {
            GpibOp::InterfaceClear => bus(self, gpib::Operation::InterfaceClear),
            GpibOp::RemoteEnable(on) => bus(self, gpib::Operation::RemoteEnable(on)),
            GpibOp::Write { buf, to, data, eoi } => self.gpib_write(now, buf, to, data, eoi),
            GpibOp::Read {
                buf,
                from,
                max,
                until,
            } => self.gpib_read(now, buf, from, max, until),
            GpibOp::SerialPoll { of } => {
                addr(of).and_then(|of| bus(self, gpib::Operation::SerialPoll { of }))
            }
            GpibOp::DeviceClear(None) => bus(self, gpib::Operation::DeviceClear(None)),
            GpibOp::DeviceClear(Some(a)) => {
                addr(a).and_then(|a| bus(self, gpib::Operation::DeviceClear(Some(a))))
            }
            GpibOp::Trigger { buf, to } => self.gpib_trigger(now, buf, to),
            GpibOp::SrqState => bus(self, gpib::Operation::SrqState),
        };
        match result {
            Some(r) => self.wire_result(r),
            None => (GpibResult::Err(gpib::ErrorKind::Other.into()), Vec::new()),
        }
    }

    /// A write of `data` to `to`, staged in the board's buffer `buf`'s twin (`None`: a bad
    /// address or length).
    fn gpib_write(
        &mut self,
        now: Instant,
        buf: u32,
        to: u8,
        data: &[u8],
        eoi: bool,
    ) -> Option<nb::Result<gpib::Completion, gpib::ErrorKind>> {
        let (Some(to), true) = (gpib::Address::new(to), data.len() <= CHUNK) else {
            return None;
        };
        let staged = self.writes.select(buf, data.len());
        staged.copy_from_slice(data);
        let staged: &[u8] = staged;
        let mut op = gpib::Operation::Write {
            to,
            data: staged,
            eoi,
        };
        Some(self.io.bus.poll_op(now, &mut op))
    }

    /// A read of at most `max` bytes from `from` into the twin of the board's buffer `buf`; a
    /// completed read's bytes are kept for `ReadMore` (`None`: a bad address or length).
    fn gpib_read(
        &mut self,
        now: Instant,
        buf: u32,
        from: u8,
        max: u32,
        until: Until,
    ) -> Option<nb::Result<gpib::Completion, gpib::ErrorKind>> {
        let (Some(from), true) = (gpib::Address::new(from), (max as usize) <= MAX_READ) else {
            return None;
        };
        let staged = self.reads.select(buf, max as usize);
        let until = match until {
            Until::Eoi => gpib::Terminator::Eoi,
            Until::EoiOrByte(b) => gpib::Terminator::EoiOrByte(b),
            Until::Count => gpib::Terminator::Count,
        };
        let mut op = gpib::Operation::Read {
            from,
            buf: staged,
            until,
        };
        let r = self.io.bus.poll_op(now, &mut op);
        if let Ok(gpib::Completion::Read(d)) = &r {
            let n = d.len.min(staged.len());
            self.read = staged[..n].to_vec();
        }
        Some(r)
    }

    /// A group execute trigger to `to`, the list staged in the twin of the board's list `buf`
    /// (`None`: a bad address).
    fn gpib_trigger(
        &mut self,
        now: Instant,
        buf: u32,
        to: &[u8],
    ) -> Option<nb::Result<gpib::Completion, gpib::ErrorKind>> {
        let list = to
            .iter()
            .map(|a| gpib::Address::new(*a))
            .collect::<Option<Vec<_>>>()?;
        // The staged list's address follows the board's (see `Twin`).
        let _ = self.triggers.select(buf, 0);
        let which = self.triggers.which;
        let slot = &mut self.trigger_lists[which];
        slot.clear();
        slot.extend_from_slice(&list);
        let slot: &[gpib::Address] = slot;
        Some(
            self.io
                .bus
                .poll_op(now, &mut gpib::Operation::Trigger(slot)),
        )
    }

    /// A bus operation's result as the wire gives it, with the first bytes of a completed read.
    fn wire_result(
        &self,
        result: nb::Result<gpib::Completion, gpib::ErrorKind>,
    ) -> (GpibResult<'static>, Vec<u8>) {
        match result {
            Ok(gpib::Completion::Done) => (GpibResult::Done, Vec::new()),
            Ok(gpib::Completion::Status(s)) => (GpibResult::Status(s), Vec::new()),
            Ok(gpib::Completion::Srq(s)) => (GpibResult::Srq(s), Vec::new()),
            Ok(gpib::Completion::Read(d)) => {
                let first = self.read[..self.read.len().min(CHUNK)].to_vec();
                (
                    GpibResult::Read {
                        len: u32::try_from(self.read.len()).unwrap_or(u32::MAX),
                        end: match d.end {
                            gpib::ReadEnd::Eoi => End::Eoi,
                            gpib::ReadEnd::Terminator => End::Terminator,
                            gpib::ReadEnd::Full => End::Full,
                        },
                        first: &[],
                    },
                    first,
                )
            }
            Err(nb::Error::WouldBlock) => (GpibResult::WouldBlock, Vec::new()),
            Err(nb::Error::Other(k)) => (GpibResult::Err(k.into()), Vec::new()),
        }
    }
}

/// The simulated DL1080's stores and panel as settings (for a remote firmware's traces).
pub(crate) fn recorder_capture(
    bus: &gpib::sim::SharedBus,
    loaded: Option<&Settings>,
) -> Option<(Settings, [[u8; SAMPLES]; 2])> {
    let mut bus = bus.borrow_mut();
    let d = bus
        .device_mut::<SimRecorder>(gpib::Address::new(crate::wiring::RECORDER_ADDRESS)?)?
        .inner();
    let mut stores = [[0u8; SAMPLES]; 2];
    for (ch, s) in stores.iter_mut().enumerate() {
        s.copy_from_slice(d.store(ch)?.get(..SAMPLES)?);
    }
    let panel = d.panel();
    let channel = |ch: usize| ChannelSettings {
        range_v: station_core::dl1080::profile::RANGES_V[panel.range[ch] as usize],
        offset_v: panel.offset_v(ch),
    };
    let mut settings = *loaded.unwrap_or(&Settings {
        channels: [channel(0), channel(1)],
        sample_period: panel.period_duration(),
        trigger_source: Channel::One,
        trigger_slope: station_core::capture::Slope::Rising,
        trigger_level_v: 0.0,
        pretrigger_samples: panel.pretrigger,
    });
    settings.channels = [channel(0), channel(1)];
    settings.sample_period = panel.period_duration();
    settings.pretrigger_samples = panel.pretrigger;
    Some((settings, stores))
}
