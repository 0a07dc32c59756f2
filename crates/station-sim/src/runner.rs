//! The virtual-time runner: the real firmware (`station_core::exp1::Exp1` / `exp2::Exp2`) on
//! the simulated board, rig, GP-IB bus and DL1080, as a discrete-event loop.
//!
//! Each step advances the virtual clock to the earliest of the firmware's `poll_at`, the rig's next
//! event (contact edges, settling) and the bus devices' next event (capture complete), lets the bus
//! and the rig catch up, applies due faults, and polls the firmware once. Cool-downs of 90 s cost
//! one step. Records leave the firmware as framed bytes through a [`crate::sink::SimSink`] and are
//! decoded with `station_core::record::FrameDecoder`; each recorded operation is paired with the rig's truth.
//!
//! ```
//! use station_sim::runner::{FinishStatus, SimEvent, SimSpec, Simulation};
//! use station_core::config::Exp1Config;
//! use station_core::spec::{CampaignSpec, Experiment, Stops, Supply};
//! use station_time::Duration;
//! let campaign = CampaignSpec {
//!     experiment: Experiment::Exp1(Exp1Config {
//!         cycles: 2, mechanical_per_cycle: 1, electrical_per_cycle: 1, additional_ops: 0,
//!         load_on: Duration::from_millis(130), cooldown: Duration::from_secs(90),
//!     }),
//!     stops: Stops::one(0.75), force_n: 2.7, supply: Supply::dc(120.0, 12.0), seed: 1,
//!     limits: Default::default(),
//! };
//! let mut spec = SimSpec::new("doc", campaign, hal_sim::ContactKind::Rivet);
//! spec.trace_ops = vec![1];
//! let mut sim = Simulation::new(spec).unwrap();
//! let mut ops = 0;
//! while let Some(ev) = sim.next_event() {
//!     match ev {
//!         SimEvent::Operation { record, truth, trace, .. } => {
//!             ops += 1;
//!             assert!(truth.is_some());
//!             assert_eq!(trace.is_some(), record.op == 1);
//!         }
//!         SimEvent::Finished(status) => assert_eq!(status, FinishStatus::Completed),
//!         _ => {}
//!     }
//! }
//! assert_eq!(ops, 4);
//! assert!(sim.now().as_nanos() > 270_000_000_000); // three 90 s cool-downs
//! assert_eq!(sim.interlocks().port, 0);
//! ```
//!
//! # Contract
//! - Deterministic: the same [`SimSpec`] gives the same events, bit for bit.
//! - `next_event` returns events in the order the firmware wrote the records; after
//!   [`SimEvent::Finished`] it returns `None`.
//! - The recorder profiles, analysis levels and make timeout are the firmware's own choice
//!   (`station_core::spec::CampaignSpec::plan`).

use std::collections::VecDeque;
use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use gpib::sim::{BusTiming, SharedBus, SimBus};
use gpib::Address;
use station_core::analysis::MeasurementChain;
use station_core::board::Io;
use station_core::campaign::Wake;
use station_core::capture::{Channel, Settings, Stores};
use station_core::dl1080::Dl1080 as Dl1080Driver;
use station_core::operation::Idle;
use station_core::record::{FrameDecoder, OperationRecord, Record};
use station_core::safety::Outputs;
use station_time::{Duration, Instant};

use crate::driver::Driver;
use crate::faults::{BusFaults, FaultyBus, Silence, SilenceableDevice, StuckRelays};
use crate::injection::{Action, InjectionPlan};
use crate::remote::{HostIo, RemoteFirmware, Transport};
use crate::sink::SimSink;
use hal_sim::clock::SimClock;
use hal_sim::load_cell::SimLoadCell;
use hal_sim::pins::{Line, SimPins};
use hal_sim::rig::{OperationTruth, ProbeTruth, Rig, SharedRig};

