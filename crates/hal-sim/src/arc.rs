//! The arc at make: voltage, current, extinction, energy, pre-strike (thesis 2.3, 2.4.5, 5.2.3).
//!
//! When loaded contacts part during a bounce an arc is drawn if the current exceeds the minimum arc
//! current `I_m`. Its voltage is the minimum arc voltage plus a rise with the gap,
//! `V_arc = V_m + g * gap` (14 V plateau for Ag/Ni rivets, 15 V for the pivot; film 6 reached 16.24 V
//! at the 0.122 mm top of its first bounce), and the current is what the circuit leaves,
//! `i = (v_s(t) - sgn(i) V_arc) / R_s`. On d.c. at 120 V the arc burns until the contacts re-close;
//! on a.c. it goes out when `|i|` falls below `I_m` near a current zero, after which the gap holds the
//! supply voltage (no re-strike at these voltages and gaps). A pre-strike arc (breakdown of the
//! closing gap or vaporised asperities) may burn for a few microseconds before the first touch.
//!
//! The arc energy `E = int v i dt` (eq. 2.10) is integrated by Gauss-Legendre quadrature over each
//! arcing interval (closed form integrand: parabolic gap, sinusoidal ripple or a.c. source).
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

/// Arc voltage at a gap of `gap_m` metres, V.
pub fn arc_voltage(p: &ArcParams, gap_m: f64) -> f64 {
    p.min_arc_voltage_v + p.arc_voltage_per_m * gap_m.max(0.0)
}

/// Whether an arc is drawn when contacts carrying `circuit` part at absolute time `t_abs`, and its
/// current magnitude at that instant (0 if none).
pub fn ignition_current(p: &ArcParams, circuit: &CircuitModel, t_abs: f64) -> f64 {
    if circuit.kind != CircuitKind::Load || !circuit.is_live() {
        return 0.0;
    }
    let i = circuit.source_v(t_abs) / circuit.series_ohm;
    let drive = (circuit.source_v(t_abs).abs() - p.min_arc_voltage_v) / circuit.series_ohm;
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
    /// End of the arc, s since first touch: the re-closure, or the a.c. extinction.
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
    let v = arc_voltage(p, b.gap_m(t));
    (circuit.source_v(t0_abs + t) - sign * v) / circuit.series_ohm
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

/// An upper bound of how fast the arc current of bounce `b` on the a.c. `circuit` can change, A/s
/// (infinite, so nothing is skipped, when the circuit is not a.c. or the bound is not finite).
fn ac_current_slope(p: &ArcParams, circuit: &CircuitModel, b: &Bounce) -> f64 {
    let Waveform::Ac { peak, hz } = circuit.waveform else {
        return f64::INFINITY;
    };
    let slope = (peak.abs() * core::f64::consts::TAU * hz.abs()
        + p.arc_voltage_per_m.abs() * b.separation_velocity_m_s.abs())
        / circuit.series_ohm.abs();
    if slope.is_finite() && slope > 0.0 {
        slope
    } else {
        f64::INFINITY
    }
}

/// The extinction between a burning instant `lo` and a later one `hi` that is not: 30 bisections,
/// the first instant found not burning.
fn extinction_between(mut lo: f64, mut hi: f64, burning: impl Fn(f64) -> bool) -> f64 {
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

/// Work out the arc of bounce `b` carrying `circuit` (absolute time of first touch `t0_abs`).
pub fn arc_span(p: &ArcParams, circuit: &CircuitModel, b: &Bounce, t0_abs: f64) -> ArcSpan {
    let i0 = ignition_current(p, circuit, t0_abs + b.open_s);
    if i0 <= 0.0 {
        return ArcSpan {
            end_s: b.open_s,
            ..ArcSpan::default()
        };
    }
    let sign = if circuit.source_v(t0_abs + b.open_s) >= 0.0 {
        1.0
    } else {
        -1.0
    };
    let mut end = b.close_s;
    let mut extinguished = false;
    if circuit.is_ac() {
        // Scan for the current falling below I_m, then bisect.
        let margin =
            |t: f64| sign * arc_current(p, circuit, b, sign, t, t0_abs) - p.min_arc_current_a;
        let burning = |t: f64| margin(t) >= 0.0;
        // The current cannot fall faster than the wave's slope plus the arc voltage's rise with
        // the gap (at most its slope times the separation speed), over R: a step whose current is
        // well above I_m proves the steps it cannot reach I_m in burning, so they are not
        // evaluated (their times are still formed one by one; the outcome is the same).
        let fall_rate = ac_current_slope(p, circuit, b);
        let mut proven_until = f64::NEG_INFINITY;
        let step = 20e-6;
        let mut lo = b.open_s;
        let mut t = b.open_s + step;
        while t < b.close_s {
            let burns = t < proven_until || {
                let m = margin(t);
                proven_until = t + 0.5 * m / fall_rate;
                m >= 0.0
            };
            if !burns {
                end = extinction_between(lo, t, burning);
                extinguished = true;
                break;
            }
            lo = t;
            t += step;
        }
        if !extinguished && !burning(b.close_s - 1e-9) {
            end = b.close_s - 1e-9;
            extinguished = true;
        }
    }
    let energy_j = integrate(b.open_s, end, 0.5e-3, |t| {
        let v = arc_voltage(p, b.gap_m(t));
        let i = sign * (circuit.source_v(t0_abs + t) - sign * v) / circuit.series_ohm;
        v * i.max(0.0)
    });
    let t_peak = if end >= 0.5 * (b.open_s + b.close_s) {
        0.5 * (b.open_s + b.close_s)
    } else {
        end
    };
    ArcSpan {
        ignited: true,
        sign,
        end_s: end,
        extinguished,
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
    let energy_j = integrate(-len, 0.0, 1e-3, |t| {
        let i =
            sign * (circuit.source_v(t0_abs + t) - sign * p.min_arc_voltage_v) / circuit.series_ohm;
        p.min_arc_voltage_v * i.max(0.0)
    });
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

    /// The extinction the a.c. scan finds, evaluating every step (the scan before steps were
    /// skipped): the first 20-us step that is not burning, then the same bisection.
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
                return Some(extinction_between(lo, t, burning));
            }
            lo = t;
            t += 20e-6;
        }
        None
    }

    /// Skipping the steps the current's slope proves burning finds the very extinction the
    /// step-by-step scan finds, over supplies, currents, phases and bounce shapes.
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
                let t0 = 1.0 + k as f64 * 0.000_37;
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
                    match extinction_by_every_step(arc, &c, &b, t0) {
                        Some(end) => {
                            assert!(span.extinguished);
                            assert_eq!(
                                span.end_s.to_bits(),
                                end.to_bits(),
                                "{volts} V {amps} A at {t0}"
                            );
                        }
                        None => {
                            assert!(span.end_s >= b.close_s - 1e-9, "{volts} V {amps} A at {t0}")
                        }
                    }
                }
            }
        }
        assert!(checked > 1000, "{checked} arcs");
    }
}
