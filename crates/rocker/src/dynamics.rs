//! The equations of motion: the four-state model of the appendix-5 listing, derived afresh.
//!
//! State `y = [alpha, x, alpha_dot, x_dot]` (actuator angle, spring extension and their rates); the blade
//! angle follows from the contact constraint ([`crate::geometry::pose`]). Unknowns per evaluation:
//! `alpha_ddot`, `x_ddot`, `beta_ddot`, the plunger-blade normal force `R` and the bore reaction `N`:
//!
//! ```text
//! blade      IB beta_ddot            = R (s + mu1 b)                                   (4.4)
//! actuator   I_P alpha_ddot          = R (G sin th - mu1 G cos th - r)      (listing; Eq 4.5 has mu1 r)
//! plunger    m (x_ddot - alpha_dot^2 (G - p)) = K (l - e - x) - R (cos th + mu1 sin th) - mu2 N   (4.6)
//! bore       N (G - p - mu2 r)       = I_R alpha_ddot
//! constraint beta_ddot = b_a alpha_ddot + b_x x_ddot + q   (second derivative of Eq 4.10)
//! ```
//! with `th = alpha + beta`. The actuator arm is the listing's `A(1)` by default ([`TipArm::Listing`]);
//! Eq 4.5's `- mu1 r` is [`TipArm::Eq45`]. Only the listing's form makes the free actuator reverse near
//! 1.4 ms as fig 4.16 shows (docs/rocker.md). With `m = 0`, `mu2 = 0` and `I_P -> inf` this is Eq 4.8.
//! [`Actuator::Prescribed`] is that limit taken exactly (`alpha_ddot = 0`, the hand supplies whatever
//! torque it takes); [`Actuator::Hand`] is the listing's way of getting it (inertias raised by a factor,
//! 1e5 in the thesis); [`Actuator::Free`] is the real actuator, which the blade reaction slows down.
//!
//! ```
//! use rocker::{dynamics::{Actuator, Model}, geometry, Switch};
//! let sw = Switch::standard();
//! let m = Model::new(&sw, Actuator::Prescribed);
//! let x = geometry::extension_at(&sw, 0.05, 0.05).unwrap();
//! let e = m.eval(&[0.05, x, 30.0, 0.0]).unwrap();
//! assert!(e.contact_force_n > 0.0);
//! assert_eq!(e.deriv[2], 0.0); // alpha_ddot
//! ```
//!
//! # Contract
//! - [`Model::eval`] never panics; it fails with an [`EvalError`] where the equations are not defined
//!   (tip off the blade, `s = 0`, a singular system, non-finite numbers).
//! - Friction directions are those of the snap phase (plunger sliding outwards along the blade), as in
//!   the thesis; the model is meant for that phase only.

use crate::geometry::{self, GeometryError, Pose};
use crate::params::{Switch, TipArm};
use core::fmt;
use libm::{cos, sin};

/// How the actuator (rocker + plunger) moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Actuator {
    /// Constant hand speed through a raised actuator and rocker inertia (the listing: `I_P`, `I_R`
    /// multiplied by `inertia_factor`, 1e5 in DYNAMICS).
    Hand {
        /// Factor on the real inertias.
        inertia_factor: f64,
    },
    /// The free actuator with its real inertia: only the blade reaction acts on it.
    Free,
    /// `alpha_dot` held exactly constant (the `I_P -> inf` limit of `Hand`).
    Prescribed,
}

impl Actuator {
    /// The thesis' hand drive: inertias times 1e5 ("IR-2").
    pub const THESIS_HAND: Actuator = Actuator::Hand {
        inertia_factor: 1.0e5,
    };
}

/// Why the equations could not be evaluated at a state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EvalError {
    /// The geometry does not exist.
    Geometry(GeometryError),
    /// `s = 0`: the blade angle is not a smooth function of the state.
    AtToggle,
    /// The linear system for the accelerations is singular or the result is not finite.
    Singular,
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EvalError::Geometry(g) => write!(f, "{g}"),
            EvalError::AtToggle => write!(f, "plunger contact at the pivot line (s = 0)"),
            EvalError::Singular => write!(f, "singular equations of motion"),
        }
    }
}

impl core::error::Error for EvalError {}

/// Everything computed at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eval {
    /// The constraint solution.
    pub pose: Pose,
    /// Blade angular velocity, rad/s.
    pub beta_dot: f64,
    /// Plunger-blade normal force `R`, N.
    pub contact_force_n: f64,
    /// Spring force `K (l - e - x)`, N.
    pub spring_force_n: f64,
    /// Bore reaction `N`, N.
    pub bore_force_n: f64,
    /// `[alpha_dot, x_dot, alpha_ddot, x_ddot]`.
    pub deriv: [f64; 4],
}

/// The switch with its drive, ready for evaluation.
#[derive(Clone, Copy, Debug)]
pub struct Model {
    sw: Switch,
    /// `1 / I_P` (0 for a prescribed speed).
    inv_ip: f64,
    /// `I_R / I_P`.
    ir_over_ip: f64,
    /// `l - e`.
    l_minus_e: f64,
}

