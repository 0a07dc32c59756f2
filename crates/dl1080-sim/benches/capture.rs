//! Wall time of one full two-channel capture and readout through the simulated bus: the driver
//! loads nothing (profile loaded once), arms, polls for capture complete, reads both 4096-sample
//! channels as binary blocks. Also the 1986-style text readout (one sample in 4) and a profile load.

use criterion::{criterion_group, criterion_main, Criterion};
use dl1080_sim::AnalogSource;
use gpib::sim::{BusTiming, SharedBus, SimBus};
use gpib::Address;
use station_core::capture::{Channel, ChannelSettings, Recorder, Settings, Slope, SAMPLES};
use station_core::dl1080::{Config, Dl1080, Readout};
use station_time::{Duration, Instant};
use std::hint::black_box;

/// The same timing as [`Periodic`] with a trivial waveform (a ramp), to show the recorder's own
/// cost apart from the source's.
struct PeriodicRamp;

impl AnalogSource for PeriodicRamp {
    fn sample(&self, t: Instant) -> [f32; 2] {
        let p = t.as_nanos() % PERIOD_NS;
        if p < OPEN_NS {
            [15.0, 0.0]
        } else {
            let x = (p - OPEN_NS) as f32 * 1e-6;
            [x * 0.001, 2.0 - x * 0.0004]
        }
    }
    fn quiet_until(&self, t: Instant) -> Instant {
        Periodic.quiet_until(t)
    }
}

/// A make transient every 100 ms: open circuit (15 V) for 95 ms, then 5 ms of a decaying
/// oscillation; quiet outside the transients.
struct Periodic;

const PERIOD_NS: u64 = 100_000_000;
const OPEN_NS: u64 = 95_000_000;

impl AnalogSource for Periodic {
    fn sample(&self, t: Instant) -> [f32; 2] {
        let p = t.as_nanos() % PERIOD_NS;
        if p < OPEN_NS {
            [15.0, 0.0]
        } else {
            let x = (p - OPEN_NS) as f32 * 1e-9;
            let e = (-x * 800.0).exp();
            [4.0 * e * (x * 2.0e4).sin().abs(), 2.0 * (1.0 - e)]
        }
    }
    fn quiet_until(&self, t: Instant) -> Instant {
        let p = t.as_nanos() % PERIOD_NS;
        if p < OPEN_NS {
            Instant::from_nanos(t.as_nanos() - p + OPEN_NS)
        } else {
            t
        }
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
                offset_v: 0.0,
            },
        ],
        sample_period: Duration::from_micros(1),
        trigger_source: Channel::One,
        trigger_slope: Slope::Falling,
        trigger_level_v: 10.0,
        pretrigger_samples: 256,
    }
}

struct Rig {
    bus: SharedBus,
    rec: Dl1080<SharedBus>,
    now: Instant,
    stores: Box<[[u8; SAMPLES]; 2]>,
}

fn block<T>(
    rec: &mut Dl1080<SharedBus>,
    now: &mut Instant,
    mut f: impl FnMut(
        &mut Dl1080<SharedBus>,
        Instant,
    ) -> nb::Result<T, station_core::dl1080::Dl1080Error<gpib::ErrorKind>>,
) -> T {
    loop {
        match f(rec, *now) {
            Ok(v) => return v,
            Err(nb::Error::WouldBlock) => {
                *now = rec
                    .ready_at()
                    .unwrap_or(*now + Duration::from_micros(10))
                    .max(*now)
            }
            Err(nb::Error::Other(e)) => panic!("{e}"),
        }
    }
}

impl Rig {
    fn new<S: AnalogSource + 'static>(readout: Readout, source: S) -> Self {
        let a = Address::new(16).unwrap();
        let bus = SharedBus::new(SimBus::new(BusTiming::default()));
        bus.borrow_mut()
            .attach(Box::new(dl1080_sim::SimDl1080::new(a, source)))
            .unwrap();
        let mut rec = Dl1080::with_config(
            bus.clone(),
            a,
            Config {
                readout,
                ..Config::default()
            },
        );
        let mut now = Instant::ZERO;
        let s = settings();
        block(&mut rec, &mut now, |r, t| r.load_settings(t, &s));
        Rig {
            bus,
            rec,
            now,
            stores: Box::new([[0; SAMPLES]; 2]),
        }
    }

    /// One operation: arm, wait for the capture, read both channels.
    fn operation(&mut self) {
        let Rig {
            bus,
            rec,
            now,
            stores,
        } = self;
        block(rec, now, |r, t| r.arm(t));
        while !block(rec, now, |r, t| r.capture_complete(t)) {
            let next = bus
                .borrow()
                .next_event()
                .unwrap_or(*now + Duration::from_millis(1));
            *now = next.max(*now + Duration::from_micros(1));
        }
        let [a, b] = &mut **stores;
        block(rec, now, |r, t| r.read_channel(t, Channel::One, a));
        block(rec, now, |r, t| r.read_channel(t, Channel::Two, b));
        black_box(&stores);
    }
}

fn bench(c: &mut Criterion) {
    let mut rig = Rig::new(Readout::Block, Periodic);
    c.bench_function("capture + 2x4096 block readout", |b| {
        b.iter(|| rig.operation())
    });
    let mut rig = Rig::new(Readout::Block, PeriodicRamp);
    c.bench_function("capture + 2x4096 block readout, trivial source", |b| {
        b.iter(|| rig.operation())
    });
    let mut rig = Rig::new(Readout::Text { every: 4 }, Periodic);
    c.bench_function("capture + 2x1024 text readout (1 in 4)", |b| {
        b.iter(|| rig.operation())
    });
    let mut rig = Rig::new(Readout::Block, Periodic);
    let s = settings();
    c.bench_function("load 8-line settings profile", |b| {
        b.iter(|| {
            let Rig { rec, now, .. } = &mut rig;
            block(rec, now, |r, t| r.load_settings(t, &s))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
