//! How the simulated station is wired: the recorder's address, the firmware's GP-IB controller
//! (the shared bus, logged and behind its fault injector), the recorder on the bus and the
//! firmware's I/O bundle.

use gpib::sim::SharedBus;
use hal_sim::load_cell::SimLoadCell;
use hal_sim::pins::{BusEvent, PinEvent, SimContact, SimPins};
use hal_sim::rig::SharedRig;
use station_core::board::Io;
use station_core::dl1080::Dl1080 as Dl1080Driver;
use station_time::Instant;

use crate::faults::{FaultyBus, SilenceableDevice, StuckRelay};
use crate::sink::SimSink;

/// The GP-IB address of the simulated DL1080.
pub const RECORDER_ADDRESS: u8 = 5;

/// The firmware's GP-IB controller in the simulation: the shared simulated bus, with completed
/// operations logged into the board's event log when it is on.
#[derive(Clone, Debug)]
pub struct LoggedBus {
    pub(crate) bus: SharedBus,
    pub(crate) board: SimPins,
}

impl gpib::ErrorType for LoggedBus {
    type Error = gpib::ErrorKind;
}

impl gpib::Controller for LoggedBus {
    fn poll_op(
        &mut self,
        now: Instant,
        op: &mut gpib::Operation<'_>,
    ) -> nb::Result<gpib::Completion, gpib::ErrorKind> {
        let r = self.bus.poll_op(now, op);
        if r.is_ok() && self.board.logging() {
            let ev = match (&*op, &r) {
                (gpib::Operation::Write { data, .. }, _) => {
                    let mut head = [0u8; 8];
                    let n = data.len().min(8);
                    head[..n].copy_from_slice(&data[..n]);
                    BusEvent::Write {
                        head,
                        len: data.len(),
                    }
                }
                (_, Ok(gpib::Completion::Read(d))) => BusEvent::Read { len: d.len },
                (_, Ok(gpib::Completion::Status(s))) => BusEvent::SerialPoll(*s),
                _ => BusEvent::Other,
            };
            self.board.log(PinEvent::Bus(ev));
        }
        r
    }
    fn ready_at(&self) -> Option<Instant> {
        gpib::Controller::ready_at(&self.bus)
    }
}

/// The firmware's GP-IB controller with its fault injector: [`LoggedBus`] behind a [`FaultyBus`].
pub type StationBus = FaultyBus<LoggedBus>;

/// The simulated DL1080 as it sits on the bus: behind a [`SilenceableDevice`].
pub type SimRecorder = SilenceableDevice<dl1080_sim::SimDl1080<SharedRig>>;

pub(crate) type SimIo = Io<
    StuckRelay,
    StuckRelay,
    StuckRelay,
    StuckRelay,
    SimContact,
    Dl1080Driver<StationBus>,
    SimLoadCell,
    SimSink,
>;
