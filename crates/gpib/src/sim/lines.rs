//! A line-level model of the 16 GP-IB lines with simulated devices, to test the bit-banged
//! controller through its real three-wire handshake.
//!
//! [`LineBus`] holds the level each party drives on each line; the bus level is the wired OR
//! (asserted if anyone asserts). The controller side gets 16 [`SimPin`]s (embedded-hal
//! `OutputPin` + `InputPin`, open drain: low = assert) as a [`PinLines`], exactly what
//! [`crate::bitbang::BitBang`] takes on a board. After every pin change every attached device
//! runs its IEEE-488.1 interface functions on the new levels until the bus is stable:
//!
//! - acceptor (AH) while ATN is asserted or it is an addressed listener: holds NDAC, releases NRFD
//!   when ready, on DAV asserts NRFD, latches the byte, releases NDAC, on DAV released asserts NDAC;
//! - command decoding under ATN: MLA/UNL, MTA/other talk address/UNT, SPE/SPD, SDC, DCL, GET,
//!   GTL, LLO; IFC un-addresses; REN changes are passed on;
//! - source (SH) as addressed talker without ATN: when NRFD is released and NDAC asserted, puts its
//!   next byte (the status byte in a serial poll) with EOI on the last byte of a message, asserts DAV,
//!   and on NDAC released releases DAV; ATN asserted stops it;
//! - SRQ follows [`Device::srq`].
//!
//! Devices react instantly (in zero virtual time), so the controller's own settling times and
//! timeouts are all the timing there is.
//!
//! ```
//! use gpib::sim::lines::LineBus;
//! use gpib::bitbang::{BusLines, Line};
//! use gpib::Address;
//! let bus = LineBus::new(Address::new(0).unwrap());
//! let mut pins = bus.pins();
//! pins.set(Line::Atn, true).unwrap();
//! assert!(pins.is_asserted(Line::Atn).unwrap());
//! assert!(!pins.is_asserted(Line::Ndac).unwrap()); // nobody listens
//! ```
//!
//! # Contract
//! Same bus rules as [`super::SimBus`] for attaching; a silent device ([`Device::responds`] false)
//! drives nothing.

use super::bus::{AttachError, MAX_DEVICES};
use super::device::{Device, InterfaceEvent};
use crate::bitbang::{Line, PinLines};
use crate::{command, Address, Instant};
use core::convert::Infallible;
use std::cell::RefCell;
use std::rc::Rc;

const ATN: u16 = Line::Atn.mask();
const DAV: u16 = Line::Dav.mask();
const NRFD: u16 = Line::Nrfd.mask();
const NDAC: u16 = Line::Ndac.mask();
const EOI: u16 = Line::Eoi.mask();
const IFC: u16 = Line::Ifc.mask();
const SRQ: u16 = Line::Srq.mask();
const REN: u16 = Line::Ren.mask();
const DIO: u16 = 0x00FF;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Acc {
    Off,
    Ready,
    Accepted,
}

struct Node {
    dev: Box<dyn Device>,
    listen: bool,
    talk: bool,
    spoll: bool,
    spoll_sent: bool,
    acc: Acc,
    sending: bool,
    drive: u16,
    ifc_seen: bool,
    ren_seen: bool,
}

/// Counters of the line-level bus.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LineStats {
    /// Interface command bytes accepted (counted once per byte, not per device).
    pub command_bytes: u64,
    /// Data bytes accepted by device listeners.
    pub data_bytes_in: u64,
    /// Data bytes sourced by device talkers.
    pub data_bytes_out: u64,
}

struct Inner {
    controller: Address,
    ctrl: u16,
    foreign: u16,
    nodes: Vec<Node>,
    now: Instant,
    stats: LineStats,
}

impl Inner {
    fn levels(&self) -> u16 {
        self.nodes
            .iter()
            .fold(self.ctrl | self.foreign, |l, n| l | n.drive)
    }

    fn settle(&mut self) {
        for _ in 0..64 {
            let levels = self.levels();
            let now = self.now;
            let mut changed = false;
            let mut counted_cmd = false;
            for n in self.nodes.iter_mut() {
                let (c, cmd) = n.step(levels, now, &mut self.stats);
                changed |= c;
                if cmd && !counted_cmd {
                    self.stats.command_bytes += 1;
                    counted_cmd = true;
                }
            }
            if !changed {
                return;
            }
        }
    }
}

impl Node {
    /// One pass of the interface functions; (anything changed, a command byte was latched).
    #[inline]
    fn step(&mut self, l: u16, now: Instant, stats: &mut LineStats) -> (bool, bool) {
        let before = self.state();
        if !self.dev.responds() {
            self.go_silent();
            return (before != self.state(), false);
        }
        let atn = l & ATN != 0;
        self.sense_interface(l, now);
        self.source(l, now, atn, stats);
        let cmd_latched = self.acceptor(l, now, atn, stats);
        if self.dev.srq() {
            self.drive |= SRQ;
        } else {
            self.drive &= !SRQ;
        }
        (before != self.state(), cmd_latched)
    }

