//! `record::FrameDecoder` on an arbitrary byte stream fed in arbitrary pieces: never panics, and
//! never keeps more than one frame limit of undecided bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use station_core::record::{FrameDecoder, MAX_RECORD_FRAME};

fuzz_target!(|data: &[u8]| {
    let Some((&step, stream)) = data.split_first() else {
        return;
    };
    let step = step as usize + 1;
    let mut dec = FrameDecoder::new();
    for chunk in stream.chunks(step) {
        let mut rest = chunk;
        while let Some(r) = dec.next_record(&mut rest) {
            let _ = r;
        }
        assert!(dec.pending() <= MAX_RECORD_FRAME);
    }
});
