//! The recorder's view of the rig: the `dl1080_sim::AnalogSource` impls of [`Rig`] and
//! [`SharedRig`], with block sampling.
//!
//! A block of samples (`AnalogSource::sample_block`) looks the circuit and the contact view up once
//! when neither changes inside the block (the common case: a block spans at most a few hundred
//! microseconds) and advances the source's waveform by rotation over the block
//! ([`crate::circuit::SourceRun`], within 1e-6 V of [`Rig::inputs_at`]'s direct value). During a
//! make the block is walked piece by piece ([`crate::event::MakeEvent::piece_at`]: closed, open,
//! or the arc of one bounce, each up to its edge), so the bounces are searched once per piece, not
//! at every sample; the noise window is a range of sample indices. The contact's state, the
//! measurement chain and the noise are evaluated with the very expressions of [`Rig::inputs_at`].
//! A block across a circuit change or a change of view falls back to sampling one by one. The
//! contact's voltage and current and the two recorder inputs at one instant are here too.

use station_time::{Duration, Instant};

use super::{after, rel_s, secs, Arm, Rig, View, NOISE_PRE};
use crate::circuit::SourceRun;
use crate::circuit::{CircuitKind, CircuitModel};
use crate::event::{ContactState, MakeEvent, Piece};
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

    fn state_at(&self, t: Instant) -> (ContactState, f64) {
        self.state_in(&self.view_at(t), t)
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

fn same_view(a: &View<'_>, b: &View<'_>) -> bool {
    match (a, b) {
        (View::Closed, View::Closed) | (View::Open, View::Open) => true,
        (View::Event(t0, e0), View::Event(t1, e1)) => t0 == t1 && core::ptr::eq(*e0, *e1),
        _ => false,
    }
}

impl Rig {
    /// End of the span from `t` over which both inputs are constant (`t` itself if they vary now).
    pub fn quiet_until_at(&self, t: Instant) -> Instant {
        // The next scheduled change of the contact or of the noise window.
        let next = match self.view_at(t) {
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
        let next = self
            .circuits
            .iter()
            .map(|c| c.0)
            .filter(|s| *s > t)
            .fold(next, Instant::min);
        let c = self.circuit_at(t);
        if !c.is_live() {
            return next;
        }
        let closed = matches!(self.state_at(t).0, ContactState::Closed);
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

    /// `out[k] = inputs_at(t0 + k x period_ns)` as `f32`, bit for bit (see the module docs).
    pub fn inputs_block(&self, t0: Instant, period_ns: u64, out: &mut [[f32; 2]]) {
        let Some(last) = out.len().checked_sub(1) else {
            return;
        };
        let period = Duration::from_nanos(period_ns);
        let t_last = t0 + Duration::from_nanos(period_ns.saturating_mul(last as u64));
        let c = self.circuit_at(t0);
        let view = self.view_at(t0);
        // The view changes monotonically in time (an earlier make, then closed, then open), so equal
        // views at both ends hold in between.
        let constant = !self.circuits.iter().any(|(s, _)| *s > t0 && *s <= t_last)
            && same_view(&view, &self.view_at(t_last));
        if constant {
            let mut source = SourceRun::new(&c, secs(t0), period_ns as f64 * 1e-9);
            self.constant_block(&c, &view, t0, period_ns, &mut source, out);
        } else {
            let mut t = t0;
            for o in out.iter_mut() {
                let [a, b] = self.inputs_at(t);
                *o = [a as f32, b as f32];
                t += period;
            }
        }
    }
}

/// The measurement chain and the noise window over one block: turns the contact's voltage and
/// current at sample `k` into the two recorder inputs, as [`Rig::inputs_at`] does.
struct BlockChain<'a> {
    p: &'a crate::params::CircuitParams,
    probe: bool,
    /// The samples in the noise window (`t + NOISE_PRE >= te && t <= settle`, as `noisy_in`): from
    /// `noise_from` to `noise_to`, both included (none when `noise_from > noise_to`).
    noise_from: usize,
    noise_to: usize,
    noise_key: u64,
    t0_ns: u64,
    period_ns: u64,
}

impl BlockChain<'_> {
    #[inline(always)]
    fn put(&self, out: &mut [[f32; 2]], k: usize, v: f64, i: f64) {
        let p = self.p;
        let mut ch1 = if self.probe {
            probe_input(p, v)
        } else {
            divided_input(p, v)
        };
        let mut ch2 = shunt_input(p, i);
        if k >= self.noise_from && k <= self.noise_to {
            let tn = self.t0_ns + self.period_ns * k as u64;
            let [n1, n2] = noise_pair(self.noise_key, tn);
            ch1 += p.ch1_noise_v * n1;
            ch2 += p.ch2_noise_v * n2;
        }
        out[k] = [ch1 as f32, ch2 as f32];
    }
}

/// The sample indices `k` (of samples at `t0_ns + k period_ns`) with time in `[from_ns, to_ns]`.
fn samples_within(t0_ns: u64, period_ns: u64, from_ns: u64, to_ns: u64) -> (usize, usize) {
    if to_ns < t0_ns || to_ns < from_ns {
        return (1, 0);
    }
    let first = from_ns.saturating_sub(t0_ns).div_ceil(period_ns);
    let last = (to_ns - t0_ns) / period_ns;
    let idx = |k: u64| usize::try_from(k).unwrap_or(usize::MAX);
    (idx(first), idx(last))
}

impl Rig {
    /// [`Rig::inputs_block`] over samples in which neither the circuit `c` nor the view changes:
    /// the contact's voltage and current piece by piece (the state is found once per piece, not
    /// searched at every sample), each through the measurement chain and the noise as it is
    /// formed. The same expressions, in the same order, as [`Rig::inputs_at`] with `source`'s
    /// voltages.
    fn constant_block(
        &self,
        c: &CircuitModel,
        view: &View<'_>,
        t0: Instant,
        period_ns: u64,
        source: &mut SourceRun,
        out: &mut [[f32; 2]],
    ) {
        let (noise_from, noise_to) = match view {
            View::Event(te, ev) => samples_within(
                t0.as_nanos(),
                period_ns,
                te.as_nanos().saturating_sub(NOISE_PRE.as_nanos()),
                after(*te, ev.settle_s).as_nanos(),
            ),
            _ => (1, 0),
        };
        let chain = BlockChain {
            p: &self.config.params.circuit,
            probe: c.kind == CircuitKind::Resistance,
            noise_from,
            noise_to,
            noise_key: self.noise_key,
            t0_ns: t0.as_nanos(),
            period_ns,
        };
        let n = out.len();
        if !c.is_live() {
            (0..n).for_each(|k| chain.put(out, k, 0.0, 0.0));
            return;
        }
        let r = self.contact_resistance_ohm();
        match view {
            View::Closed => fill_state(c, ContactState::Closed, r, source, &chain, out, 0..n),
            View::Open => fill_state(c, ContactState::Open, r, source, &chain, out, 0..n),
            View::Event(te, ev) => self.fill_event(c, (*te, ev), source, &chain, out),
        }
    }

    /// The samples of `out` during the make event `ev` (first touch at `te`), piece by piece.
    fn fill_event(
        &self,
        c: &CircuitModel,
        (te, ev): (Instant, &MakeEvent),
        source: &mut SourceRun,
        chain: &BlockChain<'_>,
        out: &mut [[f32; 2]],
    ) {
        let p = &self.config.params;
        let rel = |k: usize| {
            rel_s(
                Instant::from_nanos(chain.t0_ns + chain.period_ns * k as u64),
                te,
            )
        };
        let dt = chain.period_ns as f64 * 1e-9;
        let n = out.len();
        let mut k = 0;
        while k < n {
            let (piece, edge) = ev.piece_at(p, rel(k));
            // The piece ends at the first sample at or after its edge: estimated, then made exact.
            let ahead = ((edge - rel(k)) / dt).ceil();
            let mut m = if ahead < (n - k) as f64 {
                k + (ahead as usize).max(1)
            } else {
                n
            };
            while m > k + 1 && rel(m - 1) >= edge {
                m -= 1;
            }
            while m < n && rel(m) < edge {
                m += 1;
            }
            match piece {
                Piece::Fixed(st) => fill_state(c, st, ev.resistance_ohm, source, chain, out, k..m),
                Piece::Arc(_) => {
                    for j in k..m {
                        let (open, loaded) = source.next_v();
                        let ContactState::Arc { volts } = ev.piece_state(p, piece, rel(j)) else {
                            unreachable!("an arc piece is an arc")
                        };
                        let (v, i) = arc_vi(c, volts, || open, loaded);
                        chain.put(out, j, v, i);
                    }
                }
            }
            k = m;
        }
    }
}

/// The samples `range` of `out` with the contact in a fixed state `st` (closed-contact
/// resistance `r`), with `source`'s voltages.
#[inline(always)]
fn fill_state(
    c: &CircuitModel,
    st: ContactState,
    r: f64,
    source: &mut SourceRun,
    chain: &BlockChain<'_>,
    out: &mut [[f32; 2]],
    range: core::ops::Range<usize>,
) {
    match st {
        ContactState::Closed => {
            for k in range {
                let (_, loaded) = source.next_v();
                let i = loaded / (c.series_ohm + r);
                chain.put(out, k, i * r, i);
            }
        }
        ContactState::Open => {
            for k in range {
                chain.put(out, k, source.next_v().0, 0.0);
            }
        }
        ContactState::Arc { volts } => {
            for k in range {
                let (open, loaded) = source.next_v();
                let (v, i) = arc_vi(c, volts, || open, loaded);
                chain.put(out, k, v, i);
            }
        }
    }
}

/// Contact voltage and current across an arc of signed voltage `volts` (as in `Rig::vi_with`): the
/// arc holds while the source drives current through it in its direction, else the gap is open.
/// `open` is asked for only when the gap is open (an a.c. open-circuit voltage costs a sine).
#[inline(always)]
fn arc_vi(c: &CircuitModel, volts: f64, open: impl FnOnce() -> f64, loaded: f64) -> (f64, f64) {
    let i = (loaded - volts) / c.series_ohm;
    if i * volts.signum() > 0.0 {
        (volts, i)
    } else {
        (open(), 0.0)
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
    fn sample_block(&self, t0: Instant, period_ns: u64, out: &mut [[f32; 2]]) {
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
    fn sample_block(&self, t0: Instant, period_ns: u64, out: &mut [[f32; 2]]) {
        self.0.borrow().inputs_block(t0, period_ns, out)
    }
    fn revision(&self) -> Option<u64> {
        Some(self.0.borrow().revision())
    }
}
