//! Block synthesis: the two recorder inputs at `t0 + k period` for a block of samples
//! ([`Rig::inputs_block`], the rig's `AnalogSource::sample_block`), in passes over arrays.
//!
//! A run of samples in which neither the circuit nor the contact's view changes is made in chunks of [`CHUNK`] samples, each in four
//! passes, every one a plain loop over arrays that vectorises:
//!
//! 1. the source's open-circuit and loaded voltages ([`SourceRun::fill`]: the waveform advances by
//!    rotation in independent lanes, within 1e-6 V of [`Rig::inputs_at`]'s direct value);
//! 2. the contact's voltage and current, piece by piece ([`MakeEvent::piece_at`]: closed, open, or
//!    the arc of one bounce, each up to its edge, so the bounces are searched once per piece);
//! 3. the measurement chain (divider or probe, shunt, zener clip);
//! 4. the noise, over the range of sample indices inside the make's noise window, then the
//!    conversion to `f32`.
//!
//! Each sample is given by the expressions of [`Rig::inputs_at`] with the run's source voltages. A
//! block across a circuit change or a change of view (a make's settling) is made in runs, one
//! each side of the change.

use station_time::{Duration, Instant};

use super::sample::arc_vi;
use super::{after, rel_s, secs, Rig, View, NOISE_PRE};
use crate::circuit::{CircuitKind, CircuitModel, SourceRun, Steps};
use crate::event::{ContactState, MakeEvent, Piece};
use crate::measurement::{
    divided_input, noise_pair_spread, probe_input, shunt_input, NOISE_SPREAD,
};
use crate::params::CircuitParams;

/// Samples made at a time (a multiple of the source's lanes, so a run goes on across chunks).
const CHUNK: usize = 256;

/// One chunk's working arrays, used in place: the source's open-circuit voltage, then the
/// contact's voltage, then input 1; the source's loaded voltage, then the contact's current, then
/// input 2.
struct Chunk {
    a: [f64; CHUNK],
    b: [f64; CHUNK],
    /// The source's phase steps of the last block.
    steps: Option<Steps>,
}

/// A rig's [`Chunk`], kept so that a block does not clear 4 KiB of stack before it starts. It is
/// not part of the rig's state: a clone gets fresh arrays, and it is not serialised.
pub(super) struct Scratch(core::cell::RefCell<Box<Chunk>>);

impl Default for Scratch {
    fn default() -> Self {
        Scratch(core::cell::RefCell::new(Box::new(Chunk {
            a: [0.0; CHUNK],
            b: [0.0; CHUNK],
            steps: None,
        })))
    }
}

impl Clone for Scratch {
    fn clone(&self) -> Self {
        Scratch::default()
    }
}

impl core::fmt::Debug for Scratch {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("Scratch")
    }
}

fn same_view(a: &View<'_>, b: &View<'_>) -> bool {
    match (a, b) {
        (View::Closed, View::Closed) | (View::Open, View::Open) => true,
        (View::Event(t0, e0), View::Event(t1, e1)) => t0 == t1 && core::ptr::eq(*e0, *e1),
        _ => false,
    }
}

/// The sample indices `k` (of samples at `t0_ns + k period_ns`) with time in `[from_ns, to_ns]`,
/// as a half-open range (empty when none).
fn samples_within(t0_ns: u64, period_ns: u64, from_ns: u64, to_ns: u64) -> (usize, usize) {
    if to_ns < t0_ns || to_ns < from_ns {
        return (0, 0);
    }
    let first = from_ns.saturating_sub(t0_ns).div_ceil(period_ns);
    let last = (to_ns - t0_ns) / period_ns;
    let idx = |k: u64| usize::try_from(k).unwrap_or(usize::MAX);
    (idx(first), idx(last).saturating_add(1))
}

/// The sample grid of a block: sample `k` at `t0_ns + k period_ns`.
#[derive(Clone, Copy)]
struct Grid {
    t0_ns: u64,
    period_ns: u64,
}

impl Grid {
    fn ns(&self, k: usize) -> u64 {
        self.t0_ns + self.period_ns * k as u64
    }
}

