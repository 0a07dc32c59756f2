//! The live view's hub: the state behind a lock, rendered once per change for every client, and
//! the pump thread that fills it from the run's channel.
//!
//! # Contract
//! - The run never takes the lock: it only offers updates to the channel ([`super::LiveFeed`]).
//! - A snapshot is rendered at most every [`RENDER_EVERY`] while updates come (and every
//!   [`CLOCK_EVERY`] while the run goes, for its clocks), and at once when the run ends; each
//!   rendering has a version, one higher than the last.
//! - The pump asks the run for a recorded make's trace at most every [`TRACE_EVERY`] (a flag the
//!   run reads when it records a make: [`crate::run::Observer::trace_wanted`]).
//! - A resumed run's earlier rows ([`Update::Earlier`]) are read from its files by the pump,
//!   outside the lock, before the updates that follow them.

use super::state::LiveState;
use super::{Update, CHANNEL_CAPACITY};
use crate::campaign::CampaignFile;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, SyncSender, TryRecvError};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// The least wall time between two renderings while updates come.
pub const RENDER_EVERY: Duration = Duration::from_millis(250);

/// A rendering at least this often while the run goes (its clocks move).
pub const CLOCK_EVERY: Duration = Duration::from_secs(1);

/// How often the pump drains the channel.
pub const DRAIN_EVERY: Duration = Duration::from_millis(20);

/// The least wall time between two asks for a recorded make's trace.
pub const TRACE_EVERY: Duration = Duration::from_millis(250);

struct Inner {
    state: LiveState,
    dirty: bool,
    version: u64,
    text: Arc<String>,
    rendered: Instant,
    /// Clients that have been sent the rendering of the ended run.
    final_sent: usize,
}

/// The state and its renderings (see the module docs).
pub struct Hub {
    inner: Mutex<Inner>,
    changed: Condvar,
    dropped: Arc<AtomicU64>,
    tx: Mutex<Option<SyncSender<Update>>>,
    dir: PathBuf,
    files: Vec<String>,
    can_stop: bool,
    /// Event-stream clients connected now.
    streams: AtomicUsize,
    /// Set to ask the run for the next recorded make's trace.
    trace_wanted: Arc<AtomicBool>,
}

impl Hub {
    /// A hub for a run of `campaign` writing into `dir`, and the receiving end of its channel;
    /// `can_stop`: whether this process runs it.
    pub fn new(
        campaign: &CampaignFile,
        dir: &Path,
        can_stop: bool,
    ) -> (Arc<Hub>, Option<Receiver<Update>>) {
        let (tx, rx) = mpsc::sync_channel(CHANNEL_CAPACITY);
        let files = crate::run::files_of(campaign)
            .into_iter()
            .filter(|f| f != crate::checkpoint::CHECKPOINT_FILE)
            .collect();
        let hub = Hub {
            inner: Mutex::new(Inner {
                state: LiveState::new(campaign, can_stop),
                dirty: true,
                version: 0,
                text: Arc::new(String::new()),
                rendered: Instant::now(),
                final_sent: 0,
            }),
            changed: Condvar::new(),
            dropped: Arc::new(AtomicU64::new(0)),
            tx: Mutex::new(Some(tx)),
            dir: dir.to_path_buf(),
            files,
            can_stop,
            streams: AtomicUsize::new(0),
            trace_wanted: Arc::new(AtomicBool::new(false)),
        };
        let hub = Arc::new(hub);
        hub.render();
        (hub, Some(rx))
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The sending end of the channel (handed out once; a second call gets a disconnected one).
    pub fn feed_sender(&self) -> SyncSender<Update> {
        let mut tx = self.tx.lock().unwrap_or_else(|e| e.into_inner());
        tx.take().unwrap_or_else(|| mpsc::sync_channel(1).0)
    }

    /// The count of updates the channel dropped.
    pub fn dropped(&self) -> Arc<AtomicU64> {
        Arc::clone(&self.dropped)
    }

    /// The flag that asks the run for a recorded make's trace (the pump sets it).
    pub fn trace_wanted(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.trace_wanted)
    }

    /// Whether `POST /stop` stops a run of this process.
    pub fn can_stop(&self) -> bool {
        self.can_stop
    }

    /// The run's directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Whether `name` is a result file the view serves.
    pub fn serves_file(&self, name: &str) -> bool {
        self.files.iter().any(|f| f == name)
    }

    /// Starts the pump thread: drains `rx` into the state and renders it.
    pub fn pump(self: &Arc<Self>, rx: Receiver<Update>) {
        let hub = Arc::clone(self);
        let spawned = std::thread::Builder::new()
            .name("live-pump".into())
            .spawn(move || hub.pump_loop(&rx));
        if let Err(e) = spawned {
            crate::errln!("warning: the live view cannot follow the run: {e}");
        }
    }

