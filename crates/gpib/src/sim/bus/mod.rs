//! The message-level simulated bus: [`SimBus`] and its shared handle [`SharedBus`].
//!
//! See the [module docs](super) for an example and the contract.

use super::device::Device;
use crate::opkey::OpKey;
use crate::{Address, Completion, Controller, Duration, ErrorKind, ErrorType, Instant, Operation};
use std::cell::{Ref, RefCell, RefMut};
use std::fmt;
use std::rc::Rc;

mod operation;

/// Devices that can be attached besides the controller (IEEE-488.1: 15 devices on one bus in all).
pub const MAX_DEVICES: usize = 14;

/// How long the simulated bus takes. The default models a good IEEE-488.1 three-wire handshake with a
/// fast instrument: 1 us per byte (about 1 MB/s, the practical ceiling of 488.1), 1 us per ATN
/// command byte, 10 us per operation for ATN switching, settling and the device's response latency,
/// a 150 us IFC pulse and a 1 s timeout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BusTiming {
    /// Time per data byte.
    pub byte_time: Duration,
    /// Time per interface command byte (sent with ATN).
    pub command_byte_time: Duration,
    /// Fixed time per operation (ATN changes, settling, device latency).
    pub op_overhead: Duration,
    /// Length of the IFC pulse.
    pub ifc_pulse: Duration,
    /// How long a read or serial poll waits for a talker before it fails.
    pub timeout: Duration,
    /// The controller's own primary address (no device may use it).
    pub controller_address: Address,
}

impl Default for BusTiming {
    fn default() -> Self {
        BusTiming {
            byte_time: Duration::from_micros(1),
            command_byte_time: Duration::from_micros(1),
            op_overhead: Duration::from_micros(10),
            ifc_pulse: Duration::from_micros(150),
            timeout: Duration::from_secs(1),
            controller_address: Address(0),
        }
    }
}

impl BusTiming {
    /// Time of an operation that sends `commands` ATN bytes and moves `data` data bytes.
    pub fn transfer_time(&self, commands: u64, data: u64) -> Duration {
        self.op_overhead
            + self.command_byte_time.saturating_mul(commands)
            + self.byte_time.saturating_mul(data)
    }
}

/// Why a device could not be attached.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AttachError {
    /// Another device already uses the address.
    AddressInUse(Address),
    /// The address is the controller's own.
    ControllerAddress(Address),
    /// The bus already carries [`MAX_DEVICES`] devices.
    BusFull,
}

impl fmt::Display for AttachError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AttachError::AddressInUse(a) => write!(f, "address {} is already in use", a.get()),
            AttachError::ControllerAddress(a) => {
                write!(f, "address {} is the controller's own", a.get())
            }
            AttachError::BusFull => write!(f, "a GP-IB bus carries at most 15 devices"),
        }
    }
}

impl std::error::Error for AttachError {}

/// Counters of what went over the bus.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BusStats {
    /// Completed or failed operations.
    pub operations: u64,
    /// Data bytes moved (both directions).
    pub data_bytes: u64,
    /// Interface command bytes sent.
    pub command_bytes: u64,
    /// Total bus time charged.
    pub busy: Duration,
    /// Operations that ended in an error.
    pub errors: u64,
}

/// The state of an idle bus ([`SimBus::idle_state`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BusState {
    /// The latest time the bus has seen.
    pub now: Instant,
    /// REN asserted.
    pub remote: bool,
    /// The counters.
    pub stats: BusStats,
}

#[derive(Debug)]
struct Pending {
    key: OpKey,
    done_at: Instant,
    result: Result<Completion, ErrorKind>,
    commands: u64,
    data: u64,
    busy: Duration,
}

#[derive(Debug)]
struct DeferredWrite {
    at: Instant,
    to: Address,
    eoi: bool,
}

/// A simulated GP-IB bus with its controller-in-charge (see the [module docs](super)).
pub struct SimBus {
    timing: BusTiming,
    devices: Vec<Box<dyn Device>>,
    now: Instant,
    pending: Option<Pending>,
    deferred: Option<DeferredWrite>,
    write_buf: Vec<u8>,
    remote: bool,
    stats: BusStats,
    /// Every device has been advanced to `now` and none has been called since: advancing to `now`
    /// again has nothing to do ([`Device::advance`] is idempotent at one instant).
    settled: bool,
}