mod event;
mod snapshot;
pub use crate::spec::{SetupError, SimSpec};
use crate::wiring::SimIo;
pub use crate::wiring::{LoggedBus, SimRecorder, StationBus, RECORDER_ADDRESS};
pub use event::{FinishStatus, Polled, SimEvent, Trace};
pub use snapshot::{
    BoardSnapshot, BusSnapshot, FirmwareSnapshot, RestoreError, RunnerSnapshot, SimSnapshot,
};

/// Operations done and planned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Operations completed (recorded and unrecorded).
    pub ops_done: u64,
    /// Operations of the whole campaign.
    pub ops_total: u64,
}

/// A recorded make's trace read back for a watcher (the live view), apart from the kept ones
/// ([`Simulation::watch_traces`]).
#[derive(Clone, Debug, PartialEq)]
pub struct LiveTrace {
    /// The operation.
    pub op: u32,
    /// Its trace, as [`SimEvent::Operation`] carries a kept one.
    pub trace: Trace,
}

/// The trace of a capture: the recorder's `settings` and its two channel `stores`, scaled back to
/// the contacts as the firmware scales them (its nominal chain), not with the simulated rig's true
/// divider and shunt: the trace is the station's view.
pub fn trace_of(settings: &Settings, [ch1, ch2]: &Stores) -> Trace {
    let chain = MeasurementChain::RIG;
    Trace {
        sample_period_s: settings.sample_period.as_secs_f64(),
        pretrigger: settings.pretrigger_samples as usize,
        volts: ch1
            .iter()
            .map(|c| settings.volts(Channel::One, *c) / chain.divider)
            .collect(),
        amps: ch2
            .iter()
            .map(|c| settings.volts(Channel::Two, *c) / chain.shunt_ohm)
            .collect(),
    }
}

/// Interlock counters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Interlocks {
    /// Change-over/probe changes the rig saw with the load on.
    pub rig: u64,
    /// The same, counted at the simulated port.
    pub port: u64,
    /// Relay changes the firmware's guard refused.
    pub refused: u32,
    /// Firmware polls after which a fault or stop was pending but some output was still energised
    /// (the "safe within one poll" rule; zero in a correct firmware). A stuck relay's line does not
    /// count: no firmware can move it.
    pub unsafe_after_fault: u64,
}

struct Staged {
    ev: SimEvent,
    /// An operation event still waiting for its truth (the op number).
    wait: Option<u32>,
}

/// A running simulated campaign.
pub struct Simulation {
    spec: SimSpec,
    clock: SimClock,
    rig: SharedRig,
    bus: SharedBus,
    board: SimPins,
    relays: StuckRelays,
    sink: SimSink,
    io: SimIo,
    fw: Driver,
    decoder: FrameDecoder,
    /// The record bytes of the current step (kept between steps for its buffer).
    rx: Vec<u8>,
    plan: InjectionPlan,
    bus_faults: BusFaults,
    silence: Silence,
    staged: VecDeque<Staged>,
    truths: VecDeque<OperationTruth>,
    finished: Option<FinishStatus>,
    done: bool,
    stop_mm: f64,
    cycles: u32,
    steps: u64,
    /// Whether the firmware is polled at every wake it asks for and every rig and bus event, also
    /// in its idle waits ([`Simulation::poll_every_wake`]).
    every_wake: bool,
    same_instant: u32,
    decode_errors: u64,
    unsafe_after_fault: u64,
    boundary_ops: Option<u64>,
    /// Set by a watcher that wants the next recorded make's trace ([`Simulation::watch_traces`]).
    trace_wanted: Option<Arc<AtomicBool>>,
    live_trace: Option<LiveTrace>,
}

impl fmt::Debug for Simulation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Simulation")
            .field("name", &self.spec.name)
            .field("now", &self.clock.now())
            .field("steps", &self.steps)
            .field("finished", &self.finished)
            .finish_non_exhaustive()
    }
}

/// Refuses a rig setting the simulation cannot run: a stop or force that is not a positive number.
fn check_rig(spec: &SimSpec) -> Result<(), SetupError> {
    let c = &spec.campaign;
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if c.stops.as_slice().is_empty() || !c.stops.as_slice().iter().all(|h| positive(*h)) {
        return Err(SetupError::Rig("stop_mm"));
    }
    if !positive(c.force_n) {
        return Err(SetupError::Rig("force_n"));
    }
    Ok(())
}

