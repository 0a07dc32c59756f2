//! The bit-banged controller against simulated devices through the line-level model.

use gpib::bitbang::{BitBang, BitBangConfig, BitBangError, Line, PinLines};
use gpib::sim::lines::{LineBus, SimPin};
use gpib::sim::EchoDevice;
use gpib::{Address, Controller, Duration, Error, ErrorKind, Instant, ReadEnd, Terminator};

type Ctl = BitBang<PinLines<SimPin>>;

fn addr(n: u8) -> Address {
    Address::new(n).unwrap()
}

fn setup(cfg: BitBangConfig) -> (LineBus, Ctl) {
    let bus = LineBus::new(addr(0));
    bus.attach(Box::new(EchoDevice::new(addr(9)))).unwrap();
    let ctl = BitBang::new(bus.pins(), cfg);
    (bus, ctl)
}

/// Polls until done; returns the result and the number of calls.
fn run<T>(
    bus: &LineBus,
    ctl: &mut Ctl,
    now: &mut Instant,
    mut f: impl FnMut(&mut Ctl, Instant) -> nb::Result<T, BitBangError<core::convert::Infallible>>,
) -> (Result<T, ErrorKind>, usize) {
    for calls in 1..5_000_000 {
        bus.advance(*now);
        match f(ctl, *now) {
            Ok(v) => return (Ok(v), calls),
            Err(nb::Error::Other(e)) => return (Err(e.kind()), calls),
            Err(nb::Error::WouldBlock) => {
                *now = ctl
                    .ready_at()
                    .unwrap_or(*now + Duration::from_micros(1))
                    .max(*now)
            }
        }
    }
    panic!("never finished");
}

fn pattern() -> Vec<u8> {
    // 4095 pseudo-random bytes without LF (the echo device ends a message at LF), then LF.
    let mut x: u32 = 0x1234_5678;
    let mut v: Vec<u8> = (0..4095)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let b = (x >> 7) as u8;
            if b == b'\n' {
                0xA5
            } else {
                b
            }
        })
        .collect();
    v.push(b'\n');
    v
}

#[test]
fn moves_a_4096_byte_block_byte_for_byte() {
    let (bus, mut ctl) = setup(BitBangConfig::default());
    let mut now = Instant::ZERO;
    let data = pattern();
    let (r, _) = run(&bus, &mut ctl, &mut now, |c, t| {
        c.write(t, addr(9), &data, true)
    });
    r.unwrap();
    // Every byte waited the 2 us settling time before DAV.
    assert!(
        now >= Instant::ZERO + Duration::from_micros(2 * 4096),
        "{now}"
    );
    let written_at = now;
    let mut buf = vec![0u8; 4096];
    let (r, calls) = run(&bus, &mut ctl, &mut now, |c, t| {
        c.read(t, addr(9), &mut buf, Terminator::Eoi)
    });
    let done = r.unwrap();
    assert_eq!(done.len, 4096);
    assert_eq!(done.end, ReadEnd::Eoi);
    assert_eq!(buf, data);
    // Bounded work per call: 512 handshake steps at most, so the read needed several calls.
    assert!(calls >= 4096 / 512, "{calls} calls");
    assert!(now >= written_at);
    let s = bus.stats();
    assert_eq!((s.data_bytes_in, s.data_bytes_out), (4096, 4096));
}

#[test]
fn serial_poll_reads_the_status_byte_and_clears_srq() {
    let (bus, mut ctl) = setup(BitBangConfig::default());
    bus.with_device::<EchoDevice, _>(addr(9), |d| d.srq_on_output = true)
        .unwrap();
    let mut now = Instant::ZERO;
    assert_eq!(run(&bus, &mut ctl, &mut now, |c, t| c.srq(t)).0, Ok(false));
    run(&bus, &mut ctl, &mut now, |c, t| {
        c.write(t, addr(9), b"x\n", true)
    })
    .0
    .unwrap();
    assert_ne!(bus.levels() & Line::Srq.mask(), 0);
    assert_eq!(run(&bus, &mut ctl, &mut now, |c, t| c.srq(t)).0, Ok(true));
    assert_eq!(
        run(&bus, &mut ctl, &mut now, |c, t| c.serial_poll(t, addr(9))).0,
        Ok(0x50)
    );
    assert_eq!(run(&bus, &mut ctl, &mut now, |c, t| c.srq(t)).0, Ok(false));
    assert_eq!(
        run(&bus, &mut ctl, &mut now, |c, t| c.serial_poll(t, addr(9))).0,
        Ok(0x10)
    );
    // The output is still there after the polls.
    let mut buf = [0u8; 8];
    let d = run(&bus, &mut ctl, &mut now, |c, t| {
        c.read(t, addr(9), &mut buf, Terminator::Eoi)
    })
    .0
    .unwrap();
    assert_eq!(&buf[..d.len], b"x\n");
}

