//! The circuits the relays put across the contacts: signal, d.c. or a.c. load, resistance pulse.
//!
//! A [`CircuitModel`] is a Thevenin source: an instantaneous open-circuit voltage `v_s(t)` behind a series
//! resistance `r_s`. The contacts close it (current `v_s / (r_s + R_contact)`), an arc puts its
//! voltage in series, an open gap carries the whole `v_s(t)`.
//!
//! - Signal ("mechanical") circuit: 2 V open circuit, 4 mA closed: `r_s = 500 ohm`. Below the minimum
//!   arc current, so it never arcs.
//! - d.c. load: 120 V resistive, `r_s = V / I` with `I` set by the campaign. The rectified supply's
//!   ripple (100 Hz) grows with the load current; at no load the smoothing capacitor holds the peak,
//!   so the open-circuit voltage is ripple-free (and a waiting recorder sees a constant input).
//! - a.c. load: `V_rms sqrt(2) sin(2 pi f t)` from the isolating transformer, `r_s = V_rms / I_rms`; the
//!   phase is that of absolute virtual time, so the impact phase is as random as the release time.
//! - Resistance pulse: the 24 V battery through a series resistance that gives 16.4 A closed.
//!
//! ```
//! use hal_sim::circuit::{CircuitModel, SupplyConfig};
//! use hal_sim::params::CircuitParams;
//! let c = CircuitModel::load(&SupplyConfig::dc(120.0, 12.0), &CircuitParams::default());
//! assert!((c.source_v(0.0) - 120.0).abs() < 3.0);
//! assert!((c.series_ohm - 10.0).abs() < 1e-9);
//! ```
//!
//! # Contract
//! - `source_v` is a pure closed-form function of absolute time in seconds (no state, no allocation).
//! - A non-positive current or voltage in a [`SupplyConfig`] is treated as "no source" (0 V, open).

use serde::{Deserialize, Serialize};

use crate::params::CircuitParams;
use station_core::spec::SupplyType;

/// The campaign's load ("electrical") supply: the firmware's description of it.
pub use station_core::spec::Supply as SupplyConfig;

/// Which circuit the relays select (docs/architecture.md, circuit-selection table).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum CircuitKind {
    /// Load relays off: nothing across the contacts.
    None,
    /// Signal circuit (change-over 0): 2 V, 4 mA.
    Signal,
    /// Load circuit (change-over 1): the campaign's supply.
    Load,
    /// Resistance circuit (probe relay): 24 V battery pulse, four-wire volt drop on input 1.
    Resistance,
}

/// Waveform of a Thevenin source.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Waveform {
    /// No source.
    Off,
    /// Constant voltage.
    Dc {
        /// Volts.
        volts: f64,
    },
    /// Constant voltage with a cosine ripple that appears only while current flows.
    RippleDc {
        /// Mean volts.
        volts: f64,
        /// Relative ripple amplitude.
        ripple: f64,
        /// Ripple frequency, Hz.
        hz: f64,
    },
    /// Sine wave.
    Ac {
        /// Peak volts.
        peak: f64,
        /// Frequency, Hz.
        hz: f64,
    },
}

/// A Thevenin source across the contacts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CircuitModel {
    /// Which circuit this is.
    pub kind: CircuitKind,
    /// Source waveform.
    pub waveform: Waveform,
    /// Series (load) resistance, ohm.
    pub series_ohm: f64,
}

impl CircuitModel {
    /// Nothing connected.
    pub const NONE: CircuitModel = CircuitModel {
        kind: CircuitKind::None,
        waveform: Waveform::Off,
        series_ohm: 1e12,
    };

    /// The signal circuit.
    pub fn signal(p: &CircuitParams) -> CircuitModel {
        CircuitModel {
            kind: CircuitKind::Signal,
            waveform: Waveform::Dc {
                volts: p.signal_voltage_v,
            },
            series_ohm: p.signal_voltage_v / p.signal_current_a.max(1e-9),
        }
    }

    /// The campaign's load circuit.
    pub fn load(s: &SupplyConfig, p: &CircuitParams) -> CircuitModel {
        if !(s.voltage_v > 0.0 && s.current_a > 0.0) {
            return CircuitModel {
                kind: CircuitKind::Load,
                ..CircuitModel::NONE
            };
        }
        let series_ohm = s.voltage_v / s.current_a;
        let waveform = match s.kind {
            SupplyType::Dc => Waveform::RippleDc {
                volts: s.voltage_v,
                ripple: (p.dc_ripple_per_a * s.current_a).min(0.5),
                hz: p.dc_ripple_hz,
            },
            SupplyType::Ac => Waveform::Ac {
                peak: s.voltage_v * core::f64::consts::SQRT_2,
                hz: if s.frequency_hz > 0.0 {
                    s.frequency_hz
                } else {
                    50.0
                },
            },
        };
        CircuitModel {
            kind: CircuitKind::Load,
            waveform,
            series_ohm,
        }
    }

