//! Campaign throughput: Experiment 1 recorded operations per wall second, and the wall time of the
//! 10,000-cycle Experiment 2 endurance campaign (release mode: `cargo bench --bench campaign`).
//!
//! Each iteration runs the whole station: firmware state machines, simulated pins and rig, the GP-IB
//! bus, the DL1080 capture and 2 x 4096-sample readout, analysis and record framing.

use contact_station::campaign::CampaignFile;
use contact_station::run::spec_of;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use station_sim::runner::{SimEvent, Simulation};
use std::path::Path;
use std::time::Duration;

fn load(name: &str) -> CampaignFile {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("campaigns")
        .join(name);
    CampaignFile::load(&p).expect("shipped campaign is valid")
}

/// Runs a campaign to its end; returns the number of recorded operations.
fn run_all(c: &CampaignFile) -> u64 {
    run_timed(c).0
}

/// Runs a campaign to its end; returns the recorded operations and the simulated time, s.
fn run_timed(c: &CampaignFile) -> (u64, f64) {
    let mut sim = Simulation::new(spec_of(c)).expect("simulation starts");
    let mut recorded = 0;
    while let Some(ev) = sim.next_event() {
        if let SimEvent::Operation { .. } = ev {
            recorded += 1;
        }
    }
    (recorded, sim.now().as_nanos() as f64 * 1e-9)
}

/// Prints recorded operations per wall second and the simulated-to-wall time ratio (median of
/// `n` whole runs, after one untimed run that warms the caches and the allocator).
fn report(name: &str, c: &CampaignFile, n: usize) {
    std::hint::black_box(run_timed(c));
    let mut walls: Vec<f64> = (0..n)
        .map(|_| {
            let s = std::time::Instant::now();
            std::hint::black_box(run_timed(c));
            s.elapsed().as_secs_f64()
        })
        .collect();
    walls.sort_by(f64::total_cmp);
    let wall = walls[n / 2];
    let (ops, sim) = run_timed(c);
    println!(
        "{name}: {ops} recorded operations, median wall {wall:.4} s: {:.0} recorded operations/s, \
         simulated/wall time {:.0}",
        ops as f64 / wall,
        sim / wall
    );
}

fn exp1(c: &mut Criterion) {
    let mut camp = load("default.toml");
    camp.trace_ops.clear();
    let ops = run_all(&camp);
    assert_eq!(ops, camp.total_operations());
    report("exp1 default campaign", &camp, 9);
    let mut g = c.benchmark_group("exp1");
    g.throughput(Throughput::Elements(ops));
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("default campaign (200 recorded operations)", |b| {
        b.iter(|| run_all(&camp))
    });
    g.finish();
}

fn exp2(c: &mut Criterion) {
    let mut camp = load("exp2-rivet-endurance.toml");
    camp.trace_ops.clear();
    report("exp2 10,000-cycle endurance campaign", &camp, 5);
    let mut g = c.benchmark_group("exp2");
    g.throughput(Throughput::Elements(camp.total_operations()));
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("10,000-cycle a.c. endurance campaign", |b| {
        b.iter(|| run_all(&camp))
    });
    g.finish();
}

/// The whole `station run` of the endurance campaign (result files included) without
/// checkpoints, at the default cadence (every 100,000 operations or 5 s) and at one checkpoint per
/// 1,000 operations: the cost of resumability.
fn checkpoints(c: &mut Criterion) {
    use contact_station::run::{run, Cadence, RunOptions};
    let mut camp = load("exp2-rivet-endurance.toml");
    camp.trace_ops.clear();
    let dir = std::env::temp_dir().join(format!("bench-checkpoints-{}", std::process::id()));
    let opts = |checkpoints: Option<Cadence>| RunOptions {
        out: dir.clone(),
        progress: false,
        table: false,
        replace: true,
        hardware: None,
        checkpoints,
        firmware: contact_station::firmware_target::FirmwareTarget::Native,
    };
    let mut g = c.benchmark_group("checkpoints");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    for (name, cadence) in [
        ("exp2 endurance run, no checkpoints", None),
        (
            "exp2 endurance run, default cadence",
            Some(Cadence::default()),
        ),
        (
            "exp2 endurance run, every 1,000 operations",
            Some(Cadence {
                every_ops: 1_000,
                every: Duration::from_secs(3600),
            }),
        ),
    ] {
        let o = opts(cadence);
        g.bench_function(name, |b| b.iter(|| run(&camp, &o).expect("campaign runs")));
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, exp1, exp2, checkpoints);
criterion_main!(benches);
