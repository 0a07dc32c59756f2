//! The rig I/O unit: a GP-IB digital I/O instrument whose output port drives the rig's solenoid and
//! relays and whose input port reads the contact status, as a device on the simulated bus.
//!
//! The 1986 station drove the rig through a parallel port: output bit 0 the load relays, bit 1 the
//! solenoid, bit 2 the change-over relay, bit 3 the probe relay; input bit 7 the contact status. This
//! instrument puts the same port on the GP-IB bus (our design; command set in `docs/gateway.md`), so a
//! PyVISA script or the firmware over a Prologix adapter can run the rig.
//!
//! ```
//! use gpib::sim::{complete, BusTiming, SimBus};
//! use gpib::{Address, Controller, Instant, Terminator};
//! use hal_sim::rig_io::RigIo;
//! use hal_sim::{Rig, RigConfig, SharedRig};
//! let rig = SharedRig::new(Rig::new(RigConfig::default(), 1));
//! let addr = Address::new(9).unwrap();
//! let mut bus = SimBus::new(BusTiming::default());
//! bus.attach(Box::new(RigIo::new(addr, rig.clone()))).unwrap();
//! let mut now = Instant::ZERO;
//! complete(&mut bus, &mut now, 10, |b, t| b.write(t, addr, b"OUT 2;IN?\n", true)).unwrap().unwrap();
//! assert!(rig.0.borrow().outputs().solenoid);
//! let mut buf = [0u8; 16];
//! let d = complete(&mut bus, &mut now, 10, |b, t| b.read(t, addr, &mut buf, Terminator::Eoi))
//!     .unwrap().unwrap();
//! assert_eq!(&buf[..d.len], b"128\n"); // bit 7: still closed, the arm has only begun to lift
//! ```
//!
//! # Contract
//! - Messages end with LF or EOI; units are separated by `;`; case and blanks do not matter. Every
//!   bad input sets an error code (status bit 3, `ERR?`) and is otherwise ignored; nothing panics.
//! - One `OUT` applies its bits in a safe order at the same instant: the load relays open first (when
//!   they open), then the solenoid, change-over and probe relays change, then the load relays close
//!   (when they close). The unit does not refuse anything: interlocks are the controller's job; it
//!   counts the change-over/probe changes it made with the load on ([`RigIo::violations`]).
//! - Device clear and IFC clear the buffers, not the port; `*RST` and [`RigIo::safe`] drive the
//!   port to 0 (everything de-energised, load first).

use crate::rig::{RigOutputs, SharedRig};
use gpib::sim::{Device, InterfaceEvent, Talked};
use gpib::{Address, Instant};
use std::any::Any;

/// Output bit 0: load relays.
pub const OUT_LOAD: u8 = 0x01;
/// Output bit 1: solenoid (arm lifted while set).
pub const OUT_SOLENOID: u8 = 0x02;
/// Output bit 2: change-over relay (set = load supply, clear = signal supply).
pub const OUT_CHANGEOVER: u8 = 0x04;
/// Output bit 3: probe relay (set = four-wire resistance circuit).
pub const OUT_PROBE: u8 = 0x08;
/// Input bit 7: contact status (set = contacts closed).
pub const IN_CONTACT: u8 = 0x80;

/// Status bit 3: an error is pending.
pub const STB_ERROR: u8 = 0x08;
/// Status bit 4: message available.
pub const STB_MAV: u8 = 0x10;
/// Status bit 6: RQS (serial poll) / MSS (`*STB?`).
pub const STB_RQS: u8 = 0x40;
/// Status bit 7: the contact-status input at the time of the poll (set = closed).
pub const STB_CONTACT: u8 = 0x80;

/// The longest program message, bytes.
pub const INPUT_BUFFER: usize = 256;

/// The default GP-IB address of the rig I/O unit.
pub const DEFAULT_ADDRESS: u8 = 9;

/// Error codes (`ERR?`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RigIoError {
    /// 1: unknown command.
    UnknownCommand,
    /// 2: bad or missing parameter.
    BadParameter,
    /// 5: program message longer than [`INPUT_BUFFER`].
    InputOverflow,
}

impl RigIoError {
    /// The code `ERR?` reports.
    pub fn code(self) -> u8 {
        match self {
            RigIoError::UnknownCommand => 1,
            RigIoError::BadParameter => 2,
            RigIoError::InputOverflow => 5,
        }
    }
}

/// One program message unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Unit {
    Empty,
    Out(u8),
    Set(u8),
    Clr(u8),
    OutQuery,
    InQuery,
    Idn,
    Rst,
    Cls,
    Stb,
    Sre(u8),
    SreQuery,
    Opc,
    Err,
}

