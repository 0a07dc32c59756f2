//! The simulated DL1080 on the simulated bus, fed arbitrary program messages (split at 0xFF, EOI
//! on the last byte of each): nothing panics and afterwards the recorder still answers `*IDN?`.
#![no_main]

use dl1080_sim::sources::Constant;
use dl1080_sim::Dl1080;
use gpib::sim::{complete, BusTiming, SimBus};
use gpib::{Address, Controller, Terminator};
use libfuzzer_sys::fuzz_target;
use station_time::{Duration, Instant};

fuzz_target!(|data: &[u8]| {
    let a = Address::new(16).unwrap();
    let mut bus = SimBus::new(BusTiming::default());
    bus.attach(Box::new(Dl1080::new(a, Constant([1.0, -3.0]))))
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
});