impl Rig {
    /// `out[ch][k]` = input `ch + 1` of [`Rig::inputs_at`]`(t0 + k x period_ns)` as `f32`, for
    /// `k < out[0].len()` (`out[1]` as long); see the module docs.
    pub fn inputs_block(&self, t0: Instant, period_ns: u64, out: [&mut [f32]; 2]) {
        let [o1, o2] = out;
        let n = o1.len().min(o2.len());
        let period = period_ns.max(1);
        let at = |k: usize| t0 + Duration::from_nanos(period.saturating_mul(k as u64));
        let mut k = 0;
        while k < n {
            let t = at(k);
            let (c, view) = (self.circuit_at(t), self.view_at(t));
            // the run ends at the next circuit change...
            let mut end = self
                .circuits
                .iter()
                .map(|(s, _)| *s)
                .filter(|s| *s > t)
                .min()
                .map_or(n, |s| {
                    let k_s = (s - t0).as_nanos().div_ceil(period);
                    usize::try_from(k_s).map_or(n, |k_s| k_s.clamp(k + 1, n))
                });
            // ... or at the first sample with another view: the view changes monotonically in
            // time (an earlier make, then closed, then open; never back), so bisect for it
            if !same_view(&view, &self.view_at(at(end - 1))) {
                let (mut lo, mut hi) = (k, end - 1); // same view at lo, another at hi
                while hi - lo > 1 {
                    let mid = lo + (hi - lo) / 2;
                    if same_view(&view, &self.view_at(at(mid))) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                end = hi;
            }
            let out = [&mut o1[k..end], &mut o2[k..end]];
            simd_dispatch::widest(
                #[inline(always)]
                || self.constant_block(&c, &view, t, period, out),
            );
            k = end;
        }
    }

    /// [`Rig::inputs_block`] over samples in which neither the circuit `c` nor the view changes.
    /// Inlined into [`simd_dispatch::widest`]'s copies, with the passes it calls.
    #[inline(always)]
    fn constant_block(
        &self,
        c: &CircuitModel,
        view: &View<'_>,
        t0: Instant,
        period_ns: u64,
        [o1, o2]: [&mut [f32]; 2],
    ) {
        let grid = Grid {
            t0_ns: t0.as_nanos(),
            period_ns,
        };
        // the samples in the noise window (`t + NOISE_PRE >= te && t <= settle`, as `noisy_in`)
        let noise = match view {
            View::Event(te, ev) => samples_within(
                grid.t0_ns,
                period_ns,
                te.as_nanos().saturating_sub(NOISE_PRE.as_nanos()),
                after(*te, ev.settle_s).as_nanos(),
            ),
            _ => (0, 0),
        };
        let p = &self.config.params.circuit;
        let probe = c.kind == CircuitKind::Resistance;
        let mut w = self.scratch.0.borrow_mut();
        let w = &mut **w;
        let period_s = period_ns as f64 * 1e-9;
        let steps = match w.steps {
            Some(s) if s.fit(c, period_s) => s,
            _ => *w.steps.insert(Steps::new(c, period_s)),
        };
        let mut source = SourceRun::with_steps(c, secs(t0), &steps);
        let n = o1.len();
        let mut base = 0;
        while base < n {
            let m = (n - base).min(CHUNK);
            let (v, i) = (&mut w.a[..m], &mut w.b[..m]);
            if c.is_live() {
                source.fill(v, i);
                let r = self.contact_resistance_ohm();
                match view {
                    View::Closed => state_pass(c, ContactState::Closed, r, v, i),
                    View::Open => state_pass(c, ContactState::Open, r, v, i),
                    View::Event(te, ev) => self.event_pass(c, (*te, ev), grid, base, v, i),
                }
            } else {
                v.fill(0.0);
                i.fill(0.0);
            }
            chain_pass(p, probe, v, i);
            let from = noise.0.clamp(base, base + m) - base;
            let to = noise.1.clamp(base, base + m) - base;
            self.noise_pass(p, grid, base, from..to, v, i);
            for (o, x) in o1[base..base + m].iter_mut().zip(v.iter()) {
                *o = *x as f32;
            }
            for (o, x) in o2[base..base + m].iter_mut().zip(i.iter()) {
                *o = *x as f32;
            }
            base += m;
        }
    }

    /// Pass 2 during the make event `ev` (first touch at `te`): the chunk's samples (sample `base`
    /// of the block first) piece by piece.
    #[inline(always)]
    fn event_pass(
        &self,
        c: &CircuitModel,
        (te, ev): (Instant, &MakeEvent),
        grid: Grid,
        base: usize,
        v: &mut [f64],
        i: &mut [f64],
    ) {
        let p = &self.config.params;
        let rel = |j: usize| rel_s(Instant::from_nanos(grid.ns(base + j)), te);
        let dt = grid.period_ns as f64 * 1e-9;
        let n = v.len();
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
                Piece::Fixed(st) => {
                    state_pass(c, st, ev.resistance_ohm, &mut v[k..m], &mut i[k..m])
                }
                Piece::Arc(idx) => {
                    let from_ns = grid.ns(base + k);
                    let arc = BounceArc {
                        params: &p.contact(ev.input.kind).arc,
                        bounce: &ev.train.bounces[idx],
                        sign: ev.arcs[idx].sign,
                    };
                    let exact = from_ns >= te.as_nanos()
                        && (from_ns - te.as_nanos()) + grid.period_ns * ((m - k) as u64) < 1 << 53;
                    if exact {
                        let d0 = (from_ns - te.as_nanos()) as f64;
                        let p = grid.period_ns as f64;
                        arc.pass(c, (d0, p), &mut v[k..m], &mut i[k..m]);
                    } else {
                        for j in k..m {
                            let ContactState::Arc { volts } = ev.piece_state(p, piece, rel(j))
                            else {
                                unreachable!("an arc piece is an arc")
                            };
                            (v[j], i[j]) = arc_vi(c, volts, || v[j], i[j]);
                        }
                    }
                }
            }
            k = m;
        }
    }

    /// Pass 4: the noise of the samples `range` of the chunk (sample `base` of the block first).
    #[inline(always)]
    fn noise_pass(
        &self,
        p: &CircuitParams,
        grid: Grid,
        base: usize,
        range: core::ops::Range<usize>,
        ch1: &mut [f64],
        ch2: &mut [f64],
    ) {
        // sample `base + j`'s time times NOISE_SPREAD, stepped from the range's first sample
        let mut spread = grid.ns(base + range.start).wrapping_mul(NOISE_SPREAD);
        let step = grid.period_ns.wrapping_mul(NOISE_SPREAD);
        let (ch1, ch2) = (&mut ch1[range.clone()], &mut ch2[range]);
        for (a, b) in ch1.iter_mut().zip(ch2.iter_mut()) {
            let [n1, n2] = noise_pair_spread(self.noise_key, spread);
            *a += p.ch1_noise_v * n1;
            *b += p.ch2_noise_v * n2;
            spread = spread.wrapping_add(step);
        }
    }
}

