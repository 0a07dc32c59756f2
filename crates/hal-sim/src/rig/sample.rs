//! The recorder's view of the rig: the contact's voltage and current and the two recorder inputs
//! at one instant ([`Rig::contact_vi`], [`Rig::inputs_at`]), how long they stay constant
//! ([`Rig::quiet_until_at`]), and the `dl1080_sim::AnalogSource` impls of [`Rig`] and
//! [`SharedRig`] (blocks of samples are made in the sibling `block` module, [`Rig::inputs_block`]).

use station_time::Instant;

use super::{after, rel_s, secs, Arm, Rig, View, NOISE_PRE};
use crate::circuit::{CircuitKind, CircuitModel};
use crate::event::ContactState;
use crate::measurement::{divided_input, noise_pair, probe_input, shunt_input};

impl Rig {
    fn state_in(&self, view: &View<'_>, t: Instant) -> (ContactState, f64) {
        match view {
            View::Closed => (ContactState::Closed, self.contact_resistance_ohm()),
            View::Open => (ContactState::Open, self.contact_resistance_ohm()),
            View::Event(t0, ev) => (
                ev.contact_at(&self.config.params, rel_s(t, *t0)),
                ev.resistance_ohm,
            ),
        }
    }

    fn vi_in(&self, c: &CircuitModel, view: &View<'_>, t: Instant) -> (f64, f64) {
        let ts = secs(t);
        self.vi_with(c, view, t, || c.open_v(ts), || c.source_v(ts))
    }

    /// [`Rig::vi_in`] with the source's open-circuit and loaded voltage at `t` given (each asked for
    /// only when the contact's state needs it).
    #[inline(always)]
    fn vi_with(
        &self,
        c: &CircuitModel,
        view: &View<'_>,
        t: Instant,
        open_v: impl FnOnce() -> f64,
        source_v: impl FnOnce() -> f64,
    ) -> (f64, f64) {
        if !c.is_live() {
            return (0.0, 0.0);
        }
        let (state, r) = self.state_in(view, t);
        match state {
            ContactState::Closed => {
                let i = source_v() / (c.series_ohm + r);
                (i * r, i)
            }
            ContactState::Open => (open_v(), 0.0),
            ContactState::Arc { volts } => arc_vi(c, volts, open_v, source_v()),
        }
    }

    /// Contact voltage and current at `t` (true values, before the measurement chain).
    pub fn contact_vi(&self, t: Instant) -> (f64, f64) {
        self.vi_in(&self.circuit_at(t), &self.view_at(t), t)
    }

    fn noisy_in(view: &View<'_>, t: Instant) -> bool {
        match view {
            View::Event(t0, ev) => t + NOISE_PRE >= *t0 && t <= after(*t0, ev.settle_s),
            _ => false,
        }
    }

    /// The two recorder inputs at `t`, V: input 1 (divided contact voltage, or the four-wire drop with
    /// the probe relay on), input 2 (shunt).
    pub fn inputs_at(&self, t: Instant) -> [f64; 2] {
        self.inputs_in(&self.circuit_at(t), &self.view_at(t), t)
    }

    /// [`Rig::inputs_at`] with the circuit and the view in force at `t` already looked up.
    #[inline(always)]
    fn inputs_in(&self, c: &CircuitModel, view: &View<'_>, t: Instant) -> [f64; 2] {
        let vi = self.vi_in(c, view, t);
        self.chain_in(c, view, t, vi)
    }

    /// The measurement chain and the noise: the two recorder inputs for contact voltage and current
    /// `(v, i)` at `t`.
    #[inline(always)]
    fn chain_in(
        &self,
        c: &CircuitModel,
        view: &View<'_>,
        t: Instant,
        (v, i): (f64, f64),
    ) -> [f64; 2] {
        let p = &self.config.params.circuit;
        let mut ch1 = if c.kind == CircuitKind::Resistance {
            probe_input(p, v)
        } else {
            divided_input(p, v)
        };
        let mut ch2 = shunt_input(p, i);
        if Self::noisy_in(view, t) {
            let [n1, n2] = noise_pair(self.noise_key, t.as_nanos());
            ch1 += p.ch1_noise_v * n1;
            ch2 += p.ch2_noise_v * n2;
        }
        [ch1, ch2]
    }
}

impl Rig {
    /// End of the span from `t` over which both inputs are constant (`t` itself if they vary now).
    pub fn quiet_until_at(&self, t: Instant) -> Instant {
        // The next scheduled change of the contact or of the noise window.
        let view = self.view_at(t);
        let next = match view {
            View::Event(t0, ev) => {
                let start = t0.saturating_sub(NOISE_PRE);
                if t < start {
                    start
                } else if t > after(t0, ev.settle_s) {
                    Instant::MAX
                } else {
                    return t;
                }
            }
            View::Closed => match &self.arm {
                Arm::Lifted { open_at, .. } if t < *open_at => *open_at,
                Arm::Lifted { on_at, .. } if t < *on_at => *on_at,
                _ => Instant::MAX,
            },
            View::Open => Instant::MAX,
        };
        // A later circuit change in the history (sampling in the past).
        let (c, later) = self.circuit_span_at(t);
        let next = later.map_or(next, |l| next.min(l));
        if !c.is_live() {
            return next;
        }
        let closed = matches!(self.state_in(&view, t).0, ContactState::Closed);
        let varies = match c.waveform {
            crate::circuit::Waveform::Ac { .. } => true,
            crate::circuit::Waveform::RippleDc { ripple, .. } => closed && ripple > 0.0,
            _ => false,
        };
        if varies {
            t
        } else {
            next
        }
    }
}

