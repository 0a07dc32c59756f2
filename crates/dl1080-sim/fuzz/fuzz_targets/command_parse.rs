//! `command::parse` and `Panel::apply_line` on arbitrary bytes: never panic; a line that loads
//! leaves a panel whose own lines load back to the same panel.
#![no_main]

use dl1080_sim::command::parse;
use dl1080_sim::panel::Panel;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    for unit in data.split(|&b| b == b';') {
        let _ = parse(unit);
    }
    let mut p = Panel::default();
    let before = p;
    match p.apply_line(data) {
        Err(_) => assert_eq!(p, before),
        Ok(()) => {
            let mut q = Panel::default();
            for l in p.lines() {
                q.apply_line(l.as_bytes())
                    .expect("the panel's own lines load");
            }
            assert_eq!(q, p);
        }
    }
});
