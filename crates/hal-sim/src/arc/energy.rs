//! The arc energy `E = int v i dt` (eq. 2.10) in closed form.
//!
//! Over an arcing interval `[lo, hi]` the arc voltage is a quadratic in time (the minimum arc
//! voltage plus its rise with the parabolic gap; a constant for the pre-strike), and the source is
//! a constant plus a sinusoid: `c` on d.c., `V (1 + r cos(2 pi f t))` with the loaded ripple, or
//! `V_p sin(2 pi f t)` on a.c. About the middle `t_m` of the interval, with `u = t - t_m`,
//! `H = (hi - lo) / 2` and `omega = 2 pi f`:
//!
//! - `v(u) = a0 + a1 u + a2 u^2`,
//! - `v_s(u) = c + A cos(omega u) + B sin(omega u)` (`A`, `B` from the phase at `t_m`, one
//!   `sin_cos`),
//! - `i = sgn (v_s - sgn v) / R`, so `v i = (sgn v v_s - v^2) / R`,
//!
//! and `E` is a sum of moments over `[-H, H]`: `int v^2` (a polynomial), `int v` and the three
//! trigonometric moments `int cos`, `int u^2 cos`, `int u sin` (the odd ones vanish). The moments
//! are summed from their power series while `omega H <= 1` (no cancellation at short arcs) and from
//! their antiderivatives beyond (one more `sin_cos`).
//!
//! The current is not clamped at zero as a quadrature of `v max(i, 0)` would: over an arcing
//! interval it stays at or above the minimum arc current (the arc goes out where it falls below),
//! so the clamp never acts there. The test module holds a fine quadrature as the oracle.

use crate::circuit::{CircuitModel, Waveform};

/// The arc voltage over an interval as `a0 + a1 u + a2 u^2`, `u` in s from its middle, V.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Quadratic {
    /// Value at the middle, V.
    pub a0: f64,
    /// Slope, V/s.
    pub a1: f64,
    /// Half the curvature, V/s^2.
    pub a2: f64,
}

/// Terms of the power series of the moments (the last below `1e-18` of the first at `omega H = 1`).
const SERIES_TERMS: usize = 11;

/// Coefficients in `h^2` of the moments' power series, `h = omega H`: term `n` of `cos x` is
/// `(-1)^n x^2n / (2n)!` and of `x sin x` is `(-1)^n x^(2n+2) / (2n+1)!`, integrated against 1 and
/// the power `u^power` over `[-H, H]` (`odd`: 1 for the sine, 0 for the cosine):
/// `(-1)^n / ((2n + odd)! (2n + 1 + odd + power))`.
const fn series(odd: usize, power: usize) -> [f64; SERIES_TERMS] {
    let mut out = [0.0; SERIES_TERMS];
    let mut factorial = 1.0; // (2n + odd)!
    let mut n = 0;
    while n < SERIES_TERMS {
        let k = (2 * n + odd) as f64;
        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
        out[n] = sign / (factorial * (k + 1.0 + power as f64));
        factorial *= (k + 1.0) * (k + 2.0);
        n += 1;
    }
    out
}

/// The series of `int cos`, `int u^2 cos` and `int u sin`.
const COS0: [f64; SERIES_TERMS] = series(0, 0);
const COS2: [f64; SERIES_TERMS] = series(0, 2);
const SIN1: [f64; SERIES_TERMS] = series(1, 1);

/// `sum c_n x^n`.
fn horner(c: &[f64; SERIES_TERMS], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, c| acc * x + c)
}

/// `int v i dt` over `[lo, hi]` (s since first touch, first touch at absolute `t0_abs`) for the arc
/// voltage `v` (about the middle of the interval) and polarity `sign` on `circuit`, J; zero unless
/// `hi > lo`.
pub(super) fn energy(
    circuit: &CircuitModel,
    sign: f64,
    t0_abs: f64,
    (lo, hi): (f64, f64),
    v: Quadratic,
) -> f64 {
    if hi.partial_cmp(&lo) != Some(core::cmp::Ordering::Greater) {
        return 0.0;
    }
    let half = 0.5 * (hi - lo);
    let t_m = lo + half;
    let (c, a, b, hz) = source_terms(circuit, t0_abs + t_m);
    let omega = core::f64::consts::TAU * hz;
    let m = Moments::new(omega, half);
    let Quadratic { a0, a1, a2 } = v;
    let h2 = half * half;
    let int_v = 2.0 * half * (a0 + a2 * h2 / 3.0);
    let int_v2 =
        2.0 * half * (a0 * a0 + (a1 * a1 + 2.0 * a0 * a2) * h2 / 3.0 + a2 * a2 * h2 * h2 / 5.0);
    let int_v_src = c * int_v + a * (a0 * m.cos0 + a2 * m.cos2) + b * a1 * m.sin1;
    (sign * int_v_src - int_v2) / circuit.series_ohm
}