impl fmt::Debug for SimBus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SimBus")
            .field("timing", &self.timing)
            .field(
                "devices",
                &self.devices.iter().map(|d| d.address()).collect::<Vec<_>>(),
            )
            .field("now", &self.now)
            .field("pending", &self.pending)
            .field("stats", &self.stats)
            .finish()
    }
}

impl SimBus {
    /// An empty bus with the given timing.
    pub fn new(timing: BusTiming) -> Self {
        SimBus {
            timing,
            devices: Vec::new(),
            now: Instant::ZERO,
            pending: None,
            deferred: None,
            write_buf: Vec::new(),
            remote: false,
            stats: BusStats::default(),
            settled: false,
        }
    }

    /// The timing in use.
    pub fn timing(&self) -> &BusTiming {
        &self.timing
    }

    /// Changes the timing (takes effect with the next operation).
    pub fn set_timing(&mut self, timing: BusTiming) {
        self.timing = timing;
    }

    /// Attaches a device at its [`Device::address`].
    pub fn attach(&mut self, device: Box<dyn Device>) -> Result<(), AttachError> {
        let a = device.address();
        if a == self.timing.controller_address {
            return Err(AttachError::ControllerAddress(a));
        }
        if self.devices.iter().any(|d| d.address() == a) {
            return Err(AttachError::AddressInUse(a));
        }
        if self.devices.len() >= MAX_DEVICES {
            return Err(AttachError::BusFull);
        }
        self.devices.push(device);
        self.settled = false;
        Ok(())
    }

    /// Removes and returns the device at `address`.
    pub fn detach(&mut self, address: Address) -> Option<Box<dyn Device>> {
        let i = self.devices.iter().position(|d| d.address() == address)?;
        Some(self.devices.remove(i))
    }

    /// The addresses of the attached devices.
    pub fn addresses(&self) -> impl Iterator<Item = Address> + '_ {
        self.devices.iter().map(|d| d.address())
    }

    /// The device at `address`.
    pub fn device(&self, address: Address) -> Option<&dyn Device> {
        self.devices
            .iter()
            .find(|d| d.address() == address)
            .map(|d| &**d)
    }

    /// The device at `address` as its concrete type `T`.
    pub fn device_ref<T: 'static>(&self, address: Address) -> Option<&T> {
        self.device(address)?.as_any().downcast_ref::<T>()
    }

    /// The device at `address` as its concrete type `T`, mutably.
    pub fn device_mut<T: 'static>(&mut self, address: Address) -> Option<&mut T> {
        self.settled = false;
        self.devices
            .iter_mut()
            .find(|d| d.address() == address)?
            .as_any_mut()
            .downcast_mut::<T>()
    }

    /// The bus's own state when it is idle (no operation pending, no write on its way), for a
    /// checkpoint; `None` otherwise. The devices keep their own.
    pub fn idle_state(&self) -> Option<BusState> {
        if self.pending.is_some() || self.deferred.is_some() {
            return None;
        }
        Some(BusState {
            now: self.now,
            remote: self.remote,
            stats: self.stats,
        })
    }

    /// Puts the idle bus into `state` (a [`SimBus::idle_state`]).
    pub fn restore_idle_state(&mut self, state: BusState) {
        self.pending = None;
        self.deferred = None;
        self.write_buf.clear();
        self.settled = false;
        self.now = state.now;
        self.remote = state.remote;
        self.stats = state.stats;
    }

    /// The latest time the bus has seen.
    pub fn now(&self) -> Instant {
        self.now
    }

    /// Lets every device progress to `now` (earlier times than already seen are ignored), and
    /// delivers a completed write on the way. Advancing again to the same instant with no device
    /// called in between is skipped: the host loop and each poll of the controller advance the
    /// bus, mostly to an instant it has reached already.
    pub fn advance(&mut self, now: Instant) {
        if let Some(d) = &self.deferred {
            if d.at <= now {
                let d = self.deferred.take().expect("checked above");
                let at = d.at.max(self.now);
                for dev in self.devices.iter_mut() {
                    dev.advance(at);
                }
                self.now = at;
                if let Some(dev) = self.devices.iter_mut().find(|x| x.address() == d.to) {
                    if dev.responds() {
                        dev.listen(at, &self.write_buf, d.eoi);
                    }
                }
                self.settled = false;
            }
        }
        if now < self.now || (now == self.now && self.settled) {
            return;
        }
        self.now = now;
        for dev in self.devices.iter_mut() {
            dev.advance(now);
        }
        self.settled = true;
    }

    /// The earliest time some device changes state on its own (a capture completes, ...).
    /// A pending operation's completion is [`Controller::ready_at`] instead.
    pub fn next_event(&self) -> Option<Instant> {
        self.devices.iter().filter_map(|d| d.next_event()).min()
    }

    /// Whether REN is asserted.
    pub fn remote_enabled(&self) -> bool {
        self.remote
    }

    /// The counters so far.
    pub fn stats(&self) -> BusStats {
        self.stats
    }

    fn responding(&mut self, a: Address) -> Option<&mut Box<dyn Device>> {
        self.devices
            .iter_mut()
            .find(|d| d.address() == a && d.responds())
    }

    fn finish(&mut self, p: Pending) -> nb::Result<Completion, ErrorKind> {
        self.stats.operations += 1;
        self.stats.command_bytes += p.commands;
        self.stats.data_bytes += p.data;
        self.stats.busy += p.busy;
        if p.result.is_err() {
            self.stats.errors += 1;
        }
        p.result.map_err(nb::Error::Other)
    }
}

