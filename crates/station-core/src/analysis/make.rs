//! The make-transient analysis: slice-level edge detection with hysteresis, the a.c. current
//! cross-reference, arc energy, minimum arc voltage, settled current.

use super::levels::{
    centred, count_outside, find_in, find_not_in, ArcExtremes, ArcSums, CodeRange, Linear,
};
use super::{
    touch_in_dip, validate_settings, AnalysisConfig, InvalidConfig, MakeAnalysis, OpStatus,
    SupplyKind, DEFAULT_INTERVALS,
};
use crate::capture::{Channel, Settings, SAMPLES};
use crate::time::Duration;

/// Analyses one make transient with the default interval capacity ([`DEFAULT_INTERVALS`]).
///
/// `ch1` is channel 1's raw store (contact voltage through the divider), `ch2` channel 2's (load
/// current through the shunt), both as read with `settings`. See the [module docs](super) for the
/// contract.
///
/// With the `std` feature (the host) it runs compiled for AVX2 where the CPU has it
/// (`simd_dispatch::widest`: the same results bit for bit); the target's build is unchanged.
pub fn analyse_make(
    settings: &Settings,
    ch1: &[u8; SAMPLES],
    ch2: &[u8; SAMPLES],
    cfg: &AnalysisConfig,
) -> Result<MakeAnalysis<DEFAULT_INTERVALS>, InvalidConfig> {
    #[cfg(feature = "std")]
    return simd_dispatch::widest(
        #[inline(always)]
        || analyse_make_n::<DEFAULT_INTERVALS>(settings, ch1, ch2, cfg),
    );
    #[cfg(not(feature = "std"))]
    analyse_make_n::<DEFAULT_INTERVALS>(settings, ch1, ch2, cfg)
}

/// Samples (at least 1) that make up `d` at sample period `period`, rounded up, capped above the
/// record length.
pub(crate) fn samples_in(d: Duration, period: Duration) -> usize {
    let p = period.as_nanos().max(1);
    let n = d.as_nanos().div_ceil(p).max(1);
    n.min(SAMPLES as u64 + 1) as usize
}

/// Samples nearest to `d` at sample period `period` (0 for `d` under half a period), capped
/// at the record length.
pub(crate) fn rounded_samples(d: Duration, period: Duration) -> usize {
    let p = period.as_nanos().max(1);
    ((d.as_nanos() + p / 2) / p).min(SAMPLES as u64) as usize
}

/// The side of the no-voltage band `no_voltage` that `code` lies one recorder step outside of
/// (-1 below, +1 above; 0: neither): the smallest gap voltage the record shows.
fn first_step(no_voltage: CodeRange, code: u8) -> i32 {
    if no_voltage.empty {
        0
    } else if no_voltage.lo > 0 && code == no_voltage.lo - 1 {
        -1
    } else if no_voltage.hi() < 255 && code == no_voltage.hi() + 1 {
        1
    } else {
        0
    }
}

/// Whether `codes` open with the smallest step of gap voltage held for at least `full` samples
/// (the whole time the supply's ramp takes through one step near a zero, twice the blind window)
/// and then a larger one on the same side: the gap voltage rose out of a zero's blind window, so
/// the gap opened inside it. A shorter first step means it opened during the step itself.
fn full_step_after(no_voltage: CodeRange, codes: &[u8], full: usize) -> bool {
    let side = first_step(no_voltage, codes[0]);
    if side == 0 {
        return false;
    }
    let run = codes.iter().take_while(|&&c| c == codes[0]).count();
    let further = |c: u8| (c as i32 - codes[0] as i32) * side > 0;
    run >= full.saturating_sub(1).max(1) && codes.get(run).is_some_and(|&c| further(c))
}

/// As [`full_step_after`] backwards: `codes` end with the smallest step held for at least `full`
/// samples after a larger one on the same side: the gap voltage fell into a zero's blind window,
/// so the contact closed inside it.
fn full_step_before(no_voltage: CodeRange, codes: &[u8], full: usize) -> bool {
    let last = codes[codes.len() - 1];
    let side = first_step(no_voltage, last);
    if side == 0 {
        return false;
    }
    let run = codes.iter().rev().take_while(|&&c| c == last).count();
    let further = |c: u8| (c as i32 - last as i32) * side > 0;
    run >= full.saturating_sub(1).max(1)
        && run < codes.len()
        && further(codes[codes.len() - 1 - run])
}

