//! Arm mechanics: lift, fall, impact, restitution, bounce flight and the vibrating support.
//!
//! **Fall** (closed form). Between the stop and the fixed contact the arm (inertia `M_a` referred to
//! the contact) is driven by the spring and gravity, `F + k x` at height `x` (F = static force at
//! rest), against the plunger drag `f`: `M_a x'' = -(F - f) - k x`. That is simple harmonic motion
//! about `x = -(F - f)/k`, so with `delta = (F - f)/k`, `y0 = h' + delta`, `omega = sqrt(k/M_a)`:
//! impact after `acos(delta / y0) / omega` at `u = omega sqrt(y0^2 - delta^2)`, i.e.
//! `u^2 = (2/M_a)((F - f) h' + k h'^2 / 2)`. Higher stop, faster impact, nearly linearly (fig 5.3);
//! more spring force, faster impact (Table 5.1 film 1).
//!
//! **Impact.** Each impact with approach velocity `w` keeps the contacts closed for
//! `t_i = t_0 (w / w_0)^-q (1 + g R)` (support compliance, Hertz exponent) and returns them apart at
//! `v = sqrt((e w)^2 - v_a^2)` with the restitution
//! `e = min(e_max, e_0 (w / w_0)^-p (F / F_0)^s) * S * (1 + noise)`
//! (`S` from the surface state; `e_max` is `first_restitution_max` for the first impact, on a
//! support at rest, and the lower `restitution_max` for the later ones). `v_a` is the adhesion of the
//! cold-welded spots: they cover the Holm load-bearing area `F / (xi H)`, so the work to part them
//! grows with the static force, `v_a(F) = v_a,ref sqrt(F / F_ref)`. With an arc the bounce
//! flight feels the arc's repulsion, and the second impact, onto the pool the first melting arc
//! left, loses a share of its rebound to the molten layer and the work to tear the weld it leaves:
//! `v = sqrt(((1 - eta_0 g) e w)^2 - v_a^2 - 2 W_0 g / M_b)`, `g = I / I_m - I_m / I` above the
//! melting current `I_m` (the pool's depth under a disc heat source at its steady state).
//!
//! **Bounce flight.** Free flight under the return force: the tip (mass `M_b`) decelerates at
//! `(F - F_arc) / M_b`. The fixed contact's support is a damped oscillator (frequency `f_s`, decay
//! `sigma`) that each rebound kicks downward by `mu (1 + e) w`. The next impact is the first time the
//! tip's parabola meets the vibrating support, found by a coarse scan and bisection. The first bounce
//! starts with the support at rest and stays consistent; the later, micrometre-high bounces meet a
//! support whose phase depends sensitively on the earlier flight times, so they come out small,
//! irregular and random (the Erk and Finke observation of 2.4.3).
//!
//! ```
//! use hal_sim::mechanics::fall;
//! use hal_sim::params::ArmParams;
//! let arm = ArmParams::default();
//! let lo = fall(&arm, 2.0e-3 * 1.204, 1.4);
//! let hi = fall(&arm, 3.5e-3 * 1.204, 1.4);
//! assert!(hi.impact_velocity_m_s > lo.impact_velocity_m_s);
//! assert!((lo.impact_velocity_m_s - 0.306).abs() < 0.05);
//! ```
//!
//! # Contract
//! - Pure functions; the bounce simulation is bounded (`max_impacts`, bounded scan) and allocates
//!   only its output vector.
//! - A stalled fall (drag above the driving force at a tiny gap) still arrives, at a creep velocity of
//!   5 mm/s, so every release ends in a make.

use serde::{Deserialize, Serialize};

use crate::params::{ArmParams, ImpactParams};

mod flight;
use flight::Flight;

/// Result of a fall from the stop.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fall {
    /// Time from the start of motion to the first touch, s.
    pub duration_s: f64,
    /// Velocity at the first touch, m/s.
    pub impact_velocity_m_s: f64,
}

/// Slowest impact a stalled arm is given, m/s.
pub const CREEP_VELOCITY_M_S: f64 = 0.005;

