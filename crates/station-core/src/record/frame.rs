//! Framing: `COBS(version ++ postcard(record)) ++ 0x00`. COBS both ways is postcard's own
//! (`to_slice_cobs`, `from_bytes_cobs`, and its `CobsAccumulator` for a stream), so encoding,
//! decoding and the stream decoder all work without `std`.

use super::Record;
use core::fmt;
use postcard::accumulator::{CobsAccumulator, FeedResult};
use serde::de::{Deserialize, Deserializer, SeqAccess, Visitor};

/// The version byte of the current record layout.
pub const FRAME_VERSION: u8 = 4;

/// A buffer this long takes any encoded [`Record`]: the largest, an operation record with every
/// varint at its longest, is 148 bytes (a test pins it); the rest is room for a later layout.
pub const MAX_RECORD_FRAME: usize = 192;

/// Why a frame could not be made or read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecordFrameError {
    /// [`encode`]: the output buffer is too small (use [`MAX_RECORD_FRAME`]).
    BufferTooSmall,
    /// [`encode`]: the serializer failed otherwise.
    Serialize,
    /// The frame holds no bytes.
    Empty,
    /// The bytes are not valid COBS (a zero inside, or a group running past the end).
    Cobs,
    /// The frame was written with another record layout.
    VersionMismatch {
        /// The version byte of the frame.
        found: u8,
        /// [`FRAME_VERSION`].
        expected: u8,
    },
    /// The payload is not a record of this layout.
    Malformed,
    /// Bytes left over after the record.
    TrailingBytes,
    /// The [`FrameDecoder`] found no zero within [`MAX_RECORD_FRAME`] bytes; the bytes up to the next zero
    /// are dropped.
    TooLong,
}

impl fmt::Display for RecordFrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RecordFrameError::BufferTooSmall => f.write_str("frame buffer too small"),
            RecordFrameError::Serialize => f.write_str("record could not be serialised"),
            RecordFrameError::Empty => f.write_str("empty frame"),
            RecordFrameError::Cobs => f.write_str("frame is not valid COBS"),
            RecordFrameError::VersionMismatch { found, expected } => {
                write!(
                    f,
                    "record frame version {found}, this build reads version {expected}"
                )
            }
            RecordFrameError::Malformed => f.write_str("frame payload is not a record"),
            RecordFrameError::TrailingBytes => f.write_str("bytes after the record in the frame"),
            RecordFrameError::TooLong => f.write_str("frame longer than the decoder's limit"),
        }
    }
}

impl core::error::Error for RecordFrameError {}

/// Encodes `record` as one frame into `buf`; returns the frame, terminating zero included.
pub fn encode<'a>(record: &Record, buf: &'a mut [u8]) -> Result<&'a [u8], RecordFrameError> {
    match postcard::to_slice_cobs(&(FRAME_VERSION, record), buf) {
        Ok(frame) => Ok(frame),
        Err(postcard::Error::SerializeBufferFull) => Err(RecordFrameError::BufferTooSmall),
        Err(_) => Err(RecordFrameError::Serialize),
    }
}

/// What a frame's bytes hold once COBS is undone: the record, or why there is none. Deserialised
/// as a tuple (version, record, anything left), so one pass tells every error apart.
struct Payload(Result<Record, RecordFrameError>);

impl<'de> Deserialize<'de> for Payload {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_tuple(3, PayloadVisitor)
    }
}

struct PayloadVisitor;

impl<'de> Visitor<'de> for PayloadVisitor {
    type Value = Payload;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a version byte and a record")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Payload, A::Error> {
        let Ok(Some(version)) = seq.next_element::<u8>() else {
            return Ok(Payload(Err(RecordFrameError::Empty)));
        };
        if version != FRAME_VERSION {
            return Ok(Payload(Err(RecordFrameError::VersionMismatch {
                found: version,
                expected: FRAME_VERSION,
            })));
        }
        let Ok(Some(record)) = seq.next_element::<Record>() else {
            return Ok(Payload(Err(RecordFrameError::Malformed)));
        };
        Ok(Payload(match seq.next_element::<u8>() {
            Ok(Some(_)) => Err(RecordFrameError::TrailingBytes),
            _ => Ok(record),
        }))
    }
}

/// Decodes one frame (with or without its terminating zero); `frame` is overwritten.
pub fn decode(frame: &mut [u8]) -> Result<Record, RecordFrameError> {
    let len = match frame.last() {
        Some(0) => frame.len() - 1,
        _ => frame.len(),
    };
    let body = &mut frame[..len];
    if body.is_empty() {
        return Err(RecordFrameError::Empty);
    }
    // postcard's COBS stops at a zero; inside a frame one is an error.
    if body.contains(&0) {
        return Err(RecordFrameError::Cobs);
    }
    match postcard::from_bytes_cobs::<Payload>(body) {
        Ok(Payload(r)) => r,
        Err(_) => Err(RecordFrameError::Cobs),
    }
}

