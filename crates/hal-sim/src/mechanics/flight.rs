//! The bounce flight search: the first time the tip's parabola meets the vibrating support.
//!
//! The tip leaves the support at its reference time `t_ref` (the kick of the rebound) at height
//! `ys` with upward speed `v_abs` and decelerates at `a`: `z(tau) = ys + v_abs tau - a tau^2 / 2`.
//! The support is at `y(tau)` ([`Support::at`]). The flight is found by a coarse scan of
//! `gap(tau) = z - y` for the first point with `gap <= 0`, then 30 bisections of the last open
//! point and that one (the first closed instant found); without a closed scan point it is the
//! ballistic time.
//!
//! Only the sign of each `gap` is used, and that sign is `z > y` as computed (a difference of two
//! doubles is zero only when they are equal). Most signs are settled without `Support::at`'s `exp`
//! and `sin_cos`, from a bound on the computed `y`; a point whose `z` the bound does not separate
//! from `y` is evaluated exactly, so the flight is bit for bit the one of evaluating every point:
//! - scan: `|y| <= A = sqrt(y0^2 + b^2)`, the oscillation's amplitude at the reference time
//!   (it only decays after it), with a relative margin for the rounding of `Support::at`; a point
//!   well above `A` proves the points up to its mirror image in the parabola's peak open too, so
//!   they are stepped over without forming `z`;
//! - bisection: a degree-14 Taylor polynomial of `y` about the middle of the bracket, its
//!   derivatives from the oscillator's equation `y'' = -2 sigma y' - (sigma^2 + omega^2) y`.
//!   Its error bound is the Lagrange remainder (`|y^(n)| <= A |lambda|^n`,
//!   `|lambda| = sqrt(sigma^2 + omega^2)`) plus an allowance for the rounding of the polynomial
//!   and of `Support::at`, whose phase `omega s` carries a relative rounding error (so the
//!   allowance grows with `omega s`); the allowance is some thirty times the worst case estimate.
//!   The polynomial is evaluated by Estrin's scheme (a short dependency chain: the bisection's
//!   steps wait on each other), whose terms pass through fewer roundings than Horner's rule; its
//!   coefficients' recurrence multiplies by precomputed `1 / ((n + 1) (n + 2))` (one rounding
//!   more a coefficient than dividing). Neither changes a decision: a bound that holds settles
//!   a sign as the exact evaluation does.

use super::Support;

/// Degree of the bisection's Taylor polynomial (its remainder is below `1e-16` of the amplitude
/// over a bracket of a sixth of the support's period).
const DEGREE: usize = 14;

/// `(DEGREE + 1)!`.
const FACT_NEXT: f64 = 1_307_674_368_000.0;

/// `1 / ((n + 1) (n + 2))`, the step of the Taylor coefficients' recurrence from `n + 1` to
/// `n + 2` (a product where a quotient would stand: one rounding more, inside the allowance).
const INV_RISE: [f64; DEGREE - 1] = {
    let mut out = [0.0; DEGREE - 1];
    let mut n = 0;
    while n < DEGREE - 1 {
        out[n] = 1.0 / (((n + 1) * (n + 2)) as f64);
        n += 1;
    }
    out
};

// `Local::eval`'s Estrin scheme is written out for this degree.
const _: () = assert!(DEGREE == 14);

/// Rounding allowance per unit amplitude and per radian of phase (see the module docs).
const ROUNDING: f64 = 1e-13;

/// One bounce flight: the tip's parabola against the support (already kicked, `t_ref` = separation).
#[derive(Clone, Copy, Debug)]
pub(super) struct Flight {
    /// The support, referenced at the separation.
    pub support: Support,
    /// Support (and tip) height at the separation, m.
    pub ys: f64,
    /// Upward speed of the tip at the separation, m/s.
    pub v_abs: f64,
    /// Deceleration of the tip, m/s^2.
    pub a: f64,
}

impl Flight {
    /// Tip height `tau` after the separation.
    fn z(&self, tau: f64) -> f64 {
        self.ys + self.v_abs * tau - 0.5 * self.a * tau * tau
    }

    /// `gap(tau) <= 0`, evaluated in full.
    fn closed_exact(&self, tau: f64) -> bool {
        self.z(tau) - self.support.at(self.support.t_ref + tau).0 <= 0.0
    }

