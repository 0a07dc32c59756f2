//! A bit-banged IEEE-488.1 controller-in-charge over GPIO lines: what a real board uses.
//!
//! [`BitBang`] implements [`Controller`] over any [`BusLines`] (for GPIO pins: [`PinLines`] of 16
//! embedded-hal open-drain pins). It is a state machine: each [`Controller::poll_op`] advances the
//! three-wire handshake as far as the lines allow and returns `WouldBlock` when it has to wait for a
//! line, for a settling time, or after [`BitBangConfig::max_steps`] handshake steps (bounded work per
//! call). Time comes only from the `now` argument.
//!
//! What each operation puts on the bus (ATN command bytes in brackets):
//!
//! | operation | sequence |
//! |---|---|
//! | write | `[UNL MTA LAD] data (EOI on the last byte if asked) [UNL]` |
//! | read | `[UNL MLA TAD] accept data until EOI / terminator / count [UNT]` |
//! | serial poll | `[UNL MLA SPE TAD] accept one status byte [SPD UNT]` |
//! | device clear | `[UNL LAD SDC UNL], universal: [DCL]` |
//! | trigger | `[UNL LAD... GET UNL]` |
//! | interface clear | IFC asserted for [`BitBangConfig::ifc_pulse`], then ATN |
//!
//! MTA/MLA are the controller's own talk/listen addresses ([`BitBangConfig::own_address`]).
//!
//! ```
//! use gpib::bitbang::{BitBang, BitBangConfig};
//! use gpib::sim::{lines::LineBus, EchoDevice};
//! use gpib::{Address, Controller, Duration, Instant, Terminator};
//!
//! let bus = LineBus::new(Address::new(0).unwrap());
//! let dev = Address::new(9).unwrap();
//! bus.attach(Box::new(EchoDevice::new(dev))).unwrap();
//! let mut ctl = BitBang::new(bus.pins(), BitBangConfig::default());
//! let mut now = Instant::ZERO;
//! let mut step = |now: &mut Instant, ctl: &BitBang<_>| {
//!     *now = ctl.ready_at().unwrap_or(*now + Duration::from_micros(1)).max(*now);
//! };
//! while let Err(nb::Error::WouldBlock) = ctl.write(now, dev, b"*IDN?\n", true) {
//!     step(&mut now, &ctl);
//! }
//! let mut buf = [0u8; 16];
//! let done = loop {
//!     match ctl.read(now, dev, &mut buf, Terminator::Eoi) {
//!         Ok(d) => break d,
//!         Err(nb::Error::WouldBlock) => step(&mut now, &ctl),
//!         Err(e) => panic!("{e:?}"),
//!     }
//! };
//! assert_eq!(&buf[..done.len], b"*IDN?\n");
//! ```
//!
//! # Contract
//! - Source handshake per byte: wait until some acceptor holds NDAC and none holds NRFD (both
//!   released for longer than the settling time = no listener: [`ErrorKind::NoListener`]); put the
//!   byte (and EOI); wait the settling time T1; assert DAV; wait NDAC released; release DAV, EOI, DIO.
//! - Acceptor handshake per byte: hold NDAC and NRFD; release NRFD; wait DAV; assert NRFD; latch
//!   data and EOI; release NDAC; wait DAV released; assert NDAC.
//! - Every operation ends within [`BitBangConfig::timeout`] of its first call; a talker that never
//!   asserts DAV gives [`ErrorKind::Timeout`]. After an error or an abandoned operation the
//!   controller releases DAV, EOI, DIO, NRFD and NDAC and asserts ATN.
//! - A device that is absent cannot be told from a present one by SDC or GET (only listeners
//!   answer a data byte); those succeed on the bus.

mod lines;

pub use lines::{BusLines, Line, PinLines};

use crate::opkey::OpKey;
use crate::{
    command, Address, Completion, Controller, Duration, Error, ErrorKind, ErrorType, Instant,
    Operation, ReadDone, ReadEnd, Terminator,
};
use core::fmt;

