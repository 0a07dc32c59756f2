//! The simulated DL1080 on the simulated bus, fed arbitrary program messages (split at 0xFF, EOI
//! on the last byte of each): nothing panics and afterwards the recorder still answers `*IDN?`.
#![no_main]

// each target runs one of the shared bodies
#[allow(dead_code)]
#[path = "../bodies.rs"]
mod bodies;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| bodies::device_messages(data));
