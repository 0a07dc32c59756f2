//! Records the firmware emits, and their framing on the wire.
//!
//! A [`Record`] is one of: a recorded make operation ([`OperationRecord`]), the means of an
//! Experiment 1 cycle ([`CycleRecord`]), a contact-resistance measurement ([`ResistanceRecord`]), a
//! fault ([`FaultRecord`]), the campaign's verdict ([`VerdictRecord`]), the end of the campaign
//! ([`CampaignEndRecord`]), a timebase change
//! of the firmware's auto-ranging ([`TimebaseRecord`]), a range change of the resistance
//! measurement ([`RangeRecord`]) or a retried recorder call ([`RetryRecord`]).
//!
//! A frame is `COBS(FRAME_VERSION ++ postcard(record)) ++ 0x00`: [`encode`] writes one into a caller's
//! buffer without allocating, [`decode`] reads one back, and [`FrameDecoder`] splits a byte stream
//! on the zero bytes with a buffer of one frame (no `std`, no allocation). COBS is postcard's own.
//!
//! ```
//! use station_core::record::{decode, encode, FaultCode, FaultRecord, Record, MAX_RECORD_FRAME};
//! use station_core::time::Instant;
//!
//! let rec = Record::Fault(FaultRecord {
//!     op: 7,
//!     cycle: 3,
//!     time: Instant::from_millis(1_500),
//!     fault: FaultCode::Weld,
//! });
//! let mut buf = [0u8; MAX_RECORD_FRAME];
//! let frame = encode(&rec, &mut buf).unwrap();
//! assert_eq!(frame.last(), Some(&0)); // the terminating zero
//! assert!(frame[..frame.len() - 1].iter().all(|&b| b != 0));
//! let mut copy = [0u8; MAX_RECORD_FRAME];
//! copy[..frame.len()].copy_from_slice(frame);
//! assert_eq!(decode(&mut copy[..frame.len()]).unwrap(), rec);
//! ```
//!
//! # Contract
//! - The byte layout is postcard 1.x of the types here (field order is the wire order); changing it
//!   means a new [`FRAME_VERSION`]. Golden-byte tests pin the layout.
//! - Small enums are one-byte wire codes; the growing ones decode unlisted codes as `Unknown(raw)`.
//! - Every record encodes into [`MAX_RECORD_FRAME`] bytes.
//! - [`decode`] never panics on any bytes: it gives a [`RecordFrameError`], a frame of another version is
//!   [`RecordFrameError::VersionMismatch`], and bytes after the record are [`RecordFrameError::TrailingBytes`].

mod codes;
mod frame;
#[cfg(test)]
mod tests;

pub use codes::{EndReason, FaultCode, OpKind, RangeReason, ResistanceStatus};
pub use frame::{decode, encode, FrameDecoder, RecordFrameError, FRAME_VERSION, MAX_RECORD_FRAME};

pub use crate::analysis::{OpStatus, SupplyKind};

use crate::analysis::{CycleMeans, MakeAnalysis, SideMeans, VoltDrop};
use crate::limits::{LimitKind, Verdict, Violation, Violations};
use crate::time::{Duration, Instant};
use serde::{Deserialize, Serialize};

/// Intervals an [`OperationRecord`] keeps: I1, B1, I2, B2, I3, B3.
pub const RECORD_INTERVALS: usize = 6;

/// One recorded make operation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OperationRecord {
    /// Operation number in the campaign (1-based, counting every make including unrecorded ones).
    pub op: u32,
    /// Cycle number (1-based).
    pub cycle: u32,
    /// Mechanical (signal circuit) or electrical (load circuit).
    pub kind: OpKind,
    /// The supply the contact closed onto.
    pub supply: SupplyKind,
    /// When the arm was released.
    pub time: Instant,
    /// The recorder's sample period for this record (the timebase the times were measured with).
    pub sample_period: Duration,
    /// Static contact force read before the operation, newtons.
    pub force_n: f32,
    /// What the analysis found.
    pub status: OpStatus,
    /// Number of bounces.
    pub bounces: u16,
    /// I1, B1, I2, B2, I3, B3; zero where the make had fewer intervals.
    pub intervals: [Duration; RECORD_INTERVALS],
    /// Total bounce time T.
    pub total_bounce: Duration,
    /// Subsequent bounce time T' = T - B1.
    pub subsequent_bounce: Duration,
    /// First impact to final closure.
    pub duration: Duration,
    /// Arc energy, joules.
    pub arc_energy_j: f32,
    /// Minimum arc voltage, volts (`None` without an arc).
    pub vmin_v: Option<f32>,
    /// Steady closed current, amps.
    pub current_a: f32,
    /// The campaign's limits this record exceeded ([`crate::limits`]).
    pub violations: Violations,
}

