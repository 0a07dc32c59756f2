//! The make-transient analysis: slice-level edge detection with hysteresis, the a.c. current
//! cross-reference, arc energy, minimum arc voltage, settled current.

use super::levels::{above_table, abs_table, centred, class_table, Linear, CLOSED, OPEN};
use super::{
    validate_settings, AnalysisConfig, InvalidConfig, MakeAnalysis, OpStatus, SupplyKind,
    DEFAULT_INTERVALS,
};
use crate::recorder::{Channel, Settings, SAMPLES};
use crate::time::Duration;

/// Open intervals remembered for the minimum arc voltage (later ones are left out of it).
const VMIN_INTERVALS: usize = 64;

/// Analyses one make transient with the default interval capacity ([`DEFAULT_INTERVALS`]).
///
/// `ch1` is channel 1's raw store (contact voltage through the divider), `ch2` channel 2's (load
/// current through the shunt), both as read with `settings`. See the [module docs](super) for the
/// contract.
pub fn analyse_make(
    settings: &Settings,
    ch1: &[u8; SAMPLES],
    ch2: &[u8; SAMPLES],
    cfg: &AnalysisConfig,
) -> Result<MakeAnalysis<DEFAULT_INTERVALS>, InvalidConfig> {
    analyse_make_n::<DEFAULT_INTERVALS>(settings, ch1, ch2, cfg)
}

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
pub fn analyse_make_n<const N: usize>(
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

    let vlin = Linear::new(settings, Channel::One, cfg.circuit.divider);
    let ilin = Linear::new(settings, Channel::Two, cfg.circuit.shunt_ohm);
    let class = class_table(&vlin, cfg.slice_v, cfg.slice_v - cfg.hysteresis_v);
    if !ch1.iter().any(|&c| class[c as usize] == OPEN) {
        return Ok(MakeAnalysis::empty(OpStatus::ZeroTrace));
    }
    let flows = above_table(&ilin, cfg.min_arc_current_a);

    let period = settings.sample_period;
    let dur = |samples: usize| period.saturating_mul(samples as u64);
    let settle = samples_in(cfg.settle, period);
    let zero_window = match cfg.supply {
        SupplyKind::Ac => samples_in(cfg.ac_zero_window, period),
        SupplyKind::Signal | SupplyKind::Dc => 0,
    };

    let mut out = MakeAnalysis::<N>::empty(OpStatus::Ok);
    let mut arc = ArcSums::default();
    let mut open_spans: heapless::Vec<(u16, u16), VMIN_INTERVALS> = heapless::Vec::new();
    let mut open = true;
    let mut first_impact: Option<usize> = None;
    let mut last_edge = 0usize;
    let mut final_close: Option<usize> = None;
    let push = |out: &mut MakeAnalysis<N>, d: Duration| {
        if out.intervals.push(d).is_err() {
            out.intervals_truncated = true;
        }
    };

    let mut k = 0usize;
    while k < SAMPLES {
        let c = class[ch1[k] as usize];
        if open {
            if c == CLOSED {
                if zero_window > 0 {
                    // a.c.: a short dip through zero without current is the supply voltage crossing
                    // zero across the open contact, not a closure.
                    let mut j = k;
                    let mut current = false;
                    while j < SAMPLES && j - k < zero_window && class[ch1[j] as usize] != OPEN {
                        current |= flows[ch2[j] as usize];
                        j += 1;
                    }
                    if !current && j < SAMPLES && class[ch1[j] as usize] == OPEN {
                        k = j;
                        continue;
                    }
                }
                open = false;
                match first_impact {
                    None => first_impact = Some(k),
                    Some(_) => {
                        let d = dur(k - last_edge);
                        out.total_bounce += d;
                        push(&mut out, d);
                        // a full span is only left out of V_min, never an error
                        let _ = open_spans.push((last_edge as u16, k as u16));
                    }
                }
                last_edge = k;
            } else if flows[ch2[k] as usize] {
                arc.add(ch1[k], ch2[k]);
            }
        } else if k - last_edge >= settle {
            final_close = Some(last_edge);
            break;
        } else if c == OPEN {
            open = true;
            out.bounces = out.bounces.saturating_add(1);
            push(&mut out, dur(k - last_edge));
            last_edge = k;
            if flows[ch2[k] as usize] {
                arc.add(ch1[k], ch2[k]);
            }
        }
        k += 1;
    }

    let Some(t1) = first_impact else {
        return Ok(MakeAnalysis {
            status: OpStatus::NoImpact,
            ..finish_arc(out, &arc, &vlin, &ilin, period)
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
            let _ = open_spans.push((last_edge as u16, SAMPLES as u16));
            out.duration = dur(SAMPLES - t1);
            out.status = if flows[ch2[SAMPLES - 1] as usize] {
                OpStatus::ArcBeyondRecord
            } else {
                OpStatus::StillBouncing
            };
        }
    }
    out.subsequent_bounce = out.total_bounce - out.first_bounce();
    out.vmin_v = min_arc_voltage(
        ch1,
        ch2,
        &vlin,
        &flows,
        &open_spans,
        samples_in(cfg.arc_edge_skip, period),
    );
    Ok(finish_arc(out, &arc, &vlin, &ilin, period))
}

fn finish_arc<const N: usize>(
    mut out: MakeAnalysis<N>,
    arc: &ArcSums,
    vlin: &Linear,
    ilin: &Linear,
    period: Duration,
) -> MakeAnalysis<N> {
    out.arc_duration = period.saturating_mul(arc.n as u64);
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

/// Lowest `|v|` over the arc samples of the open spans, `skip` samples in from either end.
fn min_arc_voltage(
    ch1: &[u8; SAMPLES],
    ch2: &[u8; SAMPLES],
    vlin: &Linear,
    flows: &[bool; 256],
    spans: &[(u16, u16)],
    skip: usize,
) -> Option<f32> {
    let absv = abs_table(vlin);
    let mut vmin: Option<f32> = None;
    for &(a, b) in spans {
        let (a, b) = (a as usize + skip, (b as usize).saturating_sub(skip));
        if a >= b {
            continue;
        }
        for (&c1, &c2) in ch1[a..b].iter().zip(&ch2[a..b]) {
            if flows[c2 as usize] {
                let v = absv[c1 as usize];
                vmin = Some(vmin.map_or(v, |m| m.min(v)));
            }
        }
    }
    vmin
}
