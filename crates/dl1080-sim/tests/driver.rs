//! The firmware's DL1080 driver against the simulated DL1080 over the simulated bus.
#![allow(clippy::needless_range_loop)]

use dl1080_sim::sources::Transient;
use dl1080_sim::SimDl1080;
use gpib::sim::{BusTiming, SharedBus, SimBus};
use gpib::Address;
use station_core::capture::{
    Channel, ChannelSettings, Recorder, RecorderError, RecorderErrorKind, Settings, Slope, SAMPLES,
};
use station_core::dl1080::profile::Options;
use station_core::dl1080::{Config, DeviceError, Dl1080, Dl1080Error, Readout};
use station_time::{Duration, Instant};

const ADDR: u8 = 16;

type Wave = Transient<fn(u64) -> [f32; 2]>;

/// Open circuit (15 V at the input) until 10 ms, then a known 4 ms waveform, then 0 V / 0 V.
fn wave(ns: u64) -> [f32; 2] {
    let t = ns as f32 * 1e-9;
    let v = 2.0 + 1.5 * (2.0 * std::f32::consts::PI * t / 3.0e-4).sin();
    let i = -3.0 + 6.0 * ((ns % 2_000_000) as f32 / 2_000_000.0);
    [v, i]
}

fn source() -> Wave {
    Transient {
        start: Instant::from_millis(10),
        end: Instant::from_millis(14),
        idle: [15.0, 0.0],
        f: wave as fn(u64) -> [f32; 2],
    }
}

fn settings() -> Settings {
    Settings {
        channels: [
            ChannelSettings {
                range_v: 20.0,
                offset_v: 0.0,
            },
            ChannelSettings {
                range_v: 5.0,
                offset_v: 5.0 * 4.0 / 128.0,
            },
        ],
        sample_period: Duration::from_micros(1),
        trigger_source: Channel::One,
        trigger_slope: Slope::Falling,
        trigger_level_v: 5.0,
        pretrigger_samples: 300,
    }
}

fn setup(config: Config) -> (SharedBus, Dl1080<SharedBus>) {
    let bus = SharedBus::new(SimBus::new(BusTiming::default()));
    let addr = Address::new(ADDR).unwrap();
    bus.borrow_mut()
        .attach(Box::new(SimDl1080::new(addr, source())))
        .unwrap();
    let rec = Dl1080::with_config(bus.clone(), addr, config);
    (bus, rec)
}

/// Drives a driver call to its end, jumping virtual time to the bus's ready time.
fn block<T, E>(
    rec: &mut Dl1080<SharedBus>,
    now: &mut Instant,
    mut f: impl FnMut(&mut Dl1080<SharedBus>, Instant) -> nb::Result<T, E>,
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
    panic!("driver call never finished");
}

/// The code the recorder must store for `v` volts on a channel (its documented quantisation).
fn expected_code(v: f32, c: &ChannelSettings) -> u8 {
    let lsb = c.range_v / 128.0;
    let x = v.clamp(-20.0, 20.0);
    (128.0 + (x - c.offset_v) / lsb).round().clamp(0.0, 255.0) as u8
}

fn capture(rec: &mut Dl1080<SharedBus>, bus: &SharedBus, now: &mut Instant) -> [[u8; SAMPLES]; 2] {
    let s = settings();
    block(rec, now, |r, t| r.load_settings(t, &s)).unwrap();
    block(rec, now, |r, t| r.arm(t)).unwrap();
    let mut polls = 0;
    while !block(rec, now, |r, t| r.capture_complete(t)).unwrap() {
        polls += 1;
        assert!(polls < 100, "capture never completed");
        // Sleep until the recorder says something happens.
        let next = bus
            .borrow()
            .next_event()
            .expect("an armed recorder has a next event");
        *now = next.max(*now + Duration::from_micros(1));
    }
    let mut out = [[0u8; SAMPLES]; 2];
    let [a, b] = &mut out;
    block(rec, now, |r, t| r.read_channel(t, Channel::One, a)).unwrap();
    block(rec, now, |r, t| r.read_channel(t, Channel::Two, b)).unwrap();
    out
}