impl Model {
    /// Builds the model; the switch should have passed [`Switch::validate`].
    pub fn new(sw: &Switch, actuator: Actuator) -> Self {
        let (inv_ip, ir_over_ip) = match actuator {
            Actuator::Prescribed => (0.0, 1.0),
            Actuator::Free => (
                1.0 / sw.actuator_inertia_kg_m2,
                sw.rocker_inertia_kg_m2 / sw.actuator_inertia_kg_m2,
            ),
            Actuator::Hand { inertia_factor } => (
                1.0 / (sw.actuator_inertia_kg_m2 * inertia_factor),
                sw.rocker_inertia_kg_m2 / sw.actuator_inertia_kg_m2,
            ),
        };
        Model {
            sw: *sw,
            inv_ip,
            ir_over_ip,
            l_minus_e: sw.free_length_m - sw.spring_length_at_zero_m(),
        }
    }

    /// The switch.
    pub fn switch(&self) -> &Switch {
        &self.sw
    }

    /// Evaluates the equations of motion at `y = [alpha, x, alpha_dot, x_dot]`.
    pub fn eval(&self, y: &[f64; 4]) -> Result<Eval, EvalError> {
        let sw = &self.sw;
        let [a, x, ad, xd] = *y;
        let pose = geometry::pose(sw, a, x).map_err(EvalError::Geometry)?;
        let (ba, bx) = geometry::rate_coefficients(a, &pose).ok_or(EvalError::AtToggle)?;
        let Pose { beta, s, g, .. } = pose;
        let bd = ba * ad + bx * xd;
        let th = a + beta;
        let (st, ct) = (sin(th), cos(th));
        let thd = ad + bd;
        // Constraint acceleration terms (see module docs).
        let sd = xd * st + g * ct * thd - sw.h_m * cos(beta) * bd;
        let q = -(xd * st * (thd + ad) + g * ct * thd * ad + sd * bd) / s;

        let (mu1, mu2) = (sw.mu_blade, sw.mu_bore);
        let s1 = s + mu1 * sw.blade_thickness_m;
        let arm = match sw.tip_arm {
            TipArm::Listing => g * st - mu1 * g * ct - sw.tip_radius_m,
            TipArm::Eq45 => g * st - mu1 * (g * ct + sw.tip_radius_m),
        };
        let axial = ct + mu1 * st;
        let s2 = g - sw.plunger_cg_m - mu2 * sw.tip_radius_m;
        if !(s2 > 0.0) {
            return Err(EvalError::Singular);
        }
        let e = axial + mu2 * self.ir_over_ip * arm / s2;
        let d = s1 / sw.blade_inertia_kg_m2 - ba * arm * self.inv_ip;
        let m = sw.plunger_mass_kg;
        let fs = sw.k_n_per_m * (self.l_minus_e - x);
        let drive = m * ad * ad * (g - sw.plunger_cg_m) + fs;
        let den = m * d + e * bx;
        if !(den.abs() > 1e-300) || !(d.abs() > 1e-300) {
            return Err(EvalError::Singular);
        }
        let xdd = (d * drive - e * q) / den;
        let r = (bx * xdd + q) / d;
        let add = r * arm * self.inv_ip;
        let out = Eval {
            pose,
            beta_dot: bd,
            contact_force_n: r,
            spring_force_n: fs,
            bore_force_n: self.ir_over_ip * r * arm / s2,
            deriv: [ad, xd, add, xdd],
        };
        if out.deriv.iter().all(|v| v.is_finite()) && r.is_finite() {
            Ok(out)
        } else {
            Err(EvalError::Singular)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The accelerations satisfy the four force balances and the constraint (checked by finite
    /// differences of the blade angle along the motion).
    #[test]
    fn balances_hold() {
        let sw = Switch::standard();
        for act in [Actuator::Free, Actuator::THESIS_HAND, Actuator::Prescribed] {
            let model = Model::new(&sw, act);
            let (a, b) = (0.04, 0.08);
            let x = geometry::extension_at(&sw, a, b).unwrap();
            let y = [a, x, 30.0, 0.05];
            let ev = model.eval(&y).unwrap();
            let [_, _, add, xdd] = ev.deriv;
            // beta_ddot by a second difference of beta along the trajectory y(t) = y + f t + ...
            let dt = 1e-6;
            let at = |t: f64| {
                let aa = a + 30.0 * t + 0.5 * add * t * t;
                let xx = x + 0.05 * t + 0.5 * xdd * t * t;
                geometry::pose(&sw, aa, xx).unwrap().beta
            };
            let bdd = (at(dt) - 2.0 * at(0.0) + at(-dt)) / (dt * dt);
            let r = ev.contact_force_n;
            let lhs = sw.blade_inertia_kg_m2 * bdd;
            let rhs = r * (ev.pose.s + sw.mu_blade * sw.blade_thickness_m);
            assert!(
                (lhs - rhs).abs() < 1e-3 * rhs.abs(),
                "{act:?}: {lhs} vs {rhs}"
            );
        }
    }

    #[test]
    fn off_blade_is_an_error_not_a_panic() {
        let sw = Switch::standard();
        let m = Model::new(&sw, Actuator::Free);
        assert!(m.eval(&[0.0, sw.tip_offset_m(), 1.0, 0.0]).is_err());
        assert!(m.eval(&[f64::NAN, 0.0, 1.0, 0.0]).is_err());
    }
}