/// The levels of one analysis as code ranges.
struct Levels {
    /// ch1 codes of a surely closed contact: `|v| < slice - hysteresis`.
    closed: CodeRange,
    /// ch1 codes that are not open: `|v| <= slice` (open is outside).
    not_open: CodeRange,
    /// ch2 codes without arc current: `|i| <= min_arc_current`.
    no_flow: CodeRange,
    /// ch2 codes that add no arc energy: `|i| <= energy_current`.
    no_energy: CodeRange,
    /// a.c.: ch1 codes with no gap voltage at all: `|v| <= no_voltage_v`.
    no_voltage: CodeRange,
}

/// As [`analyse_make`], keeping up to `N` intervals. (Inlined on the host, into
/// [`analyse_make`]'s dispatched copies, with the scans it calls.)
#[cfg_attr(feature = "std", inline(always))]
pub fn analyse_make_n<const N: usize>(
    settings: &Settings,
    ch1: &[u8; SAMPLES],
    ch2: &[u8; SAMPLES],
    cfg: &AnalysisConfig,
) -> Result<MakeAnalysis<N>, InvalidConfig> {
    cfg.validate()?;
    validate_settings(settings)?;

    // Flat trace: a dead input or a stuck recorder; a real make always moves the voltage. (Every
    // code equal to the first: the scan ends at the first that moves, not after all 4096.)
    let first = ch1[0];
    if ch1.iter().all(|&c| c == first) {
        return Ok(MakeAnalysis::empty(OpStatus::ZeroTrace));
    }

    let vlin = Linear::new(settings, Channel::One, cfg.chain.divider);
    let ilin = Linear::new(settings, Channel::Two, cfg.chain.shunt_ohm);
    let closed_below = cfg.slice_v - cfg.hysteresis_v;
    let lv = Levels {
        closed: vlin.range_within(closed_below, true),
        not_open: vlin.range_within(cfg.slice_v, false),
        no_flow: ilin.range_within(cfg.min_arc_current_a, false),
        no_energy: ilin.range_within(cfg.energy_current_a, false),
        no_voltage: match cfg.supply {
            SupplyKind::Ac => vlin.range_within(cfg.no_voltage_v, false),
            SupplyKind::Signal | SupplyKind::Dc => CodeRange::EMPTY,
        },
    };
    if find_not_in(lv.not_open, ch1) == SAMPLES {
        return Ok(MakeAnalysis::empty(OpStatus::ZeroTrace));
    }
    let flows = |c2: u8| !lv.no_flow.contains(c2);

    let period = settings.sample_period;
    let dur = |samples: usize| period.saturating_mul(samples as u64);
    let settle = samples_in(cfg.settle, period);
    let zero_window = match cfg.supply {
        SupplyKind::Ac => samples_in(cfg.ac_zero_window, period),
        SupplyKind::Signal | SupplyKind::Dc => 0,
    };
    let skip = samples_in(cfg.arc_edge_skip, period);
    // a.c.: the blind window of a supply zero in samples, rounded (the shift that puts an edge
    // seen at its end in its middle)
    let blind = match cfg.supply {
        SupplyKind::Ac => rounded_samples(cfg.ac_blind, period),
        SupplyKind::Signal | SupplyKind::Dc => 0,
    };
    // a.c.: the longest run of no-voltage samples an open gap can show, the whole blind window
    // and a sample (none without a blind window: the rule is off)
    let quiet_max = match cfg.supply {
        SupplyKind::Ac if cfg.ac_blind > Duration::ZERO => {
            samples_in(cfg.ac_blind.saturating_mul(2), period) + 1
        }
        _ => usize::MAX,
    };

    let mut out = MakeAnalysis::<N>::empty(OpStatus::Ok);
    let mut arc = ArcTally::default();
    let mut open = true;
    let mut open_start = 0usize;
    let mut first_impact: Option<usize> = None;
    let mut last_edge = 0usize;
    let mut final_close: Option<usize> = None;
    let push = |out: &mut MakeAnalysis<N>, d: Duration| {
        if out.intervals.push(d).is_err() {
            out.intervals_truncated = true;
        }
    };

    // Two vectorised scans alternate: while open, look for the next closed sample; while closed,
    // for the next open sample or the settle time.
    let mut k = 0usize;
    while k < SAMPLES {
        if open {
            k += find_in(lv.closed, &ch1[k..]);
            if k == SAMPLES {
                break;
            }
            if zero_window > 0 {
                // a.c.: a short dip through zero without current is the supply voltage crossing
                // zero across the open contact, not a closure. If the contact does close in such a
                // dip, it closed after the last sample that still showed the open gap's voltage.
                let mut j = k;
                let mut current = false;
                let mut last_gap_v = None;
                let (mut no_v, mut first_no_v) = (0usize, None);
                let (mut quiet_from, mut quiet) = (k, 0usize);
                let mut at_rest = None;
                while j < SAMPLES && j - k < zero_window && lv.not_open.contains(ch1[j]) {
                    if flows(ch2[j]) {
                        current = true;
                        break;
                    }
                    if !lv.no_voltage.contains(ch1[j]) {
                        last_gap_v = Some(j);
                        quiet = 0;
                    } else {
                        no_v += 1;
                        first_no_v = first_no_v.or(Some(j));
                        if quiet == 0 {
                            quiet_from = j;
                        }
                        quiet += 1;
                        if quiet > quiet_max {
                            at_rest = Some(quiet_from);
                            break;
                        }
                    }
                    j += 1;
                }
                if let Some(q) = at_rest {
                    // No voltage for longer than an open gap can show it (a zero's whole blind
                    // window): the contact closed where that run began, or, when the gap voltage
                    // fell into it down the smallest step, inside its blind window (the middle).
                    k = q;
                    if q > 0 && full_step_before(lv.no_voltage, &ch1[..q], 2 * blind) {
                        k = q + blind;
                    }
                } else {
                    if !current && j < SAMPLES && !lv.not_open.contains(ch1[j]) {
                        // Reopened within the window: a zero crossing of the open gap, unless the
                        // dip showed no voltage at all on most samples (a touch on a current zero).
                        match first_no_v.filter(|_| touch_in_dip(no_v, j - k, zero_window)) {
                            Some(t) => k = t,
                            None => {
                                k = j;
                                continue;
                            }
                        }
                        last_gap_v = None;
                    }
                    if let Some(z) = last_gap_v.filter(|&z| z + 1 < SAMPLES) {
                        // Its last step of gap voltage the smallest one: the gap voltage fell into
                        // the blind window of a supply zero, and the contact closed somewhere in
                        // it, at worst at its end. Take its middle (never past where the dip scan
                        // stopped).
                        k = z + 1;
                        if blind > 0 && full_step_before(lv.no_voltage, &ch1[..=z], 2 * blind) {
                            k = (z + 1 + blind).min(j.max(z + 1));
                        }
                    }
                }
            }
            open = false;
            arc.add_interval(&lv, [ch1, ch2], skip, open_start..k, first_impact.is_some());
            match first_impact {
                None => first_impact = Some(k),
                Some(_) => {
                    let d = dur(k - last_edge);
                    out.total_bounce += d;
                    push(&mut out, d);
                }
            }
            last_edge = k;
        } else {
            let limit = last_edge.saturating_add(settle).min(SAMPLES);
            let from = k;
            k += find_not_in(lv.not_open, &ch1[k..limit]);
            if zero_window > 0 {
                // a.c.: a contact that parts near a current zero without an arc shows gap voltage
                // below the slice first (the supply ramping up from zero); a closed one shows none,
                // or carries current.
                if let Some(j) =
                    (from..k).find(|&j| !lv.no_voltage.contains(ch1[j]) && !flows(ch2[j]))
                {
                    k = j;
                }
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
                while j > last_edge + 1 && k - j < zero_window && !flows(ch2[j - 1]) {
                    j -= 1;
                    if !lv.no_voltage.contains(ch1[j]) {
                        edge = j;
                    }
                }
                // Its first step of gap voltage the smallest one: the gap parted somewhere in the
                // blind window of a supply zero that ends there. Take the window's middle, within
                // the currentless stretch.
                if blind > 0 && full_step_after(lv.no_voltage, &ch1[edge..], 2 * blind) {
                    let quiet = |i: usize| lv.no_voltage.contains(ch1[i]) && !flows(ch2[i]);
                    let mut e = edge;
                    while e > last_edge + 1 && edge - e < blind && quiet(e - 1) {
                        e -= 1;
                    }
                    edge = e;
                }
            }
            out.bounces = out.bounces.saturating_add(1);
            push(&mut out, dur(edge - last_edge));
            last_edge = edge;
            open_start = edge;
        }
        k += 1;
    }
    if open {
        arc.add_interval(
            &lv,
            [ch1, ch2],
            skip,
            open_start..SAMPLES,
            first_impact.is_some(),
        );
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
            out.current_a = closed_current(ch1, ch2, lv.not_open, fc, &ilin, cfg.supply);
        }
        None => {
            // still open at the end: the last open interval is cut at the end of the record
            let d = dur(SAMPLES - last_edge);
            out.total_bounce += d;
            push(&mut out, d);
            out.duration = dur(SAMPLES - t1);
            out.status = if flows(ch2[SAMPLES - 1]) {
                OpStatus::ArcBeyondRecord
            } else {
                OpStatus::StillBouncing
            };
        }
    }
    out.subsequent_bounce = out.total_bounce - out.first_bounce();
    out.vmin_v = arc.vmin.min_abs(&vlin);
    Ok(finish_arc(out, &arc, &vlin, &ilin, period))
}