impl ErrorType for SimBus {
    type Error = ErrorKind;
}

impl Controller for SimBus {
    fn poll_op(
        &mut self,
        now: Instant,
        op: &mut Operation<'_>,
    ) -> nb::Result<Completion, ErrorKind> {
        self.advance(now);
        let key = OpKey::of(op);
        if let Some(p) = &self.pending {
            if p.key == key {
                if now >= p.done_at {
                    let p = self.pending.take().expect("checked above");
                    return self.finish(p);
                }
                return Err(nb::Error::WouldBlock);
            }
            // A different operation abandons the pending one (and an undelivered write).
            self.pending = None;
            self.deferred = None;
        }
        let p = self.start(now, op);
        if p.done_at <= now {
            self.advance(now);
            return self.finish(p);
        }
        self.pending = Some(p);
        Err(nb::Error::WouldBlock)
    }

    fn ready_at(&self) -> Option<Instant> {
        self.pending.as_ref().map(|p| p.done_at)
    }
}

/// A cloneable handle on one [`SimBus`]: the firmware's driver owns one clone as its controller, the
/// host loop keeps another to advance the bus and reach the devices.
#[derive(Clone, Debug)]
pub struct SharedBus(Rc<RefCell<SimBus>>);

impl SharedBus {
    /// Wraps a bus.
    pub fn new(bus: SimBus) -> Self {
        SharedBus(Rc::new(RefCell::new(bus)))
    }
    /// Borrows the bus (panics if it is mutably borrowed at the same time, a host-loop bug).
    pub fn borrow(&self) -> Ref<'_, SimBus> {
        self.0.borrow()
    }
    /// Borrows the bus mutably.
    pub fn borrow_mut(&self) -> RefMut<'_, SimBus> {
        self.0.borrow_mut()
    }
}

impl ErrorType for SharedBus {
    type Error = ErrorKind;
}

impl Controller for SharedBus {
    fn poll_op(
        &mut self,
        now: Instant,
        op: &mut Operation<'_>,
    ) -> nb::Result<Completion, ErrorKind> {
        self.0.borrow_mut().poll_op(now, op)
    }
    fn ready_at(&self) -> Option<Instant> {
        self.0.borrow().ready_at()
    }
}

#[cfg(test)]
mod tests {
    use super::super::EchoDevice;
    use super::*;
    use crate::{ReadDone, ReadEnd, Terminator};

    fn addr(n: u8) -> Address {
        Address::new(n).unwrap()
    }

