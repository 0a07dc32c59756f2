//! The arc at make: voltage, current, extinction, energy, pre-strike (thesis 2.3, 2.4.5, 5.2.3).
//!
//! When loaded contacts part during a bounce an arc is drawn if the current exceeds the minimum arc
//! current `I_m`. Its voltage is the minimum arc voltage plus a rise with the gap,
//! `V_arc = V_m + g * gap` (14 V plateau for Ag/Ni rivets, 15 V for the pivot; film 6 reached 16.24 V
//! at the 0.122 mm top of its first bounce), and the current is what the circuit leaves,
//! `i = (v_s(t) - sgn(i) V_arc) / R_s`. On d.c. at 120 V the arc burns until the contacts re-close;
//! on a.c. it goes out when `|i|` falls below `I_m` near a current zero, after which the gap holds the
//! supply voltage (no re-strike at these voltages and gaps). On either supply it also goes out where
//! the arc voltage's rise with the gap leaves the source too little to drive `I_m` (a d.c. supply a
//! few volts above `V_m` across a wide gap). A pre-strike arc (breakdown of the
//! closing gap or vaporised asperities) may burn for a few microseconds before the first touch.
//!
//! The arc energy `E = int v i dt` (eq. 2.10) over each arcing interval is worked out in closed
//! form (`energy`: the arc voltage is a quadratic in time over the parabolic gap, the source a
//! constant plus a sinusoid); [`integrate`], Gauss-Legendre quadrature, serves an arc cut short by
//! a circuit change.
//!
//! ```
//! use hal_sim::arc::arc_voltage;
//! use hal_sim::params::ModelParams;
//! let p = ModelParams::default().rivet.arc;
//! assert_eq!(arc_voltage(&p, 0.0), 14.0);
//! assert!((arc_voltage(&p, 0.122e-3) - 16.24).abs() < 0.05);
//! ```
//!
//! # Contract
//! - Pure functions of their arguments; no allocation.
//! - Times passed to the circuit are absolute seconds of virtual time.

use serde::{Deserialize, Serialize};

use crate::circuit::{CircuitKind, CircuitModel, Waveform};
use crate::mechanics::Bounce;
use crate::params::ArcParams;

mod energy;

/// Arc voltage at a gap of `gap_m` metres, V.
pub fn arc_voltage(p: &ArcParams, gap_m: f64) -> f64 {
    p.min_arc_voltage_v + p.arc_voltage_per_m * gap_m.max(0.0)
}

/// Whether an arc is drawn when contacts carrying `circuit` part at absolute time `t_abs`, and its
/// current magnitude at that instant (0 if none).
pub fn ignition_current(p: &ArcParams, circuit: &CircuitModel, t_abs: f64) -> f64 {
    if !can_arc(circuit) {
        return 0.0;
    }
    ignition_at(p, circuit, circuit.source_v(t_abs))
}

/// [`ignition_current`] at `t_abs`, and the source voltage it was read from (`None` for a circuit
/// that cannot arc), for [`arc_span_parted`].
pub(crate) fn ignition(p: &ArcParams, circuit: &CircuitModel, t_abs: f64) -> (f64, Option<f64>) {
    if !can_arc(circuit) {
        return (0.0, None);
    }
    let v = circuit.source_v(t_abs);
    (ignition_at(p, circuit, v), Some(v))
}

/// True for a live load circuit (the only one that can draw an arc).
fn can_arc(circuit: &CircuitModel) -> bool {
    circuit.kind == CircuitKind::Load && circuit.is_live()
}

/// [`ignition_current`] of a live load circuit whose source is at `source_v` volts.
fn ignition_at(p: &ArcParams, circuit: &CircuitModel, source_v: f64) -> f64 {
    let i = source_v / circuit.series_ohm;
    let drive = (source_v.abs() - p.min_arc_voltage_v) / circuit.series_ohm;
    if i.abs() >= p.min_arc_current_a && drive >= p.min_arc_current_a {
        i.abs()
    } else {
        0.0
    }
}

/// How the arc of one bounce burns.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ArcSpan {
    /// True if an arc was drawn at separation.
    pub ignited: bool,
    /// Polarity of the arc current (+1 / -1).
    pub sign: f64,
    /// End of the arc, s since first touch: the re-closure, or the extinction.
    pub end_s: f64,
    /// True if the arc went out before the re-closure (a.c. current zero).
    pub extinguished: bool,
    /// Arc energy, J.
    pub energy_j: f64,
    /// Highest arc voltage, V.
    pub peak_voltage_v: f64,
}