#[test]
fn a_missing_device_is_no_listener() {
    let (bus, mut ctl) = setup(BitBangConfig::default());
    let mut now = Instant::ZERO;
    let (r, _) = run(&bus, &mut ctl, &mut now, |c, t| {
        c.write(t, addr(12), b"hello\n", true)
    });
    assert_eq!(r, Err(ErrorKind::NoListener));
    // Found within a few settling times, not a timeout.
    assert!(now < Instant::from_micros(100), "{now}");
    // A bus with no device at all: even the addressing finds no listener.
    let empty = LineBus::new(addr(0));
    let mut ctl2 = BitBang::new(empty.pins(), BitBangConfig::default());
    let (r, _) = run(&empty, &mut ctl2, &mut now, |c, t| {
        c.write(t, addr(3), b"a", true)
    });
    assert_eq!(r, Err(ErrorKind::NoListener));
    // And the first controller still works afterwards.
    let (r, _) = run(&bus, &mut ctl, &mut now, |c, t| {
        c.write(t, addr(9), b"ok\n", true)
    });
    r.unwrap();
}

#[test]
fn a_silent_talker_times_out() {
    let cfg = BitBangConfig {
        timeout: Duration::from_millis(2),
        ..BitBangConfig::default()
    };
    let (bus, mut ctl) = setup(cfg);
    let mut now = Instant::ZERO;
    let mut buf = [0u8; 8];
    // Present but with nothing to say.
    let t0 = now;
    let (r, _) = run(&bus, &mut ctl, &mut now, |c, t| {
        c.read(t, addr(9), &mut buf, Terminator::Eoi)
    });
    assert_eq!(r, Err(ErrorKind::Timeout));
    assert!(now - t0 >= Duration::from_millis(2) && now - t0 < Duration::from_millis(3));
    // Switched off: the same.
    bus.with_device::<EchoDevice, _>(addr(9), |d| d.present = false)
        .unwrap();
    let t0 = now;
    let (r, _) = run(&bus, &mut ctl, &mut now, |c, t| c.serial_poll(t, addr(9)));
    // With the only device off, even the addressing has no listener.
    assert_eq!(r, Err(ErrorKind::NoListener));
    assert!(now - t0 < Duration::from_millis(1));
    bus.with_device::<EchoDevice, _>(addr(9), |d| d.present = true)
        .unwrap();
    // A stuck NRFD (someone else holds it) is a timeout, not a hang.
    bus.hold(Line::Nrfd, true);
    let (r, _) = run(&bus, &mut ctl, &mut now, |c, t| {
        c.write(t, addr(9), b"x\n", true)
    });
    assert_eq!(r, Err(ErrorKind::Timeout));
    bus.hold(Line::Nrfd, false);
    run(&bus, &mut ctl, &mut now, |c, t| {
        c.write(t, addr(9), b"y\n", true)
    })
    .0
    .unwrap();
    let d = run(&bus, &mut ctl, &mut now, |c, t| {
        c.read(t, addr(9), &mut buf, Terminator::Eoi)
    })
    .0
    .unwrap();
    assert_eq!(&buf[..d.len], b"y\n");
}

