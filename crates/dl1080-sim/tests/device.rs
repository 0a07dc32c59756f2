//! The simulated DL1080's command set over the simulated bus.

use dl1080_sim::sources::{Constant, Sine, Step};
use dl1080_sim::{
    AcqState, AnalogSource, SimDl1080, STB_ARMED, STB_COMPLETE, STB_ERROR, STB_OVERLOAD, STB_RQS,
};
use gpib::sim::{complete, BusTiming, SimBus};
use gpib::{Address, Controller, Instant, Terminator};
use station_time::Duration;

const A: u8 = 16;

fn addr() -> Address {
    Address::new(A).unwrap()
}

fn bus_with<S: AnalogSource + 'static>(src: S) -> SimBus {
    let mut bus = SimBus::new(BusTiming::default());
    bus.attach(Box::new(SimDl1080::new(addr(), src))).unwrap();
    bus
}

fn send(bus: &mut SimBus, now: &mut Instant, msg: &[u8]) {
    complete(bus, now, 10, |b, t| b.write(t, addr(), msg, true))
        .unwrap()
        .unwrap();
}

fn query(bus: &mut SimBus, now: &mut Instant, msg: &[u8]) -> Vec<u8> {
    send(bus, now, msg);
    let mut buf = vec![0u8; 20_000];
    let d = complete(bus, now, 10, |b, t| {
        b.read(t, addr(), &mut buf, Terminator::Eoi)
    })
    .unwrap()
    .unwrap();
    buf.truncate(d.len);
    buf
}

fn poll(bus: &mut SimBus, now: &mut Instant) -> u8 {
    complete(bus, now, 10, |b, t| b.serial_poll(t, addr()))
        .unwrap()
        .unwrap()
}

fn text(v: &[u8]) -> String {
    String::from_utf8_lossy(v).into_owned()
}

#[test]
fn identification_and_legacy_firo() {
    let mut bus = bus_with(Constant([0.0, 0.0]));
    let mut now = Instant::ZERO;
    assert_eq!(
        text(&query(&mut bus, &mut now, b"*IDN?\n")),
        "DATA LABORATORIES,DL1080,SIM16,1.0\n"
    );
    assert!(text(&query(&mut bus, &mut now, b"FIRO")).starts_with("DL1080 FIRMWARE"));
    assert_eq!(text(&query(&mut bus, &mut now, b"ST?")), "IDLE\n");
    assert_eq!(text(&query(&mut bus, &mut now, b"*OPC?;ERR?")), "1\n0\n");
}

#[test]
fn capture_with_srq_and_every_readout_format() {
    // 15 V until 1 ms, then 0.5 V / 2 V.
    let mut bus = bus_with(Step::new(Instant::from_millis(1), [15.0, 0.0], [0.5, 2.0]));
    let mut now = Instant::ZERO;
    for l in [
        &b"2 INPUT A CPL D  INPUT B CPL D  ZERO A  128 R10  B R 08"[..],
        b"3 B 128 ZERO B  SAMPLE PERIOD EXP     1 V  0050 NS X 10^EXP",
        b"4 TRIG SRC   A SLOPE - LEVEL 150 PRETRIG  0010",
    ] {
        send(&mut bus, &mut now, l);
    }
    assert_eq!(poll(&mut bus, &mut now) & STB_ERROR, 0);
    send(&mut bus, &mut now, b"AR");
    assert_eq!(poll(&mut bus, &mut now) & STB_ARMED, STB_ARMED);
    // The recorder says when it will be done: 4086 samples of 500 ns after the first at >= 1 ms.
    let done_at = bus.next_event().unwrap();
    assert_eq!(
        done_at,
        Instant::from_millis(1) + Duration::from_nanos(4085 * 500)
    );
    bus.advance(done_at);
    let s = poll(&mut bus, &mut now);
    assert_eq!(
        s & (STB_COMPLETE | STB_RQS),
        STB_COMPLETE | STB_RQS,
        "{s:#x}"
    );
    assert_eq!(
        poll(&mut bus, &mut now) & STB_RQS,
        0,
        "RQS is reported once"
    );
    // Codes: 15 V on +-20 V = 224, 0.5 V = 131; 0 V on +-5 V = 128, 2 V = 179.
    let block = query(&mut bus, &mut now, b"IS0 F30");
    assert_eq!(&block[..6], b"#44096");
    assert_eq!(block.len(), 6 + 4096 + 1);
    assert!(block[6..16].iter().all(|&c| c == 224));
    assert!(block[16..4102].iter().all(|&c| c == 131));
    let stream = query(&mut bus, &mut now, b"IS 1  F10 ");
    assert_eq!(stream.len(), 4097);
    assert_eq!((stream[9], stream[10], stream[4096]), (128, 179, b'\n'));
    let t = text(&query(&mut bus, &mut now, b"IS1 F20,4"));
    let codes: Vec<u8> = t
        .trim_end()
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    assert_eq!(codes.len(), 1024);
    assert_eq!((codes[2], codes[3]), (128, 179));
    let dec = query(&mut bus, &mut now, b"IS0 F30,2");
    assert_eq!(&dec[..6], b"#42048");
    let lines = text(&query(&mut bus, &mut now, b"SET?"));
    let lines: Vec<&str> = lines.lines().collect();
    assert_eq!(lines.len(), 8);
    assert_eq!(lines[3], "4 TRIG SRC   A SLOPE - LEVEL 150 PRETRIG  0010");
    assert_eq!(text(&query(&mut bus, &mut now, b"ST?")), "COMPLETE\n");
}

