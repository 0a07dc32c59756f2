//! What the simulation hands out: the firmware's records as events, with the rig's truth beside
//! the measurements, and how the campaign ended.

use hal_sim::rig::{OperationTruth, ProbeTruth};
use station_core::fault::Fault;
use station_core::record::{
    CycleRecord, FaultRecord, OperationRecord, RangeRecord, ResistanceRecord, RetryRecord,
    TimebaseRecord, VerdictRecord,
};

/// The raw traces of one recorded operation, scaled back to the contacts.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    /// Sample period, s.
    pub sample_period_s: f64,
    /// Samples before the trigger point.
    pub pretrigger: usize,
    /// Contact volts (channel 1 through the divider, scaled back).
    pub volts: Vec<f32>,
    /// Load amps (channel 2 over the shunt).
    pub amps: Vec<f32>,
}

/// How the campaign ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FinishStatus {
    /// Every operation done.
    Completed,
    /// Stopped by a fault or the operator (`Fault::OperatorStop`).
    Stopped(Fault),
}

/// What the simulation reports.
// The operation variant carries the truth inline (the CLI's interface); events are handed out one at
// a time, so the size difference costs nothing worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum SimEvent {
    /// A recorded operation with the rig's truth for it.
    Operation {
        /// What the firmware measured.
        record: OperationRecord,
        /// What really happened (`None` if the rig completed no make for it).
        truth: Option<OperationTruth>,
        /// The stop setting in force, mm.
        stop_mm: f64,
        /// The raw traces, for the operations listed in `trace_ops`.
        trace: Option<Trace>,
    },
    /// The means of an Experiment 1 cycle.
    Cycle(CycleRecord),
    /// A contact-resistance measurement.
    Resistance {
        /// What the firmware measured.
        record: ResistanceRecord,
        /// What the pulse met (`None` if the rig saw no resistance pulse).
        truth: Option<ProbeTruth>,
    },
    /// The firmware moved the resistance measurement to another recorder range.
    Range(RangeRecord),
    /// A fault record.
    Fault(FaultRecord),
    /// The firmware widened a recorder timebase (auto-ranging).
    Timebase(TimebaseRecord),
    /// The firmware retried a recorder call after a transient bus error.
    Retry(RetryRecord),
    /// The firmware's verdict on the campaign (just before [`SimEvent::Finished`]).
    Verdict(VerdictRecord),
    /// The end (always the last event).
    Finished(FinishStatus),
}

/// What [`Simulation::poll_event`](super::Simulation::poll_event) returns.
// As `SimEvent`: handed out one at a time.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Polled {
    /// The next event.
    Event(SimEvent),
    /// An operation boundary: the firmware is between operations and every event so far has been
    /// handed out; [`Simulation::snapshot`](super::Simulation::snapshot) is `Some` now. Reported once per operation.
    Boundary,
}
