//! The board side: a link client over any serial transport (`embedded_io::Read + Write`), the
//! station's peripherals as remote procedure calls over it (pins, contact input, a
//! `gpib::Controller`, the force sensor, the record sink), and [`run`], the firmware's main loop
//! in virtual time: the host says when to poll, the board polls station-core's machine and reports.
//!
//! ```ignore
//! let link = core::cell::RefCell::new(Client::new(uart, probe));
//! // The machine (about 10 KiB with its channel stores): a `static` of the board's.
//! let slot: &'static mut Option<Machine> = ..;
//! match station_link::board::run(&link, "my-board", slot) {
//!     Ok(()) => exit(0),             // the host halted the campaign
//!     Err(e) => { report(e); exit(1) } // the link failed: the outputs were driven safe first
//! }
//! ```
//!
//! # Contract
//! - One request at a time; each waits for the response with its sequence number. A bad frame or a
//!   [`Response::Nak`] makes the client send the same request again (same sequence number, so the
//!   host answers a repeat from its cache and does not execute it twice), at most [`RESENDS`] times;
//!   responses with another sequence number are skipped, at most [`STALE`] of them.
//! - A link failure inside a poll is reported to the firmware as its peripheral's error (so it
//!   drives the outputs safe), remembered, and returned by [`run`] after that poll.
//! - Nothing here panics or allocates; the transport's `read` may block (a board whose host can
//!   vanish gives its transport a timeout that returns an error).

use core::cell::RefCell;
use core::fmt;

use core::borrow::BorrowMut;
use embedded_hal::digital::{ErrorKind as PinKind, ErrorType as PinErrorType, InputPin, OutputPin};
use embedded_io::{Read, Write};
use serde::Deserialize;
use station_core::board::Io;
use station_core::capture::{Stores, SAMPLES, ZERO_CODE};
use station_core::hal;
use station_core::safety::Outputs;
use station_time::Instant;

use crate::frame::{self, Accumulator, Fed, FrameError, MAX_FRAME};
use crate::msg::{
    BoardStats, NakReason, Nb, OutLine, PollResult, Report, Request, Response, Start, StartTag,
    CHUNK,
};
use station_core::board::Board;
use station_core::campaign::{Firmware, Status, Wake};
use station_core::fault::Fault;
use station_core::machine::Machine;

/// Times a request is sent again after a bad frame or a NAK.
pub const RESENDS: u32 = 3;
/// Responses with another sequence number skipped before the exchange fails.
pub const STALE: u32 = 8;

/// Why the link failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinkError {
    /// The transport failed (read, write or flush), or ended.
    Io,
    /// The last response did not decode, after every resend.
    Frame(FrameError),
    /// The host refused the request, after every resend.
    Nak(NakReason),
    /// Too many responses for other requests.
    Stale,
    /// The host answered with a response that does not fit the request.
    Unexpected,
    /// The request does not fit a frame.
    TooLong,
}

impl fmt::Display for LinkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LinkError::Io => f.write_str("the serial transport failed"),
            LinkError::Frame(e) => write!(f, "bad response frame: {e}"),
            LinkError::Nak(r) => write!(f, "the host refused the request: {r:?}"),
            LinkError::Stale => f.write_str("too many responses to other requests"),
            LinkError::Unexpected => f.write_str("a response that does not answer the request"),
            LinkError::TooLong => f.write_str("a request too long for a frame"),
        }
    }
}

impl core::error::Error for LinkError {}

/// What a board can measure on itself (all optional).
pub trait Probe {
    /// Tick rate of [`Probe::ticks`], Hz (0 = no timer).
    fn tick_hz(&self) -> u32 {
        0
    }
    /// A free-running tick counter.
    fn ticks(&mut self) -> u64 {
        0
    }
    /// Peak stack use so far, bytes.
    fn stack_peak(&mut self) -> u32 {
        0
    }
    /// Starts the peak over (paints the unused stack again): [`run`] calls it once the machine is
    /// built, so the running peak is told from the construction's.
    fn restart_stack_peak(&mut self) {}
    /// `.data` + `.bss`, bytes.
    fn static_ram(&self) -> u32 {
        0
    }
}

/// A board that measures nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoProbe;
impl Probe for NoProbe {}