    /// Runs `f` until it stops blocking, jumping to the bus's ready time.
    fn run<T>(
        bus: &mut SimBus,
        now: &mut Instant,
        mut f: impl FnMut(&mut SimBus, Instant) -> nb::Result<T, ErrorKind>,
    ) -> Result<T, ErrorKind> {
        for _ in 0..10 {
            match f(bus, *now) {
                Ok(v) => return Ok(v),
                Err(nb::Error::Other(e)) => return Err(e),
                Err(nb::Error::WouldBlock) => *now = bus.ready_at().expect("pending op"),
            }
        }
        panic!("operation never completed");
    }

    #[test]
    fn write_read_charges_time_per_byte() {
        let mut bus = SimBus::new(BusTiming::default());
        bus.attach(Box::new(EchoDevice::new(addr(7)))).unwrap();
        let mut now = Instant::ZERO;
        let msg = [b'x'; 99];
        let mut m = msg.to_vec();
        m.push(b'\n');
        run(&mut bus, &mut now, |b, t| b.write(t, addr(7), &m, true)).unwrap();
        assert_eq!(
            now,
            Instant::ZERO + BusTiming::default().transfer_time(4, 100)
        );
        let t0 = now;
        let mut buf = [0u8; 200];
        let d = run(&mut bus, &mut now, |b, t| {
            b.read(t, addr(7), &mut buf, Terminator::Eoi)
        })
        .unwrap();
        assert_eq!(
            d,
            ReadDone {
                len: 100,
                end: ReadEnd::Eoi
            }
        );
        assert_eq!(&buf[..100], &m[..]);
        assert_eq!(now - t0, Duration::from_micros(10 + 4 + 100));
        let s = bus.stats();
        assert_eq!(
            (s.operations, s.data_bytes, s.command_bytes, s.errors),
            (2, 200, 8, 0)
        );
    }

    #[test]
    fn read_stops_at_terminator_count_and_overrun() {
        let mut bus = SimBus::new(BusTiming::default());
        bus.attach(Box::new(EchoDevice::new(addr(3)))).unwrap();
        bus.device_mut::<EchoDevice>(addr(3))
            .unwrap()
            .queue_output(b"ab,cdefgh\n");
        let mut now = Instant::ZERO;
        let mut buf = [0u8; 8];
        let d = run(&mut bus, &mut now, |b, t| {
            b.read(t, addr(3), &mut buf, Terminator::EoiOrByte(b','))
        })
        .unwrap();
        assert_eq!(
            (d.len, d.end, &buf[..3]),
            (3, ReadEnd::Terminator, &b"ab,"[..])
        );
        let mut small = [0u8; 2];
        let d = run(&mut bus, &mut now, |b, t| {
            b.read(t, addr(3), &mut small, Terminator::Count)
        })
        .unwrap();
        assert_eq!((d.len, d.end, &small), (2, ReadEnd::Full, b"cd"));
        let e = run(&mut bus, &mut now, |b, t| {
            b.read(t, addr(3), &mut small, Terminator::Eoi)
        });
        assert_eq!(e, Err(ErrorKind::Overrun));
        let d = run(&mut bus, &mut now, |b, t| {
            b.read(t, addr(3), &mut buf, Terminator::Eoi)
        })
        .unwrap();
        assert_eq!((&buf[..d.len], d.end), (&b"gh\n"[..], ReadEnd::Eoi));
    }

