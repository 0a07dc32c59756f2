//! After main-contact impact: the blade rotating on over the main contact, lifting off the pivot,
//! flying under the plunger's load and bouncing on both contacts until it settles.
//!
//! The snap model ([`crate::run`]) stops at impact; this continues from its impact state (blade
//! speed `beta_dot_i`, actuator angle and speed, spring force). The blade is rigid (assumption (iv))
//! and moves in the plane with two degrees of freedom: `y`, the normal displacement of its underside
//! above the pivot (the pivot gap), and `d`, its rotation past `B_MAX` (right end down positive). It
//! touches two unilateral contacts, the pivot at its centre and the main contact `R2` out:
//!
//! ```text
//! M y_ddot  = f_p + f_m - R                      pivot gap      y
//! IB d_ddot = R (s + mu1 b) - f_m R2            main gap       (y - y_0) - R2 d
//! f = k p (1 + lambda p_dot), f >= 0             Hunt-Crossley, penetration p > 0
//! ```
//!
//! `R` is the plunger's normal force on the blade times [`BounceParams::return_force_factor`], from
//! the snap geometry at the current blade angle and lift with the actuator still turning at its
//! impact speed until it reaches its rest angle (the right stop); `s` is where it acts (Eq 4.11). `y_0 = -R/k_p`
//! is the pivot's deflection under that load at impact. Each contact's Hunt-Crossley law is a
//! restitution that falls with the approach speed, as chapter 2's impacts do (2.4.3; the rig model's
//! `e` falls with `w` too); in a flight of constant load it gives eq. 2.17-2.23 (`T_n = 2 u_n M / F`,
//! `Z_n = T_n u_n / 4`). Why the blade leaves the pivot: the main contact stops the right end, the
//! blade's angular momentum carries it on about that contact, and its centre rises (the listing's
//! `IB²/(IB + M R2²)` is that motion's share of `KE_i` in a plastic impact).
//!
//! The integrator is [`crate::dopri`]; contact openings and closings are located on its dense output.
//! Three more states integrate the plunger's work and each contact's dissipation, so that
//! [`EnergyBook`] closes: kinetic + elastic = initial + plunger work - losses.
//!
//! ```
//! use rocker::{bounce, run, Drive, NoTrace, Settings, Start, Switch};
//! let sw = Switch::standard();
//! let r = run(&sw, &Drive::hand(50.0), Start::Rest, &Settings::default(), &mut NoTrace).unwrap();
//! let p = bounce::post_impact(&sw, &r, &bounce::BounceParams::standard(), &mut |_| {}).unwrap();
//! let first = p.pivot_first_bounce_s();
//! assert!(first > 0.5e-3 && first < 2e-3);
//! assert!(p.pivot_bounce_s() >= first);
//! assert!(p.energy.imbalance_j().abs() < 1e-5 * p.energy.initial_j);
//! ```
//!
//! # Contract
//! - [`post_impact`] needs a run that ended in [`crate::Outcome::Impact`] on a validated switch;
//!   otherwise a [`BounceError`]. It never panics and never allocates.
//! - Intervals are time-ordered, inside `[0, window]`, each `open < close`; times, gaps and energies
//!   are finite and non-negative (the energy book's imbalance aside).
//! - A blade that leaves the plunger's reach ends the motion with [`BounceError::Thrown`]; the
//!   integrator stalling anywhere else is [`BounceError::Solver`], which the property tests find
//!   nowhere in the switch file's ranges.

mod params;
mod track;

pub use params::{BounceParams, CALIBRATION_HAND_SPEED};

use crate::geometry;
use crate::params::Switch;
use crate::simulate::{Outcome, RunResult};
use core::fmt;
use libm::{cos, sin};

/// Most intervals kept per contact (their total counts them all).
pub const MAX_INTERVALS: usize = 48;

/// Largest integration step, s: a few points per main-contact impact (about 50 µs).
const H_MAX: f64 = 10e-6;

/// One open interval of a contact, s after main impact.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Interval {
    /// Separation.
    pub open_s: f64,
    /// Re-closure (the window's end if still open then).
    pub close_s: f64,
    /// Largest gap during the interval, m.
    pub peak_gap_m: f64,
}

