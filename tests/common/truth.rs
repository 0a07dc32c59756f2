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
