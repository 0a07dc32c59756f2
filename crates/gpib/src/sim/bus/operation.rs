//! What each operation does on the message-level bus: its effect on the devices, at once, and the
//! bus time its completion is charged ([`BusTiming`]).

use super::{BusTiming, DeferredWrite, Pending, SimBus};
use crate::opkey::OpKey;
use crate::sim::device::InterfaceEvent;
use crate::{
    Address, Completion, Duration, ErrorKind, Instant, Operation, ReadDone, ReadEnd, Terminator,
};

/// An operation being started: its key, start time and the timing its completion is charged by.
struct Charge {
    key: OpKey,
    now: Instant,
    timing: BusTiming,
}

impl Charge {
    /// Completes after sending `commands` ATN bytes and moving `data` data bytes.
    #[inline]
    fn done(&self, commands: u64, data: u64, result: Result<Completion, ErrorKind>) -> Pending {
        Pending {
            key: self.key,
            done_at: self.now + self.timing.transfer_time(commands, data),
            result,
            commands,
            data,
            busy: self.timing.transfer_time(commands, data),
        }
    }

    /// Fails with `kind` after the bus timeout, having sent `commands` ATN bytes.
    #[inline]
    fn timed_out(&self, commands: u64, kind: ErrorKind) -> Pending {
        Pending {
            key: self.key,
            done_at: self.now + self.timing.timeout,
            result: Err(kind),
            commands,
            data: 0,
            busy: self.timing.timeout,
        }
    }

    /// Completes at once, without bus time (a line set or sensed).
    #[inline]
    fn at_once(&self, result: Result<Completion, ErrorKind>) -> Pending {
        Pending {
            key: self.key,
            done_at: self.now,
            result,
            commands: 0,
            data: 0,
            busy: Duration::ZERO,
        }
    }
}

/// How a read of `got` (into a buffer of `capacity` bytes) ended: at EOI, at the terminator byte
/// `stop`, with the buffer full (an overrun unless the read asked for a count), or `None` when the
/// talker stopped short (the read times out).
#[inline]
fn read_end(
    eoi: bool,
    got: &[u8],
    capacity: usize,
    stop: Option<u8>,
    until: Terminator,
) -> Option<Result<ReadEnd, ErrorKind>> {
    let n = got.len();
    if n == 0 {
        None
    } else if eoi {
        Some(Ok(ReadEnd::Eoi))
    } else if stop.is_some() && stop == Some(got[n - 1]) {
        Some(Ok(ReadEnd::Terminator))
    } else if n == capacity {
        Some(if until == Terminator::Count {
            Ok(ReadEnd::Full)
        } else {
            Err(ErrorKind::Overrun)
        })
    } else {
        None
    }
}

impl SimBus {
    /// Starts `op` at `now`: the devices see it at once, and its completion is charged its bus time.
    pub(super) fn start(&mut self, now: Instant, op: &mut Operation<'_>) -> Pending {
        // The operation may call the devices.
        self.settled = false;
        let c = Charge {
            key: OpKey::of(op),
            now,
            timing: self.timing,
        };
        match op {
            Operation::InterfaceClear => self.start_interface_clear(&c),
            Operation::RemoteEnable(on) => self.start_remote_enable(&c, *on),
            Operation::SrqState => {
                let srq = self.devices.iter().any(|d| d.responds() && d.srq());
                c.at_once(Ok(Completion::Srq(srq)))
            }
            Operation::Write { to, data, eoi } => self.start_write(&c, *to, data, *eoi),
            Operation::Read { from, buf, until } => self.start_read(&c, *from, buf, *until),
            Operation::SerialPoll { of } => self.start_serial_poll(&c, *of),
            Operation::DeviceClear(to) => self.start_device_clear(&c, *to),
            Operation::Trigger(list) => self.start_trigger(&c, list),
        }
    }

    /// IFC: every responding device clears its interface; the pulse takes its time.
    fn start_interface_clear(&mut self, c: &Charge) -> Pending {
        for d in self.devices.iter_mut().filter(|d| d.responds()) {
            d.interface(c.now, InterfaceEvent::InterfaceClear);
        }
        Pending {
            key: c.key,
            done_at: c.now + c.timing.ifc_pulse,
            result: Ok(Completion::Done),
            commands: 0,
            data: 0,
            busy: c.timing.ifc_pulse,
        }
    }

