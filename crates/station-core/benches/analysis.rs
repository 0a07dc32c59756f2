//! Timing of the trace analysis and the record framing on full 2 x 4096-sample stores.
//!
//! `cargo bench -p station-core --bench analysis`

use criterion::{criterion_group, criterion_main, Criterion};
use station_core::analysis::{analyse_make, volt_drop, AnalysisConfig};
use station_core::capture::{Channel, ChannelSettings, Settings, Slope, SAMPLES};
use station_core::record::{
    decode, encode, OpHeader, OpKind, OperationRecord, Record, SupplyKind, MAX_RECORD_FRAME,
};
use station_core::time::{Duration, Instant};
use std::hint::black_box;

fn settings(r1: f32, r2: f32) -> Settings {
    Settings {
        channels: [
            ChannelSettings {
                range_v: r1,
                offset_v: 0.0,
            },
            ChannelSettings {
                range_v: r2,
                offset_v: 0.0,
            },
        ],
        sample_period: Duration::from_micros(2),
        trigger_source: Channel::One,
        trigger_slope: Slope::Falling,
        trigger_level_v: 1.0,
        pretrigger_samples: 200,
    }
}

/// A d.c. make at 120 V / 12 A: impact at 0.4 ms, four bounces with 14 V arcs, small noise.
fn dc_make() -> ([u8; SAMPLES], [u8; SAMPLES]) {
    let edges = [200usize, 600, 1800, 2000, 2400, 2500, 2700, 2740, 2800];
    let (mut v, mut i) = ([0u8; SAMPLES], [0u8; SAMPLES]);
    for k in 0..SAMPLES {
        let n = edges.iter().filter(|&&e| e <= k).count();
        let noise = (k * 7919 % 5) as u8;
        let (cv, ci) = match n {
            0 => (224, 128),               // 120 V open, no current
            n if n % 2 == 1 => (128, 205), // closed, 12 A
            _ => (139, 192),               // arc 14 V, 10 A
        };
        v[k] = cv + noise / 2;
        i[k] = ci - noise / 2;
    }
    (v, i)
}

fn bench(c: &mut Criterion) {
    let s = settings(20.0, 2.0);
    let (ch1, ch2) = dc_make();
    let cfg = AnalysisConfig::dc();
    c.bench_function("analyse_make dc 2x4096", |b| {
        b.iter(|| analyse_make(black_box(&s), black_box(&ch1), black_box(&ch2), &cfg))
    });
    let ac = AnalysisConfig::ac();
    c.bench_function("analyse_make ac 2x4096", |b| {
        b.iter(|| analyse_make(black_box(&s), black_box(&ch1), black_box(&ch2), &ac))
    });
    c.bench_function("volt_drop 2x4096", |b| {
        b.iter(|| volt_drop(black_box(&s), black_box(&ch1), black_box(&ch2), &cfg))
    });
    let a = analyse_make(&s, &ch1, &ch2, &cfg).unwrap();
    let rec = Record::Operation(OperationRecord::from_analysis(
        OpHeader {
            op: 1,
            cycle: 1,
            kind: OpKind::Electrical,
            supply: SupplyKind::Dc,
            time: Instant::from_millis(5),
            sample_period: Duration::from_micros(2),
            force_n: 2.7,
        },
        &a,
    ));
    c.bench_function("encode + decode operation record", |b| {
        b.iter(|| {
            let mut buf = [0u8; MAX_RECORD_FRAME];
            let n = encode(black_box(&rec), &mut buf)
                .map(|f| f.len())
                .unwrap_or(0);
            decode(&mut buf[..n])
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
