//! The progress bar on stderr (`RunOptions::progress`; hidden anyway when stderr is not a
//! terminal) and the notes printed beside it; the run's [`Observer`] is told the events and the
//! progress with it, and the status file ([`super::status`]) is written beside it.

use super::print::hms;
use super::source::Source;
use super::status::StatusFile;
use super::{Observer, RunProgress};
use crate::errln;
use std::time::Instant as WallInstant;

/// The bar of a run, redrawn at most every 100 ms of wall time, and its observer.
pub(super) struct Progress<'o> {
    bar: Option<indicatif::ProgressBar>,
    /// Whether notes go to stderr when there is no bar.
    notes: bool,
    last_tick: WallInstant,
    observer: Option<&'o mut dyn Observer>,
    last_observed: WallInstant,
    status: StatusFile,
}

/// How often the observer is told where the run is.
const OBSERVE_EVERY_MS: u128 = 50;

impl<'o> Progress<'o> {
    /// A bar over the operations of `source` when `shown`; `observer` watches (the source reads
    /// traces back when its flag is set); `status` is the run's status file.
    pub(super) fn new(
        shown: bool,
        source: &mut Source,
        observer: Option<&'o mut dyn Observer>,
        status: StatusFile,
    ) -> Self {
        if let Some(wanted) = observer.as_deref().and_then(|o| o.trace_wanted()) {
            source.watch_traces(wanted);
        }
        let bar = shown.then(|| {
            let bar = indicatif::ProgressBar::new(source.progress().ops_total);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} ops  {msg}  elapsed {elapsed}  left ~{eta}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            bar
        });
        Progress {
            bar,
            notes: shown,
            last_tick: WallInstant::now(),
            observer,
            last_observed: WallInstant::now(),
            status,
        }
    }

    /// Shows the observer an event (before its rows are written).
    pub(super) fn observe(&mut self, event: &station_sim::runner::SimEvent) {
        if let Some(o) = self.observer.as_deref_mut() {
            o.event(event);
        }
    }

    /// Shows the observer a trace read back for it.
    pub(super) fn observe_trace(&mut self, trace: &station_sim::runner::LiveTrace) {
        if let Some(o) = self.observer.as_deref_mut() {
            o.trace(trace);
        }
    }

    /// Reports the progress to the thread's [`crate::stop::Control`], tells the observer (and the
    /// status file) where the run is every 50 ms, and redraws the bar when 100 ms have passed
    /// since the last time.
    pub(super) fn tick(&mut self, source: &Source) {
        let p = source.progress();
        crate::stop::report(p.ops_done, p.ops_total);
        if self.last_observed.elapsed().as_millis() >= OBSERVE_EVERY_MS {
            self.last_observed = WallInstant::now();
            let at = RunProgress {
                ops_done: p.ops_done,
                ops_total: p.ops_total,
                simulated_s: source.now().since_epoch().as_secs_f64(),
            };
            self.status.tick(at);
            if let Some(o) = self.observer.as_deref_mut() {
                o.progress(at);
            }
        }
        let Some(bar) = &self.bar else { return };
        if self.last_tick.elapsed().as_millis() < 100 {
            return;
        }
        self.last_tick = WallInstant::now();
        bar.set_position(source.progress().ops_done);
        bar.set_message(format!(
            "simulated {}",
            hms(source.now().since_epoch().as_secs_f64())
        ));
    }

    /// Prints a note above the bar (on stderr without one, when progress is shown).
    pub(super) fn note(&self, note: String) {
        match &self.bar {
            Some(bar) => bar.println(note),
            None if self.notes => errln!("{note}"),
            None => {}
        }
    }

    /// Clears the bar at the end of the run and removes the status file; tells the observer
    /// where the run ended and that its rows are all written.
    pub(super) fn finish(&mut self, source: &Source) {
        self.status.remove();
        if let Some(o) = self.observer.as_deref_mut() {
            o.progress(RunProgress {
                ops_done: source.progress().ops_done,
                ops_total: source.progress().ops_total,
                simulated_s: source.now().since_epoch().as_secs_f64(),
            });
            o.tables_written();
        }
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