    /// The resistance-measurement battery circuit.
    pub fn resistance(p: &CircuitParams) -> CircuitModel {
        CircuitModel {
            kind: CircuitKind::Resistance,
            waveform: Waveform::Dc {
                volts: p.battery_voltage_v,
            },
            series_ohm: p.battery_voltage_v / p.battery_current_a.max(1e-9),
        }
    }

    /// Open-circuit source voltage at absolute time `t` (s), as seen across an open gap (no current).
    pub fn open_v(&self, t: f64) -> f64 {
        match self.waveform {
            Waveform::Off => 0.0,
            Waveform::Dc { volts } | Waveform::RippleDc { volts, .. } => {
                let _ = t;
                volts
            }
            Waveform::Ac { peak, hz } => peak * turns(hz * t).sin(),
        }
    }

    /// Source voltage at absolute time `t` (s) while current flows (with the loaded ripple).
    pub fn source_v(&self, t: f64) -> f64 {
        match self.waveform {
            Waveform::RippleDc { volts, ripple, hz } => {
                volts * (1.0 + ripple * turns(hz * t).cos())
            }
            _ => self.open_v(t),
        }
    }

    /// Nominal closed-circuit current magnitude (d.c. value or a.c. r.m.s.), A.
    pub fn nominal_current_a(&self) -> f64 {
        match self.waveform {
            Waveform::Off => 0.0,
            Waveform::Dc { volts } | Waveform::RippleDc { volts, .. } => volts / self.series_ohm,
            Waveform::Ac { peak, .. } => peak / core::f64::consts::SQRT_2 / self.series_ohm,
        }
    }

    /// Nominal source voltage magnitude (d.c. value or a.c. r.m.s.), V.
    pub fn nominal_voltage_v(&self) -> f64 {
        match self.waveform {
            Waveform::Off => 0.0,
            Waveform::Dc { volts } | Waveform::RippleDc { volts, .. } => volts,
            Waveform::Ac { peak, .. } => peak / core::f64::consts::SQRT_2,
        }
    }

    /// True for an alternating source.
    pub fn is_ac(&self) -> bool {
        matches!(self.waveform, Waveform::Ac { .. })
    }

    /// True when a source is connected.
    pub fn is_live(&self) -> bool {
        !matches!(self.waveform, Waveform::Off)
    }

    /// Current through the closed contacts (resistance `r_contact`) at absolute time `t`.
    pub fn closed_current_a(&self, t: f64, r_contact: f64) -> f64 {
        if !self.is_live() {
            return 0.0;
        }
        self.source_v(t) / (self.series_ohm + r_contact)
    }
}

/// The phase angle (rad, in `[0, 2 pi)`) of `cycles` whole and part periods: the whole periods are
/// dropped before the angle is formed, so the trigonometry sees a small argument however long the
/// campaign has run (no large-argument reduction, and no precision lost to it).
#[inline]
fn turns(cycles: f64) -> f64 {
    core::f64::consts::TAU * (cycles - floor(cycles))
}

/// `x.floor()`, bit for bit, without the library call `f64::floor` is on x86-64 without SSE4.1:
/// below 2^52 in magnitude the truncating conversion is exact, and a negative fraction steps
/// down one.
#[inline]
fn floor(x: f64) -> f64 {
    const EXACT: f64 = 4_503_599_627_370_496.0; // 2^52: every float at or above is whole
    if x.abs() < EXACT {
        let w = x as i64 as f64;
        if w > x {
            w - 1.0
        } else {
            w.copysign(x) // -0.0 stays -0.0
        }
    } else {
        x.floor()
    }
}

/// Instants a [`SourceRun`] advances side by side.
pub const LANES: usize = 4;

/// The source voltages of a circuit at equally spaced instants `t0 + k period`: the waveform's
/// phase advances by rotation (sines and cosines once per run, then multiply-adds per sample)
/// instead of a trigonometric call per sample. The rotation runs in [`LANES`] independent lanes,
/// lane `j` at instants `j, j + LANES, ...`, each turned by `LANES` periods a step: the lanes'
/// arithmetic vectorises and no sample waits for the one before it. Over a whole 4096-sample
/// record it stays within 1e-6 V of the directly computed value (a recorder step is 0.16 V); the
/// recorder starts a new run every block of 256 samples.
#[derive(Clone, Copy, Debug)]
pub struct SourceRun {
    waveform: Waveform,
    /// cos and sin of the phase at the next [`LANES`] instants.
    cos: [f64; LANES],
    sin: [f64; LANES],
    /// cos and sin of the phase step of one lane ([`LANES`] periods).
    step_cos: f64,
    step_sin: f64,
}

