//! `command::parse` and `Panel::apply_line` on arbitrary bytes: never panic; a line that loads
//! leaves a panel whose own lines load back to the same panel.
#![no_main]

// each target runs one of the shared bodies
#[allow(dead_code)]
#[path = "../bodies.rs"]
mod bodies;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| bodies::command_parse(data));