/// The board's end of the link.
pub struct Client<T, P> {
    transport: T,
    probe: P,
    seq: u16,
    tx: [u8; MAX_FRAME],
    rx: Accumulator,
    bus_ready_at: Option<Instant>,
    failed: Option<LinkError>,
    io_ticks: u64,
    busy_requests: u32,
    stats: BoardStats,
}

impl<T: Read + Write, P: Probe> Client<T, P> {
    /// A client over `transport`.
    pub fn new(transport: T, probe: P) -> Self {
        let stats = BoardStats {
            tick_hz: probe.tick_hz(),
            static_ram: probe.static_ram(),
            ..BoardStats::default()
        };
        Client {
            transport,
            probe,
            seq: 0,
            tx: [0; MAX_FRAME],
            rx: Accumulator::new(),
            bus_ready_at: None,
            failed: None,
            io_ticks: 0,
            busy_requests: 0,
            stats,
        }
    }

    /// Counts one poll of `ticks` in the statistics: an analysis poll when it `analysed` (recorded
    /// a make), an idle one when it sent no request but contact reads.
    fn count_poll(&mut self, ticks: u64, analysed: bool) {
        self.stats.polls += 1;
        self.stats.poll_ticks += ticks;
        if analysed {
            self.stats.analysis_polls += 1;
            self.stats.analysis_ticks += ticks;
            self.stats.analysis_max_ticks = self
                .stats
                .analysis_max_ticks
                .max(u32::try_from(ticks).unwrap_or(u32::MAX));
        } else if self.busy_requests == 0 {
            self.stats.idle_polls += 1;
            self.stats.idle_ticks += ticks;
        }
    }

    /// The first link failure since the last [`Client::take_failure`].
    pub fn take_failure(&mut self) -> Option<LinkError> {
        self.failed.take()
    }

    fn read_frame(&mut self) -> Result<Result<usize, FrameError>, LinkError> {
        let mut byte = [0u8; 1];
        loop {
            match self.transport.read(&mut byte) {
                Ok(0) | Err(_) => return Err(LinkError::Io),
                Ok(_) => {}
            }
            match self.rx.feed(byte[0]) {
                Fed::More => {}
                Fed::Frame(n) => return Ok(Ok(n)),
                Fed::Overflow => return Ok(Err(FrameError::TooLong)),
            }
        }
    }

    /// Sends `req` and waits for its response (a [`Response::Start`] comes without its `Start`:
    /// [`Client::call_as`] parses that).
    pub fn call(&mut self, req: &Request<'_>) -> Result<Response<'_, StartTag>, LinkError> {
        self.call_as(req)
    }

    /// [`Client::call`], with the response's [`Response::Start`] holding an `S`.
    pub fn call_as<'s, S: Deserialize<'s>>(
        &'s mut self,
        req: &Request<'_>,
    ) -> Result<Response<'s, S>, LinkError> {
        if !matches!(
            req,
            Request::ReadContact | Request::Polled(_) | Request::Ready(_)
        ) {
            self.busy_requests += 1;
        }
        let t0 = self.probe.ticks();
        let r = self.exchange(req);
        self.io_ticks += self.probe.ticks().wrapping_sub(t0);
        let body = match r {
            Ok(body) => body,
            Err(e) => {
                self.failed.get_or_insert(e);
                return Err(e);
            }
        };
        frame::parse(&self.rx.frame(body.end)[body]).map_err(LinkError::Frame)
    }

