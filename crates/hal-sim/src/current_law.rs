//! The rig model's current law in closed form: how much an arc at make shortens the subsequent
//! bounces, `T'_e = max(0, T'_m - c(I, F))` (thesis 5.3.5, figs 5.15/5.16), with the cut `c` that the
//! model's mechanisms imply at arc current `I` and static force `F`.
//!
//! The simulation produces the cut from its mechanisms (`mechanics`): the second impact of a make
//! lands on the pool the first bounce's arc melted, whose depth factor is
//! `g(I) = I / I_m - I_m / I` above the melting current `I_m`; the impact loses a share
//! `eta_0 g` of its rebound and the weld's work `W_0 g`. This module states the law those
//! mechanisms give, measured on the simulated rig the way a user fits it
//! (`tests/model_current_law.rs` holds it to the simulation):
//!
//! - the cut is proportional to the pool's depth factor, `c ~ g(I)`: both losses are;
//! - at a given `T'_m` a lower force means a slower rebound (a flight of `T` leaves at
//!   `F T / (2 M_b)`, eqs 2.17-2.23), so the weld's fixed work is a larger share of its energy, and
//!   every unit of velocity lost costs `2 M_b / F` of flight: `c ~ F^-2` for that part without
//!   adhesion; the cold-weld adhesion, whose work grows with `F`, ends the train anyway and takes
//!   part of the effect, and the absorbed share does not depend on `F`, so the model gives
//!   `c ~ F^-1.2` between 1.4 and 2.7 N.
//!
//! Other models (the rocker switch's pivot bounce under load) apply the same current dependence as
//! the rig without running it.
//!
//! ```
//! use hal_sim::current_law::{cut_s, electrical_subsequent_s};
//! use hal_sim::{ContactKind, ModelParams};
//! let p = ModelParams::default();
//! let c12 = cut_s(&p, ContactKind::Rivet, 12.0, 2.7);
//! assert!((c12 - 0.3e-3).abs() < 0.1e-3);
//! assert!(cut_s(&p, ContactKind::Rivet, 30.0, 2.7) > 2.5 * c12);
//! assert!(cut_s(&p, ContactKind::Rivet, 12.0, 1.4) > 2.0 * c12);
//! assert_eq!(electrical_subsequent_s(&p, ContactKind::Rivet, 0.1e-3, 12.0, 2.7), 0.0);
//! ```

use crate::params::{ContactKind, ModelParams};

/// The force of the calibration: 2.7 N (figs 5.15/5.16, Table 5.3).
const CALIBRATION_FORCE_N: f64 = 2.7;
/// The cut the simulated rig gives at 2.7 N per unit of the pool's depth factor, s: 0.325 ms at
/// 12 A (14 Experiment 1 campaigns, rivets and pivots, h 0.25..3 mm, 12 cycles of 5:5, the first 4
/// dropped; mean of 13 replicates, 0.28 to 0.41 ms; the thesis' line is 0.3 ms) over
/// `g(12 A)` = 1.983.
const CUT_PER_DEPTH_FACTOR_S: f64 = 0.325e-3 / 1.983;
/// The force exponent of the cut between 1.4 and 2.7 N (the simulated rig: 1.23 at 12 A, 1.18 at
/// 20 A, 1.10 at 30 A).
const FORCE_EXPONENT: f64 = 1.2;

/// The depth factor `I / I_m - I_m / I` of the pool an arc of `current_a` melts (0 at or below
/// the melting current `I_m`): the pool's depth under the root in units of half its radius.
pub fn pool_depth_factor(p: &ModelParams, contacts: ContactKind, current_a: f64) -> f64 {
    crate::mechanics::pool_depth_factor(current_a.abs(), p.contact(contacts).arc.melt_current_a)
}

/// The cut `c(I, F)` of the subsequent bounce time, s, for an arc current `current_a` (A) and a
/// static contact force `force_n` (N). Zero without current (no arc: the mechanical bounce).
pub fn cut_s(p: &ModelParams, contacts: ContactKind, current_a: f64, force_n: f64) -> f64 {
    if force_n.is_nan() || force_n <= 0.0 {
        return 0.0;
    }
    CUT_PER_DEPTH_FACTOR_S
        * pool_depth_factor(p, contacts, current_a)
        * (CALIBRATION_FORCE_N / force_n).powf(FORCE_EXPONENT)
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
