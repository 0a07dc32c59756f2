//! Setting a switch file's keys on a case, and naming the key behind a combination error.

use super::file::{Case, KeyDef, Target};
use rocker::{Actuator, Param, ParamError, SpringSeat};
use std::collections::BTreeMap;
use std::ops::Range;

/// A value at a bound of its key in file units, moved onto the SI bound it stands for when the
/// unit conversion rounded it just outside (by at most a few units in the last place).
fn onto_range(p: Param, si: f64) -> f64 {
    let r = rocker::params::range_of(p);
    let near = |b: f64| (si - b).abs() <= 1e-12 * b.abs().max(f64::MIN_POSITIVE);
    if si < r.min && near(r.min) {
        r.min
    } else if si > r.max && near(r.max) {
        r.max
    } else {
        si
    }
}

/// Sets one numeric key on a case.
pub fn apply(c: &mut Case, d: &KeyDef, v: f64) {
    let si = match d.target {
        Target::Switch(p) => onto_range(p, v * d.to_si),
        Target::EFixed => onto_range(Param::SpringLengthAtZero, v * d.to_si),
        _ => v * d.to_si,
    };
    let s = &mut c.switch;
    match d.target {
        Target::Switch(p) => match p {
            Param::H => s.h_m = si,
            Param::BladeThickness => s.blade_thickness_m = si,
            Param::TipRadius => s.tip_radius_m = si,
            Param::K => s.k_n_per_m = si,
            Param::FreeLength => s.free_length_m = si,
            Param::SpringLengthAtZero => s.seat = SpringSeat::Fixed { e_m: si },
            Param::Bmax => s.bmax_rad = si,
            Param::Beta0 => s.beta0_rad = si,
            Param::MuBlade => s.mu_blade = si,
            Param::MuBore => s.mu_bore = si,
            Param::BladeInertia => s.blade_inertia_kg_m2 = si,
            Param::ActuatorInertia => s.actuator_inertia_kg_m2 = si,
            Param::RockerInertia => s.rocker_inertia_kg_m2 = si,
            Param::PlungerMass => s.plunger_mass_kg = si,
            Param::PlungerCg => s.plunger_cg_m = si,
            Param::ContactArm => s.contact_arm_m = si,
            Param::StaticAngle => s.static_angle_rad = si,
        },
        Target::EFixed => s.seat = SpringSeat::Fixed { e_m: si },
        Target::Stack => s.seat = SpringSeat::FollowsH { stack_m: si },
        Target::AlphaDot => c.drive.alpha_dot_rad_s = si,
        Target::HandFactor => {
            if let Actuator::Hand { inertia_factor } = &mut c.drive.actuator {
                *inertia_factor = si;
            }
        }
        Target::Rtol => c.settings.rtol = si,
        Target::TMax => c.settings.t_max_s = si,
        Target::OutputDt => c.settings.output_dt_s = si,
        Target::LoadVoltage | Target::LoadCurrent | Target::LoadFrequency => {
            if let Some(l) = &mut c.load {
                match d.target {
                    Target::LoadVoltage => l.voltage_v = si,
                    Target::LoadCurrent => l.current_a = si,
                    _ => l.frequency_hz = si,
                }
            }
        }
    }
}

/// The file key most likely responsible for a combination error.
pub(super) fn blame(
    e: &ParamError,
    spans: &BTreeMap<&'static str, Range<usize>>,
) -> Option<&'static str> {
    let candidates: &[&'static str] = match e {
        ParamError::OutOfRange { param, .. } => match param {
            Param::SpringLengthAtZero => &["spring.e_mm", "spring.stack_mm", "geometry.h_mm"],
            _ => &[],
        },
        ParamError::RockerTooLow { .. } => &["geometry.h_mm", "geometry.tip_radius_mm"],
        ParamError::NoStartGeometry => &[
            "geometry.beta0_rad",
            "geometry.h_mm",
            "geometry.tip_radius_mm",
        ],
        ParamError::PlungerCgOutside => &["inertia.plunger_cg_mm", "geometry.h_mm"],
        ParamError::SpringNotCompressed { .. } => &[
            "spring.free_length_mm",
            "spring.e_mm",
            "spring.stack_mm",
            "geometry.h_mm",
        ],
        ParamError::NotHeldOnPivot { .. } => &[
            "geometry.contact_arm_mm",
            "geometry.static_angle_deg",
            "geometry.bmax_rad",
            "geometry.h_mm",
            "geometry.tip_radius_mm",
        ],
    };
    candidates
        .iter()
        .copied()
        .find(|k| spans.contains_key(k))
        .or_else(|| spans.keys().next().copied())
}
