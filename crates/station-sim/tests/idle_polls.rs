//! Skipping the firmware's idle polls (`Campaign::idle`: in a timed wait the simulation polls it
//! only at the wait's end; while it waits for the make, only at the rig's and the bus' events, the
//! make timeout and the load's deadline) changes nothing: over the settings space and with injected faults, a campaign gives the
//! same events (records, truths, faults, end), output and bus log, contact changes seen by the
//! firmware and interlock counts as polling at every wake the firmware asks for, in fewer steps.
mod fw_common;

use fw_common::*;
use hal_sim::pins::PinEvent;
use hal_sim::ContactKind;
use proptest::prelude::*;
use station_core::spec::{Experiment, Stops, Supply};
use station_sim::injection::Injection;
use station_sim::runner::{Interlocks, SimEvent, SimSpec, Simulation};
use station_time::Instant;

/// Everything a run shows, and its step count.
struct Seen {
    events: Vec<SimEvent>,
    log: Vec<(Instant, PinEvent)>,
    interlocks: Interlocks,
    steps: u64,
}

fn run_with(spec: &SimSpec, every_wake: bool) -> Seen {
    let mut sim = Simulation::new(spec.clone()).expect("the campaign starts");
    sim.poll_every_wake(every_wake);
    sim.board().enable_log();
    let events = run(&mut sim);
    Seen {
        events,
        log: sim.board().take_log(),
        interlocks: sim.interlocks(),
        steps: sim.steps(),
    }
}

/// The log without the contact reads (which skipping makes fewer of).
fn outputs_and_bus(log: &[(Instant, PinEvent)]) -> Vec<(Instant, PinEvent)> {
    log.iter()
        .filter(|(_, e)| !matches!(e, PinEvent::Contact(_)))
        .copied()
        .collect()
}

/// The contact readings at which the firmware saw the contact change (the first reading, then
/// each reading that differs from the one before).
fn contact_changes(log: &[(Instant, PinEvent)]) -> Vec<(Instant, bool)> {
    let mut seen: Vec<(Instant, bool)> = Vec::new();
    for (t, e) in log {
        if let PinEvent::Contact(c) = e {
            if seen.last().is_none_or(|(_, last)| last != c) {
                seen.push((*t, *c));
            }
        }
    }
    seen
}

/// Runs `spec` both ways and compares; returns the steps (every wake, skipping).
fn same_both_ways(spec: &SimSpec) -> (u64, u64) {
    let every = run_with(spec, true);
    let skip = run_with(spec, false);
    assert_eq!(every.events, skip.events, "events differ");
    assert_eq!(
        outputs_and_bus(&every.log),
        outputs_and_bus(&skip.log),
        "outputs or bus differ"
    );
    assert_eq!(
        contact_changes(&every.log),
        contact_changes(&skip.log),
        "contact seen otherwise"
    );
    assert_eq!(every.interlocks, skip.interlocks, "interlock counts differ");
    assert!(
        skip.steps <= every.steps,
        "{} > {}",
        skip.steps,
        every.steps
    );
    (every.steps, skip.steps)
}

/// A rig anywhere in the documented ranges: stop 0.25-2 mm, force 0.5-4 N, 1-30 A, d.c. or 50/60 Hz
/// a.c., either contacts.
fn rig_settings(
    spec: &mut SimSpec,
    (stop_mm, force_n, amps): (f64, f64, f64),
    supply: u8,
    pivot: bool,
) {
    spec.campaign.stops = Stops::one(stop_mm);
    spec.campaign.force_n = force_n;
    spec.contacts = if pivot {
        ContactKind::Pivot
    } else {
        ContactKind::Rivet
    };
    spec.campaign.supply = match supply {
        0 => Supply::dc(120.0, amps),
        1 => Supply::ac(200.0, amps, 50.0),
        _ => Supply::ac(200.0, amps, 60.0),
    };
}

fn settings() -> impl Strategy<Value = (f64, f64, f64)> {
    (0.25f64..2.0, 0.5f64..4.0, 1.0f64..30.0)
}

/// A short campaign of either experiment (Experiment 1: 3 cycles of 1:1, 6 operations;
/// Experiment 2: 8 cycles), with a fault at any of its operations or none.
fn campaign() -> impl Strategy<Value = (Experiment, Option<Injection>)> {
    prop_oneof![
        Just((Experiment::Exp1(exp1(3, 1, 1, 0)), 6)),
        Just((Experiment::Exp2(exp2(8, 2, 4)), 8)),
    ]
    .prop_flat_map(|(e, ops)| (Just(e), proptest::option::of(fault_strategy(ops))))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, .. ProptestConfig::default() })]

    #[test]
    fn skipping_changes_nothing(
        (experiment, fault) in campaign(),
        seed in 0u64..10_000,
        rig in settings(),
        supply in 0u8..3,
        pivot: bool,
    ) {
        let mut s = spec(seed, experiment);
        rig_settings(&mut s, rig, supply, pivot);
        s.faults = fault.into_iter().collect();
        same_both_ways(&s);
    }
}

/// The endurance settings: over half of the steps of a fault-free campaign go.
#[test]
fn skipping_takes_fewer_steps() {
    let s = spec(5, Experiment::Exp2(exp2(30, 10, 10)));
    let (every, skip) = same_both_ways(&s);
    assert!(
        skip * 3 < every * 2,
        "{skip} steps skipping, {every} polling every wake"
    );
}

/// Faults that strike mid-operation (a weld at the lift, a solenoid that fails): skipping pauses
/// while a fault may strike and resumes after, and the campaign ends the same way. (A make that
/// never comes, timing out, is station-core's `waiting_for_the_make_is_idle_until_the_timeout`.)
#[test]
fn struck_faults_end_the_same_way() {
    for fault in [
        Injection::SolenoidFailure { at_op: 2 },
        Injection::Weld { at_op: 2 },
    ] {
        let mut s = spec(7, Experiment::Exp1(exp1(2, 1, 1, 0)));
        s.faults = vec![fault];
        same_both_ways(&s);
    }
}