/// Signed arc current at time `t` (s since first touch) of bounce `b`, or 0 when the arc is out.
#[inline]
pub fn arc_current(
    p: &ArcParams,
    circuit: &CircuitModel,
    b: &Bounce,
    sign: f64,
    t: f64,
    t0_abs: f64,
) -> f64 {
    current_with(p, circuit, b, sign, t, circuit.source_v(t0_abs + t))
}

/// Signed arc current of bounce `b` at `t` (s since first touch) when the source is at
/// `source_v`.
#[inline]
fn current_with(
    p: &ArcParams,
    circuit: &CircuitModel,
    b: &Bounce,
    sign: f64,
    t: f64,
    source_v: f64,
) -> f64 {
    let v = arc_voltage(p, b.gap_m(t));
    (source_v - sign * v) / circuit.series_ohm
}

const GL_X: [f64; 8] = [
    -0.960_289_856_497_536,
    -0.796_666_477_413_627,
    -0.525_532_409_916_329,
    -0.183_434_642_495_650,
    0.183_434_642_495_650,
    0.525_532_409_916_329,
    0.796_666_477_413_627,
    0.960_289_856_497_536,
];
const GL_W: [f64; 8] = [
    0.101_228_536_290_376,
    0.222_381_034_453_374,
    0.313_706_645_877_887,
    0.362_683_783_378_362,
    0.362_683_783_378_362,
    0.313_706_645_877_887,
    0.222_381_034_453_374,
    0.101_228_536_290_376,
];

/// Gauss-Legendre integral of `f` over `[a, b]`, split into pieces of at most `piece`.
pub fn integrate(a: f64, b: f64, piece: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
    if b.partial_cmp(&a) != Some(core::cmp::Ordering::Greater) {
        return 0.0;
    }
    let n = (((b - a) / piece.max(1e-9)).ceil() as usize).clamp(1, 4096);
    let h = (b - a) / n as f64;
    let mut sum = 0.0;
    for k in 0..n {
        let lo = a + h * k as f64;
        let mid = lo + 0.5 * h;
        for (x, w) in GL_X.iter().zip(GL_W.iter()) {
            sum += w * f(mid + 0.5 * h * x);
        }
    }
    sum * 0.5 * h
}

/// An upper bound of how fast the arc current of bounce `b` on `circuit` can change, A/s: the
/// source's slope (an a.c. wave's, a ripple's, none on d.c.) plus the arc voltage's rise with the
/// gap, over `R` (infinite, so nothing is skipped, when the bound is not finite).
fn current_slope(p: &ArcParams, circuit: &CircuitModel, b: &Bounce) -> f64 {
    let source = match circuit.waveform {
        Waveform::Ac { peak, hz } => peak.abs() * core::f64::consts::TAU * hz.abs(),
        Waveform::RippleDc { volts, ripple, hz } => {
            (volts * ripple).abs() * core::f64::consts::TAU * hz.abs()
        }
        Waveform::Dc { .. } | Waveform::Off => 0.0,
    };
    let slope = (source + p.arc_voltage_per_m.abs() * b.separation_velocity_m_s.abs())
        / circuit.series_ohm.abs();
    if slope.is_finite() && slope > 0.0 {
        slope
    } else {
        f64::INFINITY
    }
}

/// Signed arc current of bounce `b` at `t` when the source is at `source_v`, less `I_m`: the arc
/// burns while this is `>= 0`. Monotone in `source_v` (each rounding step is), so a bracket of the
/// source voltage whose ends agree settles the sign.
#[inline]
fn burn_margin(
    p: &ArcParams,
    circuit: &CircuitModel,
    b: &Bounce,
    sign: f64,
    t: f64,
    source_v: f64,
) -> f64 {
    sign * current_with(p, circuit, b, sign, t, source_v) - p.min_arc_current_a
}

/// True while the arc of bounce `b` (polarity `sign`) burns at `t`, evaluated in full.
fn burning_exact(
    p: &ArcParams,
    circuit: &CircuitModel,
    b: &Bounce,
    sign: f64,
    t: f64,
    t0_abs: f64,
) -> bool {
    burn_margin(p, circuit, b, sign, t, circuit.source_v(t0_abs + t)) >= 0.0
}