/// Fall from height `gap_m` (actual gap h') at static force `force_n`.
pub fn fall(arm: &ArmParams, gap_m: f64, force_n: f64) -> Fall {
    let m = arm.fall_mass_kg.max(1e-6);
    let k = arm.spring_rate_n_per_m.max(1e-6);
    let h = gap_m.max(0.0);
    if h <= 0.0 {
        return Fall {
            duration_s: 0.0,
            impact_velocity_m_s: 0.0,
        };
    }
    let omega = (k / m).sqrt();
    let delta = (force_n - arm.plunger_drag_n) / k;
    let y0 = h + delta;
    if y0 > delta.abs() {
        let c = (delta / y0).clamp(-1.0, 1.0);
        let u = omega * (y0 * y0 - delta * delta).max(0.0).sqrt();
        if u >= CREEP_VELOCITY_M_S {
            return Fall {
                duration_s: c.acos() / omega,
                impact_velocity_m_s: u,
            };
        }
    }
    // Stalled or creeping: the arm works its way down.
    Fall {
        duration_s: (0.5 * core::f64::consts::PI / omega) + h / CREEP_VELOCITY_M_S,
        impact_velocity_m_s: CREEP_VELOCITY_M_S,
    }
}

/// Restitution of an impact at approach velocity `w` under static force `force_n` (before the
/// surface factor and noise).
pub fn restitution(p: &ImpactParams, w: f64, force_n: f64) -> f64 {
    plastic_restitution(p, w, force_n).min(p.restitution_max)
}

/// The elastic-plastic restitution law without the cap `restitution_max`.
pub fn plastic_restitution(p: &ImpactParams, w: f64, force_n: f64) -> f64 {
    plastic_restitution_at(p, w, force_factor(p, force_n))
}

/// The force term `(F / F_0)^s` of the restitution law (the same for every impact of a make).
fn force_factor(p: &ImpactParams, force_n: f64) -> f64 {
    let f = (force_n / p.restitution_ref_force_n.max(1e-6)).max(1e-3);
    f.powf(p.restitution_force_exponent)
}

/// [`plastic_restitution`] given its force term [`force_factor`].
fn plastic_restitution_at(p: &ImpactParams, w: f64, force_factor: f64) -> f64 {
    let w = w.max(1e-6);
    p.restitution_ref
        * (w / p.restitution_ref_velocity_m_s).powf(-p.restitution_exponent)
        * force_factor
}

/// Adhesion velocity at static force `force_n`: the cold-welded junctions cover the Holm
/// load-bearing area, proportional to the force, so `v_a^2 ~ F`.
pub fn adhesion_velocity(p: &ImpactParams, force_n: f64) -> f64 {
    let f = (force_n / p.adhesion_ref_force_n.max(1e-6)).max(0.0);
    p.adhesion_velocity_m_s * f.sqrt()
}

/// Closed duration of an impact at approach velocity `w` on a smooth surface, s.
pub fn impact_duration(p: &ImpactParams, w: f64) -> f64 {
    let w = w.max(1e-6);
    let f = (w / p.restitution_ref_velocity_m_s)
        .powf(-p.impact_duration_exponent)
        .min(3.0);
    p.impact_duration_ref_s * f
}

/// Damped oscillation of the fixed-contact support, referenced to `t_ref` (s since first touch).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Support {
    /// Reference time, s.
    pub t_ref: f64,
    /// Displacement at `t_ref`, m (up = towards the moving contact).
    pub y0: f64,
    /// Velocity at `t_ref`, m/s.
    pub v0: f64,
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// Decay rate, 1/s.
    pub sigma: f64,
}

impl Support {
    /// Offset of `t` from the reference time (0 before it), s.
    #[inline]
    pub fn offset(&self, t: f64) -> f64 {
        (t - self.t_ref).max(0.0)
    }