/// What identifies a recorded operation and how it was captured, beside its analysis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpHeader {
    /// Operation number.
    pub op: u32,
    /// Cycle number.
    pub cycle: u32,
    /// Mechanical or electrical.
    pub kind: OpKind,
    /// The supply the contact closed onto.
    pub supply: SupplyKind,
    /// When the arm was released.
    pub time: Instant,
    /// The recorder's sample period.
    pub sample_period: Duration,
    /// Static contact force read before the operation, newtons.
    pub force_n: f32,
}

impl OperationRecord {
    /// The record of an analysed make.
    pub fn from_analysis<const N: usize>(h: OpHeader, a: &MakeAnalysis<N>) -> Self {
        let OpHeader {
            op,
            cycle,
            kind,
            supply,
            time,
            sample_period,
            force_n,
        } = h;
        let mut intervals = [Duration::ZERO; RECORD_INTERVALS];
        for (slot, d) in intervals.iter_mut().zip(a.intervals.iter()) {
            *slot = *d;
        }
        OperationRecord {
            op,
            cycle,
            kind,
            supply,
            time,
            sample_period,
            force_n,
            status: a.status,
            bounces: a.bounces,
            intervals,
            total_bounce: a.total_bounce,
            subsequent_bounce: a.subsequent_bounce,
            duration: a.duration,
            arc_energy_j: a.arc_energy_j,
            vmin_v: a.vmin_v,
            current_a: a.current_a,
            violations: Violations(0),
        }
    }
}

/// The means of one Experiment 1 cycle and the reductions K, K1, K'.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CycleRecord {
    /// Cycle number (1-based).
    pub cycle: u32,
    /// When the cycle ended.
    pub time: Instant,
    /// Means of the mechanical operations (T_m, t(mb1), T'_m).
    pub mechanical: Option<SideMeans>,
    /// Means of the electrical operations (T_e, t(eb1), T'_e).
    pub electrical: Option<SideMeans>,
    /// Operations not averaged (status not `Ok`).
    pub skipped: u16,
    /// K = T_e - T_m, nanoseconds.
    pub k_ns: Option<i64>,
    /// K1 = t(eb1) - t(mb1), nanoseconds.
    pub k1_ns: Option<i64>,
    /// K' = T'_e - T'_m, nanoseconds.
    pub k_sub_ns: Option<i64>,
}

impl CycleRecord {
    /// The record of a cycle's means.
    pub fn from_means(cycle: u32, time: Instant, m: &CycleMeans) -> Self {
        CycleRecord {
            cycle,
            time,
            mechanical: m.mechanical,
            electrical: m.electrical,
            skipped: m.skipped,
            k_ns: m.k_ns(),
            k1_ns: m.k1_ns(),
            k_sub_ns: m.k_sub_ns(),
        }
    }
}

/// One contact-resistance measurement (Experiment 2).
///
/// `status` says what the probe found and how the value bounds the contact's resistance: an
/// [`ResistanceStatus::Ok`] record is a measurement ([`Bound::Exact`]); an over-range or open one
/// is a lower bound ([`Bound::Lower`]: the resistance is at least `resistance_mohm`, infinite for
/// contacts open at the probe).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResistanceRecord {
    /// Operation number after which it was measured.
    pub op: u32,
    /// Cycle number.
    pub cycle: u32,
    /// When it was measured.
    pub time: Instant,
    /// Contact volt drop, millivolts (a lower bound when over range).
    pub volt_drop_mv: f32,
    /// Pulse current, amps.
    pub current_a: f32,
    /// Contact resistance, milliohms (a lower bound unless `status` is `Ok`).
    pub resistance_mohm: f32,
    /// Half span of the recorder range the volt drop was measured on, millivolts (0 when no
    /// pulse was applied).
    pub range_mv: f32,
    /// What the probe found.
    pub status: ResistanceStatus,
    /// The campaign's limits this record exceeded ([`crate::limits`]).
    pub violations: Violations,
}

/// What a resistance value is: the resistance itself, or a floor under it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    /// The measured resistance.
    Exact,
    /// The resistance is at least this.
    Lower,
}

