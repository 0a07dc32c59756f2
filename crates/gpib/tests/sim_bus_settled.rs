//! The message-level bus skips advancing its devices again to an instant they have reached with no
//! call in between (`SimBus::advance`), and only then.

use gpib::sim::{BusTiming, Device, InterfaceEvent, SimBus, Talked};
use gpib::{Address, Controller, Duration, Instant};
use std::any::Any;

/// Counts the calls it gets.
#[derive(Default)]
struct Counter {
    advances: u32,
    listens: u32,
}

fn addr() -> Address {
    Address::new(9).unwrap()
}

impl Device for Counter {
    fn address(&self) -> Address {
        addr()
    }
    fn listen(&mut self, _now: Instant, _data: &[u8], _end: bool) {
        self.listens += 1;
    }
    fn talk(&mut self, _now: Instant, _buf: &mut [u8], _stop_after: Option<u8>) -> Talked {
        Talked::default()
    }
    fn interface(&mut self, _now: Instant, _event: InterfaceEvent) {}
    fn serial_poll(&mut self, _now: Instant) -> u8 {
        0
    }
    fn srq(&self) -> bool {
        false
    }
    fn advance(&mut self, _now: Instant) {
        self.advances += 1;
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

fn counts(bus: &mut SimBus) -> (u32, u32) {
    let c = bus.device_mut::<Counter>(addr()).unwrap();
    (c.advances, c.listens)
}

#[test]
fn same_instant_advance_is_skipped_until_a_device_is_called() {
    let mut bus = SimBus::new(BusTiming::default());
    bus.attach(Box::new(Counter::default())).unwrap();
    let t = Instant::ZERO + Duration::from_micros(5);
    bus.advance(t);
    bus.advance(t);
    bus.advance(Instant::ZERO); // earlier: ignored
                                // `device_mut` (in `counts`) may change a device: the next advance runs again.
    assert_eq!(counts(&mut bus), (1, 0));
    bus.advance(t);
    bus.advance(t);
    assert_eq!(counts(&mut bus), (2, 0));
    let t2 = t + Duration::from_micros(5);
    bus.advance(t2);
    bus.advance(t2);
    assert_eq!(counts(&mut bus), (3, 0));
    // An operation (polled at an instant the bus has reached) calls the devices: the advance
    // after it is not skipped; the write is delivered at its completion, then advanced again.
    assert_eq!(
        bus.write(t2, addr(), b"x\n", true),
        Err(nb::Error::WouldBlock)
    );
    let before = counts(&mut bus).0;
    let done = bus.ready_at().unwrap();
    bus.advance(done);
    let (advances, listens) = counts(&mut bus);
    assert_eq!(listens, 1);
    assert_eq!(advances, before + 2); // to the delivery instant, and again after the delivery
    bus.advance(done);
    assert_eq!(counts(&mut bus).0, advances + 1); // after `device_mut`
    bus.advance(done);
    bus.advance(done);
    assert_eq!(counts(&mut bus).0, advances + 2);
}
