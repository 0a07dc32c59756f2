//! The host's end of the board link ([`crate::link`]): waits for the board's `Hello`, sends the
//! campaign's [`Start`], then hands out what the board sends (its records, beats and end),
//! answering each with the operator's stop when it has been pressed.
//!
//! # Contract
//! - A frame sent again (the same sequence number as the last one answered) is answered again
//!   from the cache and not handed out twice.
//! - A frame of the full-peripheral link (`station_link`'s version) is an error that says so;
//!   other bad frames are answered with `Nak` (at most [`MAX_BAD_FRAMES`] in a row).
//! - The transport's read timeout bounds every wait.

use crate::link::{Beat, Down, Up, VERSION};
use station_link::frame::{self, Accumulator, Fed, FrameError, MAX_FRAME};
use station_link::msg::{NakReason, Start};
use std::io::{Read, Write};

/// Bad frames in a row before the host gives up.
pub const MAX_BAD_FRAMES: u32 = 16;

/// What the board sent.
#[derive(Clone, Debug, PartialEq)]
pub enum FromBoard {
    /// One record frame.
    Record(Vec<u8>),
    /// Where the campaign is.
    Beat(Beat),
    /// The campaign has ended.
    Ended(Beat),
}

/// Why the host's side of the link failed.
#[derive(Debug)]
pub enum HostLinkError {
    /// The transport failed, ended or timed out.
    Io(std::io::Error),
    /// Too many bad frames in a row.
    BadFrames(FrameError),
    /// The board speaks the full-peripheral link.
    OtherMode,
    /// The board refused the campaign.
    SetupFailed(String),
    /// A message out of place.
    Unexpected(&'static str),
}

impl std::fmt::Display for HostLinkError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            HostLinkError::Io(e) => write!(f, "the link failed: {e}"),
            HostLinkError::BadFrames(e) => {
                write!(f, "{MAX_BAD_FRAMES} bad frames in a row, the last: {e}")
            }
            HostLinkError::OtherMode => f.write_str(
                "the board runs the full-peripheral link (its peripherals served by the host): \
                 run without --board-peripherals",
            ),
            HostLinkError::SetupFailed(s) => write!(f, "the board refused the campaign: {s}"),
            HostLinkError::Unexpected(s) => write!(f, "the board sent {s} out of place"),
        }
    }
}

impl std::error::Error for HostLinkError {}

/// The host's end.
pub struct BoardHost<T> {
    transport: T,
    rx: Accumulator,
    last: Option<(u16, Vec<u8>)>,
    stop: bool,
    /// Operations done at the board's resume from its stored position (`None`: fresh).
    pub resumed: Option<u64>,
    /// What the board said it is.
    pub board: String,
}

impl<T: Read + Write> BoardHost<T> {
    /// Waits for the board's `Hello`, sends `start` and waits for it to be ready.
    pub fn connect(transport: T, start: &Start) -> Result<Self, HostLinkError> {
        let mut h = BoardHost {
            transport,
            rx: Accumulator::new(),
            last: None,
            stop: false,
            resumed: None,
            board: String::new(),
        };
        let board = h.exchange(
            |up| match up {
                Up::Hello { board } => Ok(board.to_string()),
                _ => Err(HostLinkError::Unexpected("a message before Hello")),
            },
            Down::Start(start.clone()),
        )?;
        h.board = board;
        let resumed = h.exchange(
            |up| match up {
                Up::Ready { resumed, .. } => Ok(resumed),
                Up::SetupFailed { field } => Err(HostLinkError::SetupFailed(field.to_string())),
                _ => Err(HostLinkError::Unexpected("a message before Ready")),
            },
            Down::Ack { stop: false },
        )?;
        h.resumed = resumed;
        Ok(h)
    }

    /// Presses the operator's stop: the next answer carries it.
    pub fn stop(&mut self) {
        self.stop = true;
    }

    /// The board's next message.
    pub fn receive(&mut self) -> Result<FromBoard, HostLinkError> {
        let ack = Down::Ack { stop: self.stop };
        self.exchange(
            |up| match up {
                Up::Record { frame } => Ok(FromBoard::Record(frame.to_vec())),
                Up::Beat(b) => Ok(FromBoard::Beat(b)),
                Up::Ended(b) => Ok(FromBoard::Ended(b)),
                _ => Err(HostLinkError::Unexpected("a start message")),
            },
            ack,
        )
    }

    /// Reads the next new frame, takes it with `take` and answers it with `answer`.
    fn exchange<R>(
        &mut self,
        mut take: impl FnMut(Up<'_>) -> Result<R, HostLinkError>,
        answer: Down,
    ) -> Result<R, HostLinkError> {
        let mut bad = 0;
        loop {
            let mut frame = self.read_frame()?;
            let err = match frame::unframe_as(VERSION, &mut frame) {
                Ok((seq, body)) => match frame::parse::<Up<'_>>(&frame[body]) {
                    Ok(_) if self.last.as_ref().is_some_and(|(s, _)| *s == seq) => {
                        let cached = self
                            .last
                            .as_ref()
                            .map(|(_, b)| b.clone())
                            .unwrap_or_default();
                        self.send(&cached)?;
                        continue;
                    }
                    Ok(up) => {
                        let r = take(up)?;
                        let mut buf = [0u8; MAX_FRAME];
                        let bytes = frame::encode_as(VERSION, &answer, seq, &mut buf)
                            .map_err(HostLinkError::BadFrames)?
                            .to_vec();
                        self.send(&bytes)?;
                        self.last = Some((seq, bytes));
                        return Ok(r);
                    }
                    Err(e) => e,
                },
                Err(FrameError::Version { got })
                    if got == station_link::frame::PROTOCOL_VERSION =>
                {
                    return Err(HostLinkError::OtherMode)
                }
                Err(e) => e,
            };
            bad += 1;
            if bad >= MAX_BAD_FRAMES {
                return Err(HostLinkError::BadFrames(err));
            }
            let mut buf = [0u8; MAX_FRAME];
            if let Ok(nak) = frame::encode_as(VERSION, &Down::Nak(NakReason::BadFrame), 0, &mut buf)
            {
                let nak = nak.to_vec();
                self.send(&nak)?;
            }
        }
    }

    fn send(&mut self, bytes: &[u8]) -> Result<(), HostLinkError> {
        self.transport.write_all(bytes).map_err(HostLinkError::Io)?;
        self.transport.flush().map_err(HostLinkError::Io)
    }

    fn read_frame(&mut self) -> Result<Vec<u8>, HostLinkError> {
        let mut byte = [0u8; 1];
        loop {
            match self.transport.read(&mut byte) {
                Ok(0) => return Err(HostLinkError::Io(std::io::ErrorKind::UnexpectedEof.into())),
                Ok(_) => {}
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(HostLinkError::Io(e)),
            }
            match self.rx.feed(byte[0]) {
                Fed::More | Fed::Overflow => {}
                Fed::Frame(n) => return Ok(self.rx.frame(n).to_vec()),
            }
        }
    }
}
