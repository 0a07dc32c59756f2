//! The bodies of the fuzz targets, one function each, shared by the cargo-fuzz binaries in
//! `fuzz_targets/` (nightly, `cargo fuzz`) and by their stable, bounded equivalents in
//! `../tests/parser_props.rs` (every `cargo test`), so both run the same code. Each panics on a
//! broken property.

use dl1080_sim::command::parse;
use dl1080_sim::panel::Panel;
use dl1080_sim::sources::Constant;
use dl1080_sim::SimDl1080;
use gpib::sim::{complete, BusTiming, SimBus};
use gpib::{Address, Controller, Terminator};
use station_core::dl1080::profile::{decode, encode, Options};
use station_time::{Duration, Instant};

/// Target `command_parse`: `parse` on each `;`-separated unit and
/// `Panel::apply_line` on the whole input never panic; a line that loads leaves a panel whose own
/// lines load back to the same panel, and one that does not leaves the panel as it was.
pub fn command_parse(data: &[u8]) {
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
}

/// Target `device_messages`: the recorder on the simulated bus, fed the
/// input split at 0xFF into program messages (EOI on the last byte of each, at most 64), still
/// answers `*IDN?` after a device clear.
pub fn device_messages(data: &[u8]) {
    let a = Address::new(16).unwrap();
    let mut bus = SimBus::new(BusTiming::default());
    bus.attach(Box::new(SimDl1080::new(a, Constant([1.0, -3.0]))))
        .unwrap();
    let mut now = Instant::ZERO;
    let mut buf = vec![0u8; 20_000];
    for msg in data.split(|&b| b == 0xFF).take(64) {
        complete(&mut bus, &mut now, 10, |b, t| b.write(t, a, msg, true))
            .unwrap()
            .unwrap();
        let _ = complete(&mut bus, &mut now, 10, |b, t| {
            b.read(t, a, &mut buf, Terminator::Eoi)
        });
        if let Some(t) = bus.next_event() {
            bus.advance(t.min(now + Duration::from_millis(50)));
        }
    }
    complete(&mut bus, &mut now, 10, |b, t| b.device_clear(t, Some(a)))
        .unwrap()
        .unwrap();
    complete(&mut bus, &mut now, 10, |b, t| {
        b.write(t, a, b"*CLS;*IDN?", true)
    })
    .unwrap()
    .unwrap();
    let d = complete(&mut bus, &mut now, 10, |b, t| {
        b.read(t, a, &mut buf, Terminator::Eoi)
    })
    .unwrap()
    .unwrap();
    assert!(buf[..d.len].starts_with(b"DATA LABORATORIES,DL1080"));
}

/// Target `profile_decode`: the firmware's `profile::decode` on the input
/// split into lines never panics; what decodes encodes again, and that decodes to the same settings.
pub fn profile_decode(data: &[u8]) {
    let lines: Vec<&[u8]> = data.split(|&b| b == b'\n').collect();
    if let Ok(s) = decode(lines.iter().copied()) {
        let again = encode(&s, &Options::default()).expect("decoded settings encode");
        let back = decode(again.iter().map(|l| &l[..])).expect("encoded settings decode");
        assert_eq!(back, s);
    }
}
