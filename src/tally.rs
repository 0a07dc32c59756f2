//! The summary builder: the host's running account of a campaign, what `summary.json` and the
//! plots are made of, fed event by event ([`Tally::count`]) after the run has written the event's
//! rows; [`Tally::summary`] makes the `summary.json` of a run that has ended.
//!
//! A [`Tally`] is serde, so a checkpoint ([`crate::checkpoint`]) keeps it next to the simulation
//! and a resumed run goes on counting exactly where the interrupted one stood.
//!
//! # Contract
//! - Every event's rows are written to [`crate::output::Results`] before it is counted.
//! - The same events give the same tally, bit for bit, whether counted in one run or across a
//!   checkpoint and a resume.

use crate::aggregate::{self, OperationSeries};
use crate::campaign::CampaignFile;
use crate::life::ResistanceLife;
use crate::plots::CampaignPoints;
use crate::rows::{self, first_bounce_ms};
use crate::summary::{
    ErrorSummary, FaultSummary, SideSummary, Stat, Summary, TimebaseSummary, VerdictSummary,
    STATUS_COMPLETED,
};
use hal_sim::{OperationTruth, ProbeTruth};
use serde::{Deserialize, Serialize};
use station_core::fault::Fault;
use station_core::record::{Bound, CycleRecord, OpKind, OperationRecord, ResistanceRecord};
use station_sim::runner::{FinishStatus, SimEvent};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The most points the cycle plot (T'e against T'm, a scatter with no operation axis to bin along)
/// keeps: a longer campaign is thinned evenly (every 2nd, 4th, ... cycle), so memory and SVG size
/// stay bounded whatever the campaign's length. The plots against the operation number aggregate
/// instead ([`crate::aggregate`]).
pub const PLOT_POINTS: usize = crate::aggregate::RAW_POINTS;

/// A deterministic, evenly thinned series of at most `cap` points (every `stride`-th point pushed).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Thinned<T> {
    cap: usize,
    stride: u64,
    seen: u64,
    kept: Vec<T>,
}

impl<T> Thinned<T> {
    /// An empty series keeping at most `cap` (at least 2) points.
    pub fn new(cap: usize) -> Self {
        Thinned {
            cap: cap.max(2),
            stride: 1,
            seen: 0,
            kept: Vec::new(),
        }
    }

    /// Offers the next point.
    pub fn push(&mut self, p: T) {
        if self.seen.is_multiple_of(self.stride) {
            if self.kept.len() >= self.cap {
                // Keep every other point and take every other one from now on.
                let mut i = 0;
                self.kept.retain(|_| {
                    i += 1;
                    i % 2 == 1
                });
                self.stride *= 2;
                if self.seen.is_multiple_of(self.stride) {
                    self.kept.push(p);
                }
            } else {
                self.kept.push(p);
            }
        }
        self.seen += 1;
    }

    /// The points kept, in the order pushed.
    pub fn points(&self) -> &[T] {
        &self.kept
    }
}

/// Running means of one quantity.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
struct Mean {
    n: u64,
    sum: f64,
    min: f64,
    max: f64,
}

impl Mean {
    fn push(&mut self, v: f64) {
        if !v.is_finite() {
            return;
        }
        if self.n == 0 {
            self.min = v;
            self.max = v;
        }
        self.n += 1;
        self.sum += v;
        self.min = self.min.min(v);
        self.max = self.max.max(v);
    }
    fn mean(&self) -> Option<f64> {
        (self.n > 0).then(|| self.sum / self.n as f64)
    }
}

impl From<Mean> for Stat {
    fn from(m: Mean) -> Self {
        let r = |v: f64| (v * 1e6).round() / 1e6;
        Stat {
            n: m.n,
            mean: m.mean().map(r),
            min: (m.n > 0).then(|| r(m.min)),
            max: (m.n > 0).then(|| r(m.max)),
        }
    }
}

#[derive(Default, Serialize, Deserialize)]
struct SideStats {
    total_bounce_ms: Mean,
    first_bounce_ms: Mean,
    subsequent_bounce_ms: Mean,
    bounces: Mean,
    arc_energy_j: Mean,
    vmin_v: Mean,
    current_a: Mean,
}

