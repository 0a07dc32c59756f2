//! `record::decode` on arbitrary bytes: never panics; whatever decodes re-encodes to a frame that
//! decodes to the same record.
#![no_main]

use libfuzzer_sys::fuzz_target;
use station_core::record::{decode, encode, MAX_RECORD_FRAME};

fuzz_target!(|data: &[u8]| {
    let mut frame = data.to_vec();
    if let Ok(record) = decode(&mut frame) {
        let mut buf = [0u8; MAX_RECORD_FRAME];
        let again = encode(&record, &mut buf).expect("a decoded record encodes into MAX_RECORD_FRAME");
        let mut copy = again.to_vec();
        let back = decode(&mut copy).expect("a re-encoded record decodes");
        // compare as bytes: records may hold NaN floats
        let mut buf2 = [0u8; MAX_RECORD_FRAME];
        assert_eq!(encode(&back, &mut buf2).ok(), Some(again));
    }
});
