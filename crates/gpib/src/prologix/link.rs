//! A host link (feature `std`) for the [`super::controller::Prologix`] controller: any std byte
//! stream (a `TcpStream` to a GPIB-ETHERNET adapter or gateway, the device file of a serial
//! adapter) as embedded-io `Read + Write + ReadReady`.
//!
//! A reader thread moves incoming bytes into a bounded channel, so its `ReadReady::read_ready` never
//! blocks on any kind of stream.
//!
//! ```no_run
//! use gpib::prologix::controller::{Config, Prologix};
//! use gpib::prologix::link::ThreadLink;
//! let link = ThreadLink::tcp("127.0.0.1:1234").unwrap();
//! let mut bus = Prologix::new(link, Config::default());
//! # let _ = &mut bus;
//! ```
//!
//! # Contract
//! - At most 64 chunks of up to 4 kB wait in the channel (the reader thread then waits): memory is
//!   bounded. The thread ends when the stream ends or fails, or the link is dropped (at its next
//!   chunk).
//! - Once the stream has ended, reads fail with [`LinkError`] of kind `BrokenPipe`.

use std::io::{self, Write as _};
use std::net::{TcpStream, ToSocketAddrs};
use std::sync::mpsc;
use std::time::Duration;

/// The link's error: the std I/O error kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LinkError(pub io::ErrorKind);

impl embedded_io::Error for LinkError {
    fn kind(&self) -> embedded_io::ErrorKind {
        match self.0 {
            io::ErrorKind::TimedOut => embedded_io::ErrorKind::TimedOut,
            io::ErrorKind::BrokenPipe => embedded_io::ErrorKind::BrokenPipe,
            io::ErrorKind::ConnectionReset => embedded_io::ErrorKind::ConnectionReset,
            _ => embedded_io::ErrorKind::Other,
        }
    }
}

impl std::fmt::Display for LinkError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", io::Error::from(self.0))
    }
}

impl std::error::Error for LinkError {}

/// A std stream as an embedded-io link.
pub struct ThreadLink {
    writer: Box<dyn io::Write + Send>,
    rx: mpsc::Receiver<Vec<u8>>,
    buf: Vec<u8>,
    pos: usize,
    ended: bool,
}

impl std::fmt::Debug for ThreadLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ThreadLink")
            .field("buffered", &(self.buf.len() - self.pos))
            .field("ended", &self.ended)
            .finish()
    }
}

impl ThreadLink {
    /// A link reading `reader` on a thread of its own and writing `writer`.
    pub fn new(
        reader: impl io::Read + Send + 'static,
        writer: impl io::Write + Send + 'static,
    ) -> io::Result<Self> {
        let (tx, rx) = mpsc::sync_channel(64);
        std::thread::Builder::new()
            .name("prologix-link".into())
            .spawn(move || {
                let mut reader = reader;
                let mut chunk = [0u8; 4096];
                loop {
                    match reader.read(&mut chunk) {
                        Ok(0) | Err(_) => return,
                        Ok(n) => {
                            if tx.send(chunk[..n].to_vec()).is_err() {
                                return;
                            }
                        }
                    }
                }
            })?;
        Ok(ThreadLink {
            writer: Box::new(writer),
            rx,
            buf: Vec::new(),
            pos: 0,
            ended: false,
        })
    }

    /// A TCP connection (a GPIB-ETHERNET adapter, `station gateway`), with a 10 s write timeout.
    pub fn tcp(addr: impl ToSocketAddrs) -> io::Result<Self> {
        let s = TcpStream::connect(addr)?;
        s.set_nodelay(true)?;
        s.set_write_timeout(Some(Duration::from_secs(10)))?;
        let r = s.try_clone()?;
        Self::new(r, s)
    }

    /// A serial adapter's device file (a Prologix GPIB-USB or an AR488), opened read-write. Set the
    /// line up first (`stty -F /dev/ttyUSB0 115200 raw -echo`). Anything that is not a terminal
    /// (a serial port is one) is refused before a byte is written: a regular file, a pipe,
    /// `/dev/null` (`ErrorKind::InvalidInput`).
    pub fn serial(path: &std::path::Path) -> io::Result<Self> {
        use std::io::IsTerminal;
        let f = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)?;
        if !f.is_terminal() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "{} is not a terminal or serial device; nothing was written to it",
                    path.display()
                ),
            ));
        }
        let r = f.try_clone()?;
        Self::new(r, f)
    }

    fn fill(&mut self) -> bool {
        if self.pos < self.buf.len() {
            return true;
        }
        match self.rx.try_recv() {
            Ok(chunk) => {
                self.buf = chunk;
                self.pos = 0;
                true
            }
            Err(mpsc::TryRecvError::Empty) => false,
            Err(mpsc::TryRecvError::Disconnected) => {
                self.ended = true;
                false
            }
        }
    }
}

impl embedded_io::ErrorType for ThreadLink {
    type Error = LinkError;
}

impl embedded_io::ReadReady for ThreadLink {
    fn read_ready(&mut self) -> Result<bool, LinkError> {
        let ready = self.fill();
        if !ready && self.ended {
            return Err(LinkError(io::ErrorKind::BrokenPipe));
        }
        Ok(ready)
    }
}

impl embedded_io::Read for ThreadLink {
    fn read(&mut self, out: &mut [u8]) -> Result<usize, LinkError> {
        if !self.fill() {
            if self.ended {
                return Err(LinkError(io::ErrorKind::BrokenPipe));
            }
            // Blocking read semantics: wait for the next chunk.
            match self.rx.recv() {
                Ok(chunk) => {
                    self.buf = chunk;
                    self.pos = 0;
                }
                Err(_) => {
                    self.ended = true;
                    return Err(LinkError(io::ErrorKind::BrokenPipe));
                }
            }
        }
        let n = out.len().min(self.buf.len() - self.pos);
        out[..n].copy_from_slice(&self.buf[self.pos..self.pos + n]);
        self.pos += n;
        Ok(n)
    }
}

impl embedded_io::Write for ThreadLink {
    fn write(&mut self, buf: &[u8]) -> Result<usize, LinkError> {
        self.writer.write(buf).map_err(|e| LinkError(e.kind()))
    }
    fn flush(&mut self) -> Result<(), LinkError> {
        self.writer.flush().map_err(|e| LinkError(e.kind()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_serial_link_refuses_a_regular_file_and_leaves_it_as_it_was() {
        let path = std::env::temp_dir().join(format!("gpib-link-test-{}", std::process::id()));
        std::fs::write(&path, "my notes").unwrap();
        let Err(e) = ThreadLink::serial(&path) else {
            panic!("a regular file is no serial device");
        };
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert!(
            e.to_string().contains("not a terminal or serial device"),
            "{e}"
        );
        assert_eq!(std::fs::read(&path).unwrap(), b"my notes");
        std::fs::remove_file(&path).unwrap();
    }
}