#[test]
fn captures_a_known_waveform_sample_for_sample() {
    let (bus, mut rec) = setup(Config::default());
    let mut now = Instant::ZERO;
    let stores = capture(&mut rec, &bus, &mut now);
    let addr = Address::new(ADDR).unwrap();
    let trig = bus
        .borrow()
        .device_ref::<SimDl1080<Wave>>(addr)
        .unwrap()
        .trigger_time()
        .unwrap();
    // The trigger is the first sample at or after the start of the waveform (1 us grid).
    assert!(
        trig >= Instant::from_millis(10)
            && trig < Instant::from_millis(10) + Duration::from_micros(1)
    );
    let s = settings();
    let src = source();
    let mut mismatches = 0;
    for i in 0..SAMPLES {
        let t = Instant::from_nanos((trig.as_nanos() as i64 + (i as i64 - 300) * 1000) as u64);
        let v = dl1080_sim::AnalogSource::sample(&src, t);
        for ch in 0..2 {
            let want = expected_code(v[ch], &s.channels[ch]);
            if stores[ch][i] != want {
                mismatches += 1;
                eprintln!("ch{} sample {i}: got {} want {want}", ch + 1, stores[ch][i]);
            }
        }
    }
    assert_eq!(mismatches, 0);
    // Pre-trigger: the open-circuit level; the trigger sample is below the level.
    assert_eq!(stores[0][299], expected_code(15.0, &s.channels[0]));
    assert!(s.volts(Channel::One, stores[0][300]) <= 5.0);
    // The bus clock includes the transfers: two blocks of 4096 bytes at 1 us per byte.
    assert!(bus.borrow().stats().data_bytes >= 2 * 4103);
    assert!(now >= trig + Duration::from_micros(3795) + Duration::from_micros(2 * 4096));
}

#[test]
fn text_readout_holds_one_sample_in_n() {
    let (bus, mut rec) = setup(Config::default());
    let mut now = Instant::ZERO;
    let full = capture(&mut rec, &bus, &mut now);
    for every in [1u16, 4, 7] {
        rec.config_mut().readout = Readout::Text { every };
        let mut text = [0u8; SAMPLES];
        block(&mut rec, &mut now, |r, t| {
            r.read_channel(t, Channel::Two, &mut text)
        })
        .unwrap();
        for i in 0..SAMPLES {
            let k = i / every as usize * every as usize;
            assert_eq!(text[i], full[1][k], "every {every} sample {i}");
        }
    }
}

#[test]
fn settings_read_back_as_loaded() {
    let (_bus, mut rec) = setup(Config::default());
    let mut now = Instant::ZERO;
    let s = settings();
    block(&mut rec, &mut now, |r, t| r.load_settings(t, &s)).unwrap();
    let back = block(&mut rec, &mut now, |r, t| r.read_settings(t)).unwrap();
    assert_eq!(&back, rec.settings().unwrap());
    assert_eq!(back.channels, s.channels);
    assert_eq!(back.pretrigger_samples, 300);
}

#[test]
fn driver_timeout_bounds_every_method() {
    let config = Config {
        timeout: Duration::from_micros(500),
        ..Config::default()
    };
    let (bus, mut rec) = setup(config);
    let mut now = Instant::ZERO;
    let mut buf = [0u8; SAMPLES];
    let e = block(&mut rec, &mut now, |r, t| {
        r.read_channel(t, Channel::One, &mut buf)
    })
    .unwrap_err();
    assert_eq!(e, Dl1080Error::Timeout);
    assert_eq!(e.kind(), RecorderErrorKind::NoResponse);
    assert!(now < Instant::from_millis(10));
    drop(bus);
}

#[test]
fn device_errors_and_unloadable_settings_are_typed() {
    let options = Options {
        format: 40,
        ..Options::default()
    };
    let (bus, mut rec) = setup(Config {
        options,
        ..Config::default()
    });
    let mut now = Instant::ZERO;
    let s = settings();
    let e = block(&mut rec, &mut now, |r, t| r.load_settings(t, &s)).unwrap_err();
    assert_eq!(e, Dl1080Error::Device(DeviceError::SettingOutOfRange));
    assert_eq!(e.kind(), RecorderErrorKind::Device);
    rec.config_mut().options = Options::default();
    block(&mut rec, &mut now, |r, t| r.load_settings(t, &s)).unwrap();
    // Unrepresentable settings never reach the bus.
    let mut bad = s;
    bad.channels[0].range_v = 16.0;
    let before = bus.borrow().stats().operations;
    let e = block(&mut rec, &mut now, |r, t| r.load_settings(t, &bad)).unwrap_err();
    assert!(matches!(e, Dl1080Error::Settings(_)));
    assert_eq!(bus.borrow().stats().operations, before);
    // Polling a recorder that is not armed is an error, not an endless wait.
    let e = block(&mut rec, &mut now, |r, t| r.capture_complete(t)).unwrap_err();
    assert_eq!(e, Dl1080Error::NotArmed);
}

#[test]
fn the_profile_sent_is_what_the_recorder_reports() {
    let (bus, mut rec) = setup(Config::default());
    let mut now = Instant::ZERO;
    let s = settings();
    block(&mut rec, &mut now, |r, t| r.load_settings(t, &s)).unwrap();
    let addr = Address::new(ADDR).unwrap();
    let panel = bus
        .borrow()
        .device_ref::<SimDl1080<Wave>>(addr)
        .unwrap()
        .panel()
        .lines();
    let sent = station_core::dl1080::profile::encode(
        &s,
        &Options {
            address: ADDR,
            ..Options::default()
        },
    )
    .unwrap();
    for (a, b) in sent.iter().zip(panel.iter()) {
        assert_eq!(&a[..], b.as_bytes());
    }
}
