//! A [`Controller`] over a Prologix- or AR488-compatible adapter, on any embedded-io byte link
//! (a serial port, a TCP socket): no_std, no heap.
//!
//! Each bus operation becomes adapter commands (`++addr`, escaped data, `++read eoi`, `++spoll`,
//! `++clr`, `++trg`, `++ifc`, `++srq`); answers are collected without blocking: the controller reads
//! only what [`embedded_io::ReadReady`] says is there, and returns `WouldBlock` otherwise.
//!
//! ```
//! use gpib::prologix::controller::{Config, Prologix};
//! use gpib::{Address, Controller, Error as _, Instant};
//! // A link that answers nothing: a serial poll times out after the configured timeout.
//! let mut p = Prologix::new(gpib::prologix::controller::tests_support::Silent::default(), Config::default());
//! let a = Address::new(5).unwrap();
//! assert!(matches!(p.serial_poll(Instant::ZERO, a), Err(nb::Error::WouldBlock)));
//! let late = Instant::from_millis(10_000);
//! assert!(matches!(p.serial_poll(late, a), Err(nb::Error::Other(e)) if e.kind() == gpib::ErrorKind::Timeout));
//! ```
//!
//! # Contract
//! - Writes to the link are small (a command line, or one message's escaped data) and are made
//!   with `write_all`; reads never block.
//! - The link does not carry EOI. A read that stops at EOI ([`Terminator::Eoi`]) ends at the LF that
//!   ends every IEEE 488.2 response; [`Terminator::EoiOrByte`] at that byte or LF; a
//!   [`Terminator::Count`] read takes exactly the buffer, or what came before the link went quiet
//!   for [`Config::quiet`] (reported as EOI).
//! - Consecutive reads from one talker continue its message (one `++read eoi`); any other
//!   operation first discards what is left of it, waiting for the link to go quiet.
//! - Every operation times out [`Config::timeout`] after its first call. Secondary addresses,
//!   LLO/GTL and REN are not used (the adapter asserts REN itself in controller mode).

use super::line::escape;
use crate::opkey::OpKey;
use crate::{
    Address, Completion, Controller, Duration, ErrorKind, ErrorType, Instant, Operation, ReadDone,
    ReadEnd, Terminator,
};
use core::fmt::{self, Write as _};
use embedded_io::{Read, ReadReady, Write};

/// How the controller drives the adapter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Config {
    /// Give up on an operation this long after its first call.
    pub timeout: Duration,
    /// A count read ends when nothing arrived for this long after its last byte.
    pub quiet: Duration,
    /// The adapter's `++read_tmo_ms`.
    pub adapter_read_tmo_ms: u16,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            timeout: Duration::from_secs(2),
            quiet: Duration::from_millis(200),
            adapter_read_tmo_ms: 100,
        }
    }
}

/// An error of the [`Prologix`] controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PrologixError<E> {
    /// The link failed.
    Link(E),
    /// No (complete) answer within the timeout.
    Timeout,
    /// The adapter's answer made no sense (a serial poll that is not a number).
    Protocol,
    /// The buffer filled before the terminator.
    Overrun,
}

impl<E: fmt::Debug> crate::Error for PrologixError<E> {
    fn kind(&self) -> ErrorKind {
        match self {
            PrologixError::Link(_) | PrologixError::Protocol => ErrorKind::BusError,
            PrologixError::Timeout => ErrorKind::Timeout,
            PrologixError::Overrun => ErrorKind::Overrun,
        }
    }
}

impl<E: fmt::Debug> fmt::Display for PrologixError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PrologixError::Link(e) => write!(f, "adapter link failed: {e:?}"),
            PrologixError::Timeout => f.write_str("no answer from the adapter in time"),
            PrologixError::Protocol => f.write_str("unexpected answer from the adapter"),
            PrologixError::Overrun => f.write_str("the answer overran the buffer"),
        }
    }
}

impl<E: fmt::Debug> core::error::Error for PrologixError<E> {}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Wait {
    /// Nothing to collect.
    Nothing,
    /// Read bytes into the caller's buffer.
    Data,
    /// A decimal line (serial poll, SRQ).
    Number,
}

