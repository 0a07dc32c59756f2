//! Checkpoints of a simulated run ([`crate::checkpoint`]): when they are written, and their
//! removal when the run ends.

use super::RunError;
use crate::outdir::OutDir;
use crate::output::Results;
use crate::path_error::PathError;
use crate::tally::Tally;
use station_sim::runner::Simulation;
use std::path::Path;
use std::time::Instant as WallInstant;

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

/// Writes checkpoints at the cadence.
pub(super) struct Checkpointer {
    cadence: Option<Cadence>,
    identity: String,
    last_ops: u64,
    last_at: WallInstant,
    written: u64,
}

impl Checkpointer {
    /// A checkpointer for `identity` at `cadence` (`None`: never), counting from `ops_done`.
    pub(super) fn new(cadence: Option<Cadence>, identity: String, ops_done: u64) -> Self {
        Checkpointer {
            cadence,
            identity,
            last_ops: ops_done,
            last_at: WallInstant::now(),
            written: 0,
        }
    }

    /// Writes a checkpoint at this operation boundary when one is due.
    pub(super) fn at_boundary(
        &mut self,
        sim: &Simulation,
        results: &Results,
        tally: &Tally,
        out_dir: &mut OutDir,
    ) -> Result<(), RunError> {
        let Some(c) = self.cadence else {
            return Ok(());
        };
        let ops = sim.progress().ops_done;
        let due = ops >= self.last_ops + c.every_ops.max(1)
            || (ops > self.last_ops && self.last_at.elapsed() >= c.every);
        if due {
            self.write_now(sim, results, tally, out_dir)?;
        }
        Ok(())
    }

    /// Whether this run writes checkpoints.
    pub(super) fn enabled(&self) -> bool {
        self.cadence.is_some()
    }

    /// Writes a checkpoint at this operation boundary, due or not (an operator stop by a signal);
    /// whether one was written (none when checkpoints are off or the simulation has no snapshot).
    pub(super) fn write_now(
        &mut self,
        sim: &Simulation,
        results: &Results,
        tally: &Tally,
        out_dir: &mut OutDir,
    ) -> Result<bool, RunError> {
        if self.cadence.is_none() {
            return Ok(false);
        }
        let ops = sim.progress().ops_done;
        let Some(snap) = sim.snapshot() else {
            return Ok(false);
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
        out_dir.record_open(&open_csvs(&header.csv_lengths))?;
        self.last_ops = ops;
        self.last_at = WallInstant::now();
        Ok(true)
    }
}

/// The CSVs with their lengths, as the marker lists files being appended to.
fn open_csvs(lengths: &[u64; 5]) -> Vec<(&'static str, u64)> {
    crate::checkpoint::CSV_FILES
        .iter()
        .copied()
        .zip(lengths.iter().copied())
        .collect()
}

/// Lists the CSVs in the marker as being appended to, as far as they are written now (their
/// header, or a resume's checkpoint), so a killed run's CSVs are recognised as its own.
pub(super) fn record_csvs(out_dir: &mut OutDir, results: &Results) -> Result<(), RunError> {
    Ok(out_dir.record_open(&open_csvs(&results.lengths()?))?)
}

/// Removes the checkpoint of a run that has ended (a finished run is not resumed), with any
/// temporary one a killed writer left.
pub(super) fn remove_checkpoint(dir: &Path) -> Result<(), RunError> {
    let _ = std::fs::remove_file(dir.join(format!("{}.tmp", crate::checkpoint::CHECKPOINT_FILE)));
    let cp = dir.join(crate::checkpoint::CHECKPOINT_FILE);
    match std::fs::remove_file(&cp) {
        Ok(()) => Ok(crate::checkpoint::sync_dir(dir)?),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(source) => Err(RunError::Io(PathError {
            action: crate::path_error::Action::Remove,
            path: cp,
            source,
        })),
    }
}