    /// What a pass may change: the lines driven, the acceptor and source states and the addressing.
    #[inline]
    fn state(&self) -> (u16, Acc, bool, bool, bool, bool) {
        (
            self.drive,
            self.acc,
            self.sending,
            self.listen,
            self.talk,
            self.spoll,
        )
    }

    /// A silent device drives nothing and is neither addressed nor handshaking.
    #[inline]
    fn go_silent(&mut self) {
        self.drive = 0;
        self.listen = false;
        self.talk = false;
        self.acc = Acc::Off;
        self.sending = false;
    }

    /// IFC asserted un-addresses the device; a change of REN is passed on to it.
    #[inline]
    fn sense_interface(&mut self, l: u16, now: Instant) {
        let ifc = l & IFC != 0;
        if ifc && !self.ifc_seen {
            self.listen = false;
            self.talk = false;
            self.spoll = false;
            self.dev.interface(now, InterfaceEvent::InterfaceClear);
        }
        self.ifc_seen = ifc;
        let ren = l & REN != 0;
        if ren != self.ren_seen {
            self.ren_seen = ren;
            self.dev.interface(now, InterfaceEvent::RemoteEnable(ren));
        }
    }

    /// The source handshake (SH): ends a byte once it is accepted (or ATN stops it), and as
    /// addressed talker puts the next one (the status byte in a serial poll) when the acceptors are
    /// ready.
    #[inline]
    fn source(&mut self, l: u16, now: Instant, atn: bool, stats: &mut LineStats) {
        if self.sending && (atn || l & NDAC == 0) {
            if !atn {
                stats.data_bytes_out += 1;
            }
            self.drive &= !(DAV | EOI | DIO);
            self.sending = false;
        }
        if !self.sending && self.talk && !atn && l & NRFD == 0 && l & NDAC != 0 && l & DAV == 0 {
            let byte = if self.spoll {
                if self.spoll_sent {
                    None
                } else {
                    self.spoll_sent = true;
                    Some((self.dev.serial_poll(now), false))
                }
            } else {
                let mut b = [0u8; 1];
                let t = self.dev.talk(now, &mut b, None);
                (t.len == 1).then_some((b[0], t.eoi))
            };
            if let Some((b, eoi)) = byte {
                self.drive |= b as u16 | DAV | if eoi { EOI } else { 0 };
                self.sending = true;
            }
        }
    }

    /// The acceptor handshake (AH) under ATN or as addressed listener: latches a command or data
    /// byte on DAV; true when it latched a command byte.
    #[inline]
    fn acceptor(&mut self, l: u16, now: Instant, atn: bool, stats: &mut LineStats) -> bool {
        let mut cmd_latched = false;
        let participating = (atn || self.listen) && !self.sending;
        if !participating {
            self.drive &= !(NRFD | NDAC);
            self.acc = Acc::Off;
            return false;
        }
        match self.acc {
            Acc::Off => {
                self.drive = (self.drive | NDAC) & !NRFD;
                self.acc = Acc::Ready;
            }
            Acc::Ready => {
                if l & DAV != 0 {
                    self.drive |= NRFD;
                    let byte = (l & DIO) as u8;
                    if atn {
                        cmd_latched = true;
                        self.command(now, byte);
                    } else {
                        stats.data_bytes_in += 1;
                        self.dev.listen(now, &[byte], l & EOI != 0);
                    }
                    self.drive &= !NDAC;
                    self.acc = Acc::Accepted;
                }
            }
            Acc::Accepted => {
                if l & DAV == 0 {
                    self.drive = (self.drive | NDAC) & !NRFD;
                    self.acc = Acc::Ready;
                }
            }
        }
        cmd_latched
    }

    /// Decodes one interface command byte latched under ATN.
    fn command(&mut self, now: Instant, b: u8) {
        let me = self.dev.address();
        match b {
            command::UNL => self.listen = false,
            command::UNT => self.talk = false,
            0x20..=0x3E if b == me.listen_command() => self.listen = true,
            0x40..=0x5E => {
                self.talk = b == me.talk_command();
                self.spoll_sent = false;
            }
            command::SPE => {
                self.spoll = true;
                self.spoll_sent = false;
            }
            command::SPD => self.spoll = false,
            command::DCL => self.dev.interface(now, InterfaceEvent::DeviceClear),
            command::SDC if self.listen => self.dev.interface(now, InterfaceEvent::DeviceClear),
            command::GET if self.listen => self.dev.interface(now, InterfaceEvent::Trigger),
            command::GTL if self.listen => self.dev.interface(now, InterfaceEvent::GoToLocal),
            command::LLO => self.dev.interface(now, InterfaceEvent::LocalLockout),
            _ => {}
        }
    }
}

/// The line-level bus (see the [module docs](self)). Cloning gives another handle on the same bus.
#[derive(Clone)]
pub struct LineBus(Rc<RefCell<Inner>>);

