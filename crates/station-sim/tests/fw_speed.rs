//! Speed of the virtual-time runner (the CLI's acceptance): Experiment 1 at >= 1000 recorded
//! operations per wall second, a 10,000-cycle Experiment 2 (1 in 50 recorded, resistance every 50)
//! in < 5 s. Wall-clock numbers only mean something in release mode:
//! `cargo test --release -p station-sim --test fw_speed -- --ignored --nocapture`.
mod fw_common;

use fw_common::*;
use station_core::spec::Experiment;
use station_sim::runner::{FinishStatus, SimEvent, Simulation};
use std::time::Instant as Wall;

#[test]
#[ignore = "wall-clock: run in release with --ignored"]
fn exp1_recorded_ops_per_second() {
    let mut sim = Simulation::new(spec(1, Experiment::Exp1(exp1(100, 5, 5, 0)))).unwrap();
    let t0 = Wall::now();
    let events = run(&mut sim);
    let wall = t0.elapsed().as_secs_f64();
    assert_eq!(finish(&events), FinishStatus::Completed);
    let ops = events
        .iter()
        .filter(|e| matches!(e, SimEvent::Operation { .. }))
        .count();
    let rate = ops as f64 / wall;
    eprintln!(
        "Exp1: {ops} recorded operations in {wall:.3} s wall ({rate:.0}/s), {:.0} s simulated, {} steps",
        sim.now().as_nanos() as f64 * 1e-9,
        sim.steps()
    );
    assert!(rate >= 1000.0, "{rate:.0} recorded operations per second");
}

#[test]
#[ignore = "wall-clock: run in release with --ignored"]
fn exp2_ten_thousand_cycles_under_five_seconds() {
    let mut sim = Simulation::new(spec(2, Experiment::Exp2(exp2(10_000, 50, 50)))).unwrap();
    let t0 = Wall::now();
    let events = run(&mut sim);
    let wall = t0.elapsed().as_secs_f64();
    assert_eq!(finish(&events), FinishStatus::Completed);
    let ops = events
        .iter()
        .filter(|e| matches!(e, SimEvent::Operation { .. }))
        .count();
    let res = events
        .iter()
        .filter(|e| matches!(e, SimEvent::Resistance { .. }))
        .count();
    eprintln!(
        "Exp2: 10000 cycles, {ops} recorded, {res} resistance in {wall:.3} s wall, {:.0} s simulated, {} steps",
        sim.now().as_nanos() as f64 * 1e-9,
        sim.steps()
    );
    assert_eq!((ops, res), (200, 200));
    assert!(wall < 5.0, "{wall:.2} s");
}
