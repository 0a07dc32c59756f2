//! The simulated board: this crate's glue on the simulated rig's pins (`hal_sim`), the simulated
//! GP-IB bus and DL1080, a simulated 32-bit timer at 1 GHz and a simulated NOR flash, for host
//! tests that run whole campaigns through the glue.
//!
//! [`World`] is the rig, bus and recorder set up exactly as `station_sim::runner::Simulation`
//! sets them up. [`SimSleep`] is the board's sleep: it advances virtual time to the alarm or,
//! when the loop sleeps with events on, to the rig's or the bus' next event first (a contact
//! edge, the recorder's capture), as the native runner steps; on the way it runs the timer's
//! half-period interrupt at every crossing of `0x8000_0000` ticks and the contact's EXTI
//! interrupt at every edge, both with the glue's clock. So the loop polls the firmware at the
//! native runner's instants, and the records come out the same, byte for byte.
//!
//! The force sensor is the simulated load cell itself (the HX711's quantisation would change the
//! recorded force); the HX711 path has tests of its own ([`crate::force`]).
//!
//! # Contract
//! - One stop setting per campaign (the stop schedule is the host runner's, not the board's).
//! - [`SimSleep::clock_errors`] counts wakes at which the glue's clock disagreed with virtual
//!   time (zero, or the clock is wrong).

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use crate::clock::{Clock, Counter32, MonoClock};
use crate::contact::{ContactEdges, ContactInput};
use crate::outputs::Stage;
use crate::station::{Sleep, Woke};
use gpib::sim::{BusTiming, SharedBus, SimBus};
use hal_sim::clock::SimClock;
use hal_sim::load_cell::SimLoadCell;
use hal_sim::pins::{Line, SimContact, SimPin, SimPins};
use hal_sim::rig::{OperationTruth, Rig, SharedRig};
use station_core::board::Io;
use station_core::dl1080::Dl1080;
use station_core::hal::{ErrorKind, ErrorType, RecordSink};
use station_core::safety::Outputs;
use station_sim::runner::{SimSpec, RECORDER_ADDRESS};
use station_time::{Duration, Instant};

/// The simulated timer's rate: one tick a nanosecond, so that its clock is virtual time exactly
/// (and it wraps every 4.3 s: a campaign crosses thousands of half periods).
pub const TIMER_HZ: u32 = 1_000_000_000;

/// A 32-bit up-counter at [`TIMER_HZ`] over the true tick count.
#[derive(Clone, Debug, Default)]
pub struct SimTimer(Rc<Cell<u64>>);

impl Counter32 for SimTimer {
    fn count(&self) -> u32 {
        self.0.get() as u32
    }
}

/// The simulated rig, bus and recorder of a campaign.
#[derive(Clone, Debug)]
pub struct World {
    /// Virtual time.
    pub clock: SimClock,
    /// The rig.
    pub rig: SharedRig,
    /// The GP-IB bus with the DL1080 on it.
    pub bus: SharedBus,
    /// The board's port and contact input.
    pub pins: SimPins,
}

impl World {
    /// The world of `spec` at time zero.
    pub fn new(spec: &SimSpec) -> Result<World, String> {
        if spec.campaign.stops.as_slice().len() != 1 {
            return Err("the simulated board runs one stop setting".into());
        }
        let clock = SimClock::new();
        let mut rig = Rig::new(spec.rig(), spec.campaign.seed);
        rig.set_stop_mm(spec.campaign.stops.first());
        let rig = SharedRig::new(rig);
        let address = gpib::Address::new(RECORDER_ADDRESS).ok_or("address")?;
        let mut bus = SimBus::new(BusTiming::default());
        bus.attach(Box::new(dl1080_sim::SimDl1080::new(address, rig.clone())))
            .map_err(|e| format!("{e:?}"))?;
        let pins = SimPins::new(rig.clone(), clock.clone());
        Ok(World {
            clock,
            rig,
            bus: SharedBus::new(bus),
            pins,
        })
    }

    /// The board's I/O bundle on this world: the outputs through driver stages (driven off), the
    /// contact input, the DL1080 driver on the bus, the load cell, and `sink`.
    pub fn io<W: RecordSink>(&self, sink: W) -> Result<SimBoardIo<W>, String> {
        let stage = |l| Stage::active_high(self.pins.pin(l));
        let outputs = Outputs::new(
            stage(Line::Solenoid),
            stage(Line::Load),
            stage(Line::ChangeOver),
            stage(Line::Probe),
        )
        .map_err(|_| "outputs")?;
        let address = gpib::Address::new(RECORDER_ADDRESS).ok_or("address")?;
        Ok(Io {
            outputs,
            contact: ContactInput::new(self.pins.contact()),
            recorder: Dl1080::new(self.bus.clone(), address),
            force: SimLoadCell::new(self.rig.clone(), Duration::ZERO),
            sink,
        })
    }
}