#[derive(Debug)]
struct Pending {
    key: OpKey,
    deadline: Instant,
    wait: Wait,
    got: usize,
    last_byte: Instant,
}

/// A GP-IB controller through a Prologix-compatible adapter on the link `T`.
#[derive(Debug)]
pub struct Prologix<T> {
    link: T,
    config: Config,
    configured: bool,
    addressed: Option<Address>,
    /// A talker's message is being streamed by a `++read eoi`.
    streaming: Option<Address>,
    /// Discarding the rest of an abandoned message until the link is quiet since this time.
    draining: Option<Instant>,
    pending: Option<Pending>,
    line: [u8; 8],
    line_len: usize,
}

struct Text<'a> {
    buf: &'a mut [u8],
    len: usize,
}

impl fmt::Write for Text<'_> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        self.buf
            .get_mut(self.len..end)
            .ok_or(fmt::Error)?
            .copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

impl<T: Read + Write + ReadReady> Prologix<T> {
    /// A controller on `link`; the adapter is set up with the first operation.
    pub fn new(link: T, config: Config) -> Self {
        Prologix {
            link,
            config,
            configured: false,
            addressed: None,
            streaming: None,
            draining: None,
            pending: None,
            line: [0; 8],
            line_len: 0,
        }
    }

    /// The link back.
    pub fn into_inner(self) -> T {
        self.link
    }

    fn send(&mut self, args: fmt::Arguments<'_>) -> Result<(), PrologixError<T::Error>> {
        let mut buf = [0u8; 96];
        let mut t = Text {
            buf: &mut buf,
            len: 0,
        };
        // Our own command lines are short; a formatting overflow would be a bug caught by tests.
        let _ = t.write_fmt(args);
        let n = t.len;
        self.link.write_all(&buf[..n]).map_err(PrologixError::Link)
    }

    fn setup(&mut self) -> Result<(), PrologixError<T::Error>> {
        if !self.configured {
            let tmo = self.config.adapter_read_tmo_ms.clamp(1, 3000);
            self.send(format_args!(
                "++mode 1\n++auto 0\n++eos 3\n++eoi 1\n++eot_enable 0\n++read_tmo_ms {tmo}\n"
            ))?;
            self.configured = true;
        }
        Ok(())
    }

    fn address(&mut self, a: Address) -> Result<(), PrologixError<T::Error>> {
        if self.addressed != Some(a) {
            self.send(format_args!("++addr {}\n", a.get()))?;
            self.addressed = Some(a);
        }
        Ok(())
    }

    fn write_data(&mut self, data: &[u8]) -> Result<(), PrologixError<T::Error>> {
        let mut chunk = [0u8; 64];
        let mut n = 0;
        for b in escape(data) {
            chunk[n] = b;
            n += 1;
            if n == chunk.len() {
                self.link.write_all(&chunk).map_err(PrologixError::Link)?;
                n = 0;
            }
        }
        self.link
            .write_all(&chunk[..n])
            .map_err(PrologixError::Link)?;
        self.link.write_all(b"\n").map_err(PrologixError::Link)
    }

    /// Reads one byte if the link has one.
    fn byte(&mut self) -> Result<Option<u8>, PrologixError<T::Error>> {
        if !self.link.read_ready().map_err(PrologixError::Link)? {
            return Ok(None);
        }
        let mut b = [0u8; 1];
        match self.link.read(&mut b).map_err(PrologixError::Link)? {
            0 => Ok(None),
            _ => Ok(Some(b[0])),
        }
    }

    /// Discards an abandoned message; true once the link has been quiet for `quiet`.
    fn drained(&mut self, now: Instant) -> Result<bool, PrologixError<T::Error>> {
        let Some(mut since) = self.draining else {
            return Ok(true);
        };
        let mut budget = 4096;
        while budget > 0 {
            match self.byte()? {
                Some(_) => {
                    since = now;
                    budget -= 1;
                }
                None => break,
            }
        }
        if now.checked_duration_since(since).unwrap_or(Duration::ZERO) >= self.config.quiet {
            self.draining = None;
            return Ok(true);
        }
        self.draining = Some(since);
        Ok(false)
    }

