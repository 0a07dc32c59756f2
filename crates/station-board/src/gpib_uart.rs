//! GP-IB through a Prologix GPIB-USB/-ETHERNET or an AR488 (an Arduino running the Prologix
//! command set) on one of the board's UARTs: `gpib::prologix::controller::Prologix`, the no_std
//! controller, over [`Uart`], the board's serial port as the byte link it takes.
//!
//! ```
//! use station_board::gpib_uart::{recorder_bus, Uart};
//! # struct Rx; struct Tx;
//! # impl embedded_hal_nb::serial::ErrorType for Rx { type Error = core::convert::Infallible; }
//! # impl embedded_hal_nb::serial::Read for Rx { fn read(&mut self) -> nb::Result<u8, Self::Error> { Err(nb::Error::WouldBlock) } }
//! # impl embedded_hal_nb::serial::ErrorType for Tx { type Error = core::convert::Infallible; }
//! # impl embedded_hal_nb::serial::Write for Tx {
//! #     fn write(&mut self, _: u8) -> nb::Result<(), Self::Error> { Ok(()) }
//! #     fn flush(&mut self) -> nb::Result<(), Self::Error> { Ok(()) }
//! # }
//! let bus = recorder_bus(Uart::new(Rx, Tx));
//! let _recorder = station_core::dl1080::Dl1080::new(bus, gpib::Address::new(5).unwrap());
//! ```
//!
//! # Contract
//! - [`Uart`]'s `read` waits for at least one byte (the controller asks only when
//!   `read_ready`); `read_ready` never blocks: it takes one byte if the UART has one.
//! - The adapter runs at 115 200 baud, 8N1 (AR488's default; a Prologix USB adapter ignores
//!   the rate).

use embedded_hal_nb::serial::{Read as NbRead, Write as NbWrite};
use gpib::prologix::controller::{Config, Prologix};

/// A UART's receive and transmit halves as an `embedded_io` link.
#[derive(Debug)]
pub struct Uart<R, W> {
    rx: R,
    tx: W,
    held: Option<u8>,
}

impl<R: NbRead<u8>, W: NbWrite<u8>> Uart<R, W> {
    /// The link over `rx` and `tx`.
    pub fn new(rx: R, tx: W) -> Self {
        Uart { rx, tx, held: None }
    }
}

/// A UART error (overrun, framing, noise, parity).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UartError;

impl embedded_io::Error for UartError {
    fn kind(&self) -> embedded_io::ErrorKind {
        embedded_io::ErrorKind::Other
    }
}

impl<R, W> embedded_io::ErrorType for Uart<R, W> {
    type Error = UartError;
}

impl<R: NbRead<u8>, W: NbWrite<u8>> embedded_io::Read for Uart<R, W> {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, UartError> {
        if buf.is_empty() {
            return Ok(0);
        }
        let mut n = 0;
        if let Some(b) = self.held.take() {
            buf[0] = b;
            n = 1;
        }
        while n < buf.len() {
            match self.rx.read() {
                Ok(b) => {
                    buf[n] = b;
                    n += 1;
                }
                Err(nb::Error::WouldBlock) if n > 0 => break,
                Err(nb::Error::WouldBlock) => {}
                Err(nb::Error::Other(_)) => return Err(UartError),
            }
        }
        Ok(n)
    }
}

impl<R: NbRead<u8>, W: NbWrite<u8>> embedded_io::ReadReady for Uart<R, W> {
    fn read_ready(&mut self) -> Result<bool, UartError> {
        if self.held.is_some() {
            return Ok(true);
        }
        match self.rx.read() {
            Ok(b) => {
                self.held = Some(b);
                Ok(true)
            }
            Err(nb::Error::WouldBlock) => Ok(false),
            Err(nb::Error::Other(_)) => Err(UartError),
        }
    }
}

impl<R: NbRead<u8>, W: NbWrite<u8>> embedded_io::Write for Uart<R, W> {
    fn write(&mut self, buf: &[u8]) -> Result<usize, UartError> {
        for &b in buf {
            nb::block!(self.tx.write(b)).map_err(|_| UartError)?;
        }
        Ok(buf.len())
    }
    fn flush(&mut self) -> Result<(), UartError> {
        nb::block!(self.tx.flush()).map_err(|_| UartError)
    }
}

/// The GP-IB controller through the adapter on `uart`, with the Prologix defaults.
pub fn recorder_bus<R: NbRead<u8>, W: NbWrite<u8>>(uart: Uart<R, W>) -> Prologix<Uart<R, W>> {
    Prologix::new(uart, Config::default())
}

#[cfg(test)]
mod tests {
    use super::*;
    use embedded_io::{Read, ReadReady, Write};
    use std::collections::VecDeque;

    struct Rx(VecDeque<u8>);
    impl embedded_hal_nb::serial::ErrorType for Rx {
        type Error = core::convert::Infallible;
    }
    impl NbRead<u8> for Rx {
        fn read(&mut self) -> nb::Result<u8, Self::Error> {
            self.0.pop_front().ok_or(nb::Error::WouldBlock)
        }
    }
    struct Tx(Vec<u8>);
    impl embedded_hal_nb::serial::ErrorType for Tx {
        type Error = core::convert::Infallible;
    }
    impl NbWrite<u8> for Tx {
        fn write(&mut self, b: u8) -> nb::Result<(), Self::Error> {
            self.0.push(b);
            Ok(())
        }
        fn flush(&mut self) -> nb::Result<(), Self::Error> {
            Ok(())
        }
    }

    #[test]
    fn read_ready_holds_the_byte_it_took_for_the_next_read() {
        let mut u = Uart::new(Rx(VecDeque::new()), Tx(Vec::new()));
        assert!(!u.read_ready().unwrap());
        u.rx.0.extend(b"42\n");
        assert!(u.read_ready().unwrap());
        let mut buf = [0u8; 8];
        assert_eq!(u.read(&mut buf).unwrap(), 3);
        assert_eq!(&buf[..3], b"42\n");
        u.write_all(b"++addr 5\n").unwrap();
        assert_eq!(u.tx.0, b"++addr 5\n");
    }
}
