//! From the firmware's records (and the rig's truth) to the rows of the result files.
//!
//! # Contract
//! - An interval the operation did not have (I2 of a make with one bounce) is an empty field, never 0.
//! - Times are milliseconds, energies joules, resistances milliohms, as the column names say.

use crate::output::{ms, CycleRow, FaultRow, Fixed, OperationRow, ResistanceRow, TruthRow};
use hal_sim::OperationTruth;
use station_core::limits::Violations;
use station_core::record::{
    Bound, CycleRecord, FaultRecord, OpKind, OpStatus, OperationRecord, ResistanceRecord,
    RetryRecord, SupplyKind,
};
use station_core::time::Duration;

fn d_ms(d: Duration) -> f64 {
    d.as_millis_f64()
}

/// The name of an operation kind in the CSV files.
pub fn kind_name(k: OpKind) -> &'static str {
    match k {
        OpKind::Mechanical => "mechanical",
        OpKind::Electrical => "electrical",
        OpKind::Unknown(_) => "unknown",
    }
}

/// The name of a supply in the CSV files.
pub fn supply_name(s: SupplyKind) -> &'static str {
    match s {
        SupplyKind::Signal => "signal",
        SupplyKind::Dc => "dc",
        SupplyKind::Ac => "ac",
    }
}

/// The name of a per-operation status in the CSV files (`ok`, `no_impact`, ...).
pub fn status_name(s: OpStatus) -> String {
    match s {
        OpStatus::Ok => "ok".into(),
        OpStatus::NoImpact => "no_impact".into(),
        OpStatus::StillBouncing => "still_bouncing".into(),
        OpStatus::ZeroTrace => "zero_trace".into(),
        OpStatus::ArcBeyondRecord => "arc_beyond_record".into(),
        OpStatus::Unknown(c) => format!("unknown_{c}"),
    }
}

/// The first bounce B1 of a record in ms (0 for a make without bounce, as the thesis' means count it).
pub fn first_bounce_ms(r: &OperationRecord) -> f64 {
    if r.bounces > 0 {
        r.intervals[1].as_millis_f64()
    } else {
        0.0
    }
}

/// The `operations.csv` row of a record; `stop_mm` is the rig's stop setting at its make.
pub fn operation_row(r: &OperationRecord, stop_mm: f64) -> OperationRow {
    let n = r.bounces as usize;
    // Slot 2k is I(k+1), slot 2k+1 is B(k+1); both exist when the make had at least k+1 bounces.
    let slot = |i: usize| -> Fixed<4> {
        if i / 2 < n {
            ms(d_ms(r.intervals[i]))
        } else {
            Fixed(None)
        }
    };
    let ok = r.status.is_ok();
    let when_ok = |v: f64| if ok { ms(v) } else { Fixed(None) };
    OperationRow {
        op: r.op,
        cycle: r.cycle,
        kind: kind_name(r.kind),
        supply: supply_name(r.supply),
        current_a: Fixed(Some(r.current_a as f64)),
        stop_mm: Fixed(Some(stop_mm)),
        force_n: Fixed(Some(r.force_n as f64)),
        bounces: r.bounces as u32,
        i1_ms: slot(0),
        b1_ms: slot(1),
        i2_ms: slot(2),
        b2_ms: slot(3),
        i3_ms: slot(4),
        b3_ms: slot(5),
        total_bounce_ms: when_ok(d_ms(r.total_bounce)),
        subsequent_bounce_ms: when_ok(d_ms(r.subsequent_bounce)),
        duration_ms: when_ok(d_ms(r.duration)),
        arc_energy_j: Fixed(Some(r.arc_energy_j as f64)),
        vmin_v: Fixed(r.vmin_v.map(|v| v as f64)),
        status: status_name(r.status),
        sample_period_us: Fixed(Some(r.sample_period.as_nanos() as f64 * 1e-3)),
        verdict: verdict_name(r.violations),
        violations: violation_names(r.violations),
    }
}

/// A record's `verdict` column: `pass`, or `fail` when it exceeded a limit.
pub fn verdict_name(v: Violations) -> &'static str {
    if v.is_empty() {
        "pass"
    } else {
        "fail"
    }
}