fn number(arg: &[u8], max: u32) -> Result<u8, RigIoError> {
    if arg.is_empty() || arg.len() > 3 || !arg.iter().all(u8::is_ascii_digit) {
        return Err(RigIoError::BadParameter);
    }
    let v = arg.iter().fold(0u32, |v, d| v * 10 + u32::from(d - b'0'));
    if v > max {
        return Err(RigIoError::BadParameter);
    }
    Ok(v as u8)
}

fn parse(unit: &[u8]) -> Result<Unit, RigIoError> {
    let unit = unit.trim_ascii();
    if unit.is_empty() {
        return Ok(Unit::Empty);
    }
    let split = unit
        .iter()
        .position(|b| b.is_ascii_whitespace())
        .unwrap_or(unit.len());
    let (name, arg) = unit.split_at(split);
    let arg = arg.trim_ascii();
    let mut upper = [0u8; 8];
    if name.len() > upper.len() {
        return Err(RigIoError::UnknownCommand);
    }
    for (d, s) in upper.iter_mut().zip(name) {
        *d = s.to_ascii_uppercase();
    }
    let with_arg = |f: fn(u8) -> Unit, max| number(arg, max).map(f);
    let bare = |u: Unit| {
        if arg.is_empty() {
            Ok(u)
        } else {
            Err(RigIoError::BadParameter)
        }
    };
    match &upper[..name.len()] {
        b"OUT" => with_arg(Unit::Out, 255),
        b"SET" => with_arg(Unit::Set, 7),
        b"CLR" => with_arg(Unit::Clr, 7),
        b"*SRE" => with_arg(Unit::Sre, 255),
        b"OUT?" => bare(Unit::OutQuery),
        b"IN?" => bare(Unit::InQuery),
        b"*IDN?" => bare(Unit::Idn),
        b"*RST" => bare(Unit::Rst),
        b"*CLS" => bare(Unit::Cls),
        b"*STB?" => bare(Unit::Stb),
        b"*SRE?" => bare(Unit::SreQuery),
        b"*OPC?" => bare(Unit::Opc),
        b"ERR?" => bare(Unit::Err),
        _ => Err(RigIoError::UnknownCommand),
    }
}

/// The rig I/O unit on the simulated bus, driving a [`SharedRig`].
#[derive(Debug)]
pub struct RigIo {
    address: Address,
    rig: SharedRig,
    port: u8,
    error: Option<RigIoError>,
    input: Vec<u8>,
    overflow: bool,
    output: Vec<u8>,
    out_pos: usize,
    sre: u8,
    rqs: bool,
    violations: u64,
    writes: u64,
}

impl RigIo {
    /// The unit at `address`, its port at 0 (the rig's outputs are set to match).
    pub fn new(address: Address, rig: SharedRig) -> Self {
        RigIo {
            address,
            rig,
            port: 0,
            error: None,
            input: Vec::with_capacity(INPUT_BUFFER),
            overflow: false,
            output: Vec::new(),
            out_pos: 0,
            sre: STB_ERROR,
            rqs: false,
            violations: 0,
            writes: 0,
        }
    }

    /// The output port as last written.
    pub fn port(&self) -> u8 {
        self.port
    }

    /// The input port at `now`: bit 7 = contact closed.
    pub fn input_port(&self, now: Instant) -> u8 {
        if self.rig.0.borrow().contact_closed(now) {
            IN_CONTACT
        } else {
            0
        }
    }

    /// Change-over or probe changes made while the load relays stayed closed.
    pub fn violations(&self) -> u64 {
        self.violations
    }

    /// Port writes that changed something.
    pub fn writes(&self) -> u64 {
        self.writes
    }

    /// The pending error.
    pub fn error(&self) -> Option<RigIoError> {
        self.error
    }

    /// Drives the port to 0 at `now` (load first): what the gateway does when its client goes.
    pub fn safe(&mut self, now: Instant) {
        self.write_port(now, 0);
    }

    fn outputs(port: u8) -> RigOutputs {
        RigOutputs {
            load: port & OUT_LOAD != 0,
            solenoid: port & OUT_SOLENOID != 0,
            changeover: port & OUT_CHANGEOVER != 0,
            probe: port & OUT_PROBE != 0,
        }
    }