/// The source about absolute time `t_abs` as `c + A cos(omega u) + B sin(omega u)`: `(c, A, B, f)`.
fn source_terms(circuit: &CircuitModel, t_abs: f64) -> (f64, f64, f64, f64) {
    match circuit.waveform {
        Waveform::Off => (0.0, 0.0, 0.0, 0.0),
        Waveform::Dc { volts } => (volts, 0.0, 0.0, 0.0),
        Waveform::RippleDc { volts, ripple, hz } => {
            let (s, c) = phase(hz, t_abs).sin_cos();
            (volts, volts * ripple * c, -volts * ripple * s, hz)
        }
        Waveform::Ac { peak, hz } => {
            let (s, c) = phase(hz, t_abs).sin_cos();
            (0.0, peak * s, peak * c, hz)
        }
    }
}

/// The phase `2 pi frac(f t)` of a wave of `hz` at absolute time `t_abs`, rad (the circuit's).
fn phase(hz: f64, t_abs: f64) -> f64 {
    let cycles = hz * t_abs;
    core::f64::consts::TAU * (cycles - cycles.floor())
}

/// `int cos(omega u)`, `int u^2 cos(omega u)` and `int u sin(omega u)` over `[-H, H]`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Moments {
    cos0: f64,
    cos2: f64,
    sin1: f64,
}