/// The simulated board's I/O bundle.
pub type SimBoardIo<W> = Io<
    Stage<SimPin>,
    Stage<SimPin>,
    Stage<SimPin>,
    Stage<SimPin>,
    ContactInput<SimContact>,
    Dl1080<SharedBus>,
    SimLoadCell,
    W,
>;

/// The glue's clock on the simulated timer.
pub type SimMonoClock = MonoClock<SimTimer>;

/// A clock on a fresh simulated timer.
pub fn clock() -> SimMonoClock {
    MonoClock::new(SimTimer::default(), TIMER_HZ)
}

/// The board's sleep in virtual time (see the module).
pub struct SimSleep<'a> {
    world: World,
    clock: &'a SimMonoClock,
    edges: &'a ContactEdges,
    closed: bool,
    truths: Vec<OperationTruth>,
    clock_errors: u64,
    same_instant: u32,
}

impl<'a> SimSleep<'a> {
    /// The sleep of `world`, driving `clock`'s timer and `edges`' interrupt.
    pub fn new(world: World, clock: &'a SimMonoClock, edges: &'a ContactEdges) -> Self {
        let closed = world.rig.0.borrow().contact_closed(world.clock.now());
        SimSleep {
            world,
            clock,
            edges,
            closed,
            truths: Vec::new(),
            clock_errors: 0,
            same_instant: 0,
        }
    }

    /// The rig's truths so far, in operation order.
    pub fn take_truths(&mut self) -> Vec<OperationTruth> {
        self.collect_truth();
        std::mem::take(&mut self.truths)
    }

    /// Wakes at which the glue's clock read other than virtual time.
    pub fn clock_errors(&self) -> u64 {
        self.clock_errors
    }

    fn collect_truth(&mut self) {
        if let Some(t) = self.world.rig.0.borrow_mut().take_truth() {
            self.truths.push(t);
        }
    }

    /// Moves the timer to `t`, running its interrupt at every half period crossed on the way.
    fn run_timer_to(&mut self, t: Instant) {
        let timer = &self.clock.timer().0;
        let half = 1u64 << 31;
        let to = t.as_nanos();
        let mut next = (timer.get() / half + 1) * half;
        while next <= to {
            timer.set(next);
            self.clock.on_half_period();
            next += half;
        }
        timer.set(to);
    }

    fn advance(&mut self, t: Instant) {
        self.run_timer_to(t);
        self.world.clock.advance_to(t);
        self.world.bus.borrow_mut().advance(t);
        self.world.rig.0.borrow_mut().advance(t);
        let closed = self.world.rig.0.borrow().contact_closed(t);
        if closed != self.closed {
            self.closed = closed;
            self.edges.on_edge(self.clock.now(), closed);
        }
        if self.clock.now() != t {
            self.clock_errors += 1;
        }
    }
}

impl Sleep for SimSleep<'_> {
    fn sleep_until(&mut self, until: Instant, events: bool) -> Woke {
        self.collect_truth();
        let now = self.world.clock.now();
        let mut t = until;
        if events {
            if let Some(r) = self.world.rig.0.borrow().next_event(now) {
                t = t.min(r);
            }
            if let Some(b) = self.world.bus.borrow().next_event().filter(|b| *b > now) {
                t = t.min(b);
            }
        }
        let mut t = t.max(now);
        if t == now {
            self.same_instant += 1;
            if self.same_instant > 10_000 {
                t = now + Duration::from_micros(1);
                self.same_instant = 0;
            }
        } else {
            self.same_instant = 0;
        }
        self.advance(t);
        if t < until {
            Woke::Event
        } else {
            Woke::Alarm
        }
    }
}

/// A record sink that keeps the frames (for comparison with the native run's).
#[derive(Clone, Debug, Default)]
pub struct SimFrames(pub Rc<RefCell<Vec<Vec<u8>>>>);

impl ErrorType for SimFrames {
    type Error = ErrorKind;
}

impl RecordSink for SimFrames {
    fn write_record(&mut self, frame: &[u8]) -> nb::Result<(), ErrorKind> {
        self.0.borrow_mut().push(frame.to_vec());
        Ok(())
    }
}

/// A host that never stops the campaign and keeps the beats.
#[derive(Debug, Default)]
pub struct QuietHost {
    /// The beats so far.
    pub beats: Vec<crate::link::Beat>,
}

impl crate::station::Host for &mut QuietHost {
    type Error = ();
    fn beat(&mut self, beat: &crate::link::Beat) -> Result<bool, ()> {
        self.beats.push(*beat);
        Ok(false)
    }
    fn stop_requested(&self) -> bool {
        false
    }
}

impl Clock for SimClock {
    fn now(&self) -> Instant {
        SimClock::now(self)
    }
}

