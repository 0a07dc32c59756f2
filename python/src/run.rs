//! `check` and `run`: a campaign checked, or run on a thread of its own while the calling thread
//! watches for Ctrl-C and reports progress, with the GIL released between looks.

use crate::errors::run_error;
use crate::source::Source;
use contact_station::exit::Exit;
use contact_station::run::{Cadence, Observer, RunOptions};
use contact_station::stop::{watch, Control};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::mpsc;
use std::sync::Arc;
use std::time::Duration;

/// How often the calling thread looks for Ctrl-C and reports progress while a run goes on.
const LOOK_EVERY: Duration = Duration::from_millis(50);

/// Checks a campaign as `station check` does: its name, operations and plan, or
/// `CampaignError`.
#[pyfunction]
#[pyo3(signature = (path=None, text=None))]
pub fn check<'py>(
    py: Python<'py>,
    path: Option<PathBuf>,
    text: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let source = Source::of(path, text)?;
    let c = source.campaign(py)?;
    let d = PyDict::new(py);
    d.set_item("name", &c.name)?;
    d.set_item("seed", c.seed)?;
    d.set_item("operations", c.total_operations())?;
    let exp2 = c.experiment() == contact_station::campaign::ExperimentKind::Exp2;
    d.set_item("experiment", if exp2 { "exp2" } else { "exp1" })?;
    if let Ok(plan) = c.description().plan() {
        d.set_item("plan", contact_station::run::describe_plan(&plan, exp2))?;
    }
    if let Some(limits) = contact_station::campaign::describe_limits(&c.limits) {
        d.set_item("limits", limits)?;
    }
    Ok(d)
}

/// Runs a campaign into `out` as `station run CAMPAIGN --out OUT [--seed N]` does (with
/// `replace`: `--replace`); whether Ctrl-C stopped it. `progress(done, total)` is called every
/// 50 ms; an exception it raises stops the run and is raised once the results are written.
/// `tables()` is called once, as soon as every row is written (the CSVs and kept traces are
/// complete), while the run goes on to draw its plots and write its summary: the caller reads
/// the tables on this thread while the run's thread draws.
#[pyfunction]
#[pyo3(signature = (path, text, seed, out, replace, progress=None, tables=None))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    path: Option<PathBuf>,
    text: Option<String>,
    seed: Option<u64>,
    out: PathBuf,
    replace: bool,
    progress: Option<Bound<'_, PyAny>>,
    tables: Option<Bound<'_, PyAny>>,
) -> PyResult<bool> {
    let source = Source::of(path, text)?;
    let mut campaign = source.campaign(py)?;
    if let Some(s) = seed {
        campaign.seed = s;
    }
    let opts = RunOptions {
        out,
        progress: false,
        table: false,
        replace,
        hardware: None,
        // As `station run`'s defaults: a stopped run can be resumed with `station run --resume`.
        checkpoints: Some(Cadence {
            every_ops: 100_000,
            every: Duration::from_secs(5),
        }),
        firmware: contact_station::firmware_target::FirmwareTarget::Native,
    };
    let control = Arc::new(Control::default());
    let watched = control.clone();
    let (tx, rx) = mpsc::channel::<Said>();
    let rows_tx = tables.is_some().then(|| tx.clone());
    let worker = std::thread::Builder::new()
        .name("station-run".into())
        .spawn(move || {
            let _watched = watch(watched);
            let mut rows = rows_tx.map(RowsWritten);
            let observer = rows.as_mut().map(|o| o as &mut dyn Observer);
            // The error as its message and exit code: a run's error need not be Send.
            let r = contact_station::run::run_observed(&campaign, &opts, observer)
                .map(|_| ())
                .map_err(|e| (e.to_string(), Exit::from(&e).code()));
            let _ = tx.send(Said::Ended);
            r
        })
        .map_err(|e| run_error(py, format!("cannot start the run's thread: {e}"), 1))?;
    let looks = Looks {
        control: &control,
        progress: progress.as_ref(),
        tables: tables.as_ref(),
    };
    let (interrupted, failure) = looks.watch(py, rx);
    let ended = py.detach(move || worker.join());
    let result =
        ended.map_err(|_| run_error(py, "the run panicked (a bug in station)".into(), 1))?;
    if let Some(e) = failure {
        return Err(e);
    }
    match result {
        Ok(()) => Ok(interrupted),
        Err((message, exit)) => Err(run_error(py, message, exit)),
    }
}

/// What the run's thread tells the caller.
enum Said {
    /// Every row is written ([`Observer::tables_written`]); the CPU the run's thread is on.
    Rows(Option<usize>),
    /// The run has ended.
    Ended,
}

/// The observer that tells the caller when every row is written.
struct RowsWritten(mpsc::Sender<Said>);

impl Observer for RowsWritten {
    fn tables_written(&mut self) {
        let _ = self.0.send(Said::Rows(crate::background::current_cpu()));
    }
}

/// What the caller looks at while the run goes on: the stop, the progress callable and the
/// callable told when every row is written.
struct Looks<'a, 'py> {
    control: &'a Control,
    progress: Option<&'a Bound<'py, PyAny>>,
    tables: Option<&'a Bound<'py, PyAny>>,
}

impl Looks<'_, '_> {
    /// Waits for the run that reports on `rx`, looking for Ctrl-C and reporting progress every
    /// [`LOOK_EVERY`] with the GIL held only for the look: whether Ctrl-C pressed the stop, and
    /// the exception a callable raised (which pressed it too).
    fn watch(&self, py: Python<'_>, rx: mpsc::Receiver<Said>) -> (bool, Option<PyErr>) {
        let mut interrupted = false;
        let mut failure: Option<PyErr> = None;
        let mut rx = Some(rx);
        loop {
            let waiting = rx.take().expect("the receiver is put back after each wait");
            let (said, waiting) = py.detach(move || (waiting.recv_timeout(LOOK_EVERY), waiting));
            rx = Some(waiting);
            let call = match said {
                Ok(Said::Ended) | Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return (interrupted, failure)
                }
                Ok(Said::Rows(cpu)) => self.tables.map(|f| {
                    // Woken on the run's CPU, this thread would read while the run waits (or the
                    // other way round) until the scheduler rebalances: it reads elsewhere.
                    let _away = cpu.and_then(crate::background::AwayFrom::cpu);
                    f.call0()
                }),
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if self.control.stop_pressed() {
                        continue;
                    }
                    if py.check_signals().is_err() {
                        // Ctrl-C: the run stops at its next operation boundary and writes its
                        // results.
                        interrupted = true;
                        self.control.press_stop();
                        continue;
                    }
                    let (done, total) = self.control.progress();
                    self.progress.map(|f| f.call1((done, total)))
                }
            };
            if let Some(Err(e)) = call {
                // Ctrl-C while a callable ran is Ctrl-C all the same.
                if e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) {
                    interrupted = true;
                } else if failure.is_none() {
                    failure = Some(e);
                }
                self.control.press_stop();
            }
        }
    }
}
