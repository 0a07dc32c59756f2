//! A run's result files parsed ahead on another thread, while the caller turns the ones already
//! parsed into DataFrames: after `run()` the tables are parsed (Rust, no GIL) on one core while
//! pandas assembles them on the other.
//!
//! A [`Plan`] names the files to parse, in the order they are likely to be asked for: the tables
//! with their schemas, then `summary.json` (its bytes), then the kept traces (`trace_<op>.csv`,
//! as rows). `run` carries it out on the run's own thread once the run has ended (that core is
//! awake and its caches hold the files just written; a new thread can wait a millisecond to be
//! scheduled), and hands back a [`Prefetch`]; one made from Python starts a thread of its own.
//! The files are taken one after another;
//! [`Prefetch::take`] hands over a file's parse: at once when the thread has done it, after a wait
//! when the thread is on it, and parsed by the caller (without the GIL) when the thread has not
//! reached it yet, so asking out of order never waits for files that were not asked for.
//!
//! # Contract
//! - `take` returns exactly what `read_table`, `read_records` or reading the file's bytes return,
//!   and raises what they raise.
//! - A file larger than the limit is left to the caller (its parse then uses every core, as
//!   `read_table`'s does), so the thread never holds a large parse nobody asked for.
//! - Each file is parsed at most once; a file taken twice, or not among the prefetched ones,
//!   raises `KeyError` (the caller reads it itself).
//! - Dropping the `Prefetch` stops the thread after the file it is on.

use crate::csvparse::{parse_file, Kind, Parsed};
use crate::table::{records_of_file, records_out, table_of, ParsedRecords, Schema};
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};

/// How a file is parsed.
enum What {
    Table(HashMap<String, Kind>),
    Records(HashMap<String, Kind>),
    Bytes,
}

/// A parsed file.
enum Ready {
    Table(Parsed),
    Records(ParsedRecords),
    Bytes(Vec<u8>),
}

/// Where a file's parse stands.
enum Slot {
    Pending,
    Claimed,
    Done(Result<Ready, String>),
    Taken,
}

struct Item {
    name: String,
    path: PathBuf,
    what: What,
}

/// The files, where each one's parse stands, and the signal that one changed.
pub struct Shared {
    items: Vec<Item>,
    slots: Mutex<Vec<Slot>>,
    changed: Condvar,
    dropped: AtomicBool,
    limit: u64,
}

impl Shared {
    fn slots(&self) -> MutexGuard<'_, Vec<Slot>> {
        self.slots.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn parse(&self, k: usize) -> Result<Ready, String> {
        let item = &self.items[k];
        let name = || item.path.display().to_string();
        match &item.what {
            What::Table(kinds) => {
                parse_file(&item.path, |n| kinds.get(n).copied()).map(Ready::Table)
            }
            What::Records(kinds) => records_of_file(&item.path, kinds).map(Ready::Records),
            What::Bytes => std::fs::read(&item.path)
                .map(Ready::Bytes)
                .map_err(|e| format!("{}: cannot read the file: {e}", name())),
        }
    }

    /// The thread's work: each pending file in turn, skipping those over the limit.
    pub fn work(&self) {
        for k in 0..self.items.len() {
            if self.dropped.load(Ordering::Relaxed) {
                return;
            }
            let small = std::fs::metadata(&self.items[k].path).is_ok_and(|m| m.len() <= self.limit);
            {
                let mut slots = self.slots();
                if !small || !matches!(slots[k], Slot::Pending) {
                    continue;
                }
                slots[k] = Slot::Claimed;
            }
            let r = self.parse(k);
            self.slots()[k] = Slot::Done(r);
            self.changed.notify_all();
        }
    }

    /// File `k`'s parse, waiting for the thread or parsing it here as its slot says.
    fn take(&self, k: usize) -> Option<Result<Ready, String>> {
        let mut slots = self.slots();
        loop {
            match std::mem::replace(&mut slots[k], Slot::Taken) {
                Slot::Done(r) => return Some(r),
                Slot::Claimed => {
                    slots[k] = Slot::Claimed;
                    slots = self.changed.wait(slots).unwrap_or_else(|e| e.into_inner());
                }
                Slot::Pending => {
                    drop(slots);
                    return Some(self.parse(k));
                }
                Slot::Taken => return None,
            }
        }
    }
}