    fn exchange(&mut self, req: &Request<'_>) -> Result<core::ops::Range<usize>, LinkError> {
        self.seq = self.seq.wrapping_add(1);
        self.stats.requests += 1;
        let len = frame::encode(req, self.seq, &mut self.tx)
            .map_err(|_| LinkError::TooLong)?
            .len();
        let mut sends = 0;
        let mut stale = 0;
        'send: loop {
            let out = self.tx.get(..len).ok_or(LinkError::TooLong)?;
            self.transport.write_all(out).map_err(|_| LinkError::Io)?;
            self.transport.flush().map_err(|_| LinkError::Io)?;
            loop {
                let bad = match self.read_frame()? {
                    Err(e) => Some(LinkError::Frame(e)),
                    Ok(n) => match frame::unframe(self.rx.frame(n)) {
                        Err(e) => Some(LinkError::Frame(e)),
                        Ok((seq, body)) => {
                            let f = self.rx.frame(n);
                            match frame::parse::<Response<'_, StartTag>>(&f[body.clone()]) {
                                Err(e) => Some(LinkError::Frame(e)),
                                Ok(Response::Nak(r)) => Some(LinkError::Nak(r)),
                                Ok(_) if seq != self.seq => {
                                    stale += 1;
                                    if stale > STALE {
                                        return Err(LinkError::Stale);
                                    }
                                    None
                                }
                                Ok(_) => return Ok(body),
                            }
                        }
                    },
                };
                if let Some(e) = bad {
                    sends += 1;
                    if sends > RESENDS {
                        return Err(e);
                    }
                    self.stats.resent += 1;
                    continue 'send;
                }
            }
        }
    }
}

/// The shared client the peripherals call through.
pub type Link<T, P> = RefCell<Client<T, P>>;

fn with<T: Read + Write, P: Probe, R>(
    link: &Link<T, P>,
    req: &Request<'_>,
    f: impl FnOnce(Response<'_, StartTag>) -> Option<R>,
) -> Option<R> {
    let mut c = link.try_borrow_mut().ok()?;
    let r = c.call(req).ok().and_then(f);
    if r.is_none() {
        c.failed.get_or_insert(LinkError::Unexpected);
    }
    r
}

/// An output line served by the host.
pub struct RemotePin<'a, T, P> {
    link: &'a Link<T, P>,
    line: OutLine,
}

impl<T, P> PinErrorType for RemotePin<'_, T, P> {
    type Error = PinKind;
}

impl<T: Read + Write, P: Probe> RemotePin<'_, T, P> {
    fn set(&mut self, high: bool) -> Result<(), PinKind> {
        let req = Request::SetPin {
            line: self.line,
            high,
        };
        match with(self.link, &req, |r| match r {
            Response::Pin(r) => Some(r),
            _ => None,
        }) {
            Some(Ok(())) => Ok(()),
            _ => Err(PinKind::Other),
        }
    }
}

impl<T: Read + Write, P: Probe> OutputPin for RemotePin<'_, T, P> {
    fn set_low(&mut self) -> Result<(), PinKind> {
        self.set(false)
    }
    fn set_high(&mut self) -> Result<(), PinKind> {
        self.set(true)
    }
}

/// The contact-status input served by the host.
pub struct RemoteContact<'a, T, P> {
    link: &'a Link<T, P>,
}

impl<T, P> PinErrorType for RemoteContact<'_, T, P> {
    type Error = PinKind;
}

impl<T: Read + Write, P: Probe> InputPin for RemoteContact<'_, T, P> {
    fn is_high(&mut self) -> Result<bool, PinKind> {
        match with(self.link, &Request::ReadContact, |r| match r {
            Response::Level(l) => Some(l),
            _ => None,
        }) {
            Some(Ok(level)) => Ok(level),
            _ => Err(PinKind::Other),
        }
    }
    fn is_low(&mut self) -> Result<bool, PinKind> {
        self.is_high().map(|h| !h)
    }
}

/// The force sensor served by the host.
pub struct RemoteForce<'a, T, P> {
    link: &'a Link<T, P>,
}

impl<T, P> hal::ErrorType for RemoteForce<'_, T, P> {
    type Error = hal::ErrorKind;
}

fn nb_of<V>(r: Option<Nb<V>>) -> nb::Result<V, hal::ErrorKind> {
    match r {
        Some(Nb::Ok(v)) => Ok(v),
        Some(Nb::WouldBlock) => Err(nb::Error::WouldBlock),
        Some(Nb::Err(k)) => Err(nb::Error::Other(crate::wire::hal_kind_of(k))),
        None => Err(nb::Error::Other(hal::ErrorKind::NoResponse)),
    }
}

impl<T: Read + Write, P: Probe> hal::ForceSensor for RemoteForce<'_, T, P> {
    fn read_force(&mut self, now: Instant) -> nb::Result<f32, hal::ErrorKind> {
        nb_of(with(self.link, &Request::ReadForce { now }, |r| match r {
            Response::Force(f) => Some(f),
            _ => None,
        }))
    }
}

