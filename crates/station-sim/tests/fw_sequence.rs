//! The per-operation order of appendix 4, seen across the simulated pins and the GP-IB bus, for
//! both experiments and several cycle modes; determinism of seeded campaigns.
mod fw_common;

use fw_common::*;
use station_core::record::OpKind;
use station_core::spec::Experiment;
use station_sim::runner::{FinishStatus, SimEvent, Simulation};

/// Splits the log names into operations at each lift; the part before the first lift is returned
/// first (set-up, settings of the first operation).
fn chunks<'a>(names: &[&'a str]) -> Vec<Vec<&'a str>> {
    let mut out = vec![Vec::new()];
    for n in names {
        if *n == "lift" {
            out.push(Vec::new());
        }
        out.last_mut().unwrap().push(*n);
    }
    out
}

fn pos(chunk: &[&str], name: &str) -> Option<usize> {
    chunk.iter().position(|n| *n == name)
}

fn check_exp1(n: u16, m: u16, extra: u16, cycles: u32) {
    let mut sim = Simulation::new(spec(3, Experiment::Exp1(exp1(cycles, n, m, extra)))).unwrap();
    sim.board().enable_log();
    let events = run(&mut sim);
    assert_eq!(finish(&events), FinishStatus::Completed);
    let log = names(&sim.board().take_log());
    let ops = chunks(&log);
    let per_cycle = (n + m) as usize * (1 + extra as usize);
    assert_eq!(
        ops.len() - 1,
        per_cycle * cycles as usize,
        "one lift per operation"
    );
    let mut recorded_kinds = Vec::new();
    for (k, op) in ops.iter().enumerate().skip(1) {
        let slot_op = (k - 1) % per_cycle;
        let slot = slot_op / (1 + extra as usize);
        let recorded = slot_op % (1 + extra as usize) == extra as usize;
        let electrical = slot >= n as usize;
        if recorded {
            assert_in_order(
                op,
                &[
                    "lift",
                    "open",
                    "power_on",
                    "arm",
                    "release",
                    "closed",
                    "power_off",
                    "readout",
                ],
            );
            recorded_kinds.push(if electrical {
                OpKind::Electrical
            } else {
                OpKind::Mechanical
            });
        } else {
            assert_in_order(
                op,
                &["lift", "open", "power_on", "release", "closed", "power_off"],
            );
            assert!(
                pos(op, "arm").is_none() && pos(op, "readout").is_none(),
                "unrecorded op {k} used the recorder: {op:?}"
            );
        }
        // The supply is selected after the contact opened and before the power goes on (the final
        // safe state after the last operation's readout comes later).
        let off = pos(op, "power_off").unwrap();
        for sel in ["load_supply", "signal_supply"] {
            if let Some(i) = pos(op, sel).filter(|i| *i < off) {
                assert!(
                    i > pos(op, "open").unwrap() && i < pos(op, "power_on").unwrap(),
                    "op {k}: {op:?}"
                );
            }
        }
        // Settings reach the recorder before the lift of their operation (end of the previous chunk).
        if recorded && pos(op, "arm").is_some() {
            let prev = &ops[k - 1];
            let loaded_here = pos(prev, "settings")
                .is_some_and(|i| i > pos(prev, "readout").unwrap_or(0) || k == 1);
            let same_kind_before = recorded_kinds.len() > 1
                && recorded_kinds[recorded_kinds.len() - 2] == *recorded_kinds.last().unwrap();
            assert!(
                loaded_here || same_kind_before,
                "op {k}: profile not loaded before the lift: {prev:?}"
            );
        }
    }
    let kinds: Vec<OpKind> = events
        .iter()
        .filter_map(|e| {
            if let SimEvent::Operation { record, .. } = e {
                Some(record.kind)
            } else {
                None
            }
        })
        .collect();
    assert_eq!(kinds, recorded_kinds);
    let cycles_seen = events
        .iter()
        .filter(|e| matches!(e, SimEvent::Cycle(_)))
        .count();
    assert_eq!(cycles_seen, cycles as usize);
    let i = sim.interlocks();
    assert_eq!(
        (i.rig, i.port, i.refused, i.unsafe_after_fault),
        (0, 0, 0, 0)
    );
}

#[test]
fn exp1_mode1_order() {
    check_exp1(1, 1, 0, 3);
}

#[test]
fn exp1_mode2_order() {
    check_exp1(5, 5, 0, 2);
}

#[test]
fn exp1_three_two_with_additional_ops_order() {
    check_exp1(3, 2, 2, 2);
}

#[test]
fn exp2_order_with_resistance_measurements() {
    let mut sim = Simulation::new(spec(5, Experiment::Exp2(exp2(6, 3, 2)))).unwrap();
    sim.board().enable_log();
    let events = run(&mut sim);
    assert_eq!(finish(&events), FinishStatus::Completed);
    let log = names(&sim.board().take_log());
    let ops = chunks(&log);
    assert_eq!(ops.len() - 1, 6);
    for (k, op) in ops.iter().enumerate().skip(1) {
        let recorded = k % 3 == 0;
        if recorded {
            assert_in_order(
                op,
                &[
                    "lift",
                    "open",
                    "power_on",
                    "arm",
                    "release",
                    "closed",
                    "power_off",
                    "readout",
                ],
            );
        } else {
            assert_in_order(
                op,
                &["lift", "open", "power_on", "release", "closed", "power_off"],
            );
        }
        if k % 2 == 0 {
            // The resistance measurement follows this make with the arm resting.
            let make_off = pos(op, "power_off").unwrap();
            let rest = &op[make_off + 1..];
            assert_in_order(
                rest,
                &[
                    "probe_on",
                    "arm",
                    "power_on",
                    "power_off",
                    "probe_off",
                    "readout",
                ],
            );
        } else {
            assert!(pos(op, "probe_on").is_none());
        }
    }
    let seq: Vec<(char, u32)> = events
        .iter()
        .filter_map(|e| match e {
            SimEvent::Operation { record, .. } => Some(('O', record.op)),
            SimEvent::Resistance { record: r, .. } => Some(('R', r.op)),
            _ => None,
        })
        .collect();
    assert_eq!(seq, [('R', 2), ('O', 3), ('R', 4), ('O', 6), ('R', 6)]);
    for e in &events {
        if let SimEvent::Resistance { record: r, .. } = e {
            assert!(r.resistance_mohm > 0.05 && r.resistance_mohm < 2.0, "{r:?}");
            assert!((r.current_a - 16.4).abs() < 1.0, "{r:?}");
        }
    }
    let i = sim.interlocks();
    assert_eq!(
        (i.rig, i.port, i.refused, i.unsafe_after_fault),
        (0, 0, 0, 0)
    );
}

#[test]
fn same_seed_same_events() {
    let a = run(&mut Simulation::new(spec(9, Experiment::Exp2(exp2(60, 10, 20)))).unwrap());
    let b = run(&mut Simulation::new(spec(9, Experiment::Exp2(exp2(60, 10, 20)))).unwrap());
    let c = run(&mut Simulation::new(spec(10, Experiment::Exp2(exp2(60, 10, 20)))).unwrap());
    assert_eq!(a, b);
    assert_ne!(a, c);
}
