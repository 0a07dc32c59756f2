//! `contact_station._native`: the station's library (`contact_station`, the crate the `station` CLI
//! is built on) for the Python package of the same name.
//!
//! The Python side (`python/contact_station/`) is the public API; this module gives it the few
//! things only Rust can: campaign files read and checked as the CLI reads them (errors raise
//! `contact_station.CampaignError` with the CLI's file, line, key and message), runs on a thread
//! of their own with the GIL released (Ctrl-C presses the run's stop, progress goes to a
//! callable), sweep points run one at a time for another engine (a thread pool, Dask), the
//! result CSVs parsed into typed column buffers that become numpy arrays without a copy per cell
//! (after a run, ahead on the run's own thread while the caller builds DataFrames), and the
//! temporary result directories removed off the calling thread.
//!
//! # Contract
//! - Every run writes the files `station run` writes, into the directory it is given; the Python
//!   side reads them back, so its rows are the CLI's rows.
//! - No function holds the GIL while a campaign runs or a CSV is parsed.

use pyo3::prelude::*;

mod background;
mod csvparse;
mod errors;
mod json;
mod records;
mod rocker;
mod run;
mod scratch;
mod source;
mod sweep;
mod table;

/// The module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(source::toml_of_json, m)?)?;
    m.add_function(wrap_pyfunction!(source::default_campaign, m)?)?;
    m.add_function(wrap_pyfunction!(run::check, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(table::read_table, m)?)?;
    m.add_function(wrap_pyfunction!(table::read_records, m)?)?;
    m.add_function(wrap_pyfunction!(json::read_json, m)?)?;
    m.add_class::<table::Schema>()?;
    m.add_function(wrap_pyfunction!(scratch::remove_later, m)?)?;
    m.add_function(wrap_pyfunction!(scratch::wait_removals, m)?)?;
    m.add_function(wrap_pyfunction!(scratch::finish_removals, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_point, m)?)?;
    m.add_class::<sweep::SweepJob>()?;
    m.add_function(wrap_pyfunction!(rocker::rocker, m)?)?;
    Ok(())
}
