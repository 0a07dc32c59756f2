//! The truth a recorded operation is checked against: the tolerance of a time and what bears a
//! status other than `ok` out.

use hal_sim::{CircuitKind, OperationTruth};
use station_core::capture::SAMPLES;
use station_core::record::{OpStatus, OperationRecord};

/// Tolerance of a time: `k` sample periods.
pub fn within(measured_ms: f64, true_ms: f64, period_ms: f64, k: f64) -> bool {
    (measured_ms - true_ms).abs() <= k * period_ms + 1e-9
}

/// Whether the rig's truth bears a non-`ok` status out (a necessary condition for each): a make
/// still bouncing or arcing at the end of its record must last longer than the part of the record
/// after its first touch, which is at least half the record (the firmware keeps at most half of
/// it before the trigger); a zero trace needs a dead circuit; no impact needs a make that did not
/// touch.
pub fn confirm(record: &OperationRecord, truth: &OperationTruth) -> Result<(), String> {
    let half_record_ms = 0.5 * SAMPLES as f64 * record.sample_period.as_millis_f64();
    let ok = match record.status {
        OpStatus::StillBouncing | OpStatus::ArcBeyondRecord => truth.duration_ms > half_record_ms,
        OpStatus::ZeroTrace => truth.circuit == CircuitKind::None || truth.current_a <= 0.0,
        OpStatus::NoImpact => {
            truth.intervals.is_empty() && truth.bounces == 0 && truth.duration_ms <= 0.0
        }
        _ => false,
    };
    if ok {
        Ok(())
    } else {
        Err(format!(
            "the truth does not show it (make {:.3} ms, half the record {half_record_ms:.3} ms, {:?} circuit, {:.3} A)",
            truth.duration_ms, truth.circuit, truth.current_a
        ))
    }
}

/// B1, T and T' of an `ok` record against the truth: (measured, true) ms.
pub fn time_pairs(record: &OperationRecord, truth: &OperationTruth) -> [(f64, f64); 3] {
    let b1 = record.intervals.get(1).map_or(0.0, |d| d.as_millis_f64());
    [
        (b1, truth.true_first_bounce_ms),
        (
            record.total_bounce.as_millis_f64(),
            truth.true_total_bounce_ms,
        ),
        (
            record.subsequent_bounce.as_millis_f64(),
            truth.true_subsequent_bounce_ms,
        ),
    ]
}

/// Whether every pair is within `k` sample periods of `record`.
pub fn all_within(record: &OperationRecord, pairs: &[(f64, f64)], k: f64) -> bool {
    let period_ms = record.sample_period.as_millis_f64();
    pairs.iter().all(|(m, w)| within(*m, *w, period_ms, k))
}

/// Whether an electrical record's arc energy is within 5 % (d.c.) or 10 % (a.c.) of the truth,
/// or within the energy of two samples of a 15 V arc at the peak current (`current_a` r.m.s.
/// for a.c.): the recorder resolves an arc's ends to a sample each, and below that floor no
/// relative bound holds.
pub fn energy_within(
    record: &OperationRecord,
    truth: &OperationTruth,
    ac: bool,
    current_a: f64,
) -> bool {
    let period_ms = record.sample_period.as_millis_f64();
    let rel = if ac { 0.10 } else { 0.05 };
    let (m, w) = (record.arc_energy_j as f64, truth.true_arc_energy_j);
    let peak = current_a * if ac { 2f64.sqrt() } else { 1.0 };
    let floor = 2.0 * period_ms * 1e-3 * 15.0 * peak;
    (m - w).abs() <= rel * w.abs() + floor
}