/// The extinction between a burning instant `lo` and a later one `hi` that is not: 30 bisections,
/// the first instant found not burning. On an a.c. source each test is first settled from
/// [`LocalSine`]'s bracket of the source voltage; only a test the bracket leaves open evaluates the
/// source (the outcome, and so the instant, is that of evaluating every test).
fn extinction_between(
    p: &ArcParams,
    circuit: &CircuitModel,
    b: &Bounce,
    sign: f64,
    t0_abs: f64,
    (mut lo, mut hi): (f64, f64),
) -> f64 {
    let local = LocalSine::new(circuit, t0_abs, lo, hi);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        let settled = local.and_then(|l| {
            let (v, err) = l.eval(mid);
            let low = burn_margin(p, circuit, b, sign, mid, v - err) >= 0.0;
            let high = burn_margin(p, circuit, b, sign, mid, v + err) >= 0.0;
            (low == high).then_some(low)
        });
        if settled.unwrap_or_else(|| burning_exact(p, circuit, b, sign, mid, t0_abs)) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The a.c. source `peak sin(2 pi hz t_abs)` near the middle `t_c` of a short bracket, as
/// `peak (s cos x + c sin x)`, `x = omega (t - t_c)`, with degree-7 polynomials for `cos x` and
/// `sin x`, and a bound `err` of its distance from [`CircuitModel::source_v`] over the bracket: the
/// polynomials' remainder plus an allowance for the rounding of both phases and of the sines:
/// `1e-13 + 2e-15 Phi` of the peak, `Phi` the phase in radians since time zero (the products
/// `hz t_abs` round relative to it), against a worst case of `3.3e-15 + 2.2e-16 Phi`.
#[derive(Clone, Copy, Debug)]
struct LocalSine {
    t_c: f64,
    omega: f64,
    peak_sin: f64,
    peak_cos: f64,
    err: f64,
}

impl LocalSine {
    /// The expansion for `t` (s since first touch) in `[lo, hi]`; `None` unless the source is a.c.
    /// into a positive finite series resistance (where the burn margin is monotone and finite).
    fn new(circuit: &CircuitModel, t0_abs: f64, lo: f64, hi: f64) -> Option<LocalSine> {
        let Waveform::Ac { peak, hz } = circuit.waveform else {
            return None;
        };
        if !(circuit.series_ohm > 0.0 && circuit.series_ohm.is_finite()) {
            return None;
        }
        let t_c = 0.5 * (lo + hi);
        let cycles = hz * (t0_abs + t_c);
        let (sn, cs) = (core::f64::consts::TAU * (cycles - cycles.floor())).sin_cos();
        let omega = core::f64::consts::TAU * hz;
        let x = (omega * (hi - lo)).abs();
        let remainder = 2.0 * x.powi(8) / 40_320.0;
        let phase = core::f64::consts::TAU * hz.abs() * (t0_abs.abs() + lo.abs().max(hi.abs()));
        let err = peak.abs() * (remainder + 1e-13 + 2e-15 * phase);
        (err.is_finite() && x < 1.0).then_some(LocalSine {
            t_c,
            omega,
            peak_sin: peak * sn,
            peak_cos: peak * cs,
            err,
        })
    }

    /// The source voltage at `t` (s since first touch) and its error bound.
    fn eval(&self, t: f64) -> (f64, f64) {
        let x = self.omega * (t - self.t_c);
        let x2 = x * x;
        let cos = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0));
        let sin = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0)));
        (self.peak_sin * cos + self.peak_cos * sin, self.err)
    }
}

/// True when a d.c. source at its lowest still drives `I_m` through the arc at its highest voltage,
/// the bounce's peak gap `v_sep T / 4`: the arc burns to the re-closure and nothing needs scanning.
fn steady_enough(p: &ArcParams, circuit: &CircuitModel, b: &Bounce, sign: f64) -> bool {
    let lowest = match circuit.waveform {
        Waveform::Dc { volts } => sign * volts,
        Waveform::RippleDc { volts, ripple, .. } => sign * volts - (volts * ripple).abs(),
        Waveform::Ac { .. } | Waveform::Off => return false,
    };
    let peak_gap = b.separation_velocity_m_s.max(0.0) * b.duration_s() / 4.0;
    let margin = (lowest - arc_voltage(p, peak_gap)) / circuit.series_ohm - p.min_arc_current_a;
    margin >= 0.0
}

