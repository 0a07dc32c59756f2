//! Cost of the rig's block synthesis (`Rig::inputs_block`, the recorder's `sample_block`): one
//! 4096-sample record at 5 us a sample around a 12 A d.c. make (the default campaign's record:
//! noise in the make's window, then the closed contact with the supply's ripple) and one around a
//! 16 A a.c. make, in blocks of 256 as the recorder asks. Throughput is in samples.
//! `cargo bench -p hal-sim --bench synthesis`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hal_sim::circuit::SupplyConfig;
use hal_sim::{Rig, RigConfig, RigOutputs};
use station_time::{Duration, Instant};
use std::hint::black_box;

/// A rig with one completed make, and the time of its first touch.
fn made(supply: SupplyConfig) -> (Rig, Instant) {
    let mut rig = Rig::new(
        RigConfig {
            supply,
            ..RigConfig::default()
        },
        7,
    );
    let lift = RigOutputs {
        solenoid: true,
        ..RigOutputs::default()
    };
    rig.set_outputs(Instant::ZERO, lift);
    let t = Instant::from_millis(50);
    let drop = RigOutputs {
        solenoid: false,
        load: true,
        changeover: false,
        probe: false,
    };
    rig.set_outputs(t, drop);
    let mut now = t;
    while let Some(next) = rig.next_event(now) {
        now = next;
        rig.advance(now);
    }
    let truth = rig.take_truth().expect("a completed make");
    (rig, truth.impact)
}

fn record(rig: &Rig, impact: Instant, out: &mut [[f32; 4096]; 2]) {
    let period_ns = 5_000;
    let t0 = impact.saturating_sub(Duration::from_micros(1_000));
    let [a, b] = out;
    for (k, (a, b)) in a.chunks_mut(256).zip(b.chunks_mut(256)).enumerate() {
        let t = t0 + Duration::from_nanos(period_ns * 256 * k as u64);
        rig.inputs_block(t, period_ns, [a, b]);
    }
}

fn synthesis(c: &mut Criterion) {
    let mut g = c.benchmark_group("synthesis");
    g.throughput(Throughput::Elements(4096));
    for (name, supply) in [
        ("dc 12 A record", SupplyConfig::dc(120.0, 12.0)),
        ("ac 16 A record", SupplyConfig::ac(200.0, 16.0, 50.0)),
    ] {
        let (rig, impact) = made(supply);
        let mut out = [[0.0f32; 4096]; 2];
        g.bench_function(name, |b| {
            b.iter(|| {
                record(black_box(&rig), impact, &mut out);
                black_box(&out);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, synthesis);
criterion_main!(benches);
