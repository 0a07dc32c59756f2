//! The contact resistance over a contact's life, as `summary.json` tells it: what the probe found
//! (measured, over range, open), the firmware's range changes, the measurement's error against the
//! rig's truth, and where the resistance left its initial band, the plain sign of a contact
//! wearing out.
//!
//! The initial band is the range of the first [`BAND_SAMPLES`] exact measurements, widened by
//! [`BAND_MARGIN`] of their level on each side (and by at least two of their resolution steps):
//! the fresh contact's own scatter, from films and re-seating. The resistance has left it at the
//! first exact measurement above it that [`LEAVE_RUN`] - 1 more exact ones follow above it too,
//! or at the first lower bound above it (a worn contact beyond the recorder's range, or one open
//! at the probe).
//!
//! ```
//! use contact_station::life::ResistanceLife;
//! use station_core::record::{ResistanceRecord, ResistanceStatus};
//! use station_core::time::Instant;
//! let rec = |op, mohm: f32| ResistanceRecord {
//!     op, cycle: op, time: Instant::ZERO, volt_drop_mv: mohm * 16.4, current_a: 16.4,
//!     resistance_mohm: mohm, range_mv: 20.0, status: ResistanceStatus::Ok,
//!     violations: Default::default(),
//! };
//! let mut life = ResistanceLife::default();
//! for op in 1..=10 { life.count(&rec(op * 50, 0.30), None); }
//! for op in 11..=20 { life.count(&rec(op * 50, 1.2), None); }
//! let left = life.summary().left_initial_band.unwrap();
//! assert_eq!((left.op, left.resistance_mohm), (550, 1.2));
//! ```
//!
//! # Contract
//! - Constant memory whatever the campaign's length: counters, the first range changes (at most
//!   [`RANGE_CHANGES_KEPT`]) and the band's samples.
//! - The same records give the same account, bit for bit, across a checkpoint and a resume (the
//!   account is serde, kept in the checkpoint with the rest of the tally).

use serde::{Deserialize, Serialize};
use station_core::record::{Bound, RangeRecord, ResistanceRecord};
use std::collections::BTreeMap;

/// Exact measurements that make the initial band.
pub const BAND_SAMPLES: usize = 10;
/// The band's margin on each side, a fraction of its samples' mean.
pub const BAND_MARGIN: f64 = 0.25;
/// Consecutive exact measurements above the band that tell the contact has left it.
pub const LEAVE_RUN: u32 = 3;
/// Range changes `summary.json` lists (their count is given in full).
pub const RANGE_CHANGES_KEPT: usize = 100;

/// A range change in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RangeChange {
    /// The operation after which the measurement was made.
    pub op: u32,
    /// The range before, mV (half span).
    pub from_mv: f64,
    /// The range after, mV.
    pub to_mv: f64,
    /// Why: `clipped`, `near_top`, `small` or `no_trigger`.
    pub reason: String,
}

/// Where the resistance left its initial band.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BandExit {
    /// The operation after which it was measured.
    pub op: u32,
    /// Its resistance, mOhm (a lower bound when `bound` is `lower`).
    pub resistance_mohm: f64,
    /// `exact` or `lower`.
    pub bound: BoundName,
}

/// `exact` or `lower`, as resistance.csv's `bound` column writes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BoundName {
    /// A measurement.
    Exact,
    /// A lower bound.
    Lower,
}

/// The resistance block of `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct LifeSummary {
    /// Measurements by status (`ok`, `over_range`, `open`).
    pub statuses: BTreeMap<String, u64>,
    /// The initial band, mOhm: `[low, high]` (`None` before its samples are in).
    pub initial_band_mohm: Option<[f64; 2]>,
    /// Where the resistance left the initial band (`None`: it stayed in it).
    pub left_initial_band: Option<BandExit>,
    /// All range changes of the firmware.
    pub range_changes_total: u64,
    /// The first [`RANGE_CHANGES_KEPT`] of them.
    pub range_changes: Vec<RangeChange>,
    /// Exact measurements compared with the rig's truth.
    pub compared: u64,
    /// The largest |measured - true| / true of those, percent.
    pub max_rel_error_pct: Option<f64>,
    /// Measurements within 5 % of the truth, percent of those compared.
    pub within_5_pct: Option<f64>,
    /// Lower bounds above the truth (an honest bound never is): 0.
    pub lower_bounds_above_truth: u64,
}

/// The running account (see the module docs).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ResistanceLife {
    statuses: BTreeMap<String, u64>,
    band_samples: Vec<(f64, f64)>,
    band: Option<[f64; 2]>,
    run_above: u32,
    run_start: Option<BandExit>,
    left: Option<BandExit>,
    ranges_total: u64,
    ranges: Vec<RangeChange>,
    compared: u64,
    within_5: u64,
    max_rel_error: Option<f64>,
    bounds_above_truth: u64,
}

impl ResistanceLife {
    /// Counts one measurement, with the true resistance (ohm) of the contact it probed when known.
    pub fn count(&mut self, r: &ResistanceRecord, true_ohm: Option<f64>) {
        *self
            .statuses
            .entry(r.status.name().to_string())
            .or_default() += 1;
        let value = r.resistance_mohm as f64;
        if let Some(t) = true_ohm
            .map(|o| o * 1e3)
            .filter(|t| t.is_finite() && *t > 0.0)
        {
            match r.bound() {
                Bound::Exact => {
                    let e = (value - t).abs() / t;
                    self.compared += 1;
                    self.within_5 += u64::from(e <= 0.05);
                    self.max_rel_error = Some(self.max_rel_error.map_or(e, |m| m.max(e)));
                }
                Bound::Lower => {
                    self.bounds_above_truth += u64::from(value > t * (1.0 + 1e-6));
                }
            }
        }
        self.follow_band(r);
    }

