//! The live view's state: what the page shows, built from [`Update`]s and rendered as one JSON
//! snapshot ([`LiveState::snapshot`]).
//!
//! ```
//! use contact_station::live::{state::LiveState, Update};
//! # let campaign = contact_station::campaign::CampaignFile::parse(
//! #     contact_station::campaign::DEFAULT_CAMPAIGN, "default").unwrap();
//! let mut s = LiveState::new(&campaign, true);
//! s.apply(Update::Operation { op: 1, cycle: 1, electrical: false, total_ms: Some(1.5),
//!     subsequent_ms: Some(0.5) });
//! assert_eq!(s.snapshot(0)["progress"]["ops_done"], 1);
//! ```
//!
//! # Contract
//! - Memory stays bounded whatever the run's length: each plotted series keeps at most
//!   [`SERIES_POINTS`] points, thinned evenly over the whole run ([`Thinned`]); the fault list
//!   keeps the last [`FAULTS_KEPT`] (with the total counted); one trace is kept, the latest.
//! - The time left is the wall time so far times the operations left over the operations done
//!   since the run (or its resume) began.

use super::Update;
use crate::campaign::CampaignFile;
use crate::run::{RunProgress, Thinned};
use serde_json::{json, Value};
use std::collections::VecDeque;
use std::time::Instant;

/// The most points of each plotted series.
pub const SERIES_POINTS: usize = 1000;

/// Faults and retries listed (the latest ones).
pub const FAULTS_KEPT: usize = 200;

/// A status file older than this is no longer being written (`station serve`): its clocks stop.
pub const STATUS_QUIET_S: f64 = 5.0;

/// What the page shows (see the module docs).
pub struct LiveState {
    campaign: Value,
    name: String,
    experiment: String,
    cycles_total: u64,
    ops_total: u64,
    can_stop: bool,
    started: Instant,
    progress: Option<RunProgress>,
    /// Operations done when the run (or its resume) began.
    ops_start: u64,
    /// The wall time of another process's run, s, when it was learned, and whether its clock
    /// still runs (its status file is being written).
    wall: Option<(f64, Instant, bool)>,
    /// How long that run's status file had not been written, s, when it was learned.
    quiet: Option<(f64, Instant)>,
    last_op: u32,
    last_cycle: u32,
    mech: Thinned<[f64; 3]>,
    elec: Thinned<[f64; 3]>,
    cycles: Thinned<[f64; 3]>,
    resistance: Thinned<[f64; 3]>,
    res_first: Option<f64>,
    res_abs_limit: Option<f64>,
    res_rise_limit: Option<f64>,
    faults: VecDeque<Value>,
    faults_total: u64,
    retries: u64,
    trace: Option<Value>,
    verdict: Option<Value>,
    summary: Option<Value>,
    files: Vec<String>,
}

impl LiveState {
    /// The state of a run of `campaign` before anything has happened; `can_stop`: whether this
    /// process runs it (and `POST /stop` stops it).
    pub fn new(campaign: &CampaignFile, can_stop: bool) -> Self {
        let limit = |key: &str| campaign.limits.get(key).map(|l| l.max);
        LiveState {
            campaign: serde_json::to_value(campaign).unwrap_or(Value::Null),
            name: campaign.name.clone(),
            experiment: match campaign.experiment() {
                crate::campaign::ExperimentKind::Exp1 => "exp1".into(),
                crate::campaign::ExperimentKind::Exp2 => "exp2".into(),
            },
            cycles_total: u64::from(campaign.sequence.cycles),
            ops_total: campaign.total_operations(),
            can_stop,
            started: Instant::now(),
            progress: None,
            ops_start: 0,
            wall: None,
            quiet: None,
            last_op: 0,
            last_cycle: 0,
            mech: Thinned::new(SERIES_POINTS),
            elec: Thinned::new(SERIES_POINTS),
            cycles: Thinned::new(SERIES_POINTS),
            resistance: Thinned::new(SERIES_POINTS),
            res_first: None,
            res_abs_limit: limit("resistance_mohm"),
            res_rise_limit: limit("resistance_rise_mohm"),
            faults: VecDeque::new(),
            faults_total: 0,
            retries: 0,
            trace: None,
            verdict: None,
            summary: None,
            files: Vec::new(),
        }
    }

    /// Takes in one update.
    pub fn apply(&mut self, update: Update) {
        match update {
            Update::Operation {
                op,
                cycle,
                electrical,
                total_ms,
                subsequent_ms,
            } => {
                self.last_op = self.last_op.max(op);
                self.last_cycle = self.last_cycle.max(cycle);
                if let (Some(t), Some(s)) = (total_ms, subsequent_ms) {
                    let side = if electrical {
                        &mut self.elec
                    } else {
                        &mut self.mech
                    };
                    side.push([f64::from(op), r4(t), r4(s)]);
                }
            }
            Update::Cycle {
                cycle,
                tp_m_ms,
                tp_e_ms,
            } => {
                if let (Some(m), Some(e)) = (tp_m_ms, tp_e_ms) {
                    self.cycles.push([r4(m), r4(e), f64::from(cycle)]);
                }
            }
            Update::Resistance {
                op, mohm, lower, ..
            } => {
                self.last_op = self.last_op.max(op);
                if let Some(r) = mohm {
                    if !lower && self.res_first.is_none() {
                        self.res_first = Some(r);
                    }
                    self.resistance
                        .push([f64::from(op), r4(r), if lower { 1.0 } else { 0.0 }]);
                }
            }
            Update::Fault {
                op,
                cycle,
                time_s,
                fault,
                stopped,
                retry,
            } => self.fault(json!({"op": op, "cycle": cycle, "time_s": time_s,
                "fault": fault, "stopped": stopped, "retry": retry})),
            Update::Trace {
                op,
                kept,
                t_ms,
                volts,
                amps,
            } => {
                self.trace = Some(json!({"op": op, "kept": kept, "t_ms": t_ms, "volts": volts,
                    "amps": amps}))
            }
            Update::Progress(p) => self.progress = Some(p),
            Update::Status { status, age_s } => self.status(status, age_s),
            Update::Earlier { ops_done, .. } => self.ops_start = ops_done,
            Update::Verdict(v) => self.verdict = Some(v),
            Update::Finished(s) => {
                if let Some(v) = s.get("verdict").filter(|v| !v.is_null()) {
                    self.verdict = Some(v.clone());
                }
                self.summary = Some(s);
            }
        }
    }

