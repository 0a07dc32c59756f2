//! The first, table-driven implementation of the make analysis, kept for tests: the vectorised
//! implementation must give exactly the same results on any stores.
#![allow(clippy::all)]

use super::levels::{abs, centred, Linear};
use super::{
    touch_in_dip, validate_settings, AnalysisConfig, InvalidConfig, MakeAnalysis, OpStatus,
    SupplyKind,
};
use crate::capture::{Channel, Settings, SAMPLES};
use crate::time::Duration;

const CLOSED: u8 = 0;
const BAND: u8 = 1;
const OPEN: u8 = 2;
/// Samples (at least 1) that make up `d` at sample period `period`, rounded up, capped above the
/// record length.
fn samples_in(d: Duration, period: Duration) -> usize {
    let p = period.as_nanos().max(1);
    let n = d.as_nanos().div_ceil(p).max(1);
    n.min(SAMPLES as u64 + 1) as usize
}

/// Integer sums over the arc samples: count, sum of centred ch1 codes, of ch2 codes, of their
/// products.
#[derive(Default)]
struct ArcSums {
    n: u32,
    s1: i64,
    s2: i64,
    s12: i64,
}

impl ArcSums {
    fn add(&mut self, c1: u8, c2: u8) {
        let (x, y) = (centred(c1) as i64, centred(c2) as i64);
        self.n += 1;
        self.s1 += x;
        self.s2 += y;
        self.s12 += x * y;
    }

    /// Sum of v * i over the samples, watts (times the sample period = joules).
    fn power_sum(&self, v: &Linear, i: &Linear) -> f64 {
        let n = self.n as f64;
        n * v.a * i.a
            + v.a * i.b * self.s2 as f64
            + v.b * i.a * self.s1 as f64
            + v.b * i.b * self.s12 as f64
    }
}

