//! Running one campaign: the simulation's events to result files, plots, a progress bar and a summary.
//!
//! The run ([`run`], [`resume`]) polls its event source (`source`: the simulated station, a board, or
//! real hardware) and hands each event to `events`, which writes its rows ([`crate::rows`],
//! [`crate::output`]), its trace files and its table line (`print`), then feeds it to the summary
//! builder ([`crate::tally::Tally`]); at operation boundaries `checkpointer` writes checkpoints;
//! when the campaign ends the plots ([`crate::plots::campaign_plots`]) and `summary.json`
//! ([`Summary`], [`crate::summary`]) are written. `spec` makes the simulator's campaign
//! description; `progress` is the progress bar; `status` the status file a watching process reads.
//! An [`Observer`] ([`run_observed`], [`resume`]) watches the run as it goes (the live view,
//! [`crate::live`]).
//!
//! # Contract
//! - Rows reach the files as the simulation produces them ([`crate::output`]); plots and `summary.json`
//!   are written when the campaign ends, whether it completed or a fault stopped it.
//! - A fault that stops the campaign is a result, not an error: [`run`] returns `Ok` with the summary's
//!   `status` naming it. [`RunError`] is for what keeps results from being written at all (I/O, a
//!   campaign the simulator refuses, an output directory in use or holding an earlier run's results:
//!   [`crate::outdir`]). Every I/O error names its path.
//! - The run holds the output directory's lock from before the first file until it returns, and
//!   lists each file in the directory's marker before and after it writes it ([`crate::outdir`]).
//! - A stop signal ([`crate::stop`]) presses the operator stop at the next operation boundary,
//!   after a checkpoint there that the run keeps: the stopped run is resumable.
//! - Terminal output (`table`) goes through [`crate::console`]: when standard output goes away
//!   (`| head`), the run still completes and writes every result file.

use crate::campaign::CampaignFile;
use crate::outdir::{OutDir, OutDirError};
use crate::output::Results;
use crate::path_error::PathError;
use crate::plots::PlotFileError;
use crate::tally::{RunEnd, Tally};
use checkpointer::Checkpointer;
use source::Source;
use station_sim::remote::HostError;
use station_sim::runner::{Polled, SimEvent, Simulation};
use std::fmt;
use std::path::PathBuf;
use std::time::Instant as WallInstant;

mod checkpointer;
mod events;
mod observer;
mod print;
mod progress;
mod source;
mod spec;
pub mod status;

pub use crate::summary::Stat;
pub use crate::summary::{
    ErrorSummary, FailurePoint, FaultSummary, SideSummary, Summary, TimebaseSummary,
    VerdictSummary, STATUS_COMPLETED, VERDICT_FAIL,
};
pub use crate::tally::{Thinned, PLOT_POINTS};
pub use checkpointer::Cadence;
pub use observer::{Observer, RunProgress};
pub use print::{hms, print_summary};
pub use spec::{describe_plan, spec_of};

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
    pub firmware: crate::firmware_target::FirmwareTarget,
}

/// What keeps a run from writing its results.
#[derive(Debug)]
pub enum RunError {
    /// The simulator refused the campaign.
    Setup(String),
    /// A hardware run (`--hardware`) could not start: the adapter, the rig or its firmware
    /// refused it.
    Hardware(String),
    /// The board running the firmware could not be started over the link (`--firmware`).
    BoardStart(HostError),
    /// The link to the board running the firmware failed (`--firmware`): it could not be opened,
    /// or it failed during the run.
    Link(String),
    /// The output directory cannot be used (in use, holds an earlier run's results, I/O).
    OutDir(OutDirError),
    /// Writing a result file failed.
    Io(PathError),
    /// Drawing a plot failed.
    Plot(PlotFileError),
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Setup(e) => write!(f, "the simulator refused the campaign: {e}"),
            RunError::Hardware(e) => write!(f, "the hardware run cannot start: {e}"),
            RunError::BoardStart(e) => write!(f, "the firmware's board: {e}"),
            RunError::Link(e) => write!(f, "the firmware's board: {e}"),
            RunError::OutDir(e) => write!(f, "{e}"),
            RunError::Io(e) => write!(f, "{e}"),
            RunError::Plot(e) => write!(f, "writing the plot {e}"),
        }
    }
}