impl SideStats {
    fn push(&mut self, r: &OperationRecord) {
        if !r.status.is_ok() {
            return;
        }
        self.total_bounce_ms.push(r.total_bounce.as_millis_f64());
        self.first_bounce_ms.push(first_bounce_ms(r));
        self.subsequent_bounce_ms
            .push(r.subsequent_bounce.as_millis_f64());
        self.bounces.push(r.bounces as f64);
        self.arc_energy_j.push(r.arc_energy_j as f64);
        if let Some(v) = r.vmin_v {
            self.vmin_v.push(v as f64);
        }
        self.current_a.push(r.current_a as f64);
    }
    fn summary(&self) -> SideSummary {
        SideSummary {
            total_bounce_ms: self.total_bounce_ms.into(),
            first_bounce_ms: self.first_bounce_ms.into(),
            subsequent_bounce_ms: self.subsequent_bounce_ms.into(),
            bounces: self.bounces.into(),
            arc_energy_j: self.arc_energy_j.into(),
            vmin_v: self.vmin_v.into(),
            current_a: self.current_a.into(),
        }
    }
}

/// The running account of one campaign (see the module docs).
#[derive(Serialize, Deserialize)]
pub struct Tally {
    mech: SideStats,
    elec: SideStats,
    k: Mean,
    k1: Mean,
    kp: Mean,
    res: Mean,
    e_b1: Mean,
    e_t: Mean,
    e_arc: Mean,
    recorded: BTreeMap<String, u64>,
    by_status: BTreeMap<String, u64>,
    arc_total: f64,
    cycles: u64,
    faults: Vec<FaultSummary>,
    timebase_changes: Vec<TimebaseSummary>,
    bus_retries: u64,
    stop_detail: Option<String>,
    status: String,
    /// The firmware's verdict (its record comes just before the end).
    #[serde(default)]
    verdict: Option<VerdictSummary>,
    op_points: OperationSeries,
    cycle_points: Thinned<(f64, f64)>,
    res_points: aggregate::Series,
    res_bounds: aggregate::Series,
    /// The first exact resistance measurement, mOhm.
    res_first: Option<f64>,
    /// The last resistance measurement: operation, mOhm.
    res_last: Option<(u32, f64)>,
    life: ResistanceLife,
    traces: Vec<(u32, PathBuf)>,
}

/// How a run ended, for its summary: what the event source and the wall clock say.
pub struct RunEnd {
    /// Make operations performed (recorded or not).
    pub operations: u64,
    /// Virtual time the campaign took, s.
    pub simulated_time_s: f64,
    /// Wall-clock time of the run, s.
    pub wall_time_s: f64,
}

impl Default for Tally {
    fn default() -> Self {
        Tally::new()
    }
}

impl Tally {
    /// Nothing counted yet.
    pub fn new() -> Self {
        Tally {
            mech: SideStats::default(),
            elec: SideStats::default(),
            k: Mean::default(),
            k1: Mean::default(),
            kp: Mean::default(),
            res: Mean::default(),
            e_b1: Mean::default(),
            e_t: Mean::default(),
            e_arc: Mean::default(),
            recorded: BTreeMap::new(),
            by_status: BTreeMap::new(),
            arc_total: 0.0,
            cycles: 0,
            faults: Vec::new(),
            timebase_changes: Vec::new(),
            bus_retries: 0,
            stop_detail: None,
            status: STATUS_COMPLETED.to_string(),
            verdict: None,
            op_points: OperationSeries::default(),
            cycle_points: Thinned::new(PLOT_POINTS),
            res_points: aggregate::Series::default(),
            res_bounds: aggregate::Series::default(),
            res_first: None,
            res_last: None,
            life: ResistanceLife::default(),
            traces: Vec::new(),
        }
    }

