//! The host's running account of a campaign: what `summary.json` and the plots are made of,
//! taken event by event as the rows are written ([`Tally::event`]).
//!
//! A [`Tally`] is serde, so a checkpoint ([`crate::checkpoint`]) keeps it next to the simulation
//! and a resumed run goes on counting exactly where the interrupted one stood.
//!
//! # Contract
//! - Every event's rows are written to [`Results`] before it is counted.
//! - The same events give the same tally, bit for bit, whether counted in one run or across a
//!   checkpoint and a resume.

use crate::output::Results;
use crate::plots::{stacked_plot, Mark, Series};
use crate::rows;
use crate::run::{
    ErrorSummary, FaultSummary, RunError, RunOptions, SideSummary, TimebaseSummary,
    STATUS_COMPLETED,
};
use hal_sim::runner::{FinishStatus, SimEvent, Trace};
use serde::{Deserialize, Serialize};
use station_core::record::{OpKind, OperationRecord};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The most points one plot keeps: a longer campaign is thinned evenly (every 2nd, 4th, ... point),
/// so memory and SVG size stay bounded whatever the campaign's length.
pub const PLOT_POINTS: usize = 20_000;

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

/// The first bounce B1 of a record in ms (0 for a make without bounce, as the thesis' means count it).
fn first_bounce_ms(r: &OperationRecord) -> f64 {
    if r.bounces > 0 {
        r.intervals[1].as_millis_f64()
    } else {
        0.0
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
    pub(crate) recorded: BTreeMap<String, u64>,
    pub(crate) by_status: BTreeMap<String, u64>,
    arc_total: f64,
    pub(crate) cycles: u64,
    pub(crate) faults: Vec<FaultSummary>,
    pub(crate) timebase_changes: Vec<TimebaseSummary>,
    pub(crate) bus_retries: u64,
    pub(crate) stop_detail: Option<String>,
    pub(crate) status: String,
    pub(crate) op_points: Thinned<(OpKind, f64, f64, f64)>,
    pub(crate) cycle_points: Thinned<(f64, f64)>,
    pub(crate) res_points: Thinned<(f64, f64)>,
    pub(crate) traces: Vec<(u32, PathBuf)>,
    cycle_stop: f64,
}

/// The means `summary.json` reports, out of a [`Tally`].
pub(crate) struct Means {
    pub(crate) mechanical: SideSummary,
    pub(crate) electrical: SideSummary,
    pub(crate) k_ms: Stat,
    pub(crate) k1_ms: Stat,
    pub(crate) k_subsequent_ms: Stat,
    pub(crate) resistance_mohm: Stat,
    pub(crate) arc_energy_total_j: f64,
    pub(crate) measurement_error: ErrorSummary,
}

impl Tally {
    /// Nothing counted yet; `first_stop_mm` is the campaign's first stop setting.
    pub fn new(first_stop_mm: f64) -> Self {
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
            op_points: Thinned::new(PLOT_POINTS),
            cycle_points: Thinned::new(PLOT_POINTS),
            res_points: Thinned::new(PLOT_POINTS),
            traces: Vec::new(),
            cycle_stop: first_stop_mm,
        }
    }

    /// The means so far.
    pub(crate) fn means(&self) -> Means {
        Means {
            mechanical: self.mech.summary(),
            electrical: self.elec.summary(),
            k_ms: self.k.into(),
            k1_ms: self.k1.into(),
            k_subsequent_ms: self.kp.into(),
            resistance_mohm: self.res.into(),
            arc_energy_total_j: (self.arc_total * 1e6).round() / 1e6,
            measurement_error: ErrorSummary {
                compared: self.e_t.n,
                first_bounce_abs_error_ms: self.e_b1.into(),
                total_bounce_abs_error_ms: self.e_t.into(),
                arc_energy_rel_error_pct: self.e_arc.into(),
            },
        }
    }

    /// Writes `event`'s rows and counts it.
    pub fn event(
        &mut self,
        event: SimEvent,
        results: &mut Results,
        opts: &RunOptions,
        bar: Option<&indicatif::ProgressBar>,
    ) -> Result<(), RunError> {
        match event {
            SimEvent::Operation {
                record,
                truth,
                stop_mm,
                trace,
            } => {
                self.cycle_stop = stop_mm;
                let row = rows::operation_row(&record, stop_mm);
                let truth_row = truth.as_ref().map(|t| rows::truth_row(record.op, t));
                results.operation(&row, truth_row.as_ref())?;
                *self
                    .recorded
                    .entry(rows::kind_name(record.kind).to_string())
                    .or_default() += 1;
                *self.by_status.entry(row.status.clone()).or_default() += 1;
                self.arc_total += record.arc_energy_j as f64;
                match record.kind {
                    OpKind::Mechanical => self.mech.push(&record),
                    _ => self.elec.push(&record),
                }
                if record.status.is_ok() {
                    let b1 = first_bounce_ms(&record);
                    self.op_points.push((
                        record.kind,
                        record.op as f64,
                        record.total_bounce.as_millis_f64(),
                        b1,
                    ));
                    if let Some(t) = &truth {
                        self.e_b1.push((b1 - t.true_first_bounce_ms).abs());
                        self.e_t.push(
                            (record.total_bounce.as_millis_f64() - t.true_total_bounce_ms).abs(),
                        );
                        if record.kind == OpKind::Electrical && t.true_arc_energy_j > 1e-6 {
                            self.e_arc.push(
                                100.0 * (record.arc_energy_j as f64 - t.true_arc_energy_j).abs()
                                    / t.true_arc_energy_j,
                            );
                        }
                    }
                }
                if let Some(tr) = trace {
                    self.trace(&record, &tr, results, opts)?;
                }
                if opts.table {
                    let b1 = first_bounce_ms(&record);
                    crate::outln!(
                        "{:>6} {:>5} {:<10} {:>3} {:>8.3} {:>8.3} {:>8.3} {:>9.4} {:>6}  {}",
                        record.op,
                        record.cycle,
                        rows::kind_name(record.kind),
                        record.bounces,
                        b1,
                        record.total_bounce.as_millis_f64(),
                        record.subsequent_bounce.as_millis_f64(),
                        record.arc_energy_j,
                        record.vmin_v.map_or("-".to_string(), |v| format!("{v:.2}")),
                        row.status
                    );
                }
            }
            SimEvent::Cycle(c) => {
                self.cycles += 1;
                let row = rows::cycle_row(&c, self.cycle_stop);
                results.cycle(&row)?;
                let f = |ns: Option<i64>| ns.map(|v| v as f64 * 1e-6);
                if let Some(v) = f(c.k_ns) {
                    self.k.push(v);
                }
                if let Some(v) = f(c.k1_ns) {
                    self.k1.push(v);
                }
                if let Some(v) = f(c.k_sub_ns) {
                    self.kp.push(v);
                }
                if let (Some(m), Some(e)) = (c.mechanical, c.electrical) {
                    self.cycle_points.push((
                        m.subsequent_bounce.as_millis_f64(),
                        e.subsequent_bounce.as_millis_f64(),
                    ));
                }
            }
            SimEvent::Resistance(r) => {
                results.resistance(&rows::resistance_row(&r))?;
                self.res.push(r.resistance_mohm as f64);
                self.res_points
                    .push((r.op as f64, r.resistance_mohm as f64));
            }
            SimEvent::Fault(f) => {
                // The firmware writes a fault record only for a fault that stops the campaign
                // (an analysis status is part of the operation's record).
                let stopped_campaign = true;
                results.fault(&rows::fault_row(&f, stopped_campaign))?;
                self.faults.push(FaultSummary {
                    op: f.op,
                    cycle: f.cycle,
                    fault: f.fault.to_string(),
                    time_s: f.time.since_epoch().as_secs_f64(),
                    stopped_campaign,
                    retry: None,
                });
            }
            SimEvent::Retry(r) => {
                let row = rows::retry_row(&r);
                results.fault(&row)?;
                self.bus_retries += 1;
                self.faults.push(FaultSummary {
                    op: r.op,
                    cycle: r.cycle,
                    fault: row.fault,
                    time_s: r.time.since_epoch().as_secs_f64(),
                    stopped_campaign: false,
                    retry: Some(row.retry),
                });
            }
            SimEvent::Timebase(t) => {
                let change = TimebaseSummary {
                    op: t.op,
                    kind: rows::kind_name(t.kind).to_string(),
                    status: rows::status_name(t.status),
                    from_us: t.from.as_nanos() as f64 * 1e-3,
                    to_us: t.to.as_nanos() as f64 * 1e-3,
                };
                let note = format!(
                "note: operation {} ({}) ended {} in its record: {} operations now sampled at {} us (was {} us)",
                change.op, change.kind, change.status, change.kind, change.to_us, change.from_us
            );
                match bar {
                    Some(bar) => bar.println(note),
                    None if opts.progress => eprintln!("{note}"),
                    None => {}
                }
                self.timebase_changes.push(change);
            }
            SimEvent::Finished(FinishStatus::Completed) => {}
            SimEvent::Finished(FinishStatus::Stopped(fault)) => {
                // The fault's name as self.faults.csv writes it; the firmware's words beside it.
                self.status = format!("stopped: {}", fault.code());
                self.stop_detail = Some(fault.to_string());
            }
        }
        Ok(())
    }

    /// Writes a kept trace, its CSV and its plot.
    fn trace(
        &mut self,
        record: &OperationRecord,
        tr: &Trace,
        results: &Results,
        opts: &RunOptions,
    ) -> Result<(), RunError> {
        let p = results.trace(
            record.op,
            tr.sample_period_s,
            tr.pretrigger,
            &tr.volts,
            &tr.amps,
        )?;
        let svg = opts.out.join(format!("trace_{}.svg", record.op));
        let t_ms = |i: usize| (i as f64 - tr.pretrigger as f64) * tr.sample_period_s * 1e3;
        let v: Vec<(f64, f64)> = tr
            .volts
            .iter()
            .enumerate()
            .map(|(i, &x)| (t_ms(i), x as f64))
            .collect();
        let a: Vec<(f64, f64)> = tr
            .amps
            .iter()
            .enumerate()
            .map(|(i, &x)| (t_ms(i), x as f64))
            .collect();
        stacked_plot(
            &svg,
            &format!(
                "Operation {} ({}, {}): contact voltage and current",
                record.op,
                rows::kind_name(record.kind),
                rows::supply_name(record.supply)
            ),
            "time from trigger (ms)",
            &[
                (
                    "contact voltage (V)",
                    vec![Series {
                        label: "voltage".into(),
                        points: v,
                        mark: Mark::Line,
                    }],
                ),
                (
                    "current (A)",
                    vec![Series {
                        label: "current".into(),
                        points: a,
                        mark: Mark::Line,
                    }],
                ),
            ],
        )
        .map_err(|source| RunError::Plot {
            path: svg.clone(),
            source,
        })?;
        self.traces.push((record.op, p));
        Ok(())
    }
}