impl Rig {
    /// The circuit in force at `t` ([`Rig::circuit_at`]) and the first change of circuit after
    /// `t` in the history, in one pass from the newest entry back (the history is in time order,
    /// so the changes after `t` are its tail).
    fn circuit_span_at(&self, t: Instant) -> (CircuitModel, Option<Instant>) {
        let mut later = None;
        for (since, c) in self.circuits.iter().rev() {
            if *since <= t {
                return (*c, later);
            }
            later = Some(*since);
        }
        let first = self.circuits.front().map_or(CircuitModel::NONE, |c| c.1);
        (first, later)
    }
}

/// Contact voltage and current across an arc of signed voltage `volts` (as in `Rig::vi_with`): the
/// arc holds while the source drives current through it in its direction, else the gap is open.
/// `open` is asked for only when the gap is open (an a.c. open-circuit voltage costs a sine).
#[inline(always)]
pub(super) fn arc_vi(
    c: &CircuitModel,
    volts: f64,
    open: impl FnOnce() -> f64,
    loaded: f64,
) -> (f64, f64) {
    let i = (loaded - volts) / c.series_ohm;
    if i * volts.signum() > 0.0 {
        (volts, i)
    } else {
        (open(), 0.0)
    }
}

impl Rig {
    /// End of the span from `t` over which input `ch` is constant and both inputs stay within the
    /// recorder's protection limit (`dl1080_sim::AnalogSource::steady_until`): for the current
    /// input, while no current flows and no noise is on (the contact open before a make's noise
    /// window and its pre-strike, or open with no make to come), provided the zener clip is within
    /// the limit; `t` otherwise.
    pub fn steady_until_at(&self, t: Instant, ch: usize) -> Instant {
        let clip_v = self.config.params.circuit.clip_v;
        if ch != 1 || clip_v.is_nan() || clip_v > f64::from(dl1080_sim::panel::INPUT_LIMIT_V) {
            return t;
        }
        let end = match self.view_at(t) {
            View::Open => Instant::MAX,
            View::Event(te, ev) => {
                let noise = te.saturating_sub(NOISE_PRE);
                let end = ev
                    .prestrike
                    .map_or(noise, |ps| noise.min(after(te, ps.start_s)));
                if t >= end {
                    return t;
                }
                end
            }
            View::Closed => return t,
        };
        // a later circuit change in the history ends it too
        self.circuits
            .iter()
            .map(|c| c.0)
            .filter(|s| *s > t)
            .fold(end, Instant::min)
    }
}

impl dl1080_sim::AnalogSource for Rig {
    fn sample(&self, t: Instant) -> [f32; 2] {
        let [a, b] = self.inputs_at(t);
        [a as f32, b as f32]
    }
    fn quiet_until(&self, t: Instant) -> Instant {
        self.quiet_until_at(t)
    }
    fn steady_until(&self, t: Instant, ch: usize) -> Instant {
        self.steady_until_at(t, ch)
    }
    fn sample_block(&self, t0: Instant, period_ns: u64, out: [&mut [f32]; 2]) {
        self.inputs_block(t0, period_ns, out)
    }
    fn revision(&self) -> Option<u64> {
        Some(Rig::revision(self))
    }
}

/// A cheap shared handle to a [`Rig`]: the pins and the recorder hold clones of it.
#[derive(Clone, Debug)]
pub struct SharedRig(pub std::rc::Rc<std::cell::RefCell<Rig>>);

impl SharedRig {
    /// Wrap a rig.
    pub fn new(rig: Rig) -> Self {
        SharedRig(std::rc::Rc::new(std::cell::RefCell::new(rig)))
    }
}

impl dl1080_sim::AnalogSource for SharedRig {
    fn sample(&self, t: Instant) -> [f32; 2] {
        let [a, b] = self.0.borrow().inputs_at(t);
        [a as f32, b as f32]
    }
    fn quiet_until(&self, t: Instant) -> Instant {
        self.0.borrow().quiet_until_at(t)
    }
    fn steady_until(&self, t: Instant, ch: usize) -> Instant {
        self.0.borrow().steady_until_at(t, ch)
    }
    fn sample_block(&self, t0: Instant, period_ns: u64, out: [&mut [f32]; 2]) {
        self.0.borrow().inputs_block(t0, period_ns, out)
    }
    fn revision(&self) -> Option<u64> {
        Some(self.0.borrow().revision())
    }
}

#[cfg(test)]
mod tests {
    use super::super::{RigConfig, RigOutputs};
    use super::*;
    use proptest::prelude::*;
    use station_time::Duration;

    proptest! {
        /// The one-pass circuit look-up gives what the full scan of the history it replaces gave:
        /// the earliest change after `t` and the circuit in force at `t`.
        #[test]
        fn circuit_span_matches_the_full_scan(
            steps in proptest::collection::vec((0u64..5_000, 0u8..16), 1..40),
            probes in proptest::collection::vec(0u64..250_000, 1..20),
        ) {
            let mut rig = Rig::new(RigConfig::default(), 7);
            let mut now = Instant::ZERO;
            for (dt, bits) in steps {
                now += Duration::from_micros(dt);
                let out = RigOutputs {
                    solenoid: bits & 1 != 0,
                    load: bits & 2 != 0,
                    changeover: bits & 4 != 0,
                    probe: bits & 8 != 0,
                };
                rig.set_outputs(now, out);
            }
            for p in probes {
                let t = Instant::ZERO + Duration::from_micros(p);
                let later = rig.circuits.iter().map(|c| c.0).filter(|s| *s > t).min();
                let (c, got) = rig.circuit_span_at(t);
                prop_assert_eq!(got, later);
                prop_assert!(c == rig.circuit_at(t));
            }
        }
    }
}