    /// Counts one event (its rows already written).
    pub fn count(&mut self, event: &SimEvent) {
        match event {
            SimEvent::Operation { record, truth, .. } => {
                self.count_operation(record);
                if let Some(t) = truth {
                    self.compare_with_truth(record, t);
                }
            }
            SimEvent::Cycle(c) => self.count_cycle(c),
            SimEvent::Resistance { record, truth } => self.count_resistance(record, truth),
            SimEvent::Range(c) => self.life.range_changed(c),
            SimEvent::Fault(f) => self.faults.push(FaultSummary::of_fault(f)),
            SimEvent::Verdict(v) => {
                let stop = self.faults.last().filter(|f| f.stopped_campaign);
                self.verdict = Some(VerdictSummary::of(v, stop));
            }
            SimEvent::Retry(r) => {
                self.bus_retries += 1;
                self.faults.push(FaultSummary::of_retry(r));
            }
            SimEvent::Timebase(t) => self.timebase_changes.push(TimebaseSummary::of(t)),
            SimEvent::Finished(FinishStatus::Completed) => {}
            SimEvent::Finished(FinishStatus::Stopped(fault)) => self.stopped(fault),
        }
    }

    /// Notes the files of a kept trace of operation `op` (its CSV at `csv`, and its plot).
    pub fn trace_written(&mut self, op: u32, csv: PathBuf) {
        self.traces.push((op, csv));
    }

    fn count_operation(&mut self, record: &OperationRecord) {
        *self
            .recorded
            .entry(rows::kind_name(record.kind).to_string())
            .or_default() += 1;
        *self
            .by_status
            .entry(rows::status_name(record.status))
            .or_default() += 1;
        self.arc_total += record.arc_energy_j as f64;
        match record.kind {
            OpKind::Mechanical => self.mech.push(record),
            _ => self.elec.push(record),
        }
        if record.status.is_ok() {
            let p = &mut self.op_points;
            let (total, first) = match record.kind {
                OpKind::Mechanical => (&mut p.total_mechanical, &mut p.first_mechanical),
                _ => (&mut p.total_electrical, &mut p.first_electrical),
            };
            let op = record.op as f64;
            total.push(op, record.total_bounce.as_millis_f64());
            first.push(op, first_bounce_ms(record));
        }
    }

    /// A resistance measurement: exact values go into the means and the plot's measured series,
    /// lower bounds into its bound series; both into the account of the contact's life.
    fn count_resistance(&mut self, r: &ResistanceRecord, truth: &Option<ProbeTruth>) {
        let value = r.resistance_mohm as f64;
        self.res_last = Some((r.op, value));
        match r.bound() {
            Bound::Exact => {
                self.res_first.get_or_insert(value);
                self.res.push(value);
                self.res_points.push(r.op as f64, value);
            }
            Bound::Lower => self.res_bounds.push(r.op as f64, value),
        }
        let true_ohm = truth.map(|t| {
            if t.closed {
                t.resistance_ohm
            } else {
                f64::INFINITY
            }
        });
        self.life.count(r, true_ohm);
    }

    /// The firmware's measurement against the rig's truth (operations with status ok).
    fn compare_with_truth(&mut self, record: &OperationRecord, t: &OperationTruth) {
        if !record.status.is_ok() {
            return;
        }
        self.e_b1
            .push((first_bounce_ms(record) - t.true_first_bounce_ms).abs());
        self.e_t
            .push((record.total_bounce.as_millis_f64() - t.true_total_bounce_ms).abs());
        if record.kind == OpKind::Electrical && t.true_arc_energy_j > 1e-6 {
            self.e_arc.push(
                100.0 * (record.arc_energy_j as f64 - t.true_arc_energy_j).abs()
                    / t.true_arc_energy_j,
            );
        }
    }

    fn count_cycle(&mut self, c: &CycleRecord) {
        self.cycles += 1;
        let ms = |ns: Option<i64>| ns.map(|v| v as f64 * 1e-6);
        for (mean, v) in [
            (&mut self.k, c.k_ns),
            (&mut self.k1, c.k1_ns),
            (&mut self.kp, c.k_sub_ns),
        ] {
            if let Some(v) = ms(v) {
                mean.push(v);
            }
        }
        if let (Some(m), Some(e)) = (c.mechanical, c.electrical) {
            self.cycle_points.push((
                m.subsequent_bounce.as_millis_f64(),
                e.subsequent_bounce.as_millis_f64(),
            ));
        }
    }

    /// The firmware stopped the campaign with `fault`: its name as faults.csv writes it, the
    /// firmware's words beside it.
    fn stopped(&mut self, fault: &Fault) {
        self.status = format!("stopped: {}", fault.code());
        self.stop_detail = Some(fault.to_string());
    }

