//! The simulated record sink: framed records into a shared byte stream, as a UART to the host would
//! carry them, and failure injection.
//!
//! The runner decodes the stream with [`station_core::record::FrameDecoder`], so the
//! records take the same path (postcard, COBS, version byte) as on a real board.
//!
//! ```
//! use station_sim::sink::SimSink;
//! use station_core::hal::RecordSink;
//! let mut sink = SimSink::new();
//! let host = sink.clone();
//! sink.write_record(&[1, 2, 0]).unwrap();
//! assert_eq!(host.take_bytes(), vec![1, 2, 0]);
//! assert_eq!(host.frames_written(), 1);
//! let mut rx = Vec::new();
//! sink.write_record(&[3, 0]).unwrap();
//! host.take_into(&mut rx);
//! assert_eq!(rx, vec![3, 0]);
//! assert!(host.is_empty());
//! host.take_into(&mut rx);
//! assert!(rx.is_empty());
//! ```
//!
//! # Contract
//! - Clones share the stream; [`SimSink::take_bytes`] and [`SimSink::take_into`] hand over
//!   everything written since the last call.
//! - After [`SimSink::fail_after`] `n` more frames, every write fails with `ErrorKind::Full`; a
//!   failed frame is not added to the stream.

use std::cell::RefCell;
use std::rc::Rc;

use station_core::hal::{ErrorKind, ErrorType, RecordSink};

#[derive(Debug, Default)]
struct Inner {
    bytes: Vec<u8>,
    frames: u64,
    fail_after: Option<u64>,
}

/// A record sink writing into a shared byte stream.
#[derive(Clone, Debug, Default)]
pub struct SimSink(Rc<RefCell<Inner>>);

impl SimSink {
    /// An empty stream.
    pub fn new() -> Self {
        SimSink::default()
    }

    /// Takes the bytes written so far.
    pub fn take_bytes(&self) -> Vec<u8> {
        std::mem::take(&mut self.0.borrow_mut().bytes)
    }

    /// True when nothing has been written since the last take.
    pub fn is_empty(&self) -> bool {
        self.0.borrow().bytes.is_empty()
    }

    /// Moves the bytes written so far into `out` (cleared first), and keeps `out`'s old buffer for
    /// the stream: a host that polls every step and passes the same `out` allocates nothing.
    pub fn take_into(&self, out: &mut Vec<u8>) {
        out.clear();
        std::mem::swap(out, &mut self.0.borrow_mut().bytes);
    }

    /// Frames accepted so far.
    pub fn frames_written(&self) -> u64 {
        self.0.borrow().frames
    }

    /// Fails every write once `n` more frames have been accepted.
    pub fn fail_after(&self, n: u64) {
        let mut s = self.0.borrow_mut();
        s.fail_after = Some(s.frames + n);
    }
}

impl ErrorType for SimSink {
    type Error = ErrorKind;
}

impl RecordSink for SimSink {
    fn write_record(&mut self, frame: &[u8]) -> nb::Result<(), ErrorKind> {
        let mut s = self.0.borrow_mut();
        if s.fail_after.is_some_and(|n| s.frames >= n) {
            return Err(nb::Error::Other(ErrorKind::Full));
        }
        s.bytes.extend_from_slice(frame);
        s.frames += 1;
        Ok(())
    }
}