    /// Displacement and velocity at `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        self.at_offset(self.offset(t))
    }

    /// Displacement and velocity `s >= 0` after the reference time.
    pub fn at_offset(&self, s: f64) -> (f64, f64) {
        let d = (-self.sigma * s).exp();
        let (sn, cs) = (self.omega * s).sin_cos();
        let b = self.sine_coefficient();
        let y = d * (self.y0 * cs + b * sn);
        let v = -self.sigma * y + d * (-self.y0 * self.omega * sn + b * self.omega * cs);
        (y, v)
    }

    /// `b` of `y = exp(-sigma s) (y0 cos(omega s) + b sin(omega s))`, m.
    #[inline]
    fn sine_coefficient(&self) -> f64 {
        (self.v0 + self.sigma * self.y0) / self.omega
    }

    /// Amplitude at the reference time, `sqrt(y0^2 + b^2)`, m: no later displacement exceeds it.
    pub fn amplitude(&self) -> f64 {
        self.y0.hypot(self.sine_coefficient())
    }

    /// Re-reference at `t`, where the displacement and velocity are `(y, v)` (as [`Support::at`]
    /// gives them), and add a velocity kick `dv`.
    pub fn kick(&mut self, t: f64, (y, v): (f64, f64), dv: f64) {
        self.t_ref = t;
        self.y0 = y;
        self.v0 = v + dv;
    }
}

/// What the arc does to a bounce that starts at a given separation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ArcDrive {
    /// Magnitude of the arc current at separation, A (0: no arc).
    pub current_a: f64,
}

/// Inputs of one bounce computation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BounceInput {
    /// First impact velocity, m/s.
    pub impact_velocity_m_s: f64,
    /// Static (return) force, N.
    pub force_n: f64,
    /// Surface restitution factor (hardening, roughness, heat).
    pub restitution_factor: f64,
    /// Surface restitution factor of the later impacts, which land on the spot the first impact has
    /// already flattened (hardening and heat only).
    pub later_restitution_factor: f64,
    /// Surface impact-duration factor (roughness).
    pub impact_duration_factor: f64,
    /// Arc force per ampere, N/A.
    pub arc_force_n_per_a: f64,
    /// Work to tear the weld a molten pool leaves, per unit of the pool's depth factor
    /// `I / I_m - I_m / I`, J.
    pub molten_loss_j: f64,
    /// Arc current below which the arc root does not melt the contact surface, A.
    pub melt_current_a: f64,
    /// Share of the rebound an impact onto a molten pool absorbs per unit of its depth factor.
    pub molten_absorption: f64,
}

/// Random numbers drawn once per make (kept so a recomputation is identical).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BounceDraws {
    /// Standard-normal draws for the restitution scatter of each impact.
    pub restitution: [f64; 24],
    /// Standard-normal draw for the support frequency.
    pub support_frequency: f64,
}

/// One open (bounce) interval, times in s since the first touch.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bounce {
    /// Separation instant.
    pub open_s: f64,
    /// Re-closure instant.
    pub close_s: f64,
    /// Relative separation velocity, m/s (sets the gap profile `v t (1 - t / T)`).
    pub separation_velocity_m_s: f64,
    /// Relative approach velocity at the re-closure, m/s.
    pub closing_velocity_m_s: f64,
    /// Arc current at separation (0 if none), A.
    pub arc_current_a: f64,
}

impl Bounce {
    /// Duration, s.
    pub fn duration_s(&self) -> f64 {
        self.close_s - self.open_s
    }
    /// Gap at time `t` (s since first touch), m: `v tau (1 - tau / T)`, zero outside the interval.
    pub fn gap_m(&self, t: f64) -> f64 {
        let tau = t - self.open_s;
        let big_t = self.duration_s();
        if tau <= 0.0 || tau >= big_t || big_t <= 0.0 {
            return 0.0;
        }
        self.separation_velocity_m_s * tau * (1.0 - tau / big_t)
    }
}

/// The computed bounce train.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BounceTrain {
    /// Open intervals in order.
    pub bounces: Vec<Bounce>,
    /// Last closure, s since first touch (end of the final impact's start).
    pub final_close_s: f64,
    /// Number of impacts (bounces + 1).
    pub impacts: usize,
}

