//! Pass/fail limits, judged by the firmware as it writes its records, and the campaign's verdict.
//!
//! A campaign's [`Limits`] bound what the station measures: the contact resistance (absolute, and
//! its rise over the campaign's first measurement), the total and subsequent bounce times, the
//! bounce count, the arc energy of one make, and failed makes (a record whose contact never closed,
//! [`OpStatus::NoImpact`]). Each bound has an [`Action`]: flag the record, or stop the campaign once
//! the bound was exceeded in N consecutive or M total judged records (the switch's end of life).
//!
//! The [`Judge`] sees every operation and resistance record before it is queued: the record carries
//! the [`Violations`] found, and when a stop bound is reached the campaign stops with
//! [`crate::fault::Fault::LimitReached`] right after that record. At the end of every campaign a
//! [`crate::record::VerdictRecord`] says pass, fail or incomplete, with the first violation and the
//! end-of-life point. The judge's counters are part of the campaign position
//! ([`crate::position::CampaignPosition::judge`]), so a resumed campaign judges exactly as an
//! uninterrupted one.
//!
//! ```
//! use station_core::limits::{Action, Judge, Limit, LimitKind, Limits};
//! use station_core::record::{ResistanceRecord, ResistanceStatus};
//! use station_core::time::Instant;
//! let limits = Limits::NONE.with(
//!     LimitKind::ResistanceMohm,
//!     Limit { max: 1.0, action: Action::Stop { consecutive: 2, total: 0 } },
//! );
//! let mut judge = Judge::new(limits);
//! let r = |op, mohm| ResistanceRecord {
//!     op, cycle: op, time: Instant::ZERO, volt_drop_mv: 0.0, current_a: 16.0,
//!     resistance_mohm: mohm, range_mv: 20.0, status: ResistanceStatus::Ok,
//!     violations: Default::default(),
//! };
//! assert!(judge.resistance(&r(50, 0.3)).violations.is_empty());
//! let j = judge.resistance(&r(100, 1.4));
//! assert!(j.violations.contains(LimitKind::ResistanceMohm));
//! assert_eq!(j.stop, None); // one violation of two in a row
//! assert_eq!(judge.resistance(&r(150, 1.6)).stop, Some(LimitKind::ResistanceMohm));
//! assert_eq!(judge.state().first_violation.map(|v| v.op), Some(100));
//! ```
//!
//! # Contract
//! - A bound is judged only on the records that measure its quantity (resistance bounds on
//!   resistance records, the others on operation records); a record that does not measure it
//!   neither counts nor breaks a run of consecutive violations.
//! - A record whose make ran past the end of its capture ([`OpStatus::StillBouncing`],
//!   [`OpStatus::ArcBeyondRecord`]) holds lower bounds of the bounce times and count (and, with an
//!   arc at the end, of the arc energy): they violate a bound when they already exceed it and are
//!   not judged otherwise. A record without a make ([`OpStatus::NoImpact`], [`OpStatus::ZeroTrace`])
//!   has no bounce or arc figures; `NoImpact` is a failed make.
//! - A resistance record that is a lower bound ([`crate::record::Bound::Lower`]: over the top
//!   range, or contacts open at the probe) is judged as those: it violates a bound it already
//!   exceeds. The resistance rise is taken over the campaign's first exact measurement.
//! - Values equal to the bound pass (a bound is a maximum).
//! - Fixed size, no heap: the judge is a few counters per bound.

use crate::analysis::OpStatus;
use crate::config::InvalidField;
use crate::record::{self, OperationRecord, ResistanceRecord};
use serde::{Deserialize, Serialize};

/// How many kinds of bound there are.
pub const LIMIT_KINDS: usize = 7;

