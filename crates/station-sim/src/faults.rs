//! Fault injection as wrappers, in the style of smoltcp's `phy::FaultInjector`: each type wraps a
//! device of the simulated station and injects a fault into what passes through it, so the
//! devices themselves (`gpib::sim::SimBus`, `dl1080_sim::SimDl1080`) stay fault-free models.
//!
//! | wrapper | wraps | fault ([`crate::injection::Injection`]) | handle the runner keeps |
//! |---|---|---|---|
//! | [`FaultyBus`] | the firmware's GP-IB controller | `BusErrors`: the next `n` transfers fail | [`BusFaults`] |
//! | [`SilenceableDevice`] | a `gpib::sim::Device` (the DL1080) | `RecorderSilent`: the device stops answering | [`Silence`] |
//! | [`StuckRelay`] | an output line of the board (`hal_sim::pins::SimPin`) | `StuckRelay`: the relay's contacts go to a level and stay there | [`StuckRelays`] |
//!
//! A weld and a solenoid failure are the rig's own physics (`hal_sim::Rig::inject_weld`,
//! `inject_solenoid_failure`); the operator stop is the firmware's `stop()`.
//!
//! ```
//! use gpib::sim::{BusTiming, EchoDevice, SharedBus, SimBus};
//! use gpib::{Address, Controller, ErrorKind};
//! use station_sim::faults::{BusFaults, FaultyBus};
//! use station_time::Instant;
//! let a = Address::new(9).unwrap();
//! let mut sim = SimBus::new(BusTiming::default());
//! sim.attach(Box::new(EchoDevice::new(a))).unwrap();
//! let faults = BusFaults::default();
//! let mut bus = FaultyBus::new(SharedBus::new(sim), faults.clone(), BusTiming::default());
//! faults.fail_next_transfers(1);
//! let mut now = Instant::ZERO;
//! let mut write = |bus: &mut FaultyBus<SharedBus>, now: &mut Instant| loop {
//!     match bus.write(*now, a, b"a\n", true) {
//!         Err(nb::Error::WouldBlock) => *now = bus.ready_at().unwrap(),
//!         r => break r,
//!     }
//! };
//! assert_eq!(write(&mut bus, &mut now), Err(nb::Error::Other(ErrorKind::BusError)));
//! assert_eq!(write(&mut bus, &mut now), Ok(()));
//! assert_eq!(faults.remaining(), 0);
//! ```
//!
//! # Contract
//! - [`FaultyBus`]: while [`BusFaults::remaining`] is non-zero, each new operation that moves bytes
//!   (write, read, serial poll, device clear, trigger) takes the bus's per-operation overhead
//!   ([`gpib::sim::BusTiming::transfer_time`] of nothing) and then fails with
//!   [`gpib::ErrorKind::BusError`] without reaching the wrapped controller; other operations and
//!   every operation once the count is spent pass through unchanged.
//! - [`SilenceableDevice`]: once silenced, the device neither listens, talks nor asserts SRQ
//!   (`responds` and `srq` are false); it still advances in time, so a capture under way completes.
//! - [`StuckRelay`]: [`StuckRelays::stick_at`] moves the line to the stuck level at once
//!   (`hal_sim::pins::SimPins::force`: the rig sees it, no firmware write or interlock violation is
//!   counted); from then on the firmware's writes to it succeed but change nothing (one that asks
//!   for the other level is logged as `PinEvent::Stuck`).
//! - The handles are shared (clones see one state) and serde-free: a snapshot reads and restores
//!   them through their accessors.

use std::any::Any;
use std::cell::Cell;
use std::rc::Rc;

use embedded_hal::digital::{self, OutputPin};
use gpib::sim::{BusTiming, Device, InterfaceEvent, Talked};
use gpib::{Address, Completion, Controller, ErrorKind, ErrorType, OpKey, Operation};
use hal_sim::pins::{Line, PinEvent, SimPin, SimPins};
use station_time::{Duration, Instant};

/// How many transfers are still to fail: the handle of [`FaultyBus`].
#[derive(Clone, Debug, Default)]
pub struct BusFaults(Rc<Cell<u32>>);

impl BusFaults {
    /// The next `n` transfers fail (replacing any count still pending).
    pub fn fail_next_transfers(&self, n: u32) {
        self.0.set(n);
    }