    fn start(&mut self, now: Instant, op: &Operation<'_>) -> Result<Wait, PrologixError<T::Error>> {
        self.setup()?;
        let keeps_stream =
            matches!(op, Operation::Read { from, .. } if self.streaming == Some(*from));
        if !keeps_stream && self.streaming.take().is_some() {
            self.draining = Some(now);
        }
        Ok(match op {
            Operation::Read { .. } => Wait::Data,
            Operation::SerialPoll { .. } | Operation::SrqState => Wait::Number,
            _ => Wait::Nothing,
        })
    }

    /// Sends what an operation sends, once the link is clean (after draining).
    fn issue(&mut self, op: &Operation<'_>) -> Result<(), PrologixError<T::Error>> {
        match op {
            Operation::InterfaceClear => self.send(format_args!("++ifc\n")),
            Operation::RemoteEnable(_) => Ok(()),
            Operation::Write { to, data, .. } => {
                self.address(*to)?;
                self.write_data(data)
            }
            Operation::DeviceClear(Some(to)) => {
                self.address(*to)?;
                self.send(format_args!("++clr\n"))
            }
            Operation::DeviceClear(None) => self.send(format_args!("++dcl\n")),
            Operation::Read { from, .. } => {
                if self.streaming == Some(*from) {
                    return Ok(());
                }
                self.address(*from)?;
                self.streaming = Some(*from);
                self.send(format_args!("++read eoi\n"))
            }
            Operation::SerialPoll { of } => self.send(format_args!("++spoll {}\n", of.get())),
            Operation::Trigger(list) => {
                self.send(format_args!("++trg"))?;
                for a in list.iter() {
                    self.send(format_args!(" {}", a.get()))?;
                }
                self.send(format_args!("\n"))
            }
            Operation::SrqState => self.send(format_args!("++srq\n")),
        }
    }

    fn collect(
        &mut self,
        now: Instant,
        op: &mut Operation<'_>,
    ) -> nb::Result<Completion, PrologixError<T::Error>> {
        let Some(p) = self.pending.as_mut() else {
            return Err(nb::Error::WouldBlock);
        };
        let (wait, deadline) = (p.wait, p.deadline);
        match (wait, op) {
            (Wait::Nothing, _) => Ok(Completion::Done),
            (Wait::Number, op) => {
                while let Some(b) = self.byte()? {
                    if b == b'\n' {
                        let text = &self.line[..self.line_len];
                        let v = parse_decimal(text).ok_or(PrologixError::Protocol)?;
                        self.line_len = 0;
                        return Ok(match op {
                            Operation::SrqState => Completion::Srq(v != 0),
                            _ => Completion::Status(v as u8),
                        });
                    }
                    if b != b'\r' && self.line_len < self.line.len() {
                        self.line[self.line_len] = b;
                        self.line_len += 1;
                    }
                }
                if now >= deadline {
                    self.line_len = 0;
                    return Err(nb::Error::Other(PrologixError::Timeout));
                }
                Err(nb::Error::WouldBlock)
            }
            (Wait::Data, Operation::Read { buf, until, .. }) => {
                self.read_into(now, buf, *until, deadline)
            }
            (Wait::Data, _) => Ok(Completion::Done),
        }
    }

