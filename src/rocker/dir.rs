//! The output directory of `station rocker run|optimise`: the rules of `station run`
//! ([`crate::outdir`]): one command at a time (exit 4), a marker listing what it wrote, another
//! switch file's or command's results refused (exit 2) unless `--replace`, and no file removed or
//! overwritten that the station did not write.
//!
//! # Contract
//! - The identity in the marker is the command, the switch's name and a hash of the switch file's
//!   text: the same file run again replaces its own results, any other is another run's.

use super::file::SwitchFile;
use crate::errln;
use crate::outdir::{OutDir, OutDirError};
use std::path::Path;

/// The files `station rocker run` writes.
pub fn run_files() -> Vec<String> {
    let mut v: Vec<String> = ["runs.csv", "trajectory.csv", "summary.json"]
        .map(String::from)
        .to_vec();
    v.extend(super::plots::FIGURES.map(String::from));
    v.extend(super::plots_bounce::FIGURES.map(String::from));
    v
}

/// The files `station rocker optimise` writes.
pub fn optimise_files() -> Vec<String> {
    ["optimised.toml", "optimise.json"]
        .map(String::from)
        .to_vec()
}

/// What the marker of a rocker command on `f` names.
pub fn identity(f: &SwitchFile, optimise: bool) -> String {
    let hash = crate::marker::fnv1a(crate::marker::FNV_START, f.text().as_bytes());
    let cmd = if optimise { "optimise" } else { "run" };
    format!("rocker {cmd}: {} {hash:016x}", f.name)
}

/// Prepares `out` for the command; on refusal the message is printed and the exit code returned
/// (2 refused, 4 in use, 1 I/O).
pub fn prepare(
    f: &SwitchFile,
    out: &Path,
    replace: bool,
    optimise: bool,
    writes: &[String],
) -> Result<OutDir, u8> {
    OutDir::prepare_for(out, replace, &identity(f, optimise), writes).map_err(|e| {
        errln!("error: {e}");
        match e {
            OutDirError::Busy { .. } => 4,
            e if e.is_refusal() => 2,
            _ => 1,
        }
    })
}
