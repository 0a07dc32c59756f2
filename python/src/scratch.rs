//! Temporary result directories removed off the calling thread.
//!
//! A `run()` or `sweep()` without `out=` writes into a temporary directory that lives as long as
//! its `Run` or `Sweep`. Removing it (a dozen files for a campaign, thousands for a sweep) is file
//! system work the caller need not wait for: [`remove_later`] hands the path to one background
//! thread, which removes the directories in the order they come, without the GIL.
//! [`wait_removals`] blocks until the directories handed over so far are gone;
//! [`finish_removals`] blocks until every directory handed over is gone and makes every later
//! removal run at once where it is asked for; the package calls it at interpreter exit, so no
//! directory outlives the process that made it (unless the process is killed), whichever of the
//! exit's cleanups runs first.
//!
//! # Contract
//! - `remove_later` never blocks on the file system and never raises: a directory that cannot be
//!   removed (already gone, permissions) is left as it is, as `tempfile`'s cleanup leaves it.
//! - After `finish_removals` returns, every path handed over before the call has been removed or
//!   given up on, and `remove_later` removes before it returns.

use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::mpsc::{self, Sender};
use std::sync::{Condvar, Mutex, OnceLock};

/// The directories handed over and not yet removed, and the signal that the count fell.
struct Pending {
    count: Mutex<usize>,
    fell: Condvar,
}

/// The background remover: its queue and its count of pending directories.
struct Remover {
    queue: Mutex<Option<Sender<PathBuf>>>,
    pending: &'static Pending,
}

fn remover() -> &'static Remover {
    static REMOVER: OnceLock<Remover> = OnceLock::new();
    static PENDING: Pending = Pending {
        count: Mutex::new(0),
        fell: Condvar::new(),
    };
    REMOVER.get_or_init(|| {
        let (tx, rx) = mpsc::channel::<PathBuf>();
        let started = crate::background::spawn("contact-station-cleanup", move || {
            for dir in rx {
                let _ = std::fs::remove_dir_all(&dir);
                done(&PENDING);
            }
        });
        Remover {
            // Without a thread the queue is absent and each removal runs where it is asked for.
            queue: Mutex::new(started.then_some(tx)),
            pending: &PENDING,
        }
    })
}

fn done(p: &Pending) {
    let mut n = p.count.lock().unwrap_or_else(|e| e.into_inner());
    *n = n.saturating_sub(1);
    p.fell.notify_all();
}

/// Removes the directory `path` and everything in it on the background thread; returns at once.
#[pyfunction]
pub fn remove_later(py: Python<'_>, path: PathBuf) {
    if let Some(path) = hand_over(path) {
        py.detach(|| remove_now(path));
    }
}

/// Blocks, without the GIL, until every directory handed to [`remove_later`] so far is removed
/// (a benchmark's pause between calls; the background thread goes on taking new ones).
#[pyfunction]
pub fn wait_removals(py: Python<'_>) {
    py.detach(wait_all);
}

/// Blocks, without the GIL, until every directory handed to [`remove_later`] is removed; from
/// then on `remove_later` removes at once.
#[pyfunction]
pub fn finish_removals(py: Python<'_>) {
    let r = remover();
    // Dropping the sender ends the thread once it has drained the queue.
    drop(r.queue.lock().unwrap_or_else(|e| e.into_inner()).take());
    py.detach(wait_all);
}

/// Queues `path` for the background thread; the path back when there is no thread to take it.
fn hand_over(path: PathBuf) -> Option<PathBuf> {
    let r = remover();
    *r.pending.count.lock().unwrap_or_else(|e| e.into_inner()) += 1;
    let refused = {
        let queue = r.queue.lock().unwrap_or_else(|e| e.into_inner());
        match queue.as_ref() {
            Some(tx) => tx.send(path).err().map(|e| e.0),
            None => Some(path),
        }
    };
    refused
}

/// Removes a directory handed over that no thread took.
fn remove_now(path: PathBuf) {
    let _ = std::fs::remove_dir_all(&path);
    done(remover().pending);
}

/// Blocks until every directory handed over is removed or given up on.
fn wait_all() {
    let p = remover().pending;
    let mut n = p.count.lock().unwrap_or_else(|e| e.into_inner());
    while *n > 0 {
        n = p.fell.wait(n).unwrap_or_else(|e| e.into_inner());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_directory_handed_over_is_gone_once_the_removals_are_waited_for() {
        let top = std::env::temp_dir().join(format!("scratch-test-{}", std::process::id()));
        let dirs: Vec<PathBuf> = (0..20).map(|k| top.join(format!("d{k}"))).collect();
        for d in &dirs {
            std::fs::create_dir_all(d.join("sub")).unwrap();
            std::fs::write(d.join("sub/f.csv"), "a,b\n1,2\n").unwrap();
        }
        for d in &dirs {
            assert_eq!(
                hand_over(d.clone()),
                None,
                "the background thread takes every path"
            );
        }
        // A path that does not exist is given up on, not an error, and is counted off too.
        assert_eq!(hand_over(top.join("never-made")), None);
        wait_all();
        for d in &dirs {
            assert!(!d.exists(), "{} is still there", d.display());
        }
        std::fs::remove_dir_all(&top).unwrap();
    }
}
