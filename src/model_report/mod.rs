//! `station model-report`: every thesis figure of docs/model.md's table, measured over a set of
//! independent seeds, with its mean, spread, tolerance and verdict.
//!
//! Each figure ([`figures::all`]) names the conditions it is measured under
//! ([`conditions`]): campaign files run through the firmware in process, as `station run` runs
//! them, measured on the firmware's operation, cycle and resistance records; or, where a campaign
//! file cannot express the conditions or the station does not measure the quantity, the rig
//! alone ([`rig`], the rig's truth). Each seed drives every campaign of a figure
//! ([`conditions`] says how); the campaigns of all seeds run on a pool of worker threads.
//!
//! # Contract
//! - A figure passes when the mean over the seeds lies within its tolerance and the standard
//!   deviation over the seeds is within its spread bound.
//! - The same seeds give the same report, whatever the number of threads.
//! - A campaign that cannot run or a figure that cannot be measured (no records) is an error
//!   naming it, never a panic.

pub mod command;
pub mod conditions;
pub mod figures;
mod measures;
pub mod output;
pub mod rig;

use conditions::{CampaignRun, Conditions, Runs};
use figures::Figure;
use rayon::prelude::*;
use serde::Serialize;
use std::fmt;

/// What a figure must meet: its mean over the seeds against the thesis value or a bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tolerance {
    /// Within this fraction of the thesis value.
    Relative(f64),
    /// Within this much of the thesis value.
    Absolute(f64),
    /// Within this closed range.
    Range(f64, f64),
    /// Above this bound (a direction the thesis states).
    Above(f64),
    /// Below this bound.
    Below(f64),
}

impl Tolerance {
    /// Whether `value` meets the tolerance around `thesis`.
    pub fn holds(self, thesis: f64, value: f64) -> bool {
        match self {
            Tolerance::Relative(r) => (value - thesis).abs() <= r * thesis.abs(),
            Tolerance::Absolute(a) => (value - thesis).abs() <= a,
            Tolerance::Range(lo, hi) => (lo..=hi).contains(&value),
            Tolerance::Above(b) => value > b,
            Tolerance::Below(b) => value < b,
        }
    }

    /// Half the width of the band (two-sided tolerances), in the figure's unit.
    pub fn half_width(self, thesis: f64) -> Option<f64> {
        match self {
            Tolerance::Relative(r) => Some(r * thesis.abs()),
            Tolerance::Absolute(a) => Some(a),
            Tolerance::Range(lo, hi) => Some((hi - lo) / 2.0),
            Tolerance::Above(_) | Tolerance::Below(_) => None,
        }
    }

    /// The tolerance in words (`20 %`, `+-0.1`, `0..0.15`, `> 1.15`).
    pub fn describe(self) -> String {
        match self {
            Tolerance::Relative(r) => format!("{} %", r * 100.0),
            Tolerance::Absolute(a) => format!("+-{a}"),
            Tolerance::Range(lo, hi) => format!("{lo}..{hi}"),
            Tolerance::Above(b) => format!("> {b}"),
            Tolerance::Below(b) => format!("< {b}"),
        }
    }
}

/// The bound on the standard deviation of a figure over the seeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Spread {
    /// At most this fraction of the tolerance's half-width (two-sided tolerances).
    OfTolerance(f64),
    /// At most this fraction of the thesis value's margin over the bound (one-sided tolerances).
    OfMargin(f64),
    /// At most this much, in the figure's unit.
    Absolute(f64),
}

impl Spread {
    /// The bound, in the figure's unit.
    pub fn bound(self, tolerance: Tolerance, thesis: f64) -> f64 {
        match self {
            Spread::OfTolerance(f) => f * tolerance.half_width(thesis).unwrap_or(0.0),
            Spread::OfMargin(f) => match tolerance {
                Tolerance::Above(b) | Tolerance::Below(b) => f * (thesis - b).abs(),
                _ => 0.0,
            },
            Spread::Absolute(a) => a,
        }
    }
}

/// Mean, standard deviation (n - 1) and range of a figure over the seeds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stats {
    /// Seeds.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation.
    pub sd: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