    #[test]
    fn bus_rules_are_enforced() {
        let mut bus = SimBus::new(BusTiming::default());
        assert_eq!(
            bus.attach(Box::new(EchoDevice::new(addr(0)))),
            Err(AttachError::ControllerAddress(addr(0)))
        );
        for a in 1..=14 {
            bus.attach(Box::new(EchoDevice::new(addr(a)))).unwrap();
        }
        assert_eq!(
            bus.attach(Box::new(EchoDevice::new(addr(3)))),
            Err(AttachError::AddressInUse(addr(3)))
        );
        assert_eq!(
            bus.attach(Box::new(EchoDevice::new(addr(20)))),
            Err(AttachError::BusFull)
        );
        let mut now = Instant::ZERO;
        let e = run(&mut bus, &mut now, |b, t| b.write(t, addr(25), b"x", true));
        assert_eq!(e, Err(ErrorKind::NoListener));
        let start = now;
        let mut buf = [0u8; 4];
        let e = run(&mut bus, &mut now, |b, t| {
            b.read(t, addr(25), &mut buf, Terminator::Eoi)
        });
        assert_eq!(e, Err(ErrorKind::NoTalker));
        assert_eq!(now - start, BusTiming::default().timeout);
        // A present device with nothing to say times out.
        let e = run(&mut bus, &mut now, |b, t| {
            b.read(t, addr(4), &mut buf, Terminator::Eoi)
        });
        assert_eq!(e, Err(ErrorKind::Timeout));
        // A silent device is absent.
        bus.device_mut::<EchoDevice>(addr(5)).unwrap().present = false;
        let e = run(&mut bus, &mut now, |b, t| b.write(t, addr(5), b"x", true));
        assert_eq!(e, Err(ErrorKind::NoListener));
        let e = run(&mut bus, &mut now, |b, t| b.serial_poll(t, addr(5)));
        assert_eq!(e, Err(ErrorKind::Timeout));
    }

    #[test]
    fn serial_poll_srq_clear_trigger_ren() {
        let mut bus = SimBus::new(BusTiming::default());
        let mut d = EchoDevice::new(addr(16));
        d.srq_on_output = true;
        bus.attach(Box::new(d)).unwrap();
        let mut now = Instant::ZERO;
        assert!(!run(&mut bus, &mut now, |b, t| b.srq(t)).unwrap());
        run(&mut bus, &mut now, |b, t| {
            b.write(t, addr(16), b"q\n", true)
        })
        .unwrap();
        assert!(run(&mut bus, &mut now, |b, t| b.srq(t)).unwrap());
        assert_eq!(
            run(&mut bus, &mut now, |b, t| b.serial_poll(t, addr(16))),
            Ok(0x50)
        );
        assert!(!run(&mut bus, &mut now, |b, t| b.srq(t)).unwrap());
        assert_eq!(
            run(&mut bus, &mut now, |b, t| b.serial_poll(t, addr(16))),
            Ok(0x10)
        );
        run(&mut bus, &mut now, |b, t| b.device_clear(t, Some(addr(16)))).unwrap();
        assert_eq!(
            run(&mut bus, &mut now, |b, t| b.serial_poll(t, addr(16))),
            Ok(0x00)
        );
        run(&mut bus, &mut now, |b, t| b.trigger(t, &[addr(16)])).unwrap();
        run(&mut bus, &mut now, |b, t| b.remote_enable(t, true)).unwrap();
        run(&mut bus, &mut now, |b, t| b.interface_clear(t)).unwrap();
        let d = bus.device_ref::<EchoDevice>(addr(16)).unwrap();
        assert_eq!((d.triggers, d.clears, d.remote()), (1, 1, true));
    }

    #[test]
    fn write_is_delivered_at_its_completion_time() {
        let mut bus = SimBus::new(BusTiming::default());
        bus.attach(Box::new(EchoDevice::new(addr(2)))).unwrap();
        // Start a write, then let the host advance the bus past its end: the device has the message.
        assert_eq!(
            bus.write(Instant::ZERO, addr(2), b"hi\n", true),
            Err(nb::Error::WouldBlock)
        );
        let end = bus.ready_at().unwrap();
        bus.advance(end);
        assert_eq!(
            bus.device_mut::<EchoDevice>(addr(2))
                .unwrap()
                .serial_poll(end),
            0x10
        );
        assert_eq!(bus.write(end, addr(2), b"hi\n", true), Ok(()));
        // Abandoning a write drops it.
        assert_eq!(
            bus.write(end, addr(2), b"zz\n", true),
            Err(nb::Error::WouldBlock)
        );
        let mut buf = [0u8; 8];
        let mut now = end;
        let d = run(&mut bus, &mut now, |b, t| {
            b.read(t, addr(2), &mut buf, Terminator::Eoi)
        })
        .unwrap();
        assert_eq!(&buf[..d.len], b"hi\n");
    }
}
