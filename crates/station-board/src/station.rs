//! The board's main loop: the machine polled on the board's own clock, asleep between polls
//! until its wake, a contact edge or another peripheral event; the campaign position saved at
//! operation boundaries; the host told where the campaign is once a second.
//!
//! ```ignore
//! let mut station = Station::new(&CLOCK, &EDGES, sleeper, &link, Some(&mut nv), store, Duration::from_secs(1));
//! let end = station.run(fw, &mut io); // every output is off when it returns
//! ```
//!
//! The loop polls at the instants the firmware asks for ([`Firmware::idle`] lets it sleep
//! through timed waits) and when the sleeper reports an event; the once-a-second beat to the
//! host does not poll. That is the native runner's rule, so the simulated board
//! (module `sim`, feature `sim`) gives the native run's records byte for byte.
//!
//! # Contract
//! - Returns when the campaign has finished or stopped, outputs off; an operator stop from the
//!   host or a lost link stops the campaign at the next poll.
//! - A failed position save does not stop the campaign; it is counted in the [`Beat`].

use crate::clock::Clock;
use crate::contact::ContactEdges;
use crate::position::{Begin, NvPosition};
use core::borrow::BorrowMut;
use embedded_storage::nor_flash::NorFlash;
use serde::{Deserialize, Serialize};
use station_core::board::Board;
use station_core::campaign::{Campaign, Firmware, Wake};
use station_core::capture::Stores;
use station_core::fault::Fault;
use station_core::machine::{exp1_setup, exp2_setup, BuildError, Machine};
use station_core::operation::Idle;
use station_core::position::PositionStore;
use station_core::spec::CampaignSpec;
use station_link::msg::{PollResult, Report};
use station_time::{Duration, Instant};

/// Where the board's campaign is: sent with every beat, at the start and at the end.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Beat {
    /// The board's campaign time (zero at the start).
    pub now: Instant,
    /// The machine's state after its last poll.
    pub report: Report,
    /// Contact-input edges the interrupt saw.
    pub edges: u32,
    /// The latest poll after a contact edge, behind the edge's timestamp.
    pub wake_late_max: Duration,
    /// Positions saved to flash.
    pub saves: u32,
    /// Position saves that failed.
    pub save_errors: u32,
}

/// What woke the board.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Woke {
    /// The alarm: the instant slept until.
    Alarm,
    /// A peripheral event before it (a contact edge, SRQ, a byte from the host).
    Event,
}

/// How the board sleeps.
pub trait Sleep {
    /// Sleeps until the board clock reads `until` or, with `events`, a peripheral event comes
    /// first (a contact edge, the recorder's SRQ).
    fn sleep_until(&mut self, until: Instant, events: bool) -> Woke;
}

/// The host, as the loop reports to it.
pub trait Host {
    /// A lost link.
    type Error;
    /// Where the campaign is; `Ok(true)`: the operator has pressed stop.
    fn beat(&mut self, beat: &Beat) -> Result<bool, Self::Error>;
    /// Whether a stop has come since (with a record's answer, say).
    fn stop_requested(&self) -> bool;
}

/// How a campaign ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct End {
    /// The last poll's result: finished, or the fault that stopped it.
    pub result: Result<Wake, Fault>,
    /// The link was lost on the way (the campaign stopped for it).
    pub link_lost: bool,
    /// The last beat.
    pub beat: Beat,
}

/// The machine of `spec` into `slot`, resumed from the position `nv` holds for it, if any:
/// the position store and the operations done at the resume (`None`: a fresh start).
pub fn build<F: NorFlash, const N: usize>(
    slot: &mut Option<Machine>,
    spec: &CampaignSpec<N>,
    nv: Option<&mut NvPosition<F>>,
) -> Result<(Option<PositionStore>, Option<u64>), &'static str> {
    Machine::build_into(slot, spec, [[0; 4096]; 2]).map_err(|e| e.what())?;
    let Some(nv) = nv else {
        return Ok((None, None));
    };
    let id = match slot.as_ref() {
        Some(Machine::Exp1(e)) => e.campaign_id(),
        Some(Machine::Exp2(e)) => e.campaign_id(),
        None => return Err("machine"),
    };
    let (store, begin) = nv
        .begin(id)
        .map_err(|_| "position: the stored one is unusable")?;
    let Begin::Resume(pos) = begin else {
        return Ok((Some(store), None));
    };
    let what = |e: BuildError| e.what();
    let bad = |_| "position: does not fit the campaign";
    *slot = Some(if let Some(s) = exp1_setup(spec).map_err(what)? {
        Machine::Exp1(Campaign::resume(s, Instant::ZERO, &pos).map_err(bad)?)
    } else if let Some(s) = exp2_setup(spec).map_err(what)? {
        Machine::Exp2(Campaign::resume(s, Instant::ZERO, &pos).map_err(bad)?)
    } else {
        return Err("experiment");
    });
    Ok((Some(store), Some(pos.ops_done)))
}

/// `machine` as the loop polls it, on board type `B`.
pub fn firmware<B: Board, S: BorrowMut<Stores>>(machine: &mut Machine<S>) -> &mut dyn Firmware<B> {
    match machine {
        Machine::Exp1(e) => e,
        Machine::Exp2(e) => e,
    }
}

