//! Contact resistance of the closed contacts: Holm constriction plus a film term (thesis 2.2).
//!
//! The load-bearing area follows Holm's plastic law `F = xi H pi a^2`, so the constriction of one
//! equivalent spot is `R_c = rho / (2 a) = (rho / 2) sqrt(pi xi H / F)` (eq. 2.2, `R ~ F^-1/2`). A
//! fraction `phi` of that area is covered by film or eroded debris and does not conduct; the current
//! crowds through the clean rest, `R = R_c / (1 - phi) + R_bulk` (eq. 2.3 with the film term folded
//! into the conducting fraction). `phi` grows with arc debris, is cleaned by arc fritting, and jumps
//! when the contacts are re-seated onto filmed ground (fig 5.25).
//!
//! ```
//! use hal_sim::params::{ContactKind, ModelParams};
//! use hal_sim::resistance::contact_resistance;
//! let params = ModelParams::default();
//! let p = &params.contact(ContactKind::Rivet).resistance;
//! let r14 = contact_resistance(p, 1.4, p.initial_film);
//! let r27 = contact_resistance(p, 2.7, p.initial_film);
//! assert!(r27 < r14 && r14 > 0.2e-3 && r14 < 0.5e-3);
//! ```
//!
//! # Contract
//! - Forces below 0.01 N are clamped to 0.01 N (a barely touching contact has a large but finite
//!   resistance); `phi` is clamped to `[0, 0.99]`.

use crate::params::ResistanceParams;

/// Holm constriction radius of the load-bearing spot, m.
pub fn spot_radius_m(p: &ResistanceParams, force_n: f64) -> f64 {
    let f = force_n.max(0.01);
    (f / (core::f64::consts::PI * p.flow_pressure_pa.max(1.0))).sqrt()
}

/// Closed-contact resistance (ohm) at static force `force_n` with film coverage `film`.
pub fn contact_resistance(p: &ResistanceParams, force_n: f64, film: f64) -> f64 {
    let a = spot_radius_m(p, force_n);
    let rc = p.resistivity_ohm_m / (2.0 * a);
    rc / (1.0 - film.clamp(0.0, 0.99)) + p.bulk_ohm
}

/// Film coverage after re-seating: the contact lands partly on filmed ground.
pub fn reseat_film(p: &ResistanceParams, film: f64) -> f64 {
    (1.0 - (1.0 - film.clamp(0.0, 0.99)) * (1.0 - p.reseat_film_gain.clamp(0.0, 1.0))).min(0.99)
}

/// Film coverage after an arced make that dissipated `arc_energy_j`: debris grows film on the clean
/// area, the arc's fritting cleans part of the film. The two balance at
/// `phi* = g / (g + c)`, so the resistance is stable over long endurance runs.
pub fn arced_film(p: &ResistanceParams, film: f64, arc_energy_j: f64) -> f64 {
    let e = arc_energy_j.max(0.0);
    let grow = (1.0 - (-p.film_growth_per_j * e).exp()) * (1.0 - film);
    let clean = (1.0 - (-p.film_cleaning_per_j * e).exp()) * film;
    (film + grow - clean).clamp(0.0, 0.99)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ContactKind, ModelParams};

    #[test]
    fn holm_square_root_law() {
        let p = &ModelParams::default().rivet.resistance;
        let r1 = contact_resistance(p, 1.0, 0.0) - p.bulk_ohm;
        let r4 = contact_resistance(p, 4.0, 0.0) - p.bulk_ohm;
        assert!((r1 / r4 - 2.0).abs() < 1e-9);
    }

    #[test]
    fn reseat_doubles_clean_fraction_loss() {
        let p = &ModelParams::default().rivet.resistance;
        let f1 = reseat_film(p, 0.0);
        assert!((f1 - 0.5).abs() < 1e-12);
        assert!(reseat_film(p, f1) > f1);
    }

    #[test]
    fn film_equilibrium_is_stable() {
        let params = ModelParams::default();
        let p = &params.contact(ContactKind::Rivet).resistance;
        let mut phi = 0.0;
        for _ in 0..10_000 {
            phi = arced_film(p, phi, 0.4);
        }
        let eq = p.film_growth_per_j / (p.film_growth_per_j + p.film_cleaning_per_j);
        assert!((phi - eq).abs() < 0.02, "{phi} vs {eq}");
    }
}