/// Compute the bounce train after the first touch. `arc(t)` tells whether an arc burns when the
/// contacts part at `t` (s since first touch) and with what current; it is called once for each
/// bounce in order, at its `open_s` (and at most once more, for a parting that is not kept).
pub fn bounce_train(
    p: &ImpactParams,
    inp: &BounceInput,
    draws: &BounceDraws,
    mut arc: impl FnMut(f64) -> ArcDrive,
) -> BounceTrain {
    let mut out = BounceTrain {
        bounces: Vec::with_capacity(8),
        final_close_s: 0.0,
        impacts: 1,
    };
    let m_b = p.tip_mass_kg.max(1e-6);
    let f_ret = inp.force_n.max(0.01);
    let mut support = Support::at_rest(p, draws);
    let mut t = 0.0; // current impact onset
    let mut w = inp.impact_velocity_m_s.max(1e-6);
    let mut pool = 0.0; // the depth factor of the pool the next impact lands on (0: none)
    let mut melted = false;
    let va = adhesion_velocity(p, inp.force_n);
    let max_imp = p.max_impacts.min(draws.restitution.len()).max(1);
    let force_factor = force_factor(p, inp.force_n);
    for k in 0..max_imp {
        let e = impact_restitution(p, inp, draws, k, (w, force_factor));
        let (absorbed, weld_loss) = pool_losses(inp, pool, m_b);
        let v_rel = separation_velocity(e * absorbed * w, va, weld_loss);
        if v_rel <= 0.0 {
            out.final_close_s = t;
            break;
        }
        // The closed duration only matters for an impact the contacts part from.
        let t_sep = t + closed_duration(p, inp, draws, k, w);
        let drive = arc(t_sep);
        let f_arc = (inp.arc_force_n_per_a * drive.current_a).min(0.8 * f_ret);
        let a = (f_ret - f_arc) / m_b;
        let kick = -p.support_mass_ratio * (1.0 + e) * w;
        let (v_abs, flight) = rebound(&mut support, k == 0, t_sep, v_rel, a, kick);
        if flight < p.min_interval_s {
            out.final_close_s = t;
            break;
        }
        let t_close = t_sep + flight;
        let (_, vs_close) = support.at(t_close);
        let w_next = (vs_close - (v_abs - a * flight)).max(1e-6);
        out.bounces.push(Bounce {
            open_s: t_sep,
            close_s: t_close,
            separation_velocity_m_s: v_rel,
            closing_velocity_m_s: w_next,
            arc_current_a: drive.current_a,
        });
        pool = first_pool(inp, drive.current_a, &mut melted);
        out.impacts += 1;
        out.final_close_s = t_close;
        t = t_close;
        w = w_next;
    }
    out
}

impl Support {
    /// The fixed contact's support before the first impact: at rest, at its drawn frequency.
    fn at_rest(p: &ImpactParams, draws: &BounceDraws) -> Support {
        let omega = core::f64::consts::TAU
            * p.support_frequency_hz.max(1.0)
            * (1.0 + p.support_frequency_jitter * draws.support_frequency).max(0.5);
        Support {
            t_ref: 0.0,
            y0: 0.0,
            v0: 0.0,
            omega,
            sigma: p.support_decay_per_s.max(0.0),
        }
    }
}

/// Relative separation velocity after an impact that returns `ew` (restitution times approach
/// velocity), less the adhesion `va` and the molten-bridge loss: `sqrt((e w)^2 - v_a^2 - loss)`, or 0
/// when the contacts stay closed.
#[inline]
fn separation_velocity(ew: f64, va: f64, weld_loss: f64) -> f64 {
    let v2 = ew * ew - va * va - weld_loss;
    if v2 > 0.0 {
        v2.sqrt()
    } else {
        0.0
    }
}