/// The arc's extinction before the re-closure of bounce `b`, if it goes out: a scan in 20 us steps
/// for the current falling below `I_m` (at an a.c. current zero, or on either supply where the
/// arc voltage's rise with the gap leaves the source too little to drive `I_m`), then
/// [`extinction_between`].
fn extinction(
    p: &ArcParams,
    circuit: &CircuitModel,
    b: &Bounce,
    sign: f64,
    t0_abs: f64,
) -> Option<f64> {
    if steady_enough(p, circuit, b, sign) {
        return None;
    }
    let burning = |t: f64| burning_exact(p, circuit, b, sign, t, t0_abs);
    // The current cannot fall faster than the source's slope plus the arc voltage's rise with the gap
    // (at most its slope times the separation speed), over R: a step whose current is well above
    // I_m proves the steps it cannot reach I_m in burning, so they are not evaluated (their times
    // are still formed one by one; the outcome is the same). The same proof covers the last check
    // just before the re-closure.
    let fall_rate = current_slope(p, circuit, b);
    let (mut proven_from, mut proven_until) = (f64::INFINITY, f64::NEG_INFINITY);
    let step = 20e-6;
    let mut lo = b.open_s;
    let mut t = b.open_s + step;
    while t < b.close_s {
        let burns = t < proven_until || {
            let m = burn_margin(p, circuit, b, sign, t, circuit.source_v(t0_abs + t));
            let reach = 0.5 * m / fall_rate;
            (proven_from, proven_until) = (t - reach, t + reach);
            m >= 0.0
        };
        if !burns {
            return Some(extinction_between(p, circuit, b, sign, t0_abs, (lo, t)));
        }
        if proven_until >= b.close_s {
            break; // every later step is proven burning
        }
        lo = t;
        t += step;
    }
    let last = b.close_s - 1e-9;
    let proven = last > proven_from && last < proven_until;
    (!proven && !burning(last)).then_some(last)
}

/// The arc voltage of bounce `b` from its parting to `end`, about the middle of that interval:
/// [`arc_voltage`] over the parabolic gap `v_sep tau (1 - tau / T)`.
fn bounce_voltage(p: &ArcParams, b: &Bounce, end: f64) -> energy::Quadratic {
    let tau_m = 0.5 * (end - b.open_s);
    let big_t = b.duration_s();
    // A negative speed gives a negative gap, which `arc_voltage` reads as none.
    let g = p.arc_voltage_per_m * b.separation_velocity_m_s.max(0.0);
    energy::Quadratic {
        a0: p.min_arc_voltage_v + g * tau_m * (1.0 - tau_m / big_t),
        a1: g * (1.0 - 2.0 * tau_m / big_t),
        a2: -g / big_t,
    }
}

/// Work out the arc of bounce `b` carrying `circuit` (absolute time of first touch `t0_abs`).
pub fn arc_span(p: &ArcParams, circuit: &CircuitModel, b: &Bounce, t0_abs: f64) -> ArcSpan {
    let v_open = can_arc(circuit).then(|| circuit.source_v(t0_abs + b.open_s));
    arc_span_parted(p, circuit, b, t0_abs, v_open)
}

/// [`arc_span`] given the source voltage at the parting, `circuit.source_v(t0_abs + b.open_s)`
/// (`None` for a circuit that cannot arc), as [`ignition`] read it.
pub(crate) fn arc_span_parted(
    p: &ArcParams,
    circuit: &CircuitModel,
    b: &Bounce,
    t0_abs: f64,
    v_open: Option<f64>,
) -> ArcSpan {
    let no_arc = ArcSpan {
        end_s: b.open_s,
        ..ArcSpan::default()
    };
    let Some(v_open) = v_open else {
        return no_arc;
    };
    if ignition_at(p, circuit, v_open) <= 0.0 {
        return no_arc;
    }
    let sign = if v_open >= 0.0 { 1.0 } else { -1.0 };
    let out = extinction(p, circuit, b, sign, t0_abs);
    let end = out.unwrap_or(b.close_s);
    let energy_j = energy::energy(
        circuit,
        sign,
        t0_abs,
        (b.open_s, end),
        bounce_voltage(p, b, end),
    );
    let t_peak = if end >= 0.5 * (b.open_s + b.close_s) {
        0.5 * (b.open_s + b.close_s)
    } else {
        end
    };
    ArcSpan {
        ignited: true,
        sign,
        end_s: end,
        extinguished: out.is_some(),
        energy_j,
        peak_voltage_v: arc_voltage(p, b.gap_m(t_peak)),
    }
}

/// A pre-strike arc before the first touch: `[start_s, 0)` in s since first touch (negative).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PreStrike {
    /// Start, s relative to first touch (negative).
    pub start_s: f64,
    /// Polarity.
    pub sign: f64,
    /// Energy, J.
    pub energy_j: f64,
}