/// What a bound limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum LimitKind {
    /// Contact resistance, milliohms (resistance records).
    ResistanceMohm,
    /// Rise of the contact resistance over the campaign's first measurement, milliohms.
    ResistanceRiseMohm,
    /// Total bounce time T, milliseconds.
    TotalBounceMs,
    /// Subsequent bounce time T' = T - B1, milliseconds.
    SubsequentBounceMs,
    /// Number of bounces.
    Bounces,
    /// Arc energy of one make, joules.
    ArcEnergyJ,
    /// A failed make: the contact did not close within the record (its bound is the `max` of
    /// 0: every failed make is one violation).
    FailedMakes,
}

impl LimitKind {
    /// Every kind, in index order.
    pub const ALL: [LimitKind; LIMIT_KINDS] = [
        LimitKind::ResistanceMohm,
        LimitKind::ResistanceRiseMohm,
        LimitKind::TotalBounceMs,
        LimitKind::SubsequentBounceMs,
        LimitKind::Bounces,
        LimitKind::ArcEnergyJ,
        LimitKind::FailedMakes,
    ];

    /// Its index in [`LimitKind::ALL`] (and its bit in [`Violations`]).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The key of the bound in a campaign file's `[limits]` table (stable, for files and logs).
    pub const fn name(self) -> &'static str {
        match self {
            LimitKind::ResistanceMohm => "resistance_mohm",
            LimitKind::ResistanceRiseMohm => "resistance_rise_mohm",
            LimitKind::TotalBounceMs => "total_bounce_ms",
            LimitKind::SubsequentBounceMs => "subsequent_bounce_ms",
            LimitKind::Bounces => "bounces",
            LimitKind::ArcEnergyJ => "arc_energy_j",
            LimitKind::FailedMakes => "failed_makes",
        }
    }

    /// True for the bounds judged on resistance records.
    pub const fn on_resistance(self) -> bool {
        matches!(
            self,
            LimitKind::ResistanceMohm | LimitKind::ResistanceRiseMohm
        )
    }
}

impl core::fmt::Display for LimitKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// What exceeding a bound does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Action {
    /// The record is marked; the campaign goes on.
    Flag,
    /// The record is marked, and the campaign stops (end of life) once the bound was exceeded in
    /// `consecutive` judged records in a row or in `total` judged records (0: that count is not
    /// used; at least one of the two is above 0).
    Stop {
        /// Violations in a row that stop the campaign (0: not used).
        consecutive: u16,
        /// Violations in all that stop the campaign (0: not used).
        total: u16,
    },
}

/// One bound: a maximum and what exceeding it does.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Limit {
    /// The largest value that passes, in the kind's unit.
    pub max: f32,
    /// What a value above it does.
    pub action: Action,
}

/// The bounds of a campaign, one optional bound per [`LimitKind`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    bounds: [Option<Limit>; LIMIT_KINDS],
}

impl Limits {
    /// No bounds: every record passes.
    pub const NONE: Limits = Limits {
        bounds: [None; LIMIT_KINDS],
    };

    /// These bounds with `limit` on `kind`.
    pub const fn with(mut self, kind: LimitKind, limit: Limit) -> Self {
        self.bounds[kind.index()] = Some(limit);
        self
    }

    /// The bound on `kind`, if any.
    pub const fn get(&self, kind: LimitKind) -> Option<Limit> {
        self.bounds[kind.index()]
    }

    /// True without any bound.
    pub fn is_empty(&self) -> bool {
        self.bounds.iter().all(Option::is_none)
    }

    /// Checks every bound: a finite `max` of at least 0 (exactly 0 for failed makes), and a stop
    /// action with a count above 0.
    pub fn validate(&self) -> Result<(), InvalidField> {
        for kind in LimitKind::ALL {
            let Some(l) = self.get(kind) else { continue };
            let bad_max = if kind == LimitKind::FailedMakes {
                l.max != 0.0
            } else {
                !(l.max.is_finite() && l.max >= 0.0)
            };
            if bad_max {
                return Err(InvalidField {
                    field: "limits.max",
                    expected: "finite and at least 0 (0 for failed_makes)",
                });
            }
            if let Action::Stop {
                consecutive: 0,
                total: 0,
            } = l.action
            {
                return Err(InvalidField {
                    field: "limits.action",
                    expected: "a stop after at least 1 consecutive or 1 total violation",
                });
            }
        }
        Ok(())
    }
}

