//! The link of a board that drives the rig with its own peripherals: only the campaign's start,
//! its records and the operator's stop cross it (the host serves nothing).
//!
//! Frames are `station_link`'s (`COBS(version ++ seq ++ postcard(body) ++ crc32c) ++ 0`) with
//! their own version byte, [`VERSION`], so that a board and a host of different link modes
//! refuse each other's first frame instead of misreading it. The board is the client: each
//! [`Up`] message waits for its [`Down`] answer.
//!
//! | board sends | host answers |
//! |---|---|
//! | `Hello { board }` (at boot) | `Start(Start)`: the campaign's description, as the full-peripheral link sends it |
//! | `Ready { resumed, beat }` / `SetupFailed { field }` | `Ack { stop }` |
//! | `Record { frame }` (each record frame, as the firmware writes it) | `Ack { stop }` |
//! | `Beat(Beat)` (once a second of board time) | `Ack { stop }` |
//! | `Ended(Beat)` (the campaign finished or stopped; outputs off) | `Ack { stop }` |
//!
//! `stop: true` is the operator's stop: the board's next poll drives every output safe and ends
//! the campaign with its fault record.
//!
//! # Contract
//! - A bad or missing answer makes the board send the same frame again (same sequence number:
//!   the host does not deliver a record twice), at most [`RESENDS`] times; then the link is
//!   lost: the record sink fails, so the firmware stops with every output off.
//! - The transport's `read` returns an error after its timeout (the board's UART does after
//!   [`READ_TIMEOUT_MS`]); nothing here blocks otherwise, panics or allocates.

use core::cell::RefCell;
use embedded_io::{Read, Write};
use serde::{Deserialize, Serialize};
use station_core::hal::{self, ErrorKind, RecordSink};
use station_link::frame::{self, Accumulator, Fed, FrameError, MAX_FRAME};
use station_link::msg::{NakReason, Start};
// The retry bounds and the failures are those of the full-peripheral link: one exchange, resent
// after a bad or missing answer, as there.
pub use station_link::board::{LinkError, RESENDS, STALE};

/// The first byte of every frame of this link (`station_link`'s full-peripheral link is 3).
pub const VERSION: u8 = 0x42;
/// How long the board's transport waits for a byte of an answer.
pub const READ_TIMEOUT_MS: u32 = 5_000;

pub use crate::station::Beat;

/// A message of the board.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Up<'a> {
    /// The board has booted.
    Hello {
        /// What the board is.
        board: &'a str,
    },
    /// The machine is built and the outputs are off; the campaign starts.
    Ready {
        /// Operations done when it resumed from a stored position (`None`: from the start).
        resumed: Option<u64>,
        /// Where it is.
        beat: Beat,
    },
    /// The board could not build the campaign.
    SetupFailed {
        /// What it refused.
        field: &'a str,
    },
    /// One record frame (COBS, terminating zero included).
    Record {
        /// The frame.
        frame: &'a [u8],
    },
    /// Where the campaign is.
    Beat(Beat),
    /// The campaign has ended; every output is off.
    Ended(Beat),
}

/// The host's answer.
// `Start` comes once; boxing it would need a heap on the board.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Down {
    /// What to run (the answer to `Hello`).
    Start(Start),
    /// Received; `stop`: the operator pressed stop.
    Ack {
        /// Stop the campaign.
        stop: bool,
    },
    /// The host could not use the frame: send it again.
    Nak(NakReason),
}

/// The board's end of the link.
pub struct BoardLink<T> {
    transport: T,
    seq: u16,
    tx: [u8; MAX_FRAME],
    rx: Accumulator,
    stop: bool,
    lost: Option<LinkError>,
}

impl<T: Read + Write> BoardLink<T> {
    /// The link over `transport` (the ST-LINK's virtual COM port).
    pub fn new(transport: T) -> Self {
        BoardLink {
            transport,
            seq: 0,
            tx: [0; MAX_FRAME],
            rx: Accumulator::new(),
            stop: false,
            lost: None,
        }
    }

    /// Starts the link over after a loss (a host that went away and is back): the next call
    /// sends again, its answers parsed from a clean buffer.
    pub fn reconnect(&mut self) {
        self.lost = None;
        self.stop = false;
        self.rx.clear();
    }

    /// Whether the operator's stop has come (in any answer so far).
    pub fn stop_requested(&self) -> bool {
        self.stop
    }

    /// The failure that lost the link, if it is lost.
    pub fn lost(&self) -> Option<LinkError> {
        self.lost
    }

