//! The device side of the simulated bus: the [`Device`] trait and a small [`EchoDevice`].
//!
//! A device never sees the addressing itself: the bus (message-level [`super::SimBus`] or the
//! line-level [`super::lines::LineBus`]) decodes the ATN command bytes and calls [`Device::listen`]
//! while the device is an addressed listener, [`Device::talk`] while it is the addressed talker,
//! [`Device::serial_poll`] in a serial poll and [`Device::interface`] for the interface messages
//! addressed to it.
//!
//! # Contract
//! - [`Device::listen`] may be called with any chunking of a message (one byte at a time on the line
//!   level, whole messages on the message level); `end` says that the last byte of the chunk came with
//!   EOI.
//! - [`Device::talk`] copies at most `buf.len()` bytes of its pending output, stops after the byte
//!   `stop_after` when given, and after the last byte of a message (which it reports with
//!   `eoi: true`); unread bytes stay queued for the next call. No output pending gives `len: 0`.
//! - `now` never goes backwards across the calls a bus makes. Devices must not panic on any input.
//! - [`Device::advance`] is idempotent at one instant: a second `advance(now)` with no other call
//!   in between changes nothing (the message-level bus skips it).

use crate::{Address, Instant};
use std::any::Any;

/// An interface message (other than addressing) that reaches a device.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InterfaceEvent {
    /// IFC was pulsed: the device is unaddressed (the bus already did that) and resets its interface.
    InterfaceClear,
    /// Selected Device Clear or the universal DCL: clear input/output buffers, reset to a known state.
    DeviceClear,
    /// Group Execute Trigger.
    Trigger,
    /// REN changed to the given state.
    RemoteEnable(bool),
    /// Go To Local.
    GoToLocal,
    /// Local Lockout.
    LocalLockout,
}

/// What [`Device::talk`] produced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Talked {
    /// Bytes copied to the start of the buffer.
    pub len: usize,
    /// The last copied byte carried EOI (end of the device's message).
    pub eoi: bool,
}

/// A simulated instrument on the GP-IB bus.
pub trait Device: Any {
    /// The device's primary address.
    fn address(&self) -> Address;

    /// False while the device is switched off / faulty: it drives no line and answers nothing.
    fn responds(&self) -> bool {
        true
    }

    /// Data bytes received as an addressed listener.
    fn listen(&mut self, now: Instant, data: &[u8], end: bool);

    /// Output as the addressed talker (see the module contract).
    fn talk(&mut self, now: Instant, buf: &mut [u8], stop_after: Option<u8>) -> Talked;

    /// An interface message addressed to this device (or universal).
    fn interface(&mut self, now: Instant, event: InterfaceEvent);

    /// The status byte for a serial poll; bit 6 (RQS) set when the device requested service. The poll
    /// clears the request (the device then releases SRQ).
    fn serial_poll(&mut self, now: Instant) -> u8;

    /// True while the device asserts SRQ.
    fn srq(&self) -> bool;

    /// Lets the device progress to `now` (a capture completes, a measurement ends).
    fn advance(&mut self, now: Instant);

    /// The earliest time the device changes state on its own, if any (a hint for the host loop: at
    /// that time call `advance`).
    fn next_event(&self) -> Option<Instant> {
        None
    }

    /// `self` as `Any`, to reach the concrete device ([`super::SimBus::device_mut`]).
    fn as_any(&self) -> &dyn Any;

    /// `self` as mutable `Any`.
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

/// A minimal device: it answers each received message (up to LF or EOI) with the same bytes, LF-ended
/// with EOI, and requests service (status 0x50 = RQS | MAV) while an answer is waiting, if
/// `srq_on_output` is set. Useful in tests and examples.
#[derive(Debug)]
pub struct EchoDevice {
    address: Address,
    input: Vec<u8>,
    output: Vec<u8>,
    out_pos: usize,
    /// Request service while output is pending.
    pub srq_on_output: bool,
    rqs_pending: bool,
    /// Set by [`InterfaceEvent::Trigger`]; counts triggers.
    pub triggers: u32,
    /// Counts device clears.
    pub clears: u32,
    /// Whether the device answers at all.
    pub present: bool,
    remote: bool,
}

impl EchoDevice {
    /// An echo device at `address`.
    pub fn new(address: Address) -> Self {
        EchoDevice {
            address,
            input: Vec::new(),
            output: Vec::new(),
            out_pos: 0,
            srq_on_output: false,
            rqs_pending: false,
            triggers: 0,
            clears: 0,
            present: true,
            remote: false,
        }
    }

    /// Queues `bytes` as the device's next output message (EOI on its last byte).
    pub fn queue_output(&mut self, bytes: &[u8]) {
        if self.out_pos >= self.output.len() {
            self.output.clear();
            self.out_pos = 0;
        }
        self.output.extend_from_slice(bytes);
        if self.srq_on_output && !bytes.is_empty() {
            self.rqs_pending = true;
        }
    }

    /// True while REN is asserted.
    pub fn remote(&self) -> bool {
        self.remote
    }

    fn pending(&self) -> bool {
        self.out_pos < self.output.len()
    }
}

impl Device for EchoDevice {
    fn address(&self) -> Address {
        self.address
    }
    fn responds(&self) -> bool {
        self.present
    }
    fn listen(&mut self, _now: Instant, data: &[u8], end: bool) {
        for (i, &b) in data.iter().enumerate() {
            self.input.push(b);
            let last = i + 1 == data.len();
            if b == b'\n' || (last && end) {
                let mut msg = core::mem::take(&mut self.input);
                if msg.last() != Some(&b'\n') {
                    msg.push(b'\n');
                }
                self.queue_output(&msg);
            }
        }
    }
    fn talk(&mut self, _now: Instant, buf: &mut [u8], stop_after: Option<u8>) -> Talked {
        let rest = &self.output[self.out_pos..];
        let mut n = rest.len().min(buf.len());
        if let Some(t) = stop_after {
            if let Some(p) = rest[..n].iter().position(|&b| b == t) {
                n = p + 1;
            }
        }
        buf[..n].copy_from_slice(&rest[..n]);
        self.out_pos += n;
        let eoi = n > 0 && self.out_pos == self.output.len();
        Talked { len: n, eoi }
    }
    fn interface(&mut self, _now: Instant, event: InterfaceEvent) {
        match event {
            InterfaceEvent::DeviceClear | InterfaceEvent::InterfaceClear => {
                self.input.clear();
                self.output.clear();
                self.out_pos = 0;
                self.rqs_pending = false;
                if event == InterfaceEvent::DeviceClear {
                    self.clears += 1;
                }
            }
            InterfaceEvent::Trigger => self.triggers += 1,
            InterfaceEvent::RemoteEnable(on) => self.remote = on,
            InterfaceEvent::GoToLocal | InterfaceEvent::LocalLockout => {}
        }
    }
    fn serial_poll(&mut self, _now: Instant) -> u8 {
        let mut s = if self.pending() { 0x10 } else { 0 };
        if self.rqs_pending {
            s |= 0x40;
            self.rqs_pending = false;
        }
        s
    }
    fn srq(&self) -> bool {
        self.present && self.rqs_pending
    }
    fn advance(&mut self, _now: Instant) {}
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
