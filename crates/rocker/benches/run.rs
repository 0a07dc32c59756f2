//! One run of the model (standard switch, thesis hand drive): must stay well under 1 ms.
use criterion::{criterion_group, criterion_main, Criterion};
use rocker::{run, Drive, NoTrace, Settings, Start, Switch};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let sw = Switch::standard();
    let st = Settings::default();
    c.bench_function("rocker_run_hand_30", |b| {
        b.iter(|| {
            run(
                black_box(&sw),
                &Drive::hand(black_box(30.0)),
                Start::Rest,
                &st,
                &mut NoTrace,
            )
        })
    });
    c.bench_function("rocker_run_free_35", |b| {
        b.iter(|| {
            run(
                black_box(&sw),
                &Drive::free(black_box(35.76)),
                Start::Rest,
                &st,
                &mut NoTrace,
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