/// As [`analyse_make`], keeping up to `N` intervals.
pub(crate) fn analyse_make_reference<const N: usize>(
    settings: &Settings,
    ch1: &[u8; SAMPLES],
    ch2: &[u8; SAMPLES],
    cfg: &AnalysisConfig,
) -> Result<MakeAnalysis<N>, InvalidConfig> {
    cfg.validate()?;
    validate_settings(settings)?;

    // Flat trace: a dead input or a stuck recorder; a real make always moves the voltage.
    let (lo, hi) = ch1
        .iter()
        .fold((u8::MAX, u8::MIN), |(lo, hi), &c| (lo.min(c), hi.max(c)));
    if lo == hi {
        return Ok(MakeAnalysis::empty(OpStatus::ZeroTrace));
    }

    let vlin = Linear::new(settings, Channel::One, cfg.chain.divider);
    let ilin = Linear::new(settings, Channel::Two, cfg.chain.shunt_ohm);
    let class = class_table(&vlin, cfg.slice_v, cfg.slice_v - cfg.hysteresis_v);
    if !ch1.iter().any(|&c| class[c as usize] == OPEN) {
        return Ok(MakeAnalysis::empty(OpStatus::ZeroTrace));
    }
    let flows = above_table(&ilin, cfg.min_arc_current_a);
    let adds_energy = above_table(&ilin, cfg.energy_current_a);
    // "no voltage at all" (a.c. edge refinement): |v| <= no_voltage_v
    let near_zero = if cfg.supply == SupplyKind::Ac {
        let mut t = [false; 256];
        for (code, slot) in t.iter_mut().enumerate() {
            *slot =
                abs(vlin.a as f32 + vlin.b as f32 * centred(code as u8) as f32) <= cfg.no_voltage_v;
        }
        t
    } else {
        [false; 256]
    };

    // +1 / -1: a code one step above / below the no-voltage band, the smallest gap voltage the
    // record shows; 0 otherwise
    let smallest_step = |c: u8| -> i32 {
        if near_zero[c as usize] {
            0
        } else if c > 0 && near_zero[c as usize - 1] {
            1
        } else if c < 255 && near_zero[c as usize + 1] {
            -1
        } else {
            0
        }
    };

    let period = settings.sample_period;
    let dur = |samples: usize| period.saturating_mul(samples as u64);
    let settle = samples_in(cfg.settle, period);
    let blind = match cfg.supply {
        SupplyKind::Ac => {
            let p = period.as_nanos().max(1);
            ((cfg.ac_blind.as_nanos() + p / 2) / p).min(SAMPLES as u64) as usize
        }
        _ => 0,
    };
    // The smallest step at sample `at`, held from there in direction `dir` (+1 forward, -1 back)
    // for a whole ramp through one step (twice the blind window), then a larger step on the same
    // side: the gap voltage left (or entered) a supply zero's blind window there.
    let step_ramp = |at: usize, dir: isize| {
        let c = ch1[at];
        let side = smallest_step(c);
        if side == 0 {
            return false;
        }
        let mut i = at as isize;
        let mut run = 0usize;
        while i >= 0 && (i as usize) < SAMPLES && ch1[i as usize] == c {
            run += 1;
            i += dir;
        }
        let beyond =
            i >= 0 && (i as usize) < SAMPLES && (ch1[i as usize] as i32 - c as i32) * side > 0;
        run >= (2 * blind).saturating_sub(1).max(1) && beyond
    };
    // the longest no-voltage run an open gap shows: the whole blind window and a sample
    let quiet_max = if cfg.supply == SupplyKind::Ac && cfg.ac_blind > Duration::ZERO {
        samples_in(cfg.ac_blind.saturating_mul(2), period) + 1
    } else {
        usize::MAX
    };
    let zero_window = match cfg.supply {
        SupplyKind::Ac => samples_in(cfg.ac_zero_window, period),
        SupplyKind::Signal | SupplyKind::Dc => 0,
    };

    let mut out = MakeAnalysis::<N>::empty(OpStatus::Ok);
    let mut arc = ArcSums::default();
    let mut arc_samples = 0u32;
    // V_min: how often each ch1 code occurs in the arc, `skip` samples in from both ends of each
    // bounce (counted from `interior_from` on, the last `skip` taken back when the bounce ends)
    let skip = samples_in(cfg.arc_edge_skip, period);
    let mut hist = [0u16; 256];
    let mut interior_from = usize::MAX; // no V_min before the first impact (pre-strike arc)
    let untail = |hist: &mut [u16; 256], from: usize, to: usize| {
        for j in to.saturating_sub(skip).max(from)..to {
            if flows[ch2[j] as usize] {
                let h = &mut hist[ch1[j] as usize];
                *h = h.saturating_sub(1);
            }
        }
    };
    let mut open = true;
    let mut first_impact: Option<usize> = None;
    let mut last_edge = 0usize;
    let mut final_close: Option<usize> = None;
    let push = |out: &mut MakeAnalysis<N>, d: Duration| {
        if out.intervals.push(d).is_err() {
            out.intervals_truncated = true;
        }
    };

    // Two tight scans alternate: while open, look for the next CLOSED sample (summing the arc);
    // while closed, look for the next OPEN sample or the settle time.
    let mut k = 0usize;
    while k < SAMPLES {
        if open {
            while k < SAMPLES {
                let (c1, c2) = (ch1[k], ch2[k]);
                if class[c1 as usize] == CLOSED {
                    break;
                }
                if adds_energy[c2 as usize] {
                    arc.add(c1, c2);
                }
                if flows[c2 as usize] {
                    arc_samples += 1;
                    if k >= interior_from {
                        hist[c1 as usize] += 1;
                    }
                }
                k += 1;
            }
            if k == SAMPLES {
                break;
            }
            let dip_start = k;
            // the open samples of a dip (a zero crossing, or before a closure inside it) add
            // their energy like the rest of the open interval
            let dip_energy = |arc: &mut ArcSums, to: usize| {
                for j in dip_start..to {
                    if adds_energy[ch2[j] as usize] {
                        arc.add(ch1[j], ch2[j]);
                    }
                }
            };
            if zero_window > 0 {
                // a.c.: a short dip through zero without current is the supply voltage crossing
                // zero across the open contact, not a closure. If the contact does close in such a
                // dip, it closed after the last sample that still showed the open gap's voltage.
                let mut j = k;
                let mut current = false;
                let mut last_gap_v = None;
                let (mut no_v, mut first_no_v) = (0usize, None);
                // the start of a no-voltage run longer than an open gap can show
                let mut at_rest = None;
                while j < SAMPLES && j - k < zero_window && class[ch1[j] as usize] != OPEN {
                    if flows[ch2[j] as usize] {
                        current = true;
                        break;
                    }
                    if !near_zero[ch1[j] as usize] {
                        last_gap_v = Some(j);
                    } else {
                        no_v += 1;
                        first_no_v = first_no_v.or(Some(j));
                        let from = last_gap_v.map_or(k, |z| z + 1);
                        if j + 1 - from > quiet_max {
                            at_rest = Some(from);
                            break;
                        }
                    }
                    j += 1;
                }
                if let Some(q) = at_rest {
                    // at rest from the run's start (in the middle of a blind window it fell into)
                    k = if q > 0 && blind > 0 && step_ramp(q - 1, -1) {
                        q + blind
                    } else {
                        q
                    };
                } else {
                    if !current && j < SAMPLES && class[ch1[j] as usize] == OPEN {
                        // Reopened within the window: the supply's ramp through zero shows gap voltage
                        // on most samples; a dip that shows none on most of them, for longer than a
                        // crossing's own, was a touch on a current zero.
                        match first_no_v.filter(|_| touch_in_dip(no_v, j - k, zero_window)) {
                            Some(t) => k = t,
                            None => {
                                dip_energy(&mut arc, j);
                                k = j;
                                continue;
                            }
                        }
                        last_gap_v = None;
                    }
                    if let Some(z) = last_gap_v.filter(|&z| z + 1 < SAMPLES) {
                        // the smallest step last: closed in a zero's blind window, at its middle
                        k = z + 1;
                        if blind > 0 && step_ramp(z, -1) {
                            k = (z + 1 + blind).min(j.max(z + 1));
                        }
                    }
                }
            }
            dip_energy(&mut arc, k);
            open = false;
            match first_impact {
                None => first_impact = Some(k),
                Some(_) => {
                    let d = dur(k - last_edge);
                    out.total_bounce += d;
                    push(&mut out, d);
                    untail(&mut hist, interior_from, k);
                }
            }
            last_edge = k;
        } else {
            let limit = last_edge.saturating_add(settle).min(SAMPLES);
            // a.c.: gap voltage below the slice without current is a contact that parted near a
            // current zero (no arc); a closed contact shows no voltage or carries current.
            let parted = |k: usize| {
                zero_window > 0 && !near_zero[ch1[k] as usize] && !flows[ch2[k] as usize]
            };
            while k < limit && class[ch1[k] as usize] != OPEN && !parted(k) {
                k += 1;
            }
            if k == SAMPLES {
                break;
            }
            if k == limit {
                final_close = Some(last_edge);
                break;
            }
            open = true;
            let mut edge = k;
            if zero_window > 0 {
                // a.c.: parted near a current zero without an arc, the gap voltage rising from
                // below the slice; it parted at the first sample of the currentless stretch before
                // `k` that shows gap voltage (a closed contact shows none).
                let mut j = k;
                while j > last_edge + 1 && k - j < zero_window && !flows[ch2[j - 1] as usize] {
                    j -= 1;
                    if !near_zero[ch1[j] as usize] {
                        edge = j;
                    }
                }
                // the smallest step first: parted in a zero's blind window, at its middle
                if blind > 0 && step_ramp(edge, 1) {
                    let mut shift = 0;
                    while shift < blind
                        && edge - shift > last_edge + 1
                        && near_zero[ch1[edge - shift - 1] as usize]
                        && !flows[ch2[edge - shift - 1] as usize]
                    {
                        shift += 1;
                    }
                    edge -= shift;
                }
            }
            out.bounces = out.bounces.saturating_add(1);
            push(&mut out, dur(edge - last_edge));
            last_edge = edge;
            interior_from = edge + skip;
            // open from `edge` on: its currentless lead-in adds what energy it has (none above
            // the arc threshold, some above the noise floor)
            for j in edge..=k {
                if adds_energy[ch2[j] as usize] {
                    arc.add(ch1[j], ch2[j]);
                }
            }
            if flows[ch2[k] as usize] {
                arc_samples += 1;
            }
        }
        k += 1;
    }

    let Some(t1) = first_impact else {
        return Ok(MakeAnalysis {
            status: OpStatus::NoImpact,
            ..finish_arc(out, &arc, arc_samples, &vlin, &ilin, period)
        });
    };
    out.first_impact_index = Some(t1 as u16);

    if !open && final_close.is_none() {
        // closed up to the end of the record
        final_close = Some(last_edge);
    }
    match final_close {
        Some(fc) => {
            out.final_close_index = Some(fc as u16);
            out.duration = dur(fc - t1);
            out.current_a = closed_current(ch1, ch2, &class, fc, &ilin, cfg.supply);
        }
        None => {
            // still open at the end: the last open interval is cut at the end of the record
            let d = dur(SAMPLES - last_edge);
            out.total_bounce += d;
            push(&mut out, d);
            untail(&mut hist, interior_from, SAMPLES);
            out.duration = dur(SAMPLES - t1);
            out.status = if flows[ch2[SAMPLES - 1] as usize] {
                OpStatus::ArcBeyondRecord
            } else {
                OpStatus::StillBouncing
            };
        }
    }
    out.subsequent_bounce = out.total_bounce - out.first_bounce();
    out.vmin_v = min_arc_voltage(&hist, &vlin);
    Ok(finish_arc(out, &arc, arc_samples, &vlin, &ilin, period))
}