/// The phase steps of a [`SourceRun`] for one frequency and sample period: sine and cosine of one
/// period's phase advance and of [`LANES`] periods'. They cost two `sin_cos`; a caller that starts
/// many runs at the same frequency and period keeps them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Steps {
    hz: f64,
    period_s: f64,
    one: (f64, f64),
    lanes: (f64, f64),
}

impl Steps {
    /// The steps of `circuit`'s source sampled every `period_s` seconds.
    pub fn new(circuit: &CircuitModel, period_s: f64) -> Steps {
        let hz = source_hz(circuit);
        let (s1, c1) = turns(hz * period_s).sin_cos();
        let (sl, cl) = turns(hz * period_s * LANES as f64).sin_cos();
        Steps {
            hz,
            period_s,
            one: (s1, c1),
            lanes: (sl, cl),
        }
    }

    /// Whether these are the steps of `circuit`'s source sampled every `period_s` seconds.
    pub fn fit(&self, circuit: &CircuitModel, period_s: f64) -> bool {
        self.hz == source_hz(circuit) && self.period_s == period_s
    }
}

/// The frequency of a circuit's waveform, Hz (0 for a constant one).
fn source_hz(circuit: &CircuitModel) -> f64 {
    match circuit.waveform {
        Waveform::RippleDc { hz, .. } | Waveform::Ac { hz, .. } => hz,
        Waveform::Off | Waveform::Dc { .. } => 0.0,
    }
}

impl SourceRun {
    /// A run of `circuit`'s source from `t0_s` on, one instant every `period_s` (both seconds).
    pub fn new(circuit: &CircuitModel, t0_s: f64, period_s: f64) -> SourceRun {
        SourceRun::with_steps(circuit, t0_s, &Steps::new(circuit, period_s))
    }

    /// [`SourceRun::new`] with the steps given (those of the same circuit and period).
    pub fn with_steps(circuit: &CircuitModel, t0_s: f64, steps: &Steps) -> SourceRun {
        let mut run = SourceRun {
            waveform: circuit.waveform,
            cos: [1.0; LANES],
            sin: [0.0; LANES],
            step_cos: 1.0,
            step_sin: 0.0,
        };
        if steps.hz != 0.0 {
            let (s1, c1) = steps.one;
            let (s, c) = turns(steps.hz * t0_s).sin_cos();
            (run.sin[0], run.cos[0]) = (s, c);
            for j in 1..LANES {
                let (c, s) = (run.cos[j - 1], run.sin[j - 1]);
                run.cos[j] = c * c1 - s * s1;
                run.sin[j] = s * c1 + c * s1;
            }
            (run.step_sin, run.step_cos) = steps.lanes;
        }
        run
    }

    /// The open-circuit and loaded source voltages ([`CircuitModel::open_v`],
    /// [`CircuitModel::source_v`]) at the next `open.len()` instants (`loaded` as long), in order;
    /// the run goes on from there when the length is a multiple of [`LANES`].
    #[inline(always)]
    pub fn fill(&mut self, open: &mut [f64], loaded: &mut [f64]) {
        let n = open.len().min(loaded.len());
        let (open, loaded) = (&mut open[..n], &mut loaded[..n]);
        match self.waveform {
            Waveform::Off => {
                open.fill(0.0);
                loaded.fill(0.0);
            }
            Waveform::Dc { volts } => {
                open.fill(volts);
                loaded.fill(volts);
            }
            Waveform::RippleDc { volts, ripple, .. } => {
                open.fill(volts);
                self.lanes(loaded, |c, _| volts * (1.0 + ripple * c));
            }
            Waveform::Ac { peak, .. } => {
                self.lanes(loaded, |_, s| peak * s);
                open.copy_from_slice(loaded);
            }
        }
    }

    /// `out[k] = f(cos, sin)` of the phase at the `k`-th next instant, lane by lane.
    #[inline(always)]
    fn lanes(&mut self, out: &mut [f64], f: impl Fn(f64, f64) -> f64) {
        let (sc, ss) = (self.step_cos, self.step_sin);
        let mut groups = out.chunks_exact_mut(LANES);
        for g in &mut groups {
            for ((g, &c), &s) in g.iter_mut().zip(&self.cos).zip(&self.sin) {
                *g = f(c, s);
            }
            self.turn(sc, ss);
        }
        let rest = groups.into_remainder();
        for (j, o) in rest.iter_mut().enumerate() {
            *o = f(self.cos[j], self.sin[j]);
        }
        if !rest.is_empty() {
            self.turn(sc, ss);
        }
    }

