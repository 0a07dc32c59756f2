//! The state of one contact pair's surfaces and how operations change it.
//!
//! Four mechanisms, each a small state variable in `[0, 1]` or in physical units:
//! - work hardening `W`: each mechanical impact hardens the spot, `W = 1 - exp(-n / n_w)`; new contacts
//!   (`W = 0`) absorb more of the impact (lower restitution), so t(mb1) rises over the first ~30
//!   operations (fig 5.8);
//! - roughness `R`: arc energy roughens (`R += (1 - R)(1 - exp(-E / E_r))`), each mechanical closure
//!   flattens part of it again (`R *= 1 - f`); a rough surface absorbs more (films 2 vs 3, Table 5.3);
//! - temperature rise `dT` (K): arc energy and Joule heat warm the contact region (heat capacity `C`),
//!   which cools exponentially; a hot surface is softer (lower restitution, 5.3.2's 40 s on-time);
//! - erosion: the eroded volume grows with the arc energy; once it is through the contact layer,
//!   the exposed copper films over ([`crate::wear`]).
//!
//! The film coverage that sets the contact resistance is kept here as well (see `resistance`).
//!
//! ```
//! use hal_sim::params::ModelParams;
//! use hal_sim::surface::SurfaceState;
//! let p = ModelParams::default().rivet;
//! let mut s = SurfaceState::new(&p);
//! let smooth = s.restitution_factor(&p, 0.0);
//! s.add_arc(&p, 0.5);
//! assert!(s.restitution_factor(&p, 0.0) < smooth);
//! s.mechanical_closure(&p);
//! assert!(s.roughness < 0.9);
//! ```
//!
//! # Contract
//! - Temperatures are rises above ambient at the time stamp `heat_at_s`; [`SurfaceState::cool_to`]
//!   moves the stamp forward (never backward).
//! - All updates keep the `[0, 1]` variables inside `[0, 1]`.

use serde::{Deserialize, Serialize};

use crate::params::ContactParams;

/// Surface state of one contact pair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SurfaceState {
    /// Mechanical impacts so far (all operations).
    pub impacts: u64,
    /// Work hardening, 0 (new) to 1 (worked in).
    pub hardening: f64,
    /// Roughness from arcing, 0 (flattened) to 1 (fully arced).
    pub roughness: f64,
    /// Temperature rise of the contact region at `heat_at_s`, K.
    pub temperature_rise_k: f64,
    /// Time stamp of `temperature_rise_k`, s of virtual time.
    pub heat_at_s: f64,
    /// Eroded volume, m^3.
    pub eroded_m3: f64,
    /// Total arc energy dissipated on these contacts, J.
    pub total_arc_energy_j: f64,
    /// Film coverage of the load-bearing area (0..1) that sets the contact resistance.
    pub film: f64,
    /// Fraction of the arc footprint eroded through to the copper base ([`crate::wear`]).
    #[serde(default)]
    pub copper_exposed: f64,
    /// Film coverage of the exposed copper (0..1).
    #[serde(default)]
    pub copper_film: f64,
}

impl SurfaceState {
    /// New contacts: unhardened, smooth, cold, clean apart from the initial film.
    pub fn new(p: &ContactParams) -> Self {
        SurfaceState {
            impacts: 0,
            hardening: 0.0,
            roughness: 0.0,
            temperature_rise_k: 0.0,
            heat_at_s: 0.0,
            eroded_m3: 0.0,
            total_arc_energy_j: 0.0,
            film: p.resistance.initial_film,
            copper_exposed: 0.0,
            copper_film: 0.0,
        }
    }

    /// The non-conducting fraction of the load-bearing area: the silver's film on the part still
    /// covered, the copper's film on the part worn through ([`crate::wear`]); the silver's film
    /// alone, exactly, while no copper shows.
    pub fn blocked_fraction(&self) -> f64 {
        if self.copper_exposed <= 0.0 {
            return self.film;
        }
        (1.0 - self.copper_exposed) * self.film + self.copper_exposed * self.copper_film
    }

