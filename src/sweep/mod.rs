//! `station sweep FILE`: a grid of campaigns run in parallel, with the thesis' analysis of the
//! whole grid.
//!
//! A sweep file is a campaign file with a `[sweep]` table of lists ([`grid`]). Each grid point is a
//! campaign of its own, with its own seed derived from the base seed and its position, run on a
//! pool of worker threads (rayon) into `OUT/<index>-<settings>/` with the usual files. The
//! results do not depend on the number of threads: each campaign is deterministic and the sweep's
//! own files are written in grid order once all have finished. The sweep writes:
//!
//! - `sweep.csv`: one row per campaign, its settings and means ([`report::SweepRow`]);
//! - `sweep-summary.json`: the grid, per-campaign statuses, and for Experiment 1 per current the
//!   fitted reduction `T'_e = max(0, T'_m - c)` over all cycle means with its bootstrap standard
//!   error, and the eq. 2.26 energy check ([`analysis`]);
//! - `subsequent_bounce.svg` (T'_e against T'_m, one colour per current, with the fitted lines:
//!   figs 5.15-5.18) and `bounce_vs_stop.svg` (first and total mechanical bounce against the stop
//!   setting: figs 5.3/5.4).
//!
//! # Contract
//! - Every grid point is checked as a campaign file would be before anything runs; a point the
//!   station cannot be set up for is an error naming it (exit 2).
//! - The output directory is locked and marked like a campaign's ([`crate::outdir`]); each
//!   campaign directory too. The sweep's marker names its base campaign and its grid
//!   ([`Sweep::identity`]) and lists its files and its campaigns' directories: another sweep into
//!   the same directory is refused without `--replace`, and with it the old campaigns'
//!   directories go too (the files the station wrote in them, then each directory left empty).
//! - A campaign stopped by a fault is kept in the table with its status; the sweep goes on.

pub mod analysis;
pub mod grid;
pub mod report;

use crate::campaign::{CampaignError, CampaignFile};
use crate::outdir::{OutDir, OutDirError};
use crate::run::{RunError, RunOptions, Summary};
use rayon::prelude::*;
use std::fmt;
use std::path::{Path, PathBuf};

pub use grid::{Axes, Point};

/// What one campaign of the sweep gave: its summary and its cycles' `(T'_m, T'_e)` means, ms.
#[derive(Debug)]
pub struct Outcome {
    /// The campaign's summary.json.
    pub summary: Summary,
    /// Its cycle means of the subsequent bounces (Experiment 1).
    pub cycles: Vec<(f64, f64)>,
}

/// A sweep file, read and checked.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The file it came from, for messages.
    pub file: String,
    /// The base campaign.
    pub base: CampaignFile,
    /// What is swept.
    pub axes: Axes,
    /// The grid's campaigns, in grid order.
    pub points: Vec<Point>,
}

/// How to run a sweep.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Output directory of the whole sweep.
    pub out: PathBuf,
    /// Worker threads (`None`: one per core).
    pub jobs: Option<usize>,
    /// Show a progress bar over the campaigns.
    pub progress: bool,
    /// Remove an earlier sweep's results first.
    pub replace: bool,
}

/// Why a sweep could not be read or run.
#[derive(Debug)]
pub enum SweepError {
    /// The file or one of its grid points is not a valid campaign.
    Campaign(CampaignError),
    /// The output directory cannot be used.
    OutDir(OutDirError),
    /// A campaign could not be run or its results not written.
    Run {
        /// The campaign's directory.
        dir: PathBuf,
        /// What happened.
        error: String,
    },
    /// A campaign's directory cannot be used (in use, or a file the station did not write is
    /// where the campaign writes one).
    PointDir {
        /// The campaign's directory.
        dir: PathBuf,
        /// Why.
        error: OutDirError,
    },
    /// Writing the sweep's own files failed.
    Write(crate::path_error::PathError),
    /// The thread pool could not start.
    Threads(String),
}

impl From<CampaignError> for SweepError {
    fn from(e: CampaignError) -> Self {
        SweepError::Campaign(e)
    }
}

impl fmt::Display for SweepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SweepError::Campaign(e) => write!(f, "{e}"),
            SweepError::OutDir(e) => write!(f, "{e}"),
            SweepError::Run { dir, error } => write!(f, "{}: {error}", dir.display()),
            SweepError::PointDir { error, .. } => write!(f, "{error}"),
            SweepError::Write(e) => write!(f, "{e}"),
            SweepError::Threads(e) => write!(f, "cannot start the worker threads: {e}"),
        }
    }
}