/// A record's `violations` column: the limits it exceeded by their `[limits]` keys, `;`-separated.
pub fn violation_names(v: Violations) -> String {
    v.iter().map(|k| k.name()).collect::<Vec<_>>().join(";")
}

/// The `truth.csv` row of an operation.
pub fn truth_row(op: u32, t: &OperationTruth) -> TruthRow {
    TruthRow {
        op,
        impact_velocity_m_s: Fixed(Some(t.impact_velocity_m_s)),
        true_bounces: t.bounces as u32,
        true_first_bounce_ms: ms(t.true_first_bounce_ms),
        true_total_bounce_ms: ms(t.true_total_bounce_ms),
        true_arc_energy_j: Fixed(Some(t.true_arc_energy_j)),
        true_resistance_mohm: Fixed(Some(t.settled_resistance_ohm * 1e3)),
    }
}

fn ns_ms(ns: Option<i64>) -> Fixed<4> {
    Fixed(ns.map(|v| v as f64 * 1e-6))
}

/// The `cycles.csv` row of a cycle record; `stop_mm` is the stop setting of its cycle (the
/// campaign's [`station_core::spec::CampaignSpec::stop_at_cycle`]).
pub fn cycle_row(c: &CycleRecord, stop_mm: f64) -> CycleRow {
    let m = c.mechanical.as_ref();
    let e = c.electrical.as_ref();
    let f = |v: Option<Duration>| Fixed(v.map(d_ms));
    CycleRow {
        cycle: c.cycle,
        stop_mm: Fixed(Some(stop_mm)),
        t_m_ms: f(m.map(|s| s.total_bounce)),
        t_e_ms: f(e.map(|s| s.total_bounce)),
        mb1_ms: f(m.map(|s| s.first_bounce)),
        eb1_ms: f(e.map(|s| s.first_bounce)),
        tp_m_ms: f(m.map(|s| s.subsequent_bounce)),
        tp_e_ms: f(e.map(|s| s.subsequent_bounce)),
        k_ms: ns_ms(c.k_ns),
        k1_ms: ns_ms(c.k1_ns),
        kp_ms: ns_ms(c.k_sub_ns),
    }
}

/// The `resistance.csv` row of a measurement.
pub fn resistance_row(r: &ResistanceRecord) -> ResistanceRow {
    ResistanceRow {
        op: r.op,
        cycle: r.cycle,
        volt_drop_mv: Fixed(Some(r.volt_drop_mv as f64)),
        current_a: Fixed(Some(r.current_a as f64)),
        resistance_mohm: Fixed(Some(r.resistance_mohm as f64)),
        verdict: verdict_name(r.violations),
        violations: violation_names(r.violations),
        bound: match r.bound() {
            Bound::Exact => "exact",
            Bound::Lower => "lower",
        },
        status: r.status.name(),
        range_mv: Fixed((r.range_mv > 0.0).then_some(r.range_mv as f64)),
        resolution_mohm: Fixed(Some(r.resolution_mohm() as f64)),
    }
}

/// The `faults.csv` row of a fault record. The firmware writes a fault record only as it stops
/// the campaign (every `station_core::fault::Fault` stops it, docs of `station_core::fault`); what it
/// goes on after is a retry record ([`retry_row`]) or an operation's status, never a fault record.
pub fn fault_row(f: &FaultRecord) -> FaultRow {
    FaultRow {
        op: f.op,
        cycle: f.cycle,
        time_s: Fixed(Some(f.time.since_epoch().as_secs_f64())),
        fault: f.fault.to_string(),
        stopped_campaign: true,
        retry: String::new(),
    }
}

/// The `faults.csv` row of a recorder call the firmware retried: the campaign went on.
pub fn retry_row(r: &RetryRecord) -> FaultRow {
    FaultRow {
        op: r.op,
        cycle: r.cycle,
        time_s: Fixed(Some(r.time.since_epoch().as_secs_f64())),
        fault: r.fault.to_string(),
        stopped_campaign: false,
        retry: format!("{}/{}", r.attempt, r.budget),
    }
}
