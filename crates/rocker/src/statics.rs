//! Static force distribution in the rest position (Eqs 4.1-4.3): the blade's normal load `F3`, the
//! main-contact force `F2` and the pivot force `F1`.
//!
//! In the rest position the actuator is at its static angle `alpha_s` and the blade lies on the closed
//! main contact at `beta = B_MAX`. The plunger sits in the blade's well, so it presses on the blade with
//! the spring force `F = K (l - e - x)` along its own axis (the text's `F3 = F` for the well); `x` follows
//! from the contact geometry (Eq 4.10). That axis leans `alpha_s + beta` from the blade normal, so the
//! force splits into a normal load `F3 = F cos(alpha_s + beta)`, which the pivot and the main contact
//! share, and a load `F4 = F sin(alpha_s + beta)` along the blade, which the pivot's line contact takes
//! (its arm `l4` is neglected, as in the text). Moments about the pivot give the arm ratio the text
//! leaves out (its `l1/l2`): the normal load acts a distance `s` (Eq 4.11) from the pivot and the main
//! contact `R2` from it, so `F2 = F3 s / R2` and `F1 = F3 - F2`. This resolution reproduces the thesis'
//! `K = 3 N/mm` column of Table 4.4 within 1 % (`F3`); taking the whole `F` as normal load is 9-15 %
//! high there (docs/rocker.md).
//!
//! ```
//! use rocker::{statics, Switch};
//! let mut sw = Switch::standard();
//! sw.k_n_per_m = 3.0e3; // SWITCH 1 at its 18 degree rest angle
//! let f = statics::forces(&sw).unwrap();
//! assert!((f.f3_total_n - 3.95).abs() < 0.04); // Table 4.4
//! assert!((f.f1_pivot_n - 2.45).abs() < 0.05);
//! assert!((f.f1_pivot_n + f.f2_main_n - f.f3_total_n).abs() < 1e-12);
//! assert!(f.spring_force_n > f.f3_total_n);
//! ```
//!
//! # Contract
//! - `F1 + F2 = F3` exactly and `F3^2 + F4^2 = F^2`; all of them scale with `K`; errors (never panics)
//!   when the rest geometry does not exist or the plunger is off the blade (`s < 0`).

use crate::geometry::{self, GeometryError};
use crate::params::Switch;
use libm::{cos, sin};

/// The static contact forces, N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticForces {
    /// `F`: the spring force, along the plunger axis.
    pub spring_force_n: f64,
    /// `F3`: total normal load on the blade, `F cos(alpha_s + beta)`, shared by pivot and main contact.
    pub f3_total_n: f64,
    /// `F4`: load along the blade, `F sin(alpha_s + beta)`, taken by the pivot.
    pub f4_tangential_n: f64,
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
    let f = sw.spring_force_n(x).max(0.0);
    let lean = alpha_s + beta_s;
    let f3 = f * cos(lean);
    let f2 = f3 * s / sw.contact_arm_m;
    Ok(StaticForces {
        spring_force_n: f,
        f3_total_n: f3,
        f4_tangential_n: f * sin(lean),
        f2_main_n: f2,
        f1_pivot_n: f3 - f2,
        arm_m: s,
    })
}