    /// Transfers still to fail.
    pub fn remaining(&self) -> u32 {
        self.0.get()
    }

    fn take_one(&self) -> bool {
        let n = self.0.get();
        if n > 0 {
            self.0.set(n - 1);
        }
        n > 0
    }
}

/// A failing transfer on its way: the operation and when it ends.
#[derive(Clone, Copy, Debug)]
struct Failing {
    key: OpKey,
    done_at: Instant,
}

/// A GP-IB controller whose next transfers fail ([`BusFaults`]); see the module docs.
#[derive(Clone, Debug)]
pub struct FaultyBus<C> {
    inner: C,
    faults: BusFaults,
    overhead: Duration,
    failing: Option<Failing>,
}

impl<C> FaultyBus<C> {
    /// `inner`, failing transfers as `faults` says; a failure takes `timing`'s overhead of one
    /// operation.
    pub fn new(inner: C, faults: BusFaults, timing: BusTiming) -> Self {
        FaultyBus {
            inner,
            faults,
            overhead: timing.transfer_time(0, 0),
            failing: None,
        }
    }

    /// The wrapped controller.
    pub fn inner(&self) -> &C {
        &self.inner
    }

    /// True when no injected failure is on its way (a snapshot is taken then).
    pub fn is_idle(&self) -> bool {
        self.failing.is_none()
    }
}

fn moves_bytes(op: &Operation<'_>) -> bool {
    matches!(
        op,
        Operation::Write { .. }
            | Operation::Read { .. }
            | Operation::SerialPoll { .. }
            | Operation::DeviceClear(_)
            | Operation::Trigger(_)
    )
}

impl<C: ErrorType<Error = ErrorKind>> ErrorType for FaultyBus<C> {
    type Error = ErrorKind;
}

impl<C: Controller + ErrorType<Error = ErrorKind>> Controller for FaultyBus<C> {
    fn poll_op(
        &mut self,
        now: Instant,
        op: &mut Operation<'_>,
    ) -> nb::Result<Completion, ErrorKind> {
        let key = OpKey::of(op);
        if let Some(f) = self.failing {
            if f.key == key {
                if now >= f.done_at {
                    self.failing = None;
                    return Err(nb::Error::Other(ErrorKind::BusError));
                }
                return Err(nb::Error::WouldBlock);
            }
            // A different operation abandons the failing one.
            self.failing = None;
        }
        if moves_bytes(op) && self.faults.take_one() {
            let done_at = now + self.overhead;
            if done_at <= now {
                return Err(nb::Error::Other(ErrorKind::BusError));
            }
            self.failing = Some(Failing { key, done_at });
            return Err(nb::Error::WouldBlock);
        }
        self.inner.poll_op(now, op)
    }

    fn ready_at(&self) -> Option<Instant> {
        match self.failing {
            Some(f) => Some(f.done_at),
            None => self.inner.ready_at(),
        }
    }
}

/// Whether a [`SilenceableDevice`] has gone silent: its shared handle.
#[derive(Clone, Debug, Default)]
pub struct Silence(Rc<Cell<bool>>);

impl Silence {
    /// Silences (`true`) or revives the device.
    pub fn set(&self, silent: bool) {
        self.0.set(silent);
    }

    /// True when the device is silent.
    pub fn is_silent(&self) -> bool {
        self.0.get()
    }
}

/// A bus device that can stop answering ([`Silence`]); see the module docs.
#[derive(Debug)]
pub struct SilenceableDevice<D> {
    inner: D,
    silence: Silence,
}

impl<D> SilenceableDevice<D> {
    /// `inner`, silent while `silence` says so.
    pub fn new(inner: D, silence: Silence) -> Self {
        SilenceableDevice { inner, silence }
    }

    /// The wrapped device.
    pub fn inner(&self) -> &D {
        &self.inner
    }

    /// The wrapped device, mutably.
    pub fn inner_mut(&mut self) -> &mut D {
        &mut self.inner
    }
}