impl Interval {
    /// Duration, s.
    pub fn duration_s(&self) -> f64 {
        self.close_s - self.open_s
    }
}

/// The open intervals of one contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intervals {
    items: [Interval; MAX_INTERVALS],
    len: usize,
    total_s: f64,
    count: usize,
}

impl Default for Intervals {
    fn default() -> Self {
        Intervals {
            items: [Interval::default(); MAX_INTERVALS],
            len: 0,
            total_s: 0.0,
            count: 0,
        }
    }
}

impl Intervals {
    /// The kept intervals, in time order.
    pub fn as_slice(&self) -> &[Interval] {
        &self.items[..self.len]
    }

    /// Sum of all open intervals (`T = sum (t_2n+1 - t_2n)`, 2.4.5), s.
    pub fn total_s(&self) -> f64 {
        self.total_s
    }

    /// How many intervals there were (kept or not).
    pub fn count(&self) -> usize {
        self.count
    }

    fn push(&mut self, iv: Interval) {
        self.total_s += iv.duration_s();
        self.count += 1;
        if let Some(slot) = self.items.get_mut(self.len) {
            *slot = iv;
            self.len += 1;
        }
    }
}

/// Where the energy of the blade went, J.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyBook {
    /// Blade kinetic energy at impact plus the pivot's elastic energy under the preload.
    pub initial_j: f64,
    /// Work of the plunger's load on the blade (negative while it holds the blade down).
    pub plunger_work_j: f64,
    /// Dissipated in the pivot contact's impacts.
    pub pivot_loss_j: f64,
    /// Dissipated in the main contact's impacts.
    pub main_loss_j: f64,
    /// Kinetic plus elastic energy at the window's end.
    pub final_j: f64,
}

impl EnergyBook {
    /// `final - (initial + work - losses)`: zero up to the integrator's error.
    pub fn imbalance_j(&self) -> f64 {
        self.final_j - (self.initial_j + self.plunger_work_j - self.pivot_loss_j - self.main_loss_j)
    }
}

/// The post-impact motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PostImpact {
    /// Pivot open intervals.
    pub pivot: Intervals,
    /// Main-contact open intervals after its first touch.
    pub main: Intervals,
    /// When the blade first left the pivot, s after main impact.
    pub pivot_separation_s: Option<f64>,
    /// Largest pivot gap, m.
    pub pivot_lift_m: f64,
    /// Largest main-contact gap, m.
    pub main_lift_m: f64,
    /// Energy bookkeeping over the window.
    pub energy: EnergyBook,
    /// Accepted integration steps.
    pub steps: u32,
}

impl PostImpact {
    /// Mechanical pivot bounce `T_m(P)`: the total time the pivot is open, s.
    pub fn pivot_bounce_s(&self) -> f64 {
        self.pivot.total_s()
    }

    /// The first pivot bounce (fig 3.8's C-D), s; 0 without one.
    pub fn pivot_first_bounce_s(&self) -> f64 {
        self.pivot
            .as_slice()
            .first()
            .map_or(0.0, Interval::duration_s)
    }

    /// The subsequent pivot bounces `T'_m` (all but the first), s.
    pub fn pivot_subsequent_bounce_s(&self) -> f64 {
        (self.pivot_bounce_s() - self.pivot_first_bounce_s()).max(0.0)
    }

    /// Main-contact bounce: total open time after its first touch, s.
    pub fn main_bounce_s(&self) -> f64 {
        self.main.total_s()
    }
}

/// One point of the post-impact motion.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BounceSample {
    /// Time after main impact, s.
    pub t_s: f64,
    /// Pivot gap (negative: the pivot's support deflected), m.
    pub pivot_gap_m: f64,
    /// Main-contact gap (negative: the contact compressed), m.
    pub main_gap_m: f64,
    /// Rise of the blade's left end (the opened contact X) since impact, m.
    pub x_end_m: f64,
    /// Blade angle, rad.
    pub beta_rad: f64,
    /// Pivot contact force, N.
    pub pivot_force_n: f64,
    /// Main-contact force, N.
    pub main_force_n: f64,
    /// Plunger load on the blade, N.
    pub plunger_force_n: f64,
}