impl std::error::Error for RunError {}

impl From<PathError> for RunError {
    fn from(e: PathError) -> Self {
        RunError::Io(e)
    }
}

impl From<PlotFileError> for RunError {
    fn from(e: PlotFileError) -> Self {
        RunError::Plot(e)
    }
}

/// The campaign's identity as the directory's marker and the checkpoint record it.
pub fn identity_of(campaign: &CampaignFile) -> String {
    serde_json::to_string(campaign).unwrap_or_default()
}

/// The plots a run writes ([`crate::plots::campaign_plots`]).
pub const PLOT_FILES: [&str; 3] = [
    "bounce_times.svg",
    "subsequent_bounce.svg",
    "resistance.svg",
];

/// Every file a run of `campaign` may write into its output directory (its temporaries aside):
/// the CSVs, plots, kept traces, `summary.json` and the checkpoint.
pub fn files_of(campaign: &CampaignFile) -> Vec<String> {
    let mut files: Vec<String> = crate::checkpoint::CSV_FILES.map(String::from).to_vec();
    files.extend(PLOT_FILES.map(String::from));
    for op in &campaign.trace_ops {
        files.push(format!("trace_{op}.csv"));
        files.push(format!("trace_{op}.svg"));
    }
    files.push("summary.json".into());
    files.push(crate::checkpoint::CHECKPOINT_FILE.into());
    files
}

/// Where a run starts: from nothing, or from a checkpoint.
enum Start {
    Fresh,
    Resume(Box<crate::checkpoint::Checkpoint>),
}

/// Runs a campaign and writes its results into `opts.out`.
pub fn run(campaign: &CampaignFile, opts: &RunOptions) -> Result<Summary, RunError> {
    run_observed(campaign, opts, None)
}

/// [`run`], with `observer` watching the run as it goes.
pub fn run_observed(
    campaign: &CampaignFile,
    opts: &RunOptions,
    mut observer: Option<&mut dyn Observer>,
) -> Result<Summary, RunError> {
    let identity = identity_of(campaign);
    // The simulator's refusal comes before anything is written.
    let (sim, _qemu) = source::source(campaign, opts)?;
    let out_dir = OutDir::prepare_for(&opts.out, opts.replace, &identity, &files_of(campaign))
        .map_err(RunError::OutDir)?;
    // Lent for the run (reborrowed, so `ended` can be told after it).
    let watching: Option<&mut dyn Observer> = match observer {
        Some(ref mut o) => Some(&mut **o),
        None => None,
    };
    let start = (Start::Fresh, watching);
    let summary = drive(campaign, &run_opts(opts), out_dir, sim, start)?;
    if let Some(o) = observer {
        o.ended(&summary);
    }
    Ok(summary)
}

/// Continues the interrupted run of `campaign` in `out_dir` (locked; its marker names
/// `campaign`) from its checkpoint, or from scratch when it has none; `observer` watches.
pub fn resume(
    campaign: &CampaignFile,
    opts: &RunOptions,
    out_dir: OutDir,
    checkpoint: Option<crate::checkpoint::Checkpoint>,
    mut observer: Option<&mut dyn Observer>,
) -> Result<Summary, RunError> {
    let watching: Option<&mut dyn Observer> = match observer {
        Some(ref mut o) => Some(&mut **o),
        None => None,
    };
    let summary = resume_watched(campaign, opts, out_dir, checkpoint, watching)?;
    if let Some(o) = observer {
        o.ended(&summary);
    }
    Ok(summary)
}

