//! The simulator's ground truth, kept apart from what the firmware measures: of each make
//! ([`OperationTruth`], with its open intervals) and of each resistance pulse ([`ProbeTruth`]).
//! The firmware never sees these; the simulation hands them out beside its records so that every
//! measurement can be checked.

use crate::circuit::CircuitKind;
use serde::{Deserialize, Serialize};
use station_core::spec::SupplyType;
use station_time::Instant;

/// One true open interval after the first impact, ms since the first touch.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrueInterval {
    /// Contacts part, ms.
    pub open_ms: f64,
    /// Contacts touch again, ms.
    pub close_ms: f64,
}

/// The simulator's ground truth of one make operation (never seen by the firmware).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OperationTruth {
    /// Make number on this rig (1-based).
    pub op: u64,
    /// The circuit energised at impact.
    pub circuit: CircuitKind,
    /// Supply kind when the load circuit was energised.
    pub supply: Option<SupplyType>,
    /// Nominal circuit current at impact (d.c. or r.m.s.), A.
    pub current_a: f64,
    /// Stop setting, mm.
    pub stop_mm: f64,
    /// Static force, N.
    pub force_n: f64,
    /// Solenoid released.
    pub release: Instant,
    /// First touch.
    pub impact: Instant,
    /// Fall time from the start of motion, ms.
    pub fall_ms: f64,
    /// True impact velocity, m/s.
    pub impact_velocity_m_s: f64,
    /// True open intervals after the first touch.
    pub intervals: Vec<TrueInterval>,
    /// Number of bounces.
    pub bounces: usize,
    /// First impact (closed) duration I1, ms.
    pub first_impact_ms: f64,
    /// First bounce B1, ms (0 without bounce).
    pub true_first_bounce_ms: f64,
    /// Height of the first bounce Z1 (peak gap), mm (0 without bounce).
    pub first_bounce_height_mm: f64,
    /// Total bounce T (sum of open intervals), ms.
    pub true_total_bounce_ms: f64,
    /// Subsequent bounce T' = T - B1, ms.
    pub true_subsequent_bounce_ms: f64,
    /// First touch to final closure, ms.
    pub duration_ms: f64,
    /// True arc energy (bounce arcs + pre-strike), J.
    pub true_arc_energy_j: f64,
    /// Pre-strike energy, J (0 if none).
    pub prestrike_energy_j: f64,
    /// Pre-strike duration, us (0 if none).
    pub prestrike_us: f64,
    /// Arcs that went out at an a.c. current zero during a bounce.
    pub arc_extinctions: u32,
    /// Minimum arc voltage of the material when an arc burned, V.
    pub min_arc_voltage_v: Option<f64>,
    /// Highest arc voltage, V.
    pub peak_arc_voltage_v: Option<f64>,
    /// Settled contact resistance, ohm.
    pub settled_resistance_ohm: f64,
    /// Settled instant.
    pub settled: Instant,
    /// Surface roughness before the make (0..1).
    pub roughness: f64,
    /// Work hardening before the make (0..1).
    pub hardening: f64,
    /// True if the arm was lifted again before the make settled.
    pub interrupted: bool,
    /// Interlock violations so far on this rig (change-over or probe relay moved under load).
    pub relay_switched_under_load: u64,
}

/// What a resistance pulse met: the truth of a resistance measurement.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProbeTruth {
    /// When the pulse began (the resistance circuit closed).
    pub at: Instant,
    /// True closed-contact resistance, ohm (the contacts' resistance even when open).
    pub resistance_ohm: f64,
    /// Whether the contacts were closed.
    pub closed: bool,
}