/// Why the post-impact motion could not be computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BounceError {
    /// The run did not end in an impact.
    NoImpact(Outcome),
    /// A parameter is not finite or outside its sense (the field's name).
    Params(&'static str),
    /// The plunger geometry does not exist at the impact state.
    Geometry,
    /// The blade was thrown out of the plunger's reach this long after impact, s: the plunger's
    /// spring ran out of travel, nothing held the blade, and it rotated on until the plunger's
    /// geometry no longer met it. A hard operation of a stiff, short-armed design does this; the
    /// real blade is then caught by the housing, which the model does not describe.
    Thrown {
        /// When the blade left the plunger's reach, s after main impact.
        t_s: f64,
    },
    /// The integrator's step size underflowed.
    Solver,
}

impl fmt::Display for BounceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BounceError::NoImpact(o) => write!(f, "the run ended in {o}, not an impact"),
            BounceError::Params(p) => write!(f, "bounce parameter {p} is not valid"),
            BounceError::Geometry => write!(f, "no plunger geometry at the impact state"),
            BounceError::Thrown { t_s } => write!(
                f,
                "the blade was thrown out of the plunger's reach {:.3} ms after impact",
                t_s * 1e3
            ),
            BounceError::Solver => write!(f, "the integrator stalled after impact"),
        }
    }
}

impl core::error::Error for BounceError {}

/// The blade after impact with its loads: evaluates the equations of motion.
struct Blade {
    sw: Switch,
    p: BounceParams,
    alpha_i: f64,
    alpha_dot: f64,
    alpha_stop: f64,
    /// Pivot deflection at impact (negative), m.
    y0: f64,
}

/// Loads and gaps at one state.
#[derive(Clone, Copy)]
struct Loads {
    load_n: f64,
    arm_m: f64,
    pivot_gap: f64,
    main_gap: f64,
    f_pivot: f64,
    f_main: f64,
}

fn hunt_crossley(k: f64, lambda: f64, gap: f64, gap_dot: f64) -> f64 {
    if gap >= 0.0 {
        return 0.0;
    }
    (k * -gap * (1.0 - lambda * gap_dot)).max(0.0)
}

impl Blade {
    /// Plunger normal load on the blade and its arm `s + mu1 b` at time `t`, rotation `d` and lift
    /// `y`. The lift moves the blade's underside towards the rocker pivot along its normal, so the
    /// tip's contact condition (Eq 4.10's `h cos beta - G cos(alpha + beta) = r + b`) gains `y`: the
    /// plunger is pushed back by `y / cos(alpha + beta)` along its axis and its contact point moves
    /// by `-y tan(alpha + beta)` along the blade.
    fn plunger(&self, t: f64, d: f64, y: f64) -> Result<(f64, f64), BounceError> {
        let sw = &self.sw;
        let alpha = (self.alpha_i + self.alpha_dot * t).min(self.alpha_stop);
        let beta = sw.bmax_rad + d;
        let th = alpha + beta;
        let lifted = y - self.y0;
        let x = geometry::extension_at(sw, alpha, beta).map_err(|_| BounceError::Geometry)?
            - lifted / cos(th);
        let r = sw.spring_force_n(x).max(0.0) / (cos(th) + sw.mu_blade * sin(th));
        let s = geometry::eq_4_11(sw, alpha, beta) - lifted * sin(th) / cos(th);
        let load = r * self.p.return_force_factor;
        if !(load.is_finite() && s.is_finite()) {
            return Err(BounceError::Geometry);
        }
        Ok((load, s + sw.mu_blade * sw.blade_thickness_m))
    }

    fn loads(&self, t: f64, z: &[f64; 7]) -> Result<Loads, BounceError> {
        let [y, d, yd, dd, ..] = *z;
        let r2 = self.sw.contact_arm_m;
        let (load_n, arm_m) = self.plunger(t, d, y)?;
        let main_gap = (y - self.y0) - r2 * d;
        let p = &self.p;
        Ok(Loads {
            load_n,
            arm_m,
            pivot_gap: y,
            main_gap,
            f_pivot: hunt_crossley(p.pivot_stiffness_n_per_m, p.pivot_damping_s_per_m, y, yd),
            f_main: hunt_crossley(
                p.main_stiffness_n_per_m,
                p.main_damping_s_per_m,
                main_gap,
                yd - r2 * dd,
            ),
        })
    }

