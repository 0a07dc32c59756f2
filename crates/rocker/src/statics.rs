//! Static force distribution in the rest position (Eqs 4.1-4.3): the blade reaction `F3`, the main-contact
//! force `F2` and the pivot force `F1`.
//!
//! In the rest position the actuator is at its static angle `alpha_s` and the blade lies on the closed
//! main contact at `beta = B_MAX`. The plunger sits in the blade's well, so the force on the blade is the
//! spring force along the plunger, `F3 = F = K (l - e - x)` (the text's special case of Eq 4.1); `x`
//! follows from the contact geometry (Eq 4.10). Moments about the pivot give the arm ratio the text leaves
//! out (its `l1/l2`): the reaction acts a distance `s` (Eq 4.11) from the pivot and the main contact
//! `R2` from it, so `F2 = F3 s / R2` and `F1 = F3 - F2` (Eq 4.2 with `l4` neglected).
//!
//! ```
//! use rocker::{statics, Switch};
//! let mut sw = Switch::standard();
//! sw.k_n_per_m = 1.3e3;
//! sw.static_angle_rad = 11.36f64.to_radians();
//! let f = statics::forces(&sw).unwrap();
//! assert!((f.f1_pivot_n - 2.32).abs() < 0.05); // Table 4.4, SWITCH 2
//! assert!((f.f1_pivot_n + f.f2_main_n - f.f3_total_n).abs() < 1e-12);
//! ```
//!
//! # Contract
//! - `F1 + F2 = F3` exactly; all three scale with `K`; errors (never panics) when the rest geometry does
//!   not exist or the plunger is off the blade (`s < 0`).

use crate::geometry::{self, GeometryError};
use crate::params::Switch;

/// The static contact forces, N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticForces {
    /// `F3`: total normal force on the blade (= spring force).
    pub f3_total_n: f64,
    /// `F2`: main-contact force.
    pub f2_main_n: f64,
    /// `F1`: pivot force.
    pub f1_pivot_n: f64,
    /// Arm of `F3` about the pivot (`s` at rest), m.
    pub arm_m: f64,
}

impl StaticForces {
    /// Pivot share `F1 / F3`.
    pub fn pivot_share(&self) -> f64 {
        self.f1_pivot_n / self.f3_total_n
    }
}

/// The forces in the rest position of `sw` (angle `sw.static_angle_rad`, blade at `sw.bmax_rad`).
pub fn forces(sw: &Switch) -> Result<StaticForces, GeometryError> {
    forces_at(sw, sw.static_angle_rad, sw.bmax_rad)
}

/// The forces with the actuator at `alpha_s` and the blade at `beta_s`.
pub fn forces_at(sw: &Switch, alpha_s: f64, beta_s: f64) -> Result<StaticForces, GeometryError> {
    let x = geometry::extension_at(sw, alpha_s, beta_s)?;
    let s = geometry::eq_4_11(sw, alpha_s, beta_s);
    if !(s >= 0.0) || !(sw.contact_arm_m > 0.0) {
        return Err(GeometryError::TipOffBlade);
    }
    let f3 = sw.spring_force_n(x).max(0.0);
    let f2 = f3 * s / sw.contact_arm_m;
    Ok(StaticForces {
        f3_total_n: f3,
        f2_main_n: f2,
        f1_pivot_n: f3 - f2,
        arm_m: s,
    })
}