/// The loop's parts: the clock, the contact edges, the sleeper, the host and the position.
pub struct Station<'a, C, S, H, F> {
    clock: &'a C,
    edges: &'a ContactEdges,
    sleep: S,
    host: H,
    nv: Option<(&'a mut NvPosition<F>, PositionStore)>,
    beat_every: Duration,
    epoch: Instant,
    beat: Beat,
    seen_edges: u32,
    link_lost: bool,
}

impl<'a, C: Clock, S: Sleep, H: Host, F: NorFlash> Station<'a, C, S, H, F> {
    /// The loop on these parts, its campaign time zero now; beats every `beat_every`.
    pub fn new(
        clock: &'a C,
        edges: &'a ContactEdges,
        sleep: S,
        host: H,
        nv: Option<(&'a mut NvPosition<F>, PositionStore)>,
        beat_every: Duration,
    ) -> Self {
        let epoch = clock.now();
        Station {
            clock,
            edges,
            sleep,
            host,
            nv,
            beat_every,
            epoch,
            beat: Beat {
                now: Instant::ZERO,
                report: Report::new(
                    None,
                    &station_core::campaign::Status {
                        poll_at: None,
                        ops_done: 0,
                        ops_total: 0,
                        op: 0,
                        cycle: 0,
                        recorded: 0,
                        fault: None,
                    },
                    0,
                ),
                edges: 0,
                wake_late_max: Duration::ZERO,
                saves: 0,
                save_errors: 0,
            },
            seen_edges: edges.count(),
            link_lost: false,
        }
    }

    /// The campaign time now.
    pub fn now(&self) -> Instant {
        Instant::ZERO + self.clock.now().duration_since(self.epoch)
    }

    /// The sleeper (for the board's figures, or a test's world).
    pub fn sleeper(&mut self) -> &mut S {
        &mut self.sleep
    }

    /// Where the campaign is, with `fw`'s state after a poll that returned `result`.
    pub fn beat_of<B>(
        &mut self,
        fw: &dyn Firmware<B>,
        result: Option<PollResult>,
        refused: u32,
    ) -> Beat {
        self.beat.now = self.now();
        self.beat.report = Report::new(result, &fw.status(), refused);
        self.beat.edges = self.edges.count();
        self.beat
    }

    /// Runs the campaign `fw` on `io` to its end.
    pub fn run<B: Board>(&mut self, fw: &mut dyn Firmware<B>, io: &mut B) -> End {
        let mut next_beat = self.now();
        let mut due = true;
        let mut stopping = false;
        loop {
            let now = self.now();
            if now >= next_beat {
                next_beat = self.send_beat(fw, io, now);
            }
            // A stop (or a lost link) is pressed once and polled at once: outputs off now.
            if !stopping && (self.host.stop_requested() || self.link_lost) {
                stopping = true;
                fw.stop();
                due = true;
            }
            if due {
                let r = self.poll(fw, io, now);
                if !matches!(r, Ok(Wake::At(_))) {
                    let refused = io.io().outputs.refused_changes();
                    let beat = self.beat_of(fw, Some(PollResult::from_poll(&r)), refused);
                    return End {
                        result: r,
                        link_lost: self.link_lost,
                        beat,
                    };
                }
            }
            due = self.wait(fw, io, next_beat);
        }
    }

    fn send_beat<B: Board>(&mut self, fw: &dyn Firmware<B>, io: &mut B, now: Instant) -> Instant {
        let refused = io.io().outputs.refused_changes();
        let beat = self.beat_of(fw, None, refused);
        if !self.link_lost && self.host.beat(&beat).is_err() {
            self.link_lost = true;
        }
        now + self.beat_every
    }

    /// One poll at `now`, the wake latency after a contact edge, and the position save.
    fn poll<B: Board>(
        &mut self,
        fw: &mut dyn Firmware<B>,
        io: &mut B,
        now: Instant,
    ) -> Result<Wake, Fault> {
        let count = self.edges.count();
        if count != self.seen_edges {
            self.seen_edges = count;
            if let Some(e) = self.edges.latest() {
                let at = Instant::ZERO + e.at.duration_since(self.epoch);
                let late = now.duration_since(at);
                self.beat.wake_late_max = self.beat.wake_late_max.max(late);
            }
        }
        let r = fw.poll(now, io);
        if let (Some(pos), Some((nv, store))) = (fw.checkpoint(), self.nv.as_mut()) {
            match nv.save_due(store, &pos) {
                Ok(true) => self.beat.saves += 1,
                Ok(false) => {}
                Err(_) => self.beat.save_errors += 1,
            }
        }
        r
    }

    /// Sleeps until the next poll is due or `next_beat`; whether a poll is due.
    fn wait<B: Board>(&mut self, fw: &dyn Firmware<B>, io: &mut B, next_beat: Instant) -> bool {
        let Some(at) = fw.status().poll_at else {
            return true;
        };
        let (until, events) = match fw.idle(io) {
            Some(Idle::Until(t)) => (t.max(at), false),
            Some(Idle::ContactUntil(t)) => (t.max(at), true),
            None => (at, true),
        };
        let wake = until.min(next_beat);
        let abs = self.epoch + wake.since_epoch();
        let woke = self.sleep.sleep_until(abs, events);
        woke == Woke::Event || self.now() >= until
    }
}