    /// The series of the plots of `campaign`'s run, with its resistance limit, initial band and
    /// end of life.
    pub fn plot_points(&self, campaign: &CampaignFile) -> CampaignPoints<'_> {
        let absolute = campaign.limits.get("resistance_mohm").map(|l| l.max);
        let initial = self.initial_resistance_mohm();
        let rise = campaign
            .limits
            .get("resistance_rise_mohm")
            .zip(initial)
            .map(|(l, first)| first + l.max);
        let limit = match (absolute, rise) {
            (Some(a), Some(r)) => Some(a.min(r)),
            (a, r) => a.or(r),
        };
        let failure = self
            .verdict
            .as_ref()
            .and_then(|v| v.end_of_life.as_ref())
            .filter(|e| e.limit.starts_with("resistance"))
            .and_then(|e| {
                self.res_last
                    .filter(|(op, _)| *op == e.op)
                    .map(|(op, v)| (op as f64, v))
            });
        CampaignPoints {
            operations: &self.op_points,
            cycles: self.cycle_points.points(),
            resistance: &self.res_points,
            resistance_bounds: &self.res_bounds,
            resistance_limit_mohm: limit,
            resistance_failure: failure,
            initial_band_mohm: self.life.band(),
            band_exit: self
                .life
                .band_exit()
                .map(|e| (e.op as f64, e.resistance_mohm)),
        }
    }

    /// The campaign's first exact resistance measurement, mOhm (what a rise limit adds to).
    fn initial_resistance_mohm(&self) -> Option<f64> {
        self.res_first
    }

    /// The files of the kept traces: each one's CSV and plot, in operation order as kept.
    pub fn trace_files(&self) -> Vec<String> {
        let mut files = Vec::new();
        for (op, p) in &self.traces {
            files.push(
                p.file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
            );
            files.push(format!("trace_{op}.svg"));
        }
        files
    }

    /// The `summary.json` of `campaign`'s run that ended as `end`, having written `files`.
    pub fn summary(&self, campaign: &CampaignFile, end: &RunEnd, files: Vec<String>) -> Summary {
        Summary {
            campaign: campaign.clone(),
            status: self.status.clone(),
            stop_detail: self.stop_detail.clone(),
            verdict: self.verdict.clone().map(|mut v| {
                if campaign.limits.is_empty() && v.verdict == "pass" {
                    v.reason = "completed; the campaign sets no [limits]".into();
                }
                v
            }),
            operations: end.operations,
            operations_planned: campaign.total_operations(),
            recorded: self.recorded.clone(),
            by_status: self.by_status.clone(),
            cycles: self.cycles,
            mechanical: self.mech.summary(),
            electrical: self.elec.summary(),
            k_ms: self.k.into(),
            k1_ms: self.k1.into(),
            k_subsequent_ms: self.kp.into(),
            resistance_mohm: self.res.into(),
            resistance: (!self.life.is_empty()).then(|| self.life.summary()),
            arc_energy_total_j: (self.arc_total * 1e6).round() / 1e6,
            measurement_error: ErrorSummary {
                compared: self.e_t.n,
                first_bounce_abs_error_ms: self.e_b1.into(),
                total_bounce_abs_error_ms: self.e_t.into(),
                arc_energy_rel_error_pct: self.e_arc.into(),
            },
            faults: self.faults.clone(),
            bus_retries: self.bus_retries,
            timebase_changes: self.timebase_changes.clone(),
            simulated_time_s: end.simulated_time_s,
            wall_time_s: end.wall_time_s,
            speedup: if end.wall_time_s > 0.0 {
                end.simulated_time_s / end.wall_time_s
            } else {
                0.0
            },
            files,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_an_even_bounded_subset_in_order() {
        let mut t = Thinned::new(100);
        for i in 0..10_000u32 {
            t.push(i);
        }
        let p = t.points();
        assert!(p.len() <= 100 && p.len() >= 50, "{}", p.len());
        assert_eq!(p[0], 0);
        let step = p[1] - p[0];
        assert!(step.is_power_of_two());
        assert!(p.windows(2).all(|w| w[1] - w[0] == step), "evenly spaced");
        let mut short = Thinned::new(100);
        (0..10u32).for_each(|i| short.push(i));
        assert_eq!(short.points(), &(0..10).collect::<Vec<_>>()[..]);
    }
}
