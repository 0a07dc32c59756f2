//! The firmware's `dl1080::profile::decode` on arbitrary bytes split into lines: never panics;
//! what decodes encodes again, and that decodes to the same settings.
#![no_main]

// each target runs one of the shared bodies
#[allow(dead_code)]
#[path = "../bodies.rs"]
mod bodies;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| bodies::profile_decode(data));
