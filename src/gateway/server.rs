//! The TCP side of the gateway: accepting clients, one thread per connection, and the limits.
//!
//! # Contract
//! - At most `max_clients` connections are served; one more is told
//!   `Error: too many connections` and closed.
//! - A connection that sends nothing for `idle_timeout` (idle, or half-open: the peer vanished) is
//!   closed; so is one that does not take an answer within `write_timeout` of its start (a slow
//!   reader): the limit holds for the whole answer, not for each piece the socket takes.
//! - A line longer than [`LINE_MAX`] bytes is answered `Error: line too long` and dropped; a client
//!   that sends more than [`MAX_BAD_LINES`] refused lines in a row is disconnected.
//! - When the bus owner leaves, the rig I/O unit's port is driven to 0 (everything off, load first).

use super::bench::{BenchHandle, Reply, Request};
use super::owner::{Acquired, Owner};
use super::session::{Bus, BusFailure, Session, Settings};
use super::ServerLimits;
use gpib::prologix::line::LineSplitter;
use std::io::{self, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::thread;
use std::time::{Duration, Instant};

/// The longest line a client may send (after unescaping), bytes.
pub const LINE_MAX: usize = 1024;

/// Refused lines in a row (unknown commands, overlong lines, ...) before a client is disconnected.
pub const MAX_BAD_LINES: u32 = 1000;

/// What every connection shares.
#[derive(Debug)]
pub(super) struct Shared {
    pub bench: BenchHandle,
    pub owner: Owner,
    pub limits: ServerLimits,
    pub default_addr: u8,
    pub clients: AtomicUsize,
    pub next_id: AtomicU64,
    pub stop: AtomicBool,
    pub verbose: bool,
}

struct Client {
    id: u64,
    shared: Arc<Shared>,
}

impl Bus for Client {
    fn call(&mut self, req: Request) -> Result<Reply, BusFailure> {
        let s = &self.shared;
        match s.owner.acquire(self.id, s.limits.bus_wait) {
            None => return Err(BusFailure::Busy),
            Some(Acquired::TookOver) => {
                let _ = s.bench.call(Request::Safe);
            }
            Some(Acquired::Kept) => {}
        }
        s.bench.call(req).map_err(BusFailure::Gpib)
    }
}

/// Accepts connections until `shared.stop` is set.
pub(super) fn accept_loop(listener: TcpListener, shared: Arc<Shared>) {
    for conn in listener.incoming() {
        if shared.stop.load(Ordering::Relaxed) {
            return;
        }
        let Ok(stream) = conn else { continue };
        let n = shared.clients.fetch_add(1, Ordering::SeqCst);
        if n >= shared.limits.max_clients {
            shared.clients.fetch_sub(1, Ordering::SeqCst);
            let _ = write_within(
                &stream,
                b"Error: too many connections; try again later\n",
                shared.limits.write_timeout,
            );
            continue;
        }
        let id = shared.next_id.fetch_add(1, Ordering::SeqCst);
        let sh = shared.clone();
        let spawned = thread::Builder::new()
            .name(format!("gateway-client-{id}"))
            .spawn(move || {
                let peer = stream.peer_addr().ok();
                let r = serve(stream, id, sh.clone());
                if sh.owner.release(id) {
                    let _ = sh.bench.call(Request::Safe);
                }
                sh.clients.fetch_sub(1, Ordering::SeqCst);
                if sh.verbose {
                    crate::errln!("gateway: client {id} ({peer:?}) left: {r:?}");
                }
            });
        if spawned.is_err() {
            shared.clients.fetch_sub(1, Ordering::SeqCst);
        }
    }
}

/// Why a connection ended (shown by `--verbose`).
#[derive(Debug)]
#[allow(dead_code)] // the fields are read through Debug
enum Ended {
    Closed,
    Idle,
    TooManyBadLines,
    Io(io::ErrorKind),
}

/// Writes all of `data` within `limit` of now, or fails with `TimedOut`. A socket's own write
/// timeout restarts at each write call that moves some bytes, so a reader that takes a little now
/// and then would stretch it many times over; here each call gets only what is left.
fn write_within(mut stream: &TcpStream, mut data: &[u8], limit: Duration) -> io::Result<()> {
    let deadline = Instant::now() + limit;
    while !data.is_empty() {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(io::ErrorKind::TimedOut.into());
        }
        stream.set_write_timeout(Some(left))?;
        match stream.write(data) {
            Ok(0) => return Err(io::ErrorKind::WriteZero.into()),
            Ok(n) => data = &data[n..],
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

fn serve(stream: TcpStream, id: u64, shared: Arc<Shared>) -> Ended {
    let limits = shared.limits;
    if stream.set_read_timeout(Some(limits.idle_timeout)).is_err()
        || stream
            .set_write_timeout(Some(limits.write_timeout))
            .is_err()
    {
        return Ended::Io(io::ErrorKind::Other);
    }
    let _ = stream.set_nodelay(true);
    let mut session = Session::new(
        Client {
            id,
            shared: shared.clone(),
        },
        Settings::new(shared.default_addr),
    );
    let mut split = LineSplitter::<LINE_MAX>::new();
    let mut buf = [0u8; 4096];
    let mut out = Vec::new();
    let mut bad = 0u32;
    let mut reader = &stream;
    let write = |data: &[u8]| write_within(&stream, data, limits.write_timeout);
    loop {
        if shared.stop.load(Ordering::Relaxed) {
            return Ended::Closed;
        }
        let n = match reader.read(&mut buf) {
            Ok(0) => return Ended::Closed,
            Ok(n) => n,
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) =>
            {
                return Ended::Idle
            }
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Ended::Io(e.kind()),
        };
        for &b in &buf[..n] {
            let Some(line) = split.push(b) else { continue };
            let before = out.len();
            session.line(line, &mut out);
            let refused = out[before..].starts_with(b"Error: ");
            bad = if refused { bad + 1 } else { 0 };
            if bad > MAX_BAD_LINES {
                let _ = write(&out);
                let _ = write(b"Error: too many bad lines; disconnecting\n");
                return Ended::TooManyBadLines;
            }
            if out.len() >= 64 * 1024 {
                if let Err(e) = write(&out) {
                    return Ended::Io(e.kind());
                }
                out.clear();
            }
        }
        if !out.is_empty() {
            if let Err(e) = write(&out) {
                return Ended::Io(e.kind());
            }
            out.clear();
        }
    }
}