fn finish_arc<const N: usize>(
    mut out: MakeAnalysis<N>,
    arc: &ArcTally,
    vlin: &Linear,
    ilin: &Linear,
    period: Duration,
) -> MakeAnalysis<N> {
    out.arc_duration = period.saturating_mul(arc.samples as u64);
    out.arc_energy_j = (arc.sums.power_sum(vlin, ilin) * period.as_secs_f64()) as f32;
    out
}

/// The arc's sums over the open intervals of a record.
struct ArcTally {
    /// Energy sums over every sample where current flows.
    sums: ArcSums,
    /// Samples where current flows.
    samples: u32,
    /// The arc codes nearest the closed range, after the first impact.
    vmin: ArcExtremes,
}

impl Default for ArcTally {
    fn default() -> Self {
        ArcTally {
            sums: ArcSums::default(),
            samples: 0,
            vmin: ArcExtremes::NONE,
        }
    }
}

impl ArcTally {
    /// Takes in the arc of the open interval `span` of the record `[ch1, ch2]`: energy over all
    /// of it, V_min `skip` samples in from both ends and only after the first impact (`bounce`,
    /// not the pre-strike).
    ///
    /// Inlined everywhere: out of line it cost the target's analysis 2,000 instructions, and on
    /// the host it kept its scans out of the AVX2 copy. (`ArcSums::add_span` itself stays out of
    /// line on the host: inlined into that copy it took 3.5 M instructions more in 300 Exp1
    /// makes.)
    #[inline(always)]
    fn add_interval(
        &mut self,
        lv: &Levels,
        [ch1, ch2]: [&[u8; SAMPLES]; 2],
        skip: usize,
        span: core::ops::Range<usize>,
        bounce: bool,
    ) {
        let (a, b) = (span.start, span.end);
        self.sums.add_span(lv.no_energy, &ch1[a..b], &ch2[a..b]);
        self.samples += count_outside(lv.no_flow, &ch2[a..b]);
        let (ia, ib) = (a + skip, b.saturating_sub(skip));
        if bounce && ia < ib {
            self.vmin
                .add_span(lv.closed, lv.no_flow, &ch1[ia..ib], &ch2[ia..ib]);
        }
    }
}

