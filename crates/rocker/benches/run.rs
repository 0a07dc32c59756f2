//! One run of the snap model (standard switch, thesis hand drive): must stay well under 1 ms. And
//! the post-impact motion of the calibration operation (10 ms of bouncing) beside the snap run
//! that precedes it, for the ratio docs/rocker.md quotes.
use criterion::{criterion_group, criterion_main, Criterion};
use rocker::bounce::{post_impact, BounceParams, CALIBRATION_HAND_SPEED};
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
    let drive = Drive::hand(CALIBRATION_HAND_SPEED);
    c.bench_function("rocker_run_hand_50", |b| {
        b.iter(|| run(black_box(&sw), &drive, Start::Rest, &st, &mut NoTrace))
    });
    let impact = run(&sw, &drive, Start::Rest, &st, &mut NoTrace).unwrap();
    let p = BounceParams::standard();
    c.bench_function("rocker_post_impact_50", |b| {
        b.iter(|| post_impact(black_box(&sw), black_box(&impact), &p, &mut |_| {}))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