/// Sample indices as `f64`, so that a loop over a chunk takes its index from memory rather than
/// converting it (which does not vectorise).
const INDEX: [f64; CHUNK] = {
    let mut a = [0.0; CHUNK];
    let mut k = 0;
    while k < CHUNK {
        a[k] = k as f64;
        k += 1;
    }
    a
};

/// The arc of one bounce, for pass 2 over its piece.
struct BounceArc<'a> {
    params: &'a crate::params::ArcParams,
    bounce: &'a crate::mechanics::Bounce,
    sign: f64,
}

impl BounceArc<'_> {
    /// Pass 2 over the arc piece whose first sample is `d0` ns after first touch, the samples
    /// `period` ns apart (`(d0, period)`), in place as [`state_pass`]: the expressions of
    /// [`MakeEvent::piece_state`] and [`arc_vi`] written as one loop with selects, which
    /// vectorises. Sample `j`'s time `(d0 + period j) 1e-9` s is the same `f64` as the one-sample
    /// path's `(t - te) as f64 * 1e-9`, both sums being exact integers below 2^53 (the caller
    /// checks).
    #[inline(always)]
    fn pass(&self, c: &CircuitModel, (d0, period): (f64, f64), v: &mut [f64], i: &mut [f64]) {
        let b = self.bounce;
        let (speed, open_s, big_t) = (b.separation_velocity_m_s, b.open_s, b.duration_s());
        let (v_min, per_m) = (self.params.min_arc_voltage_v, self.params.arc_voltage_per_m);
        debug_assert!(v.len() <= CHUNK && i.len() == v.len(), "one chunk's piece");
        for ((v, i), &j) in v.iter_mut().zip(i.iter_mut()).zip(&INDEX) {
            let t = (d0 + period * j) * 1e-9;
            // `Bounce::gap_m`, `arc::arc_voltage`
            let tau = t - open_s;
            let outside = tau <= 0.0 || tau >= big_t || big_t <= 0.0;
            let gap = if outside {
                0.0
            } else {
                speed * tau * (1.0 - tau / big_t)
            };
            let volts = self.sign * (v_min + per_m * gap.max(0.0));
            // `arc_vi`
            let current = (*i - volts) / c.series_ohm;
            let burns = current * volts.signum() > 0.0;
            *v = if burns { volts } else { *v };
            *i = if burns { current } else { 0.0 };
        }
    }
}

/// Pass 2 with the contact in a fixed state `st` (closed-contact resistance `r`), in place: from
/// the source's open-circuit voltage `v` and loaded voltage `i` to the contact's voltage `v` and
/// current `i`.
#[inline(always)]
fn state_pass(c: &CircuitModel, st: ContactState, r: f64, v: &mut [f64], i: &mut [f64]) {
    match st {
        ContactState::Closed => {
            let total = c.series_ohm + r;
            for (v, i) in v.iter_mut().zip(i.iter_mut()) {
                *i /= total;
                *v = *i * r;
            }
        }
        ContactState::Open => i.fill(0.0),
        ContactState::Arc { volts } => {
            for (v, i) in v.iter_mut().zip(i.iter_mut()) {
                (*v, *i) = arc_vi(c, volts, || *v, *i);
            }
        }
    }
}

/// Pass 3: the measurement chain, in place: the contact's voltage `v` becomes input 1 (divided,
/// or undivided with the probe relay on) and its current `i` input 2 (shunt), both clipped:
/// [`divided_input`] or [`probe_input`], and [`shunt_input`], over the chunk.
#[inline(always)]
fn chain_pass(p: &CircuitParams, probe: bool, v: &mut [f64], i: &mut [f64]) {
    if probe {
        v.iter_mut().for_each(|v| *v = probe_input(p, *v));
    } else {
        v.iter_mut().for_each(|v| *v = divided_input(p, *v));
    }
    i.iter_mut().for_each(|i| *i = shunt_input(p, *i));
}