/// The bounds a record exceeded, one bit per [`LimitKind::index`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Violations(pub u8);

impl Violations {
    /// True when `kind` was exceeded.
    pub const fn contains(self, kind: LimitKind) -> bool {
        self.0 & (1 << kind.index()) != 0
    }

    /// True when no bound was exceeded.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The exceeded kinds, in index order.
    pub fn iter(self) -> impl Iterator<Item = LimitKind> {
        LimitKind::ALL
            .into_iter()
            .filter(move |k| self.contains(*k))
    }

    fn insert(&mut self, kind: LimitKind) {
        self.0 |= 1 << kind.index();
    }
}

/// A judged record that exceeded a bound: where, and which bound (the first in index order).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Violation {
    /// The record's operation.
    pub op: u32,
    /// Its cycle.
    pub cycle: u32,
    /// The bound.
    pub limit: LimitKind,
}

/// The judge's counters, as a campaign position keeps them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct JudgeState {
    /// Violations in a row, per kind.
    pub consecutive: [u16; LIMIT_KINDS],
    /// Violations in all, per kind.
    pub total: [u32; LIMIT_KINDS],
    /// The campaign's first exact resistance measurement, milliohms, as `f32` bits (so the state
    /// compares exactly; [`JudgeState::initial_resistance_mohm`] reads it).
    pub initial_resistance_bits: Option<u32>,
    /// The first record that exceeded any bound.
    pub first_violation: Option<Violation>,
    /// The record at which a stop bound was reached (end of life).
    pub end_of_life: Option<Violation>,
    /// Records that exceeded at least one bound.
    pub records_violating: u32,
}

impl JudgeState {
    /// The campaign's first resistance measurement, milliohms.
    pub fn initial_resistance_mohm(&self) -> Option<f32> {
        self.initial_resistance_bits.map(f32::from_bits)
    }

    /// Every counter at its largest (the longest encoding of a position).
    pub const fn saturated() -> Self {
        let worst = Some(Violation {
            op: u32::MAX,
            cycle: u32::MAX,
            limit: LimitKind::FailedMakes,
        });
        JudgeState {
            consecutive: [u16::MAX; LIMIT_KINDS],
            total: [u32::MAX; LIMIT_KINDS],
            initial_resistance_bits: Some(u32::MAX),
            first_violation: worst,
            end_of_life: worst,
            records_violating: u32::MAX,
        }
    }
}

/// What the judge found in one record.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Judgement {
    /// The bounds the record exceeded.
    pub violations: Violations,
    /// The stop bound this record reached, if any: the campaign stops after it.
    pub stop: Option<LimitKind>,
}

/// The verdict of a campaign.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Verdict {
    /// Completed without reaching a stop bound (flagged records may exist).
    Pass,
    /// The switch failed: a stop bound was reached, or its contacts welded.
    Fail,
    /// Stopped before the end by the station or the operator: no verdict on the switch.
    Incomplete,
}

impl Verdict {
    /// `pass`, `fail` or `incomplete`.
    pub const fn name(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "fail",
            Verdict::Incomplete => "incomplete",
        }
    }
}

/// How a record's bounce figures bound their true values ([`Measured::Exact`] or
/// [`Measured::AtLeast`]).
type Bound = fn(f32) -> Measured;

/// A value measured for a bound: exact, or a lower bound (the make outlasted its record).
#[derive(Clone, Copy)]
enum Measured {
    Exact(f32),
    AtLeast(f32),
}

/// Judges records against a campaign's [`Limits`] and counts towards its stop bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct Judge {
    limits: Limits,
    state: JudgeState,
}