/// Timing and identity of the bit-banged controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BitBangConfig {
    /// The controller's own primary address (for MTA/MLA).
    pub own_address: Address,
    /// T1: data settling time before DAV, also used after ATN changes and to confirm "no listener".
    pub settle: Duration,
    /// Longest time one operation may take.
    pub timeout: Duration,
    /// Length of the IFC pulse (at least 100 us).
    pub ifc_pulse: Duration,
    /// Handshake steps per `poll_op` call before it yields.
    pub max_steps: u16,
}

impl Default for BitBangConfig {
    /// Address 0, T1 = 2 us, 1 s timeout, 150 us IFC, 512 steps per call.
    fn default() -> Self {
        BitBangConfig {
            own_address: Address(0),
            settle: Duration::from_micros(2),
            timeout: Duration::from_secs(1),
            ifc_pulse: Duration::from_micros(150),
            max_steps: 512,
        }
    }
}

/// Errors of the bit-banged controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BitBangError<E> {
    /// A bus-level failure.
    Bus(ErrorKind),
    /// A line could not be driven or read.
    Pin(E),
}

impl<E: fmt::Debug> Error for BitBangError<E> {
    fn kind(&self) -> ErrorKind {
        match self {
            BitBangError::Bus(k) => *k,
            BitBangError::Pin(_) => ErrorKind::Other,
        }
    }
}

impl<E: fmt::Debug> fmt::Display for BitBangError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BitBangError::Bus(k) => write!(f, "{k}"),
            BitBangError::Pin(e) => write!(f, "GP-IB line access failed: {e:?}"),
        }
    }
}

impl<E: fmt::Debug> core::error::Error for BitBangError<E> {}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Step {
    AtnOn,
    /// Command bytes `cmds[from..to]`.
    Cmds(u8, u8),
    AtnOffTalk,
    AtnOffListen,
    Send,
    Receive,
    ReceiveStatus,
    IfcOn,
    IfcOff,
    Ren(bool),
    Srq,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Hs {
    /// Source: waiting for the acceptors to be ready.
    SrcStart,
    /// Source: data on the lines, waiting T1.
    SrcSettle,
    /// Source: DAV asserted, waiting for NDAC released.
    SrcWaitAccept,
    /// Acceptor: about to release NRFD.
    AccReady,
    /// Acceptor: NRFD released, waiting for DAV.
    AccWaitDav,
    /// Acceptor: byte latched, NDAC released, waiting for DAV released.
    AccWaitDavHigh,
}

const MAX_STEPS: usize = 10;
const MAX_CMDS: usize = 24;

#[derive(Clone, Copy, Debug)]
struct Job {
    key: OpKey,
    deadline: Instant,
    prog: [Step; MAX_STEPS],
    len: u8,
    pc: u8,
    cmds: [u8; MAX_CMDS],
    /// Index into the current step's bytes (commands or data).
    pos: usize,
    hs: Hs,
    wait_until: Option<Instant>,
    no_listener_since: Option<Instant>,
    /// Last latched byte and its EOI.
    latched: (u8, bool),
    end: Option<ReadEnd>,
    status: u8,
    srq: bool,
    /// Bytes received by the read.
    read_len: usize,
    /// Handshake steps left in this call.
    budget: u16,
}

impl Job {
    /// A job for the operation `key` that must be done by `deadline`, to run `prog` from its start.
    fn new(key: OpKey, deadline: Instant, prog: Program) -> Job {
        Job {
            key,
            deadline,
            prog: prog.steps,
            len: prog.len as u8,
            pc: 0,
            cmds: prog.cmds,
            pos: 0,
            hs: Hs::SrcStart,
            wait_until: None,
            no_listener_since: None,
            latched: (0, false),
            end: None,
            status: 0,
            srq: false,
            read_len: 0,
            budget: 0,
        }
    }
}

/// A job's program while it is planned: its steps and the command bytes its `Cmds` steps send.
struct Program {
    steps: [Step; MAX_STEPS],
    len: usize,
    cmds: [u8; MAX_CMDS],
    cmds_len: usize,
}

impl Program {
    /// An empty program.
    fn new() -> Program {
        Program {
            steps: [Step::AtnOn; MAX_STEPS],
            len: 0,
            cmds: [0; MAX_CMDS],
            cmds_len: 0,
        }
    }

    /// Appends one step.
    fn push(&mut self, s: Step) {
        self.steps[self.len] = s;
        self.len += 1;
    }

