//! The firmware's measurements against the rig's truth on simulated campaigns: bounce and impact
//! times within two sample periods on at least 99 % of operations, d.c. arc energy within 5 %.
mod fw_common;

use fw_common::*;
use hal_sim::{ContactKind, OperationTruth};
use station_core::record::{OpKind, OpStatus, OperationRecord};
use station_core::spec::{Experiment, Stops, Supply};
use station_sim::runner::{FinishStatus, SimEvent, SimSpec, Simulation};

/// The true I1, B1, I2, B2, ... in ms (first 6).
fn true_intervals(t: &OperationTruth) -> Vec<f64> {
    let mut v = Vec::new();
    let mut last_close = 0.0;
    for iv in &t.intervals {
        v.push(iv.open_ms - last_close);
        v.push(iv.close_ms - iv.open_ms);
        last_close = iv.close_ms;
    }
    v.truncate(6);
    v
}

struct Score {
    ops: usize,
    timing_ok: usize,
    arcs: usize,
    energy_ok: usize,
    worst_energy: f64,
}

fn score(spec: SimSpec) -> Score {
    let mut sim = Simulation::new(spec).unwrap();
    let events = run(&mut sim);
    assert_eq!(finish(&events), FinishStatus::Completed);
    let mut s = Score {
        ops: 0,
        timing_ok: 0,
        arcs: 0,
        energy_ok: 0,
        worst_energy: 0.0,
    };
    for e in &events {
        let SimEvent::Operation {
            record,
            truth: Some(truth),
            ..
        } = e
        else {
            continue;
        };
        let record: &OperationRecord = record;
        let period_ms = record.sample_period.as_millis_f64();
        s.ops += 1;
        let want = true_intervals(truth);
        let got: Vec<f64> = record
            .intervals
            .iter()
            .take(want.len())
            .map(|d| d.as_millis_f64())
            .collect();
        let ok = record.status == OpStatus::Ok
            && record.bounces as usize == truth.bounces
            && want
                .iter()
                .zip(&got)
                .all(|(w, g)| (w - g).abs() <= 2.0 * period_ms)
            && (record.total_bounce.as_millis_f64() - truth.true_total_bounce_ms).abs()
                <= 2.0 * period_ms * truth.bounces.max(1) as f64;
        if ok {
            s.timing_ok += 1;
        } else if s.ops - s.timing_ok <= 3 {
            eprintln!(
                "op {}: measured {:?} {:?} vs true {:?} ({} bounces)",
                record.op, record.status, got, want, truth.bounces
            );
        }
        if record.kind == OpKind::Electrical && truth.true_arc_energy_j > 1e-3 {
            s.arcs += 1;
            let rel = (record.arc_energy_j as f64 - truth.true_arc_energy_j).abs()
                / truth.true_arc_energy_j;
            s.worst_energy = s.worst_energy.max(rel);
            if rel <= 0.05 {
                s.energy_ok += 1;
            } else {
                eprintln!(
                    "op {}: arc energy {} J vs true {} J",
                    record.op, record.arc_energy_j, truth.true_arc_energy_j
                );
            }
        }
    }
    s
}

fn assert_score(name: &str, s: &Score) {
    eprintln!(
        "{name}: {} ops, timing within 2 periods on {} ({:.2} %), {} arcs, energy within 5 % on {} (worst {:.2} %)",
        s.ops,
        s.timing_ok,
        100.0 * s.timing_ok as f64 / s.ops as f64,
        s.arcs,
        s.energy_ok,
        100.0 * s.worst_energy
    );
    assert!(s.ops > 0);
    assert!(s.timing_ok as f64 >= 0.99 * s.ops as f64, "{name}: timing");
    assert!(s.energy_ok as f64 >= 0.99 * s.arcs as f64, "{name}: energy");
}

#[test]
fn exp1_rivets_mode2_timing_and_energy_match_truth() {
    let s = score(spec(21, Experiment::Exp1(exp1(20, 5, 5, 0))));
    assert!(s.arcs > 50);
    assert_score("rivet 12 A mode 2", &s);
}

#[test]
fn exp1_pivot_20a_mode1_timing_and_energy_match_truth() {
    let mut sp = spec(22, Experiment::Exp1(exp1(100, 1, 1, 0)));
    sp.contacts = ContactKind::Pivot;
    sp.campaign.supply = Supply::dc(120.0, 20.0);
    sp.campaign.stops = Stops::from_slice(&[0.5, 1.0, 2.0]).unwrap();
    assert_score("pivot 20 A mode 1", &score(sp));
}

#[test]
fn exp2_ac_timing_matches_truth() {
    let s = score(spec(23, Experiment::Exp2(exp2(300, 2, 50))));
    // a.c. energies are checked by the analysis' own tests; here the timing. (An a.c. make that parts
    // right at a voltage zero shows an open contact below the slice level with no current; the
    // analysis' current cross-reference has to carry those.)
    eprintln!(
        "a.c.: {} ops, timing within 2 periods on {} ({:.2} %)",
        s.ops,
        s.timing_ok,
        100.0 * s.timing_ok as f64 / s.ops as f64
    );
    assert!(s.timing_ok as f64 >= 0.99 * s.ops as f64, "a.c. timing");
}
