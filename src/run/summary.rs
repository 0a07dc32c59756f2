//! `summary.json`: what a run reports when it ends, made by the summary builder
//! ([`crate::tally::Tally`]) from the run's events.

use crate::campaign::Campaign;
use crate::rows;
use crate::tally::Stat;
use serde::{Deserialize, Serialize};
use station_core::record::{FaultRecord, RetryRecord, TimebaseRecord};
use std::collections::BTreeMap;

/// Means of one kind of operation in `summary.json`.
#[derive(Debug, Serialize)]
pub struct SideSummary {
    /// Total bounce time T, ms.
    pub total_bounce_ms: Stat,
    /// First bounce B1, ms.
    pub first_bounce_ms: Stat,
    /// Subsequent bounce T', ms.
    pub subsequent_bounce_ms: Stat,
    /// Number of bounces.
    pub bounces: Stat,
    /// Arc energy per operation, J.
    pub arc_energy_j: Stat,
    /// Minimum arc voltage, V.
    pub vmin_v: Stat,
    /// Measured closed current, A.
    pub current_a: Stat,
}

/// How far the firmware's measurement is from the rig's truth, in `summary.json`.
#[derive(Debug, Serialize)]
pub struct ErrorSummary {
    /// Operations compared (status ok, truth known).
    pub compared: u64,
    /// |measured - true| first bounce, ms.
    pub first_bounce_abs_error_ms: Stat,
    /// |measured - true| total bounce, ms.
    pub total_bounce_abs_error_ms: Stat,
    /// |measured - true| / true arc energy of electrical operations, percent.
    pub arc_energy_rel_error_pct: Stat,
}

/// A fault in `summary.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FaultSummary {
    /// Operation.
    pub op: u32,
    /// Cycle.
    pub cycle: u32,
    /// The named fault.
    pub fault: String,
    /// Virtual time, s.
    pub time_s: f64,
    /// Whether it stopped the campaign.
    pub stopped_campaign: bool,
    /// A retried call: `attempt/budget`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub retry: Option<String>,
}

/// One timebase change of the firmware's auto-ranging.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TimebaseSummary {
    /// The operation whose record ended before its make.
    pub op: u32,
    /// `mechanical` or `electrical`.
    pub kind: String,
    /// What that record showed.
    pub status: String,
    /// Sample period before, us.
    pub from_us: f64,
    /// Sample period from the next operation of this kind on, us.
    pub to_us: f64,
}

/// `status` in `summary.json` of a campaign that ran to its end (otherwise `stopped: <fault>`).
pub const STATUS_COMPLETED: &str = "completed";

/// The whole `summary.json`.
#[derive(Debug, Serialize)]
pub struct Summary {
    /// The campaign as run (after `--seed`).
    pub campaign: Campaign,
    /// `completed`, or `stopped: ` and the fault that stopped the campaign (as in faults.csv).
    pub status: String,
    /// What the firmware said about the fault that stopped the campaign.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop_detail: Option<String>,
    /// Make operations performed (recorded or not).
    pub operations: u64,
    /// Make operations planned.
    pub operations_planned: u64,
    /// Recorded operations, by kind.
    pub recorded: BTreeMap<String, u64>,
    /// Recorded operations, by status.
    pub by_status: BTreeMap<String, u64>,
    /// Experiment 1 cycles completed.
    pub cycles: u64,
    /// Means of the mechanical operations (status ok).
    pub mechanical: SideSummary,
    /// Means of the electrical operations (status ok).
    pub electrical: SideSummary,
    /// Per-cycle K = T_e - T_m, ms.
    pub k_ms: Stat,
    /// Per-cycle K1 = t(eb1) - t(mb1), ms.
    pub k1_ms: Stat,
    /// Per-cycle K' = T'_e - T'_m, ms.
    pub k_subsequent_ms: Stat,
    /// Contact resistance, mOhm.
    pub resistance_mohm: Stat,
    /// Arc energy of all recorded operations, J.
    pub arc_energy_total_j: f64,
    /// Measurement against truth.
    pub measurement_error: ErrorSummary,
    /// Faults the firmware reported (retried bus errors included).
    pub faults: Vec<FaultSummary>,
    /// Recorder calls the firmware retried after a transient bus error.
    pub bus_retries: u64,
    /// Timebase changes of the firmware's auto-ranging.
    pub timebase_changes: Vec<TimebaseSummary>,
    /// Virtual time the campaign took, s.
    pub simulated_time_s: f64,
    /// Wall-clock time of the run, s.
    pub wall_time_s: f64,
    /// Simulated seconds per wall second.
    pub speedup: f64,
    /// Files written.
    pub files: Vec<String>,
}

impl FaultSummary {
    /// A fault record, as its `faults.csv` row ([`rows::fault_row`]) says.
    pub fn of_fault(f: &FaultRecord) -> Self {
        let row = rows::fault_row(f);
        FaultSummary {
            op: f.op,
            cycle: f.cycle,
            fault: row.fault,
            time_s: f.time.since_epoch().as_secs_f64(),
            stopped_campaign: row.stopped_campaign,
            retry: None,
        }
    }

    /// A recorder call the firmware retried after a transient bus error: the campaign went on.
    pub fn of_retry(r: &RetryRecord) -> Self {
        let row = rows::retry_row(r);
        FaultSummary {
            op: r.op,
            cycle: r.cycle,
            fault: row.fault,
            time_s: r.time.since_epoch().as_secs_f64(),
            stopped_campaign: row.stopped_campaign,
            retry: Some(row.retry),
        }
    }
}

impl TimebaseSummary {
    /// The summary of a timebase record.
    pub fn of(t: &TimebaseRecord) -> Self {
        TimebaseSummary {
            op: t.op,
            kind: rows::kind_name(t.kind).to_string(),
            status: rows::status_name(t.status),
            from_us: t.from.as_nanos() as f64 * 1e-3,
            to_us: t.to.as_nanos() as f64 * 1e-3,
        }
    }
}
