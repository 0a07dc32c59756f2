//! A simulated GP-IB bus on virtual time, the device side of the bus, and a line-level model.
//!
//! - [`Device`]: what a simulated instrument implements: it listens to data bytes, talks, obeys
//!   interface commands (IFC, SDC/DCL, GET, REN, GTL/LLO), answers a serial poll and may request
//!   service. It advances in virtual time on its own ([`Device::advance`], [`Device::next_event`]).
//! - [`SimBus`]: a controller-in-charge that implements [`crate::Controller`] over attached devices at
//!   the message level. Bytes are moved in bulk and the bus time is charged arithmetically
//!   ([`BusTiming`]: per command byte, per data byte, per operation), so a simulated campaign's clock
//!   includes the transfer time without per-byte events.
//! - [`lines`]: the 16 lines themselves, with every attached device running the IEEE-488.1 acceptor
//!   and source handshakes, to test [`crate::bitbang::BitBang`] through its real handshake.
//! - [`SharedBus`]: a cloneable `Rc<RefCell<SimBus>>` handle that also implements the controller, so a
//!   firmware driver can own "its" controller while the host loop advances the same bus.
//!
//! ```
//! use gpib::sim::{BusTiming, EchoDevice, SimBus};
//! use gpib::{Address, Controller, Instant, Terminator};
//!
//! let mut bus = SimBus::new(BusTiming::default());
//! let addr = Address::new(5).unwrap();
//! bus.attach(Box::new(EchoDevice::new(addr))).unwrap();
//! let mut now = Instant::ZERO;
//! // Drive one operation to completion: repeat it at the time the bus says it is ready.
//! loop {
//!     match bus.write(now, addr, b"hello\n", true) {
//!         Ok(()) => break,
//!         Err(nb::Error::WouldBlock) => now = bus.ready_at().unwrap(),
//!         Err(nb::Error::Other(e)) => panic!("{e}"),
//!     }
//! }
//! let mut buf = [0u8; 16];
//! let done = loop {
//!     match bus.read(now, addr, &mut buf, Terminator::Eoi) {
//!         Ok(d) => break d,
//!         Err(nb::Error::WouldBlock) => now = bus.ready_at().unwrap(),
//!         Err(nb::Error::Other(e)) => panic!("{e}"),
//!     }
//! };
//! assert_eq!(&buf[..done.len], b"hello\n");
//! assert!(now > Instant::ZERO); // the transfer took bus time
//! ```
//!
//! # Contract
//! - Addresses are 0-30; at most [`MAX_DEVICES`] devices besides the controller (15 on one bus in all);
//!   an address is used once, and the controller's own address is never a device's.
//! - A device that does not [`Device::responds`] is electrically absent: a write to it fails with
//!   [`crate::ErrorKind::NoListener`], a read from it with [`crate::ErrorKind::NoTalker`] once the read
//!   timeout has passed, a serial poll with [`crate::ErrorKind::Timeout`].
//! - Devices only ever see `now` values that do not go backwards.

mod bus;
mod device;
pub mod lines;

pub use bus::{AttachError, BusState, BusStats, BusTiming, SharedBus, SimBus, MAX_DEVICES};
pub use device::{Device, EchoDevice, InterfaceEvent, Talked};

use crate::{Controller, Duration, Instant};

/// Drives one non-blocking operation to its end in virtual time: calls `op(controller, now)` and,
/// while it would block, moves `now` to [`Controller::ready_at`] (or 1 us on when the controller
/// gives no hint) and calls again. Gives up with `None` after `max_polls` calls.
///
/// For tests and host tools; firmware uses its own poll loop.
pub fn complete<C: Controller + ?Sized, T>(
    controller: &mut C,
    now: &mut Instant,
    max_polls: usize,
    mut op: impl FnMut(&mut C, Instant) -> nb::Result<T, C::Error>,
) -> Option<Result<T, C::Error>> {
    for _ in 0..max_polls {
        match op(controller, *now) {
            Ok(v) => return Some(Ok(v)),
            Err(nb::Error::Other(e)) => return Some(Err(e)),
            Err(nb::Error::WouldBlock) => {
                let next = controller
                    .ready_at()
                    .unwrap_or(*now + Duration::from_micros(1));
                *now = next.max(*now);
            }
        }
    }
    None
}