    /// Appends ATN asserted and then the interface command bytes `bytes`.
    fn commands(&mut self, bytes: impl IntoIterator<Item = u8>) {
        self.push(Step::AtnOn);
        let from = self.cmds_len;
        for b in bytes {
            self.cmds[self.cmds_len] = b;
            self.cmds_len += 1;
        }
        self.push(Step::Cmds(from as u8, self.cmds_len as u8));
    }
}

enum Prog {
    /// The step is finished.
    Done,
    /// Waiting: until the given time, or for a line (`None`).
    Wait(Option<Instant>),
}

/// A bit-banged IEEE-488.1 controller (see the [module docs](self)).
#[derive(Debug)]
pub struct BitBang<L> {
    lines: L,
    cfg: BitBangConfig,
    job: Option<Job>,
    hint: Option<Instant>,
    atn: bool,
    dirty: bool,
}

impl<L: BusLines> BitBang<L> {
    /// A controller over `lines`. It touches no line until the first operation.
    pub fn new(lines: L, cfg: BitBangConfig) -> Self {
        BitBang {
            lines,
            cfg,
            job: None,
            hint: None,
            atn: false,
            dirty: true,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &BitBangConfig {
        &self.cfg
    }

    /// The lines (e.g. to hand the pins back).
    pub fn release(self) -> L {
        self.lines
    }

    /// The job that carries out `op` from `now`: its program of steps and the command bytes they send.
    fn plan(&self, op: &Operation<'_>, now: Instant) -> Result<Job, ErrorKind> {
        let me = self.cfg.own_address;
        let mut prog = Program::new();
        // An abandoned operation leaves devices addressed: un-address them first.
        let traffic = !matches!(
            op,
            Operation::InterfaceClear | Operation::RemoteEnable(_) | Operation::SrqState
        );
        if self.dirty && traffic {
            prog.commands([command::UNT, command::UNL]);
        }
        match op {
            Operation::InterfaceClear => {
                prog.push(Step::IfcOn);
                prog.push(Step::IfcOff);
                prog.push(Step::AtnOn);
            }
            Operation::RemoteEnable(on) => prog.push(Step::Ren(*on)),
            Operation::SrqState => prog.push(Step::Srq),
            Operation::Write { to, .. } => {
                prog.commands([command::UNL, me.talk_command(), to.listen_command()]);
                prog.push(Step::AtnOffTalk);
                prog.push(Step::Send);
                prog.commands([command::UNL]);
            }
            Operation::Read { from, .. } => {
                prog.commands([command::UNL, me.listen_command(), from.talk_command()]);
                prog.push(Step::AtnOffListen);
                prog.push(Step::Receive);
                prog.commands([command::UNT]);
            }
            Operation::SerialPoll { of } => {
                prog.commands([
                    command::UNL,
                    me.listen_command(),
                    command::SPE,
                    of.talk_command(),
                ]);
                prog.push(Step::AtnOffListen);
                prog.push(Step::ReceiveStatus);
                prog.commands([command::SPD, command::UNT]);
            }
            Operation::DeviceClear(Some(a)) => {
                prog.commands([command::UNL, a.listen_command(), command::SDC, command::UNL]);
            }
            Operation::DeviceClear(None) => prog.commands([command::DCL]),
            Operation::Trigger(list) => {
                if list.len() > 15 {
                    return Err(ErrorKind::Other);
                }
                let listeners = list.iter().map(|a| a.listen_command());
                prog.commands(
                    core::iter::once(command::UNL)
                        .chain(listeners)
                        .chain([command::GET, command::UNL]),
                );
            }
        }
        Ok(Job::new(OpKey::of(op), now + self.cfg.timeout, prog))
    }

    /// Releases everything but ATN, asserts ATN (best effort).
    fn idle_lines(&mut self) {
        // ATN first: a talker must stop before we stop holding off its next byte.
        let _ = self.lines.set(Line::Atn, true);
        let _ = self.lines.set(Line::Dav, false);
        let _ = self.lines.set(Line::Eoi, false);
        let _ = self.lines.set_data(None);
        let _ = self.lines.set(Line::Nrfd, false);
        let _ = self.lines.set(Line::Ndac, false);
        self.atn = true;
    }

    fn fail(
        &mut self,
        e: BitBangError<L::Error>,
    ) -> nb::Result<Completion, BitBangError<L::Error>> {
        self.idle_lines();
        self.job = None;
        self.hint = None;
        self.dirty = true;
        Err(nb::Error::Other(e))
    }

    /// One byte as source (the controller talks: commands or data).
    fn source(
        &mut self,
        job: &mut Job,
        now: Instant,
        byte: u8,
        eoi: bool,
    ) -> Result<Prog, BitBangError<L::Error>> {
        let p = BitBangError::Pin;
        loop {
            match job.hs {
                Hs::SrcStart => {
                    let ndac = self.lines.is_asserted(Line::Ndac).map_err(p)?;
                    let nrfd = self.lines.is_asserted(Line::Nrfd).map_err(p)?;
                    if !ndac && !nrfd {
                        let since = *job.no_listener_since.get_or_insert(now);
                        if now >= since + self.cfg.settle {
                            return Err(BitBangError::Bus(ErrorKind::NoListener));
                        }
                        return Ok(Prog::Wait(Some(since + self.cfg.settle)));
                    }
                    job.no_listener_since = None;
                    if nrfd {
                        return Ok(Prog::Wait(None));
                    }
                    self.lines.set_data(Some(byte)).map_err(p)?;
                    if eoi {
                        self.lines.set(Line::Eoi, true).map_err(p)?;
                    }
                    job.wait_until = Some(now + self.cfg.settle);
                    job.hs = Hs::SrcSettle;
                }
                Hs::SrcSettle => {
                    let t = job.wait_until.unwrap_or(now);
                    if now < t {
                        return Ok(Prog::Wait(Some(t)));
                    }
                    self.lines.set(Line::Dav, true).map_err(p)?;
                    job.hs = Hs::SrcWaitAccept;
                }
                Hs::SrcWaitAccept => {
                    if self.lines.is_asserted(Line::Ndac).map_err(p)? {
                        return Ok(Prog::Wait(None));
                    }
                    self.lines.set(Line::Dav, false).map_err(p)?;
                    self.lines.set(Line::Eoi, false).map_err(p)?;
                    self.lines.set_data(None).map_err(p)?;
                    job.hs = Hs::SrcStart;
                    return Ok(Prog::Done);
                }
                _ => job.hs = Hs::SrcStart,
            }
        }
    }

    /// One byte as acceptor; `Done` once the handshake is complete (byte in `job.latched`).
    fn accept(&mut self, job: &mut Job) -> Result<Prog, BitBangError<L::Error>> {
        let p = BitBangError::Pin;
        loop {
            match job.hs {
                Hs::AccReady => {
                    self.lines.set(Line::Nrfd, false).map_err(p)?;
                    job.hs = Hs::AccWaitDav;
                }
                Hs::AccWaitDav => {
                    if !self.lines.is_asserted(Line::Dav).map_err(p)? {
                        return Ok(Prog::Wait(None));
                    }
                    self.lines.set(Line::Nrfd, true).map_err(p)?;
                    let b = self.lines.data().map_err(p)?;
                    let e = self.lines.is_asserted(Line::Eoi).map_err(p)?;
                    job.latched = (b, e);
                    self.lines.set(Line::Ndac, false).map_err(p)?;
                    job.hs = Hs::AccWaitDavHigh;
                }
                Hs::AccWaitDavHigh => {
                    if self.lines.is_asserted(Line::Dav).map_err(p)? {
                        return Ok(Prog::Wait(None));
                    }
                    self.lines.set(Line::Ndac, true).map_err(p)?;
                    job.hs = Hs::AccReady;
                    return Ok(Prog::Done);
                }
                _ => job.hs = Hs::AccReady,
            }
        }
    }

    /// Waits until `job.wait_until`, set to `now + dt` when no wait is under way.
    fn wait(job: &mut Job, now: Instant, dt: Duration) -> Prog {
        let t = *job.wait_until.get_or_insert(now + dt);
        if now >= t {
            job.wait_until = None;
            Prog::Done
        } else {
            Prog::Wait(Some(t))
        }
    }

    /// Runs the job's current step as far as the lines allow.
    fn run_step(
        &mut self,
        job: &mut Job,
        now: Instant,
        op: &mut Operation<'_>,
    ) -> Result<Prog, BitBangError<L::Error>> {
        let p = BitBangError::Pin;
        let step = job.prog[job.pc as usize];
        match step {
            Step::AtnOn => self.atn_on(job, now),
            Step::AtnOffTalk => self.atn_off(job, now, false),
            Step::AtnOffListen => self.atn_off(job, now, true),
            // The command bytes `job.cmds[from..to]`, under ATN.
            Step::Cmds(from, to) => self.send(job, now, (to - from) as usize, |job| {
                (job.cmds[from as usize + job.pos], false)
            }),
            // The data bytes of a write, EOI with the last one when the write asks for it.
            Step::Send => match op {
                Operation::Write { data, eoi, .. } => {
                    let (data, eoi) = (&**data, *eoi);
                    self.send(job, now, data.len(), |job| {
                        (data[job.pos], eoi && job.pos + 1 == data.len())
                    })
                }
                _ => Ok(Prog::Done),
            },
            Step::Receive => match op {
                Operation::Read { buf, until, .. } => self.receive(job, now, buf, *until),
                _ => Ok(Prog::Done),
            },
            Step::ReceiveStatus => match self.accept(job)? {
                Prog::Done => {
                    job.status = job.latched.0;
                    Ok(Prog::Done)
                }
                w => Ok(w),
            },
            Step::IfcOn => {
                self.lines.set(Line::Ifc, true).map_err(p)?;
                job.wait_until = None;
                Ok(Prog::Done)
            }
            Step::IfcOff => match Self::wait(job, now, self.cfg.ifc_pulse) {
                Prog::Done => {
                    self.lines.set(Line::Ifc, false).map_err(p)?;
                    Ok(Prog::Done)
                }
                w => Ok(w),
            },
            Step::Ren(on) => {
                self.lines.set(Line::Ren, on).map_err(p)?;
                Ok(Prog::Done)
            }
            Step::Srq => {
                job.srq = self.lines.is_asserted(Line::Srq).map_err(p)?;
                Ok(Prog::Done)
            }
        }
    }

    /// Asserts ATN with every handshake and data line released, then waits the settling time.
    #[inline]
    fn atn_on(&mut self, job: &mut Job, now: Instant) -> Result<Prog, BitBangError<L::Error>> {
        let p = BitBangError::Pin;
        if !self.atn {
            // ATN first: a talker must stop before we stop holding off its next byte.
            self.lines.set(Line::Atn, true).map_err(p)?;
            self.lines.set(Line::Nrfd, false).map_err(p)?;
            self.lines.set(Line::Ndac, false).map_err(p)?;
            self.lines.set(Line::Dav, false).map_err(p)?;
            self.lines.set(Line::Eoi, false).map_err(p)?;
            self.lines.set_data(None).map_err(p)?;
            self.atn = true;
            job.wait_until = Some(now + self.cfg.settle);
        }
        Ok(Self::wait(job, now, Duration::ZERO))
    }

    /// Releases ATN for the data phase, the controller then a listener (holding NRFD and NDAC) or the
    /// talker, and waits the settling time.
    #[inline]
    fn atn_off(
        &mut self,
        job: &mut Job,
        now: Instant,
        listen: bool,
    ) -> Result<Prog, BitBangError<L::Error>> {
        let p = BitBangError::Pin;
        if self.atn {
            if listen {
                self.lines.set(Line::Ndac, true).map_err(p)?;
                self.lines.set(Line::Nrfd, true).map_err(p)?;
            } else {
                self.lines.set(Line::Nrfd, false).map_err(p)?;
                self.lines.set(Line::Ndac, false).map_err(p)?;
            }
            self.lines.set(Line::Atn, false).map_err(p)?;
            self.atn = false;
            job.wait_until = Some(now + self.cfg.settle);
        }
        job.hs = if listen { Hs::AccReady } else { Hs::SrcStart };
        Ok(Self::wait(job, now, Duration::ZERO))
    }

    /// Sources `len` bytes as the controller talks, `byte(job)` giving the one at `job.pos` and
    /// whether it carries EOI.
    #[inline]
    fn send(
        &mut self,
        job: &mut Job,
        now: Instant,
        len: usize,
        byte: impl Fn(&Job) -> (u8, bool),
    ) -> Result<Prog, BitBangError<L::Error>> {
        while job.pos < len {
            let (b, eoi) = byte(job);
            match self.source(job, now, b, eoi)? {
                Prog::Done => job.pos += 1,
                w => return Ok(w),
            }
            if Self::budget_spent(job) {
                return Ok(Prog::Wait(Some(now)));
            }
        }
        Ok(Prog::Done)
    }

    /// Accepts the bytes of a read into `buf` until EOI, the terminator byte or a full buffer (an
    /// overrun unless the read asked for a count).
    #[inline]
    fn receive(
        &mut self,
        job: &mut Job,
        now: Instant,
        buf: &mut [u8],
        until: Terminator,
    ) -> Result<Prog, BitBangError<L::Error>> {
        if buf.is_empty() {
            job.end = Some(ReadEnd::Full);
            return Ok(Prog::Done);
        }
        loop {
            match self.accept(job)? {
                Prog::Done => {}
                w => return Ok(w),
            }
            let (b, e) = job.latched;
            buf[job.pos] = b;
            job.pos += 1;
            let end = if e {
                Some(ReadEnd::Eoi)
            } else if matches!(until, Terminator::EoiOrByte(t) if t == b) {
                Some(ReadEnd::Terminator)
            } else if job.pos == buf.len() {
                if until == Terminator::Count {
                    Some(ReadEnd::Full)
                } else {
                    return Err(BitBangError::Bus(ErrorKind::Overrun));
                }
            } else {
                None
            };
            if let Some(end) = end {
                job.end = Some(end);
                job.read_len = job.pos;
                return Ok(Prog::Done);
            }
            if Self::budget_spent(job) {
                return Ok(Prog::Wait(Some(now)));
            }
        }
    }

    /// Counts one byte against the per-call budget; true when it is spent.
    fn budget_spent(job: &mut Job) -> bool {
        job.budget = job.budget.saturating_sub(1);
        job.budget == 0
    }
}

impl<L: BusLines> ErrorType for BitBang<L> {
    type Error = BitBangError<L::Error>;
}

impl<L: BusLines> Controller for BitBang<L> {
    fn poll_op(
        &mut self,
        now: Instant,
        op: &mut Operation<'_>,
    ) -> nb::Result<Completion, Self::Error> {
        let key = OpKey::of(op);
        let mut job = match self.job.take() {
            Some(j) if j.key == key => j,
            other => {
                if other.is_some() {
                    // A different operation abandons the pending one.
                    self.idle_lines();
                    self.dirty = true;
                }
                match self.plan(op, now) {
                    Ok(j) => j,
                    Err(k) => return self.fail(BitBangError::Bus(k)),
                }
            }
        };
        if !matches!(op, Operation::RemoteEnable(_) | Operation::SrqState) {
            self.dirty = false;
        }
        job.budget = self.cfg.max_steps.max(1);
        let mut steps = 0u16;
        while job.pc < job.len {
            if now > job.deadline {
                return self.fail(BitBangError::Bus(ErrorKind::Timeout));
            }
            match self.run_step(&mut job, now, op) {
                Err(e) => return self.fail(e),
                Ok(Prog::Done) => {
                    job.pc += 1;
                    job.pos = 0;
                    job.wait_until = None;
                }
                Ok(Prog::Wait(t)) => {
                    // A time to wait for, or `None` while waiting for a line to change.
                    self.hint = t;
                    self.job = Some(job);
                    return Err(nb::Error::WouldBlock);
                }
            }
            steps += 1;
            if steps >= self.cfg.max_steps {
                self.hint = Some(now);
                self.job = Some(job);
                return Err(nb::Error::WouldBlock);
            }
        }
        self.hint = None;
        Ok(match op {
            Operation::Read { .. } => Completion::Read(ReadDone {
                len: job.read_len,
                end: job.end.unwrap_or(ReadEnd::Full),
            }),
            Operation::SerialPoll { .. } => Completion::Status(job.status),
            Operation::SrqState => Completion::Srq(job.srq),
            _ => Completion::Done,
        })
    }

    fn ready_at(&self) -> Option<Instant> {
        self.hint
    }
}