    #[inline(always)]
    fn turn(&mut self, sc: f64, ss: f64) {
        for j in 0..LANES {
            let (c, s) = (self.cos[j], self.sin[j]);
            self.cos[j] = c * sc - s * ss;
            self.sin[j] = s * sc + c * ss;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn source_run_follows_the_waveform() {
        let p = CircuitParams::default();
        let ac = CircuitModel {
            kind: CircuitKind::Load,
            waveform: Waveform::Ac {
                peak: 340.0,
                hz: 46.3,
            },
            series_ohm: 10.0,
        };
        let ripple = CircuitModel {
            kind: CircuitKind::Load,
            waveform: Waveform::RippleDc {
                volts: 120.0,
                ripple: 0.05,
                hz: 100.0,
            },
            series_ohm: 10.0,
        };
        for c in [ac, ripple, CircuitModel::signal(&p), CircuitModel::NONE] {
            // a recorder record late in a long campaign, 2 us samples. The direct value itself is
            // only good to ~1e-7 V there (absolute time in f64 seconds); a recorder step is 0.16 V
            let (t0, dt) = (3_600.123_456_7, 2e-6);
            let mut run = SourceRun::new(&c, t0, dt);
            // in pieces of 256 as the recorder asks, the last one not a whole number of lanes
            let (mut opens, mut loads) = (vec![0.0; 4093], vec![0.0; 4093]);
            for (o, l) in opens.chunks_mut(256).zip(loads.chunks_mut(256)) {
                run.fill(o, l);
            }
            for k in 0..4093 {
                let t = t0 + k as f64 * dt;
                let (open, loaded) = (opens[k], loads[k]);
                assert!((open - c.open_v(t)).abs() < 1e-6, "{c:?} open at {k}");
                assert!((loaded - c.source_v(t)).abs() < 1e-6, "{c:?} loaded at {k}");
            }
        }
    }

    /// The inline floor is `f64::floor` at whole numbers, halves, their neighbours and signed
    /// zeros, both signs, up to and beyond 2^52, and at the non-finite values.
    #[test]
    fn floor_is_exact() {
        let mut xs = vec![
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            4.5e15,
            -4.5e15,
        ];
        for k in -2000..2000 {
            let x = k as f64 * 0.5;
            xs.extend([x, x.next_up(), x.next_down()]);
        }
        for e in 0..64 {
            let x = 2f64.powi(e);
            xs.extend([
                x,
                x.next_up(),
                x.next_down(),
                -x,
                -x.next_up(),
                -x.next_down(),
            ]);
        }
        for x in xs {
            assert_eq!(floor(x).to_bits(), x.floor().to_bits(), "{x:e}");
        }
    }

    #[test]
    fn signal_is_2v_4ma() {
        let c = CircuitModel::signal(&CircuitParams::default());
        assert_eq!(c.open_v(1.0), 2.0);
        assert!((c.closed_current_a(0.0, 0.0) - 0.004).abs() < 1e-12);
    }

    #[test]
    fn dc_ripple_only_under_load() {
        let p = CircuitParams::default();
        let c = CircuitModel::load(&SupplyConfig::dc(120.0, 30.0), &p);
        assert_eq!(c.open_v(0.0025), 120.0);
        let mut lo = f64::MAX;
        let mut hi = f64::MIN;
        for i in 0..100 {
            let v = c.source_v(i as f64 * 1e-4);
            lo = lo.min(v);
            hi = hi.max(v);
        }
        assert!(hi - lo > 5.0 && hi - lo < 20.0, "ripple {lo}..{hi}");
    }

    #[test]
    fn ac_peak_and_rms_current() {
        let c = CircuitModel::load(
            &SupplyConfig::ac(200.0, 16.0, 50.0),
            &CircuitParams::default(),
        );
        assert!((c.open_v(0.005) - 282.84).abs() < 0.1);
        assert!((c.nominal_current_a() - 16.0).abs() < 1e-9);
        assert!(c.is_ac());
    }

    #[test]
    fn zero_supply_is_dead() {
        let c = CircuitModel::load(&SupplyConfig::dc(0.0, 12.0), &CircuitParams::default());
        assert!(!c.is_live());
        assert_eq!(c.closed_current_a(0.0, 0.0), 0.0);
    }
}
