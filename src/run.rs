//! Running one campaign: the simulation's events to result files, plots, a progress bar and a summary.
//!
//! # Contract
//! - Rows reach the files as the simulation produces them ([`crate::output`]); plots and `summary.json`
//!   are written when the campaign ends, whether it completed or a fault stopped it.
//! - A fault that stops the campaign is a result, not an error: [`run`] returns `Ok` with the summary's
//!   `status` naming it. [`RunError`] is for what keeps results from being written at all (I/O, a
//!   campaign the simulator refuses, an output directory in use or holding an earlier run's results:
//!   [`crate::outdir`]). Every I/O error names its path.
//! - The run holds the output directory's lock from before the first file until it returns.
//! - Terminal output (`table`) goes through [`crate::console`]: when standard output goes away
//!   (`| head`), the run still completes and writes every result file.

use crate::campaign::{Campaign, Contacts, Experiment, FaultKind as CampaignFault, SupplyKind};
use crate::outdir::{OutDir, OutDirError};
use crate::output::Results;
use crate::path_error::PathError;
use crate::plots::{stacked_plot, xy_plot, Mark, PlotError, Series};
use crate::rows;
use hal_sim::faults::{FaultSpec, Relay};
use hal_sim::runner::{CampaignSpec, ExperimentSpec, FinishStatus, SimEvent, Simulation};
use hal_sim::{ContactKind, RigConfig, SupplyConfig};
use serde::Serialize;
use station_core::config::{Exp1Config, Exp2Config};
use station_core::record::{OpKind, OperationRecord};
use station_core::time::Duration;
use std::collections::BTreeMap;
use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant as WallInstant;

/// How to run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Show a progress bar on stderr (hidden anyway when stderr is not a terminal).
    pub progress: bool,
    /// Print a line per recorded operation on stdout.
    pub table: bool,
    /// Remove an earlier run's results from `out` first (otherwise such a directory is refused).
    pub replace: bool,
    /// Run in real time through this Prologix adapter instead of on the simulated station.
    pub hardware: Option<crate::hardware::Target>,
    /// Where the firmware runs (in process by default; `--firmware`).
    pub firmware: crate::board::FirmwareTarget,
}

/// Where the events come from: the simulated station, or real hardware in real time.
enum Source {
    Sim(Box<Simulation>),
    Hardware(Box<crate::hardware::runner::HardwareRun>),
}

impl Source {
    fn next_event(&mut self) -> Option<SimEvent> {
        match self {
            Source::Sim(s) => s.next_event(),
            Source::Hardware(h) => h.next_event(),
        }
    }
    fn now(&self) -> station_core::time::Instant {
        match self {
            Source::Sim(s) => s.now(),
            Source::Hardware(h) => h.now(),
        }
    }
    fn progress(&self) -> hal_sim::runner::Progress {
        match self {
            Source::Sim(s) => s.progress(),
            Source::Hardware(h) => h.progress(),
        }
    }
}

/// What keeps a run from writing its results.
#[derive(Debug)]
pub enum RunError {
    /// The simulator refused the campaign.
    Setup(String),
    /// The link to the board running the firmware failed (`--firmware`).
    Link(String),
    /// The output directory cannot be used (in use, holds an earlier run's results, I/O).
    OutDir(OutDirError),
    /// Writing a result file failed.
    Io(PathError),
    /// Drawing a plot failed.
    Plot {
        /// The plot file.
        path: PathBuf,
        /// What went wrong.
        source: PlotError,
    },
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Setup(e) => write!(f, "the simulator refused the campaign: {e}"),
            RunError::Link(e) => write!(f, "the firmware's board: {e}"),
            RunError::OutDir(e) => write!(f, "{e}"),
            RunError::Io(e) => write!(f, "{e}"),
            RunError::Plot { path, source } => {
                write!(f, "writing the plot {}: {source}", path.display())
            }
        }
    }
}

impl std::error::Error for RunError {}