/// What a campaign on the simulated board gave.
#[derive(Debug)]
pub struct SimRun {
    /// How it ended.
    pub end: crate::station::End,
    /// The rig's truths.
    pub truths: Vec<OperationTruth>,
    /// Wakes at which the glue's clock disagreed with virtual time.
    pub clock_errors: u64,
    /// Virtual time at the end.
    pub now: Instant,
    /// Operations done when the machine resumed from the flash (`None`: fresh).
    pub resumed: Option<u64>,
    /// Every output line of the rig's port was off at the end.
    pub outputs_off: bool,
}

/// Runs the campaign of `spec` through the glue on a fresh simulated board, its records into
/// `sink`, its position (when `nv` is given) in that flash, reporting to `host`.
pub fn run_campaign<W, H, F>(
    spec: &SimSpec,
    sink: W,
    nv: Option<&mut crate::position::NvPosition<F>>,
    host: H,
) -> Result<SimRun, String>
where
    W: RecordSink,
    H: crate::station::Host,
    F: embedded_storage::nor_flash::NorFlash,
{
    let world = World::new(spec)?;
    let clock = clock();
    let edges = ContactEdges::new();
    let mut io = world.io(sink)?;
    let mut slot = None;
    let board_spec: station_core::spec::CampaignSpec<{ station_core::spec::BOARD_STOPS }> = spec
        .campaign
        .with_capacity()
        .map_err(|e| format!("{e:?}"))?;
    let has_nv = nv.is_some();
    let mut nv = nv;
    let (store, resumed) = crate::station::build(&mut slot, &board_spec, nv.as_deref_mut())?;
    let machine = slot.as_mut().ok_or("machine")?;
    let parts = match (nv, store) {
        (Some(nv), Some(store)) if has_nv => Some((nv, store)),
        _ => None,
    };
    let sleep = SimSleep::new(world.clone(), &clock, &edges);
    let mut station =
        crate::station::Station::new(&clock, &edges, sleep, host, parts, Duration::from_secs(1));
    let end = station.run(crate::station::firmware(machine), &mut io);
    let sleep = station.sleeper();
    Ok(SimRun {
        end,
        truths: sleep.take_truths(),
        clock_errors: sleep.clock_errors(),
        now: world.clock.now(),
        resumed,
        outputs_off: world.pins.outputs() == hal_sim::rig::RigOutputs::default(),
    })
}

/// `std::io` as the board link's `embedded_io` transport (a socket or a pipe in host tests).
#[derive(Debug)]
pub struct StdIo<T>(pub T);

/// A transport error.
#[derive(Debug)]
pub struct StdIoError;

impl embedded_io::Error for StdIoError {
    fn kind(&self) -> embedded_io::ErrorKind {
        embedded_io::ErrorKind::Other
    }
}

impl<T> embedded_io::ErrorType for StdIo<T> {
    type Error = StdIoError;
}

impl<T: std::io::Read> embedded_io::Read for StdIo<T> {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, StdIoError> {
        self.0.read(buf).map_err(|_| StdIoError)
    }
}

impl<T: std::io::Write> embedded_io::Write for StdIo<T> {
    fn write(&mut self, buf: &[u8]) -> Result<usize, StdIoError> {
        self.0.write(buf).map_err(|_| StdIoError)
    }
    fn flush(&mut self) -> Result<(), StdIoError> {
        self.0.flush().map_err(|_| StdIoError)
    }
}

/// What [`serve`] gave: the session's end, and whether every output was off after it.
#[derive(Debug)]
pub struct Served {
    /// The session ([`crate::session::run`]): its end, or the link's failure.
    pub session: Result<Option<crate::station::End>, crate::link::LinkError>,
    /// Every output line of the rig's port was off when the session returned.
    pub outputs_off: bool,
}

/// The simulated board of `spec`'s rig as a host sees it: one campaign over `transport`
/// through the glue ([`crate::session::run`]), its records sent over the link. The campaign
/// itself is the one the host sends.
pub fn serve<T: std::io::Read + std::io::Write>(
    spec: &SimSpec,
    transport: T,
) -> Result<Served, String> {
    let link = RefCell::new(crate::link::BoardLink::new(StdIo(transport)));
    let world = World::new(spec)?;
    let clock = clock();
    let edges = ContactEdges::new();
    let mut io = world.io(crate::link::LinkSink::new(&link))?;
    let mut slot = None;
    let mut nv = crate::position::NvPosition::new(
        hal_sim::flash::SimFlash::<1, 131_072>::new(2),
        0..262_144,
        10,
    );
    let parts = crate::session::Parts {
        clock: &clock,
        edges: &edges,
        sleep: SimSleep::new(world.clone(), &clock, &edges),
        host: &link,
        nv: Some(&mut nv),
    };
    let session = crate::session::run(&link, "simulated board", &mut slot, &mut io, parts);
    Ok(Served {
        session,
        outputs_off: world.pins.outputs() == hal_sim::rig::RigOutputs::default(),
    })
}
