//! The Prologix controller against recorded adapter transcripts: what it sends for each operation,
//! and how it takes the adapter's answers apart (text, binary by count, serial poll, timeouts).
use gpib::prologix::controller::{Config, Prologix};
use gpib::{Address, Controller, ErrorKind, Instant, ReadEnd, Terminator};
use std::collections::VecDeque;

/// A link that plays a transcript: when the bytes written so far end with the next expected
/// request, its recorded answer becomes readable.
struct Transcript {
    steps: VecDeque<(&'static [u8], &'static [u8])>,
    tx: Vec<u8>,
    rx: VecDeque<u8>,
}

impl Transcript {
    fn new(steps: &[(&'static [u8], &'static [u8])]) -> Self {
        Transcript {
            steps: steps.iter().copied().collect(),
            tx: Vec::new(),
            rx: VecDeque::new(),
        }
    }
    fn done(&self) {
        assert!(
            self.steps.is_empty(),
            "steps left: {:?}",
            self.steps.front()
        );
        assert!(
            self.tx.is_empty(),
            "unexpected bytes: {:?}",
            String::from_utf8_lossy(&self.tx)
        );
    }
}

impl embedded_io::ErrorType for Transcript {
    type Error = core::convert::Infallible;
}
impl embedded_io::Write for Transcript {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Self::Error> {
        self.tx.extend_from_slice(buf);
        while let Some((want, answer)) = self.steps.front() {
            if self.tx.starts_with(want) {
                self.tx.drain(..want.len());
                self.rx.extend(answer.iter());
                self.steps.pop_front();
            } else {
                break;
            }
        }
        Ok(buf.len())
    }
    fn flush(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}
impl embedded_io::Read for Transcript {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Self::Error> {
        let n = buf.len().min(self.rx.len());
        for b in buf.iter_mut().take(n) {
            *b = self.rx.pop_front().unwrap_or(0);
        }
        Ok(n)
    }
}
impl embedded_io::ReadReady for Transcript {
    fn read_ready(&mut self) -> Result<bool, Self::Error> {
        Ok(!self.rx.is_empty())
    }
}

const SETUP: &[u8] = b"++mode 1\n++auto 0\n++eos 3\n++eoi 1\n++eot_enable 0\n++read_tmo_ms 100\n";

fn complete<T, C: Controller>(
    c: &mut C,
    now: &mut Instant,
    mut op: impl FnMut(&mut C, Instant) -> nb::Result<T, C::Error>,
) -> Result<T, C::Error> {
    for _ in 0..10_000 {
        match op(c, *now) {
            Ok(v) => return Ok(v),
            Err(nb::Error::Other(e)) => return Err(e),
            Err(nb::Error::WouldBlock) => *now += gpib::Duration::from_millis(1),
        }
    }
    panic!("operation never completed");
}

#[test]
fn idn_query_then_block_readout_by_count() {
    let a = Address::new(5).unwrap();
    let mut block = b"#44096".to_vec();
    block.extend((0..4096).map(|i| (i % 256) as u8));
    block.push(b'\n');
    let block: &'static [u8] = Box::leak(block.into_boxed_slice());
    let link = Transcript::new(&[
        (SETUP, b""),
        (b"++addr 5\n*IDN?\x1b\n\n", b""),
        (b"++read eoi\n", b"DATA LABORATORIES,DL1080,SIM05,1.0\n"),
        (b"IS0 F30\x1b\n\n", b""),
        (b"++read eoi\n", block),
        (b"++spoll 5\n", b"81\r\n"),
    ]);
    let mut p = Prologix::new(link, Config::default());
    let mut now = Instant::ZERO;
    complete(&mut p, &mut now, |c, t| c.write(t, a, b"*IDN?\n", true)).unwrap();
    let mut buf = [0u8; 80];
    let d = complete(&mut p, &mut now, |c, t| {
        c.read(t, a, &mut buf, Terminator::Eoi)
    })
    .unwrap();
    assert_eq!(&buf[..d.len], b"DATA LABORATORIES,DL1080,SIM05,1.0\n");
    assert_eq!(d.end, ReadEnd::Eoi);
    complete(&mut p, &mut now, |c, t| c.write(t, a, b"IS0 F30\n", true)).unwrap();
    // the driver's three reads: header by count, 4096 by count, the final LF
    let mut head = [0u8; 6];
    let d = complete(&mut p, &mut now, |c, t| {
        c.read(t, a, &mut head, Terminator::Count)
    })
    .unwrap();
    assert_eq!((&head[..], d.end), (&b"#44096"[..], ReadEnd::Full));
    let mut data = vec![0u8; 4096];
    let d = complete(&mut p, &mut now, |c, t| {
        c.read(t, a, &mut data, Terminator::Count)
    })
    .unwrap();
    assert_eq!(d.len, 4096);
    assert!(
        data.iter().enumerate().all(|(i, b)| *b == (i % 256) as u8),
        "LF (10) bytes inside are data"
    );
    let mut lf = [0u8; 1];
    let d = complete(&mut p, &mut now, |c, t| {
        c.read(t, a, &mut lf, Terminator::Eoi)
    })
    .unwrap();
    assert_eq!((lf[0], d.end), (b'\n', ReadEnd::Eoi));
    let s = complete(&mut p, &mut now, |c, t| c.serial_poll(t, a)).unwrap();
    assert_eq!(s, 81);
    p.into_inner().done();
}

#[test]
fn clear_trigger_ifc_srq_and_escapes() {
    let a = Address::new(9).unwrap();
    let b = Address::new(5).unwrap();
    let link = Transcript::new(&[
        (SETUP, b""),
        (b"++ifc\n", b""),
        (b"++addr 9\n++clr\n", b""),
        (b"++trg 9 5\n", b""),
        (b"++srq\n", b"1\n"),
        (b"OUT 1\x1b+2\x1b\x1b\x1b\r\n", b""),
    ]);
    let mut p = Prologix::new(link, Config::default());
    let mut now = Instant::ZERO;
    complete(&mut p, &mut now, |c, t| c.interface_clear(t)).unwrap();
    complete(&mut p, &mut now, |c, t| c.device_clear(t, Some(a))).unwrap();
    complete(&mut p, &mut now, |c, t| c.trigger(t, &[a, b])).unwrap();
    assert!(complete(&mut p, &mut now, |c, t| c.srq(t)).unwrap());
    complete(&mut p, &mut now, |c, t| {
        c.write(t, a, b"OUT 1+2\x1b\r", true)
    })
    .unwrap();
    p.into_inner().done();
}

#[test]
fn silence_is_a_timeout_and_an_abandoned_message_is_drained() {
    let a = Address::new(5).unwrap();
    let link = Transcript::new(&[
        (SETUP, b""),
        (b"++addr 5\n++read eoi\n", b"#44096\x01\x02\x03"),
        (b"++spoll 5\n", b"16\n"),
    ]);
    let mut p = Prologix::new(link, Config::default());
    let mut now = Instant::ZERO;
    let mut head = [0u8; 6];
    complete(&mut p, &mut now, |c, t| {
        c.read(t, a, &mut head, Terminator::Count)
    })
    .unwrap();
    // the serial poll discards the rest of the block first (quiet for 200 ms), then polls
    let t0 = now;
    let s = complete(&mut p, &mut now, |c, t| c.serial_poll(t, a)).unwrap();
    assert_eq!(s, 16);
    assert!(now.duration_since(t0).as_millis() >= 200);
    // nothing answers a read: Timeout after the configured 2 s
    let mut buf = [0u8; 8];
    let t0 = now;
    let e = complete(&mut p, &mut now, |c, t| {
        c.read(t, a, &mut buf, Terminator::Eoi)
    })
    .unwrap_err();
    assert_eq!(gpib::Error::kind(&e), ErrorKind::Timeout);
    assert!(now.duration_since(t0).as_millis() >= 2000);
}