impl std::fmt::Debug for LineBus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let i = self.0.borrow();
        f.debug_struct("LineBus")
            .field("levels", &format_args!("{:#06x}", i.levels()))
            .field(
                "devices",
                &i.nodes.iter().map(|n| n.dev.address()).collect::<Vec<_>>(),
            )
            .finish()
    }
}

impl LineBus {
    /// An empty bus whose controller has the address `controller`.
    pub fn new(controller: Address) -> Self {
        LineBus(Rc::new(RefCell::new(Inner {
            controller,
            ctrl: 0,
            foreign: 0,
            nodes: Vec::new(),
            now: Instant::ZERO,
            stats: LineStats::default(),
        })))
    }

    /// Attaches a device (same rules as [`super::SimBus::attach`]).
    pub fn attach(&self, device: Box<dyn Device>) -> Result<(), AttachError> {
        let mut i = self.0.borrow_mut();
        let a = device.address();
        if a == i.controller {
            return Err(AttachError::ControllerAddress(a));
        }
        if i.nodes.iter().any(|n| n.dev.address() == a) {
            return Err(AttachError::AddressInUse(a));
        }
        if i.nodes.len() >= MAX_DEVICES {
            return Err(AttachError::BusFull);
        }
        i.nodes.push(Node {
            dev: device,
            listen: false,
            talk: false,
            spoll: false,
            spoll_sent: false,
            acc: Acc::Off,
            sending: false,
            drive: 0,
            ifc_seen: false,
            ren_seen: false,
        });
        i.settle();
        Ok(())
    }

    /// The controller's 16 pins.
    pub fn pins(&self) -> PinLines<SimPin> {
        let pin = |mask: u16| SimPin {
            bus: self.0.clone(),
            mask,
        };
        PinLines {
            dio: core::array::from_fn(|i| pin(1 << i)),
            eoi: pin(EOI),
            dav: pin(DAV),
            nrfd: pin(NRFD),
            ndac: pin(NDAC),
            ifc: pin(IFC),
            srq: pin(SRQ),
            atn: pin(ATN),
            ren: pin(REN),
        }
    }

    /// Lets the devices progress to `now` and settles the lines.
    pub fn advance(&self, now: Instant) {
        let mut i = self.0.borrow_mut();
        if now > i.now {
            i.now = now;
        }
        let t = i.now;
        for n in i.nodes.iter_mut() {
            n.dev.advance(t);
        }
        i.settle();
    }

    /// The earliest time a device changes state on its own.
    pub fn next_event(&self) -> Option<Instant> {
        self.0
            .borrow()
            .nodes
            .iter()
            .filter_map(|n| n.dev.next_event())
            .min()
    }

    /// Runs `f` on the device at `address` as its concrete type, then settles the lines.
    pub fn with_device<T: 'static, R>(
        &self,
        address: Address,
        f: impl FnOnce(&mut T) -> R,
    ) -> Option<R> {
        let mut i = self.0.borrow_mut();
        let n = i.nodes.iter_mut().find(|n| n.dev.address() == address)?;
        let r = f(n.dev.as_any_mut().downcast_mut::<T>()?);
        i.settle();
        Some(r)
    }

    /// The bus levels as a mask (bit set = asserted; DIO1-8 are bits 0-7, then [`Line::mask`]).
    pub fn levels(&self) -> u16 {
        self.0.borrow().levels()
    }

    /// Fault injection: a foreign driver asserts (`true`) or releases `line`.
    pub fn hold(&self, line: Line, asserted: bool) {
        let mut i = self.0.borrow_mut();
        if asserted {
            i.foreign |= line.mask();
        } else {
            i.foreign &= !line.mask();
        }
        i.settle();
    }

    /// The counters.
    pub fn stats(&self) -> LineStats {
        self.0.borrow().stats
    }
}

/// One controller pin of a [`LineBus`]: open drain, `set_low` asserts, reads give the bus level.
pub struct SimPin {
    bus: Rc<RefCell<Inner>>,
    mask: u16,
}

impl std::fmt::Debug for SimPin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SimPin({:#06x})", self.mask)
    }
}

impl embedded_hal::digital::ErrorType for SimPin {
    type Error = Infallible;
}

impl embedded_hal::digital::OutputPin for SimPin {
    fn set_low(&mut self) -> Result<(), Infallible> {
        let mut i = self.bus.borrow_mut();
        if i.ctrl & self.mask == 0 {
            i.ctrl |= self.mask;
            i.settle();
        }
        Ok(())
    }
    fn set_high(&mut self) -> Result<(), Infallible> {
        let mut i = self.bus.borrow_mut();
        if i.ctrl & self.mask != 0 {
            i.ctrl &= !self.mask;
            i.settle();
        }
        Ok(())
    }
}

impl embedded_hal::digital::InputPin for SimPin {
    fn is_high(&mut self) -> Result<bool, Infallible> {
        Ok(self.bus.borrow().levels() & self.mask == 0)
    }
    fn is_low(&mut self) -> Result<bool, Infallible> {
        Ok(self.bus.borrow().levels() & self.mask != 0)
    }
}