impl ResistanceRecord {
    /// The record of a volt-drop measurement on a channel-1 range of `range_v` volts.
    pub fn from_volt_drop(op: u32, cycle: u32, time: Instant, v: &VoltDrop, range_v: f32) -> Self {
        ResistanceRecord {
            op,
            cycle,
            time,
            volt_drop_mv: v.volt_drop_v * 1e3,
            current_a: v.current_a,
            resistance_mohm: v.resistance_ohm * 1e3,
            range_mv: range_v * 1e3,
            status: ResistanceStatus::Ok,
            violations: Violations(0),
        }
    }

    /// How `resistance_mohm` bounds the contact's resistance.
    pub fn bound(&self) -> Bound {
        match self.status {
            ResistanceStatus::Ok => Bound::Exact,
            _ => Bound::Lower,
        }
    }

    /// One recorder step of the volt drop over the pulse current, milliohms: the resolution the
    /// record was measured with (infinite without current).
    pub fn resolution_mohm(&self) -> f32 {
        self.range_mv / 128.0 / self.current_a
    }
}

/// A fault.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FaultRecord {
    /// Operation during or after which it happened.
    pub op: u32,
    /// Cycle number.
    pub cycle: u32,
    /// When.
    pub time: Instant,
    /// What.
    pub fault: FaultCode,
}

/// The firmware widened the timebase of one kind of operation after a record ended before the
/// make did (auto-ranging).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct TimebaseRecord {
    /// The operation whose record was too short.
    pub op: u32,
    /// Its cycle.
    pub cycle: u32,
    /// The kind of operation whose profile changed.
    pub kind: OpKind,
    /// What the short record showed.
    pub status: OpStatus,
    /// The sample period before.
    pub from: Duration,
    /// The sample period from the next recorded operation of this kind on.
    pub to: Duration,
}

/// The firmware moved the resistance measurement to another recorder range (auto-ranging of the
/// contact volt drop, channel 1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RangeRecord {
    /// The operation after which the measurement was made.
    pub op: u32,
    /// Its cycle.
    pub cycle: u32,
    /// The range before, half span in millivolts.
    pub from_mv: f32,
    /// The range from now on, half span in millivolts.
    pub to_mv: f32,
    /// Why it changed.
    pub reason: RangeReason,
}

/// A recorder call failed with a transient error and was made again (the campaign goes on).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RetryRecord {
    /// The operation during which it happened.
    pub op: u32,
    /// Its cycle.
    pub cycle: u32,
    /// When the call failed.
    pub time: Instant,
    /// What failed (a GP-IB bus error).
    pub fault: FaultCode,
    /// Which retry of the operation (1-based).
    pub attempt: u8,
    /// The retries an operation may make.
    pub budget: u8,
}

/// The end of a campaign.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CampaignEndRecord {
    /// Make operations done.
    pub ops: u32,
    /// Cycles done.
    pub cycles: u32,
    /// Fault records emitted.
    pub faults: u32,
    /// When.
    pub time: Instant,
    /// Why.
    pub reason: EndReason,
}

/// The campaign's verdict, written just before its [`CampaignEndRecord`] ([`crate::limits`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct VerdictRecord {
    /// Pass, fail or incomplete.
    pub verdict: Verdict,
    /// The stop limit whose bound ended the switch's life (a fail by limit).
    pub limit: Option<LimitKind>,
    /// The fault that stopped the campaign (a fail by a weld; an incomplete campaign's cause).
    pub fault: Option<FaultCode>,
    /// Make operations done.
    pub ops: u32,
    /// The first record that exceeded any limit.
    pub first_violation: Option<Violation>,
    /// The record at which a stop limit was reached: the end of life.
    pub end_of_life: Option<Violation>,
    /// Records that exceeded at least one limit.
    pub records_violating: u32,
}

/// Anything the firmware emits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Record {
    /// A recorded make operation.
    Operation(OperationRecord),
    /// The means of a cycle.
    Cycle(CycleRecord),
    /// A contact-resistance measurement.
    Resistance(ResistanceRecord),
    /// A fault.
    Fault(FaultRecord),
    /// The end of the campaign.
    CampaignEnd(CampaignEndRecord),
    /// A timebase change (auto-ranging).
    Timebase(TimebaseRecord),
    /// A retried recorder call.
    Retry(RetryRecord),
    /// The campaign's verdict.
    Verdict(VerdictRecord),
    /// A range change of the resistance measurement (auto-ranging).
    Range(RangeRecord),
}
