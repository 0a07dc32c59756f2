//! `check` and `run`: a campaign checked, or run on a thread of its own while the calling thread
//! watches for Ctrl-C and reports progress, with the GIL released between looks.

use crate::errors::run_error;
use crate::prefetch::{Plan, Prefetch, Shared};
use crate::source::Source;
use crate::table::Schema;
use contact_station::exit::Exit;
use contact_station::run::{Cadence, RunOptions};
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
/// `replace`: `--replace`): whether Ctrl-C stopped it, and, with `prefetch = (tables, traces,
/// limit_bytes)`, the [`Prefetch`] of its files, which the run's thread goes on to parse once the
/// run has ended. `progress(done, total)` is called every 50 ms; an exception it raises stops the
/// run and is raised once the results are written.
#[pyfunction]
#[pyo3(signature = (path, text, seed, out, replace, progress=None, prefetch=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn run<'py>(
    py: Python<'py>,
    path: Option<PathBuf>,
    text: Option<String>,
    seed: Option<u64>,
    out: PathBuf,
    replace: bool,
    progress: Option<Bound<'py, PyAny>>,
    prefetch: Option<(Vec<(String, PyRef<'py, Schema>)>, PyRef<'py, Schema>, u64)>,
) -> PyResult<(bool, Option<Prefetch>)> {
    let source = Source::of(path, text)?;
    let mut campaign = source.campaign(py)?;
    if let Some(s) = seed {
        campaign.seed = s;
    }
    let plan = prefetch.map(|(tables, traces, limit)| Plan::of(tables, &traces, limit));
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
    let (tx, rx) = mpsc::channel::<Ended>();
    std::thread::Builder::new()
        .name("station-run".into())
        .spawn(move || {
            let _watched = watch(watched);
            // The error as its message and exit code: a run's error need not be Send.
            let r = contact_station::run::run(&campaign, &opts)
                .map(|_| ())
                .map_err(|e| (e.to_string(), Exit::from(&e).code()));
            let ahead = plan.filter(|_| r.is_ok()).map(|p| p.start(&opts.out));
            let _ = tx.send((r, ahead.clone()));
            // The thread that ran the campaign parses its files while the caller builds frames.
            // It yields first: the scheduler tends to wake the caller on this thread's core, and
            // the caller must not wait behind the parse for a core of its own.
            if let Some(work) = ahead {
                std::thread::yield_now();
                work.work();
            }
        })
        .map_err(|e| run_error(py, format!("cannot start the run's thread: {e}"), 1))?;
    let (interrupted, failure, ended) = watch_run(py, &control, rx, progress.as_ref());
    // A thread that ends without a word has panicked.
    let (result, ahead) =
        ended.ok_or_else(|| run_error(py, "the run panicked (a bug in station)".into(), 1))?;
    if let Some(e) = failure {
        return Err(e);
    }
    match result {
        Ok(()) => Ok((interrupted, ahead.map(Prefetch::of))),
        Err((message, exit)) => Err(run_error(py, message, exit)),
    }
}

/// What the run's thread sends when the run has ended: its result (the error as its message
/// and exit code) and the parse ahead it goes on with.
type Ended = (Result<(), (String, u8)>, Option<Arc<Shared>>);

/// Waits for the run that signals on `rx`, looking for Ctrl-C and reporting progress every
/// [`LOOK_EVERY`] with the GIL held only for the look: whether Ctrl-C pressed the stop, the
/// exception the progress callable raised (which pressed it too), and what the run's thread sent
/// (`None` when it ended without a word).
fn watch_run<T: Send>(
    py: Python<'_>,
    control: &Control,
    rx: mpsc::Receiver<T>,
    progress: Option<&Bound<'_, PyAny>>,
) -> (bool, Option<PyErr>, Option<T>) {
    let mut interrupted = false;
    let mut failure: Option<PyErr> = None;
    let mut rx = Some(rx);
    loop {
        let waiting = rx.take().expect("the receiver is put back after each wait");
        let (ended, waiting) = py.detach(move || {
            let r = waiting.recv_timeout(LOOK_EVERY);
            (r, waiting)
        });
        rx = Some(waiting);
        match ended {
            Ok(sent) => return (interrupted, failure, Some(sent)),
            Err(mpsc::RecvTimeoutError::Disconnected) => return (interrupted, failure, None),
            Err(mpsc::RecvTimeoutError::Timeout) => {}
        }
        if control.stop_pressed() {
            continue;
        }
        if py.check_signals().is_err() {
            // Ctrl-C: the run stops at its next operation boundary and writes its results.
            interrupted = true;
            control.press_stop();
        } else if let Some(cb) = progress {
            let (done, total) = control.progress();
            if let Err(e) = cb.call1((done, total)) {
                // Ctrl-C while the callable ran is Ctrl-C all the same.
                if e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) {
                    interrupted = true;
                } else {
                    failure = Some(e);
                }
                control.press_stop();
            }
        }
    }
}
