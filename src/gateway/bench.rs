//! The simulated bench behind the gateway: the calibrated rig, the DL1080 and the rig I/O unit on a
//! simulated GP-IB bus, running with the wall clock on a thread of their own.
//!
//! The simulation's types are single-threaded (`Rc`), so one thread owns all of them and client
//! sessions send it [`Request`]s through a bounded channel ([`BenchHandle::call`]). Virtual time is
//! the wall time since the bench started (never ahead of it): a bus operation that takes bus time
//! makes the bench thread sleep until it is done, and between requests the thread lets the rig and
//! the recorder run every few milliseconds, so a capture completes and a make settles on time.
//!
//! # Contract
//! - Requests are executed one at a time, in the order they arrive; each has a bounded duration
//!   (the read timeout, at most a few seconds) and a bounded reply ([`MAX_READ`] bytes).
//! - The bench thread ends when every handle is gone.

use gpib::sim::{BusTiming, SimBus};
use gpib::{Address, Controller, Duration, ErrorKind, Instant, ReadEnd, Terminator};
use hal_sim::rig_io::RigIo;
use hal_sim::{Rig, RigConfig, SharedRig};
use std::sync::mpsc;
use std::thread;
use std::time::{Duration as WallDuration, Instant as WallInstant};

/// The most bytes one read returns (a DL1080 text readout is about 16 kB).
pub const MAX_READ: usize = 1 << 20;

/// How often the idle bench lets the rig and recorder run.
const TICK: WallDuration = WallDuration::from_millis(2);

/// What the rig behind the gateway is.
#[derive(Clone, Debug)]
pub struct BenchConfig {
    /// The rig (contacts, stop, force, supply, model parameters).
    pub rig: RigConfig,
    /// The rig's seed.
    pub seed: u64,
    /// The DL1080's address.
    pub recorder: Address,
    /// The rig I/O unit's address.
    pub rig_io: Address,
}

/// One bus operation for the bench.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Request {
    /// Send `data` to `to`, EOI on the last byte when `eoi`.
    Write {
        /// Listener.
        to: Address,
        /// Bytes.
        data: Vec<u8>,
        /// EOI with the last byte.
        eoi: bool,
    },
    /// Read from `from` until EOI (or the byte `until`), giving up `timeout` after the last byte.
    Read {
        /// Talker.
        from: Address,
        /// Stop after this byte too.
        until: Option<u8>,
        /// How long to wait for the talker.
        timeout: Duration,
    },
    /// Serial poll.
    SerialPoll(Address),
    /// Selected (`Some`) or universal device clear.
    Clear(Option<Address>),
    /// Group Execute Trigger.
    Trigger(Vec<Address>),
    /// Pulse IFC.
    InterfaceClear,
    /// Assert or release REN.
    RemoteEnable(bool),
    /// The SRQ line.
    Srq,
    /// Drive the rig I/O unit's port to 0 (a client left the bus).
    Safe,
}

/// The bench's answer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Reply {
    /// Done.
    Done,
    /// Bytes read and whether the last came with EOI (false: the read timed out after them).
    Bytes(Vec<u8>, bool),
    /// A serial-poll status byte.
    Status(u8),
    /// The SRQ line.
    Srq(bool),
}

type Job = (Request, mpsc::SyncSender<Result<Reply, ErrorKind>>);

/// A cloneable handle to the bench thread.
#[derive(Clone, Debug)]
pub struct BenchHandle {
    tx: mpsc::SyncSender<Job>,
}

impl BenchHandle {
    /// Starts the bench thread.
    pub fn start(config: BenchConfig) -> std::io::Result<BenchHandle> {
        let (tx, rx) = mpsc::sync_channel::<Job>(16);
        thread::Builder::new()
            .name("gateway-bench".into())
            .spawn(move || Bench::new(config).run(rx))?;
        Ok(BenchHandle { tx })
    }

    /// Executes `req` and waits for its answer; `Err(ErrorKind::Other)` when the bench is gone.
    pub fn call(&self, req: Request) -> Result<Reply, ErrorKind> {
        let (tx, rx) = mpsc::sync_channel(1);
        self.tx.send((req, tx)).map_err(|_| ErrorKind::Other)?;
        rx.recv().map_err(|_| ErrorKind::Other)?
    }
}

struct Bench {
    bus: SimBus,
    rig: SharedRig,
    rig_io: Address,
    start: WallInstant,
    last: Instant,
}