#[test]
fn interface_messages_reach_the_device() {
    let (bus, mut ctl) = setup(BitBangConfig::default());
    let mut now = Instant::ZERO;
    run(&bus, &mut ctl, &mut now, |c, t| c.remote_enable(t, true))
        .0
        .unwrap();
    let t0 = now;
    run(&bus, &mut ctl, &mut now, |c, t| c.interface_clear(t))
        .0
        .unwrap();
    assert!(now - t0 >= Duration::from_micros(150));
    run(&bus, &mut ctl, &mut now, |c, t| c.trigger(t, &[addr(9)]))
        .0
        .unwrap();
    run(&bus, &mut ctl, &mut now, |c, t| c.trigger(t, &[addr(9)]))
        .0
        .unwrap();
    run(&bus, &mut ctl, &mut now, |c, t| {
        c.device_clear(t, Some(addr(9)))
    })
    .0
    .unwrap();
    run(&bus, &mut ctl, &mut now, |c, t| c.device_clear(t, None))
        .0
        .unwrap();
    let (trig, clears, remote) = bus
        .with_device::<EchoDevice, _>(addr(9), |d| (d.triggers, d.clears, d.remote()))
        .unwrap();
    assert_eq!((trig, clears, remote), (2, 2, true));
    // Idle bus: ATN asserted by the controller, nothing else held but the acceptors' NDAC.
    let l = bus.levels();
    assert_ne!(l & Line::Atn.mask(), 0);
    assert_eq!(l & (Line::Dav.mask() | Line::Eoi.mask() | 0xFF), 0);
}

#[test]
fn reads_stop_at_terminator_count_and_report_overrun() {
    let (bus, mut ctl) = setup(BitBangConfig::default());
    let mut now = Instant::ZERO;
    bus.with_device::<EchoDevice, _>(addr(9), |d| d.queue_output(b"12,345678\n"))
        .unwrap();
    let mut buf = [0u8; 16];
    let d = run(&bus, &mut ctl, &mut now, |c, t| {
        c.read(t, addr(9), &mut buf, Terminator::EoiOrByte(b','))
    })
    .0
    .unwrap();
    assert_eq!((&buf[..d.len], d.end), (&b"12,"[..], ReadEnd::Terminator));
    let mut two = [0u8; 2];
    let d = run(&bus, &mut ctl, &mut now, |c, t| {
        c.read(t, addr(9), &mut two, Terminator::Count)
    })
    .0
    .unwrap();
    assert_eq!((&two, d.end), (b"34", ReadEnd::Full));
    let (r, _) = run(&bus, &mut ctl, &mut now, |c, t| {
        c.read(t, addr(9), &mut two, Terminator::Eoi)
    });
    assert_eq!(r, Err(ErrorKind::Overrun));
    let d = run(&bus, &mut ctl, &mut now, |c, t| {
        c.read(t, addr(9), &mut buf, Terminator::Eoi)
    })
    .0
    .unwrap();
    assert_eq!(&buf[..d.len], b"78\n");
}

#[test]
fn an_abandoned_operation_leaves_the_bus_usable() {
    let (bus, mut ctl) = setup(BitBangConfig::default());
    let mut now = Instant::ZERO;
    let data = pattern();
    // Start a long write and abandon it after a few calls.
    for _ in 0..10 {
        bus.advance(now);
        assert!(matches!(
            ctl.write(now, addr(9), &data, true),
            Err(nb::Error::WouldBlock)
        ));
        now = ctl.ready_at().unwrap_or(now + Duration::from_micros(1));
    }
    // Clear the partial message, then a normal exchange works.
    run(&bus, &mut ctl, &mut now, |c, t| {
        c.device_clear(t, Some(addr(9)))
    })
    .0
    .unwrap();
    run(&bus, &mut ctl, &mut now, |c, t| {
        c.write(t, addr(9), b"ping\n", true)
    })
    .0
    .unwrap();
    let mut buf = [0u8; 8];
    let d = run(&bus, &mut ctl, &mut now, |c, t| {
        c.read(t, addr(9), &mut buf, Terminator::Eoi)
    })
    .0
    .unwrap();
    assert_eq!(&buf[..d.len], b"ping\n");
}

