//! The integration loop of the post-impact motion: steps, the contacts' openings and closings located
//! on the dense output, the peak gaps, the trajectory samples and the energy book.

use super::{Blade, BounceError, BounceSample, EnergyBook, Interval, Intervals, PostImpact, H_MAX};
use crate::dopri::{Dopri5, Tolerance};

/// Trajectory sample interval, s.
const SAMPLE_DT: f64 = 5e-6;
/// Step attempts before the integrator is taken to have stalled (a run takes about 1,200).
const MAX_TRIES: u32 = 200_000;
/// Interior points per step at which the peak gaps are read.
const PEAK_POINTS: usize = 4;

/// A contact's open/closed state and the interval being built.
struct Contact {
    open: Option<Interval>,
    done: Intervals,
    peak: f64,
}

impl Contact {
    fn new() -> Self {
        Contact {
            open: None,
            done: Intervals::default(),
            peak: 0.0,
        }
    }

    /// Updates the state with the gap at `t`; `t_cross` is where the gap changed sign.
    fn update(&mut self, gap: f64, t_cross: f64) {
        match (&mut self.open, gap > 0.0) {
            (None, true) => {
                self.open = Some(Interval {
                    open_s: t_cross,
                    close_s: t_cross,
                    peak_gap_m: gap,
                })
            }
            (Some(iv), false) => {
                iv.close_s = t_cross.max(iv.open_s);
                let done = *iv;
                self.done.push(done);
                self.open = None;
            }
            _ => {}
        }
        self.watch(gap);
    }

    fn watch(&mut self, gap: f64) {
        if let Some(iv) = &mut self.open {
            iv.peak_gap_m = iv.peak_gap_m.max(gap);
        }
        self.peak = self.peak.max(gap);
    }

    fn finish(&mut self, t_end: f64) {
        if let Some(mut iv) = self.open.take() {
            iv.close_s = t_end;
            self.done.push(iv);
        }
    }

    fn is_open(&self) -> bool {
        self.open.is_some()
    }
}

/// Time in the last step where `gap(dense(t))` changes sign, by bisection.
fn crossing(integ: &Dopri5<7>, gap: &dyn Fn(&[f64; 7]) -> f64, was_open: bool) -> f64 {
    let (mut lo, mut hi) = (integ.t_prev(), integ.t());
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if (gap(&integ.dense(mid)) > 0.0) == was_open {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-13 {
            break;
        }
    }
    hi
}

fn tolerance(b: &Blade) -> Tolerance<7> {
    let rtol = b.p.rtol;
    let ke = 0.5 * b.sw.blade_inertia_kg_m2 * 1e4;
    let gap = 1e-6;
    Tolerance {
        rtol,
        atol: [
            rtol * gap * 10.0,
            rtol * gap * 1e3,
            rtol * 0.1,
            rtol * 10.0,
            rtol * ke,
            rtol * ke,
            rtol * ke,
        ],
    }
}

/// Both contacts' state during the integration.
struct Watch<'a> {
    b: &'a Blade,
    pivot: Contact,
    main: Contact,
    main_touched: bool,
    separation: Option<f64>,
}

impl Watch<'_> {
    fn pivot_gap(z: &[f64; 7]) -> f64 {
        z[0]
    }

    fn main_gap(&self, z: &[f64; 7]) -> f64 {
        (z[0] - self.b.y0) - self.b.sw.contact_arm_m * z[1]
    }
}

/// The peak gaps inside the last step, and the openings and closings at its end.
fn watch_step(integ: &Dopri5<7>, s: &mut Watch) {
    for i in 1..=PEAK_POINTS {
        let t = integ.t_prev() + (integ.t() - integ.t_prev()) * i as f64 / PEAK_POINTS as f64;
        let z = integ.dense(t);
        s.pivot.watch(Watch::pivot_gap(&z));
        if s.main_touched {
            let g = s.main_gap(&z);
            s.main.watch(g);
        }
    }
    let z = *integ.y();
    let pg = Watch::pivot_gap(&z);
    if (pg > 0.0) != s.pivot.is_open() {
        let tc = crossing(integ, &Watch::pivot_gap, s.pivot.is_open());
        if s.separation.is_none() && pg > 0.0 {
            s.separation = Some(tc);
        }
        s.pivot.update(pg, tc);
    }
    let mg = s.main_gap(&z);
    if !s.main_touched {
        s.main_touched = mg < 0.0;
    } else if (mg > 0.0) != s.main.is_open() {
        let main_gap = |z: &[f64; 7]| s.main_gap(z);
        let tc = crossing(integ, &main_gap, s.main.is_open());
        s.main.update(mg, tc);
    }
}

/// Why the step size underflowed at the integrator's state: the blade leaving the plunger's reach
/// (its geometry ends within a nanosecond's motion ahead), or a stall.
fn why_stalled(b: &Blade, integ: &Dopri5<7>) -> BounceError {
    let (t, z) = (integ.t(), integ.y());
    let dt = 1e-9;
    match b.plunger(t + dt, z[1] + z[3] * dt, z[0] + z[2] * dt) {
        Err(BounceError::Geometry) => BounceError::Thrown { t_s: t },
        _ => BounceError::Solver,
    }
}

pub(super) fn integrate(
    b: &Blade,
    z0: [f64; 7],
    observe: &mut dyn FnMut(&BounceSample),
) -> Result<PostImpact, BounceError> {
    let f = |t: f64, z: &[f64; 7]| b.deriv(t, z);
    let mut integ = Dopri5::new(0.0, z0, 1e-7, &f)?;
    let tol = tolerance(b);
    let mut s = Watch {
        b,
        pivot: Contact::new(),
        main: Contact::new(),
        main_touched: false,
        separation: None,
    };
    let mut steps = 0u32;
    let mut next_sample = 0.0;
    let window = b.p.window_s;
    let mut tries = 0u32;
    while integ.t() < window {
        tries += 1;
        if tries > MAX_TRIES {
            return Err(BounceError::Solver);
        }
        let rest = window - integ.t();
        if rest < 1e-12 {
            break;
        }
        let h = integ.next_h().min(H_MAX).min(rest);
        match integ.step(h, &tol, &f) {
            Err(_) => return Err(why_stalled(b, &integ)),
            Ok(false) => continue,
            Ok(true) => steps += 1,
        }
        while next_sample <= integ.t() {
            observe(&b.sample(next_sample, &integ.dense(next_sample)));
            next_sample += SAMPLE_DT;
        }
        let z = *integ.y();
        if !z.iter().all(|v| v.is_finite()) {
            return Err(BounceError::Solver);
        }
        watch_step(&integ, &mut s);
    }
    let Watch {
        mut pivot,
        mut main,
        separation,
        ..
    } = s;
    pivot.finish(integ.t());
    main.finish(integ.t());
    let z = *integ.y();
    let energy = EnergyBook {
        initial_j: b.energy(&z0),
        plunger_work_j: z[4],
        pivot_loss_j: z[5],
        main_loss_j: z[6],
        final_j: b.energy(&z),
    };
    Ok(PostImpact {
        pivot: pivot.done,
        main: main.done,
        pivot_separation_s: separation,
        pivot_lift_m: pivot.peak.max(0.0),
        main_lift_m: main.peak.max(0.0),
        energy,
        steps,
    })
}