fn resume_watched(
    campaign: &CampaignFile,
    opts: &RunOptions,
    mut out_dir: OutDir,
    checkpoint: Option<crate::checkpoint::Checkpoint>,
    observer: Option<&mut dyn Observer>,
) -> Result<Summary, RunError> {
    match checkpoint {
        None => {
            out_dir
                .remove_results(&files_of(campaign))
                .map_err(RunError::OutDir)?;
            let (sim, _qemu) = source::source(campaign, opts)?;
            drive(
                campaign,
                &run_opts(opts),
                out_dir,
                sim,
                (Start::Fresh, observer),
            )
        }
        Some(cp) => {
            let sim = Simulation::restore(spec_of(campaign), &cp.sim)
                .map_err(|e| RunError::Setup(e.to_string()))?;
            let sim = Source::Sim(Box::new(sim));
            let start = (Start::Resume(Box::new(cp)), observer);
            drive(campaign, opts, out_dir, sim, start)
        }
    }
}

/// `opts` for the run itself: a firmware on a board writes no checkpoints (its state is there).
fn run_opts(opts: &RunOptions) -> std::borrow::Cow<'_, RunOptions> {
    if opts.firmware == crate::firmware_target::FirmwareTarget::Native || opts.checkpoints.is_none()
    {
        std::borrow::Cow::Borrowed(opts)
    } else {
        std::borrow::Cow::Owned(RunOptions {
            checkpoints: None,
            ..opts.clone()
        })
    }
}

/// The result files and the tally a run starts from: new ones, or a resume's (its CSVs cut back
/// to the checkpoint, which the observer is then told).
fn open_results<'o>(
    start: Start,
    out_dir: &mut OutDir,
    observer: Option<&mut (dyn Observer + 'o)>,
) -> Result<(Results, Tally), RunError> {
    Ok(match start {
        Start::Fresh => {
            out_dir.expect(&crate::checkpoint::CSV_FILES.map(String::from))?;
            (Results::create(out_dir.path())?, Tally::new())
        }
        Start::Resume(cp) => {
            let results = Results::reopen(out_dir.path(), &cp.header.csv_lengths)?;
            if let Some(o) = observer {
                o.resumed(out_dir.path(), &cp.header.csv_lengths, cp.header.ops_done);
            }
            (results, cp.tally)
        }
    })
}

/// Runs the campaign from `start` (an observer watching) to its end, then writes its plots and summary.
fn drive(
    campaign: &CampaignFile,
    opts: &RunOptions,
    mut out_dir: OutDir,
    mut sim: Source,
    (start, mut observer): (Start, Option<&mut dyn Observer>),
) -> Result<Summary, RunError> {
    let wall = WallInstant::now();
    let description = campaign.description();
    let (mut results, mut tally) = open_results(start, &mut out_dir, observer.as_deref_mut())?;
    checkpointer::record_csvs(&mut out_dir, &results)?;
    let cadence = matches!(sim, Source::Sim(_))
        .then_some(opts.checkpoints)
        .flatten();
    let mut checkpoints =
        Checkpointer::new(cadence, identity_of(campaign), sim.progress().ops_done);
    let status = status::StatusFile::new(out_dir.path(), sim.progress().ops_done);
    let mut progress = progress::Progress::new(opts.progress, &mut sim, observer, status);
    if opts.table {
        print::table_header();
    }
    // A stop signal ([`crate::stop`]) presses the operator stop at the next operation boundary,
    // after a checkpoint there that the stopped run keeps, so `--resume` continues from it.
    let (mut pressed, mut keep_checkpoint) = (false, false);
    while let Some(polled) = sim.poll_event() {
        let boundary = matches!(polled, Polled::Boundary);
        match polled {
            Polled::Event(event) => {
                let operation = matches!(event, SimEvent::Operation { .. });
                events::EventSink {
                    out_dir: &mut out_dir,
                    results: &mut results,
                    tally: &mut tally,
                    opts,
                    progress: &mut progress,
                    description: &description,
                }
                .take(event)?;
                if let Some(trace) = sim.take_live_trace().filter(|_| operation) {
                    progress.observe_trace(&trace);
                }
            }
            Polled::Boundary => {
                if let Source::Sim(s) = &sim {
                    checkpoints.at_boundary(s, &results, &tally, &mut out_dir)?;
                }
            }
        }
        if !pressed && crate::stop::requested() && (boundary || !checkpoints.enabled()) {
            if let Source::Sim(s) = &sim {
                keep_checkpoint = checkpoints.write_now(s, &results, &tally, &mut out_dir)?;
            }
            sim.stop();
            pressed = true;
        }
        progress.tick(&sim);
    }
    progress.finish(&sim);
    let mut last: Vec<String> = PLOT_FILES.map(String::from).to_vec();
    last.push("summary.json".into());
    out_dir.expect(&last)?;
    let ended = finish(campaign, opts, &sim, &tally, wall)
        .and_then(|summary| Ok(results.summary(&summary).map(|_| summary)?));
    let summary = match ended {
        Ok(s) => s,
        Err(e) => {
            // The marker lists the files written whole and leaves out those that are not.
            let _ = out_dir.record(&last);
            return Err(e);
        }
    };
    if !keep_checkpoint {
        checkpointer::remove_checkpoint(out_dir.path())?;
    }
    out_dir.record(&summary.files)?;
    drop(out_dir);
    Ok(summary)
}

