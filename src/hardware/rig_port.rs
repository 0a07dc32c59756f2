//! The rig I/O of a real-time run: the rig I/O unit's port as the firmware's pins, the DL1080
//! over the same adapter, all on one shared Prologix controller.
//!
//! Output lines are bits of the unit's port (0 load, 1 solenoid, 2 change-over, 3 probe): a pin
//! write sends `OUT <port>`. The contact-status input is bit 7 of the unit's serial-poll byte (one
//! bus operation per read). The unit has no load cell: [`FixedForce`] reports the campaign's force.
//!
//! # Contract
//! - A pin write or contact read is one blocking bus operation on the wall clock, bounded by the
//!   controller's timeout; a failure is the pin's error (the firmware treats it as a fault).

use gpib::prologix::controller::{Config, Prologix, PrologixError};
use gpib::prologix::link::{LinkError, ThreadLink};
use gpib::{Address, Completion, Controller, ErrorType, Instant, Operation};
use std::cell::{Cell, RefCell};
use std::rc::Rc;
use std::time::Instant as WallInstant;

/// Wall time as the firmware's `Instant`, from a common start.
#[derive(Clone, Copy, Debug)]
pub struct WallClock(WallInstant);

impl WallClock {
    /// A clock starting at zero now.
    pub fn start() -> Self {
        WallClock(WallInstant::now())
    }
    /// Time since the start.
    pub fn now(&self) -> Instant {
        Instant::from_nanos(u64::try_from(self.0.elapsed().as_nanos()).unwrap_or(u64::MAX))
    }
    /// Sleeps until `at` (at most `cap`).
    pub fn sleep_until(&self, at: Instant, cap: std::time::Duration) {
        let ahead = at.checked_duration_since(self.now()).unwrap_or_default();
        std::thread::sleep(std::time::Duration::from_nanos(ahead.as_nanos()).min(cap));
    }
}

/// The adapter, shared by the recorder driver and the port.
#[derive(Clone, Debug)]
pub struct SharedAdapter(Rc<RefCell<Prologix<ThreadLink>>>);

impl SharedAdapter {
    /// Wraps a controller on `link`.
    pub fn new(link: ThreadLink, config: Config) -> Self {
        SharedAdapter(Rc::new(RefCell::new(Prologix::new(link, config))))
    }

    /// Runs one operation to its end on the wall clock.
    pub fn block<T>(
        &self,
        clock: &WallClock,
        mut op: impl FnMut(&mut Prologix<ThreadLink>, Instant) -> nb::Result<T, AdapterError>,
    ) -> Result<T, AdapterError> {
        loop {
            let r = op(&mut self.0.borrow_mut(), clock.now());
            match r {
                Ok(v) => return Ok(v),
                Err(nb::Error::Other(e)) => return Err(e),
                Err(nb::Error::WouldBlock) => {
                    std::thread::sleep(std::time::Duration::from_micros(100))
                }
            }
        }
    }
}

/// The adapter's error.
pub type AdapterError = PrologixError<LinkError>;

impl ErrorType for SharedAdapter {
    type Error = AdapterError;
}

impl Controller for SharedAdapter {
    fn poll_op(
        &mut self,
        now: Instant,
        op: &mut Operation<'_>,
    ) -> nb::Result<Completion, AdapterError> {
        self.0.borrow_mut().poll_op(now, op)
    }
}

#[derive(Debug)]
struct Port {
    adapter: SharedAdapter,
    clock: WallClock,
    address: Address,
    bits: Cell<u8>,
}

impl Port {
    fn write(&self, bit: u8, on: bool) -> Result<(), embedded_hal::digital::ErrorKind> {
        let old = self.bits.get();
        let new = if on { old | bit } else { old & !bit };
        if new == old {
            return Ok(());
        }
        let mut msg = [0u8; 8];
        let text = format!("OUT {new}\n");
        let n = text.len().min(msg.len());
        msg[..n].copy_from_slice(&text.as_bytes()[..n]);
        let a = self.address;
        self.adapter
            .block(&self.clock, |c, t| c.write(t, a, &msg[..n], true))
            .map_err(|_| embedded_hal::digital::ErrorKind::Other)?;
        self.bits.set(new);
        Ok(())
    }
    fn contact(&self) -> Result<bool, embedded_hal::digital::ErrorKind> {
        let a = self.address;
        let stb = self
            .adapter
            .block(&self.clock, |c, t| c.serial_poll(t, a))
            .map_err(|_| embedded_hal::digital::ErrorKind::Other)?;
        Ok(stb & hal_sim::rig_io::STB_CONTACT != 0)
    }
}

/// The rig I/O unit's port.
#[derive(Clone, Debug)]
pub struct RigPort(Rc<Port>);

impl RigPort {
    /// The unit at `address` on `adapter`; its port is written 0 first.
    pub fn new(
        adapter: SharedAdapter,
        clock: WallClock,
        address: Address,
    ) -> Result<Self, AdapterError> {
        adapter.block(&clock, |c, t| c.write(t, address, b"*CLS;OUT 0\n", true))?;
        Ok(RigPort(Rc::new(Port {
            adapter,
            clock,
            address,
            bits: Cell::new(0),
        })))
    }
    /// The output line of port bit `bit` (a mask).
    pub fn pin(&self, bit: u8) -> PortPin {
        PortPin {
            port: self.0.clone(),
            bit,
        }
    }
    /// The contact-status input.
    pub fn contact(&self) -> ContactInput {
        ContactInput(self.0.clone())
    }
    /// Writes the port to 0 (everything off, load first: the unit orders it).
    pub fn safe(&self) {
        let _ = self.0.write(0xFF, false);
    }
}

/// One output line of the rig I/O unit.
#[derive(Clone, Debug)]
pub struct PortPin {
    port: Rc<Port>,
    bit: u8,
}

impl embedded_hal::digital::ErrorType for PortPin {
    type Error = embedded_hal::digital::ErrorKind;
}

impl embedded_hal::digital::OutputPin for PortPin {
    fn set_low(&mut self) -> Result<(), Self::Error> {
        self.port.write(self.bit, false)
    }
    fn set_high(&mut self) -> Result<(), Self::Error> {
        self.port.write(self.bit, true)
    }
}

/// The contact-status input (bit 7 of the unit's serial-poll byte; high = closed).
#[derive(Clone, Debug)]
pub struct ContactInput(Rc<Port>);

impl embedded_hal::digital::ErrorType for ContactInput {
    type Error = embedded_hal::digital::ErrorKind;
}

impl embedded_hal::digital::InputPin for ContactInput {
    fn is_high(&mut self) -> Result<bool, Self::Error> {
        self.0.contact()
    }
    fn is_low(&mut self) -> Result<bool, Self::Error> {
        self.0.contact().map(|c| !c)
    }
}

/// A force "sensor" that reports a fixed force (the rig I/O unit has no load cell).
#[derive(Clone, Copy, Debug)]
pub struct FixedForce(pub f32);

impl station_core::hal::ForceSensor for FixedForce {
    fn read_force(&mut self, _now: Instant) -> nb::Result<f32, Self::Error> {
        Ok(self.0)
    }
}

impl station_core::hal::ErrorType for FixedForce {
    type Error = station_core::hal::ErrorKind;
}