/// The record sink served by the host.
pub struct RemoteSink<'a, T, P> {
    link: &'a Link<T, P>,
}

impl<T, P> hal::ErrorType for RemoteSink<'_, T, P> {
    type Error = hal::ErrorKind;
}

impl<T: Read + Write, P: Probe> hal::RecordSink for RemoteSink<'_, T, P> {
    fn write_record(&mut self, frame: &[u8]) -> nb::Result<(), hal::ErrorKind> {
        if frame.len() > CHUNK {
            return Err(nb::Error::Other(hal::ErrorKind::Other));
        }
        let r = nb_of(with(
            self.link,
            &Request::WriteRecord { frame },
            |r| match r {
                Response::Record(f) => Some(f),
                _ => None,
            },
        ));
        if r.is_ok() {
            if let Ok(mut c) = self.link.try_borrow_mut() {
                c.stats.records += 1;
            }
        }
        r
    }
}

/// The GP-IB controller whose bus is the host's.
pub struct RemoteBus<'a, T, P> {
    link: &'a Link<T, P>,
}

impl<T, P> gpib::ErrorType for RemoteBus<'_, T, P> {
    type Error = gpib::ErrorKind;
}

impl<T: Read + Write, P: Probe> gpib::Controller for RemoteBus<'_, T, P> {
    fn poll_op(
        &mut self,
        now: Instant,
        op: &mut gpib::Operation<'_>,
    ) -> nb::Result<gpib::Completion, gpib::ErrorKind> {
        let other = nb::Error::Other(gpib::ErrorKind::Other);
        let mut list = [0u8; 15];
        let wire = wire_op(op, &mut list).ok_or(other)?;
        let Ok(mut c) = self.link.try_borrow_mut() else {
            return Err(other);
        };
        let (done, ready_at) = match c.call(&Request::Gpib { now, op: wire }) {
            Ok(Response::Gpib { result, ready_at }) => (completion(result, op), ready_at),
            Ok(_) => {
                c.failed.get_or_insert(LinkError::Unexpected);
                return Err(other);
            }
            Err(_) => return Err(other),
        };
        c.bus_ready_at = ready_at;
        if let (Ok(gpib::Completion::Read(d)), gpib::Operation::Read { buf, .. }) = (&done, op) {
            read_rest(&mut c, buf, d.len)?;
        }
        done
    }
    fn ready_at(&self) -> Option<Instant> {
        self.link.try_borrow().ok().and_then(|c| c.bus_ready_at)
    }
}

mod bus_wire;
use bus_wire::{completion, read_rest, wire_op};

/// The I/O bundle of a remote board.
pub type RemoteIo<'a, T, P> = Io<
    RemotePin<'a, T, P>,
    RemotePin<'a, T, P>,
    RemotePin<'a, T, P>,
    RemotePin<'a, T, P>,
    RemoteContact<'a, T, P>,
    station_core::dl1080::Dl1080<RemoteBus<'a, T, P>>,
    RemoteForce<'a, T, P>,
    RemoteSink<'a, T, P>,
>;

/// The GP-IB address of the DL1080 on the host's bus.
pub const RECORDER_ADDRESS: u8 = 5;

/// The part of [`Firmware`] the main loop calls: its trait object leaves out (and so does the
/// image) what a board never calls here (checkpoints, sessions, resuming).
trait Polled<B> {
    fn poll(&mut self, now: Instant, io: &mut B) -> Result<Wake, Fault>;
    fn stop(&mut self);
    fn status(&self) -> Status;
}

impl<B, F: Firmware<B>> Polled<B> for F {
    fn poll(&mut self, now: Instant, io: &mut B) -> Result<Wake, Fault> {
        Firmware::poll(self, now, io)
    }
    fn stop(&mut self) {
        Firmware::stop(self)
    }
    fn status(&self) -> Status {
        Firmware::status(self)
    }
}

/// `machine` as the main loop polls it, on board type `B`.
fn polled<B: Board, S: BorrowMut<Stores>>(machine: &mut Machine<S>) -> &mut dyn Polled<B> {
    match machine {
        Machine::Exp1(e) => e,
        Machine::Exp2(e) => e,
    }
}