    /// REN: the responding devices hear of a change; setting it again changes nothing.
    fn start_remote_enable(&mut self, c: &Charge, on: bool) -> Pending {
        if on != self.remote {
            self.remote = on;
            for d in self.devices.iter_mut().filter(|d| d.responds()) {
                d.interface(c.now, InterfaceEvent::RemoteEnable(on));
            }
        }
        c.at_once(Ok(Completion::Done))
    }

    /// A write: the bytes are kept and delivered to the listener when the transfer completes.
    fn start_write(&mut self, c: &Charge, to: Address, data: &[u8], eoi: bool) -> Pending {
        // UNL, MTA, LAD ... data ... UNL
        if self.responding(to).is_none() {
            return c.done(3, 0, Err(ErrorKind::NoListener));
        }
        let p = c.done(4, data.len() as u64, Ok(Completion::Done));
        self.write_buf.clear();
        self.write_buf.extend_from_slice(data);
        self.deferred = Some(DeferredWrite {
            at: p.done_at,
            to,
            eoi,
        });
        p
    }

    /// A read: the talker fills `buf` at once; how it ended decides the completion.
    fn start_read(
        &mut self,
        c: &Charge,
        from: Address,
        buf: &mut [u8],
        until: Terminator,
    ) -> Pending {
        // UNL, MLA, TAD ... data ... UNT
        let Some(dev) = self.responding(from) else {
            return c.timed_out(3, ErrorKind::NoTalker);
        };
        if buf.is_empty() {
            return c.done(
                4,
                0,
                Ok(Completion::Read(ReadDone {
                    len: 0,
                    end: ReadEnd::Full,
                })),
            );
        }
        let stop = match until {
            Terminator::EoiOrByte(b) => Some(b),
            _ => None,
        };
        let talked = dev.talk(c.now, buf, stop);
        let n = talked.len.min(buf.len());
        match read_end(talked.eoi, &buf[..n], buf.len(), stop, until) {
            Some(Ok(end)) => c.done(4, n as u64, Ok(Completion::Read(ReadDone { len: n, end }))),
            Some(Err(e)) => c.done(4, n as u64, Err(e)),
            None => {
                let mut p = c.timed_out(3, ErrorKind::Timeout);
                p.data = n as u64;
                p
            }
        }
    }

    /// A serial poll of one device: its status byte.
    fn start_serial_poll(&mut self, c: &Charge, of: Address) -> Pending {
        // UNL, MLA, SPE, TAD, status, SPD, UNT
        match self.responding(of) {
            Some(dev) => {
                let s = dev.serial_poll(c.now);
                c.done(6, 1, Ok(Completion::Status(s)))
            }
            None => c.timed_out(4, ErrorKind::Timeout),
        }
    }

    /// SDC to one device, or DCL to all (`None`); fails when nobody listens.
    fn start_device_clear(&mut self, c: &Charge, to: Option<Address>) -> Pending {
        match to {
            Some(a) => match self.responding(a) {
                Some(dev) => {
                    dev.interface(c.now, InterfaceEvent::DeviceClear);
                    c.done(4, 0, Ok(Completion::Done))
                }
                None => c.done(2, 0, Err(ErrorKind::NoListener)),
            },
            None => {
                let mut any = false;
                for d in self.devices.iter_mut().filter(|d| d.responds()) {
                    d.interface(c.now, InterfaceEvent::DeviceClear);
                    any = true;
                }
                if any {
                    c.done(1, 0, Ok(Completion::Done))
                } else {
                    c.done(1, 0, Err(ErrorKind::NoListener))
                }
            }
        }
    }

    /// GET to the listed devices, all or none: one missing listener fails the whole trigger.
    fn start_trigger(&mut self, c: &Charge, list: &[Address]) -> Pending {
        let n = list.len() as u64;
        if list.iter().any(|a| self.responding(*a).is_none()) {
            return c.done(1 + n, 0, Err(ErrorKind::NoListener));
        }
        for a in list.iter() {
            if let Some(d) = self.responding(*a) {
                d.interface(c.now, InterfaceEvent::Trigger);
            }
        }
        c.done(3 + n, 0, Ok(Completion::Done))
    }
}