    /// `[y_dot, d_dot, y_ddot, d_ddot, plunger power, pivot loss rate, main loss rate]`.
    fn deriv(&self, t: f64, z: &[f64; 7]) -> Result<[f64; 7], BounceError> {
        let [_, _, yd, dd, ..] = *z;
        let l = self.loads(t, z)?;
        let (m, ib, r2) = (
            self.p.blade_mass_kg,
            self.sw.blade_inertia_kg_m2,
            self.sw.contact_arm_m,
        );
        let ydd = (l.f_pivot + l.f_main - l.load_n) / m;
        let ddd = (l.load_n * l.arm_m - l.f_main * r2) / ib;
        let power = l.load_n * (l.arm_m * dd - yd);
        // A contact force below the elastic one k p (the Hunt-Crossley term, or the force held at
        // zero) takes (k p - f) p_dot out of the motion.
        let loss = |k: f64, gap: f64, gap_dot: f64, f: f64| {
            if gap < 0.0 {
                (k * -gap - f) * gap_dot
            } else {
                0.0
            }
        };
        let p = &self.p;
        Ok([
            yd,
            dd,
            ydd,
            ddd,
            power,
            loss(p.pivot_stiffness_n_per_m, l.pivot_gap, yd, l.f_pivot),
            loss(p.main_stiffness_n_per_m, l.main_gap, yd - r2 * dd, l.f_main),
        ])
    }

    /// Kinetic plus elastic energy at a state.
    fn energy(&self, z: &[f64; 7]) -> f64 {
        let [y, d, yd, dd, ..] = *z;
        let pen = |g: f64| if g < 0.0 { g * g } else { 0.0 };
        let main_gap = (y - self.y0) - self.sw.contact_arm_m * d;
        0.5 * self.p.blade_mass_kg * yd * yd
            + 0.5 * self.sw.blade_inertia_kg_m2 * dd * dd
            + 0.5 * self.p.pivot_stiffness_n_per_m * pen(y)
            + 0.5 * self.p.main_stiffness_n_per_m * pen(main_gap)
    }

    fn sample(&self, t: f64, z: &[f64; 7]) -> BounceSample {
        let [y, d, ..] = *z;
        let mut s = BounceSample {
            t_s: t,
            pivot_gap_m: y,
            main_gap_m: (y - self.y0) - self.sw.contact_arm_m * d,
            x_end_m: (y - self.y0) + self.sw.contact_arm_m * d,
            beta_rad: self.sw.bmax_rad + d,
            ..BounceSample::default()
        };
        if let Ok(l) = self.loads(t, z) {
            s.pivot_force_n = l.f_pivot;
            s.main_force_n = l.f_main;
            s.plunger_force_n = l.load_n;
        }
        s
    }
}

/// Follows the blade from the impact of `impact` (a run of `sw`) for the window of `p`; `observe`
/// sees a sample every 5 µs.
pub fn post_impact(
    sw: &Switch,
    impact: &RunResult,
    p: &BounceParams,
    observe: &mut dyn FnMut(&BounceSample),
) -> Result<PostImpact, BounceError> {
    if impact.outcome != Outcome::Impact {
        return Err(BounceError::NoImpact(impact.outcome));
    }
    p.check().map_err(BounceError::Params)?;
    let e = &impact.end;
    let mut blade = Blade {
        sw: *sw,
        p: *p,
        alpha_i: e.alpha_rad,
        alpha_dot: e.alpha_dot_rad_s.max(0.0),
        alpha_stop: sw.static_angle_rad.max(e.alpha_rad),
        y0: 0.0,
    };
    let (load0, _) = blade.plunger(0.0, 0.0, 0.0)?;
    blade.y0 = -load0 / p.pivot_stiffness_n_per_m;
    let z0 = [blade.y0, 0.0, 0.0, e.beta_dot_rad_s, 0.0, 0.0, 0.0];
    track::integrate(&blade, z0, observe)
}
