//! GP-IB option (a): gpib's Prologix controller over the glue's [`Uart`] (a UART's nb halves)
//! against an AR488 transcript: the adapter set-up, a query and its answer, a serial poll.

use gpib::{Address, Controller, Instant, ReadEnd, Terminator};
use station_board::gpib_uart::{recorder_bus, Uart};
use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;

/// The adapter at the UART's far end: when the bytes sent so far begin with the next expected
/// request, its answer arrives on RX.
#[derive(Default)]
struct Adapter {
    steps: VecDeque<(&'static [u8], &'static [u8])>,
    sent: Vec<u8>,
    answer: VecDeque<u8>,
}

#[derive(Clone, Default)]
struct Wire(Rc<RefCell<Adapter>>);
struct Rx(Wire);
struct Tx(Wire);

impl embedded_hal_nb::serial::ErrorType for Rx {
    type Error = core::convert::Infallible;
}
impl embedded_hal_nb::serial::Read<u8> for Rx {
    fn read(&mut self) -> nb::Result<u8, Self::Error> {
        self.0
             .0
            .borrow_mut()
            .answer
            .pop_front()
            .ok_or(nb::Error::WouldBlock)
    }
}
impl embedded_hal_nb::serial::ErrorType for Tx {
    type Error = core::convert::Infallible;
}
impl embedded_hal_nb::serial::Write<u8> for Tx {
    fn write(&mut self, b: u8) -> nb::Result<(), Self::Error> {
        let mut a = self.0 .0.borrow_mut();
        a.sent.push(b);
        while let Some((want, answer)) = a.steps.front().copied() {
            if !a.sent.starts_with(want) {
                break;
            }
            a.sent.drain(..want.len());
            a.answer.extend(answer.iter());
            a.steps.pop_front();
        }
        Ok(())
    }
    fn flush(&mut self) -> nb::Result<(), Self::Error> {
        Ok(())
    }
}

fn complete<T, C: Controller>(
    c: &mut C,
    now: &mut Instant,
    mut op: impl FnMut(&mut C, Instant) -> nb::Result<T, C::Error>,
) -> T {
    for _ in 0..10_000 {
        match op(c, *now) {
            Ok(v) => return v,
            Err(nb::Error::Other(e)) => panic!("{e:?}"),
            Err(nb::Error::WouldBlock) => *now += gpib::Duration::from_millis(1),
        }
    }
    panic!("operation never completed");
}

#[test]
fn a_query_and_a_serial_poll_through_the_uart() {
    let wire = Wire::default();
    wire.0.borrow_mut().steps = [
        (
            &b"++mode 1\n++auto 0\n++eos 3\n++eoi 1\n++eot_enable 0\n++read_tmo_ms 100\n"[..],
            &b""[..],
        ),
        (b"++addr 5\n*IDN?\x1b\n\n", b""),
        (b"++read eoi\n", b"DATA LABORATORIES,DL1080,SIM05,1.0\n"),
        (b"++spoll 5\n", b"81\r\n"),
    ]
    .into_iter()
    .collect();
    let mut bus = recorder_bus(Uart::new(Rx(wire.clone()), Tx(wire.clone())));
    let a = Address::new(5).unwrap();
    let mut now = Instant::ZERO;
    complete(&mut bus, &mut now, |c, t| c.write(t, a, b"*IDN?\n", true));
    let mut buf = [0u8; 80];
    let d = complete(&mut bus, &mut now, |c, t| {
        c.read(t, a, &mut buf, Terminator::Eoi)
    });
    assert_eq!(&buf[..d.len], b"DATA LABORATORIES,DL1080,SIM05,1.0\n");
    assert_eq!(d.end, ReadEnd::Eoi);
    let status = complete(&mut bus, &mut now, |c, t| c.serial_poll(t, a));
    assert_eq!(status, 81);
    let w = wire.0.borrow();
    assert!(w.steps.is_empty(), "steps left: {:?}", w.steps.front());
    assert!(w.sent.is_empty(), "{:?}", String::from_utf8_lossy(&w.sent));
}
