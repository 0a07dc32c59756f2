//! The record outbox: encoded frames waiting for a busy record sink.

use crate::fault::Fault;
use crate::hal;
use crate::record::Record;

/// Longest encoded record frame the experiments emit (COBS frame with its terminating zero).
pub const FRAME_LEN: usize = crate::record::MAX_RECORD_FRAME;

/// Frames the experiments can hold for a sink that is busy.
pub const OUTBOX_FRAMES: usize = 6;

/// Encoded record frames waiting for the record sink, oldest first.
///
/// # Contract
/// Frames leave in the order they were pushed; [`Outbox::drain`] writes as many as the sink takes
/// and stops at the first `WouldBlock`; a sink error is a [`Fault::Sink`] and the frame stays queued.
/// A push into a full outbox is [`Fault::OutboxFull`], a record too long for a frame
/// [`Fault::RecordTooLarge`].
#[derive(Clone, Debug, Default)]
pub struct Outbox {
    frames: heapless::Deque<heapless::Vec<u8, FRAME_LEN>, OUTBOX_FRAMES>,
}

impl Outbox {
    /// An empty outbox.
    pub const fn new() -> Self {
        Outbox {
            frames: heapless::Deque::new(),
        }
    }

    /// True when nothing waits.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Frames waiting.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Encodes one frame with `encode`, which writes into the buffer it is given and returns the
    /// length used, or `None` when the record does not fit.
    pub fn push_with(
        &mut self,
        encode: impl FnOnce(&mut [u8]) -> Option<usize>,
    ) -> Result<(), Fault> {
        if self.frames.is_full() {
            return Err(Fault::OutboxFull);
        }
        let mut buf = [0u8; FRAME_LEN];
        let n = encode(&mut buf).ok_or(Fault::RecordTooLarge)?;
        let frame = heapless::Vec::from_slice(buf.get(..n).ok_or(Fault::RecordTooLarge)?)
            .map_err(|_| Fault::RecordTooLarge)?;
        self.frames.push_back(frame).map_err(|_| Fault::OutboxFull)
    }

    /// Encodes `record` into a frame at the back of the queue.
    pub fn push(&mut self, record: &Record) -> Result<(), Fault> {
        self.push_with(|buf| crate::record::encode(record, buf).ok().map(|f| f.len()))
    }

    /// Writes waiting frames into `sink`: `Ok(true)` when the outbox is empty afterwards,
    /// `Ok(false)` when the sink is busy.
    pub fn drain<W: hal::RecordSink>(&mut self, sink: &mut W) -> Result<bool, Fault> {
        while let Some(frame) = self.frames.front() {
            match sink.write_record(frame) {
                Ok(()) => {
                    self.frames.pop_front();
                }
                Err(nb::Error::WouldBlock) => return Ok(false),
                Err(nb::Error::Other(e)) => return Err(Fault::Sink(hal::Error::kind(&e))),
            }
        }
        Ok(true)
    }
}