impl Moments {
    fn new(omega: f64, half: f64) -> Moments {
        let h = omega.abs() * half;
        let h3 = half * half * half;
        if h <= 1.0 {
            let x = h * h;
            Moments {
                cos0: 2.0 * half * horner(&COS0, x),
                cos2: 2.0 * h3 * horner(&COS2, x),
                sin1: 2.0 * h3 * omega * horner(&SIN1, x),
            }
        } else {
            let (s, c) = h.sin_cos();
            let w = omega.abs();
            Moments {
                cos0: 2.0 * s / w,
                cos2: 2.0 * (h * h * s + 2.0 * h * c - 2.0 * s) / (w * w * w),
                sin1: 2.0 * (s - h * c) / (w * w) * omega.signum(),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{arc_span, arc_voltage, integrate, pre_strike};
    use crate::circuit::{CircuitModel, SupplyConfig};
    use crate::event::{EventDraws, EventInput, MakeEvent};
    use crate::params::{ContactKind, ModelParams};
    use crate::surface::SurfaceState;

    /// `int v max(i, 0) dt` by Gauss-Legendre quadrature in pieces of `piece` s: with 0.5 ms the
    /// arc energy before the closed form, with 5 us the oracle.
    fn quadrature(
        arc: &crate::params::ArcParams,
        c: &CircuitModel,
        b: &crate::mechanics::Bounce,
        sign: f64,
        (t0, end): (f64, f64),
        piece: f64,
    ) -> f64 {
        integrate(b.open_s, end, piece, |t| {
            let v = arc_voltage(arc, b.gap_m(t));
            let i = sign * (c.source_v(t0 + t) - sign * v) / c.series_ohm;
            v * i.max(0.0)
        })
    }

    /// The closed form agrees with a fine quadrature to 1e-11 of each arc's energy early in a
    /// campaign and 5e-9 late (a 0.5-ms quadrature only to 1e-6; measured: 1.2e-12, 1.2e-9
    /// and 1.3e-9) over the documented ranges: stop 0.25-2 mm, force 0.5-4 N,
    /// 1-30 A, 50/60 Hz a.c. and rippled d.c., partings over the whole period, early and late in a
    /// campaign, contacts fresh and worn.
    #[test]
    fn closed_form_matches_the_quadrature() {
        let p = ModelParams::default();
        let (mut arcs, mut worst_fine, mut worst_old) = (0, [0.0f64; 2], 0.0f64);
        for k in 0..1500 {
            let kind = [ContactKind::Rivet, ContactKind::Pivot][k % 2];
            let cp = p.contact(kind);
            let amps = [1.0, 4.0, 16.0, 30.0][k % 4];
            let supply = match k % 3 {
                0 => SupplyConfig::ac(200.0, amps, 50.0),
                1 => SupplyConfig::ac(120.0, amps, 60.0),
                _ => SupplyConfig::dc(120.0, amps),
            };
            let mut surface = SurfaceState::new(cp);
            surface.add_arc(cp, [0.0, 0.05, 5.0][(k / 7) % 3]);
            let mut draws = EventDraws::zero();
            for (n, r) in draws.bounce.restitution.iter_mut().enumerate() {
                *r = ((k * 13 + n * 7) % 19) as f64 / 9.0 - 1.0;
            }
            let input = EventInput {
                kind,
                gap_m: 0.25e-3 + 1.75e-3 * ((k * 37) % 101) as f64 / 100.0,
                force_n: 0.5 + 3.5 * ((k * 53) % 89) as f64 / 88.0,
                fall_start_s: [1.0, 2_000.0, 30_000.0][k % 3] + k as f64 * 0.000_731,
                circuit: CircuitModel::load(&supply, &p.circuit),
                surface,
            };
            let ev = MakeEvent::compute(&p, &input, &draws);
            let c = input.circuit;
            for (b, a) in ev.train.bounces.iter().zip(&ev.arcs) {
                assert_eq!(*a, {
                    let mut again = arc_span(&cp.arc, &c, b, ev.t0_abs_s);
                    again.energy_j = a.energy_j;
                    again
                });
                if !a.ignited {
                    continue;
                }
                let span = (ev.t0_abs_s, a.end_s);
                let fine = quadrature(&cp.arc, &c, b, a.sign, span, 5e-6);
                let old = quadrature(&cp.arc, &c, b, a.sign, span, 0.5e-3);
                let late = usize::from(ev.t0_abs_s > 10.0);
                worst_fine[late] = worst_fine[late].max((a.energy_j - fine).abs() / fine);
                worst_old = worst_old.max((a.energy_j - old).abs() / old);
                arcs += 1;
            }
        }
        eprintln!(
            "{arcs} arcs: closed form vs fine quadrature {worst_fine:?}, vs 0.5-ms {worst_old:e}"
        );
        assert!(arcs > 1500, "{arcs} arcs");
        // Late in a campaign the quadrature's own absolute times `t0 + t` round to some 4e-12 s
        // at 30,000 s, a phase error of 1e-9 rad at 50 Hz, which the oracle carries.
        assert!(worst_fine[0] < 1e-11, "{worst_fine:?}");
        assert!(worst_fine[1] < 5e-9, "{worst_fine:?}");
        assert!(worst_old < 1e-6, "{worst_old:e}");
    }

    /// The moments' power series and their antiderivatives agree where either could serve, and
    /// each agrees with a fine quadrature of its integrand.
    #[test]
    fn moments_agree_across_the_switch() {
        use super::Moments;
        for h in [0.01, 0.3, 0.7, 0.999, 1.0, 1.001, 1.5, 3.0] {
            let (omega, half) = (314.159, h / 314.159);
            let m = Moments::new(omega, half);
            let (s, c) = f64::sin_cos(h);
            let closed = [
                2.0 * s / omega,
                2.0 * (h * h * s + 2.0 * h * c - 2.0 * s) / omega.powi(3),
                2.0 * (s - h * c) / omega.powi(2),
            ];
            let quad = [
                integrate(-half, half, half / 50.0, |u| (omega * u).cos()),
                integrate(-half, half, half / 50.0, |u| u * u * (omega * u).cos()),
                integrate(-half, half, half / 50.0, |u| u * (omega * u).sin()),
            ];
            for (k, got) in [m.cos0, m.cos2, m.sin1].into_iter().enumerate() {
                assert!((got - quad[k]).abs() <= 1e-12 * quad[k].abs(), "{h} {k}");
                if h > 0.5 {
                    assert!(
                        (got - closed[k]).abs() <= 1e-12 * closed[k].abs(),
                        "{h} {k}"
                    );
                }
            }
        }
    }

    /// The pre-strike's closed form agrees with a fine quadrature over the phases of the period.
    #[test]
    fn pre_strike_matches_the_quadrature() {
        let p = ModelParams::default();
        let arc = &p.contact(ContactKind::Rivet).arc;
        let mut worst = 0.0f64;
        for k in 0..2000 {
            let supply = [
                SupplyConfig::ac(200.0, 16.0, 50.0),
                SupplyConfig::ac(120.0, 1.0, 60.0),
                SupplyConfig::dc(120.0, 30.0),
            ][k % 3];
            let c = CircuitModel::load(&supply, &p.circuit);
            let t0 = 1.0 + k as f64 * 0.000_173;
            let Some(ps) = pre_strike(arc, &c, t0, 0.0, (k % 10) as f64 / 10.0) else {
                continue;
            };
            let fine = integrate(ps.start_s, 0.0, 1e-7, |t| {
                let i =
                    ps.sign * (c.source_v(t0 + t) - ps.sign * arc.min_arc_voltage_v) / c.series_ohm;
                arc.min_arc_voltage_v * i.max(0.0)
            });
            worst = worst.max((ps.energy_j - fine).abs() / fine);
        }
        assert!(worst < 1e-9, "{worst:e}");
    }
}