impl Stats {
    /// The statistics of `values` (at least one).
    pub fn of(values: &[f64]) -> Stats {
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n.max(1) as f64;
        let ss: f64 = values.iter().map(|v| (v - mean).powi(2)).sum();
        let sd = if n > 1 {
            (ss / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Stats {
            n,
            mean,
            sd,
            min,
            max,
        }
    }
}

/// One figure's result.
#[derive(Clone, Debug)]
pub struct Row {
    /// The figure.
    pub figure: &'static Figure,
    /// Its value for each seed, in the seeds' order.
    pub values: Vec<f64>,
    /// Their statistics.
    pub stats: Stats,
    /// The spread bound, in the figure's unit.
    pub spread_bound: f64,
    /// The mean is within the tolerance.
    pub mean_ok: bool,
    /// The standard deviation is within the spread bound.
    pub spread_ok: bool,
}

impl Row {
    /// Judges `figure` on its per-seed `values`.
    pub fn judge(figure: &'static Figure, values: Vec<f64>) -> Row {
        let stats = Stats::of(&values);
        let spread_bound = figure.spread.bound(figure.tolerance, figure.thesis);
        Row {
            figure,
            mean_ok: values.iter().all(|v| v.is_finite())
                && figure.tolerance.holds(figure.thesis, stats.mean),
            spread_ok: stats.sd <= spread_bound,
            values,
            stats,
            spread_bound,
        }
    }

    /// The figure passes: its mean within the tolerance and its spread bounded.
    pub fn pass(&self) -> bool {
        self.mean_ok && self.spread_ok
    }
}

/// The whole report.
#[derive(Clone, Debug)]
pub struct Report {
    /// The seeds, in order.
    pub seeds: Vec<u64>,
    /// One row per figure, in the table's order.
    pub rows: Vec<Row>,
    /// Wall time of the measurement, s.
    pub wall_time_s: f64,
}

/// Why the report could not be made.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportError(pub String);

impl fmt::Display for ReportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ReportError {}

/// What one condition gave for one seed.
pub enum Outcome {
    /// Its campaigns' records, in order.
    Campaigns(Vec<CampaignRun>),
    /// The rig's values.
    Rig(Vec<f64>),
}

/// One unit of work: campaign `k` of a condition, or a rig run, for one seed.
struct Job {
    condition: usize,
    seed: usize,
    campaign: Option<(usize, String)>,
}

/// Measures `figures` over `seeds` on `jobs` worker threads (`None`: one per core).
pub fn measure(
    figures: &[&'static Figure],
    seeds: &[u64],
    jobs: Option<usize>,
) -> Result<Report, ReportError> {
    let wall = std::time::Instant::now();
    let mut used: Vec<&'static Conditions> = Vec::new();
    for f in figures {
        if !used.iter().any(|c| std::ptr::eq(*c, f.conditions)) {
            used.push(f.conditions);
        }
    }
    let work = jobs_of(&used, seeds.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| ReportError(format!("cannot start the worker threads: {e}")))?;
    let results: Vec<Result<Done, String>> =
        pool.install(|| work.par_iter().map(|j| run_job(&used, seeds, j)).collect());
    let mut outcomes: Vec<Vec<Option<Outcome>>> = used
        .iter()
        .map(|_| (0..seeds.len()).map(|_| None).collect())
        .collect();
    for (job, done) in work.iter().zip(results) {
        let slot = &mut outcomes[job.condition][job.seed];
        match (done.map_err(ReportError)?, slot) {
            (Done::Rig(v), slot) => *slot = Some(Outcome::Rig(v)),
            (Done::Campaign(run), Some(Outcome::Campaigns(runs))) => runs.push(run),
            (Done::Campaign(run), slot) => *slot = Some(Outcome::Campaigns(vec![run])),
        }
    }
    let mut rows = Vec::with_capacity(figures.len());
    for f in figures {
        let c = used
            .iter()
            .position(|c| std::ptr::eq(*c, f.conditions))
            .unwrap_or(0);
        let mut values = Vec::with_capacity(seeds.len());
        for (s, outcome) in outcomes[c].iter().enumerate() {
            let value = outcome
                .as_ref()
                .ok_or_else(|| format!("no outcome of {}", f.conditions.name))
                .and_then(|o| (f.measure)(o))
                .map_err(|e| ReportError(format!("figure {} (seed {}): {e}", f.name, seeds[s])))?;
            values.push(value);
        }
        rows.push(Row::judge(f, values));
    }
    Ok(Report {
        seeds: seeds.to_vec(),
        rows,
        wall_time_s: wall.elapsed().as_secs_f64(),
    })
}

/// What a job gave.
enum Done {
    Campaign(CampaignRun),
    Rig(Vec<f64>),
}

/// The jobs of `conditions` over `seeds` seeds: one per campaign (in order, so a condition's
/// campaigns come back in order) or rig run.
fn jobs_of(conditions: &[&'static Conditions], seeds: usize) -> Vec<Job> {
    let mut work = Vec::new();
    for (ci, c) in conditions.iter().enumerate() {
        for s in 0..seeds {
            match c.runs {
                Runs::Campaigns(build) => {
                    for (k, text) in build().into_iter().enumerate() {
                        work.push(Job {
                            condition: ci,
                            seed: s,
                            campaign: Some((k, text)),
                        });
                    }
                }
                Runs::Rig(_) => work.push(Job {
                    condition: ci,
                    seed: s,
                    campaign: None,
                }),
            }
        }
    }
    work
}

fn run_job(conditions: &[&'static Conditions], seeds: &[u64], job: &Job) -> Result<Done, String> {
    let seed = seeds[job.seed];
    match (&conditions[job.condition].runs, &job.campaign) {
        (Runs::Rig(run), _) => Ok(Done::Rig(run(seed))),
        (Runs::Campaigns(_), Some((k, text))) => {
            let c = conditions::campaign(text, crate::sweep::grid::point_seed(seed, *k))?;
            conditions::run_campaign(&c).map(Done::Campaign)
        }
        (Runs::Campaigns(_), None) => Err("a campaign job without its campaign".into()),
    }
}

/// The default seeds: 1 to `n`.
pub fn default_seeds(n: u64) -> Vec<u64> {
    (1..=n).collect()
}