fn report<B>(m: &dyn Polled<B>, result: Option<PollResult>, refused: u32) -> Report {
    Report::new(result, &m.status(), refused)
}

/// Measures the encoding of one operation record (once, at start; not inlined, so that its
/// record and buffer are not in [`run`]'s frame).
#[inline(never)]
fn record_encode_ticks<T: Read + Write, P: Probe>(link: &Link<T, P>) -> u32 {
    use station_core::record::{OpKind, OpStatus, OperationRecord, Record, SupplyKind};
    use station_time::Duration;
    let rec = Record::Operation(OperationRecord {
        op: core::hint::black_box(17),
        cycle: 2,
        kind: OpKind::Electrical,
        supply: SupplyKind::Dc,
        time: Instant::from_millis(1_500),
        sample_period: Duration::from_micros(1),
        force_n: 2.7,
        status: OpStatus::Ok,
        bounces: 3,
        intervals: [Duration::from_micros(120); 6],
        total_bounce: Duration::from_micros(2_400),
        subsequent_bounce: Duration::from_micros(600),
        duration: Duration::from_micros(2_500),
        arc_energy_j: 0.37,
        vmin_v: Some(12.5),
        current_a: 12.0,
        violations: Default::default(),
    });
    let mut buf = [0u8; station_core::record::MAX_RECORD_FRAME];
    let Ok(mut c) = link.try_borrow_mut() else {
        return 0;
    };
    let t0 = c.probe.ticks();
    let n =
        station_core::record::encode(core::hint::black_box(&rec), &mut buf).map_or(0, |f| f.len());
    core::hint::black_box(n);
    u32::try_from(c.probe.ticks().wrapping_sub(t0)).unwrap_or(u32::MAX)
}

/// `Hello` and the host's answer, the [`Start`]. Not inlined: the response's temporaries are
/// gone before the machine is built.
#[inline(never)]
fn hello<T: Read + Write, P: Probe>(link: &Link<T, P>, board: &str) -> Result<Start, LinkError> {
    let mut c = link.try_borrow_mut().map_err(|_| LinkError::Unexpected)?;
    match c.call_as(&Request::Hello { board })? {
        Response::Start(s) => Ok(s),
        _ => Err(LinkError::Unexpected),
    }
}

/// `Hello`, the host's [`Start`] and the machine built from it into `slot` (with `stores` as its
/// channel stores): the machine and whether to measure, or `None` once the host was told that
/// the setup failed. Not inlined, so that the `Start` and the construction's temporaries are not
/// in [`run`]'s frame while it polls.
#[inline(never)]
fn start<'m, S: BorrowMut<Stores>, T: Read + Write, P: Probe>(
    link: &Link<T, P>,
    board: &str,
    slot: &'m mut Option<Machine<S>>,
    stores: S,
) -> Result<Option<(&'m mut Machine<S>, bool)>, LinkError> {
    let start = hello(link, board)?;
    let built = Machine::build_into(slot, &start.spec, stores);
    let built = match (built, slot.as_mut()) {
        (Ok(()), Some(m)) => m,
        (Err(e), _) => {
            let mut c = link.try_borrow_mut().map_err(|_| LinkError::Unexpected)?;
            c.call(&Request::SetupFailed { field: e.what() })?;
            return Ok(None);
        }
        (Ok(()), None) => return Err(LinkError::Unexpected),
    };
    if let Ok(mut c) = link.try_borrow_mut() {
        c.stats.build_stack_peak = c.probe.stack_peak();
        c.probe.restart_stack_peak();
    }
    Ok(Some((built, start.measure)))
}

/// The firmware's main loop on a board whose peripherals the host serves: `Hello`, the machine
/// built from the host's [`crate::msg::Start`] into `slot`, then polls at the virtual instants
/// the host gives until it halts. Returns `Ok` when the host halted the campaign.
///
/// The machine has its channel stores inside (about 10 KiB in all: give it a `static`, or a
/// `Box` on a host); a board with little RAM uses [`run_with_stores`].
pub fn run<T: Read + Write, P: Probe>(
    link: &Link<T, P>,
    board: &str,
    slot: &mut Option<Machine>,
) -> Result<(), LinkError> {
    run_in(link, board, slot, [[ZERO_CODE; SAMPLES]; 2])
}

