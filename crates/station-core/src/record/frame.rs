//! Framing: `COBS(version ++ postcard(record)) ++ 0x00`.

use super::Record;
use core::fmt;

/// The version byte of the current record layout.
pub const FRAME_VERSION: u8 = 2;

/// A buffer this long takes any encoded [`Record`]: the largest, an operation record with every
/// varint at its longest, is 147 bytes (a test pins it); the rest is room for a later layout.
pub const MAX_FRAME: usize = 192;

/// Why a frame could not be made or read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameError {
    /// [`encode`]: the output buffer is too small (use [`MAX_FRAME`]).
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
    /// The host-side `FrameDecoder` found no zero within its frame limit; the bytes up to the next
    /// zero are dropped.
    TooLong,
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FrameError::BufferTooSmall => f.write_str("frame buffer too small"),
            FrameError::Serialize => f.write_str("record could not be serialised"),
            FrameError::Empty => f.write_str("empty frame"),
            FrameError::Cobs => f.write_str("frame is not valid COBS"),
            FrameError::VersionMismatch { found, expected } => {
                write!(
                    f,
                    "record frame version {found}, this build reads version {expected}"
                )
            }
            FrameError::Malformed => f.write_str("frame payload is not a record"),
            FrameError::TrailingBytes => f.write_str("bytes after the record in the frame"),
            FrameError::TooLong => f.write_str("frame longer than the decoder's limit"),
        }
    }
}

impl core::error::Error for FrameError {}

/// Encodes `record` as one frame into `buf`; returns the frame, terminating zero included.
pub fn encode<'a>(record: &Record, buf: &'a mut [u8]) -> Result<&'a [u8], FrameError> {
    match postcard::to_slice_cobs(&(FRAME_VERSION, record), buf) {
        Ok(frame) => Ok(frame),
        Err(postcard::Error::SerializeBufferFull) => Err(FrameError::BufferTooSmall),
        Err(_) => Err(FrameError::Serialize),
    }
}

/// Decodes COBS in place; returns the decoded length. `buf` holds no zero.
fn cobs_decode_in_place(buf: &mut [u8]) -> Result<usize, FrameError> {
    let len = buf.len();
    let (mut read, mut write) = (0usize, 0usize);
    while read < len {
        let code = buf[read] as usize;
        if code == 0 {
            return Err(FrameError::Cobs);
        }
        read += 1;
        let n = code - 1;
        let end = read
            .checked_add(n)
            .filter(|&e| e <= len)
            .ok_or(FrameError::Cobs)?;
        if buf[read..end].contains(&0) {
            return Err(FrameError::Cobs);
        }
        buf.copy_within(read..end, write);
        write += n;
        read = end;
        if code != 0xFF && read < len {
            buf[write] = 0;
            write += 1;
        }
    }
    Ok(write)
}

/// Decodes one frame (with or without its terminating zero); `frame` is overwritten.
pub fn decode(frame: &mut [u8]) -> Result<Record, FrameError> {
    let len = match frame.last() {
        Some(0) => frame.len() - 1,
        _ => frame.len(),
    };
    let body = &mut frame[..len];
    if body.is_empty() {
        return Err(FrameError::Empty);
    }
    let n = cobs_decode_in_place(body)?;
    let payload = &body[..n];
    let (&version, rest) = payload.split_first().ok_or(FrameError::Empty)?;
    if version != FRAME_VERSION {
        return Err(FrameError::VersionMismatch {
            found: version,
            expected: FRAME_VERSION,
        });
    }
    match postcard::take_from_bytes::<Record>(rest) {
        Ok((record, [])) => Ok(record),
        Ok(_) => Err(FrameError::TrailingBytes),
        Err(_) => Err(FrameError::Malformed),
    }
}

/// Splits a host-side byte stream into frames on the zero bytes and decodes them.
///
/// ```
/// use station_core::record::{encode, FrameDecoder, EndReason, CampaignEndRecord, Record, MAX_FRAME};
/// use station_core::time::Instant;
/// let rec = Record::CampaignEnd(CampaignEndRecord {
///     ops: 10, cycles: 5, faults: 0, time: Instant::from_millis(9), reason: EndReason::Completed,
/// });
/// let mut buf = [0u8; MAX_FRAME];
/// let frame = encode(&rec, &mut buf).unwrap().to_vec();
/// let mut dec = FrameDecoder::new();
/// dec.feed(&frame[..3]);
/// assert!(dec.next_record().is_none()); // not complete yet
/// dec.feed(&frame[3..]);
/// assert_eq!(dec.next_record(), Some(Ok(rec)));
/// assert_eq!(dec.next_record(), None);
/// ```
#[cfg(feature = "std")]
#[derive(Clone, Debug)]
pub struct FrameDecoder {
    buf: std::vec::Vec<u8>,
    start: usize,
    max_frame: usize,
    discarding: bool,
}

#[cfg(feature = "std")]
impl Default for FrameDecoder {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(feature = "std")]
impl FrameDecoder {
    /// A decoder that takes frames up to [`MAX_FRAME`] bytes.
    pub fn new() -> Self {
        Self::with_max_frame(MAX_FRAME)
    }

    /// A decoder that takes frames up to `max_frame` bytes (at least 1).
    pub fn with_max_frame(max_frame: usize) -> Self {
        FrameDecoder {
            buf: std::vec::Vec::new(),
            start: 0,
            max_frame: max_frame.max(1),
            discarding: false,
        }
    }

    /// Appends bytes of the stream.
    pub fn feed(&mut self, bytes: &[u8]) {
        if self.start > 0 && self.start * 2 >= self.buf.len() {
            self.buf.drain(..self.start);
            self.start = 0;
        }
        self.buf.extend_from_slice(bytes);
    }

    /// Bytes fed but not yet taken as a frame.
    pub fn pending(&self) -> usize {
        self.buf.len() - self.start
    }

    /// The next complete frame's record (or its error), `None` until more bytes arrive. Empty frames
    /// (repeated zeros) are skipped; a frame longer than the limit gives one
    /// [`FrameError::TooLong`] and is dropped up to its terminating zero.
    pub fn next_record(&mut self) -> Option<Result<Record, FrameError>> {
        loop {
            let pending = &self.buf[self.start..];
            match pending.iter().position(|&b| b == 0) {
                None => {
                    if pending.len() > self.max_frame {
                        self.start = self.buf.len();
                        if !self.discarding {
                            self.discarding = true;
                            return Some(Err(FrameError::TooLong));
                        }
                    }
                    return None;
                }
                Some(p) => {
                    let (from, to) = (self.start, self.start + p);
                    self.start = to + 1;
                    if self.discarding {
                        self.discarding = false;
                        continue;
                    }
                    if p == 0 {
                        continue;
                    }
                    if p > self.max_frame {
                        return Some(Err(FrameError::TooLong));
                    }
                    return Some(decode(&mut self.buf[from..to]));
                }
            }
        }
    }

    /// Feeds `bytes` and returns every record completed by them.
    pub fn decode_all(&mut self, bytes: &[u8]) -> std::vec::Vec<Result<Record, FrameError>> {
        self.feed(bytes);
        core::iter::from_fn(|| self.next_record()).collect()
    }
}
