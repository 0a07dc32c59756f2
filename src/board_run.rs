//! `station run FILE --firmware serial:DEVICE --board-peripherals`: a board that drives the real
//! rig with its own peripherals (`ports/nucleo-f446re`, the glue of `station_board`). Only the
//! campaign's start, the records and the operator's stop cross the link
//! (`station_board::link`); the board keeps its own time.
//!
//! Gives the same [`SimEvent`]s as the simulation, without the rig's truth and traces (a real
//! rig has none), so `station run` writes the same result files.
//!
//! # Contract
//! - Records are handed out in the order the board wrote them; after [`SimEvent::Finished`],
//!   `None`. A lost link ends the run with [`BoardRun::link_error`] set.
//! - A stop signal ([`crate::stop`]) is the operator's stop at once: the next answer carries it.

use crate::hardware::stream::event_of;
use station_board::host::{BoardHost, FromBoard};
use station_board::link::Beat;
use station_core::record::FrameDecoder;
use station_core::spec::CampaignSpec;
use station_link::msg::{PollResult, Start};
use station_sim::remote::Transport;
use station_sim::runner::{FinishStatus, Progress, SimEvent};
use station_time::Instant;
use std::collections::VecDeque;

/// A campaign running on a board with its own peripherals.
pub struct BoardRun {
    host: BoardHost<Box<dyn Transport>>,
    decoder: FrameDecoder,
    staged: VecDeque<SimEvent>,
    beat: Option<Beat>,
    stop_mm: f64,
    done: bool,
    error: Option<String>,
    stop_sent: bool,
}

impl std::fmt::Debug for BoardRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BoardRun")
            .field("board", &self.host.board)
            .field("done", &self.done)
            .finish_non_exhaustive()
    }
}

impl BoardRun {
    /// Sends `spec` to the board at the other end of `link` and waits until it is ready.
    pub fn connect(spec: &CampaignSpec, link: Box<dyn Transport>) -> Result<BoardRun, String> {
        let first = crate::hardware::stream::single_stop(spec)?;
        let spec = spec.with_capacity().map_err(|e| format!("{e}"))?;
        let start = Start {
            spec,
            measure: false,
        };
        let host = BoardHost::connect(link, &start).map_err(|e| e.to_string())?;
        if let Some(ops) = host.resumed {
            eprintln!(
                "the board resumed the campaign from its stored position: {ops} operations done"
            );
        }
        Ok(BoardRun {
            host,
            decoder: FrameDecoder::new(),
            staged: VecDeque::new(),
            beat: None,
            stop_mm: first,
            done: false,
            error: None,
            stop_sent: false,
        })
    }

    /// The board's campaign time, as its last beat said.
    pub fn now(&self) -> Instant {
        self.beat.map_or(Instant::ZERO, |b| b.now)
    }

    /// Operations done and planned, as the board's last beat said.
    pub fn progress(&self) -> Progress {
        let r = self.beat.map(|b| b.report);
        Progress {
            ops_done: r.map_or(0, |r| r.ops_done),
            ops_total: r.map_or(0, |r| r.ops_total),
        }
    }

    /// Presses the operator's stop (the board's next poll drives every output safe).
    pub fn stop(&mut self) {
        self.host.stop();
    }

    /// Why the link failed, when it did.
    pub fn link_error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// The next event; `None` once the campaign has ended.
    pub fn next_event(&mut self) -> Option<SimEvent> {
        loop {
            if let Some(ev) = self.staged.pop_front() {
                return Some(ev);
            }
            if self.done {
                return None;
            }
            if crate::stop::requested() && !self.stop_sent {
                self.stop_sent = true;
                self.host.stop();
            }
            match self.host.receive() {
                Ok(FromBoard::Record(frame)) => self.decode(&frame),
                Ok(FromBoard::Beat(b)) => self.beat = Some(b),
                Ok(FromBoard::Ended(b)) => {
                    self.beat = Some(b);
                    self.done = true;
                    self.staged.push_back(SimEvent::Finished(finish_of(&b)));
                }
                Err(e) => {
                    self.error = Some(e.to_string());
                    self.done = true;
                    let fault = station_core::fault::Fault::OperatorStop;
                    self.staged
                        .push_back(SimEvent::Finished(FinishStatus::Stopped(fault)));
                }
            }
        }
    }

    fn decode(&mut self, frame: &[u8]) {
        let mut rest = frame;
        while let Some(r) = self.decoder.next_record(&mut rest) {
            if let Some(ev) = r.ok().and_then(|r| event_of(r, self.stop_mm)) {
                self.staged.push_back(ev);
            }
        }
    }
}

/// How the board's campaign ended, from its last beat.
fn finish_of(b: &Beat) -> FinishStatus {
    match b.report.result {
        Some(PollResult::Fault(f)) => FinishStatus::Stopped(f.into()),
        _ => match b.report.fault {
            Some(f) => FinishStatus::Stopped(f.into()),
            None => FinishStatus::Completed,
        },
    }
}
