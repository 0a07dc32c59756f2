//! Frames on the wire: `COBS(version ++ seq ++ postcard(body) ++ crc32c) ++ 0x00`.
//!
//! - `version` is one byte, [`PROTOCOL_VERSION`];
//! - `seq` is the request's sequence number, two bytes little-endian (a response carries the
//!   sequence number of the request it answers);
//! - `body` is a postcard-encoded [`crate::msg::Request`] or [`crate::msg::Response`];
//! - `crc32c` is CRC-32C (Castagnoli) of `version ++ seq ++ body`, four bytes little-endian.
//!
//! ```
//! use station_link::frame::{decode, encode, MAX_FRAME};
//! use station_link::msg::Request;
//! let mut buf = [0u8; MAX_FRAME];
//! let frame = encode(&Request::ReadContact, 7, &mut buf).unwrap().to_vec();
//! assert_eq!(frame.last(), Some(&0));
//! let mut copy = frame.clone();
//! let n = copy.len() - 1; // without the terminating zero
//! let (seq, req): (u16, Request<'_>) = decode(&mut copy[..n]).unwrap();
//! assert_eq!((seq, req), (7, Request::ReadContact));
//! ```
//!
//! # Contract
//! - [`encode`] never writes past its buffer: a body that does not fit is [`FrameError::TooLong`].
//! - [`decode`] never panics on any bytes; it checks, in this order: COBS, length, CRC, version,
//!   postcard (see [`FrameError`]).
//! - [`Accumulator`] splits a byte stream on zero bytes into frames of at most [`MAX_FRAME`] bytes;
//!   a longer run is dropped up to the next zero and reported once as [`FrameError::TooLong`].

use core::fmt;
use serde::{Deserialize, Serialize};

/// The protocol version the first byte of every frame carries.
pub const PROTOCOL_VERSION: u8 = 3;

/// Largest postcard body of a frame.
pub const MAX_BODY: usize = 384;

/// Bytes of a decoded frame besides the body: version, sequence number, CRC.
pub const OVERHEAD: usize = 1 + 2 + 4;

/// Largest frame on the wire, COBS overhead and terminating zero included.
pub const MAX_FRAME: usize = MAX_BODY + OVERHEAD + (MAX_BODY + OVERHEAD) / 254 + 2;

const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISCSI);

/// Why a frame could not be encoded or decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameError {
    /// The bytes are not valid COBS (a zero inside, or a code byte pointing past the end).
    Cobs,
    /// Shorter than version, sequence number and CRC.
    Truncated {
        /// Decoded bytes.
        len: usize,
    },
    /// Longer than [`MAX_FRAME`] (or a body longer than [`MAX_BODY`] to encode).
    TooLong,
    /// The CRC does not match the contents.
    Crc {
        /// CRC carried by the frame.
        got: u32,
        /// CRC of the contents.
        computed: u32,
    },
    /// Another protocol version.
    Version {
        /// The version byte of the frame.
        got: u8,
    },
    /// The body is not a message of this protocol version.
    Body,
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FrameError::Cobs => f.write_str("not a COBS frame"),
            FrameError::Truncated { len } => write!(
                f,
                "frame truncated: {len} bytes, a frame has at least {OVERHEAD}"
            ),
            FrameError::TooLong => write!(f, "frame longer than {MAX_FRAME} bytes"),
            FrameError::Crc { got, computed } => write!(
                f,
                "bad CRC: frame says {got:#010x}, contents give {computed:#010x}"
            ),
            FrameError::Version { got } => write!(
                f,
                "link protocol version {got}, this side speaks version {PROTOCOL_VERSION}"
            ),
            FrameError::Body => f.write_str("the frame's body is not a message of this protocol"),
        }
    }
}

impl core::error::Error for FrameError {}

/// Encodes `msg` with sequence number `seq` into `buf`; returns the frame, terminating zero
/// included.
pub fn encode<'b, M: Serialize>(
    msg: &M,
    seq: u16,
    buf: &'b mut [u8; MAX_FRAME],
) -> Result<&'b [u8], FrameError> {
    encode_as(PROTOCOL_VERSION, msg, seq, buf)
}