    fn write_port(&mut self, now: Instant, port: u8) {
        let old = self.port;
        if old == port {
            return;
        }
        self.writes += 1;
        let relays = OUT_CHANGEOVER | OUT_PROBE;
        if old & OUT_LOAD != 0 && port & OUT_LOAD != 0 && (old ^ port) & relays != 0 {
            self.violations += 1;
        }
        // Load off first (when it opens), then the other lines, then load on (when it closes).
        let held_load = old & port & OUT_LOAD;
        let steps = [
            old & !OUT_LOAD | held_load,
            port & !OUT_LOAD | held_load,
            port,
        ];
        let mut rig = self.rig.0.borrow_mut();
        let mut last = old;
        for p in steps {
            if p != last {
                rig.set_outputs(now, Self::outputs(p));
                last = p;
            }
        }
        self.port = port;
    }

    fn status(&self, now: Instant) -> u8 {
        let mut s = 0;
        if self.error.is_some() {
            s |= STB_ERROR;
        }
        if self.out_pos < self.output.len() {
            s |= STB_MAV;
        }
        s | (self.input_port(now) & IN_CONTACT)
    }

    fn raise(&mut self, e: RigIoError) {
        self.error = Some(e);
        if self.sre & STB_ERROR != 0 {
            self.rqs = true;
        }
    }

    fn respond(&mut self, fresh: &mut bool, text: &str) {
        if *fresh || self.out_pos >= self.output.len() {
            self.output.clear();
            self.out_pos = 0;
            *fresh = false;
        }
        self.output.extend_from_slice(text.as_bytes());
        self.output.push(b'\n');
        if self.sre & STB_MAV != 0 {
            self.rqs = true;
        }
    }

    fn execute(&mut self, now: Instant, message: &[u8]) {
        let mut fresh = true;
        for unit in message.split(|&b| b == b';') {
            match parse(unit) {
                Err(e) => self.raise(e),
                Ok(u) => self.unit(now, &mut fresh, u),
            }
        }
    }

    fn unit(&mut self, now: Instant, fresh: &mut bool, u: Unit) {
        match u {
            Unit::Empty => {}
            Unit::Out(v) => self.write_port(now, v),
            Unit::Set(bit) => self.write_port(now, self.port | 1 << bit),
            Unit::Clr(bit) => self.write_port(now, self.port & !(1 << bit)),
            Unit::OutQuery => self.respond(fresh, &self.port.to_string()),
            Unit::InQuery => self.respond(fresh, &self.input_port(now).to_string()),
            Unit::Idn => {
                let idn = format!("CONTACT-STATION,RIGIO-8,SIM{:02},1.0", self.address.get());
                self.respond(fresh, &idn);
            }
            Unit::Rst => {
                self.write_port(now, 0);
                self.error = None;
                self.sre = STB_ERROR;
                self.rqs = false;
            }
            Unit::Cls => {
                self.error = None;
                self.rqs = false;
            }
            Unit::Stb => {
                let mut s = self.status(now);
                if s & self.sre & !STB_RQS != 0 {
                    s |= STB_RQS;
                }
                self.respond(fresh, &s.to_string());
            }
            Unit::Sre(v) => self.sre = v & !STB_RQS,
            Unit::SreQuery => self.respond(fresh, &self.sre.to_string()),
            Unit::Opc => self.respond(fresh, "1"),
            Unit::Err => {
                let code = self.error.take().map_or(0, RigIoError::code);
                self.respond(fresh, &code.to_string());
            }
        }
    }

    fn clear_buffers(&mut self) {
        self.input.clear();
        self.overflow = false;
        self.output.clear();
        self.out_pos = 0;
    }
}

