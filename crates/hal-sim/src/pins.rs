//! Simulated digital lines: embedded-hal pins that move the simulated rig.
//!
//! A [`SimPins`] holds the rig handle, the virtual clock and the output port as the firmware last wrote
//! it. [`SimPin`] is one output line (solenoid, load relays, change-over relay, probe relay):
//! each change is forwarded with the clock's time to [`crate::Rig::set_outputs`]. [`SimContact`] is
//! the contact-status input ([`crate::Rig::contact_closed`] at the clock's time).
//!
//! A relay's contacts can also be moved without the firmware ([`SimPins::force`]: a relay that drops
//! out or welds shut; the station's stuck-relay wrapper, `station_sim::faults::StuckRelay`, holds
//! them there), and a pin can report an error on its next write ([`SimPins::fail_next_write`]). An
//! optional event log records every line change and contact read with its time, for ordering tests
//! across pins and bus.
//!
//! ```
//! use embedded_hal::digital::{InputPin, OutputPin};
//! use hal_sim::clock::SimClock;
//! use hal_sim::pins::{SimPins, Line};
//! use hal_sim::{Rig, RigConfig, SharedRig};
//! use station_time::Instant;
//! let clock = SimClock::new();
//! let board = SimPins::new(SharedRig::new(Rig::new(RigConfig::default(), 1)), clock.clone());
//! let mut solenoid = board.pin(Line::Solenoid);
//! let mut contact = board.contact();
//! assert!(contact.is_high().unwrap()); // resting closed
//! solenoid.set_high().unwrap();
//! clock.advance_to(Instant::from_millis(100));
//! assert!(contact.is_low().unwrap()); // lifted: open
//! assert!(board.outputs().solenoid);
//! ```
//!
//! # Contract
//! - Writing the level a line already has is forwarded to nothing (no rig call).
//! - [`SimPins::force`] moves a line as the rig sees it without counting a write or an interlock
//!   violation (it is not the firmware's doing).
//! - `relay_changes_under_load` counts change-over/probe changes the rig saw while the load relays
//!   were closed: the interlock violations as seen at the port (tests assert zero).

use std::cell::RefCell;
use std::rc::Rc;

use embedded_hal::digital::{ErrorKind, ErrorType, InputPin, OutputPin};
use station_time::Instant;

use crate::clock::SimClock;
use crate::rig::{RigOutputs, SharedRig};

/// The lines of the output port and the contact-status input.
pub use station_core::safety::Line;

/// One entry of the board's event log.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PinEvent {
    /// An output line changed (after stuck lines are taken into account: what the rig saw).
    Set(Line, bool),
    /// A write to a stuck line that changed nothing (logged by the station's stuck-relay wrapper).
    Stuck(Line, bool),
    /// The contact-status input was read (logged when it differs from the last logged event: a
    /// change of level, or the first read after another event).
    Contact(bool),
    /// A GP-IB operation of the firmware's recorder driver completed (logged by the runner's bus, `station_sim::runner::LoggedBus`).
    Bus(BusEvent),
}

/// A completed GP-IB operation, as logged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BusEvent {
    /// Bytes written to a device: the first (up to) 8 and the count.
    Write {
        /// First bytes.
        head: [u8; 8],
        /// Byte count.
        len: usize,
    },
    /// Bytes read from a device.
    Read {
        /// Byte count.
        len: usize,
    },
    /// A serial poll and the status byte.
    SerialPoll(u8),
    /// Anything else (clear, trigger, IFC, REN, SRQ query).
    Other,
}

impl BusEvent {
    /// The written bytes (up to 8), empty for other events.
    pub fn written(&self) -> &[u8] {
        match self {
            BusEvent::Write { head, len } => &head[..(*len).min(8)],
            _ => &[],
        }
    }
}

/// The port state and counters of a [`SimPins`] ([`SimPins::state`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BoardState {
    /// The levels at the port.
    pub out: RigOutputs,
    /// Pin writes still to fail.
    pub fail_writes: u32,
    /// Relay changes under load.
    pub under_load: u64,
    /// Pin writes.
    pub writes: u64,
}

#[derive(Debug)]
struct Inner {
    rig: SharedRig,
    clock: SimClock,
    out: RigOutputs,
    fail_writes: u32,
    log: Option<Vec<(Instant, PinEvent)>>,
    under_load: u64,
    writes: u64,
}

fn is_output(line: Line) -> bool {
    !matches!(line, Line::ContactStatus)
}

fn set_level(out: &mut RigOutputs, line: Line, high: bool) {
    match line {
        Line::Solenoid => out.solenoid = high,
        Line::Load => out.load = high,
        Line::ChangeOver => out.changeover = high,
        Line::Probe => out.probe = high,
        Line::ContactStatus => {}
    }
}

fn level(out: &RigOutputs, line: Line) -> bool {
    match line {
        Line::Solenoid => out.solenoid,
        Line::Load => out.load,
        Line::ChangeOver => out.changeover,
        Line::Probe => out.probe,
        Line::ContactStatus => false,
    }
}

/// The simulated board: port state, rig and clock, shared by its pins.
#[derive(Clone, Debug)]
pub struct SimPins(Rc<RefCell<Inner>>);

impl SimPins {
    /// A board driving `rig`, timestamping with `clock`; all outputs off.
    pub fn new(rig: SharedRig, clock: SimClock) -> Self {
        SimPins(Rc::new(RefCell::new(Inner {
            rig,
            clock,
            out: RigOutputs::default(),
            fail_writes: 0,
            log: None,
            under_load: 0,
            writes: 0,
        })))
    }