#[test]
fn a_90_second_quiet_wait_costs_nothing() {
    struct Counting(Step, std::cell::Cell<u64>);
    impl AnalogSource for Counting {
        fn sample(&self, t: Instant) -> [f32; 2] {
            self.1.set(self.1.get() + 1);
            self.0.sample(t)
        }
        fn quiet_until(&self, t: Instant) -> Instant {
            self.0.quiet_until(t)
        }
    }
    let step = Step::new(Instant::from_millis(90_000), [15.0, 0.0], [0.0, 2.0]);
    let mut bus = bus_with(Counting(step, Default::default()));
    let mut now = Instant::ZERO;
    send(
        &mut bus,
        &mut now,
        b"4 TRIG SRC   A SLOPE - LEVEL 150 PRETRIG  0100",
    );
    send(&mut bus, &mut now, b"AR");
    let mut wakes = 0;
    while let Some(t) = bus.next_event() {
        bus.advance(t);
        wakes += 1;
        assert!(wakes < 10);
    }
    let d = bus.device_ref::<SimDl1080<Counting>>(addr()).unwrap();
    assert_eq!(d.state(), AcqState::Complete);
    assert!(
        d.source().1.get() < 600,
        "{} samples taken",
        d.source().1.get()
    );
    assert_eq!(
        d.store(0).unwrap()[99],
        255,
        "15 V clips on the default +-10 V range"
    );
    assert_eq!(d.store(0).unwrap()[100], 128);
}

#[test]
fn manual_trigger_by_command_and_by_get() {
    let mut bus = bus_with(Sine {
        amplitude: [1.0, 2.0],
        frequency_hz: 50.0,
        phase: [0.0, 1.0],
    });
    let mut now = Instant::ZERO;
    send(
        &mut bus,
        &mut now,
        b"4 TRIG SRC   M SLOPE + LEVEL 128 PRETRIG  0000",
    );
    send(&mut bus, &mut now, b"TR");
    assert_eq!(
        text(&query(&mut bus, &mut now, b"ERR?")),
        "6\n",
        "TR when not armed"
    );
    send(&mut bus, &mut now, b"AR");
    now += Duration::from_millis(1);
    send(&mut bus, &mut now, b"TR");
    let t = bus.next_event().unwrap();
    bus.advance(t);
    assert_eq!(poll(&mut bus, &mut now) & STB_COMPLETE, STB_COMPLETE);
    send(&mut bus, &mut now, b"AR");
    complete(&mut bus, &mut now, 10, |b, t| b.trigger(t, &[addr()]))
        .unwrap()
        .unwrap();
    let t = bus.next_event().unwrap();
    bus.advance(t);
    let d = bus.device_ref::<SimDl1080<Sine>>(addr()).unwrap();
    assert_eq!(d.stats().captures, 2);
}

