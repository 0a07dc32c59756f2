//! The host link's transport: USART2 on PA2/PA3, wired to the ST-LINK/V2-1's virtual COM port
//! (`/dev/ttyACM0` on the host), 115 200 baud 8N1, with a read timeout from the board's clock.

use station_board::clock::Clock;
use station_time::Duration;

/// USART2's halves as an `embedded_io` link whose reads time out.
pub struct Vcp<R, W> {
    rx: R,
    tx: W,
    timeout: Duration,
}

impl<R, W> Vcp<R, W> {
    /// The link over `rx` and `tx`; a read that sees no byte for `timeout` fails.
    pub fn new(rx: R, tx: W, timeout: Duration) -> Self {
        Vcp { rx, tx, timeout }
    }
}

/// The link failed: a UART error, or no byte within the timeout.
#[derive(Debug)]
pub struct VcpError;

impl embedded_io::Error for VcpError {
    fn kind(&self) -> embedded_io::ErrorKind {
        embedded_io::ErrorKind::TimedOut
    }
}

impl<R, W> embedded_io::ErrorType for Vcp<R, W> {
    type Error = VcpError;
}

impl<R: embedded_hal_nb::serial::Read<u8>, W> embedded_io::Read for Vcp<R, W> {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, VcpError> {
        if buf.is_empty() {
            return Ok(0);
        }
        let give_up = crate::timer::CLOCK.now() + self.timeout;
        loop {
            match self.rx.read() {
                Ok(b) => {
                    buf[0] = b;
                    return Ok(1);
                }
                Err(nb::Error::WouldBlock) if crate::timer::CLOCK.now() < give_up => {
                    crate::sleep::feed_watchdog();
                }
                Err(_) => return Err(VcpError),
            }
        }
    }
}

impl<R, W: embedded_io::Write> embedded_io::Write for Vcp<R, W> {
    fn write(&mut self, buf: &[u8]) -> Result<usize, VcpError> {
        self.tx.write(buf).map_err(|_| VcpError)
    }
    fn flush(&mut self) -> Result<(), VcpError> {
        self.tx.flush().map_err(|_| VcpError)
    }
}