impl Device for RigIo {
    fn address(&self) -> Address {
        self.address
    }
    fn listen(&mut self, now: Instant, data: &[u8], end: bool) {
        for (i, &b) in data.iter().enumerate() {
            let last = end && i + 1 == data.len();
            if b != b'\n' {
                if self.input.len() < INPUT_BUFFER {
                    self.input.push(b);
                } else {
                    self.overflow = true;
                }
            }
            if b == b'\n' || last {
                let msg = std::mem::take(&mut self.input);
                if std::mem::take(&mut self.overflow) {
                    self.raise(RigIoError::InputOverflow);
                } else {
                    self.execute(now, &msg);
                }
                self.input = msg;
                self.input.clear();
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
        Talked {
            len: n,
            eoi: n > 0 && self.out_pos == self.output.len(),
        }
    }
    fn interface(&mut self, _now: Instant, event: InterfaceEvent) {
        match event {
            InterfaceEvent::DeviceClear | InterfaceEvent::InterfaceClear => self.clear_buffers(),
            InterfaceEvent::Trigger
            | InterfaceEvent::RemoteEnable(_)
            | InterfaceEvent::GoToLocal
            | InterfaceEvent::LocalLockout => {}
        }
    }
    fn serial_poll(&mut self, now: Instant) -> u8 {
        let mut s = self.status(now);
        if std::mem::take(&mut self.rqs) {
            s |= STB_RQS;
        }
        s
    }
    fn srq(&self) -> bool {
        self.rqs
    }
    fn advance(&mut self, _now: Instant) {}
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Rig, RigConfig};
    use gpib::sim::{complete, BusTiming, SimBus};
    use gpib::{Controller, Duration, Terminator};

    struct Bench {
        bus: SimBus,
        rig: SharedRig,
        addr: Address,
        now: Instant,
    }

    impl Bench {
        fn new() -> Self {
            let rig = SharedRig::new(Rig::new(RigConfig::default(), 3));
            let addr = Address::new(DEFAULT_ADDRESS).unwrap();
            let mut bus = SimBus::new(BusTiming::default());
            bus.attach(Box::new(RigIo::new(addr, rig.clone()))).unwrap();
            Bench {
                bus,
                rig,
                addr,
                now: Instant::ZERO,
            }
        }
        fn send(&mut self, msg: &[u8]) {
            let a = self.addr;
            complete(&mut self.bus, &mut self.now, 10, |b, t| {
                b.write(t, a, msg, true)
            })
            .unwrap()
            .unwrap();
        }
        fn query(&mut self, msg: &[u8]) -> String {
            self.send(msg);
            let a = self.addr;
            let mut buf = [0u8; 128];
            let d = complete(&mut self.bus, &mut self.now, 10, |b, t| {
                b.read(t, a, &mut buf, Terminator::Eoi)
            })
            .unwrap()
            .unwrap();
            String::from_utf8_lossy(&buf[..d.len]).into_owned()
        }
        fn wait(&mut self, ms: u64) {
            self.now += Duration::from_millis(ms);
            self.bus.advance(self.now);
            self.rig.0.borrow_mut().advance(self.now);
        }
        fn io(&mut self) -> &mut RigIo {
            self.bus.device_mut::<RigIo>(self.addr).unwrap()
        }
    }

    #[test]
    fn port_bits_drive_the_rig_and_bit_7_reads_the_contact() {
        let mut b = Bench::new();
        assert_eq!(b.query(b"*IDN?"), "CONTACT-STATION,RIGIO-8,SIM09,1.0\n");
        assert_eq!(b.query(b"IN?\n"), "128\n");
        b.send(b"out 2\n");
        b.wait(60);
        assert_eq!(b.query(b"IN?"), "0\n", "lifted: open");
        b.send(b"SET 2; SET 0");
        let o = b.rig.0.borrow().outputs();
        assert!(o.solenoid && o.load && o.changeover && !o.probe);
        assert_eq!(b.query(b"OUT?"), "7\n");
        b.send(b"CLR 1");
        b.wait(200);
        assert_eq!(b.query(b"IN?"), "128\n", "released: made and settled");
        b.send(b"OUT 0");
        assert_eq!(b.io().violations(), 0);
        assert_eq!(b.rig.0.borrow().relay_switched_under_load(), 0);
        assert!(b.rig.0.borrow().operations() >= 1);
    }

    #[test]
    fn one_write_switching_relay_and_load_is_ordered_safely() {
        let mut b = Bench::new();
        b.send(b"OUT 1"); // signal circuit on
        b.send(b"OUT 5"); // change-over under load: counted
        assert_eq!(b.io().violations(), 1);
        b.send(b"OUT 0;OUT 4;OUT 5");
        assert_eq!(b.io().violations(), 1);
        assert_eq!(b.rig.0.borrow().relay_switched_under_load(), 1);
    }

    #[test]
    fn errors_are_codes_and_status_bits() {
        let mut b = Bench::new();
        b.send(b"BOGUS;OUT 256");
        assert_eq!(b.query(b"ERR?"), "2\n");
        b.send(b"FROB");
        let stb = b.query(b"*STB?");
        assert_eq!(stb, format!("{}\n", STB_ERROR | STB_RQS | STB_CONTACT));
        assert_eq!(b.query(b"ERR?;ERR?"), "1\n0\n");
        b.send(&[b'A'; 300]);
        assert_eq!(b.query(b"ERR?"), "5\n");
        b.send(b"OUT 9");
        b.send(b"*RST");
        assert_eq!(b.query(b"OUT?"), "0\n");
        let a = b.addr;
        let s = complete(&mut b.bus, &mut b.now, 10, |c, t| c.serial_poll(t, a))
            .unwrap()
            .unwrap();
        assert_eq!(s & !STB_RQS, STB_CONTACT);
    }
}