fn finish_arc<const N: usize>(
    mut out: MakeAnalysis<N>,
    arc: &ArcSums,
    arc_samples: u32,
    vlin: &Linear,
    ilin: &Linear,
    period: Duration,
) -> MakeAnalysis<N> {
    out.arc_duration = period.saturating_mul(arc_samples as u64);
    out.arc_energy_j = (arc.power_sum(vlin, ilin) * period.as_secs_f64()) as f32;
    out
}

/// Mean (a.c.: r.m.s.) current magnitude over the closed run that starts at `from`.
fn closed_current(
    ch1: &[u8; SAMPLES],
    ch2: &[u8; SAMPLES],
    class: &[u8; 256],
    from: usize,
    ilin: &Linear,
    supply: SupplyKind,
) -> f32 {
    let (mut n, mut s, mut sq) = (0u32, 0i64, 0i64);
    for (&c1, &c2) in ch1[from..].iter().zip(&ch2[from..]) {
        if class[c1 as usize] == OPEN {
            break;
        }
        let y = centred(c2) as i64;
        n += 1;
        s += y;
        sq += y * y;
    }
    let i = match supply {
        SupplyKind::Ac => ilin.rms_value(s, sq, n),
        SupplyKind::Signal | SupplyKind::Dc => libm::fabs(ilin.mean_value(s, n)),
    };
    i as f32
}