/// The firmware of `spec` and its number of cycles: in process or, with `remote`, on the board at
/// the other end of the transport, its peripherals served through `host`.
fn driver(
    spec: &SimSpec,
    remote: Option<(Box<dyn Transport>, bool)>,
    host: impl FnOnce() -> HostIo,
) -> Result<(Driver, u32), SetupError> {
    // The firmware is built here in either case: its setup errors are the same.
    let (local, cycles) = crate::firmware::build(&spec.campaign)?;
    let Some((transport, measure)) = remote else {
        return Ok((Driver::Local(local), cycles));
    };
    drop(local);
    let start = crate::firmware::start_of(spec, measure)?;
    let fw = RemoteFirmware::connect(transport, start, host()).map_err(SetupError::Link)?;
    Ok((Driver::Remote(Box::new(fw)), cycles))
}

/// The simulated GP-IB bus with the DL1080 at `address` on it, behind its silencer.
fn recorder_bus(
    address: Address,
    rig: &SharedRig,
    silence: &Silence,
) -> Result<SharedBus, SetupError> {
    let mut bus = SimBus::new(BusTiming::default());
    let recorder = dl1080_sim::SimDl1080::new(address, rig.clone());
    bus.attach(Box::new(SilenceableDevice::new(recorder, silence.clone())))
        .map_err(SetupError::Bus)?;
    Ok(SharedBus::new(bus))
}

/// The in-process firmware's I/O bundle: the outputs through the stuck-relay wrappers (driven
/// safe), the contact input, the DL1080 driver, the load cell and the record sink.
fn firmware_io(
    relays: &StuckRelays,
    board: &SimPins,
    recorder: Dl1080Driver<StationBus>,
    rig: &SharedRig,
    sink: &SimSink,
) -> Result<SimIo, SetupError> {
    let outputs = Outputs::new(
        relays.pin(Line::Solenoid),
        relays.pin(Line::Load),
        relays.pin(Line::ChangeOver),
        relays.pin(Line::Probe),
    )
    .map_err(|_| SetupError::Pins)?;
    Ok(Io {
        outputs,
        contact: board.contact(),
        recorder,
        force: SimLoadCell::new(rig.clone(), Duration::ZERO),
        sink: sink.clone(),
    })
}

impl Simulation {
    /// Sets up the rig, bus, recorder, board and firmware of `spec`, at time zero.
    pub fn new(spec: SimSpec) -> Result<Simulation, SetupError> {
        Simulation::setup(spec, None)
    }

    /// The same simulation with the firmware on a board at the other end of `transport`
    /// (`station_link`; see [`crate::remote`]): the host serves the board's peripherals from this
    /// simulation and tells it when to poll, so the events are the native run's. With `measure`,
    /// the board measures itself and sends its figures at the end
    /// ([`Simulation::board_stats`]).
    pub fn remote(
        spec: SimSpec,
        transport: Box<dyn Transport>,
        measure: bool,
    ) -> Result<Simulation, SetupError> {
        Simulation::setup(spec, Some((transport, measure)))
    }