    /// Counts a range change.
    pub fn range_changed(&mut self, c: &RangeRecord) {
        self.ranges_total += 1;
        if self.ranges.len() < RANGE_CHANGES_KEPT {
            self.ranges.push(RangeChange {
                op: c.op,
                from_mv: c.from_mv as f64,
                to_mv: c.to_mv as f64,
                reason: c.reason.name().to_string(),
            });
        }
    }

    /// True before the first measurement.
    pub fn is_empty(&self) -> bool {
        self.statuses.is_empty()
    }

    /// Where the resistance left its initial band, if it has.
    pub fn band_exit(&self) -> Option<BandExit> {
        self.left
    }

    /// The initial band, mOhm.
    pub fn band(&self) -> Option<[f64; 2]> {
        self.band
    }

    fn follow_band(&mut self, r: &ResistanceRecord) {
        if self.left.is_some() {
            return;
        }
        let value = r.resistance_mohm as f64;
        let exact = r.bound() == Bound::Exact;
        let Some([_, high]) = self.band else {
            if exact {
                self.band_samples.push((value, r.resolution_mohm() as f64));
                if self.band_samples.len() == BAND_SAMPLES {
                    self.band = Some(band_of(&self.band_samples));
                    self.band_samples.clear();
                }
            }
            return;
        };
        let exit = BandExit {
            op: r.op,
            resistance_mohm: round6(value),
            bound: if exact {
                BoundName::Exact
            } else {
                BoundName::Lower
            },
        };
        if !exact {
            if value > high {
                self.left = Some(exit);
            }
            return;
        }
        if value <= high {
            self.run_above = 0;
            self.run_start = None;
            return;
        }
        self.run_above += 1;
        let start = *self.run_start.get_or_insert(exit);
        if self.run_above >= LEAVE_RUN {
            self.left = Some(start);
        }
    }

    /// The `resistance` block of `summary.json`.
    pub fn summary(&self) -> LifeSummary {
        LifeSummary {
            statuses: self.statuses.clone(),
            initial_band_mohm: self.band,
            left_initial_band: self.left,
            range_changes_total: self.ranges_total,
            range_changes: self.ranges.clone(),
            compared: self.compared,
            max_rel_error_pct: self.max_rel_error.map(|e| round6(e * 100.0)),
            within_5_pct: (self.compared > 0)
                .then(|| round6(100.0 * self.within_5 as f64 / self.compared as f64)),
            lower_bounds_above_truth: self.bounds_above_truth,
        }
    }
}

/// The band of `(value, resolution)` samples, mOhm.
fn band_of(samples: &[(f64, f64)]) -> [f64; 2] {
    let n = samples.len().max(1) as f64;
    let mean = samples.iter().map(|s| s.0).sum::<f64>() / n;
    let lo = samples.iter().map(|s| s.0).fold(f64::INFINITY, f64::min);
    let hi = samples
        .iter()
        .map(|s| s.0)
        .fold(f64::NEG_INFINITY, f64::max);
    let step = samples.iter().map(|s| s.1).fold(0.0, f64::max);
    let margin = (BAND_MARGIN * mean).max(2.0 * step);
    [round6((lo - margin).max(0.0)), round6(hi + margin)]
}

fn round6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

#[cfg(test)]
mod tests {
    use super::*;
    use station_core::record::ResistanceStatus;
    use station_core::time::Instant;

    fn rec(op: u32, mohm: f32, status: ResistanceStatus) -> ResistanceRecord {
        ResistanceRecord {
            op,
            cycle: op,
            time: Instant::ZERO,
            volt_drop_mv: mohm * 16.4,
            current_a: 16.4,
            resistance_mohm: mohm,
            range_mv: 20.0,
            status,
            violations: Default::default(),
        }
    }

    #[test]
    fn a_single_spike_does_not_leave_the_band() {
        let mut life = ResistanceLife::default();
        for op in 1..=10 {
            life.count(&rec(op, 0.3, ResistanceStatus::Ok), Some(0.3e-3));
        }
        assert_eq!(life.band(), Some([0.225, 0.375]));
        for (op, r) in [(11, 0.5), (12, 0.3), (13, 0.5), (14, 0.5), (15, 0.31)] {
            life.count(&rec(op, r, ResistanceStatus::Ok), None);
        }
        assert_eq!(life.band_exit(), None);
        for op in 16..=18 {
            life.count(&rec(op, 0.6, ResistanceStatus::Ok), None);
        }
        assert_eq!(life.band_exit().map(|e| e.op), Some(16));
        let s = life.summary();
        assert_eq!(s.compared, 10);
        assert_eq!(s.within_5_pct, Some(100.0));
    }

    #[test]
    fn a_lower_bound_above_the_band_leaves_it_at_once() {
        let mut life = ResistanceLife::default();
        for op in 1..=10 {
            life.count(&rec(op, 0.3, ResistanceStatus::Ok), None);
        }
        life.count(
            &rec(11, f32::INFINITY, ResistanceStatus::Open),
            Some(0.3e-3),
        );
        let exit = life.band_exit().unwrap();
        assert_eq!((exit.op, exit.bound), (11, BoundName::Lower));
        // an infinite bound over a finite truth is above it: an open contact's truth is unbounded
        assert_eq!(life.summary().lower_bounds_above_truth, 1);
        assert_eq!(life.summary().statuses.get("open"), Some(&1));
    }
}