    /// Sends `up` and waits for its answer; `Ack { stop }` is remembered
    /// ([`BoardLink::stop_requested`]). A lost link fails every later call at once.
    pub fn call(&mut self, up: &Up<'_>) -> Result<Down, LinkError> {
        if let Some(e) = self.lost {
            return Err(e);
        }
        let r = self.exchange(up);
        match &r {
            Ok(Down::Ack { stop: true }) => self.stop = true,
            Ok(_) => {}
            Err(e) => self.lost = Some(*e),
        }
        r
    }

    /// [`BoardLink::call`] of a message answered with `Ack`: whether to stop.
    pub fn notify(&mut self, up: &Up<'_>) -> Result<bool, LinkError> {
        match self.call(up)? {
            Down::Ack { stop } => Ok(stop),
            _ => {
                self.lost = Some(LinkError::Unexpected);
                Err(LinkError::Unexpected)
            }
        }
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

    /// The answer to the frame just sent: `Ok(None)` for one of another sequence number.
    fn answer(&mut self) -> Result<Result<Option<Down>, LinkError>, LinkError> {
        let n = match self.read_frame()? {
            Ok(n) => n,
            Err(e) => return Ok(Err(LinkError::Frame(e))),
        };
        let f = self.rx.frame(n);
        let (seq, body) = match frame::unframe_as(VERSION, f) {
            Ok(x) => x,
            Err(e) => return Ok(Err(LinkError::Frame(e))),
        };
        Ok(match frame::parse::<Down>(&f[body]) {
            Err(e) => Err(LinkError::Frame(e)),
            Ok(Down::Nak(r)) => Err(LinkError::Nak(r)),
            Ok(_) if seq != self.seq => Ok(None),
            Ok(d) => Ok(Some(d)),
        })
    }

    fn exchange(&mut self, up: &Up<'_>) -> Result<Down, LinkError> {
        self.seq = self.seq.wrapping_add(1);
        let len = frame::encode_as(VERSION, up, self.seq, &mut self.tx)
            .map_err(|_| LinkError::TooLong)?
            .len();
        let (mut sends, mut stale) = (0, 0);
        'send: loop {
            let out = self.tx.get(..len).ok_or(LinkError::TooLong)?;
            self.transport.write_all(out).map_err(|_| LinkError::Io)?;
            self.transport.flush().map_err(|_| LinkError::Io)?;
            loop {
                match self.answer()? {
                    Ok(Some(d)) => return Ok(d),
                    Ok(None) => {
                        stale += 1;
                        if stale > STALE {
                            return Err(LinkError::Stale);
                        }
                    }
                    Err(e) => {
                        sends += 1;
                        if sends > RESENDS {
                            return Err(e);
                        }
                        continue 'send;
                    }
                }
            }
        }
    }
}

/// The record sink of the link: each record frame is one [`Up::Record`].
pub struct LinkSink<'a, T> {
    link: &'a RefCell<BoardLink<T>>,
}

impl<'a, T> LinkSink<'a, T> {
    /// The sink on `link`.
    pub fn new(link: &'a RefCell<BoardLink<T>>) -> Self {
        LinkSink { link }
    }
}

impl<T> hal::ErrorType for LinkSink<'_, T> {
    type Error = ErrorKind;
}

impl<T: Read + Write> RecordSink for LinkSink<'_, T> {
    fn write_record(&mut self, frame: &[u8]) -> nb::Result<(), ErrorKind> {
        let Ok(mut link) = self.link.try_borrow_mut() else {
            return Err(nb::Error::Other(ErrorKind::Other));
        };
        match link.notify(&Up::Record { frame }) {
            Ok(_) => Ok(()),
            Err(_) => Err(nb::Error::Other(ErrorKind::NoResponse)),
        }
    }
}

impl<T: Read + Write> crate::station::Host for &RefCell<BoardLink<T>> {
    type Error = LinkError;
    fn beat(&mut self, beat: &Beat) -> Result<bool, LinkError> {
        let mut link = self.try_borrow_mut().map_err(|_| LinkError::Unexpected)?;
        link.notify(&Up::Beat(*beat))?;
        Ok(link.stop_requested())
    }
    fn stop_requested(&self) -> bool {
        self.try_borrow().is_ok_and(|l| l.stop_requested())
    }
}

/// `Hello` and the host's [`Start`].
pub fn hello<T: Read + Write>(link: &mut BoardLink<T>, board: &str) -> Result<Start, LinkError> {
    match link.call(&Up::Hello { board })? {
        Down::Start(s) => Ok(s),
        _ => Err(LinkError::Unexpected),
    }
}