    /// Takes in another process's status file, written `age_s` ago.
    fn status(&mut self, status: crate::run::status::Status, age_s: f64) {
        self.progress = Some(RunProgress {
            ops_done: status.ops_done,
            ops_total: status.ops_total,
            simulated_s: status.simulated_s,
        });
        self.ops_start = status.ops_start;
        let writing = age_s <= STATUS_QUIET_S;
        let wall_s = status.wall_s + if writing { age_s } else { 0.0 };
        self.wall = Some((wall_s, Instant::now(), writing));
        self.quiet = (!writing).then(|| (age_s, Instant::now()));
    }

    fn fault(&mut self, row: Value) {
        if row["retry"].as_str().is_some_and(|r| !r.is_empty()) {
            self.retries += 1;
        }
        self.faults_total += 1;
        if self.faults.len() == FAULTS_KEPT {
            self.faults.pop_front();
        }
        self.faults.push_back(row);
    }

    /// Notes the result files there are now (the page links them).
    pub fn set_files(&mut self, files: Vec<String>) {
        self.files = files;
    }

    /// Whether the run has ended (its summary is in).
    pub fn finished(&self) -> bool {
        self.summary.is_some()
    }

    /// The resistance limit line: the lower of the absolute limit and the first exact
    /// measurement plus the allowed rise.
    fn resistance_limit(&self) -> Option<f64> {
        let rise = self.res_rise_limit.zip(self.res_first).map(|(l, f)| f + l);
        match (self.res_abs_limit, rise) {
            (Some(a), Some(r)) => Some(a.min(r)),
            (a, r) => a.or(r),
        }
    }

    /// The run's wall time now, s, and whether its clock runs.
    fn wall_s(&self) -> (f64, bool) {
        if let Some(w) = self
            .summary
            .as_ref()
            .and_then(|s| s["wall_time_s"].as_f64())
        {
            return (w, false);
        }
        match self.wall {
            Some((w, at, true)) => (w + at.elapsed().as_secs_f64(), true),
            Some((w, _, false)) => (w, false),
            None => (self.started.elapsed().as_secs_f64(), true),
        }
    }

    /// The snapshot the page renders; `dropped`: updates the channel dropped so far.
    pub fn snapshot(&self, dropped: u64) -> Value {
        let (wall_s, ticking) = self.wall_s();
        let p = self.progress.unwrap_or(RunProgress {
            ops_done: u64::from(self.last_op),
            ops_total: self.ops_total,
            simulated_s: 0.0,
        });
        let ops_done = match &self.summary {
            Some(s) => s["operations"].as_u64().unwrap_or(p.ops_done),
            None => p.ops_done.max(u64::from(self.last_op)),
        };
        let simulated_s = self
            .summary
            .as_ref()
            .and_then(|s| s["simulated_time_s"].as_f64())
            .unwrap_or(p.simulated_s);
        let since = ops_done.saturating_sub(self.ops_start);
        let eta_s = (ticking && since > 0 && self.progress.is_some())
            .then(|| wall_s * (p.ops_total.saturating_sub(ops_done)) as f64 / since as f64);
        let status = match &self.summary {
            Some(s) => s["status"].clone(),
            None => json!("running"),
        };
        json!({
            "name": self.name,
            "experiment": self.experiment,
            "campaign": self.campaign,
            "status": status,
            "finished": self.finished(),
            "can_stop": self.can_stop && !self.finished(),
            "progress": {
                "ops_done": ops_done,
                "ops_total": p.ops_total,
                "cycle": self.last_cycle,
                "cycles_total": self.cycles_total,
                "simulated_s": simulated_s,
                "wall_s": wall_s,
                "eta_s": eta_s,
                "timed": self.progress.is_some() || self.summary.is_some(),
                "quiet": self.summary.is_none() && !ticking,
                "quiet_s": self.quiet.map(|(age, at)| age + at.elapsed().as_secs_f64()),
            },
            "bounce": {"mechanical": self.mech.points(), "electrical": self.elec.points()},
            "cycles": self.cycles.points(),
            "resistance": {
                "points": self.resistance.points(),
                "limit_mohm": self.resistance_limit(),
                "end_of_life": self.verdict.as_ref().map(|v| v["end_of_life"].clone()),
            },
            "trace": self.trace,
            "faults": self.faults,
            "faults_total": self.faults_total,
            "retries": self.retries,
            "verdict": self.verdict,
            "summary": self.summary,
            "files": self.files,
            "dropped": dropped,
        })
    }
}

/// `x` to 4 decimals, as the CSVs print it (a shorter snapshot).
fn r4(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}
