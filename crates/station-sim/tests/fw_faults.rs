//! Random faults on simulated campaigns: the interlocks hold, every output is safe within one poll
//! of a fault or stop, the campaign stops with the fault named in a fault record, and no record of
//! a recorded operation is lost.
mod fw_common;

use fw_common::*;
use proptest::prelude::*;
use station_core::capture::RecorderErrorKind;
use station_core::fault::Fault;
use station_core::spec::Experiment;
use station_sim::injection::{Injection, Relay, StuckPosition};
use station_sim::runner::{FinishStatus, SimEvent, Simulation};

/// Checks the invariants of a finished faulty campaign; returns the finish status.
fn check(sim: &mut Simulation, faults: &[Injection]) -> FinishStatus {
    let events = run(sim);
    let status = finish(&events);
    let i = sim.interlocks();
    // Load relays welded shut keep the load on whatever the firmware does: the rig then sees the
    // relays it moves change under load, at the rig and at the port (which shows the relays'
    // contacts). The firmware's own guard is checked by every other case.
    let load_welded = faults.iter().any(|f| {
        matches!(
            f,
            Injection::StuckRelay {
                relay: Relay::Load,
                position: StuckPosition::Energised,
                ..
            }
        )
    });
    if !load_welded {
        assert_eq!(i.rig, 0, "rig saw a relay change under load");
        assert_eq!(i.port, 0, "port saw a relay change under load");
    }
    assert_eq!(
        i.unsafe_after_fault, 0,
        "an output was energised a poll after the fault"
    );
    assert!(
        sim.relays().is_safe(),
        "outputs not safe at the end: {:?}",
        sim.board().outputs()
    );
    let ops = events
        .iter()
        .filter(|e| matches!(e, SimEvent::Operation { .. }))
        .count();
    assert_eq!(
        ops as u32,
        sim.recorded_by_firmware(),
        "a record of a recorded operation was lost"
    );
    assert_eq!(sim.decode_errors(), 0);
    if let FinishStatus::Stopped(f) = status {
        match &events[events.len() - 2] {
            SimEvent::Verdict(v) => assert_eq!(v.fault, Some(f.code()), "{v:?}"),
            other => panic!("no verdict before the end of a stopped campaign ({f:?}): {other:?}"),
        }
        match &events[events.len() - 3] {
            SimEvent::Fault(r) => assert_eq!(
                r.fault,
                f.code(),
                "fault record names {:?}, stop was {f:?}",
                r.fault
            ),
            other => {
                panic!("no fault record before the end of a stopped campaign ({f:?}): {other:?}")
            }
        }
    }
    // What each injected fault must lead to, when it is the first to strike.
    let first = faults.iter().min_by_key(|f| f.at_op()).filter(|f| {
        // Two faults at one operation: which is noticed first depends on the sequence; no expectation.
        faults.iter().filter(|g| g.at_op() == f.at_op()).count() == 1
    });
    match (first, status) {
        (Some(Injection::Weld { .. }), s) => {
            assert_eq!(s, FinishStatus::Stopped(Fault::ContactDidNotOpen))
        }
        (Some(Injection::SolenoidFailure { .. }), s) => {
            assert_eq!(s, FinishStatus::Stopped(Fault::SolenoidFailure))
        }
        (Some(Injection::OperatorStop { .. }), s) => {
            assert_eq!(s, FinishStatus::Stopped(Fault::OperatorStop))
        }
        (Some(Injection::RecorderSilent { .. }), FinishStatus::Stopped(f)) => {
            assert!(
                matches!(
                    f,
                    Fault::RecorderSilent | Fault::RecorderNotTriggered | Fault::Recorder(_)
                ),
                "{f:?}"
            )
        }
        // Within the budget the firmware retries and goes on; past it, the bus error stops it.
        (Some(Injection::BusErrors { count, .. }), s) => {
            let budget = station_core::timing::Timing::default().bus_retries as u32;
            if *count > budget {
                assert_eq!(
                    s,
                    FinishStatus::Stopped(Fault::Recorder(RecorderErrorKind::Bus))
                )
            } else if faults.len() == 1 {
                assert_eq!(s, FinishStatus::Completed)
            }
        }
        // Alone, a stuck load relay: no supply at the next recorded make (if any follows; a second
        // fault may strike first).
        (
            Some(Injection::StuckRelay {
                relay: Relay::Load,
                position: StuckPosition::Released,
                ..
            }),
            FinishStatus::Stopped(f),
        ) if faults.len() == 1 => assert!(matches!(f, Fault::NoSupply { .. }), "{f:?}"),
        // A stuck change-over relay: the wrong supply at the next recorded make that needs the
        // other position.
        (
            Some(Injection::StuckRelay {
                relay: Relay::ChangeOver,
                ..
            }),
            FinishStatus::Stopped(f),
        ) if faults.len() == 1 => assert!(matches!(f, Fault::WrongSupply { .. }), "{f:?}"),
        (Some(Injection::RecorderSilent { .. }), FinishStatus::Completed) => {
            panic!("a silent recorder went unnoticed")
        }
        _ => {}
    }
    status
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, .. ProptestConfig::default() })]

    #[test]
    fn exp1_random_faults(f in fault_strategy(6), g in proptest::option::of(fault_strategy(6)), seed in 0u64..1000) {
        let faults: Vec<Injection> = std::iter::once(f).chain(g).collect();
        let mut s = spec(seed, Experiment::Exp1(exp1(3, 1, 1, 0)));
        s.faults = faults.clone();
        let mut sim = Simulation::new(s).unwrap();
        check(&mut sim, &faults);
    }

    #[test]
    fn exp2_random_faults(f in fault_strategy(6), seed in 0u64..1000) {
        let faults = vec![f];
        let mut s = spec(seed, Experiment::Exp2(exp2(8, 2, 4)));
        s.faults = faults.clone();
        let mut sim = Simulation::new(s).unwrap();
        check(&mut sim, &faults);
    }
}

#[test]
fn weld_names_weld_and_keeps_earlier_records() {
    let mut s = spec(1, Experiment::Exp1(exp1(3, 1, 1, 0)));
    s.faults = vec![Injection::Weld { at_op: 4 }];
    let mut sim = Simulation::new(s.clone()).unwrap();
    let status = check(&mut sim, &s.faults);
    assert_eq!(status, FinishStatus::Stopped(Fault::ContactDidNotOpen));
    assert_eq!(sim.recorded_by_firmware(), 3);
}

#[test]
fn operator_stop_mid_operation() {
    for at_op in 1..=4 {
        let mut s = spec(2, Experiment::Exp1(exp1(2, 1, 1, 0)));
        s.faults = vec![Injection::OperatorStop { at_op }];
        let mut sim = Simulation::new(s.clone()).unwrap();
        assert_eq!(
            check(&mut sim, &s.faults),
            FinishStatus::Stopped(Fault::OperatorStop)
        );
        assert_eq!(sim.recorded_by_firmware(), at_op - 1);
    }
}