    /// Flight time for a ballistic flight `t_ball` and a support period `period`, s.
    pub fn time(&self, t_ball: f64, period: f64) -> f64 {
        let step = (t_ball / 16.0).min(period / 6.0).max(1e-7);
        let t_max = 2.0 * t_ball + 4.0 * period;
        let amplitude = self.support.amplitude();
        let bound = amplitude * (1.0 + 1e-12) + 1e-300;
        // The parabola is at least as high as at `tau` until its mirror point `2 v_abs / a - tau`
        // (taken a little short): a point above the bound by more than twice the rounding of `z`
        // proves the points up to there open, and they are stepped over (still one by one).
        let mirror = 2.0 * self.v_abs / self.a * (1.0 - 1e-12);
        let wobble =
            4e-15 * (self.ys.abs() + self.v_abs.abs() * t_max + 0.5 * self.a.abs() * t_max * t_max);
        let mut proven_until = f64::NEG_INFINITY;
        let mut lo = 0.0;
        let mut tau = step.min(t_ball * 0.5);
        while tau < t_max {
            if tau < proven_until {
                lo = tau;
                tau += step;
                continue;
            }
            let z = self.z(tau);
            let closed = if z > bound {
                if self.a > 0.0 && z > bound + 2.0 * wobble {
                    proven_until = mirror - tau;
                }
                false
            } else if z < -bound {
                true
            } else {
                self.closed_exact(tau)
            };
            if closed {
                return self.bisect(lo, tau, amplitude);
            }
            lo = tau;
            tau += step;
        }
        t_ball
    }

