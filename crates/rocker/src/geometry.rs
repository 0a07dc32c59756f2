//! Plane geometry of plunger and blade: the contact constraint (Eqs 4.10/4.11) and its derivatives.
//!
//! Origin at the blade pivot, `y` up, `x` towards the contact being made. The rocker pivot is at `(0, h)`;
//! the plunger axis leaves it at angle `alpha` from the downward centre line (positive towards the contact
//! being made); the tip centre `P` is a distance `G = h + x - (r + b)` along that axis. The blade turns by
//! `beta` (positive: right end down). The plunger touches the blade when `P` lies `r + b` above the blade's
//! underside line through the pivot.
//!
//! ```
//! use rocker::{geometry, Switch};
//! let sw = Switch::standard();
//! let (a, b) = (0.05, 0.10);
//! let x = geometry::extension_at(&sw, a, b).unwrap();
//! let p = geometry::pose(&sw, a, x).unwrap();
//! assert!((p.beta - b).abs() < 1e-12);
//! assert!((p.s - geometry::eq_4_11(&sw, a, b)).abs() < 1e-12);
//! ```
//!
//! # Contract
//! - [`pose`] inverts the constraint for `beta` on the branch with `s >= 0` (the tip on the side being
//!   made, so the spring drives the blade towards the contact); it fails with
//!   [`GeometryError::TipOffBlade`] when `|OP| < r + b` (the listing's "U1 >= 1" trap) and never panics.
//! - `eq_4_10`/`eq_4_11` are the thesis' closed forms and agree with [`pose`] to rounding.

use crate::params::Switch;
use core::fmt;
use libm::{acos, atan2, cos, sin, sqrt};

/// The geometry cannot be built for this state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GeometryError {
    /// The tip centre is closer to the pivot than `r + b`: the plunger would have to pass through the blade.
    TipOffBlade,
    /// `alpha + beta` reached 90 degrees, or a value is not finite.
    Degenerate,
}

impl fmt::Display for GeometryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GeometryError::TipOffBlade => write!(f, "plunger tip closer to the pivot than r + b"),
            GeometryError::Degenerate => {
                write!(f, "degenerate geometry (alpha + beta near 90 degrees)")
            }
        }
    }
}

impl core::error::Error for GeometryError {}

/// The blade and plunger configuration for one `(alpha, x)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Blade angle `beta`, rad.
    pub beta: f64,
    /// Contact position along the blade from the pivot `s`, m (Eq 4.11).
    pub s: f64,
    /// Rocker pivot to tip centre `G`, m (Eq 4.10).
    pub g: f64,
    /// Blade pivot to tip centre `|OP|`, m.
    pub d: f64,
}

/// `G = (h cos beta - (r+b)) / cos(alpha + beta)`: Eq 4.10.
pub fn eq_4_10(sw: &Switch, alpha: f64, beta: f64) -> f64 {
    (sw.h_m * cos(beta) - sw.tip_offset_m()) / cos(alpha + beta)
}

/// `s = (h sin alpha - (r+b) sin(alpha + beta)) / cos(alpha + beta)`: Eq 4.11.
pub fn eq_4_11(sw: &Switch, alpha: f64, beta: f64) -> f64 {
    (sw.h_m * sin(alpha) - sw.tip_offset_m() * sin(alpha + beta)) / cos(alpha + beta)
}

/// The spring extension `x` that puts the tip on the blade at `(alpha, beta)`.
pub fn extension_at(sw: &Switch, alpha: f64, beta: f64) -> Result<f64, GeometryError> {
    let ct = cos(alpha + beta);
    if !(ct > 1e-3) {
        return Err(GeometryError::Degenerate);
    }
    let g = eq_4_10(sw, alpha, beta);
    if !(g > 0.0) {
        return Err(GeometryError::Degenerate);
    }
    Ok(g - sw.h_m + sw.tip_offset_m())
}

/// Solves the contact constraint for the blade angle at actuator angle `alpha` and spring extension `x`.
pub fn pose(sw: &Switch, alpha: f64, x: f64) -> Result<Pose, GeometryError> {
    let c = sw.tip_offset_m();
    let g = sw.h_m + x - c;
    // Tip centre P = (g sin a, h - g cos a); its distance from the pivot and its angle from the vertical.
    let px = g * sin(alpha);
    let py = sw.h_m - g * cos(alpha);
    let d = sqrt(px * px + py * py);
    if !d.is_finite() || !g.is_finite() {
        return Err(GeometryError::Degenerate);
    }
    if d < c {
        return Err(GeometryError::TipOffBlade);
    }
    let phi = atan2(px, py);
    let beta = phi - acos(c / d);
    let s = sqrt((d * d - c * c).max(0.0));
    if !(cos(alpha + beta) > 1e-3) {
        return Err(GeometryError::Degenerate);
    }
    Ok(Pose { beta, s, g, d })
}

