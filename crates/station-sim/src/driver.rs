//! The firmware the runner drives: in process (a `station_core::campaign::Firmware` from
//! [`crate::firmware::build`]) or on a board at the other end of a link
//! ([`crate::remote::RemoteFirmware`]). The runner asks both the same things at the same points
//! of its step, through one narrow interface: a poll, the [`Status`] after it, a stop, and what
//! only the firmware in process can answer (its idle wait, its traces, its checkpoint).

use station_core::campaign::{Firmware, Status, Wake};
use station_core::capture::SAMPLES;
use station_core::fault::Fault;
use station_core::operation::Idle;
use station_time::Instant;

use crate::remote::RemoteFirmware;
use crate::wiring::SimIo;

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
    /// Where the campaign is (a board's: as its last report said).
    pub(crate) fn status(&self) -> Status {
        match self {
            Driver::Local(f) => f.status(),
            Driver::Remote(r) => r.report().status(),
        }
    }
    pub(crate) fn stop(&mut self) {
        match self {
            Driver::Local(f) => f.stop(),
            Driver::Remote(r) => r.stop(),
        }
    }
    /// Relay changes the firmware's output guard refused.
    pub(crate) fn refused(&self, io: &SimIo) -> u32 {
        match self {
            Driver::Local(_) => io.outputs.refused_changes(),
            Driver::Remote(r) => r.report().refused,
        }
    }
    /// [`station_core::campaign::Campaign::idle`]; a remote board makes no such promise (its
    /// polls are its own).
    pub(crate) fn idle(&self, io: &mut SimIo) -> Option<Idle> {
        self.local().and_then(|f| f.idle(io))
    }
    /// The firmware's last raw traces (a remote board keeps its own).
    pub(crate) fn stores(&self) -> Option<&[[u8; SAMPLES]; 2]> {
        self.local().map(|f| f.stores())
    }
    /// The firmware in process (`None` on a board).
    pub(crate) fn local(&self) -> Option<&dyn Firmware<SimIo>> {
        match self {
            Driver::Local(f) => Some(f.as_ref()),
            Driver::Remote(_) => None,
        }
    }
    /// The board at the other end of the link (`None` in process).
    pub(crate) fn remote(&self) -> Option<&RemoteFirmware> {
        match self {
            Driver::Local(_) => None,
            Driver::Remote(r) => Some(r),
        }
    }
    /// The campaign has ended on the host's side.
    pub(crate) fn halt(&mut self) {
        if let Driver::Remote(r) = self {
            r.halt();
        }
    }
}
