//! Where a run's events come from: the simulated station (the firmware in process or on a board
//! over the link), or real hardware in real time.

use super::{spec_of, RunError, RunOptions};
use crate::campaign::CampaignFile;
use station_sim::runner::{Polled, Simulation};

/// Where the events come from: the simulated station, or real hardware in real time.
pub(super) enum Source {
    Sim(Box<Simulation>),
    Hardware(Box<crate::hardware::runner::HardwareRun>),
    Board(Box<crate::board_run::BoardRun>),
}

impl Source {
    /// The next event or operation boundary; `None` when the campaign has ended.
    pub(super) fn poll_event(&mut self) -> Option<Polled> {
        match self {
            Source::Sim(s) => s.poll_event(),
            Source::Hardware(h) => h.next_event().map(Polled::Event),
            Source::Board(b) => b.next_event().map(Polled::Event),
        }
    }

    /// Presses the operator stop (it takes effect at the firmware's next poll).
    pub(super) fn stop(&mut self) {
        match self {
            Source::Sim(s) => s.stop(),
            Source::Hardware(h) => h.stop(),
            Source::Board(b) => b.stop(),
        }
    }

    /// The station's time now.
    pub(super) fn now(&self) -> station_core::time::Instant {
        match self {
            Source::Sim(s) => s.now(),
            Source::Hardware(h) => h.now(),
            Source::Board(b) => b.now(),
        }
    }

    /// Has the source read a recorded make's trace back when `wanted` is set (and clear it), for
    /// [`Source::take_live_trace`].
    pub(super) fn watch_traces(&mut self, wanted: std::sync::Arc<std::sync::atomic::AtomicBool>) {
        match self {
            Source::Sim(s) => s.watch_traces(wanted),
            Source::Hardware(h) => h.watch_traces(wanted),
            // Only the start, the records and the stop cross a board's own-peripherals link.
            Source::Board(_) => {}
        }
    }

    /// The latest trace read back for the watcher since the last call.
    pub(super) fn take_live_trace(&mut self) -> Option<station_sim::runner::LiveTrace> {
        match self {
            Source::Sim(s) => s.take_live_trace(),
            Source::Hardware(h) => h.take_live_trace(),
            Source::Board(_) => None,
        }
    }

    /// Operations done and planned.
    pub(super) fn progress(&self) -> station_sim::runner::Progress {
        match self {
            Source::Sim(s) => s.progress(),
            Source::Hardware(h) => h.progress(),
            Source::Board(b) => b.progress(),
        }
    }
}

/// The event source of a fresh run, and the QEMU process serving its firmware (kept alive by the
/// caller for the run).
pub(super) fn source(
    campaign: &CampaignFile,
    opts: &RunOptions,
) -> Result<(Source, Option<crate::firmware_target::Qemu>), RunError> {
    let spec = spec_of(campaign);
    if let Some(target) = &opts.hardware {
        let run = crate::hardware::runner::HardwareRun::connect(&spec.campaign, target)
            .map_err(|e| RunError::Hardware(e.to_string()))?;
        return Ok((Source::Hardware(Box::new(run)), None));
    }
    if let crate::firmware_target::FirmwareTarget::BoardPeripherals(_) = &opts.firmware {
        let link = crate::firmware_target::connect(&opts.firmware)
            .map_err(RunError::Link)?
            .ok_or_else(|| RunError::Link("no board link".into()))?;
        let run =
            crate::board_run::BoardRun::connect(&spec.campaign, link.0).map_err(RunError::Link)?;
        return Ok((Source::Board(Box::new(run)), None));
    }
    match crate::firmware_target::connect(&opts.firmware).map_err(RunError::Link)? {
        None => {
            let sim = Simulation::new(spec).map_err(|e| RunError::Setup(e.to_string()))?;
            Ok((Source::Sim(Box::new(sim)), None))
        }
        Some((link, qemu)) => {
            let sim = Simulation::remote(spec, link, true).map_err(|e| match e {
                station_sim::runner::SetupError::Link(e) => RunError::BoardStart(e),
                e => RunError::Setup(e.to_string()),
            })?;
            Ok((Source::Sim(Box::new(sim)), qemu))
        }
    }
}