impl From<PathError> for RunError {
    fn from(e: PathError) -> Self {
        RunError::Io(e)
    }
}

/// What the firmware chose for a campaign, in a few lines (`station check` prints it).
pub fn describe_plan(p: &station_core::setup::StationPlan) -> String {
    let line = |what: &str, o: &station_core::setup::OpSetup| {
        format!(
            "  {what:<11} sample period {} us, record {:.1} ms ({:.1} ms before the trigger), \
             ranges +-{} V / +-{} V, slice {} V",
            o.settings.sample_period.as_nanos() as f64 * 1e-3,
            o.window().as_millis_f64(),
            o.pre().as_millis_f64(),
            o.settings.channels[0].range_v,
            o.settings.channels[1].range_v,
            o.analysis.slice_v,
        )
    };
    format!(
        "the firmware's setup (make up to {:.1} ms after the first touch, impact at {:.2} m/s):\n{}\n{}\n  \
         load on-time at least {:.1} ms, make timeout {:.0} ms",
        p.make.duration_bound.as_millis_f64(),
        p.make.impact_velocity_m_s,
        line("mechanical", &p.mechanical),
        line("electrical", &p.electrical),
        p.min_load_on.as_millis_f64(),
        p.make_timeout.as_millis_f64(),
    )
}

/// The simulator's campaign description of a validated campaign file.
pub fn spec_of(c: &Campaign) -> CampaignSpec {
    let supply = SupplyConfig {
        kind: match c.supply.kind {
            SupplyKind::Dc => hal_sim::SupplyKind::Dc,
            SupplyKind::Ac => hal_sim::SupplyKind::Ac,
        },
        voltage_v: c.supply.voltage_v,
        current_a: c.supply.current_a,
        frequency_hz: if c.supply.frequency_hz > 0.0 {
            c.supply.frequency_hz
        } else {
            50.0
        },
    };
    let rig = RigConfig {
        contacts: match c.contacts {
            Contacts::Rivet => ContactKind::Rivet,
            Contacts::Pivot => ContactKind::Pivot,
        },
        stop_mm: c.stop_mm[0],
        force_n: c.force_n,
        supply,
        ..RigConfig::default()
    };
    let s = &c.sequence;
    let load_on = Duration::from_secs_f64(s.load_on_ms * 1e-3);
    let cooldown = Duration::from_secs_f64(s.cooldown_s);
    let experiment = match c.experiment {
        Experiment::Exp1 => ExperimentSpec::Exp1(Exp1Config {
            cycles: s.cycles,
            mechanical_per_cycle: s.mechanical_per_cycle,
            electrical_per_cycle: s.electrical_per_cycle,
            additional_ops: s.additional_ops,
            load_on,
            cooldown,
        }),
        Experiment::Exp2 => ExperimentSpec::Exp2(Exp2Config {
            cycles: s.cycles,
            record_every: s.record_every,
            resistance_every: s.resistance_every,
            load_on,
            cooldown,
            // At least one mains period, so the impact phase is uniformly random.
            max_random_delay: Duration::from_secs_f64(1.0 / c.supply.frequency_hz.max(1.0)),
        }),
    };
    let faults = c
        .faults
        .iter()
        .map(|f| match f.kind {
            CampaignFault::Weld => FaultSpec::Weld { at_op: f.at_op },
            CampaignFault::SolenoidFailure => FaultSpec::SolenoidFailure { at_op: f.at_op },
            CampaignFault::RecorderSilent => FaultSpec::RecorderSilent { at_op: f.at_op },
            CampaignFault::BusErrors => FaultSpec::BusErrors {
                at_op: f.at_op,
                count: f.count,
            },
            CampaignFault::StuckChangeover => FaultSpec::StuckRelay {
                relay: Relay::ChangeOver,
                at_op: f.at_op,
                position: f.position.unwrap_or_default(),
            },
            CampaignFault::StuckLoad => FaultSpec::StuckRelay {
                relay: Relay::Load,
                at_op: f.at_op,
                position: f.position.unwrap_or_default(),
            },
            CampaignFault::OperatorStop => FaultSpec::OperatorStop { at_op: f.at_op },
        })
        .collect();
    CampaignSpec {
        name: c.name.clone(),
        seed: c.seed,
        rig,
        stop_schedule_mm: c.stop_mm.clone(),
        experiment,
        faults,
        trace_ops: c.trace_ops.clone(),
    }
}

