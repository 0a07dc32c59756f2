//! The firmware's DL1080 driver over the bit-banged controller, through the line-level bus model.

use dl1080_sim::sources::Transient;
use dl1080_sim::SimDl1080;
use gpib::bitbang::{BitBang, BitBangConfig, PinLines};
use gpib::sim::lines::{LineBus, SimPin};
use gpib::Address;
use station_core::capture::{Channel, ChannelSettings, Recorder, Settings, Slope, SAMPLES};
use station_core::dl1080::{Dl1080, Readout};
use station_time::{Duration, Instant};

type Wave = Transient<fn(u64) -> [f32; 2]>;
type Rec = Dl1080<BitBang<PinLines<SimPin>>>;

fn wave(ns: u64) -> [f32; 2] {
    let t = ns as f32 * 1e-9;
    [1.0 + (t * 2.0e4).sin(), 2.0 * (t * 7.0e3).cos()]
}

fn block<T, E: core::fmt::Debug>(
    bus: &LineBus,
    rec: &mut Rec,
    now: &mut Instant,
    mut f: impl FnMut(&mut Rec, Instant) -> nb::Result<T, E>,
) -> T {
    for _ in 0..10_000_000 {
        bus.advance(*now);
        match f(rec, *now) {
            Ok(v) => return v,
            Err(nb::Error::Other(e)) => panic!("{e:?}"),
            Err(nb::Error::WouldBlock) => {
                *now = rec
                    .ready_at()
                    .unwrap_or(*now + Duration::from_micros(1))
                    .max(*now)
            }
        }
    }
    panic!("never finished");
}

#[test]
fn capture_and_readout_through_the_real_handshake() {
    let a = Address::new(16).unwrap();
    let bus = LineBus::new(Address::new(0).unwrap());
    let src: Wave = Transient {
        start: Instant::from_millis(3),
        end: Instant::from_millis(20),
        idle: [12.0, 0.0],
        f: wave as fn(u64) -> [f32; 2],
    };
    bus.attach(Box::new(SimDl1080::new(a, src))).unwrap();
    let mut rec = Dl1080::new(BitBang::new(bus.pins(), BitBangConfig::default()), a);
    let settings = Settings {
        channels: [
            ChannelSettings {
                range_v: 20.0,
                offset_v: 0.0,
            },
            ChannelSettings {
                range_v: 5.0,
                offset_v: 0.0,
            },
        ],
        sample_period: Duration::from_micros(2),
        trigger_source: Channel::One,
        trigger_slope: Slope::Falling,
        trigger_level_v: 6.0,
        pretrigger_samples: 200,
    };
    let mut now = Instant::ZERO;
    block(&bus, &mut rec, &mut now, |r, t| {
        r.load_settings(t, &settings)
    });
    block(&bus, &mut rec, &mut now, |r, t| r.arm(t));
    while !block(&bus, &mut rec, &mut now, |r, t| r.capture_complete(t)) {
        now = bus
            .next_event()
            .unwrap_or(now)
            .max(now + Duration::from_micros(1));
    }
    let mut stores = [[0u8; SAMPLES]; 2];
    let [s1, s2] = &mut stores;
    block(&bus, &mut rec, &mut now, |r, t| {
        r.read_channel(t, Channel::One, s1)
    });
    block(&bus, &mut rec, &mut now, |r, t| {
        r.read_channel(t, Channel::Two, s2)
    });
    let truth: [Vec<u8>; 2] = bus
        .with_device::<SimDl1080<Wave>, _>(a, |d| {
            [d.store(0).unwrap().to_vec(), d.store(1).unwrap().to_vec()]
        })
        .unwrap();
    assert_eq!(&stores[0][..], &truth[0][..]);
    assert_eq!(&stores[1][..], &truth[1][..]);
    // Not a trivial record: the pre-trigger is the idle level, then the waveform moves.
    assert_eq!(stores[0][199], 205); // 12 V on +-20 V: 128 + 76.8
    assert!(stores[1].iter().any(|&c| c != stores[1][0]));
    // The settings read back through the same handshake.
    let back = block(&bus, &mut rec, &mut now, |r, t| r.read_settings(t));
    assert_eq!(back.channels, settings.channels);
    // And the 1986-style text readout gives the same samples, one in 4 held.
    rec.config_mut().readout = Readout::Text { every: 4 };
    let mut text = [0u8; SAMPLES];
    block(&bus, &mut rec, &mut now, |r, t| {
        r.read_channel(t, Channel::Two, &mut text)
    });
    for (i, &c) in text.iter().enumerate() {
        assert_eq!(c, truth[1][i / 4 * 4], "sample {i}");
    }
    let s = bus.stats();
    assert!(s.data_bytes_out >= 2 * 4103 + 1024 * 4, "{s:?}");
}