    /// Temperature rise at time `t_s` (exponential cooling from the stamp).
    pub fn temperature_at(&self, p: &ContactParams, t_s: f64) -> f64 {
        let dt = (t_s - self.heat_at_s).max(0.0);
        self.temperature_rise_k * (-dt / p.surface.cooling_time_s.max(1e-6)).exp()
    }

    /// Let the contacts cool until `t_s`.
    pub fn cool_to(&mut self, p: &ContactParams, t_s: f64) {
        if t_s > self.heat_at_s {
            self.temperature_rise_k = self.temperature_at(p, t_s);
            self.heat_at_s = t_s;
        }
    }

    /// Add heat (J) at the current stamp.
    pub fn add_heat(&mut self, p: &ContactParams, joules: f64) {
        self.temperature_rise_k += joules.max(0.0) / p.surface.heat_capacity_j_per_k.max(1e-9);
    }

    /// Multiplier on the restitution from hardening, roughness and heat (at temperature rise `dt_k`).
    pub fn restitution_factor(&self, p: &ContactParams, dt_k: f64) -> f64 {
        let s = &p.surface;
        let hard = 1.0 - s.new_contact_restitution_deficit * (1.0 - self.hardening);
        let rough = 1.0 - s.roughness_restitution_loss * self.roughness;
        let soft = 1.0 - (s.softening_per_k * dt_k.max(0.0)).min(s.softening_max);
        (hard * rough * soft).max(0.0)
    }

    /// Multiplier on the impact duration from roughness.
    pub fn impact_duration_factor(&self, p: &ContactParams) -> f64 {
        1.0 + p.surface.roughness_impact_gain * self.roughness
    }

    /// One mechanical closure (first impact of an operation): work hardening and flattening.
    pub fn mechanical_closure(&mut self, p: &ContactParams) {
        self.impacts += 1;
        let n_w = p.surface.hardening_ops.max(1e-6);
        self.hardening = 1.0 - (-(self.impacts as f64) / n_w).exp();
        self.roughness *= 1.0 - p.surface.flattening_per_closure.clamp(0.0, 1.0);
    }

    /// Arc energy dissipated on the surfaces: roughening, heating, erosion, film.
    pub fn add_arc(&mut self, p: &ContactParams, energy_j: f64) {
        let e = energy_j.max(0.0);
        if e == 0.0 {
            return;
        }
        let er = p.surface.roughening_energy_j.max(1e-12);
        self.roughness += (1.0 - self.roughness) * (1.0 - (-e / er).exp());
        self.roughness = self.roughness.clamp(0.0, 1.0);
        self.add_heat(p, e);
        self.eroded_m3 += p.surface.erosion_m3_per_j * e;
        self.total_arc_energy_j += e;
        self.film = crate::resistance::arced_film(&p.resistance, self.film, e);
        self.copper_exposed = crate::wear::exposed_fraction(&p.wear, self.eroded_m3);
        if self.copper_exposed > 0.0 {
            self.copper_film = crate::wear::copper_film(&p.wear, self.copper_film, e);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ModelParams;

    #[test]
    fn hardening_saturates_in_about_30_ops() {
        let p = ModelParams::default().pivot;
        let mut s = SurfaceState::new(&p);
        let f0 = s.restitution_factor(&p, 0.0);
        for _ in 0..30 {
            s.mechanical_closure(&p);
        }
        assert!(s.hardening > 0.9);
        assert!(s.restitution_factor(&p, 0.0) > f0 * 1.1);
    }

    #[test]
    fn cooling_is_exponential() {
        let p = ModelParams::default().rivet;
        let mut s = SurfaceState::new(&p);
        s.add_heat(&p, p.surface.heat_capacity_j_per_k * 10.0);
        let t = p.surface.cooling_time_s;
        assert!((s.temperature_at(&p, t) - 10.0 / core::f64::consts::E).abs() < 1e-9);
        s.cool_to(&p, 90.0);
        assert!(s.temperature_rise_k < 0.2);
    }
}