/// What to parse ahead in a run's directory.
pub struct Plan {
    tables: Vec<(String, HashMap<String, Kind>)>,
    traces: HashMap<String, Kind>,
    limit: u64,
}

impl Plan {
    /// From Python's arguments (see [`Prefetch::new`]).
    pub fn of(tables: Vec<(String, PyRef<'_, Schema>)>, traces: &Schema, limit_bytes: u64) -> Plan {
        Plan {
            tables: tables
                .into_iter()
                .map(|(name, s)| (name, s.kinds.clone()))
                .collect(),
            traces: traces.kinds.clone(),
            limit: limit_bytes,
        }
    }

    /// The work for `dir`: its files listed now, none parsed yet ([`Shared::work`] parses them).
    pub fn start(self, dir: &Path) -> Arc<Shared> {
        let item = |name: String, what| Item {
            path: dir.join(&name),
            name,
            what,
        };
        let mut items: Vec<Item> = self
            .tables
            .into_iter()
            .map(|(name, kinds)| item(name, What::Table(kinds)))
            .collect();
        items.push(item("summary.json".into(), What::Bytes));
        let mut kept: Vec<(u64, String)> = std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter_map(|e| {
                let name = e.file_name().into_string().ok()?;
                let op = name.strip_prefix("trace_")?.strip_suffix(".csv")?;
                Some((op.parse().ok()?, name))
            })
            .collect();
        kept.sort();
        for (_, name) in kept {
            items.push(item(name, What::Records(self.traces.clone())));
        }
        Arc::new(Shared {
            slots: Mutex::new(items.iter().map(|_| Slot::Pending).collect()),
            items,
            changed: Condvar::new(),
            dropped: AtomicBool::new(false),
            limit: self.limit,
        })
    }
}

/// The result files of a run, parsed ahead on another thread.
#[pyclass(module = "contact_station._native")]
pub struct Prefetch {
    shared: Arc<Shared>,
}

impl Prefetch {
    /// The handle of work that another thread does ([`Shared::work`]).
    pub fn of(shared: Arc<Shared>) -> Prefetch {
        Prefetch { shared }
    }
}

#[pymethods]
impl Prefetch {
    /// Starts parsing, in `dir`, on a thread of its own: the `tables` (file name and schema) in
    /// their order, then `summary.json`, then every `trace_<op>.csv` by operation with the
    /// `traces` schema; files larger than `limit_bytes` are left to whoever asks for them.
    #[new]
    fn new(
        dir: PathBuf,
        tables: Vec<(String, PyRef<'_, Schema>)>,
        traces: PyRef<'_, Schema>,
        limit_bytes: u64,
    ) -> Prefetch {
        let shared = Plan::of(tables, &traces, limit_bytes).start(&dir);
        let worker = shared.clone();
        // Without a thread every file is parsed by whoever asks for it.
        let _ = std::thread::Builder::new()
            .name("contact-station-prefetch".into())
            .spawn(move || worker.work());
        Prefetch { shared }
    }

    /// The parse of the file `name`, as `read_table` (a table), `read_records` (a trace) or the
    /// file's bytes (`summary.json`) give it; `KeyError` when it is not prefetched or was taken.
    fn take<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let missing = || PyKeyError::new_err(name.to_string());
        let k = self
            .shared
            .items
            .iter()
            .position(|i| i.name == name)
            .ok_or_else(missing)?;
        let shared = &self.shared;
        let ready = py.detach(|| shared.take(k)).ok_or_else(missing)?;
        match ready.map_err(PyValueError::new_err)? {
            Ready::Table(parsed) => {
                let none = HashMap::new();
                let kinds = match &shared.items[k].what {
                    What::Table(kinds) => kinds,
                    _ => &none,
                };
                Ok(table_of(py, parsed, kinds)?.into_pyobject(py)?.into_any())
            }
            Ready::Records(r) => Ok(records_out(py, r)?.into_pyobject(py)?.into_any()),
            Ready::Bytes(b) => Ok(PyBytes::new(py, &b).into_any()),
        }
    }

    /// The names of the files it parses, in order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.shared.items.iter().map(|i| i.name.clone()).collect()
    }
}

impl Drop for Prefetch {
    fn drop(&mut self) {
        self.shared.dropped.store(true, Ordering::Relaxed);
    }
}
