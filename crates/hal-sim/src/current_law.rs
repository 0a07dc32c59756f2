//! The rig model's current law in closed form: how much an arc at make shortens the subsequent
//! bounces, `T'_e = max(0, T'_m - c(I, F))` (thesis 5.3.5, figs 5.15/5.16), with the cut `c` that the
//! model's mechanisms imply at arc current `I` and static force `F`.
//!
//! The full simulation produces the cut from its mechanisms (`mechanics`, `arc`); this module states
//! the law those mechanisms give, so that other models (the rocker switch's pivot bounce under load)
//! apply the same current dependence as the rig without running it.
//!
//! ```
//! use hal_sim::current_law::{cut_s, electrical_subsequent_s};
//! use hal_sim::{ContactKind, ModelParams};
//! let p = ModelParams::default();
//! let c12 = cut_s(&p, ContactKind::Rivet, 12.0, 2.7);
//! assert!((c12 - 0.3e-3).abs() < 0.1e-3);
//! assert!(cut_s(&p, ContactKind::Rivet, 30.0, 2.7) > c12);
//! assert_eq!(electrical_subsequent_s(&p, ContactKind::Rivet, 0.1e-3, 12.0, 2.7), 0.0);
//! ```

use crate::params::{ContactKind, ModelParams};

/// The current and force at which the cut is calibrated: 12 A, 2.7 N (figs 5.15/5.16, Table 5.3).
const CALIBRATION_CURRENT_A: f64 = 12.0;
const CALIBRATION_FORCE_N: f64 = 2.7;
/// The cut at the calibration point, s (fig 5.15/5.16: `T'_e = T'_m - 0.3 ms`).
const CALIBRATION_CUT_S: f64 = 0.3e-3;

/// The cut `c(I, F)` of the subsequent bounce time, s, for an arc current `current_a` (A) and a
/// static contact force `force_n` (N). Zero without current (no arc: the mechanical bounce).
pub fn cut_s(p: &ModelParams, contacts: ContactKind, current_a: f64, force_n: f64) -> f64 {
    let i = current_a.abs();
    if i < p.contact(contacts).arc.min_arc_current_a || force_n.is_nan() || force_n <= 0.0 {
        return 0.0;
    }
    CALIBRATION_CUT_S * (i / CALIBRATION_CURRENT_A) * (CALIBRATION_FORCE_N / force_n)
}

/// The electrical subsequent bounce time, s, of contacts whose mechanical subsequent bounce time is
/// `mechanical_s`, at arc current `current_a` and static force `force_n`.
pub fn electrical_subsequent_s(
    p: &ModelParams,
    contacts: ContactKind,
    mechanical_s: f64,
    current_a: f64,
    force_n: f64,
) -> f64 {
    (mechanical_s - cut_s(p, contacts, current_a, force_n)).max(0.0)
}
