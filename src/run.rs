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

use crate::campaign::{Campaign, Contacts, ExperimentPlan, InjectionKind};
use crate::outdir::{OutDir, OutDirError};
use crate::output::Results;
use crate::path_error::PathError;
use crate::plots::{xy_plot, Mark, PlotError, Series};
use crate::tally::Tally;
pub use crate::tally::{Stat, Thinned, PLOT_POINTS};
use hal_sim::injection::{Injection, Relay};
use hal_sim::runner::{CampaignSpec, ExperimentSpec, Polled, Simulation};
use hal_sim::{ContactKind, RigConfig, SupplyConfig};
use serde::{Deserialize, Serialize};
use station_core::config::{Exp1Config, Exp2Config};
use station_core::record::OpKind;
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
    /// How often a simulated run writes its checkpoint (`None`: never; a hardware run or a
    /// firmware on a board never does: its state is on the board).
    pub checkpoints: Option<Cadence>,
    /// Where the firmware runs (in process by default; `--firmware`).
    pub firmware: crate::board::FirmwareTarget,
}

/// Where the events come from: the simulated station, or real hardware in real time.
enum Source {
    Sim(Box<Simulation>),
    Hardware(Box<crate::hardware::runner::HardwareRun>),
}

impl Source {
    fn poll_event(&mut self) -> Option<Polled> {
        match self {
            Source::Sim(s) => s.poll_event(),
            Source::Hardware(h) => h.next_event().map(Polled::Event),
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
        kind: c.supply.kind,
        voltage_v: c.supply.voltage_v,
        current_a: c.supply.current_a,
        frequency_hz: if c.supply.frequency_hz > 0.0 {
            c.supply.frequency_hz
        } else {
            50.0
        },
    };
    let stops = c.stop_schedule();
    let rig = RigConfig {
        contacts: match c.contacts {
            Contacts::Rivet => ContactKind::Rivet,
            Contacts::Pivot => ContactKind::Pivot,
        },
        stop_mm: stops.first_mm(),
        force_n: c.force_n,
        supply,
        ..RigConfig::default()
    };
    let s = &c.sequence;
    let load_on = Duration::from_secs_f64(s.load_on_ms * 1e-3);
    let cooldown = Duration::from_secs_f64(s.cooldown_s);
    let experiment = match c.plan {
        ExperimentPlan::Exp1(p) => ExperimentSpec::Exp1(Exp1Config {
            cycles: s.cycles,
            mechanical_per_cycle: p.mechanical_per_cycle,
            electrical_per_cycle: p.electrical_per_cycle,
            additional_ops: p.additional_ops,
            load_on,
            cooldown,
        }),
        ExperimentPlan::Exp2(p) => ExperimentSpec::Exp2(Exp2Config {
            cycles: s.cycles,
            record_every: p.record_every,
            resistance_every: p.resistance_every,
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
            InjectionKind::Weld => Injection::Weld { at_op: f.at_op },
            InjectionKind::SolenoidFailure => Injection::SolenoidFailure { at_op: f.at_op },
            InjectionKind::RecorderSilent => Injection::RecorderSilent { at_op: f.at_op },
            InjectionKind::BusErrors => Injection::BusErrors {
                at_op: f.at_op,
                count: f.count,
            },
            InjectionKind::StuckChangeover => Injection::StuckRelay {
                relay: Relay::ChangeOver,
                at_op: f.at_op,
                position: f.position.unwrap_or_default(),
            },
            InjectionKind::StuckLoad => Injection::StuckRelay {
                relay: Relay::Load,
                at_op: f.at_op,
                position: f.position.unwrap_or_default(),
            },
            InjectionKind::OperatorStop => Injection::OperatorStop { at_op: f.at_op },
        })
        .collect();
    CampaignSpec {
        name: c.name.clone(),
        seed: c.seed,
        rig,
        stop_schedule_mm: stops.stops_mm().to_vec(),
        experiment,
        faults,
        trace_ops: c.trace_ops.clone(),
    }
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

/// How often a simulated run writes its checkpoint ([`crate::checkpoint`]): after every
/// `every_ops` operations or `every` of wall time, whichever comes first (at the next operation
/// boundary).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cadence {
    /// Operations between checkpoints.
    pub every_ops: u64,
    /// Wall time between checkpoints.
    pub every: std::time::Duration,
}

impl Default for Cadence {
    /// Every 100,000 operations or 5 s of wall time, whichever first (docs/resume.md, "Cost").
    fn default() -> Self {
        Cadence {
            every_ops: 100_000,
            every: std::time::Duration::from_secs(5),
        }
    }
}

/// The campaign's identity as the directory's marker and the checkpoint record it.
pub fn identity_of(campaign: &Campaign) -> String {
    serde_json::to_string(campaign).unwrap_or_default()
}

/// Where a run starts: from nothing, or from a checkpoint.
enum Start {
    Fresh,
    Resume(Box<crate::checkpoint::Checkpoint>),
}

/// Runs a campaign and writes its results into `opts.out`.
pub fn run(campaign: &Campaign, opts: &RunOptions) -> Result<Summary, RunError> {
    let identity = identity_of(campaign);
    // The simulator's refusal comes before anything is written.
    let (sim, _qemu) = source(campaign, opts)?;
    let out_dir =
        OutDir::prepare_for(&opts.out, opts.replace, Some(&identity)).map_err(RunError::OutDir)?;
    drive(campaign, &run_opts(opts), out_dir, sim, Start::Fresh)
}

/// Continues the interrupted run of `campaign` in `out_dir` (locked; its marker names
/// `campaign`) from its checkpoint, or from scratch when it has none.
pub fn resume(
    campaign: &Campaign,
    opts: &RunOptions,
    out_dir: OutDir,
    checkpoint: Option<crate::checkpoint::Checkpoint>,
) -> Result<Summary, RunError> {
    match checkpoint {
        None => {
            out_dir.remove_results().map_err(RunError::OutDir)?;
            let (sim, _qemu) = source(campaign, opts)?;
            drive(campaign, &run_opts(opts), out_dir, sim, Start::Fresh)
        }
        Some(cp) => {
            let sim = Simulation::restore(spec_of(campaign), &cp.sim)
                .map_err(|e| RunError::Setup(e.to_string()))?;
            let sim = Source::Sim(Box::new(sim));
            drive(campaign, opts, out_dir, sim, Start::Resume(Box::new(cp)))
        }
    }
}

/// The event source of a fresh run, and the QEMU process serving its firmware (kept alive by the
/// caller for the run).
fn source(
    campaign: &Campaign,
    opts: &RunOptions,
) -> Result<(Source, Option<crate::board::Qemu>), RunError> {
    let spec = spec_of(campaign);
    let mut qemu = None;
    let source = match &opts.hardware {
        None => match crate::board::connect(&opts.firmware).map_err(RunError::Link)? {
            None => Source::Sim(Box::new(
                Simulation::new(spec).map_err(|e| RunError::Setup(e.to_string()))?,
            )),
            Some((link, q)) => {
                qemu = q;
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
    Ok((source, qemu))
}

/// `opts` for the run itself: a firmware on a board writes no checkpoints (its state is there).
fn run_opts(opts: &RunOptions) -> std::borrow::Cow<'_, RunOptions> {
    if opts.firmware == crate::board::FirmwareTarget::Native || opts.checkpoints.is_none() {
        std::borrow::Cow::Borrowed(opts)
    } else {
        std::borrow::Cow::Owned(RunOptions {
            checkpoints: None,
            ..opts.clone()
        })
    }
}

fn progress_bar(opts: &RunOptions, sim: &Source) -> Option<indicatif::ProgressBar> {
    if !opts.progress {
        return None;
    }
    let bar = indicatif::ProgressBar::new(sim.progress().ops_total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} ops  {msg}  elapsed {elapsed}  left ~{eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    Some(bar)
}

fn table_header() {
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

/// Writes checkpoints at the cadence.
struct Checkpointer {
    cadence: Option<Cadence>,
    identity: String,
    last_ops: u64,
    last_at: WallInstant,
    written: u64,
}

impl Checkpointer {
    fn at_boundary(
        &mut self,
        sim: &Simulation,
        results: &Results,
        tally: &Tally,
    ) -> Result<(), RunError> {
        let Some(c) = self.cadence else {
            return Ok(());
        };
        let ops = sim.progress().ops_done;
        let due = ops >= self.last_ops + c.every_ops.max(1)
            || (ops > self.last_ops && self.last_at.elapsed() >= c.every);
        if !due {
            return Ok(());
        }
        let Some(snap) = sim.snapshot() else {
            return Ok(());
        };
        results.sync()?;
        let header = crate::checkpoint::Header {
            program: crate::checkpoint::PROGRAM.to_string(),
            campaign: self.identity.clone(),
            ops_done: ops,
            csv_lengths: results.lengths()?,
        };
        let cp = crate::checkpoint::CheckpointRef {
            header: &header,
            sim: &snap,
            tally,
        };
        self.written += 1;
        crate::checkpoint::write(results.dir(), &cp, self.written)?;
        self.last_ops = ops;
        self.last_at = WallInstant::now();
        Ok(())
    }
}

fn drive(
    campaign: &Campaign,
    opts: &RunOptions,
    out_dir: OutDir,
    mut sim: Source,
    start: Start,
) -> Result<Summary, RunError> {
    let wall = WallInstant::now();
    let identity = identity_of(campaign);
    let (mut results, mut tally) = match start {
        Start::Fresh => (
            Results::create(out_dir.path())?,
            Tally::new(campaign.stop_schedule().first_mm()),
        ),
        Start::Resume(cp) => (
            Results::reopen(out_dir.path(), &cp.header.csv_lengths)?,
            cp.tally,
        ),
    };
    let mut checkpoints = Checkpointer {
        cadence: if matches!(sim, Source::Sim(_)) {
            opts.checkpoints
        } else {
            None
        },
        identity,
        last_ops: sim.progress().ops_done,
        last_at: WallInstant::now(),
        written: 0,
    };
    let bar = progress_bar(opts, &sim);
    if opts.table {
        table_header();
    }
    let mut last_tick = WallInstant::now();
    while let Some(polled) = sim.poll_event() {
        match polled {
            Polled::Event(event) => tally.event(event, &mut results, opts, bar.as_ref())?,
            Polled::Boundary => {
                if let Source::Sim(s) = &sim {
                    checkpoints.at_boundary(s, &results, &tally)?;
                }
            }
        }
        if let Some(bar) = &bar {
            if last_tick.elapsed().as_millis() >= 100 {
                last_tick = WallInstant::now();
                bar.set_position(sim.progress().ops_done);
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
    let summary = finish(campaign, opts, &sim, &tally, wall)?;
    results.summary(&summary)?;
    // The run has ended: its checkpoint goes (a finished run is not resumed), with any temporary
    // one a killed writer left.
    let _ = std::fs::remove_file(
        out_dir
            .path()
            .join(format!("{}.tmp", crate::checkpoint::CHECKPOINT_FILE)),
    );
    let cp = out_dir.path().join(crate::checkpoint::CHECKPOINT_FILE);
    match std::fs::remove_file(&cp) {
        Ok(()) => crate::checkpoint::sync_dir(out_dir.path())?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(source) => {
            return Err(RunError::Io(PathError {
                action: crate::path_error::Action::Remove,
                path: cp,
                source,
            }))
        }
    }
    drop(out_dir);
    Ok(summary)
}

/// The plots and the summary of a run that has ended.
fn finish(
    campaign: &Campaign,
    opts: &RunOptions,
    sim: &Source,
    tally: &Tally,
    wall: WallInstant,
) -> Result<Summary, RunError> {
    let simulated_time_s = sim.now().since_epoch().as_secs_f64();
    let mut files: Vec<String> = crate::checkpoint::CSV_FILES.map(String::from).to_vec();
    files.extend(write_plots(
        &opts.out,
        tally.op_points.points(),
        tally.cycle_points.points(),
        tally.res_points.points(),
    )?);
    for (op, p) in &tally.traces {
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
    let m = tally.means();
    Ok(Summary {
        campaign: campaign.clone(),
        status: tally.status.clone(),
        stop_detail: tally.stop_detail.clone(),
        operations: sim.progress().ops_done,
        operations_planned: campaign.total_operations(),
        recorded: tally.recorded.clone(),
        by_status: tally.by_status.clone(),
        cycles: tally.cycles,
        mechanical: m.mechanical,
        electrical: m.electrical,
        k_ms: m.k_ms,
        k1_ms: m.k1_ms,
        k_subsequent_ms: m.k_subsequent_ms,
        resistance_mohm: m.resistance_mohm,
        arc_energy_total_j: m.arc_energy_total_j,
        measurement_error: m.measurement_error,
        faults: tally.faults.clone(),
        bus_retries: tally.bus_retries,
        timebase_changes: tally.timebase_changes.clone(),
        simulated_time_s,
        wall_time_s,
        speedup: if wall_time_s > 0.0 {
            simulated_time_s / wall_time_s
        } else {
            0.0
        },
        files,
    })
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
        s.campaign.name,
        s.campaign.experiment(),
        s.campaign.seed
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