impl Judge {
    /// A judge of `limits` with no record seen.
    pub fn new(limits: Limits) -> Self {
        Judge {
            limits,
            state: JudgeState::default(),
        }
    }

    /// The bounds.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The counters (for a campaign position and the verdict).
    pub fn state(&self) -> &JudgeState {
        &self.state
    }

    /// Continues from `state` (a resumed campaign).
    pub fn restore(&mut self, state: JudgeState) {
        self.state = state;
    }

    /// Judges an operation record.
    pub fn operation(&mut self, rec: &OperationRecord) -> Judgement {
        let ms = |d: crate::time::Duration| d.as_nanos() as f32 / 1e6;
        // The bounce figures and the arc energy of a make that outlasted its record are lower
        // bounds; a record without a make has neither.
        let (times, arc): (Option<Bound>, _) = match rec.status {
            OpStatus::Ok => (
                Some(Measured::Exact),
                Some(Measured::Exact(rec.arc_energy_j)),
            ),
            OpStatus::StillBouncing => (
                Some(Measured::AtLeast),
                Some(Measured::Exact(rec.arc_energy_j)),
            ),
            OpStatus::ArcBeyondRecord => (
                Some(Measured::AtLeast),
                Some(Measured::AtLeast(rec.arc_energy_j)),
            ),
            _ => (None, None),
        };
        let times = |v: f32| times.map(|m| m(v));
        let failed = match rec.status {
            OpStatus::NoImpact => Some(Measured::Exact(1.0)),
            OpStatus::ZeroTrace | OpStatus::Unknown(_) => None,
            _ => Some(Measured::Exact(0.0)),
        };
        self.judge(rec.op, rec.cycle, |kind| match kind {
            LimitKind::TotalBounceMs => times(ms(rec.total_bounce)),
            LimitKind::SubsequentBounceMs => times(ms(rec.subsequent_bounce)),
            LimitKind::Bounces => times(rec.bounces as f32),
            LimitKind::ArcEnergyJ => arc,
            LimitKind::FailedMakes => failed,
            LimitKind::ResistanceMohm | LimitKind::ResistanceRiseMohm => None,
        })
    }

    /// Judges a resistance record (the first one sets the initial resistance).
    pub fn resistance(&mut self, rec: &ResistanceRecord) -> Judgement {
        let r = rec.resistance_mohm;
        let exact = rec.bound() == record::Bound::Exact;
        if exact && self.state.initial_resistance_bits.is_none() {
            self.state.initial_resistance_bits = Some(r.to_bits());
        }
        let initial = self.state.initial_resistance_bits.map(f32::from_bits);
        let measured = |v: f32| {
            if exact {
                Measured::Exact(v)
            } else {
                Measured::AtLeast(v)
            }
        };
        self.judge(rec.op, rec.cycle, |kind| match kind {
            LimitKind::ResistanceMohm => Some(measured(r)),
            LimitKind::ResistanceRiseMohm => initial.map(|i| measured(r - i)),
            _ => None,
        })
    }