/// Mean (a.c.: r.m.s.) current magnitude over the closed run that starts at `from`.
#[cfg_attr(feature = "std", inline(always))]
fn closed_current(
    ch1: &[u8; SAMPLES],
    ch2: &[u8; SAMPLES],
    not_open: CodeRange,
    from: usize,
    ilin: &Linear,
    supply: SupplyKind,
) -> f32 {
    let to = from + find_not_in(not_open, &ch1[from..]);
    // four codes a step: the same integer sums, with a quarter of the loop's own instructions
    let (mut s, mut sq) = (0i32, 0i32);
    let run = &ch2[from..to];
    let mut quads = run.chunks_exact(4);
    for q in &mut quads {
        let (a, b, c, d) = (centred(q[0]), centred(q[1]), centred(q[2]), centred(q[3]));
        s += a + b + c + d;
        sq += a * a + b * b + c * c + d * d;
    }
    for &c in quads.remainder() {
        let y = centred(c);
        s += y;
        sq += y * y;
    }
    let n = (to - from) as u32;
    let i = match supply {
        SupplyKind::Ac => ilin.rms_value(s as i64, sq as i64, n),
        SupplyKind::Signal | SupplyKind::Dc => libm::fabs(ilin.mean_value(s as i64, n)),
    };
    i as f32
}
