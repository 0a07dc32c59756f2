//! The firmware's `dl1080::profile::decode` on arbitrary bytes split into lines: never panics;
//! what decodes encodes again, and that decodes to the same settings.
#![no_main]

use libfuzzer_sys::fuzz_target;
use station_core::dl1080::profile::{decode, encode, Options};

fuzz_target!(|data: &[u8]| {
    let lines: Vec<&[u8]> = data.split(|&b| b == b'\n').collect();
    if let Ok(s) = decode(lines.iter().copied()) {
        let again = encode(&s, &Options::default()).expect("decoded settings encode");
        let back = decode(again.iter().map(|l| &l[..])).expect("encoded settings decode");
        assert_eq!(back, s);
    }
});