/// One rebound from the parting at `t_sep`: the support is kicked by `kick` there and the tip flies
/// at relative speed `v_rel` under deceleration `a` until it meets the support again. Returns the
/// tip's absolute separation velocity and the flight time, s.
#[inline]
fn rebound(
    support: &mut Support,
    first: bool,
    t_sep: f64,
    v_rel: f64,
    a: f64,
    kick: f64,
) -> (f64, f64) {
    // The first rebound finds the support at rest (`Support::at` gives zeros there, up to the
    // sign of a zero, which no later sum sees: each adds a nonzero term).
    let (ys, vs) = if first { (0.0, 0.0) } else { support.at(t_sep) };
    let v_abs = vs + v_rel;
    support.kick(t_sep, (ys, vs), kick);
    let t_ball = 2.0 * v_rel / a;
    let period = core::f64::consts::TAU / support.omega;
    let flight = Flight {
        support: *support,
        ys,
        v_abs,
        a,
    }
    .time(t_ball, period);
    (v_abs, flight)
}

/// The depth factor `I / I_m - I_m / I` of the pool an arc of `current_a` (its magnitude, A) melts
/// above the melting current `melt_current_a` (0 at or below it): an arc above `I_m` melts a pool
/// whose depth under the root is `(a / 2)(I / I_m - I_m / I)` (the on-axis steady temperature of a
/// uniform disc source on a half-space). The one formula of the pool, for the bounce train and for
/// `current_law`.
pub fn pool_depth_factor(current_a: f64, melt_current_a: f64) -> f64 {
    let i_m = melt_current_a;
    if i_m.is_nan() || i_m <= 0.0 || current_a <= i_m {
        return 0.0;
    }
    current_a / i_m - i_m / current_a
}

/// The depth factor of the pool the first melting arc of the make leaves for the next impact (0
/// without one; `melted` records it: the later arcs burn on the torn, solidifying spot).
#[inline]
fn first_pool(inp: &BounceInput, current_a: f64, melted: &mut bool) -> f64 {
    if *melted {
        return 0.0;
    }
    let g = pool_depth_factor(current_a, inp.melt_current_a);
    *melted = g > 0.0;
    g
}

/// What an impact onto a pool of depth factor `g` loses: the factor on its restitution (the molten
/// and softened layer absorbs a share `eta_0 g` of the rebound, at most 90 %) and the work to tear the
/// weld it leaves, in velocity squared (`2 W_0 g / M_b`).
#[inline]
fn pool_losses(inp: &BounceInput, g: f64, m_b: f64) -> (f64, f64) {
    if g <= 0.0 {
        return (1.0, 0.0);
    }
    let absorbed = 1.0 - (inp.molten_absorption * g).min(0.9);
    (absorbed, 2.0 * inp.molten_loss_j * g / m_b)
}

/// How long impact `k` (0: the first) at approach velocity `w` keeps the contacts closed, s.
fn closed_duration(
    p: &ImpactParams,
    inp: &BounceInput,
    draws: &BounceDraws,
    k: usize,
    w: f64,
) -> f64 {
    let scatter_i = (1.0 + p.impact_duration_scatter * draws.restitution[(k + 12) % 24]).max(0.5);
    let rough = if k == 0 {
        inp.impact_duration_factor.max(0.1)
    } else {
        1.0
    };
    impact_duration(p, w) * rough * scatter_i
}