    /// 30 bisections of `[lo, hi]` (open at `lo`, closed at `hi`): the first closed instant found.
    fn bisect(&self, mut lo: f64, mut hi: f64, amplitude: f64) -> f64 {
        let local = Local::new(&self.support, amplitude, lo, hi);
        for _ in 0..30 {
            let mid = 0.5 * (lo + hi);
            let z = self.z(mid);
            let (y, err) = local.eval(self.support.offset(self.support.t_ref + mid));
            let closed = if z > y + err {
                false
            } else if z < y - err {
                true
            } else {
                self.closed_exact(mid)
            };
            if closed {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }
}

/// A Taylor polynomial of degree [`DEGREE`] of the support's displacement about the offset `s_c`
/// (s since `t_ref`), with an error bound `err` against [`Support::at`] that holds for offsets
/// within the bracket it was made for.
struct Local {
    s_c: f64,
    coef: [f64; DEGREE + 1],
    err: f64,
}

impl Local {
    /// The polynomial for the instants `t_ref + tau`, `tau` in `[lo, hi]`, of a support whose
    /// [`Support::amplitude`] is `amplitude`.
    fn new(support: &Support, amplitude: f64, lo: f64, hi: f64) -> Local {
        let s_lo = support.offset(support.t_ref + lo);
        let s_hi = support.offset(support.t_ref + hi);
        let s_c = 0.5 * (s_lo + s_hi);
        let (y, v) = support.at_offset(s_c);
        let lam2 = support.sigma * support.sigma + support.omega * support.omega;
        let mut coef = [0.0; DEGREE + 1];
        coef[0] = y;
        coef[1] = v;
        for n in 0..DEGREE - 1 {
            let k = (n + 1) as f64;
            coef[n + 2] = (-2.0 * support.sigma * k * coef[n + 1] - lam2 * coef[n]) * INV_RISE[n];
        }
        let h_max = (s_hi - s_c).abs().max((s_c - s_lo).abs()) * (1.0 + 1e-12);
        let x = lam2.sqrt() * h_max;
        let truncation = x.powi(DEGREE as i32 + 1) / FACT_NEXT;
        let phase = 1.0 + (support.omega + support.sigma) * s_hi.max(0.0);
        // e^x <= 1 / (1 - x) below 1 (the Horner sum's magnitude); no bound from 1 up.
        let rounding = ROUNDING * phase * (1.0 + 1.0 / (1.0 - x).max(0.0));
        Local {
            s_c,
            coef,
            err: amplitude * (truncation + rounding) + 1e-300,
        }
    }

    /// The displacement at offset `s` and its error bound: the polynomial by Estrin's scheme
    /// (pairs, then pairs of pairs in `h^2`, `h^4`, `h^8`), four multiply-add levels deep where
    /// Horner's rule is fourteen, each term through fewer roundings than Horner's.
    fn eval(&self, s: f64) -> (f64, f64) {
        let h = s - self.s_c;
        let c = &self.coef;
        let h2 = h * h;
        let h4 = h2 * h2;
        let h8 = h4 * h4;
        let pair = |i: usize| c[i] + c[i + 1] * h;
        let q0 = pair(0) + pair(2) * h2;
        let q1 = pair(4) + pair(6) * h2;
        let q2 = pair(8) + pair(10) * h2;
        let q3 = pair(12) + c[14] * h2;
        let y = (q0 + q1 * h4) + (q2 + q3 * h4) * h8;
        (y, self.err)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The search evaluating every point in full (the flight search before signs were bounded).
    fn time_by_every_point(f: &Flight, t_ball: f64, period: f64) -> f64 {
        let gap = |tau: f64| f.z(tau) - f.support.at(f.support.t_ref + tau).0;
        let step = (t_ball / 16.0).min(period / 6.0).max(1e-7);
        let t_max = 2.0 * t_ball + 4.0 * period;
        let (mut lo, mut hi) = (0.0, f64::NAN);
        let mut tau = step.min(t_ball * 0.5);
        while tau < t_max {
            if gap(tau) <= 0.0 {
                hi = tau;
                break;
            }
            lo = tau;
            tau += step;
        }
        if hi.is_nan() {
            return t_ball;
        }
        for _ in 0..30 {
            let mid = 0.5 * (lo + hi);
            if gap(mid) <= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }

    /// A flight over the model's ranges: separation 0-100 ms into the make, separation speed
    /// 1e-6-0.4 m/s, deceleration of a 0.5-4 N return force (less the arc's) on the tip, support
    /// 1.5-4.5 kHz with the kick of a 0.05-1 m/s impact.
    fn flight(t_sep: f64, v_rel: f64, a: f64, hz: f64, y0: f64, v0: f64, kick: f64) -> Flight {
        let support = Support {
            t_ref: t_sep,
            y0,
            v0: v0 + kick,
            omega: core::f64::consts::TAU * hz,
            sigma: 800.0,
        };
        Flight {
            support,
            ys: y0,
            v_abs: v0 + v_rel,
            a,
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]
        /// Bounding the signs finds the very flight (to the bit) that evaluating every point finds.
        #[test]
        fn bounded_search_finds_the_same_flight(
            t_sep in 0.0f64..0.1,
            v_rel in prop_oneof![1e-6f64..1e-3, 1e-3f64..0.4],
            a in 3.0f64..150.0,
            hz in 1500.0f64..4500.0,
            y0 in -5e-6f64..5e-6,
            v0 in -0.1f64..0.1,
            kick in -0.2f64..0.0,
        ) {
            let f = flight(t_sep, v_rel, a, hz, y0, v0, kick);
            let t_ball = 2.0 * v_rel / a;
            let period = 1.0 / hz;
            let got = f.time(t_ball, period);
            let want = time_by_every_point(&f, t_ball, period);
            prop_assert_eq!(got.to_bits(), want.to_bits());
        }

        /// The bounds hold: the amplitude bounds every computed displacement after the reference,
        /// and the Taylor polynomial is within its bound of the computed displacement.
        #[test]
        fn bounds_hold_for_the_computed_support(
            t_sep in 0.0f64..0.1,
            hz in 1500.0f64..4500.0,
            y0 in -5e-6f64..5e-6,
            v0 in -0.2f64..0.2,
            lo in 0.0f64..0.02,
            frac in prop::collection::vec(0.0f64..1.0, 16),
        ) {
            let f = flight(t_sep, 0.1, 50.0, hz, y0, v0, 0.0);
            let s = &f.support;
            let hi = lo + (1.0 / hz) / 6.0;
            let amp = s.amplitude();
            let local = Local::new(s, amp, lo, hi);
            for u in frac {
                let tau = lo + u * (hi - lo);
                let y = s.at(s.t_ref + tau).0;
                prop_assert!(y.abs() <= amp * (1.0 + 1e-12));
                let (p, err) = local.eval(s.offset(s.t_ref + tau));
                prop_assert!((p - y).abs() <= err, "{} vs {} (err {})", p, y, err);
                // The bound is tight enough to settle all but the last bisections.
                prop_assert!(err < 1e-9 * amp);
            }
        }
    }
}