    fn read_into(
        &mut self,
        now: Instant,
        buf: &mut [u8],
        until: Terminator,
        deadline: Instant,
    ) -> nb::Result<Completion, PrologixError<T::Error>> {
        let done = |len, end| Ok(Completion::Read(ReadDone { len, end }));
        let Some(p) = self.pending.as_mut() else {
            return Err(nb::Error::WouldBlock);
        };
        let mut got = p.got;
        let mut last = p.last_byte;
        let mut budget = 8192;
        if buf.is_empty() {
            return done(0, ReadEnd::Full);
        }
        while budget > 0 && got < buf.len() {
            let Some(b) = self.byte()? else { break };
            budget -= 1;
            buf[got] = b;
            got += 1;
            last = now;
            let end = match until {
                Terminator::Eoi if b == b'\n' => Some(ReadEnd::Eoi),
                Terminator::EoiOrByte(t) if b == t && t != b'\n' => Some(ReadEnd::Terminator),
                Terminator::EoiOrByte(_) if b == b'\n' => Some(ReadEnd::Eoi),
                _ => None,
            };
            if let Some(end) = end {
                self.streaming = None;
                return done(got, end);
            }
        }
        if got == buf.len() {
            return match until {
                Terminator::Count => done(got, ReadEnd::Full),
                _ => {
                    self.streaming = None;
                    Err(nb::Error::Other(PrologixError::Overrun))
                }
            };
        }
        let quiet = now.checked_duration_since(last).unwrap_or(Duration::ZERO);
        if got > 0 && until == Terminator::Count && quiet >= self.config.quiet {
            self.streaming = None;
            return done(got, ReadEnd::Eoi);
        }
        if now >= deadline {
            self.streaming = None;
            return Err(nb::Error::Other(PrologixError::Timeout));
        }
        if let Some(p) = self.pending.as_mut() {
            p.got = got;
            p.last_byte = last;
        }
        Err(nb::Error::WouldBlock)
    }
}

fn parse_decimal(text: &[u8]) -> Option<u16> {
    let t = text.trim_ascii();
    if t.is_empty() || t.len() > 3 || !t.iter().all(u8::is_ascii_digit) {
        return None;
    }
    Some(t.iter().fold(0u16, |v, d| v * 10 + u16::from(d - b'0')))
}

impl<T: embedded_io::ErrorType> ErrorType for Prologix<T> {
    type Error = PrologixError<T::Error>;
}

impl<T: Read + Write + ReadReady> Controller for Prologix<T> {
    fn poll_op(
        &mut self,
        now: Instant,
        op: &mut Operation<'_>,
    ) -> nb::Result<Completion, Self::Error> {
        let key = OpKey::of(op);
        let fresh = self.pending.as_ref().is_none_or(|p| p.key != key);
        if fresh {
            self.pending = None;
            self.line_len = 0;
            let wait = self.start(now, op)?;
            self.pending = Some(Pending {
                key,
                deadline: now + self.config.timeout,
                wait,
                got: 0,
                last_byte: now,
            });
            if self.draining.is_none() {
                self.issue(op)?;
            }
        } else if self.draining.is_some() {
            if !self.drained(now)? {
                if self.pending.as_ref().is_some_and(|p| now >= p.deadline) {
                    self.pending = None;
                    return Err(nb::Error::Other(PrologixError::Timeout));
                }
                return Err(nb::Error::WouldBlock);
            }
            self.issue(op)?;
        }
        if fresh && self.draining.is_some() {
            return Err(nb::Error::WouldBlock);
        }
        let r = self.collect(now, op);
        if !matches!(r, Err(nb::Error::WouldBlock)) {
            self.pending = None;
        }
        r
    }
}

/// Links for examples and tests.
#[doc(hidden)]
pub mod tests_support {
    /// A link that accepts everything and answers nothing.
    #[derive(Debug, Default)]
    pub struct Silent;
    impl embedded_io::ErrorType for Silent {
        type Error = core::convert::Infallible;
    }
    impl embedded_io::Read for Silent {
        fn read(&mut self, _buf: &mut [u8]) -> Result<usize, Self::Error> {
            Ok(0)
        }
    }
    impl embedded_io::ReadReady for Silent {
        fn read_ready(&mut self) -> Result<bool, Self::Error> {
            Ok(false)
        }
    }
    impl embedded_io::Write for Silent {
        fn write(&mut self, buf: &[u8]) -> Result<usize, Self::Error> {
            Ok(buf.len())
        }
        fn flush(&mut self) -> Result<(), Self::Error> {
            Ok(())
        }
    }
}