/// Decide the pre-strike arc from two uniform draws `u_occurs`, `u_len` in `[0, 1)`.
pub fn pre_strike(
    p: &ArcParams,
    circuit: &CircuitModel,
    t0_abs: f64,
    u_occurs: f64,
    u_len: f64,
) -> Option<PreStrike> {
    if circuit.kind != CircuitKind::Load || !circuit.is_live() {
        return None;
    }
    let v = circuit.open_v(t0_abs);
    if v.abs() < p.prestrike_min_voltage_v || u_occurs >= p.prestrike_probability {
        return None;
    }
    let len = (0.1 + 0.9 * u_len) * p.prestrike_max_s;
    let sign = v.signum();
    let steady = energy::Quadratic {
        a0: p.min_arc_voltage_v,
        a1: 0.0,
        a2: 0.0,
    };
    let energy_j = energy::energy(circuit, sign, t0_abs, (-len, 0.0), steady);
    Some(PreStrike {
        start_s: -len,
        sign,
        energy_j,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::circuit::SupplyConfig;
    use crate::params::{CircuitParams, ModelParams};

    fn bounce(open: f64, close: f64) -> Bounce {
        Bounce {
            open_s: open,
            close_s: close,
            separation_velocity_m_s: 0.0,
            closing_velocity_m_s: 0.0,
            arc_current_a: 0.0,
        }
    }

    #[test]
    fn dc_energy_matches_eq_2_24_at_zero_gap() {
        let p = ModelParams::default().rivet.arc;
        let c = CircuitModel::load(
            &SupplyConfig::dc(120.0, 12.0),
            &CircuitParams {
                dc_ripple_per_a: 0.0,
                ..CircuitParams::default()
            },
        );
        let s = arc_span(&p, &c, &bounce(1e-3, 3e-3), 0.0);
        let expect = 14.0 * 12.0 * (1.0 - 14.0 / 120.0) * 2e-3;
        assert!(s.ignited && !s.extinguished);
        assert!((s.energy_j - expect).abs() / expect < 1e-9);
    }

    #[test]
    fn signal_never_arcs() {
        let p = ModelParams::default().rivet.arc;
        let c = CircuitModel::signal(&CircuitParams::default());
        assert!(!arc_span(&p, &c, &bounce(0.0, 1e-3), 0.0).ignited);
    }

    #[test]
    fn ac_arc_goes_out_at_current_zero() {
        let p = ModelParams::default().rivet.arc;
        let c = CircuitModel::load(
            &SupplyConfig::ac(200.0, 16.0, 50.0),
            &CircuitParams::default(),
        );
        // Parting 1 ms before the voltage zero at 10 ms: the arc must go out before 10 ms.
        let s = arc_span(&p, &c, &bounce(0.0, 3e-3), 9e-3);
        assert!(s.ignited && s.extinguished);
        assert!(s.end_s < 1e-3 && s.end_s > 0.3e-3, "{}", s.end_s);
    }

    #[test]
    fn quadrature_is_exact_for_cubics() {
        let v = integrate(0.0, 2.0, 0.7, |x| x * x * x - x);
        assert!((v - (4.0 - 2.0)).abs() < 1e-12);
    }

    /// 30 bisections between a burning `lo` and a later `hi` that is not, evaluating every test in
    /// full (the bisection before its tests were settled from a bracket of the source).
    fn bisect_every_test(mut lo: f64, mut hi: f64, burning: impl Fn(f64) -> bool) -> f64 {
        for _ in 0..30 {
            let mid = 0.5 * (lo + hi);
            if burning(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }

    /// The extinction the a.c. scan finds, evaluating every step and every bisection test in
    /// full (the search before steps were skipped and tests bracketed): the first 20-us step that
    /// is not burning, then the bisection; or the instant just before the re-closure.
    fn extinction_by_every_step(
        p: &ArcParams,
        c: &CircuitModel,
        b: &Bounce,
        t0: f64,
    ) -> Option<f64> {
        let sign = if c.source_v(t0 + b.open_s) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let burning = |t: f64| sign * arc_current(p, c, b, sign, t, t0) >= p.min_arc_current_a;
        let (mut lo, mut t) = (b.open_s, b.open_s + 20e-6);
        while t < b.close_s {
            if !burning(t) {
                return Some(bisect_every_test(lo, t, burning));
            }
            lo = t;
            t += 20e-6;
        }
        let last = b.close_s - 1e-9;
        (!burning(last)).then_some(last)
    }

    /// Skipping the steps the current's slope proves burning, and settling the bisection's tests
    /// from a bracket of the source, finds the very extinction the search evaluating everything
    /// finds, over supplies, currents, phases (early and late in a campaign) and bounce shapes.
    #[test]
    fn skipped_scan_finds_the_same_extinction() {
        let p = ModelParams::default();
        let arc = &p.contact(crate::params::ContactKind::Rivet).arc;
        let mut checked = 0;
        for (volts, amps, hz) in [
            (200.0, 16.0, 50.0),
            (60.0, 2.0, 46.3),
            (240.0, 30.0, 60.0),
            (100.0, 5.0, 50.0),
        ] {
            let c = CircuitModel::load(
                &SupplyConfig::ac(volts, amps, hz),
                &CircuitParams::default(),
            );
            for k in 0..200 {
                let t0 = [1.0, 1234.5, 20_000.0][k % 3] + k as f64 * 0.000_37;
                for (dur, v) in [(0.3e-3, 0.05), (1.5e-3, 0.2), (4e-3, 0.4), (9e-3, 0.1)] {
                    let b = Bounce {
                        separation_velocity_m_s: v,
                        ..bounce(1e-4, 1e-4 + dur)
                    };
                    let span = arc_span(arc, &c, &b, t0);
                    if !span.ignited {
                        continue;
                    }
                    checked += 1;
                    let want = extinction_by_every_step(arc, &c, &b, t0);
                    assert_eq!(
                        span.extinguished,
                        want.is_some(),
                        "{volts} V {amps} A at {t0}"
                    );
                    assert_eq!(
                        span.end_s.to_bits(),
                        want.unwrap_or(b.close_s).to_bits(),
                        "{volts} V {amps} A at {t0}"
                    );
                }
            }
        }
        assert!(checked > 1000, "{checked} arcs");
    }

    /// On d.c. the arc also goes out where its voltage, rising with the gap, leaves the source too
    /// little to drive `I_m`: a supply a little above `V_m` starves it before the re-closure, with
    /// the energy positive and the instant the full scan's; at 120 V it burns to the re-closure.
    #[test]
    fn a_dc_arc_starved_by_its_gap_goes_out() {
        let p = ModelParams::default();
        let arc = &p.contact(crate::params::ContactKind::Rivet).arc;
        for (volts, amps, starves) in [(15.0, 20.0, true), (16.0, 5.0, true), (120.0, 12.0, false)]
        {
            let c = CircuitModel::load(&SupplyConfig::dc(volts, amps), &CircuitParams::default());
            // A 0.19 mm top: 3.4 V over the plateau.
            let b = Bounce {
                separation_velocity_m_s: 0.5,
                ..bounce(1e-4, 1.6e-3)
            };
            let span = arc_span(arc, &c, &b, 1.0);
            assert!(span.ignited, "{volts} V");
            assert_eq!(span.extinguished, starves, "{volts} V");
            assert!(span.energy_j > 0.0, "{volts} V: {}", span.energy_j);
            let want = extinction_by_every_step(arc, &c, &b, 1.0);
            assert_eq!(
                span.end_s.to_bits(),
                want.unwrap_or(b.close_s).to_bits(),
                "{volts} V"
            );
        }
    }
    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
        /// The local sine is within its bound of the source over its bracket (a 20-us scan step and
        /// the bisection inside it), early and late in a campaign, and the bound is tight enough to
        /// settle all but the last bisections.
        #[test]
        fn local_sine_is_within_its_bound(
            volts in 20.0f64..300.0,
            hz in 40.0f64..70.0,
            t0 in proptest::prop_oneof![0.0f64..10.0, 10.0f64..30_000.0],
            lo in 0.0f64..0.02,
            frac in proptest::collection::vec(0.0f64..1.0, 16),
        ) {
            let c = CircuitModel::load(&SupplyConfig::ac(volts, 10.0, hz), &CircuitParams::default());
            let hi = lo + 20e-6;
            let local = LocalSine::new(&c, t0, lo, hi).expect("a.c. into a resistance");
            for u in frac {
                let t = lo + u * (hi - lo);
                let (v, err) = local.eval(t);
                let exact = c.source_v(t0 + t);
                proptest::prop_assert!((v - exact).abs() <= err, "{} vs {} (err {})", v, exact, err);
                proptest::prop_assert!(err < 1e-6 * volts);
            }
        }
    }
}
