//! The recorder's view of the rig: the `dl1080_sim::AnalogSource` impls of [`Rig`] and
//! [`SharedRig`], with block sampling.
//!
//! A block of samples (`AnalogSource::sample_block`) looks the circuit and the contact view up once
//! when neither changes inside the block (the common case: a block spans at most a few hundred
//! microseconds), and evaluates each sample with the very expressions of [`Rig::inputs_at`], so the
//! values are bit-identical to sampling one by one. A block across a circuit change or a change of
//! view falls back to sampling one by one.

use station_time::{Duration, Instant};

use super::{after, secs, Arm, Rig, View, NOISE_PRE};
use crate::circuit::SourceRun;
use crate::event::ContactState;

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
        let mut t = t0;
        if constant {
            let mut source = SourceRun::new(&c, secs(t0), period_ns as f64 * 1e-9);
            for o in out.iter_mut() {
                let (open, loaded) = source.next_v();
                let vi = self.vi_with(&c, &view, t, || open, || loaded);
                let [a, b] = self.chain_in(&c, &view, t, vi);
                *o = [a as f32, b as f32];
                t += period;
            }
        } else {
            for o in out.iter_mut() {
                let [a, b] = self.inputs_at(t);
                *o = [a as f32, b as f32];
                t += period;
            }
        }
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
}