    fn setup(
        spec: SimSpec,
        remote: Option<(Box<dyn Transport>, bool)>,
    ) -> Result<Simulation, SetupError> {
        check_rig(&spec)?;
        let clock = SimClock::new();
        let mut rig = Rig::new(spec.rig(), spec.campaign.seed);
        let stop_mm = spec.campaign.stops.first();
        rig.set_stop_mm(stop_mm);
        let rig = SharedRig::new(rig);
        let address = Address::new(RECORDER_ADDRESS).ok_or(SetupError::Rig("recorder address"))?;
        let silence = Silence::default();
        let bus = recorder_bus(address, &rig, &silence)?;
        let board = SimPins::new(rig.clone(), clock.clone());
        let relays = StuckRelays::new(board.clone());
        let sink = SimSink::new();
        let bus_faults = BusFaults::default();
        let station_bus = || {
            let logged = LoggedBus {
                bus: bus.clone(),
                board: board.clone(),
            };
            FaultyBus::new(logged, bus_faults.clone(), BusTiming::default())
        };
        let io = firmware_io(
            &relays,
            &board,
            Dl1080Driver::new(station_bus(), address),
            &rig,
            &sink,
        )?;
        let (fw, cycles) = driver(&spec, remote, || HostIo {
            pins: [
                relays.pin(Line::Solenoid),
                relays.pin(Line::Load),
                relays.pin(Line::ChangeOver),
                relays.pin(Line::Probe),
            ],
            contact: board.contact(),
            bus: station_bus(),
            force: SimLoadCell::new(rig.clone(), Duration::ZERO),
            sink: sink.clone(),
        })?;
        let plan = InjectionPlan::new(&spec.faults);
        Ok(Simulation {
            spec,
            clock,
            rig,
            bus,
            board,
            relays,
            sink,
            io,
            fw,
            decoder: FrameDecoder::new(),
            rx: Vec::new(),
            plan,
            bus_faults,
            silence,
            staged: VecDeque::new(),
            truths: VecDeque::new(),
            finished: None,
            done: false,
            stop_mm,
            cycles,
            steps: 0,
            every_wake: false,
            same_instant: 0,
            decode_errors: 0,
            unsafe_after_fault: 0,
            boundary_ops: None,
            trace_wanted: None,
            live_trace: None,
        })
    }

    /// The campaign.
    pub fn spec(&self) -> &SimSpec {
        &self.spec
    }

    /// Virtual time now.
    pub fn now(&self) -> Instant {
        self.clock.now()
    }

    /// Operations done and planned.
    pub fn progress(&self) -> Progress {
        let s = self.fw.status();
        Progress {
            ops_done: s.ops_done,
            ops_total: s.ops_total,
        }
    }