    /// The port state and counters, for a checkpoint (the event log is not kept).
    pub fn state(&self) -> BoardState {
        let b = self.0.borrow();
        BoardState {
            out: b.out,
            fail_writes: b.fail_writes,
            under_load: b.under_load,
            writes: b.writes,
        }
    }

    /// Puts the port into `state` (a [`SimPins::state`]) without telling the rig (restore the rig
    /// with its own state).
    pub fn restore_state(&self, state: &BoardState) {
        let mut b = self.0.borrow_mut();
        b.out = state.out;
        b.fail_writes = state.fail_writes;
        b.under_load = state.under_load;
        b.writes = state.writes;
    }

    /// An output line.
    pub fn pin(&self, line: Line) -> SimPin {
        SimPin {
            line,
            board: self.clone(),
        }
    }

    /// The contact-status input.
    pub fn contact(&self) -> SimContact {
        SimContact {
            board: self.clone(),
        }
    }

    /// The port as the rig sees it.
    pub fn outputs(&self) -> RigOutputs {
        self.0.borrow().out
    }

    /// Moves a line's relay contacts to `high` without the firmware (a relay that drops out or
    /// welds shut): the rig sees the change, no write or interlock violation is counted.
    pub fn force(&self, line: Line, high: bool) {
        let mut b = self.0.borrow_mut();
        if !is_output(line) || level(&b.out, line) == high {
            return;
        }
        let now = b.clock.now();
        set_level(&mut b.out, line, high);
        let out = b.out;
        if let Some(log) = b.log.as_mut() {
            log.push((now, PinEvent::Set(line, high)));
        }
        let rig = b.rig.clone();
        drop(b);
        rig.0.borrow_mut().set_outputs(now, out);
    }

    /// The level of an output line at the port (`false` for the contact input).
    pub fn level(&self, line: Line) -> bool {
        level(&self.0.borrow().out, line)
    }

    /// The next `n` pin writes fail with an error (nothing changes).
    pub fn fail_next_write(&self, n: u32) {
        self.0.borrow_mut().fail_writes = n;
    }

    /// Starts (or restarts) the event log.
    pub fn enable_log(&self) {
        self.0.borrow_mut().log = Some(Vec::new());
    }

    /// Takes the event log so far.
    pub fn take_log(&self) -> Vec<(Instant, PinEvent)> {
        self.0
            .borrow_mut()
            .log
            .as_mut()
            .map(std::mem::take)
            .unwrap_or_default()
    }

    /// Appends an event to the log (if logging): the runner's bus operations, the stuck-relay
    /// wrapper's ignored writes.
    pub fn log(&self, ev: PinEvent) {
        let mut b = self.0.borrow_mut();
        let now = b.clock.now();
        if let Some(log) = b.log.as_mut() {
            log.push((now, ev));
        }
    }

    /// True when the event log is on.
    pub fn logging(&self) -> bool {
        self.0.borrow().log.is_some()
    }

    /// Change-over or probe changes while the load relays were closed.
    pub fn relay_changes_under_load(&self) -> u64 {
        self.0.borrow().under_load
    }

    /// Pin writes so far.
    pub fn writes(&self) -> u64 {
        self.0.borrow().writes
    }

    fn write(&self, line: Line, high: bool) -> Result<(), ErrorKind> {
        let mut b = self.0.borrow_mut();
        b.writes += 1;
        if b.fail_writes > 0 {
            b.fail_writes -= 1;
            return Err(ErrorKind::Other);
        }
        if !is_output(line) {
            return Err(ErrorKind::Other);
        }
        if level(&b.out, line) == high {
            return Ok(());
        }
        let now = b.clock.now();
        let mut out = b.out;
        set_level(&mut out, line, high);
        if b.out.load && matches!(line, Line::ChangeOver | Line::Probe) {
            b.under_load += 1;
        }
        b.out = out;
        if let Some(log) = b.log.as_mut() {
            log.push((now, PinEvent::Set(line, high)));
        }
        let rig = b.rig.clone();
        drop(b);
        rig.0.borrow_mut().set_outputs(now, out);
        Ok(())
    }

    fn read_contact(&self) -> bool {
        let mut b = self.0.borrow_mut();
        let now = b.clock.now();
        let closed = b.rig.0.borrow().contact_closed(now);
        if let Some(log) = b.log.as_mut() {
            if !matches!(log.last(), Some((_, PinEvent::Contact(c))) if *c == closed) {
                log.push((now, PinEvent::Contact(closed)));
            }
        }
        closed
    }
}

/// One simulated output line.
#[derive(Clone, Debug)]
pub struct SimPin {
    line: Line,
    board: SimPins,
}

impl ErrorType for SimPin {
    type Error = ErrorKind;
}

impl OutputPin for SimPin {
    fn set_low(&mut self) -> Result<(), ErrorKind> {
        self.board.write(self.line, false)
    }
    fn set_high(&mut self) -> Result<(), ErrorKind> {
        self.board.write(self.line, true)
    }
}

/// The simulated contact-status input (high = contact closed).
#[derive(Clone, Debug)]
pub struct SimContact {
    board: SimPins,
}

impl ErrorType for SimContact {
    type Error = ErrorKind;
}

impl InputPin for SimContact {
    fn is_high(&mut self) -> Result<bool, ErrorKind> {
        Ok(self.board.read_contact())
    }
    fn is_low(&mut self) -> Result<bool, ErrorKind> {
        Ok(!self.board.read_contact())
    }
}
