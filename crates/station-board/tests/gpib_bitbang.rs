//! GP-IB option (b): gpib's bit-bang controller through [`Transceivers`] moves a message to a
//! simulated device and back over the line-level bus model, TE high while it talks and low while
//! it listens.

use gpib::bitbang::{BitBang, BitBangConfig, PinLines};
use gpib::sim::lines::{LineBus, SimPin};
use gpib::sim::EchoDevice;
use gpib::{Address, Controller, Duration, Instant, ReadEnd, Terminator};
use station_board::gpib_pins::Transceivers;
use std::cell::RefCell;
use std::rc::Rc;

/// The TE pin, logging its level changes.
#[derive(Clone, Default)]
struct Te(Rc<RefCell<Vec<bool>>>);
impl embedded_hal::digital::ErrorType for Te {
    type Error = core::convert::Infallible;
}
impl embedded_hal::digital::OutputPin for Te {
    fn set_low(&mut self) -> Result<(), Self::Error> {
        self.0.borrow_mut().push(false);
        Ok(())
    }
    fn set_high(&mut self) -> Result<(), Self::Error> {
        self.0.borrow_mut().push(true);
        Ok(())
    }
}

type Ctl = BitBang<Transceivers<PinLines<SimPin>, Te>>;

fn until_done<T, E: core::fmt::Debug>(
    bus: &LineBus,
    ctl: &mut Ctl,
    now: &mut Instant,
    mut f: impl FnMut(&mut Ctl, Instant) -> nb::Result<T, E>,
) -> T {
    for _ in 0..5_000_000 {
        bus.advance(*now);
        match f(ctl, *now) {
            Ok(v) => return v,
            Err(nb::Error::Other(e)) => panic!("{e:?}"),
            Err(nb::Error::WouldBlock) => {
                *now = ctl
                    .ready_at()
                    .unwrap_or(*now + Duration::from_micros(1))
                    .max(*now)
            }
        }
    }
    panic!("never finished");
}

#[test]
fn a_message_goes_out_and_back_with_te_following_the_direction() {
    let address = Address::new(9).unwrap();
    let bus = LineBus::new(Address::new(0).unwrap());
    bus.attach(Box::new(EchoDevice::new(address))).unwrap();
    let te = Te::default();
    let lines = Transceivers::new(bus.pins(), te.clone()).unwrap();
    let mut ctl: Ctl = BitBang::new(lines, BitBangConfig::default());
    let mut now = Instant::ZERO;
    let msg = b"LV? 1\n";
    until_done(&bus, &mut ctl, &mut now, |c, t| {
        c.write(t, address, msg, true)
    });
    let mut buf = [0u8; 64];
    let done = until_done(&bus, &mut ctl, &mut now, |c, t| {
        c.read(t, address, &mut buf, Terminator::Eoi)
    });
    assert_eq!(&buf[..done.len], msg);
    assert_eq!(done.end, ReadEnd::Eoi);
    let log = te.0.borrow();
    // Low at the start (listening), high to address and write, low to read the answer, high
    // again for the commands that end the read (untalk, unlisten).
    assert_eq!(log.first(), Some(&false));
    assert!(log.windows(3).any(|w| w == [true, false, true]), "{log:?}");
}