impl Bench {
    fn new(c: BenchConfig) -> Bench {
        let rig = SharedRig::new(Rig::new(c.rig, c.seed));
        let mut bus = SimBus::new(BusTiming::default());
        // Two distinct addresses, neither the controller's (checked by the caller): attach cannot
        // fail; if it did, the device would answer nothing, which clients see as no listener.
        let _ = bus.attach(Box::new(dl1080_sim::SimDl1080::new(
            c.recorder,
            rig.clone(),
        )));
        let _ = bus.attach(Box::new(RigIo::new(c.rig_io, rig.clone())));
        Bench {
            bus,
            rig,
            rig_io: c.rig_io,
            start: WallInstant::now(),
            last: Instant::ZERO,
        }
    }

    fn run(mut self, rx: mpsc::Receiver<Job>) {
        loop {
            match rx.recv_timeout(TICK) {
                Ok((req, reply)) => {
                    let r = self.execute(req);
                    let _ = reply.send(r);
                }
                Err(mpsc::RecvTimeoutError::Timeout) => self.tick(),
                Err(mpsc::RecvTimeoutError::Disconnected) => return,
            }
        }
    }

    /// Virtual now: the wall time since the start, never going backwards.
    fn now(&mut self) -> Instant {
        let ns = u64::try_from(self.start.elapsed().as_nanos()).unwrap_or(u64::MAX);
        self.last = self.last.max(Instant::from_nanos(ns));
        self.last
    }

    fn tick(&mut self) {
        let now = self.now();
        self.bus.advance(now);
        self.rig.0.borrow_mut().advance(now);
    }

    /// Sleeps until the virtual time `at` has come on the wall clock.
    fn sleep_until(&mut self, at: Instant) {
        let now = self.now();
        let ahead = at.checked_duration_since(now).unwrap_or(Duration::ZERO);
        thread::sleep(WallDuration::from_nanos(ahead.as_nanos()).min(WallDuration::from_secs(5)));
    }

    fn drive<T>(
        &mut self,
        mut op: impl FnMut(&mut SimBus, Instant) -> nb::Result<T, ErrorKind>,
    ) -> Result<T, ErrorKind> {
        loop {
            self.tick();
            let now = self.last;
            match op(&mut self.bus, now) {
                Ok(v) => return Ok(v),
                Err(nb::Error::Other(e)) => return Err(e),
                Err(nb::Error::WouldBlock) => {
                    let at = self
                        .bus
                        .ready_at()
                        .unwrap_or(now + Duration::from_micros(100));
                    self.sleep_until(at);
                }
            }
        }
    }

    fn execute(&mut self, req: Request) -> Result<Reply, ErrorKind> {
        match req {
            Request::Write { to, data, eoi } => {
                self.drive(|b, t| b.write(t, to, &data, eoi))?;
                // Deliver the message now, so a port write takes effect at once.
                self.tick();
                Ok(Reply::Done)
            }
            Request::Read {
                from,
                until,
                timeout,
            } => self.read(from, until, timeout),
            Request::SerialPoll(a) => self.drive(|b, t| b.serial_poll(t, a)).map(Reply::Status),
            Request::Clear(a) => self.drive(|b, t| b.device_clear(t, a)).map(|_| Reply::Done),
            Request::Trigger(list) => self.drive(|b, t| b.trigger(t, &list)).map(|_| Reply::Done),
            Request::InterfaceClear => self.drive(|b, t| b.interface_clear(t)).map(|_| Reply::Done),
            Request::RemoteEnable(on) => self
                .drive(|b, t| b.remote_enable(t, on))
                .map(|_| Reply::Done),
            Request::Srq => self.drive(|b, t| b.srq(t)).map(Reply::Srq),
            Request::Safe => {
                let now = self.now();
                if let Some(io) = self.bus.device_mut::<RigIo>(self.rig_io) {
                    io.safe(now);
                }
                Ok(Reply::Done)
            }
        }
    }

    fn read(
        &mut self,
        from: Address,
        until: Option<u8>,
        timeout: Duration,
    ) -> Result<Reply, ErrorKind> {
        let mut timing = *self.bus.timing();
        timing.timeout = timeout;
        self.bus.set_timing(timing);
        let mut data = Vec::new();
        let mut chunk = vec![0u8; 4096];
        let term = match until {
            Some(b) => Terminator::EoiOrByte(b),
            None => Terminator::Count,
        };
        while data.len() < MAX_READ {
            match self.drive(|b, t| b.read(t, from, &mut chunk, term)) {
                Ok(done) => {
                    data.extend_from_slice(&chunk[..done.len]);
                    match done.end {
                        ReadEnd::Full => continue,
                        ReadEnd::Eoi => return Ok(Reply::Bytes(data, true)),
                        ReadEnd::Terminator => return Ok(Reply::Bytes(data, false)),
                    }
                }
                Err(ErrorKind::Timeout) => return Ok(Reply::Bytes(data, false)),
                Err(e) if data.is_empty() => return Err(e),
                Err(_) => return Ok(Reply::Bytes(data, false)),
            }
        }
        Ok(Reply::Bytes(data, false))
    }
}