/// The plots and the summary of a run that has ended.
fn finish(
    campaign: &CampaignFile,
    opts: &RunOptions,
    sim: &Source,
    tally: &Tally,
    wall: WallInstant,
) -> Result<Summary, RunError> {
    let simulated_time_s = sim.now().since_epoch().as_secs_f64();
    let mut files: Vec<String> = crate::checkpoint::CSV_FILES.map(String::from).to_vec();
    files.extend(crate::plots::campaign_plots(
        &opts.out,
        &tally.plot_points(campaign),
    )?);
    files.extend(tally.trace_files());
    files.push("summary.json".into());
    if let Source::Board(b) = &sim {
        if let Some(e) = b.link_error() {
            return Err(RunError::Link(e.to_string()));
        }
    }
    if let Source::Sim(s) = &sim {
        if let Some(e) = s.link_error() {
            return Err(RunError::Link(e.to_string()));
        }
        if let (Some(stats), true) = (s.board_stats(), opts.progress) {
            crate::errln!("{}", crate::firmware_target::describe_stats(stats));
        }
    }
    let end = RunEnd {
        operations: sim.progress().ops_done,
        simulated_time_s,
        wall_time_s: wall.elapsed().as_secs_f64(),
    };
    Ok(tally.summary(campaign, &end, files))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stop_schedule_gives_each_cycle_the_stop_its_operations_ran_at() {
        let c = CampaignFile::parse(
            "experiment = \"exp1\"\nseed = 3\n[rig]\nstop_mm = [0.5, 1.0, 1.5]\n[sequence]\n\
             cycles = 7\nmechanical_per_cycle = 1\nelectrical_per_cycle = 1\ncooldown_s = 0\n",
            "c.toml",
        )
        .unwrap();
        let stops = c.description();
        let mut sim = Simulation::new(spec_of(&c)).unwrap();
        let mut seen = Vec::new();
        while let Some(event) = sim.next_event() {
            if let SimEvent::Operation {
                record, stop_mm, ..
            } = event
            {
                assert_eq!(
                    stop_mm,
                    stops.stop_at_cycle(record.cycle),
                    "op {}",
                    record.op
                );
                if seen.last() != Some(&stop_mm) {
                    seen.push(stop_mm);
                }
            }
        }
        assert_eq!(seen, [0.5, 1.0, 1.5]);
    }
}