/// First derivatives of the constraint: `beta_dot = b_alpha * alpha_dot + b_x * x_dot`.
///
/// From `s beta_dot = x_dot cos(alpha+beta) - G sin(alpha+beta) alpha_dot` (differentiating
/// `h cos beta - G cos(alpha + beta) = r + b`). Returns `None` at `s = 0`, where the blade angle is not a
/// smooth function of `(alpha, x)`.
pub fn rate_coefficients(alpha: f64, p: &Pose) -> Option<(f64, f64)> {
    if !(p.s > 0.0) {
        return None;
    }
    let th = alpha + p.beta;
    Some((-p.g * sin(th) / p.s, cos(th) / p.s))
}

/// Blade angular velocity for a pose and the actuator and spring rates.
pub fn beta_dot(alpha: f64, p: &Pose, alpha_dot: f64, x_dot: f64) -> Option<f64> {
    rate_coefficients(alpha, p).map(|(ba, bx)| ba * alpha_dot + bx * x_dot)
}

/// The spring rate `x_dot` that goes with given actuator and blade rates at `(alpha, beta)`.
pub fn x_dot_for(sw: &Switch, alpha: f64, beta: f64, alpha_dot: f64, beta_dot: f64) -> f64 {
    let th = alpha + beta;
    let g = eq_4_10(sw, alpha, beta);
    let s = eq_4_11(sw, alpha, beta);
    (g * sin(th) * alpha_dot + s * beta_dot) / cos(th)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_inverts_the_closed_forms() {
        let sw = Switch::standard();
        for &(a, b) in &[
            (0.0, -0.0183),
            (0.02, 0.0),
            (0.1, 0.15),
            (0.3, 0.22),
            (-0.01, -0.02),
        ] {
            let x = extension_at(&sw, a, b).unwrap();
            let p = pose(&sw, a, x).unwrap();
            let s = eq_4_11(&sw, a, b);
            if s >= 0.0 {
                assert!((p.beta - b).abs() < 1e-12, "{a} {b}: {}", p.beta);
                assert!((p.s - s).abs() < 1e-12);
            }
            assert!((p.g - eq_4_10(&sw, a, b)).abs() < 1e-15);
        }
    }

    #[test]
    fn rest_state_of_the_listing() {
        let sw = Switch::standard();
        let b0 = sw.beta0_rad;
        let x = extension_at(&sw, 0.0, b0).unwrap();
        let listing = -(sw.tip_offset_m()) * (1.0 / cos(b0) - 1.0);
        assert!((x - listing).abs() < 1e-15);
        // s = (r+b) tan|beta0| at alpha = 0
        let p = pose(&sw, 0.0, x).unwrap();
        assert!((p.s - sw.tip_offset_m() * libm::tan(-b0)).abs() < 1e-12);
    }

    #[test]
    fn rates_match_finite_differences() {
        let sw = Switch::standard();
        let (a, ad, xd) = (0.05, 30.0, 0.2);
        let x = extension_at(&sw, a, 0.1).unwrap();
        let p = pose(&sw, a, x).unwrap();
        let bd = beta_dot(a, &p, ad, xd).unwrap();
        let dt = 1e-8;
        let p2 = pose(&sw, a + ad * dt, x + xd * dt).unwrap();
        let p1 = pose(&sw, a - ad * dt, x - xd * dt).unwrap();
        let fd = (p2.beta - p1.beta) / (2.0 * dt);
        assert!((bd - fd).abs() < 1e-5 * fd.abs().max(1.0), "{bd} vs {fd}");
        let xd2 = x_dot_for(&sw, a, p.beta, ad, bd);
        assert!((xd2 - xd).abs() < 1e-9);
    }

    #[test]
    fn tip_inside_blade_is_an_error() {
        let sw = Switch::standard();
        let x = sw.tip_offset_m();
        assert_eq!(pose(&sw, 0.0, x), Err(GeometryError::TipOffBlade));
    }
}
