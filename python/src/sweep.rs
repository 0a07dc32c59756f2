//! Sweeps whose points another engine runs: the Python side's thread pool, or Dask workers.
//!
//! `SweepJob` opens the sweep's output directory ([`Sweep::open`]), hands out its points, and
//! writes the sweep's files from their outcomes ([`Sweep::finish`]); its stop ([`SweepJob::stop`])
//! stops every point running on its threads as Ctrl-C stops a run. [`sweep_point`] runs one
//! point from the sweep's text alone, so a worker on another process or machine needs nothing
//! else (it writes into the point's directory under `out`, which the workers share).

use crate::errors::sweep_error;
use crate::source::{Source, DICT_FILE};
use contact_station::outdir::OutDir;
use contact_station::stop::{watch, Control};
use contact_station::sweep::{Outcome, Sweep};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// A sweep being run: the sweep, its locked output directory and the stop its points share.
#[pyclass(frozen, module = "contact_station._native")]
pub struct SweepJob {
    sweep: Sweep,
    out: Mutex<Option<OutDir>>,
    dir: PathBuf,
    positions: bool,
    control: Arc<Control>,
}

fn load(py: Python<'_>, source: &Source) -> PyResult<Sweep> {
    let r = match source {
        Source::Path(p) => Sweep::load(p),
        Source::Text(t) => Sweep::parse(t, DICT_FILE),
        Source::Default => return Err(PyValueError::new_err("a sweep needs a sweep file")),
    };
    r.map_err(|e| sweep_error(py, &e, source.positions()))
}

#[pymethods]
impl SweepJob {
    /// Reads the sweep and opens `out` for it (`replace`: `--replace`).
    #[new]
    #[pyo3(signature = (path, text, out, replace))]
    fn new(
        py: Python<'_>,
        path: Option<PathBuf>,
        text: Option<String>,
        out: PathBuf,
        replace: bool,
    ) -> PyResult<SweepJob> {
        let source = Source::of(path, text)?;
        let sweep = load(py, &source)?;
        let dir = sweep
            .open(&out, replace)
            .map_err(|e| sweep_error(py, &e, true))?;
        Ok(SweepJob {
            sweep,
            out: Mutex::new(Some(dir)),
            dir: out,
            positions: source.positions(),
            control: Arc::new(Control::default()),
        })
    }

    /// The sweep file's text and name, for workers ([`sweep_point`]).
    #[getter]
    fn text(&self) -> (String, String) {
        (self.sweep.text.clone(), self.sweep.file.clone())
    }

    /// The points: `[(index, directory, settings)]`, settings as the sweep.csv row names them.
    fn points(&self) -> Vec<(usize, String, String)> {
        self.sweep
            .points
            .iter()
            .map(|p| {
                let name = contact_station::sweep::point_name(p);
                (p.index, name, p.label())
            })
            .collect()
    }

    /// Runs point `index` into its directory (GIL released); its outcome as JSON. Once the
    /// sweep's stop is pressed the point ends at its next operation boundary with its results
    /// up to there, as a run does at Ctrl-C.
    fn run_point(&self, py: Python<'_>, index: usize) -> PyResult<String> {
        let r = py.detach(|| {
            let _watched = watch(self.control.clone());
            self.sweep.run_one(index, &self.dir, false)
        });
        let outcome = r.map_err(|e| sweep_error(py, &e, self.positions))?;
        serde_json::to_string(&outcome).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Writes the sweep's files from the points' outcomes (JSON, grid order) and releases the
    /// directory.
    fn finish(&self, py: Python<'_>, outcomes: Vec<String>, wall_time_s: f64) -> PyResult<()> {
        let done = outcomes
            .iter()
            .map(|s| serde_json::from_str::<Outcome>(s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| PyValueError::new_err(format!("a point's outcome: {e}")))?;
        let mut guard = self
            .out
            .lock()
            .map_err(|_| PyValueError::new_err("poisoned"))?;
        let mut out = guard
            .take()
            .ok_or_else(|| PyValueError::new_err("the sweep is finished already"))?;
        let r = py.detach(|| self.sweep.finish(&mut out, &done, wall_time_s));
        r.map(|_| ()).map_err(|e| sweep_error(py, &e, true))
    }

    /// Presses the stop of every point running or still to run on this job.
    fn stop(&self) {
        self.control.press_stop();
    }

    /// Releases the directory without writing the sweep's files (a sweep given up).
    fn close(&self) {
        if let Ok(mut g) = self.out.lock() {
            g.take();
        }
    }
}

/// Runs point `index` of the sweep with `text` (its file named `file`) into its directory under
/// `out`; its outcome as JSON. For a worker that has only the sweep's text.
#[pyfunction]
pub fn sweep_point(
    py: Python<'_>,
    text: String,
    file: String,
    index: usize,
    out: PathBuf,
) -> PyResult<String> {
    let r = py.detach(move || {
        let sweep = Sweep::parse(&text, &file)?;
        sweep.run_one(index, &out, false)
    });
    let outcome = r.map_err(|e| sweep_error(py, &e, true))?;
    serde_json::to_string(&outcome).map_err(|e| PyValueError::new_err(e.to_string()))
}