/// Lowest `|v|` of the codes that occur in the arc.
fn min_arc_voltage(hist: &[u16; 256], vlin: &Linear) -> Option<f32> {
    if hist.iter().all(|&h| h == 0) {
        return None;
    }
    let absv = abs_table(vlin);
    hist.iter()
        .zip(absv.iter())
        .filter(|(h, _)| **h > 0)
        .map(|(_, &v)| v)
        .reduce(f32::min)
}

/// Class of every code: [`OPEN`] when `|value| > open_above`, [`CLOSED`] when `|value| < closed_below`,
/// otherwise [`BAND`].
pub(crate) fn class_table(lin: &Linear, open_above: f32, closed_below: f32) -> [u8; 256] {
    let mut t = [BAND; 256];
    for (code, slot) in t.iter_mut().enumerate() {
        let v = abs(lin.a as f32 + lin.b as f32 * centred(code as u8) as f32);
        *slot = if v > open_above {
            OPEN
        } else if v < closed_below {
            CLOSED
        } else {
            BAND
        };
    }
    t
}

/// `true` for every code whose `|value|` is above `min`.
pub(crate) fn above_table(lin: &Linear, min: f32) -> [bool; 256] {
    let mut t = [false; 256];
    for (code, slot) in t.iter_mut().enumerate() {
        *slot = abs(lin.a as f32 + lin.b as f32 * centred(code as u8) as f32) > min;
    }
    t
}

/// `|value|` of every code.
pub(crate) fn abs_table(lin: &Linear) -> [f32; 256] {
    let mut t = [0.0; 256];
    for (code, slot) in t.iter_mut().enumerate() {
        *slot = abs(lin.a as f32 + lin.b as f32 * centred(code as u8) as f32);
    }
    t
}