impl std::error::Error for SweepError {}

impl Sweep {
    /// Reads and checks the sweep file at `path` (a regular file of at most
    /// [`crate::input::MAX_BYTES`] of UTF-8 text).
    pub fn load(path: &Path) -> Result<Sweep, SweepError> {
        let text = crate::campaign::read_campaign_file(path)?;
        Sweep::parse(&text, &path.display().to_string())
    }

    /// Parses and checks sweep text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Sweep, SweepError> {
        let base = CampaignFile::parse_sweep_base(text, file)?;
        let axes = grid::axes(text, file, base.experiment())?;
        let points = axes.points(&base, file)?;
        Ok(Sweep {
            file: file.to_string(),
            base,
            axes,
            points,
        })
    }

    /// The directory of a point's results inside the sweep's `out`.
    pub fn point_dir(out: &Path, p: &Point) -> PathBuf {
        out.join(point_name(p))
    }

    /// Runs every campaign and writes the sweep's files; the summary of the whole sweep.
    pub fn run(&self, opts: &SweepOptions) -> Result<report::SweepSummary, SweepError> {
        let wall = std::time::Instant::now();
        let writes = SWEEP_FILES.map(String::from);
        let mut out = OutDir::prepare_for(&opts.out, opts.replace, &self.identity(), &writes)
            .map_err(SweepError::OutDir)?;
        let dirs: Vec<String> = self.points.iter().map(point_name).collect();
        out.record_dirs(&dirs)
            .and_then(|()| out.expect(&writes))
            .map_err(SweepError::Write)?;
        let threads = opts.jobs.unwrap_or(0);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| SweepError::Threads(e.to_string()))?;
        let bar = opts.progress.then(|| {
            let bar = indicatif::ProgressBar::new(self.points.len() as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} campaigns  elapsed {elapsed}  left ~{eta}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            bar
        });
        let results: Vec<Result<Outcome, SweepError>> = pool.install(|| {
            self.points
                .par_iter()
                .map(|p| {
                    let r = run_point(out.path(), p, opts.replace);
                    if let Some(bar) = &bar {
                        bar.inc(1);
                    }
                    r
                })
                .collect()
        });
        if let Some(bar) = &bar {
            bar.finish_and_clear();
        }
        let mut done = Vec::with_capacity(results.len());
        for r in results {
            done.push(r?);
        }
        let summary = report::write(self, out.path(), &done, wall.elapsed().as_secs_f64())?;
        out.record(&writes).map_err(SweepError::Write)?;
        Ok(summary)
    }

    /// What the sweep's marker names: its base campaign and its grid, so another grid into the
    /// same directory is another sweep.
    pub fn identity(&self) -> String {
        format!(
            "sweep:{} grid:{}",
            serde_json::to_string(&self.base).unwrap_or_default(),
            serde_json::to_string(&self.axes).unwrap_or_default()
        )
    }
}

/// The sweep's own files in its output directory.
pub const SWEEP_FILES: [&str; 4] = [
    "sweep.csv",
    "sweep-summary.json",
    "subsequent_bounce.svg",
    "bounce_vs_stop.svg",
];

/// The name of a point's directory inside the sweep's `out`.
fn point_name(p: &Point) -> String {
    format!("{:03}-{}", p.index, p.label())
}

/// Runs one grid point into its directory; its summary and its cycles' (T'_m, T'_e) means.
fn run_point(out: &Path, p: &Point, replace: bool) -> Result<Outcome, SweepError> {
    let dir = Sweep::point_dir(out, p);
    let opts = RunOptions {
        out: dir.clone(),
        progress: false,
        table: false,
        replace,
        hardware: None,
        // A sweep's campaigns are short and independent: a killed sweep is run again.
        checkpoints: None,
        firmware: crate::firmware_target::FirmwareTarget::Native,
    };
    let summary = crate::run::run(&p.campaign, &opts).map_err(|e: RunError| match e {
        RunError::OutDir(error) => SweepError::PointDir {
            dir: dir.clone(),
            error,
        },
        e => SweepError::Run {
            dir: dir.clone(),
            error: e.to_string(),
        },
    })?;
    let cycles = report::cycle_means(&dir.join("cycles.csv")).map_err(SweepError::Write)?;
    Ok(Outcome { summary, cycles })
}