/// [`encode`] with another protocol's `version` byte (a link of other messages in the same
/// frames: `station_board::link`).
pub fn encode_as<'b, M: Serialize>(
    version: u8,
    msg: &M,
    seq: u16,
    buf: &'b mut [u8; MAX_FRAME],
) -> Result<&'b [u8], FrameError> {
    let mut raw = [0u8; MAX_BODY + OVERHEAD];
    raw[0] = version;
    raw[1..3].copy_from_slice(&seq.to_le_bytes());
    let body_len = postcard::to_slice(msg, &mut raw[3..3 + MAX_BODY])
        .map_err(|_| FrameError::TooLong)?
        .len();
    let end = 3 + body_len;
    let crc = CRC.checksum(&raw[..end]);
    raw[end..end + 4].copy_from_slice(&crc.to_le_bytes());
    let n = cobs::try_encode(&raw[..end + 4], &mut buf[..MAX_FRAME - 1])
        .map_err(|_| FrameError::TooLong)?;
    buf[n] = 0;
    Ok(&buf[..n + 1])
}

/// Checks one frame (without its terminating zero) in place: COBS, length, CRC, version. Returns
/// the sequence number and where the postcard body lies in `frame` afterwards.
pub fn unframe(frame: &mut [u8]) -> Result<(u16, core::ops::Range<usize>), FrameError> {
    unframe_as(PROTOCOL_VERSION, frame)
}

/// [`unframe`] for the protocol whose first byte is `version`.
pub fn unframe_as(
    version: u8,
    frame: &mut [u8],
) -> Result<(u16, core::ops::Range<usize>), FrameError> {
    if frame.len() > MAX_FRAME {
        return Err(FrameError::TooLong);
    }
    let n = cobs::decode_in_place(frame).map_err(|_| FrameError::Cobs)?;
    let raw = frame.get(..n).ok_or(FrameError::Cobs)?;
    if n < OVERHEAD {
        return Err(FrameError::Truncated { len: n });
    }
    let (contents, tail) = raw.split_at(n - 4);
    let got = u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]);
    let computed = CRC.checksum(contents);
    if got != computed {
        return Err(FrameError::Crc { got, computed });
    }
    if contents[0] != version {
        return Err(FrameError::Version { got: contents[0] });
    }
    Ok((u16::from_le_bytes([contents[1], contents[2]]), 3..n - 4))
}

/// Decodes one frame (without its terminating zero) in place; returns the sequence number and the
/// message, which may borrow from `frame`.
pub fn decode<'f, M: Deserialize<'f>>(frame: &'f mut [u8]) -> Result<(u16, M), FrameError> {
    let (seq, body) = unframe(frame)?;
    let msg = parse(&frame[body])?;
    Ok((seq, msg))
}

/// Parses a body that [`unframe`] located.
pub fn parse<'f, M: Deserialize<'f>>(body: &'f [u8]) -> Result<M, FrameError> {
    postcard::from_bytes(body).map_err(|_| FrameError::Body)
}

/// Collects bytes of a stream until a frame is complete.
#[derive(Debug)]
pub struct Accumulator {
    buf: [u8; MAX_FRAME],
    len: usize,
    overflow: bool,
}

impl Default for Accumulator {
    fn default() -> Self {
        Self::new()
    }
}

/// What one byte did to an [`Accumulator`].
#[derive(Debug, PartialEq, Eq)]
pub enum Fed {
    /// The frame goes on.
    More,
    /// A frame of this many bytes is complete in [`Accumulator::frame`] (without the zero).
    Frame(usize),
    /// A run longer than [`MAX_FRAME`] ended here and was dropped.
    Overflow,
}

impl Accumulator {
    /// An empty accumulator.
    pub const fn new() -> Self {
        Accumulator {
            buf: [0; MAX_FRAME],
            len: 0,
            overflow: false,
        }
    }

    /// Feeds one byte. A zero ends a frame; empty frames (two zeros in a row) are skipped.
    pub fn feed(&mut self, byte: u8) -> Fed {
        if byte == 0 {
            let n = core::mem::take(&mut self.len);
            if core::mem::take(&mut self.overflow) {
                return Fed::Overflow;
            }
            return if n == 0 { Fed::More } else { Fed::Frame(n) };
        }
        if self.len < MAX_FRAME {
            self.buf[self.len] = byte;
            self.len += 1;
        } else {
            self.overflow = true;
        }
        Fed::More
    }

    /// The frame bytes of the last [`Fed::Frame`] (`n` as it said), to decode in place.
    pub fn frame(&mut self, n: usize) -> &mut [u8] {
        let n = n.min(MAX_FRAME);
        &mut self.buf[..n]
    }

    /// Drops a partial frame.
    pub fn clear(&mut self) {
        self.len = 0;
        self.overflow = false;
    }
}