#[test]
fn errors_are_flagged_and_never_break_the_recorder() {
    let mut bus = bus_with(Constant([25.0, -1.0]));
    let mut now = Instant::ZERO;
    for (msg, code) in [
        (&b"HELLO"[..], "1\n"),
        (b"IS3 F30", "2\n"),
        (b"2 INPUT A CPL Q", "3\n"),
        (b"4 TRIG SRC   A SLOPE + LEVEL 300 PRETRIG  0000", "4\n"),
        (&[b'A'; 300][..], "5\n"),
        (b"\xff\xfe\x00\x01", "1\n"),
    ] {
        send(&mut bus, &mut now, msg);
        let s = poll(&mut bus, &mut now);
        assert_eq!(
            s & (STB_ERROR | STB_RQS),
            STB_ERROR | STB_RQS,
            "{:?}",
            text(msg)
        );
        assert_eq!(
            text(&query(&mut bus, &mut now, b"ERR?")),
            code,
            "{:?}",
            text(msg)
        );
        assert_eq!(poll(&mut bus, &mut now) & STB_ERROR, 0);
    }
    // Overload: 25 V on the input clips and flags bit 7.
    send(
        &mut bus,
        &mut now,
        b"4 TRIG SRC   M SLOPE + LEVEL 128 PRETRIG  0000;AR;TR",
    );
    let t = bus.next_event().unwrap();
    bus.advance(t);
    let s = poll(&mut bus, &mut now);
    assert_eq!(
        s & (STB_COMPLETE | STB_OVERLOAD),
        STB_COMPLETE | STB_OVERLOAD
    );
    let block = query(&mut bus, &mut now, b"IS0 F30");
    assert_eq!(block[6], 255);
    // *RST: power-on settings, store cleared, status clear.
    send(&mut bus, &mut now, b"*RST");
    assert_eq!(poll(&mut bus, &mut now), 0);
    assert_eq!(query(&mut bus, &mut now, b"IS1 F30")[6], 128);
    // SRQ mask: with 0 nothing raises SRQ.
    send(&mut bus, &mut now, b"*SRE 0;BAD");
    assert_eq!(poll(&mut bus, &mut now), STB_ERROR);
    assert_eq!(
        text(&query(&mut bus, &mut now, b"*SRE?;*STB?")),
        "0\n24\n",
        "MAV: the first answer is waiting"
    );
}

#[test]
fn device_clear_aborts() {
    let mut bus = bus_with(Constant([0.0, 0.0]));
    let mut now = Instant::ZERO;
    send(&mut bus, &mut now, b"AR");
    complete(&mut bus, &mut now, 10, |b, t| {
        b.device_clear(t, Some(addr()))
    })
    .unwrap()
    .unwrap();
    assert_eq!(text(&query(&mut bus, &mut now, b"ST?")), "IDLE\n");
}

#[test]
fn the_documented_example_profile_loads_and_reads_back_verbatim() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/dl1080.md"))
        .unwrap();
    let section = &doc[doc.find("## The 8 settings lines").unwrap()..];
    let start = section.find("```\n").unwrap() + 4;
    let end = start + section[start..].find("```").unwrap();
    let lines: Vec<&str> = section[start..end].lines().collect();
    assert_eq!(lines.len(), 8);
    let mut bus = bus_with(Constant([0.0, 0.0]));
    let mut now = Instant::ZERO;
    for l in &lines {
        send(&mut bus, &mut now, l.as_bytes());
    }
    assert_eq!(text(&query(&mut bus, &mut now, b"ERR?")), "0\n");
    let back = text(&query(&mut bus, &mut now, b"SET?"));
    assert_eq!(back.lines().collect::<Vec<_>>(), lines);
    // And the firmware decodes it as documented.
    let s = station_core::dl1080::profile::decode(lines.iter().map(|l| l.as_bytes())).unwrap();
    assert_eq!(s.channels[0].range_v, 20.0);
    assert_eq!(s.channels[1].range_v, 5.0);
    assert_eq!(s.sample_period, Duration::from_micros(1));
    assert_eq!(s.pretrigger_samples, 300);
    assert_eq!(s.trigger_level_v, 10.0);
}
