//! The fault injectors (`station_sim::faults`) on their own: the simulated bus and the DL1080
//! behind them, and the firmware's DL1080 driver seeing the faults as typed errors. (These were the
//! tests of the hooks `SimBus::fail_next_transfers` and `SimDl1080::set_silent` before the faults
//! became wrappers.)

use dl1080_sim::sources::Constant;
use dl1080_sim::SimDl1080;
use gpib::sim::{complete, BusTiming, EchoDevice, SharedBus, SimBus};
use gpib::{Address, Controller, ErrorKind};
use station_core::capture::{
    Channel, ChannelSettings, Recorder, RecorderError, RecorderErrorKind, Settings, Slope,
};
use station_core::dl1080::{Dl1080, Dl1080Error};
use station_sim::faults::{BusFaults, FaultyBus, Silence, SilenceableDevice};
use station_time::{Duration, Instant};

const ADDR: u8 = 16;

type Bus = FaultyBus<SharedBus>;

fn addr() -> Address {
    Address::new(ADDR).unwrap()
}

/// A DL1080 (constant inputs) behind its silence switch on a bus behind its fault injector.
fn station() -> (Bus, BusFaults, Silence) {
    let mut sim = SimBus::new(BusTiming::default());
    let silence = Silence::default();
    let recorder = SimDl1080::new(addr(), Constant([1.0, 0.5]));
    sim.attach(Box::new(SilenceableDevice::new(recorder, silence.clone())))
        .unwrap();
    let faults = BusFaults::default();
    let bus = FaultyBus::new(SharedBus::new(sim), faults.clone(), BusTiming::default());
    (bus, faults, silence)
}

fn settings() -> Settings {
    let ch = ChannelSettings {
        range_v: 20.0,
        offset_v: 0.0,
    };
    Settings {
        channels: [ch, ch],
        sample_period: Duration::from_micros(1),
        trigger_source: Channel::One,
        trigger_slope: Slope::Falling,
        trigger_level_v: 5.0,
        pretrigger_samples: 300,
    }
}

/// Drives a driver call to its end, jumping virtual time to the bus's ready time.
fn block<T, E>(
    rec: &mut Dl1080<Bus>,
    now: &mut Instant,
    mut f: impl FnMut(&mut Dl1080<Bus>, Instant) -> nb::Result<T, E>,
) -> Result<T, E> {
    for _ in 0..10_000 {
        match f(rec, *now) {
            Ok(v) => return Ok(v),
            Err(nb::Error::Other(e)) => return Err(e),
            Err(nb::Error::WouldBlock) => {
                *now = rec
                    .ready_at()
                    .unwrap_or(*now + Duration::from_micros(10))
                    .max(*now)
            }
        }
    }
    panic!("driver call did not finish");
}

#[test]
fn the_injector_fails_the_next_transfers_then_passes_them() {
    let mut sim = SimBus::new(BusTiming::default());
    let a = Address::new(9).unwrap();
    sim.attach(Box::new(EchoDevice::new(a))).unwrap();
    let faults = BusFaults::default();
    let mut bus = FaultyBus::new(SharedBus::new(sim), faults.clone(), BusTiming::default());
    faults.fail_next_transfers(2);
    let mut now = Instant::ZERO;
    for _ in 0..2 {
        let e = complete(&mut bus, &mut now, 10, |b, t| b.write(t, a, b"a\n", true)).unwrap();
        assert_eq!(e, Err(ErrorKind::BusError));
    }
    // Operations that move no bytes are never failed.
    faults.fail_next_transfers(1);
    complete(&mut bus, &mut now, 10, |b, t| b.srq(t))
        .unwrap()
        .unwrap();
    assert_eq!(faults.remaining(), 1);
    faults.fail_next_transfers(0);
    complete(&mut bus, &mut now, 10, |b, t| b.write(t, a, b"a\n", true))
        .unwrap()
        .unwrap();
    assert_eq!(bus.inner().borrow().stats().errors, 0);
    assert!(bus.is_idle());
}

#[test]
fn a_silent_recorder_is_absent_on_the_bus() {
    let (mut bus, _, silence) = station();
    let mut now = Instant::ZERO;
    complete(&mut bus, &mut now, 10, |b, t| {
        b.write(t, addr(), b"ST?", true)
    })
    .unwrap()
    .unwrap();
    silence.set(true);
    let r = complete(&mut bus, &mut now, 10, |b, t| {
        b.write(t, addr(), b"AR", true)
    })
    .unwrap();
    assert_eq!(r, Err(ErrorKind::NoListener));
    let r = complete(&mut bus, &mut now, 10, |b, t| b.serial_poll(t, addr())).unwrap();
    assert_eq!(r, Err(ErrorKind::Timeout));
    assert!(!complete(&mut bus, &mut now, 10, |b, t| b.srq(t))
        .unwrap()
        .unwrap());
}

#[test]
fn the_driver_sees_bus_errors_as_typed_errors() {
    let (bus, faults, _) = station();
    let mut rec = Dl1080::new(bus, addr());
    let mut now = Instant::ZERO;
    let s = settings();
    block(&mut rec, &mut now, |r, t| r.load_settings(t, &s)).unwrap();
    faults.fail_next_transfers(1);
    let e = block(&mut rec, &mut now, |r, t| r.arm(t)).unwrap_err();
    assert_eq!(e, Dl1080Error::Bus(ErrorKind::BusError));
    block(&mut rec, &mut now, |r, t| r.arm(t)).unwrap();
}

#[test]
fn a_silent_recorder_gives_the_driver_no_response_in_bounded_time() {
    let (bus, _, silence) = station();
    let mut rec = Dl1080::new(bus, addr());
    let mut now = Instant::ZERO;
    let s = settings();
    block(&mut rec, &mut now, |r, t| r.load_settings(t, &s)).unwrap();
    block(&mut rec, &mut now, |r, t| r.arm(t)).unwrap();
    silence.set(true);
    let t0 = now;
    let e = block(&mut rec, &mut now, |r, t| r.capture_complete(t)).unwrap_err();
    assert_eq!(e.kind(), RecorderErrorKind::NoResponse);
    assert!(now - t0 <= Duration::from_secs(1));
    let e = block(&mut rec, &mut now, |r, t| r.arm(t)).unwrap_err();
    assert_eq!(e.kind(), RecorderErrorKind::NoResponse);
}
