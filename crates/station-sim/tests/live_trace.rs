//! A watched simulation (`Simulation::watch_traces`): the trace read back for the watcher is the
//! one `trace_ops` would keep for that operation, and watching changes no event; in process and
//! with the firmware on a board over the link.

mod fw_common;

use fw_common::{exp1, exp2, spec};
use station_core::spec::Experiment;
use station_link::board::{Client, NoProbe};
use station_sim::runner::{LiveTrace, SimEvent, SimSpec, Simulation};
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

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

/// The simulation of `spec` with its firmware on a board run by a thread, over loopback TCP.
fn remote(spec: &SimSpec) -> Simulation {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let board = TcpStream::connect(l.local_addr().unwrap()).unwrap();
    let (host, _) = l.accept().unwrap();
    host.set_read_timeout(Some(std::time::Duration::from_secs(10)))
        .unwrap();
    std::thread::spawn(move || {
        let link = core::cell::RefCell::new(Client::new(Stream(board), NoProbe));
        let mut slot = Box::new(None);
        station_link::board::run(&link, "test thread", &mut slot)
    });
    Simulation::remote(spec.clone(), Box::new(host), false).unwrap()
}

fn native(spec: &SimSpec) -> Simulation {
    Simulation::new(spec.clone()).unwrap()
}

/// The events of `spec` with the watcher asking for a trace after every `every`-th event, and
/// the traces it got.
fn watched(spec: &SimSpec, every: usize) -> (Vec<SimEvent>, Vec<LiveTrace>) {
    watched_on(native(spec), every)
}

fn watched_on(mut sim: Simulation, every: usize) -> (Vec<SimEvent>, Vec<LiveTrace>) {
    let wanted = Arc::new(AtomicBool::new(false));
    sim.watch_traces(Arc::clone(&wanted));
    let (mut events, mut traces) = (Vec::new(), Vec::new());
    while let Some(e) = sim.next_event() {
        events.push(e);
        traces.extend(sim.take_live_trace());
        if events.len() % every == 0 {
            wanted.store(true, Ordering::Relaxed);
        }
    }
    (events, traces)
}

fn unwatched(spec: &SimSpec) -> Vec<SimEvent> {
    unwatched_on(native(spec))
}

fn unwatched_on(mut sim: Simulation) -> Vec<SimEvent> {
    std::iter::from_fn(|| sim.next_event()).collect()
}

/// The kept trace of operation `op` in a run of `spec` that keeps that one.
fn kept(spec: &SimSpec, op: u32) -> station_sim::runner::Trace {
    let mut s = spec.clone();
    s.trace_ops = vec![op];
    kept_of(unwatched(&s), op)
}

fn kept_of(events: Vec<SimEvent>, op: u32) -> station_sim::runner::Trace {
    events
        .into_iter()
        .find_map(|e| match e {
            SimEvent::Operation {
                record,
                trace: Some(t),
                ..
            } if record.op == op => Some(t),
            _ => None,
        })
        .expect("the kept trace")
}

fn check(spec: SimSpec, every: usize, min_traces: usize) {
    let (events, traces) = watched(&spec, every);
    assert_eq!(events, unwatched(&spec), "watching changes no event");
    assert!(traces.len() >= min_traces, "{} traces", traces.len());
    assert!(
        traces.windows(2).all(|w| w[0].op < w[1].op),
        "one per ask, in order"
    );
    for t in &traces {
        assert!(
            !spec.trace_ops.contains(&t.op),
            "a kept one is not read again"
        );
        assert_eq!(t.trace, kept(&spec, t.op), "op {}", t.op);
    }
}

#[test]
fn exp1_traces_read_back_are_the_kept_ones() {
    let mut s = spec(11, Experiment::Exp1(exp1(4, 3, 3, 1)));
    s.trace_ops = vec![2];
    check(s, 5, 3);
}

#[test]
fn exp2_traces_read_back_are_the_kept_ones() {
    check(spec(5, Experiment::Exp2(exp2(48, 4, 6))), 2, 3);
}

#[test]
fn a_board_over_the_link_is_watched_the_same() {
    let s = spec(3, Experiment::Exp1(exp1(3, 2, 2, 1)));
    let (events, traces) = watched_on(remote(&s), 4);
    assert_eq!(
        events,
        unwatched_on(remote(&s)),
        "watching changes no event"
    );
    assert!(traces.len() >= 2, "{} traces", traces.len());
    let t = &traces[1];
    let mut keeping = s.clone();
    keeping.trace_ops = vec![t.op];
    assert_eq!(t.trace, kept_of(unwatched_on(remote(&keeping)), t.op));
}
