//! Shared helpers of the firmware-on-simulated-rig tests (`fw_*.rs`).
#![allow(dead_code)]

use hal_sim::pins::{BusEvent, Line, PinEvent};
use hal_sim::ContactKind;
use proptest::prelude::*;
use station_core::config::{Exp1Config, Exp2Config};
use station_core::spec::Experiment;
use station_core::spec::{CampaignSpec, Stops, Supply};
use station_sim::injection::{Injection, Relay, StuckPosition};
use station_sim::runner::{FinishStatus, SimEvent, SimSpec, Simulation};
use station_time::{Duration, Instant};

pub fn exp1(cycles: u32, n: u16, m: u16, extra: u16) -> Exp1Config {
    Exp1Config {
        cycles,
        mechanical_per_cycle: n,
        electrical_per_cycle: m,
        additional_ops: extra,
        load_on: Duration::from_millis(130),
        cooldown: Duration::from_secs(90),
    }
}

pub fn exp2(cycles: u32, record_every: u32, resistance_every: u32) -> Exp2Config {
    Exp2Config {
        cycles,
        record_every,
        resistance_every,
        load_on: Duration::from_millis(130),
        cooldown: Duration::from_millis(500),
        max_random_delay: Duration::from_millis(20),
    }
}

pub fn spec(seed: u64, experiment: Experiment) -> SimSpec {
    let (stop_mm, force_n, supply) = match experiment {
        Experiment::Exp1(_) => (0.75, 2.7, Supply::dc(120.0, 12.0)),
        Experiment::Exp2(_) => (0.5, 1.4, Supply::ac(200.0, 16.0, 50.0)),
    };
    let campaign = CampaignSpec {
        experiment,
        stops: Stops::one(stop_mm),
        force_n,
        supply,
        seed,
        limits: Default::default(),
    };
    SimSpec::new("test", campaign, ContactKind::Rivet)
}

/// Runs a simulation to its end and returns all events (the last is `Finished`).
pub fn run(sim: &mut Simulation) -> Vec<SimEvent> {
    let mut v = Vec::new();
    while let Some(e) = sim.next_event() {
        v.push(e);
    }
    v
}

pub fn finish(events: &[SimEvent]) -> FinishStatus {
    match events.last() {
        Some(SimEvent::Finished(s)) => *s,
        other => panic!("no Finished event at the end: {other:?}"),
    }
}

/// Compact names of a board log (contact reads collapsed, bus operations classified).
pub fn names(log: &[(Instant, PinEvent)]) -> Vec<&'static str> {
    let mut v: Vec<&'static str> = Vec::new();
    for (_, e) in log {
        let n = match e {
            PinEvent::Set(Line::Solenoid, true) => "lift",
            PinEvent::Set(Line::Solenoid, false) => "release",
            PinEvent::Set(Line::Load, true) => "power_on",
            PinEvent::Set(Line::Load, false) => "power_off",
            PinEvent::Set(Line::ChangeOver, true) => "load_supply",
            PinEvent::Set(Line::ChangeOver, false) => "signal_supply",
            PinEvent::Set(Line::Probe, true) => "probe_on",
            PinEvent::Set(Line::Probe, false) => "probe_off",
            PinEvent::Set(Line::ContactStatus, _) | PinEvent::Stuck(..) => "?",
            PinEvent::Contact(true) => "closed",
            PinEvent::Contact(false) => "open",
            PinEvent::Bus(b) => classify(b),
        };
        if n.is_empty() {
            continue;
        }
        if v.last() == Some(&n) && matches!(n, "open" | "closed" | "settings" | "bus" | "readout") {
            continue;
        }
        v.push(n);
    }
    v
}

fn classify(b: &BusEvent) -> &'static str {
    match b {
        BusEvent::Write { .. } => {
            let w = b.written();
            let upper: Vec<u8> = w.iter().map(|c| c.to_ascii_uppercase()).collect();
            if upper.starts_with(b"AR") {
                "arm"
            } else if upper.first().is_some_and(|c| (b'1'..=b'8').contains(c)) {
                "settings"
            } else if upper.starts_with(b"IS") {
                "readout"
            } else {
                "bus"
            }
        }
        // Reads and status polls belong to the readout or the capture wait: kept out of the order.
        _ => "",
    }
}

/// The per-operation order of a recorded make (appendix 4 plus this station's checks): the subsequence
/// of `names` between a lift and the readout.
pub fn assert_in_order(names: &[&str], expected: &[&str]) {
    let mut it = names.iter();
    for e in expected {
        assert!(
            it.any(|n| n == e),
            "`{e}` missing or out of order in {names:?}"
        );
    }
}

/// One injected fault at an operation in `1..=max_op`, of any kind.
pub fn fault_strategy(max_op: u32) -> impl Strategy<Value = Injection> {
    let op = 1..=max_op;
    prop_oneof![
        (
            prop_oneof![
                Just(Relay::Load),
                Just(Relay::ChangeOver),
                Just(Relay::Probe)
            ],
            op.clone(),
            prop_oneof![
                Just(StuckPosition::Released),
                Just(StuckPosition::Energised)
            ]
        )
            .prop_map(|(relay, at_op, position)| Injection::StuckRelay {
                relay,
                at_op,
                position
            }),
        op.clone().prop_map(|at_op| Injection::Weld { at_op }),
        op.clone()
            .prop_map(|at_op| Injection::RecorderSilent { at_op }),
        op.clone()
            .prop_map(|at_op| Injection::SolenoidFailure { at_op }),
        (op.clone(), 1..6u32).prop_map(|(at_op, count)| Injection::BusErrors { at_op, count }),
        op.prop_map(|at_op| Injection::OperatorStop { at_op }),
    ]
}