/// The most points one plot keeps: a longer campaign is thinned evenly (every 2nd, 4th, ... point),
/// so memory and SVG size stay bounded whatever the campaign's length.
pub const PLOT_POINTS: usize = 20_000;

/// A deterministic, evenly thinned series of at most `cap` points (every `stride`-th point pushed).
#[derive(Clone, Debug)]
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
#[derive(Clone, Copy, Debug, Default)]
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

#[derive(Default)]
struct SideStats {
    total_bounce_ms: Mean,
    first_bounce_ms: Mean,
    subsequent_bounce_ms: Mean,
    bounces: Mean,
    arc_energy_j: Mean,
    vmin_v: Mean,
    current_a: Mean,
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
#[derive(Debug, Serialize)]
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
#[derive(Debug, Serialize)]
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

/// Runs a campaign and writes its results into `opts.out`.
pub fn run(campaign: &Campaign, opts: &RunOptions) -> Result<Summary, RunError> {
    let wall = WallInstant::now();
    let spec = spec_of(campaign);
    let mut _qemu = None;
    let mut sim = match &opts.hardware {
        None => match crate::board::connect(&opts.firmware).map_err(RunError::Link)? {
            None => Source::Sim(Box::new(
                Simulation::new(spec).map_err(|e| RunError::Setup(e.to_string()))?,
            )),
            Some((link, qemu)) => {
                _qemu = qemu;
                Source::Sim(Box::new(Simulation::remote(spec, link, true).map_err(
                    |e| match e {
                        hal_sim::runner::SetupError::Link(e) => RunError::Link(e),
                        e => RunError::Setup(e.to_string()),
                    },
                )?))
            }
        },
        Some(target) => Source::Hardware(Box::new(
            crate::hardware::runner::HardwareRun::connect(&spec, target)
                .map_err(|e| RunError::Setup(e.to_string()))?,
        )),
    };
    // The campaign's identity in the directory's marker: a re-run of the same campaign (same
    // settings and seed) replaces its own results; another campaign's are refused.
    let identity = serde_json::to_string(campaign).unwrap_or_default();
    let out_dir =
        OutDir::prepare_for(&opts.out, opts.replace, Some(&identity)).map_err(RunError::OutDir)?;
    let mut results = Results::create(out_dir.path())?;

    let bar = if opts.progress {
        let total = sim.progress().ops_total;
        let bar = indicatif::ProgressBar::new(total);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} ops  {msg}  elapsed {elapsed}  left ~{eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(bar)
    } else {
        None
    };

    let mut mech = SideStats::default();
    let mut elec = SideStats::default();
    let (mut k, mut k1, mut kp, mut res) = (
        Mean::default(),
        Mean::default(),
        Mean::default(),
        Mean::default(),
    );
    let (mut e_b1, mut e_t, mut e_arc) = (Mean::default(), Mean::default(), Mean::default());
    let mut recorded: BTreeMap<String, u64> = BTreeMap::new();
    let mut by_status: BTreeMap<String, u64> = BTreeMap::new();
    let mut arc_total = 0.0f64;
    let mut cycles = 0u64;
    let mut faults = Vec::new();
    let mut timebase_changes = Vec::new();
    let mut bus_retries = 0u64;
    let mut stop_detail = None;
    let mut status = STATUS_COMPLETED.to_string();
    let mut op_points: Thinned<(OpKind, f64, f64, f64)> = Thinned::new(PLOT_POINTS);
    let mut cycle_points: Thinned<(f64, f64)> = Thinned::new(PLOT_POINTS);
    let mut res_points: Thinned<(f64, f64)> = Thinned::new(PLOT_POINTS);
    let mut traces: Vec<(u32, PathBuf)> = Vec::new();
    let mut cycle_stop = campaign.stop_mm[0];
    let mut last_tick = WallInstant::now();

    if opts.table {
        crate::outln!(
            "{:>6} {:>5} {:<10} {:>3} {:>8} {:>8} {:>8} {:>9} {:>6}  status",
            "op",
            "cycle",
            "kind",
            "n",
            "B1 ms",
            "T ms",
            "T' ms",
            "E J",
            "Vmin"
        );
    }

    while let Some(event) = sim.next_event() {
        match event {
            SimEvent::Operation {
                record,
                truth,
                stop_mm,
                trace,
            } => {
                cycle_stop = stop_mm;
                let row = rows::operation_row(&record, stop_mm);
                let truth_row = truth.as_ref().map(|t| rows::truth_row(record.op, t));
                results.operation(&row, truth_row.as_ref())?;
                *recorded
                    .entry(rows::kind_name(record.kind).to_string())
                    .or_default() += 1;
                *by_status.entry(row.status.clone()).or_default() += 1;
                arc_total += record.arc_energy_j as f64;
                match record.kind {
                    OpKind::Mechanical => mech.push(&record),
                    _ => elec.push(&record),
                }
                if record.status.is_ok() {
                    let b1 = first_bounce_ms(&record);
                    op_points.push((
                        record.kind,
                        record.op as f64,
                        record.total_bounce.as_millis_f64(),
                        b1,
                    ));
                    if let Some(t) = &truth {
                        e_b1.push((b1 - t.true_first_bounce_ms).abs());
                        e_t.push(
                            (record.total_bounce.as_millis_f64() - t.true_total_bounce_ms).abs(),
                        );
                        if record.kind == OpKind::Electrical && t.true_arc_energy_j > 1e-6 {
                            e_arc.push(
                                100.0 * (record.arc_energy_j as f64 - t.true_arc_energy_j).abs()
                                    / t.true_arc_energy_j,
                            );
                        }
                    }
                }
                if let Some(tr) = trace {
                    let p = results.trace(
                        record.op,
                        tr.sample_period_s,
                        tr.pretrigger,
                        &tr.volts,
                        &tr.amps,
                    )?;
                    let svg = opts.out.join(format!("trace_{}.svg", record.op));
                    let t_ms =
                        |i: usize| (i as f64 - tr.pretrigger as f64) * tr.sample_period_s * 1e3;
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
                    traces.push((record.op, p));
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
                cycles += 1;
                let row = rows::cycle_row(&c, cycle_stop);
                results.cycle(&row)?;
                let f = |ns: Option<i64>| ns.map(|v| v as f64 * 1e-6);
                if let Some(v) = f(c.k_ns) {
                    k.push(v);
                }
                if let Some(v) = f(c.k1_ns) {
                    k1.push(v);
                }
                if let Some(v) = f(c.k_sub_ns) {
                    kp.push(v);
                }
                if let (Some(m), Some(e)) = (c.mechanical, c.electrical) {
                    cycle_points.push((
                        m.subsequent_bounce.as_millis_f64(),
                        e.subsequent_bounce.as_millis_f64(),
                    ));
                }
            }
            SimEvent::Resistance(r) => {
                results.resistance(&rows::resistance_row(&r))?;
                res.push(r.resistance_mohm as f64);
                res_points.push((r.op as f64, r.resistance_mohm as f64));
            }
            SimEvent::Fault(f) => {
                let stopped_campaign = rows::stops_campaign(f.fault);
                results.fault(&rows::fault_row(&f, stopped_campaign))?;
                faults.push(FaultSummary {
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
                bus_retries += 1;
                faults.push(FaultSummary {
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
                match &bar {
                    Some(bar) => bar.println(note),
                    None if opts.progress => eprintln!("{note}"),
                    None => {}
                }
                timebase_changes.push(change);
            }
            SimEvent::Finished(FinishStatus::Completed) => {}
            SimEvent::Finished(FinishStatus::Stopped(fault)) => {
                // The fault's name as faults.csv writes it; the firmware's words beside it.
                status = format!("stopped: {}", fault.kind());
                stop_detail = Some(fault.to_string());
            }
        }
        if let Some(bar) = &bar {
            if last_tick.elapsed().as_millis() >= 100 {
                last_tick = WallInstant::now();
                let p = sim.progress();
                bar.set_position(p.ops_done);
                bar.set_message(format!(
                    "simulated {}",
                    hms(sim.now().since_epoch().as_secs_f64())
                ));
            }
        }
    }
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }

    let simulated_time_s = sim.now().since_epoch().as_secs_f64();
    let mut files: Vec<String> = [
        "operations.csv",
        "truth.csv",
        "cycles.csv",
        "resistance.csv",
        "faults.csv",
    ]
    .map(String::from)
    .to_vec();
    files.extend(write_plots(
        &opts.out,
        op_points.points(),
        cycle_points.points(),
        res_points.points(),
    )?);
    for (op, p) in &traces {
        files.push(
            p.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
        );
        files.push(format!("trace_{op}.svg"));
    }
    files.push("summary.json".into());
    if let Source::Sim(s) = &sim {
        if let Some(e) = s.link_error() {
            return Err(RunError::Link(e.to_string()));
        }
        if let (Some(stats), true) = (s.board_stats(), opts.progress) {
            crate::errln!("{}", crate::board::describe_stats(stats));
        }
    }
    let wall_time_s = wall.elapsed().as_secs_f64();
    let summary = Summary {
        campaign: campaign.clone(),
        status,
        stop_detail,
        operations: sim.progress().ops_done,
        operations_planned: campaign.total_operations(),
        recorded,
        by_status,
        cycles,
        mechanical: mech.summary(),
        electrical: elec.summary(),
        k_ms: k.into(),
        k1_ms: k1.into(),
        k_subsequent_ms: kp.into(),
        resistance_mohm: res.into(),
        arc_energy_total_j: (arc_total * 1e6).round() / 1e6,
        measurement_error: ErrorSummary {
            compared: e_t.n,
            first_bounce_abs_error_ms: e_b1.into(),
            total_bounce_abs_error_ms: e_t.into(),
            arc_energy_rel_error_pct: e_arc.into(),
        },
        faults,
        bus_retries,
        timebase_changes,
        simulated_time_s,
        wall_time_s,
        speedup: if wall_time_s > 0.0 {
            simulated_time_s / wall_time_s
        } else {
            0.0
        },
        files,
    };
    results.summary(&summary)?;
    drop(out_dir);
    Ok(summary)
}

fn write_plots(
    dir: &Path,
    ops: &[(OpKind, f64, f64, f64)],
    cycles: &[(f64, f64)],
    res: &[(f64, f64)],
) -> Result<Vec<String>, RunError> {
    let io = |p: &Path, source: PlotError| RunError::Plot {
        path: p.to_path_buf(),
        source,
    };
    let pick = |k: OpKind, total: bool| -> Vec<(f64, f64)> {
        ops.iter()
            .filter(|o| o.0 == k)
            .map(|o| (o.1, if total { o.2 } else { o.3 }))
            .collect()
    };
    let p = dir.join("bounce_times.svg");
    xy_plot(
        &p,
        "Bounce times against operation number",
        "operation",
        "time (ms)",
        &[
            Series {
                label: "total, mechanical".into(),
                points: pick(OpKind::Mechanical, true),
                mark: Mark::Dots,
            },
            Series {
                label: "total, electrical".into(),
                points: pick(OpKind::Electrical, true),
                mark: Mark::Dots,
            },
            Series {
                label: "first bounce, mechanical".into(),
                points: pick(OpKind::Mechanical, false),
                mark: Mark::Dots,
            },
            Series {
                label: "first bounce, electrical".into(),
                points: pick(OpKind::Electrical, false),
                mark: Mark::Dots,
            },
        ],
    )
    .map_err(|e| io(&p, e))?;
    let q = dir.join("subsequent_bounce.svg");
    let top = cycles.iter().map(|c| c.0).fold(0.5f64, f64::max);
    xy_plot(
        &q,
        "Subsequent bounce per cycle: electrical T'e against mechanical T'm",
        "T'm (ms)",
        "T'e (ms)",
        &[
            Series {
                label: "cycle means".into(),
                points: cycles.to_vec(),
                mark: Mark::Dots,
            },
            Series {
                label: "T'e = T'm".into(),
                points: vec![(0.0, 0.0), (top, top)],
                mark: Mark::Line,
            },
        ],
    )
    .map_err(|e| io(&q, e))?;
    let r = dir.join("resistance.svg");
    xy_plot(
        &r,
        "Contact resistance against operations",
        "operation",
        "resistance (mOhm)",
        &[Series {
            label: "four-wire R = U/I".into(),
            points: res.to_vec(),
            mark: Mark::Dots,
        }],
    )
    .map_err(|e| io(&r, e))?;
    Ok(vec![
        "bounce_times.svg".into(),
        "subsequent_bounce.svg".into(),
        "resistance.svg".into(),
    ])
}

/// Seconds as `h:mm:ss`.
pub fn hms(s: f64) -> String {
    let s = s.max(0.0) as u64;
    format!("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}

/// Prints the human summary of a run.
pub fn print_summary(s: &Summary, out: &Path, w: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        w,
        "campaign   {} ({:?}, seed {})",
        s.campaign.name, s.campaign.experiment, s.campaign.seed
    )?;
    writeln!(w, "status     {}", s.status)?;
    writeln!(
        w,
        "operations {} of {} ({} cycles)",
        s.operations, s.operations_planned, s.cycles
    )?;
    let rec: Vec<String> = s.recorded.iter().map(|(k, v)| format!("{v} {k}")).collect();
    writeln!(
        w,
        "recorded   {}",
        if rec.is_empty() {
            "none".into()
        } else {
            rec.join(", ")
        }
    )?;
    let st: Vec<String> = s
        .by_status
        .iter()
        .map(|(k, v)| format!("{v} {k}"))
        .collect();
    if !st.is_empty() {
        writeln!(w, "statuses   {}", st.join(", "))?;
    }
    let f = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3}"));
    for (name, side) in [("mechanical", &s.mechanical), ("electrical", &s.electrical)] {
        if side.total_bounce_ms.n > 0 {
            writeln!(
                w,
                "{name:<10} mean T {} ms, B1 {} ms, T' {} ms, arc energy {} J",
                f(side.total_bounce_ms.mean),
                f(side.first_bounce_ms.mean),
                f(side.subsequent_bounce_ms.mean),
                f(side.arc_energy_j.mean)
            )?;
        }
    }
    if s.k_ms.n > 0 {
        writeln!(
            w,
            "cycles     mean K {} ms, K1 {} ms, K' {} ms",
            f(s.k_ms.mean),
            f(s.k1_ms.mean),
            f(s.k_subsequent_ms.mean)
        )?;
    }
    if s.resistance_mohm.n > 0 {
        writeln!(
            w,
            "resistance mean {} mOhm (min {}, max {}, {} measurements)",
            f(s.resistance_mohm.mean),
            f(s.resistance_mohm.min),
            f(s.resistance_mohm.max),
            s.resistance_mohm.n
        )?;
    }
    writeln!(
        w,
        "time       simulated {} in {:.2} s wall ({:.0}x real time)",
        hms(s.simulated_time_s),
        s.wall_time_s,
        s.speedup
    )?;
    writeln!(w, "results    {}", out.display())?;
    Ok(())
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