    /// Read access to the rig (truth, statistics).
    pub fn rig(&self) -> std::cell::Ref<'_, Rig> {
        self.rig.0.borrow()
    }

    /// The simulated board (port state, event log).
    pub fn board(&self) -> &SimPins {
        &self.board
    }

    /// The board's relays as the faults leave them (which are stuck; [`StuckRelays::is_safe`]).
    pub fn relays(&self) -> &StuckRelays {
        &self.relays
    }

    /// The simulated bus (statistics, devices).
    pub fn bus(&self) -> &SharedBus {
        &self.bus
    }

    /// The interlock counters (all zero in a correct campaign).
    pub fn interlocks(&self) -> Interlocks {
        Interlocks {
            rig: self.rig.0.borrow().relay_switched_under_load(),
            port: self.board.relay_changes_under_load(),
            refused: self.fw.refused(&self.io),
            unsafe_after_fault: self.unsafe_after_fault,
        }
    }

    /// Loop steps (firmware polls) so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Polls the firmware at every wake it asks for and at every event of the rig and the bus
    /// (`true`), or (the default) skips the polls that change nothing ([`Campaign::idle`]): in a
    /// timed wait the next poll is at its end, in the wait for the make at the rig's or the bus'
    /// next event, the make timeout or the load's deadline. Both give the same events, records and
    /// outputs (the pin log has fewer contact reads); skipping takes fewer steps.
    ///
    /// [`Campaign::idle`]: station_core::campaign::Campaign::idle
    pub fn poll_every_wake(&mut self, every: bool) {
        self.every_wake = every;
    }

    /// Operations the firmware recorded so far (each one's record reaches [`Simulation::next_event`]).
    pub fn recorded_by_firmware(&self) -> u32 {
        self.fw.status().recorded
    }

    /// Frames the host decoder could not decode (zero unless something is broken).
    pub fn decode_errors(&self) -> u64 {
        self.decode_errors
    }

    /// How the campaign ended, once it has.
    pub fn finish_status(&self) -> Option<FinishStatus> {
        self.finished
    }

    /// The board's link failure that ended a remote run (`None` in process and on success).
    pub fn link_error(&self) -> Option<&str> {
        self.fw.remote().and_then(|r| r.error())
    }

    /// What a remote board measured on itself (`Simulation::remote` with `measure`, after the end).
    pub fn board_stats(&self) -> Option<&station_link::msg::BoardStats> {
        self.fw.remote().and_then(|r| r.stats())
    }

    /// Reads back the trace of the next recorded make after `wanted` is set, and clears it
    /// ([`Simulation::take_live_trace`]): the capture the firmware analysed, which the
    /// recorder's stores still hold. Reading it changes nothing: the events, kept traces and
    /// snapshots are those of a simulation nobody watches.
    pub fn watch_traces(&mut self, wanted: Arc<AtomicBool>) {
        self.trace_wanted = Some(wanted);
    }

    /// The latest trace read back for the watcher since the last call.
    pub fn take_live_trace(&mut self) -> Option<LiveTrace> {
        self.live_trace.take()
    }

    /// Presses the operator stop now (takes effect at the next step).
    pub fn stop(&mut self) {
        self.fw.stop();
    }

    /// Runs virtual time until there is an event to report; `None` once the campaign has ended and
    /// every event has been handed out.
    pub fn next_event(&mut self) -> Option<SimEvent> {
        loop {
            match self.poll_event()? {
                Polled::Event(ev) => return Some(ev),
                Polled::Boundary => {}
            }
        }
    }

    /// As [`Simulation::next_event`], and also stops at each operation boundary
    /// ([`Polled::Boundary`]), where a checkpoint ([`Simulation::snapshot`]) can be taken.
    pub fn poll_event(&mut self) -> Option<Polled> {
        loop {
            if let Some(front) = self.staged.front() {
                if front.wait.is_none() {
                    return self.staged.pop_front().map(|s| Polled::Event(s.ev));
                }
            }
            if self.done {
                return None;
            }
            if self.at_new_boundary() {
                return Some(Polled::Boundary);
            }
            if let Some(status) = self.finished {
                // Release whatever still waits for a truth that will not come, then the end.
                for s in self.staged.iter_mut() {
                    s.wait = None;
                }
                self.fw.halt();
                self.staged.push_back(Staged {
                    ev: SimEvent::Finished(status),
                    wait: None,
                });
                self.done = true;
                continue;
            }
            self.step();
        }
    }

    /// True once per operation count when the simulation can be snapshotted.
    fn at_new_boundary(&mut self) -> bool {
        let ops = self.fw.status().ops_done;
        if self.boundary_ops == Some(ops) || !self.staged.is_empty() || self.finished.is_some() {
            return false;
        }
        if self.snapshot_ready() {
            self.boundary_ops = Some(ops);
            return true;
        }
        false
    }

    fn snapshot_ready(&self) -> bool {
        let idle = self.fw.local().is_some_and(|f| f.session().is_some());
        idle && self.io.recorder.idle_state().is_some()
            && self.io.recorder.controller().is_idle()
            && self.bus.borrow().idle_state().is_some()
    }

    fn step(&mut self) {
        self.steps += 1;
        let now = self.clock.now();
        let status = self.fw.status();
        let Some(fw_at) = status.poll_at else {
            // The firmware reports its end through `poll`; a machine without a wake has ended.
            self.finished.get_or_insert(FinishStatus::Completed);
            return;
        };
        // The operation running now or, between operations, the next one: a fault "at operation N"
        // is in place before N's first step (a weld at N makes N's own lift fail).
        let current_op = u32::try_from(status.ops_done.saturating_add(1)).unwrap_or(u32::MAX);
        let (fw_at, asleep) = self.idle_wake(fw_at, current_op);
        let (rig_at, bus_at) = if asleep {
            (None, None)
        } else {
            (
                self.rig.0.borrow().next_event(now),
                self.bus.borrow().next_event().filter(|t| *t > now),
            )
        };
        let mut t = fw_at;
        if let Some(r) = rig_at {
            t = t.min(r);
        }
        if let Some(b) = bus_at {
            t = t.min(b);
        }
        let mut t = t.max(now);
        if t == now {
            self.same_instant += 1;
            if self.same_instant > 10_000 {
                // A peripheral that keeps asking for "now": move on by a microsecond.
                t = now + Duration::from_micros(1);
                self.same_instant = 0;
            }
        } else {
            self.same_instant = 0;
        }
        self.clock.advance_to(t);
        self.bus.borrow_mut().advance(t);
        self.rig.0.borrow_mut().advance(t);
        self.apply_stop_schedule(status.cycle);
        if self.plan.may_strike(current_op) {
            let load_on = self.board.outputs().load;
            for action in self.plan.due(current_op, load_on) {
                self.apply(action);
            }
        }
        let r = self.fw.poll(t, &mut self.io);
        if self.fw.status().fault.is_some() && !self.relays.is_safe() {
            self.unsafe_after_fault += 1;
        }
        if let Some(truth) = self.rig.0.borrow_mut().take_truth() {
            self.truths.push_back(truth);
        }
        self.collect_records();
        self.match_truths();
        match r {
            Ok(Wake::Finished) => self.finished = Some(FinishStatus::Completed),
            Err(f) => self.finished = Some(FinishStatus::Stopped(f)),
            Ok(Wake::At(_)) => {}
        }
        if self.finished.is_some() {
            self.collect_records();
        }
    }

    /// When the firmware needs its next poll, and whether the rig's and the bus' events before it
    /// can go without one (`true`: the step jumps straight there). `fw_at` is the wake it asked
    /// for; in an idle wait ([`Campaign::idle`]) it is the wait's end instead: in a timed wait no
    /// input is read before it (rig and bus advance to it in one step, as their `advance`
    /// contracts allow), in the wait for the make only the contact input, and every change of that
    /// is a rig event, at which it is still polled. Not while an injected fault may strike in
    /// operation `op` (its actions are applied at each step).
    ///
    /// [`Campaign::idle`]: station_core::campaign::Campaign::idle
    fn idle_wake(&mut self, fw_at: Instant, op: u32) -> (Instant, bool) {
        if self.every_wake || self.plan.may_strike(op) {
            return (fw_at, false);
        }
        match self.fw.idle(&mut self.io) {
            Some(Idle::Until(t)) => (t.max(fw_at), true),
            Some(Idle::ContactUntil(t)) => (t.max(fw_at), false),
            None => (fw_at, false),
        }
    }

    /// Sets the rig's micrometer to the stop setting of the firmware's `cycle`.
    fn apply_stop_schedule(&mut self, cycle: u32) {
        let stops = &self.spec.campaign.stops;
        if stops.as_slice().len() < 2 {
            return;
        }
        let h = stops.at_cycle(cycle, self.cycles);
        if h != self.stop_mm {
            self.stop_mm = h;
            self.rig.0.borrow_mut().set_stop_mm(h);
        }
    }

    fn apply(&mut self, action: Action) {
        match action {
            Action::Stick(line, high) => self.relays.stick_at(line, high),
            Action::Weld => self.rig.0.borrow_mut().inject_weld(true),
            Action::FailSolenoid => self.rig.0.borrow_mut().inject_solenoid_failure(true),
            Action::SilenceRecorder => self.silence.set(true),
            Action::BusErrors(n) => self.bus_faults.fail_next_transfers(n),
            Action::Stop => self.fw.stop(),
        }
    }

    /// The kept trace of `record`: for the operations of `trace_ops`.
    fn trace(&self, record: &OperationRecord) -> Option<Trace> {
        if !self.spec.trace_ops.contains(&record.op) {
            return None;
        }
        self.capture()
    }

    /// The trace of the capture the recorder holds. It is the one of the record just decoded:
    /// the records of an operation are collected in the poll that analysed it, before any other
    /// profile loads.
    fn capture(&self) -> Option<Trace> {
        let (settings, stores) = match self.fw.stores() {
            Some(stores) => (*self.io.recorder.settings()?, *stores),
            // A remote board keeps its stores: the recorder's own hold the same capture.
            None => crate::remote::recorder_capture(&self.bus, self.io.recorder.settings())?,
        };
        Some(trace_of(&settings, &stores))
    }

    /// Reads `record`'s trace for the watcher when it wants one and the trace is not kept anyway.
    fn offer_live_trace(&mut self, record: &OperationRecord, kept: bool) {
        let Some(wanted) = &self.trace_wanted else {
            return;
        };
        if kept || !wanted.load(Ordering::Relaxed) {
            return;
        }
        wanted.store(false, Ordering::Relaxed);
        self.live_trace = self.capture().map(|trace| LiveTrace {
            op: record.op,
            trace,
        });
    }

    /// The rig's truth of the last resistance pulse.
    fn probe_truth(&self) -> Option<ProbeTruth> {
        self.rig().last_probe()
    }

    fn collect_records(&mut self) {
        if self.sink.is_empty() {
            return;
        }
        // The sink and the runner swap two buffers: no allocation per record.
        let mut bytes = std::mem::take(&mut self.rx);
        self.sink.take_into(&mut bytes);
        self.decode_records(&bytes);
        self.rx = bytes;
    }

    /// Stages the events of the records in `bytes` (framed, as the firmware wrote them).
    fn decode_records(&mut self, bytes: &[u8]) {
        let mut rest = bytes;
        while let Some(r) = self.decoder.next_record(&mut rest) {
            let rec = match r {
                Ok(rec) => rec,
                Err(_) => {
                    self.decode_errors += 1;
                    continue;
                }
            };
            let staged = match rec {
                Record::Operation(record) => {
                    let trace = self.trace(&record);
                    self.offer_live_trace(&record, trace.is_some());
                    Staged {
                        ev: SimEvent::Operation {
                            record,
                            truth: None,
                            stop_mm: self.stop_mm,
                            trace,
                        },
                        wait: Some(record.op),
                    }
                }
                Record::Cycle(c) => Staged {
                    ev: SimEvent::Cycle(c),
                    wait: None,
                },
                Record::Resistance(record) => Staged {
                    ev: SimEvent::Resistance {
                        record,
                        truth: self.probe_truth(),
                    },
                    wait: None,
                },
                Record::Range(r) => Staged {
                    ev: SimEvent::Range(r),
                    wait: None,
                },
                Record::Fault(f) => Staged {
                    ev: SimEvent::Fault(f),
                    wait: None,
                },
                Record::Timebase(t) => Staged {
                    ev: SimEvent::Timebase(t),
                    wait: None,
                },
                Record::Retry(r) => Staged {
                    ev: SimEvent::Retry(r),
                    wait: None,
                },
                Record::Verdict(v) => Staged {
                    ev: SimEvent::Verdict(v),
                    wait: None,
                },
                Record::CampaignEnd(_) => continue,
            };
            self.staged.push_back(staged);
        }
    }

    /// Pairs waiting operation events with the rig's truths (by operation number); an operation
    /// whose make the rig has moved past without a truth is released without one.
    fn match_truths(&mut self) {
        if self.staged.is_empty() {
            return;
        }
        let rig_ops = self.rig.0.borrow().operations();
        for s in self.staged.iter_mut() {
            let Some(op) = s.wait else { continue };
            while self.truths.front().is_some_and(|t| t.op < op as u64) {
                self.truths.pop_front();
            }
            if self.truths.front().is_some_and(|t| t.op == op as u64) {
                if let SimEvent::Operation { truth, stop_mm, .. } = &mut s.ev {
                    let t = self.truths.pop_front();
                    if let Some(t) = &t {
                        *stop_mm = t.stop_mm;
                    }
                    *truth = t;
                }
                s.wait = None;
            } else if rig_ops > op as u64 || self.fw.status().op > op {
                s.wait = None;
            }
        }
    }
}