impl<D: Device + 'static> Device for SilenceableDevice<D> {
    fn address(&self) -> Address {
        self.inner.address()
    }
    fn responds(&self) -> bool {
        !self.silence.is_silent() && self.inner.responds()
    }
    fn listen(&mut self, now: Instant, data: &[u8], end: bool) {
        self.inner.listen(now, data, end);
    }
    fn talk(&mut self, now: Instant, buf: &mut [u8], stop_after: Option<u8>) -> Talked {
        self.inner.talk(now, buf, stop_after)
    }
    fn interface(&mut self, now: Instant, event: InterfaceEvent) {
        self.inner.interface(now, event);
    }
    fn serial_poll(&mut self, now: Instant) -> u8 {
        self.inner.serial_poll(now)
    }
    fn srq(&self) -> bool {
        !self.silence.is_silent() && self.inner.srq()
    }
    fn advance(&mut self, now: Instant) {
        self.inner.advance(now);
    }
    fn next_event(&self) -> Option<Instant> {
        self.inner.next_event()
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// The output lines in the board's order (solenoid, load, change-over, probe).
const LINES: [Line; 4] = [Line::Solenoid, Line::Load, Line::ChangeOver, Line::Probe];

/// The stuck levels of the board's four output lines (`None`: free): the handle of its
/// [`StuckRelay`]s.
#[derive(Clone, Debug)]
pub struct StuckRelays {
    board: SimPins,
    levels: Rc<Cell<[Option<bool>; 4]>>,
}

impl StuckRelays {
    /// Every line of `board` free.
    pub fn new(board: SimPins) -> Self {
        StuckRelays {
            board,
            levels: Rc::new(Cell::new([None; 4])),
        }
    }

    /// The firmware's pin for `line`, behind its stuck-relay wrapper.
    pub fn pin(&self, line: Line) -> StuckRelay {
        StuckRelay {
            line,
            pin: self.board.pin(line),
            relays: self.clone(),
        }
    }

    /// Moves `line`'s relay to `high` (without the firmware) and holds it there.
    pub fn stick_at(&self, line: Line, high: bool) {
        let Some(i) = LINES.iter().position(|l| *l == line) else {
            return;
        };
        let mut levels = self.levels.get();
        levels[i] = Some(high);
        self.levels.set(levels);
        self.board.force(line, high);
    }

    /// The level `line` is held at, `None` when it is free.
    pub fn stuck_level(&self, line: Line) -> Option<bool> {
        let i = LINES.iter().position(|l| *l == line)?;
        self.levels.get()[i]
    }

    /// Which lines are stuck, in the board's order (for a checkpoint).
    pub fn stuck(&self) -> [bool; 4] {
        self.levels.get().map(|l| l.is_some())
    }

    /// Holds the lines marked in `stuck` (a [`StuckRelays::stuck`]) at their present levels and
    /// frees the others; restore the board's port first.
    pub fn restore(&self, stuck: &[bool; 4]) {
        let board = &self.board;
        let mut levels = [None; 4];
        for ((level, line), s) in levels.iter_mut().zip(LINES).zip(stuck) {
            *level = s.then(|| board.level(line));
        }
        self.levels.set(levels);
    }

    /// True when every line that is not stuck is de-energised (what the firmware can achieve).
    pub fn is_safe(&self) -> bool {
        let levels = self.levels.get();
        LINES
            .iter()
            .zip(levels)
            .all(|(line, stuck)| stuck.is_some() || !self.board.level(*line))
    }
}

/// One output line of the board behind a relay that can stick ([`StuckRelays`]); see the module
/// docs.
#[derive(Clone, Debug)]
pub struct StuckRelay {
    line: Line,
    pin: SimPin,
    relays: StuckRelays,
}

impl StuckRelay {
    fn drive(&mut self, high: bool) -> Result<(), digital::ErrorKind> {
        match self.relays.stuck_level(self.line) {
            None if high => self.pin.set_high(),
            None => self.pin.set_low(),
            Some(held) => {
                if held != high {
                    self.relays.board.log(PinEvent::Stuck(self.line, high));
                }
                Ok(())
            }
        }
    }
}

impl digital::ErrorType for StuckRelay {
    type Error = digital::ErrorKind;
}

impl OutputPin for StuckRelay {
    fn set_low(&mut self) -> Result<(), digital::ErrorKind> {
        self.drive(false)
    }
    fn set_high(&mut self) -> Result<(), digital::ErrorKind> {
        self.drive(true)
    }
}
