//! The rig model's current law in closed form: how much an arc at make shortens the subsequent
//! bounces, `T'_e = max(0, T'_m - c(I, F))` (thesis 5.3.5, figs 5.15/5.16), with the cut `c` that the
//! model's mechanisms imply at arc current `I` and static force `F`.
//!
//! The simulation produces the cut from its mechanisms (`mechanics`): the second impact of a make
//! lands on the pool the first bounce's arc melted and loses `W(I) = W_0 (I / I_m - I_m / I)` of its
//! rebound energy. This module states the law that mechanism gives, measured on the simulated rig
//! the way a user fits it (`tests/model_current_law.rs` holds it to the simulation):
//!
//! - the cut is proportional to the pool loss, `c ~ W(I)`: the rebound the loss acts on is set by
//!   the mechanics, not the current;
//! - at a given `T'_m` a lower force means a slower rebound (a flight of `T` leaves at
//!   `F T / (2 M_b)`, eqs 2.17-2.23), so the same energy is a larger share of it, and every unit of
//!   velocity lost costs `2 M_b / F` of flight: `c ~ F^-2` without adhesion; the cold-weld adhesion,
//!   whose work grows with `F`, ends the train anyway and takes part of the loss's effect, so the
//!   model gives `c ~ F^-1.45` between 1.4 and 2.7 N.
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
/// The cut the simulated rig gives at the calibration point per joule of pool loss, s/J: 0.28 ms
/// (14 Experiment 1 campaigns, rivets and pivots, h 0.25..3 mm, 12 cycles of 5:5, the first 4
/// dropped; mean of 11 replicates, 0.23 to 0.35 ms; the thesis' line is 0.3 ms) over
/// `W(12 A)` = 1.19e-5 J.
const CUT_PER_JOULE_S_PER_J: f64 = 0.28e-3 / 1.19e-5;
/// The force exponent of the cut between 1.4 and 2.7 N (the simulated rig: 1.4 to 1.5 at 12 to
/// 30 A).
const FORCE_EXPONENT: f64 = 1.45;

/// The rebound energy the second impact of a make loses on the first arc's molten pool, J
/// (`mechanics`: `W_0 (I / I_m - I_m / I)` above the melting current, else 0).
pub fn pool_loss_j(p: &ModelParams, contacts: ContactKind, current_a: f64) -> f64 {
    let arc = &p.contact(contacts).arc;
    let (i, i_m) = (current_a.abs(), arc.melt_current_a);
    if i_m.is_nan() || i_m <= 0.0 || i <= i_m {
        return 0.0;
    }
    arc.molten_loss_j * (i / i_m - i_m / i)
}

/// The cut `c(I, F)` of the subsequent bounce time, s, for an arc current `current_a` (A) and a
/// static contact force `force_n` (N). Zero without current (no arc: the mechanical bounce).
pub fn cut_s(p: &ModelParams, contacts: ContactKind, current_a: f64, force_n: f64) -> f64 {
    if force_n.is_nan() || force_n <= 0.0 {
        return 0.0;
    }
    CUT_PER_JOULE_S_PER_J
        * pool_loss_j(p, contacts, current_a)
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