/// An event log of what the controller does to the lines, over the line model.
struct Logged {
    inner: PinLines<SimPin>,
    log: std::rc::Rc<std::cell::RefCell<Vec<Ev>>>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ev {
    Set(Line, bool),
    Data(Option<u8>),
}

impl gpib::bitbang::BusLines for Logged {
    type Error = core::convert::Infallible;
    fn set(&mut self, line: Line, asserted: bool) -> Result<(), Self::Error> {
        self.log.borrow_mut().push(Ev::Set(line, asserted));
        self.inner.set(line, asserted)
    }
    fn is_asserted(&mut self, line: Line) -> Result<bool, Self::Error> {
        self.inner.is_asserted(line)
    }
    fn set_data(&mut self, byte: Option<u8>) -> Result<(), Self::Error> {
        self.log.borrow_mut().push(Ev::Data(byte));
        self.inner.set_data(byte)
    }
    fn data(&mut self) -> Result<u8, Self::Error> {
        self.inner.data()
    }
}

#[test]
fn handshake_order_on_the_lines() {
    use gpib::bitbang::BusLines as _;
    let bus = LineBus::new(addr(0));
    bus.attach(Box::new(EchoDevice::new(addr(9)))).unwrap();
    let log = std::rc::Rc::new(std::cell::RefCell::new(Vec::new()));
    let mut ctl = BitBang::new(
        Logged {
            inner: bus.pins(),
            log: log.clone(),
        },
        BitBangConfig::default(),
    );
    let mut now = Instant::ZERO;
    let mut drive = |f: &mut dyn FnMut(&mut BitBang<Logged>, Instant) -> bool| {
        for _ in 0..100_000 {
            bus.advance(now);
            if f(&mut ctl, now) {
                return;
            }
            now = ctl
                .ready_at()
                .unwrap_or(now + Duration::from_micros(1))
                .max(now);
        }
        panic!("stuck");
    };
    drive(&mut |c, t| {
        !matches!(
            c.write(t, addr(9), b"Z\n", true),
            Err(nb::Error::WouldBlock)
        )
    });
    let ev = log.borrow().clone();
    let pos = |e: Ev, from: usize| from + ev[from..].iter().position(|x| *x == e).unwrap();
    // Commands under ATN: UNL, MTA (controller 0), LAD 9, each put before DAV.
    let atn = pos(Ev::Set(Line::Atn, true), 0);
    let unl = pos(Ev::Data(Some(0x3F)), atn);
    let mta = pos(Ev::Data(Some(0x40)), unl);
    let lad = pos(Ev::Data(Some(0x29)), mta);
    assert!(unl < pos(Ev::Set(Line::Dav, true), unl) && pos(Ev::Set(Line::Dav, true), unl) < mta);
    // Then ATN released, the data bytes, EOI with the last one, before its DAV.
    let atn_off = pos(Ev::Set(Line::Atn, false), lad);
    let z = pos(Ev::Data(Some(b'Z')), atn_off);
    let lf = pos(Ev::Data(Some(b'\n')), z);
    let eoi = pos(Ev::Set(Line::Eoi, true), lf);
    let dav = pos(Ev::Set(Line::Dav, true), lf);
    assert!(eoi < dav);
    // DAV released before the lines are freed for the next byte.
    assert!(pos(Ev::Set(Line::Dav, false), dav) < pos(Ev::Data(None), dav));
    // Reading: NDAC and NRFD held before ATN is released; ATN asserted again before they are let go.
    log.borrow_mut().clear();
    let mut buf = [0u8; 4];
    drive(&mut |c, t| {
        !matches!(
            c.read(t, addr(9), &mut buf, Terminator::Eoi),
            Err(nb::Error::WouldBlock)
        )
    });
    assert_eq!(&buf[..2], b"Z\n");
    let ev = log.borrow().clone();
    let pos = |e: Ev, from: usize| from + ev[from..].iter().position(|x| *x == e).unwrap();
    let tad = pos(Ev::Data(Some(0x49)), 0);
    let hold = pos(Ev::Set(Line::Nrfd, true), tad);
    let off = pos(Ev::Set(Line::Atn, false), tad);
    assert!(hold < off);
    let back = pos(Ev::Set(Line::Atn, true), off);
    let nrfd_free = pos(Ev::Set(Line::Nrfd, false), back);
    assert!(back < nrfd_free);
    let unt = pos(Ev::Data(Some(0x5F)), back);
    assert!(nrfd_free < unt);
    let _ = ctl.release().inner.set(Line::Atn, false);
}