/// [`run`] with the machine's channel stores (8 KiB) borrowed from `stores`: give `slot` (about
/// 2 KiB) and `stores` each a `static`, so that neither is on the stack and the stores never
/// move.
pub fn run_with_stores<'s, T: Read + Write, P: Probe>(
    link: &Link<T, P>,
    board: &str,
    slot: &mut Option<Machine<&'s mut Stores>>,
    stores: &'s mut Stores,
) -> Result<(), LinkError> {
    run_in(link, board, slot, stores)
}

/// [`run`] with `stores` as the machine's. The construction and the polling are calls of their
/// own, one after the other: the stack holds one of them at a time.
fn run_in<S: BorrowMut<Stores>, T: Read + Write, P: Probe>(
    link: &Link<T, P>,
    board: &str,
    slot: &mut Option<Machine<S>>,
    stores: S,
) -> Result<(), LinkError> {
    let encode_ticks = record_encode_ticks(link);
    let Some((built, measure)) = start(link, board, slot, stores)? else {
        return Ok(());
    };
    poll_loop(link, polled(built), measure, encode_ticks)
}

/// The polls of [`run`], on `machine` (`measure`: report the board's figures at the halt, with
/// `encode_ticks` for a record frame). Not inlined: the I/O bundle (the DL1080 driver's buffers)
/// is in this frame, not under the construction's.
#[inline(never)]
fn poll_loop<'l, T: Read + Write, P: Probe>(
    link: &'l Link<T, P>,
    machine: &mut dyn Polled<RemoteIo<'l, T, P>>,
    measure: bool,
    encode_ticks: u32,
) -> Result<(), LinkError> {
    let pin = |line| RemotePin { link, line };
    let outputs = Outputs::new(
        pin(OutLine::Solenoid),
        pin(OutLine::Load),
        pin(OutLine::ChangeOver),
        pin(OutLine::Probe),
    );
    let Ok(outputs) = outputs else {
        let mut c = link.try_borrow_mut().map_err(|_| LinkError::Unexpected)?;
        let e = c.take_failure().unwrap_or(LinkError::Unexpected);
        let _ = c.call(&Request::SetupFailed {
            field: "cannot drive the outputs safe",
        });
        return Err(e);
    };
    let address = gpib::Address::new(RECORDER_ADDRESS).ok_or(LinkError::Unexpected)?;
    let mut io: RemoteIo<'_, T, P> = Io {
        outputs,
        contact: RemoteContact { link },
        recorder: station_core::dl1080::Dl1080::new(RemoteBus { link }, address),
        force: RemoteForce { link },
        sink: RemoteSink { link },
    };
    let ready = report(machine, None, 0);
    // The recorded count of the last report: a poll that raises it analysed a make.
    let mut recorded = ready.recorded;
    let mut msg = Request::Ready(ready);
    loop {
        let mut c = link.try_borrow_mut().map_err(|_| LinkError::Unexpected)?;
        let (now, stop) = match c.call(&msg)? {
            Response::Poll {
                now,
                stop,
                bus_ready_at,
            } => {
                c.bus_ready_at = bus_ready_at;
                (now, stop)
            }
            Response::Halt => {
                if measure {
                    let mut stats = c.stats;
                    stats.record_encode_ticks = encode_ticks;
                    stats.stack_peak = c.probe.stack_peak();
                    c.call(&Request::Stats(stats))?;
                }
                return Ok(());
            }
            _ => return Err(LinkError::Unexpected),
        };
        c.io_ticks = 0;
        c.busy_requests = 0;
        let t0 = c.probe.ticks();
        drop(c);
        if stop {
            machine.stop();
        }
        let r = machine.poll(now, &mut io);
        let mut c = link.try_borrow_mut().map_err(|_| LinkError::Unexpected)?;
        let ticks = c.probe.ticks().wrapping_sub(t0).saturating_sub(c.io_ticks);
        let polled = report(
            machine,
            Some(PollResult::from_poll(&r)),
            io.outputs.refused_changes(),
        );
        c.count_poll(ticks, polled.recorded > recorded);
        recorded = polled.recorded;
        if let Some(e) = c.take_failure() {
            return Err(e);
        }
        msg = Request::Polled(polled);
    }
}
