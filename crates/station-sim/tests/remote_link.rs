//! The remote HAL link without QEMU: the board side (`station_link::board::run`) on a thread,
//! over a loopback TCP connection, against `Simulation::remote`. Its events must be the native
//! run's, faults included; a host that gets garbage, a wrong version or silence reports an error.

mod fw_common;

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::time::Duration;

use fw_common::{exp1, exp2, spec};
use station_core::spec::Experiment;
use station_sim::injection::Injection;
use station_sim::runner::{SimEvent, SimSpec, Simulation};

use station_link::board::{Client, NoProbe};

/// A std stream as the board's `embedded_io` transport.
struct Stream(TcpStream);
impl embedded_io::ErrorType for Stream {
    type Error = embedded_io::ErrorKind;
}
impl embedded_io::Read for Stream {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Self::Error> {
        self.0.read(buf).map_err(|_| embedded_io::ErrorKind::Other)
    }
}
impl embedded_io::Write for Stream {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Self::Error> {
        self.0.write(buf).map_err(|_| embedded_io::ErrorKind::Other)
    }
    fn flush(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}

fn pair() -> (TcpStream, TcpStream) {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let board = TcpStream::connect(l.local_addr().unwrap()).unwrap();
    let (host, _) = l.accept().unwrap();
    host.set_read_timeout(Some(Duration::from_secs(10)))
        .unwrap();
    host.set_nodelay(true).unwrap();
    board.set_nodelay(true).unwrap();
    (host, board)
}

fn events(mut sim: Simulation) -> Vec<SimEvent> {
    let mut v = Vec::new();
    while let Some(e) = sim.next_event() {
        // Traces stay on the board in a remote run.
        if let SimEvent::Operation {
            record,
            truth,
            stop_mm,
            ..
        } = e
        {
            v.push(SimEvent::Operation {
                record,
                truth,
                stop_mm,
                trace: None,
            });
        } else {
            v.push(e);
        }
    }
    assert_eq!(sim.link_error(), None);
    v
}

fn remote_events(s: SimSpec) -> Vec<SimEvent> {
    let (host, board) = pair();
    let t = std::thread::spawn(move || {
        let link = core::cell::RefCell::new(Client::new(Stream(board), NoProbe));
        let mut slot = Box::new(None);
        station_link::board::run(&link, "test thread", &mut slot)
    });
    let sim = Simulation::remote(s, Box::new(host), false).unwrap();
    let ev = events(sim);
    assert_eq!(t.join().unwrap(), Ok(()));
    ev
}

#[test]
fn remote_exp1_gives_the_native_events() {
    let mut s = spec(3, Experiment::Exp1(exp1(2, 2, 2, 1)));
    s.trace_ops = vec![2, 5]; // traces too: the host takes them from the simulated recorder
    assert_eq!(
        remote_events(s.clone()),
        events(Simulation::new(s).unwrap())
    );
}

#[test]
fn remote_exp2_gives_the_native_events() {
    let s = spec(4, Experiment::Exp2(exp2(12, 4, 6)));
    assert_eq!(
        remote_events(s.clone()),
        events(Simulation::new(s).unwrap())
    );
}

#[test]
fn remote_faults_give_the_native_events() {
    for f in [
        Injection::BusErrors { at_op: 2, count: 2 },
        Injection::Weld { at_op: 3 },
        Injection::OperatorStop { at_op: 2 },
    ] {
        let mut s = spec(5, Experiment::Exp1(exp1(2, 2, 2, 0)));
        s.faults = vec![f];
        assert_eq!(
            remote_events(s.clone()),
            events(Simulation::new(s).unwrap()),
            "{f:?}"
        );
    }
}

/// A "board" that sends these bytes after its Hello would be answered, then goes silent.
fn host_error(bytes: Vec<u8>) -> String {
    let (host, mut board) = pair();
    host.set_read_timeout(Some(Duration::from_millis(500)))
        .unwrap();
    let t = std::thread::spawn(move || {
        let _ = board.write_all(&bytes);
        let mut sink = Vec::new();
        let _ = board.read_to_end(&mut sink);
        sink
    });
    let s = spec(1, Experiment::Exp1(exp1(1, 1, 1, 0)));
    let e = Simulation::remote(s, Box::new(host), false)
        .unwrap_err()
        .to_string();
    let answered = t.join().unwrap();
    // Whatever it got back are well-formed frames (NAKs), no partial writes.
    assert!(answered.is_empty() || answered.last() == Some(&0));
    e
}

#[test]
fn silence_is_a_timeout() {
    assert!(host_error(vec![]).contains("did not answer"));
}

#[test]
fn garbage_is_naked_then_refused() {
    let mut g = Vec::new();
    for i in 0..40u8 {
        g.extend_from_slice(&[i.wrapping_mul(37) | 1, 0x55, i | 0x80, 0]);
    }
    let e = host_error(g);
    assert!(e.contains("bad frames"), "{e}");
}

#[test]
fn another_version_and_truncation_are_errors_not_hangs() {
    let crc = crc::Crc::<u32>::new(&crc::CRC_32_ISCSI);
    let mut raw = vec![99u8, 1, 0, 1];
    let c = crc.checksum(&raw);
    raw.extend_from_slice(&c.to_le_bytes());
    let mut f = vec![0u8; 64];
    let n = cobs::encode(&raw, &mut f);
    f.truncate(n);
    let mut all = Vec::new();
    for _ in 0..20 {
        all.extend_from_slice(&f);
        all.push(0);
        all.extend_from_slice(&f[..3]); // truncated
        all.push(0);
    }
    let e = host_error(all);
    assert!(e.contains("bad frames"), "{e}");
}