/// Splits a byte stream into frames on the zero bytes and decodes them, with a fixed buffer of one
/// frame (postcard's `CobsAccumulator`), so a board can read records as well as the host.
///
/// ```
/// use station_core::record::{encode, FrameDecoder, EndReason, CampaignEndRecord, Record, MAX_RECORD_FRAME};
/// use station_core::time::Instant;
/// let rec = Record::CampaignEnd(CampaignEndRecord {
///     ops: 10, cycles: 5, faults: 0, time: Instant::from_millis(9), reason: EndReason::Completed,
/// });
/// let mut buf = [0u8; MAX_RECORD_FRAME];
/// let frame = encode(&rec, &mut buf).unwrap();
/// let mut dec = FrameDecoder::new();
/// let mut bytes = &frame[..3];
/// assert!(dec.next_record(&mut bytes).is_none()); // not complete yet
/// assert_eq!(dec.pending(), 3);
/// let mut bytes = &frame[3..];
/// assert_eq!(dec.next_record(&mut bytes), Some(Ok(rec)));
/// assert!(bytes.is_empty());
/// assert_eq!(dec.next_record(&mut bytes), None);
/// ```
///
/// # Contract
/// Empty frames (repeated zeros) are skipped; a frame longer than [`MAX_RECORD_FRAME`] gives one
/// [`RecordFrameError::TooLong`] and is dropped up to its terminating zero; at most [`MAX_RECORD_FRAME`] bytes
/// are held between calls ([`FrameDecoder::pending`]).
pub struct FrameDecoder {
    acc: CobsAccumulator<{ MAX_RECORD_FRAME + 1 }>,
    held: usize,
    discarding: bool,
}

impl Default for FrameDecoder {
    fn default() -> Self {
        Self::new()
    }
}

impl fmt::Debug for FrameDecoder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FrameDecoder")
            .field("held", &self.held)
            .field("discarding", &self.discarding)
            .finish_non_exhaustive()
    }
}

impl FrameDecoder {
    /// A decoder with nothing held.
    pub const fn new() -> Self {
        FrameDecoder {
            acc: CobsAccumulator::new(),
            held: 0,
            discarding: false,
        }
    }

    /// Bytes taken but not yet complete as a frame.
    pub fn pending(&self) -> usize {
        self.held
    }

    /// Takes bytes from the front of `bytes` until a frame completes and returns its record (or
    /// its error), `bytes` then holding the rest; `None` when `bytes` is used up first (it is then
    /// empty, and the part of a frame it held is kept for the next call).
    pub fn next_record(&mut self, bytes: &mut &[u8]) -> Option<Result<Record, RecordFrameError>> {
        while let Some(&first) = bytes.first() {
            let zero = bytes.iter().position(|&b| b == 0);
            if self.discarding {
                *bytes = zero.map_or(&[][..], |p| &bytes[p + 1..]);
                self.discarding = zero.is_none();
                continue;
            }
            if self.held == 0 && first == 0 {
                *bytes = &bytes[1..];
                continue;
            }
            if self.held + zero.unwrap_or(bytes.len()) > MAX_RECORD_FRAME {
                self.acc = CobsAccumulator::new();
                self.held = 0;
                *bytes = zero.map_or(&[][..], |p| &bytes[p + 1..]);
                self.discarding = zero.is_none();
                return Some(Err(RecordFrameError::TooLong));
            }
            let (out, rest) = match self.acc.feed::<Payload>(bytes) {
                FeedResult::Consumed => {
                    self.held += bytes.len();
                    *bytes = &[];
                    return None;
                }
                FeedResult::Success { data, remaining } => (data.0, remaining),
                FeedResult::DeserError(remaining) => (Err(RecordFrameError::Cobs), remaining),
                FeedResult::OverFull(remaining) => (Err(RecordFrameError::TooLong), remaining),
            };
            self.held = 0;
            *bytes = rest;
            return Some(out);
        }
        None
    }

    /// Every record completed by `bytes`.
    #[cfg(feature = "std")]
    pub fn decode_all(
        &mut self,
        mut bytes: &[u8],
    ) -> std::vec::Vec<Result<Record, RecordFrameError>> {
        core::iter::from_fn(|| self.next_record(&mut bytes)).collect()
    }
}