    /// Drains the channel every [`DRAIN_EVERY`], never waiting on it: a receiver parked on the
    /// channel would have every send of the run wake it.
    fn pump_loop(&self, rx: &Receiver<Update>) {
        let mut asked = Instant::now();
        loop {
            std::thread::sleep(DRAIN_EVERY);
            if asked.elapsed() >= TRACE_EVERY {
                asked = Instant::now();
                self.trace_wanted.store(true, Ordering::Relaxed);
            }
            let mut updates = Vec::new();
            let gone = loop {
                match rx.try_recv() {
                    Ok(u) => updates.push(u),
                    Err(TryRecvError::Empty) => break false,
                    Err(TryRecvError::Disconnected) => break true,
                }
            };
            self.apply(updates);
            self.render_if_due();
            if gone {
                self.render();
                return;
            }
        }
    }

    /// Takes in `updates` (rendered later: [`Hub::render_if_due`]); a resumed run's earlier rows
    /// ([`Update::Earlier`]) are read first, outside the lock.
    pub fn apply(&self, updates: impl IntoIterator<Item = Update>) {
        let mut all = Vec::new();
        for u in updates {
            if let Update::Earlier { dir, lengths, .. } = &u {
                all.extend(super::dir::earlier(dir, lengths));
            }
            all.push(u);
        }
        let mut inner = self.lock();
        for u in all {
            let finished = matches!(u, Update::Finished(_));
            inner.state.apply(u);
            inner.dirty = true;
            if finished {
                // The end is shown at once.
                let now = Instant::now();
                inner.rendered = now.checked_sub(CLOCK_EVERY).unwrap_or(now);
            }
        }
    }

    /// Renders when something changed and [`RENDER_EVERY`] has passed (or [`CLOCK_EVERY`] while
    /// the run goes), for the event-stream clients; with none, only the end is rendered (a
    /// request for `/state` renders for itself).
    pub fn render_if_due(&self) {
        let due = {
            let inner = self.lock();
            let since = inner.rendered.elapsed();
            let watched = self.streams.load(Ordering::SeqCst) > 0 || inner.state.finished();
            watched
                && ((inner.dirty && since >= RENDER_EVERY)
                    || (!inner.state.finished() && since >= CLOCK_EVERY))
        };
        if due {
            self.render();
        }
    }

    /// Renders the state now.
    pub fn render(&self) {
        let files: Vec<String> = self
            .files
            .iter()
            .filter(|f| self.dir.join(f).is_file())
            .cloned()
            .collect();
        let mut inner = self.lock();
        inner.state.set_files(files);
        let text = inner
            .state
            .snapshot(self.dropped.load(Ordering::Relaxed))
            .to_string();
        inner.text = Arc::new(text);
        inner.version += 1;
        inner.dirty = false;
        inner.rendered = Instant::now();
        drop(inner);
        self.changed.notify_all();
    }

    /// The latest rendering and its version.
    pub fn latest(&self) -> (u64, Arc<String>) {
        let inner = self.lock();
        (inner.version, Arc::clone(&inner.text))
    }

    /// Waits up to `timeout` for a rendering newer than `seen`; `None` when none came.
    pub fn newer_than(&self, seen: u64, timeout: Duration) -> Option<(u64, Arc<String>)> {
        let inner = self.lock();
        let (inner, _) = self
            .changed
            .wait_timeout_while(inner, timeout, |i| i.version <= seen)
            .unwrap_or_else(|e| e.into_inner());
        (inner.version > seen).then(|| (inner.version, Arc::clone(&inner.text)))
    }

    /// An event-stream client has come (`true`: the state is rendered for it) or gone (`false`).
    pub fn stream(&self, open: bool) {
        if open {
            self.streams.fetch_add(1, Ordering::SeqCst);
            self.render();
        } else {
            self.streams.fetch_sub(1, Ordering::SeqCst);
        }
        self.changed.notify_all();
    }

    /// A client has been sent the rendering `version`.
    pub fn sent(&self, version: u64) {
        let mut inner = self.lock();
        if inner.state.finished() && version == inner.version {
            inner.final_sent += 1;
            drop(inner);
            self.changed.notify_all();
        }
    }

    /// Starts the state again from nothing (`station serve`: the directory's run was replaced).
    pub fn reset(&self, campaign: &CampaignFile) {
        let mut inner = self.lock();
        inner.state = LiveState::new(campaign, self.can_stop);
        inner.dirty = true;
    }

    /// Whether the run has ended.
    pub fn finished(&self) -> bool {
        self.lock().state.finished()
    }

    /// Waits (at most `max`) until the ended run is rendered and every event-stream client has
    /// been sent it.
    pub fn linger(&self, max: Duration) {
        let deadline = Instant::now() + max;
        let mut inner = self.lock();
        loop {
            let done = inner.state.finished()
                && !inner.dirty
                && inner.final_sent >= self.streams.load(Ordering::SeqCst);
            let left = deadline.saturating_duration_since(Instant::now());
            if done || left.is_zero() {
                return;
            }
            inner = self
                .changed
                .wait_timeout(inner, left.min(Duration::from_millis(50)))
                .unwrap_or_else(|e| e.into_inner())
                .0;
        }
    }
}
