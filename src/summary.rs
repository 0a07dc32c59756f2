//! `summary.json`: what a run reports when it ends, made by the summary builder
//! ([`crate::tally::Tally`]) from the run's events.

use crate::campaign::CampaignFile;
use crate::rows;
use serde::{Deserialize, Serialize};
use station_core::limits::{Verdict, Violation};
use station_core::record::{FaultCode, FaultRecord, RetryRecord, TimebaseRecord, VerdictRecord};
use std::collections::BTreeMap;

/// Mean, minimum, maximum and count of one quantity in `summary.json`.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Stat {
    /// Values averaged.
    pub n: u64,
    /// Mean.
    pub mean: Option<f64>,
    /// Minimum.
    pub min: Option<f64>,
    /// Maximum.
    pub max: Option<f64>,
}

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

/// Where a record failed a limit, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailurePoint {
    /// The record's operation.
    pub op: u32,
    /// Its cycle.
    pub cycle: u32,
    /// The limit (its `[limits]` key), or `weld`.
    pub limit: String,
}

impl FailurePoint {
    fn of(v: &Violation) -> Self {
        FailurePoint {
            op: v.op,
            cycle: v.cycle,
            limit: v.limit.name().to_string(),
        }
    }
}

/// The firmware's verdict on the campaign, in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VerdictSummary {
    /// `pass`, `fail` or `incomplete`.
    pub verdict: String,
    /// Why, in words.
    pub reason: String,
    /// The first record that exceeded any limit.
    pub first_failure: Option<FailurePoint>,
    /// Where the switch failed: the record at which a stop limit was reached (or, for welded
    /// contacts, the last operation done, limit `weld`).
    pub end_of_life: Option<FailurePoint>,
    /// Operations to end of life: the operation number of `end_of_life` (a failed verdict only).
    pub operations_to_end_of_life: Option<u32>,
    /// Records (operations and resistance measurements) that exceeded at least one limit.
    pub records_failing_limits: u32,
}

/// `verdict` in `summary.json` of a failed campaign.
pub const VERDICT_FAIL: &str = "fail";

impl VerdictSummary {
    /// The summary of the firmware's verdict record; `stop` is the fault record that stopped the
    /// campaign (where a weld struck).
    pub fn of(v: &VerdictRecord, stop: Option<&FaultSummary>) -> Self {
        let end_of_life = match (v.verdict, v.end_of_life, v.fault, stop) {
            (Verdict::Fail, Some(e), _, _) => Some(FailurePoint::of(&e)),
            (Verdict::Fail, None, Some(FaultCode::Weld), Some(f)) => Some(FailurePoint {
                op: f.op,
                cycle: f.cycle,
                limit: "weld".into(),
            }),
            _ => None,
        };
        let reason = match (v.verdict, &end_of_life) {
            (Verdict::Fail, Some(e)) if e.limit == "weld" => {
                format!("the contacts welded at operation {}", e.op)
            }
            (Verdict::Fail, Some(e)) => format!(
                "the {} limit was reached at operation {} (cycle {})",
                e.limit, e.op, e.cycle
            ),
            (Verdict::Pass, _) if v.records_violating > 0 => format!(
                "completed; {} records exceeded a flag-only limit",
                v.records_violating
            ),
            (Verdict::Pass, _) => "completed within its limits".into(),
            (_, _) => match v.fault {
                Some(f) => format!("stopped before the end: {f}"),
                None => "stopped before the end".into(),
            },
        };
        VerdictSummary {
            verdict: v.verdict.name().to_string(),
            reason,
            first_failure: v.first_violation.as_ref().map(FailurePoint::of),
            operations_to_end_of_life: end_of_life.as_ref().map(|e| e.op),
            end_of_life,
            records_failing_limits: v.records_violating,
        }
    }
}

/// `status` in `summary.json` of a campaign that ran to its end (otherwise `stopped: <fault>`).
pub const STATUS_COMPLETED: &str = "completed";

/// The whole `summary.json`.
#[derive(Debug, Serialize)]
pub struct Summary {
    /// The campaign as run (after `--seed`).
    pub campaign: CampaignFile,
    /// `completed`, or `stopped: ` and the fault that stopped the campaign (as in faults.csv).
    pub status: String,
    /// What the firmware said about the fault that stopped the campaign.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop_detail: Option<String>,
    /// The firmware's verdict against the campaign's `[limits]` (`None` only when no verdict
    /// record arrived: the record sink failed).
    pub verdict: Option<VerdictSummary>,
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
    /// Contact resistance, mOhm (exact measurements).
    pub resistance_mohm: Stat,
    /// The resistance over the contact's life (Experiment 2): statuses, the firmware's range
    /// changes, error against the truth, the initial band and where the resistance left it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub resistance: Option<crate::life::LifeSummary>,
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