    fn judge(
        &mut self,
        op: u32,
        cycle: u32,
        value: impl Fn(LimitKind) -> Option<Measured>,
    ) -> Judgement {
        let mut out = Judgement::default();
        for kind in LimitKind::ALL {
            let Some(limit) = self.limits.get(kind) else {
                continue;
            };
            let i = kind.index();
            let exceeded = match value(kind) {
                None => continue,
                Some(Measured::Exact(v)) => v > limit.max || v.is_nan(),
                Some(Measured::AtLeast(v)) if v > limit.max => true,
                Some(Measured::AtLeast(_)) => continue,
            };
            if !exceeded {
                self.state.consecutive[i] = 0;
                continue;
            }
            out.violations.insert(kind);
            self.state.consecutive[i] = self.state.consecutive[i].saturating_add(1);
            self.state.total[i] = self.state.total[i].saturating_add(1);
            if let Action::Stop { consecutive, total } = limit.action {
                let run = consecutive > 0 && self.state.consecutive[i] >= consecutive;
                let all = total > 0 && self.state.total[i] >= u32::from(total);
                if (run || all) && out.stop.is_none() {
                    out.stop = Some(kind);
                }
            }
        }
        if let Some(limit) = out.violations.iter().next() {
            let here = Violation { op, cycle, limit };
            self.state.records_violating = self.state.records_violating.saturating_add(1);
            self.state.first_violation.get_or_insert(here);
            if let Some(limit) = out.stop {
                self.state
                    .end_of_life
                    .get_or_insert(Violation { op, cycle, limit });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::analysis::SupplyKind;
    use crate::record::{OpKind, ResistanceStatus, RECORD_INTERVALS};
    use crate::time::{Duration, Instant};
    use std::vec::Vec;

    /// A resistance record of `mohm` after operation `op`.
    fn res(op: u32, mohm: f32, status: ResistanceStatus) -> ResistanceRecord {
        ResistanceRecord {
            op,
            cycle: op,
            time: Instant::ZERO,
            volt_drop_mv: mohm * 16.0,
            current_a: 16.0,
            resistance_mohm: mohm,
            range_mv: 20.0,
            status,
            violations: Violations::default(),
        }
    }

    fn op(n: u32, status: OpStatus, total_ms: u64, energy: f32) -> OperationRecord {
        OperationRecord {
            op: n,
            cycle: n,
            kind: OpKind::Electrical,
            supply: SupplyKind::Ac,
            time: Instant::ZERO,
            sample_period: Duration::from_micros(10),
            force_n: 1.4,
            status,
            bounces: 2,
            intervals: [Duration::ZERO; RECORD_INTERVALS],
            total_bounce: Duration::from_millis(total_ms),
            subsequent_bounce: Duration::from_millis(total_ms / 2),
            duration: Duration::from_millis(total_ms),
            arc_energy_j: energy,
            vmin_v: None,
            current_a: 16.0,
            violations: Violations::default(),
        }
    }

    fn stop(consecutive: u16, total: u16) -> Action {
        Action::Stop { consecutive, total }
    }

    #[test]
    fn a_bound_is_a_maximum_and_flags_do_not_stop() {
        let lim = Limits::NONE.with(
            LimitKind::TotalBounceMs,
            Limit {
                max: 3.0,
                action: Action::Flag,
            },
        );
        let mut j = Judge::new(lim);
        assert!(j
            .operation(&op(1, OpStatus::Ok, 3, 0.1))
            .violations
            .is_empty());
        for n in 2..50 {
            let got = j.operation(&op(n, OpStatus::Ok, 4, 0.1));
            assert!(got.violations.contains(LimitKind::TotalBounceMs));
            assert_eq!(got.stop, None);
        }
        assert_eq!(j.state().records_violating, 48);
        assert_eq!(j.state().first_violation.unwrap().op, 2);
        assert_eq!(j.state().end_of_life, None);
    }

    #[test]
    fn consecutive_runs_reset_and_totals_do_not() {
        let lim = Limits::NONE.with(
            LimitKind::ArcEnergyJ,
            Limit {
                max: 0.5,
                action: stop(3, 5),
            },
        );
        let mut j = Judge::new(lim);
        // bad bad good bad bad good bad: 5 total at op 7, never 3 in a row.
        let energies = [0.6, 0.6, 0.1, 0.6, 0.6, 0.1, 0.6];
        let stops: Vec<_> = energies
            .iter()
            .enumerate()
            .map(|(i, &e)| j.operation(&op(i as u32 + 1, OpStatus::Ok, 2, e)).stop)
            .collect();
        assert_eq!(stops[..6], [None; 6]);
        assert_eq!(stops[6], Some(LimitKind::ArcEnergyJ));
        let eol = j.state().end_of_life.unwrap();
        assert_eq!((eol.op, eol.limit), (7, LimitKind::ArcEnergyJ));
        // Three in a row stop at once.
        let mut j = Judge::new(lim);
        let s: Vec<_> = (1..=3)
            .map(|n| j.operation(&op(n, OpStatus::Ok, 2, 0.9)).stop)
            .collect();
        assert_eq!(s, [None, None, Some(LimitKind::ArcEnergyJ)]);
    }

    #[test]
    fn records_that_do_not_measure_a_quantity_neither_count_nor_break_a_run() {
        let lim = Limits::NONE
            .with(
                LimitKind::TotalBounceMs,
                Limit {
                    max: 3.0,
                    action: stop(2, 0),
                },
            )
            .with(
                LimitKind::ResistanceMohm,
                Limit {
                    max: 1.0,
                    action: stop(1, 0),
                },
            );
        let mut j = Judge::new(lim);
        assert_eq!(j.operation(&op(1, OpStatus::Ok, 5, 0.0)).stop, None);
        // A resistance record and a failed make in between: no bounce figure.
        let r = res(1, 0.3, ResistanceStatus::Ok);
        assert!(j.resistance(&r).violations.is_empty());
        assert!(j
            .operation(&op(2, OpStatus::NoImpact, 0, 0.0))
            .violations
            .is_empty());
        // A record that ran out while still bouncing holds a lower bound: 2 ms says nothing about
        // a 3 ms bound, 6 ms exceeds it.
        assert!(j
            .operation(&op(3, OpStatus::StillBouncing, 2, 0.0))
            .violations
            .is_empty());
        assert_eq!(
            j.operation(&op(4, OpStatus::StillBouncing, 6, 0.0)).stop,
            Some(LimitKind::TotalBounceMs)
        );
    }

    #[test]
    fn resistance_lower_bounds_violate_only_what_they_exceed() {
        let lim = Limits::NONE
            .with(
                LimitKind::ResistanceMohm,
                Limit {
                    max: 5.0,
                    action: stop(2, 0),
                },
            )
            .with(
                LimitKind::ResistanceRiseMohm,
                Limit {
                    max: 100.0,
                    action: Action::Flag,
                },
            );
        let mut j = Judge::new(lim);
        let r = res;
        // A lower bound first: no initial value for the rise yet, nothing exceeded.
        assert!(j
            .resistance(&r(1, 3.0, ResistanceStatus::OverRange))
            .violations
            .is_empty());
        assert_eq!(j.state().initial_resistance_mohm(), None);
        assert!(j
            .resistance(&r(2, 0.3, ResistanceStatus::Ok))
            .violations
            .is_empty());
        assert_eq!(j.state().initial_resistance_mohm(), Some(0.3));
        // 6 mOhm or more exceeds 5; an open contact exceeds every bound.
        let v = j.resistance(&r(3, 6.0, ResistanceStatus::OverRange));
        assert!(v.violations.contains(LimitKind::ResistanceMohm));
        assert!(!v.violations.contains(LimitKind::ResistanceRiseMohm));
        let v = j.resistance(&r(4, f32::INFINITY, ResistanceStatus::Open));
        assert!(v.violations.contains(LimitKind::ResistanceRiseMohm));
        assert_eq!(v.stop, Some(LimitKind::ResistanceMohm));
    }

    #[test]
    fn resistance_rise_is_over_the_first_measurement() {
        let lim = Limits::NONE.with(
            LimitKind::ResistanceRiseMohm,
            Limit {
                max: 0.5,
                action: stop(1, 0),
            },
        );
        let mut j = Judge::new(lim);
        let r = |op, mohm| res(op, mohm, ResistanceStatus::Ok);
        assert_eq!(j.resistance(&r(50, 2.0)).stop, None);
        assert_eq!(j.resistance(&r(100, 2.5)).stop, None);
        assert_eq!(
            j.resistance(&r(150, 2.6)).stop,
            Some(LimitKind::ResistanceRiseMohm)
        );
        assert_eq!(j.state().initial_resistance_mohm(), Some(2.0));
    }

    #[test]
    fn failed_makes_count_no_impact_records() {
        let lim = Limits::NONE.with(
            LimitKind::FailedMakes,
            Limit {
                max: 0.0,
                action: stop(0, 2),
            },
        );
        assert_eq!(lim.validate(), Ok(()));
        let mut j = Judge::new(lim);
        assert_eq!(j.operation(&op(1, OpStatus::NoImpact, 0, 0.0)).stop, None);
        assert!(j
            .operation(&op(2, OpStatus::Ok, 2, 0.1))
            .violations
            .is_empty());
        assert_eq!(
            j.operation(&op(3, OpStatus::NoImpact, 0, 0.0)).stop,
            Some(LimitKind::FailedMakes)
        );
    }

    #[test]
    fn validate_names_what_is_wrong() {
        let bad = |kind, max, action| Limits::NONE.with(kind, Limit { max, action }).validate();
        assert_eq!(bad(LimitKind::Bounces, 3.0, Action::Flag), Ok(()));
        assert_eq!(
            bad(LimitKind::Bounces, f32::NAN, Action::Flag)
                .unwrap_err()
                .field,
            "limits.max"
        );
        assert_eq!(
            bad(LimitKind::Bounces, -1.0, Action::Flag)
                .unwrap_err()
                .field,
            "limits.max"
        );
        assert_eq!(
            bad(LimitKind::FailedMakes, 1.0, Action::Flag)
                .unwrap_err()
                .field,
            "limits.max"
        );
        assert_eq!(
            bad(LimitKind::Bounces, 3.0, stop(0, 0)).unwrap_err().field,
            "limits.action"
        );
    }

    proptest::proptest! {
        /// Over every documented range: the judge stops exactly where a plain count of the
        /// violations says, flags every exceeding record and nothing else.
        #[test]
        fn stops_where_a_plain_count_says(
            max in 0.0f32..2.0,
            consecutive in 0u16..6,
            total in 0u16..12,
            flag in proptest::bool::ANY,
            energies in proptest::collection::vec(0.0f32..2.5, 1..80),
        ) {
            let action = if flag || (consecutive == 0 && total == 0) {
                Action::Flag
            } else {
                Action::Stop { consecutive, total }
            };
            let lim = Limits::NONE.with(LimitKind::ArcEnergyJ, Limit { max, action });
            proptest::prop_assert!(lim.validate().is_ok());
            let mut j = Judge::new(lim);
            let (mut run, mut all) = (0u16, 0u16);
            for (i, &e) in energies.iter().enumerate() {
                let got = j.operation(&op(i as u32 + 1, OpStatus::Ok, 2, e));
                let over = e > max;
                proptest::prop_assert_eq!(got.violations.contains(LimitKind::ArcEnergyJ), over);
                run = if over { run + 1 } else { 0 };
                all += u16::from(over);
                let want = match action {
                    Action::Stop { consecutive: c, total: t } if over
                        && ((c > 0 && run >= c) || (t > 0 && all >= t)) => Some(LimitKind::ArcEnergyJ),
                    _ => None,
                };
                proptest::prop_assert_eq!(got.stop, want);
                if want.is_some() {
                    proptest::prop_assert_eq!(j.state().end_of_life.map(|v| v.op), Some(i as u32 + 1));
                    break;
                }
            }
        }
    }

    #[test]
    fn violations_iterate_in_index_order() {
        let mut v = Violations::default();
        v.insert(LimitKind::FailedMakes);
        v.insert(LimitKind::ResistanceMohm);
        let names: Vec<_> = v.iter().map(LimitKind::name).collect();
        assert_eq!(names, ["resistance_mohm", "failed_makes"]);
        for (i, k) in LimitKind::ALL.iter().enumerate() {
            assert_eq!(k.index(), i);
        }
    }
}
