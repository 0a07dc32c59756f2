//! The firmware the runner drives: in process (a `station_core::campaign::Firmware` from
//! [`crate::firmware::build`]) or on a board at
//! the other end of a link ([`crate::remote::RemoteFirmware`]). The runner asks both the same
//! things at the same points of its step, so the simulation around them is the same.

use station_core::campaign::Wake;
use station_core::capture::SAMPLES;
use station_core::fault::Fault;
use station_core::operation::Idle;
use station_time::Instant;

use crate::remote::RemoteFirmware;
use crate::wiring::SimIo;
use station_core::campaign::Firmware;

pub(crate) enum Driver {
    Local(Box<dyn Firmware<SimIo>>),
    Remote(Box<RemoteFirmware>),
}

impl Driver {
    pub(crate) fn poll(&mut self, now: Instant, io: &mut SimIo) -> Result<Wake, Fault> {
        match self {
            Driver::Local(f) => f.poll(now, io),
            Driver::Remote(r) => {
                let ready_at = gpib::Controller::ready_at(io.recorder.controller());
                r.poll(now, ready_at)
            }
        }
    }
    pub(crate) fn poll_at(&self) -> Option<Instant> {
        match self {
            Driver::Local(f) => f.poll_at(),
            Driver::Remote(r) => r.report().poll_at,
        }
    }
    /// [`station_core::campaign::Campaign::idle`]; a remote board makes no such promise (its
    /// polls are its own).
    pub(crate) fn idle(&self, io: &mut SimIo) -> Option<Idle> {
        match self {
            Driver::Local(f) => f.idle(io),
            Driver::Remote(_) => None,
        }
    }
    pub(crate) fn op(&self) -> u32 {
        match self {
            Driver::Local(f) => f.op(),
            Driver::Remote(r) => r.report().op,
        }
    }
    pub(crate) fn cycle(&self) -> u32 {
        match self {
            Driver::Local(f) => f.cycle(),
            Driver::Remote(r) => r.report().cycle,
        }
    }
    pub(crate) fn stop(&mut self) {
        match self {
            Driver::Local(f) => f.stop(),
            Driver::Remote(r) => r.stop(),
        }
    }
    pub(crate) fn fault(&self) -> Option<Fault> {
        match self {
            Driver::Local(f) => f.fault(),
            Driver::Remote(r) => r.report().fault.map(Into::into),
        }
    }
    pub(crate) fn recorded(&self) -> u32 {
        match self {
            Driver::Local(f) => f.recorded(),
            Driver::Remote(r) => r.report().recorded,
        }
    }
    pub(crate) fn progress(&self) -> (u64, u64) {
        match self {
            Driver::Local(f) => f.progress(),
            Driver::Remote(r) => (r.report().ops_done, r.report().ops_total),
        }
    }
    /// The firmware's last raw traces (a remote board keeps its own).
    pub(crate) fn stores(&self) -> Option<&[[u8; SAMPLES]; 2]> {
        match self {
            Driver::Local(f) => Some(f.stores()),
            Driver::Remote(_) => None,
        }
    }
    pub(crate) fn refused(&self, io: &SimIo) -> u32 {
        match self {
            Driver::Local(_) => io.outputs.refused_changes(),
            Driver::Remote(r) => r.report().refused,
        }
    }
    /// The firmware in process (`None` on a board).
    pub(crate) fn local(&self) -> Option<&dyn Firmware<SimIo>> {
        match self {
            Driver::Local(f) => Some(f.as_ref()),
            Driver::Remote(_) => None,
        }
    }
    /// The campaign has ended on the host's side.
    pub(crate) fn halt(&mut self) {
        if let Driver::Remote(r) = self {
            r.halt();
        }
    }
    pub(crate) fn remote(&self) -> Option<&RemoteFirmware> {
        match self {
            Driver::Local(_) => None,
            Driver::Remote(r) => Some(r),
        }
    }
}
