//! Wear-out: the contact layer eroded through to the copper base, and what the exposed copper does.
//!
//! Both contact pairs are a silver-based layer on copper: the rivets an 80/20 Ag/Ni overlay of at
//! least 0.010 in (0.254 mm, fig 5.1), the pivot pair's blade a fine-silver inlay of 0.06 mm (1.1;
//! the pivot itself is plain copper). The arcs at make erode the layer where they root
//! ([`crate::surface`]: volume `k E`); the roots wander over a footprint of area `A` (fig 5.6: the
//! arcs are not coaxial with the contacts), so the mean eroded depth is `d = V / A`. The depth is
//! not even: it scatters uniformly within `(1 ± s) d` over the footprint, so copper shows first
//! where the burning concentrated (2.5.5, Turner's non-uniform damage) once `(1 + s) d` reaches
//! the layer thickness `t`, and the exposed fraction of the footprint is
//!
//! `x = clamp(((1 + s) d - t) / (2 s d), 0, 1)`.
//!
//! On the exposed copper (4.9.2): the arcs grow an oxide and debris film that the copper does not
//! shed as silver does, `phi_cu += g_cu E (1 - phi_cu) - c_cu E phi_cu`, with `g_cu` far above the
//! silver's and `c_cu` far below, so the film heads for a coverage near 1. The conducting area is
//! the clean part of both, `phi = (1 - x) phi_Ag + x phi_cu` ([`crate::resistance`]): the
//! resistance rises with `x`, and with it the Joule heat of the closed contacts. Copper welds where
//! silver alloys do not (the layer is there to resist welding): a make on exposed copper sticks
//! with probability `p = p_cu x (I / I_ref)^2` (the molten-bridge energy grows with the square of
//! the current), and a weld that holds stops the campaign when the arm next lifts
//! ([`crate::Rig::welded`]).
//!
//! Until copper shows (`x = 0`) nothing here changes the rig: the surface, the resistance and the
//! random streams are what they were without this module.
//!
//! ```
//! use hal_sim::params::ModelParams;
//! use hal_sim::wear::exposed_fraction;
//! let w = ModelParams::default().pivot.wear;
//! let through = w.layer_thickness_m / (1.0 + w.depth_scatter) * w.footprint_m2;
//! assert_eq!(exposed_fraction(&w, 0.9 * through), 0.0);
//! assert!(exposed_fraction(&w, 1.5 * through) > 0.0);
//! assert_eq!(exposed_fraction(&w, 100.0 * through), 1.0);
//! ```
//!
//! # Contract
//! - `x` is in `[0, 1]`, never decreases as the eroded volume grows, and is 0 until
//!   `V >= t A / (1 + s)`.
//! - The weld probability is 0 without exposed copper and at most 1.

use crate::params::WearParams;

/// Fraction of the arc footprint eroded through to copper after `eroded_m3` of erosion.
pub fn exposed_fraction(p: &WearParams, eroded_m3: f64) -> f64 {
    let area = p.footprint_m2.max(1e-12);
    let d = eroded_m3.max(0.0) / area;
    let s = p.depth_scatter.clamp(1e-6, 1.0);
    let deepest = (1.0 + s) * d;
    if deepest <= p.layer_thickness_m {
        return 0.0;
    }
    ((deepest - p.layer_thickness_m) / (2.0 * s * d)).clamp(0.0, 1.0)
}

/// Film on the exposed copper after an arced make that dissipated `arc_energy_j`.
pub fn copper_film(p: &WearParams, film: f64, arc_energy_j: f64) -> f64 {
    let e = arc_energy_j.max(0.0);
    let grow = (1.0 - (-p.copper_film_growth_per_j * e).exp()) * (1.0 - film);
    let clean = (1.0 - (-p.copper_film_cleaning_per_j * e).exp()) * film;
    (film + grow - clean).clamp(0.0, 0.99)
}

/// Probability that a make at load current `current_a` welds contacts with exposed fraction `x`.
pub fn weld_probability(p: &WearParams, x: f64, current_a: f64) -> f64 {
    if x <= 0.0 || current_a <= 0.0 {
        return 0.0;
    }
    let r = current_a / p.weld_ref_current_a.max(1e-9);
    (p.copper_weld_probability * x * r * r).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ModelParams;

    #[test]
    fn exposure_grows_monotonically_from_the_first_breakthrough() {
        let w = ModelParams::default().rivet.wear;
        let onset = w.layer_thickness_m * w.footprint_m2 / (1.0 + w.depth_scatter);
        let mut last = 0.0;
        for i in 0..400 {
            let v = onset * (0.5 + i as f64 * 0.02);
            let x = exposed_fraction(&w, v);
            assert!(x >= last && (0.0..=1.0).contains(&x), "{v} {x}");
            assert_eq!(x == 0.0, v <= onset * (1.0 + 1e-12), "{v} {x}");
            last = x;
        }
        assert_eq!(last, 1.0);
    }

    #[test]
    fn copper_film_heads_for_a_high_coverage() {
        let w = ModelParams::default().pivot.wear;
        let mut phi = 0.0;
        for _ in 0..2_000 {
            phi = copper_film(&w, phi, 0.3);
        }
        let eq = w.copper_film_growth_per_j
            / (w.copper_film_growth_per_j + w.copper_film_cleaning_per_j);
        assert!((phi - eq.min(0.99)).abs() < 0.02, "{phi} vs {eq}");
        assert!(phi > 0.9);
    }

    #[test]
    fn welds_need_copper_and_current() {
        let w = ModelParams::default().rivet.wear;
        assert_eq!(weld_probability(&w, 0.0, 16.0), 0.0);
        assert_eq!(weld_probability(&w, 1.0, 0.0), 0.0);
        let p16 = weld_probability(&w, 1.0, 16.0);
        let p32 = weld_probability(&w, 1.0, 32.0);
        assert!((p32 / p16 - 4.0).abs() < 1e-9);
        assert!(weld_probability(&w, 1.0, 1e6) <= 1.0);
    }
}