/// Restitution of impact `k` (0: the first, with its own elastic limit and surface factor) at
/// approach velocity `w`, with its scatter (`force_factor`: [`force_factor`] of the static force).
fn impact_restitution(
    p: &ImpactParams,
    inp: &BounceInput,
    draws: &BounceDraws,
    k: usize,
    (w, force_factor): (f64, f64),
) -> f64 {
    let scatter = if k == 0 {
        p.first_impact_scatter
    } else {
        p.later_impact_scatter
    };
    let plastic = plastic_restitution_at(p, w, force_factor);
    (if k == 0 {
        plastic.min(p.first_restitution_max)
    } else {
        plastic.min(p.restitution_max)
    } * if k == 0 {
        inp.restitution_factor
    } else {
        inp.later_restitution_factor
    } * (1.0 + scatter * draws.restitution[k]))
        .clamp(0.0, 0.98)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ModelParams;

    fn input(u: f64, f: f64) -> BounceInput {
        BounceInput {
            impact_velocity_m_s: u,
            force_n: f,
            restitution_factor: 1.0,
            later_restitution_factor: 1.0,
            impact_duration_factor: 1.0,
            arc_force_n_per_a: 0.0,
            molten_loss_j: 0.0,
            melt_current_a: 1.0e9,
            molten_absorption: 0.0,
        }
    }
    const DRAWS: BounceDraws = BounceDraws {
        restitution: [0.0; 24],
        support_frequency: 0.0,
    };

    #[test]
    fn fall_energy_balance() {
        let arm = ArmParams::default();
        let h = 3.0e-3;
        let f = fall(&arm, h, 2.7);
        let e = 0.5 * arm.fall_mass_kg * f.impact_velocity_m_s.powi(2);
        let w = (2.7 - arm.plunger_drag_n) * h + 0.5 * arm.spring_rate_n_per_m * h * h;
        assert!((e - w).abs() < 1e-9);
        assert!(f.duration_s > 0.005 && f.duration_s < 0.05);
    }

    #[test]
    fn stalled_fall_still_arrives() {
        let arm = ArmParams {
            plunger_drag_n: 3.0,
            ..ArmParams::default()
        };
        let f = fall(&arm, 0.1e-3, 1.0);
        assert!(f.impact_velocity_m_s > 0.0 && f.duration_s.is_finite());
    }

    #[test]
    fn first_bounce_is_ballistic() {
        let p = ModelParams::default().rivet.impact;
        let b = bounce_train(&p, &input(0.3, 1.4), &DRAWS, |_| ArcDrive::default());
        let first = b.bounces[0];
        let a = 1.4 / p.tip_mass_kg;
        let t_ball = 2.0 * first.separation_velocity_m_s / a;
        assert!((first.duration_s() - t_ball).abs() / t_ball < 0.02);
        assert!(b.bounces.iter().all(|x| x.close_s > x.open_s));
    }

    #[test]
    fn restitution_falls_with_velocity() {
        let p = ModelParams::default().rivet.impact;
        assert!(restitution(&p, 0.2, 1.4) > restitution(&p, 0.5, 1.4));
        assert!(restitution(&p, 1e-4, 1.4) <= p.restitution_max);
    }

    #[test]
    fn adhesion_work_is_proportional_to_the_force() {
        let p = ModelParams::default().rivet.impact;
        let lo = adhesion_velocity(&p, 1.35);
        let hi = adhesion_velocity(&p, 2.7);
        assert!((hi - p.adhesion_velocity_m_s).abs() < 1e-12);
        assert!(((hi / lo).powi(2) - 2.0).abs() < 1e-9);
        assert_eq!(adhesion_velocity(&p, -1.0), 0.0);
    }

    #[test]
    fn first_impact_has_its_own_elastic_limit() {
        let p = ModelParams::default().rivet.impact;
        assert!(p.first_restitution_max > p.restitution_max);
        // Slow enough that the plastic law exceeds both caps.
        let w = 0.06;
        assert!(plastic_restitution(&p, w, 1.4) > p.first_restitution_max);
        let b = bounce_train(&p, &input(w, 1.4), &DRAWS, |_| ArcDrive::default());
        let v1 = b.bounces[0].separation_velocity_m_s;
        let va = adhesion_velocity(&p, 1.4);
        let want = ((p.first_restitution_max * w).powi(2) - va * va).sqrt();
        assert!((v1 - want).abs() < 1e-9, "{v1} vs {want}");
    }

    #[test]
    fn arc_force_lengthens_first_bounce() {
        let p = ModelParams::default().rivet.impact;
        let mut inp = input(0.3, 2.7);
        let m = bounce_train(&p, &inp, &DRAWS, |_| ArcDrive::default());
        inp.arc_force_n_per_a = 0.004;
        let e = bounce_train(&p, &inp, &DRAWS, |_| ArcDrive { current_a: 12.0 });
        assert!(e.bounces[0].duration_s() > m.bounces[0].duration_s());
    }
}
