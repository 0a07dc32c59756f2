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

impl Levels {
    /// The configuration's slice, current and voltage levels as the codes of the two channels.
    #[inline(always)]
    fn new(vlin: &Linear, ilin: &Linear, cfg: &AnalysisConfig) -> Self {
        let closed_below = cfg.slice_v - cfg.hysteresis_v;
        Levels {
            closed: vlin.range_within(closed_below, true),
            not_open: vlin.range_within(cfg.slice_v, false),
            no_flow: ilin.range_within(cfg.min_arc_current_a, false),
            no_energy: ilin.range_within(cfg.energy_current_a, false),
            no_voltage: match cfg.supply {
                SupplyKind::Ac => vlin.range_within(cfg.no_voltage_v, false),
                SupplyKind::Signal | SupplyKind::Dc => CodeRange::EMPTY,
            },
        }
    }

    /// Whether the ch2 code `c2` carries arc current.
    #[inline(always)]
    fn flows(&self, c2: u8) -> bool {
        !self.no_flow.contains(c2)
    }
}

/// The analysis' time windows in samples, at the record's sample period.
struct Windows {
    /// The sample period.
    period: Duration,
    /// Closed this long after the last edge: the final closure.
    settle: usize,
    /// a.c.: the longest dip through a supply zero (0: d.c., no dip rule).
    zero_window: usize,
    /// Samples left out of V_min at both ends of an open interval.
    skip: usize,
    /// a.c.: the blind window of a supply zero, rounded (the shift that puts an edge seen at its
    /// end in its middle).
    blind: usize,
    /// a.c.: the longest run of no-voltage samples an open gap can show, the whole blind window
    /// and a sample (none without a blind window: the rule is off).
    quiet_max: usize,
}

impl Windows {
    /// The configuration's windows at sample period `period`.
    #[inline(always)]
    fn new(cfg: &AnalysisConfig, period: Duration) -> Self {
        Windows {
            period,
            settle: samples_in(cfg.settle, period),
            zero_window: match cfg.supply {
                SupplyKind::Ac => samples_in(cfg.ac_zero_window, period),
                SupplyKind::Signal | SupplyKind::Dc => 0,
            },
            skip: samples_in(cfg.arc_edge_skip, period),
            blind: match cfg.supply {
                SupplyKind::Ac => rounded_samples(cfg.ac_blind, period),
                SupplyKind::Signal | SupplyKind::Dc => 0,
            },
            quiet_max: match cfg.supply {
                SupplyKind::Ac if cfg.ac_blind > Duration::ZERO => {
                    samples_in(cfg.ac_blind.saturating_mul(2), period) + 1
                }
                _ => usize::MAX,
            },
        }
    }

    /// The duration of `samples` samples.
    #[inline(always)]
    fn dur(&self, samples: usize) -> Duration {
        self.period.saturating_mul(samples as u64)
    }
}

/// Where the scan for the next closure of an open contact ended.
enum Touch {
    /// The contact closed at this sample.
    At(usize),
    /// a.c.: a dip through a supply zero that reopened at this sample; the contact is still open.
    Reopened(usize),
    /// Open to the end of the record.
    End,
}

/// Where the scan for the next parting of a closed contact ended.
enum Parting {
    /// The contact parted at this sample.
    At(usize),
    /// Closed for the settle time: the final closure.
    Settled,
    /// Closed to the end of the record before the settle time.
    End,
}

/// What the a.c. dip scan found below the slice after a closed sample.
struct Dip {
    /// Where the scan stopped: the first sample above the slice, the end of the window or the
    /// record, or where current flowed or the gap was at rest.
    end: usize,
    /// Current flowed in the dip: a closure.
    current: bool,
    /// The last sample that still showed the open gap's voltage.
    last_gap_v: Option<usize>,
    /// Samples with no voltage at all.
    no_v: usize,
    /// The first of them.
    first_no_v: Option<usize>,
    /// Where a run of no voltage longer than an open gap can show began.
    at_rest: Option<usize>,
}

/// The edge scan over one record and what it has found so far.
struct EdgeScan<'a, const N: usize> {
    /// The levels as codes.
    lv: &'a Levels,
    /// Channel 1's store (contact voltage).
    ch1: &'a [u8; SAMPLES],
    /// Channel 2's store (load current).
    ch2: &'a [u8; SAMPLES],
    /// The windows in samples.
    w: &'a Windows,
    /// The result so far.
    out: &'a mut MakeAnalysis<N>,
    /// The arc's sums so far.
    arc: &'a mut ArcTally,
    /// The contact is open at the scan position.
    open: bool,
    /// Where the open interval in progress began.
    open_start: usize,
    /// The first closure (t1).
    first_impact: Option<usize>,
    /// The last edge found.
    last_edge: usize,
    /// Where the final closure began.
    final_close: Option<usize>,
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
    let lv = Levels::new(&vlin, &ilin, cfg);
    if find_not_in(lv.not_open, ch1) == SAMPLES {
        return Ok(MakeAnalysis::empty(OpStatus::ZeroTrace));
    }
    let w = Windows::new(cfg, settings.sample_period);
    let mut out = MakeAnalysis::<N>::empty(OpStatus::Ok);
    let mut arc = ArcTally::default();
    let mut scan = EdgeScan {
        lv: &lv,
        ch1,
        ch2,
        w: &w,
        out: &mut out,
        arc: &mut arc,
        open: true,
        open_start: 0,
        first_impact: None,
        last_edge: 0,
        final_close: None,
    };
    scan.run();
    scan.conclude(&vlin, &ilin, cfg.supply);
    Ok(finish_arc(out, &arc, &vlin, &ilin, w.period))
}

impl<const N: usize> EdgeScan<'_, N> {
    /// Scans the record for its edges, taking in each interval's arc. Two vectorised scans
    /// alternate: while open, look for the next closed sample; while closed, for the next open
    /// sample or the settle time.
    #[inline(always)]
    fn run(&mut self) {
        let mut k = 0usize;
        while k < SAMPLES {
            if self.open {
                match self.next_touch(k) {
                    Touch::At(c) => {
                        k = c;
                        self.touch(c);
                    }
                    Touch::Reopened(j) => {
                        k = j;
                        continue;
                    }
                    Touch::End => break,
                }
            } else {
                match self.next_parting(k) {
                    Parting::At(p) => {
                        k = p;
                        self.part(p);
                    }
                    Parting::Settled => {
                        self.final_close = Some(self.last_edge);
                        break;
                    }
                    Parting::End => break,
                }
            }
            k += 1;
        }
        if self.open {
            self.take_arc(SAMPLES);
        }
    }

    /// Takes in the arc of the open interval that ends at sample `end`.
    #[inline(always)]
    fn take_arc(&mut self, end: usize) {
        self.arc.add_interval(
            self.lv,
            [self.ch1, self.ch2],
            self.w.skip,
            self.open_start..end,
            self.first_impact.is_some(),
        );
    }

    /// Keeps the interval `d` (past the first `N`, only the mark that the list is truncated).
    #[inline(always)]
    fn push(&mut self, d: Duration) {
        if self.out.intervals.push(d).is_err() {
            self.out.intervals_truncated = true;
        }
    }

    /// The next closure of the open contact from sample `k` on.
    #[inline(always)]
    fn next_touch(&self, k: usize) -> Touch {
        let k = k + find_in(self.lv.closed, &self.ch1[k..]);
        if k == SAMPLES {
            return Touch::End;
        }
        if self.w.zero_window > 0 {
            return self.ac_touch(k);
        }
        Touch::At(k)
    }

    /// a.c.: the closed sample `k` after a short dip through zero without current is the supply
    /// voltage crossing zero across the open contact, not a closure. If the contact does close in
    /// such a dip, it closed after the last sample that still showed the open gap's voltage.
    #[inline(always)]
    fn ac_touch(&self, k: usize) -> Touch {
        let (lv, ch1, blind) = (self.lv, self.ch1, self.w.blind);
        let dip = self.scan_dip(k);
        if let Some(q) = dip.at_rest {
            // No voltage for longer than an open gap can show it (a zero's whole blind window):
            // the contact closed where that run began, or, when the gap voltage fell into it down
            // the smallest step, inside its blind window (the middle).
            if q > 0 && full_step_before(lv.no_voltage, &ch1[..q], 2 * blind) {
                return Touch::At(q + blind);
            }
            return Touch::At(q);
        }
        let j = dip.end;
        if !dip.current && j < SAMPLES && !lv.not_open.contains(ch1[j]) {
            // Reopened within the window: a zero crossing of the open gap, unless the dip showed
            // no voltage at all on most samples (a touch on a current zero).
            return match dip
                .first_no_v
                .filter(|_| touch_in_dip(dip.no_v, j - k, self.w.zero_window))
            {
                Some(t) => Touch::At(t),
                None => Touch::Reopened(j),
            };
        }
        match dip.last_gap_v.filter(|&z| z + 1 < SAMPLES) {
            // Its last step of gap voltage the smallest one: the gap voltage fell into the blind
            // window of a supply zero, and the contact closed somewhere in it, at worst at its
            // end. Take its middle (never past where the dip scan stopped).
            Some(z) if blind > 0 && full_step_before(lv.no_voltage, &ch1[..=z], 2 * blind) => {
                Touch::At((z + 1 + blind).min(j.max(z + 1)))
            }
            Some(z) => Touch::At(z + 1),
            None => Touch::At(k),
        }
    }

    /// a.c.: scans the dip below the slice that begins at the closed sample `k`, up to the zero
    /// window, for current, gap voltage and runs of no voltage.
    #[inline(always)]
    fn scan_dip(&self, k: usize) -> Dip {
        let (lv, ch1, ch2) = (self.lv, self.ch1, self.ch2);
        let mut j = k;
        let mut current = false;
        let mut last_gap_v = None;
        let (mut no_v, mut first_no_v) = (0usize, None);
        let (mut quiet_from, mut quiet) = (k, 0usize);
        let mut at_rest = None;
        while j < SAMPLES && j - k < self.w.zero_window && lv.not_open.contains(ch1[j]) {
            if lv.flows(ch2[j]) {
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
                if quiet > self.w.quiet_max {
                    at_rest = Some(quiet_from);
                    break;
                }
            }
            j += 1;
        }
        Dip {
            end: j,
            current,
            last_gap_v,
            no_v,
            first_no_v,
            at_rest,
        }
    }

    /// The contact closes at sample `k`: the open interval before it adds its arc, and the
    /// closure is the first impact or ends a bounce.
    #[inline(always)]
    fn touch(&mut self, k: usize) {
        self.open = false;
        self.take_arc(k);
        match self.first_impact {
            None => self.first_impact = Some(k),
            Some(_) => {
                let d = self.w.dur(k - self.last_edge);
                self.out.total_bounce += d;
                self.push(d);
            }
        }
        self.last_edge = k;
    }

    /// The next parting of the closed contact from sample `k` on, within the settle time after
    /// the last edge.
    #[inline(always)]
    fn next_parting(&self, k: usize) -> Parting {
        let (lv, ch1, ch2) = (self.lv, self.ch1, self.ch2);
        let limit = self.last_edge.saturating_add(self.w.settle).min(SAMPLES);
        let from = k;
        let mut k = k + find_not_in(lv.not_open, &ch1[k..limit]);
        if self.w.zero_window > 0 {
            // a.c.: a contact that parts near a current zero without an arc shows gap voltage
            // below the slice first (the supply ramping up from zero); a closed one shows none,
            // or carries current.
            if let Some(j) =
                (from..k).find(|&j| !lv.no_voltage.contains(ch1[j]) && !lv.flows(ch2[j]))
            {
                k = j;
            }
        }
        if k == SAMPLES {
            return Parting::End;
        }
        if k == limit {
            return Parting::Settled;
        }
        Parting::At(k)
    }

    /// The contact parts at sample `k` (a.c.: at the edge [`EdgeScan::ac_parting_edge`] finds
    /// before it): one bounce more, and the closed interval before it.
    #[inline(always)]
    fn part(&mut self, k: usize) {
        self.open = true;
        let edge = if self.w.zero_window > 0 {
            self.ac_parting_edge(k)
        } else {
            k
        };
        self.out.bounces = self.out.bounces.saturating_add(1);
        self.push(self.w.dur(edge - self.last_edge));
        self.last_edge = edge;
        self.open_start = edge;
    }

    /// a.c.: parted near a current zero without an arc, the gap voltage rising from below the
    /// slice; it parted at the first sample of the currentless stretch before `k` that shows gap
    /// voltage (a closed contact shows none).
    #[inline(always)]
    fn ac_parting_edge(&self, k: usize) -> usize {
        let (lv, ch1, ch2, last_edge) = (self.lv, self.ch1, self.ch2, self.last_edge);
        let mut edge = k;
        let mut j = k;
        while j > last_edge + 1 && k - j < self.w.zero_window && !lv.flows(ch2[j - 1]) {
            j -= 1;
            if !lv.no_voltage.contains(ch1[j]) {
                edge = j;
            }
        }
        // Its first step of gap voltage the smallest one: the gap parted somewhere in the blind
        // window of a supply zero that ends there. Take the window's middle, within the
        // currentless stretch.
        let blind = self.w.blind;
        if blind > 0 && full_step_after(lv.no_voltage, &ch1[edge..], 2 * blind) {
            let quiet = |i: usize| lv.no_voltage.contains(ch1[i]) && !lv.flows(ch2[i]);
            let mut e = edge;
            while e > last_edge + 1 && edge - e < blind && quiet(e - 1) {
                e -= 1;
            }
            edge = e;
        }
        edge
    }

    /// The result from the edges found: the impact times, the final closure or the record's
    /// end, the bounce totals and the arc's minimum voltage (no impact: none of them).
    #[inline(always)]
    fn conclude(&mut self, vlin: &Linear, ilin: &Linear, supply: SupplyKind) {
        let Some(t1) = self.first_impact else {
            self.out.status = OpStatus::NoImpact;
            return;
        };
        self.out.first_impact_index = Some(t1 as u16);

        if !self.open && self.final_close.is_none() {
            // closed up to the end of the record
            self.final_close = Some(self.last_edge);
        }
        match self.final_close {
            Some(fc) => self.final_closure(t1, fc, ilin, supply),
            None => self.open_at_end(t1),
        }
        self.out.subsequent_bounce = self.out.total_bounce - self.out.first_bounce();
        self.out.vmin_v = self.arc.vmin.min_abs(vlin);
    }

    /// The final closure from sample `fc` on: the make's duration from the first impact `t1`
    /// and the settled current.
    #[inline(always)]
    fn final_closure(&mut self, t1: usize, fc: usize, ilin: &Linear, supply: SupplyKind) {
        self.out.final_close_index = Some(fc as u16);
        self.out.duration = self.w.dur(fc - t1);
        self.out.current_a = closed_current(self.ch1, self.ch2, self.lv.not_open, fc, ilin, supply);
    }

    /// Still open at the end of the record: the last open interval is cut there, and the make is
    /// an arc beyond the record or still bouncing.
    #[inline(always)]
    fn open_at_end(&mut self, t1: usize) {
        let d = self.w.dur(SAMPLES - self.last_edge);
        self.out.total_bounce += d;
        self.push(d);
        self.out.duration = self.w.dur(SAMPLES - t1);
        self.out.status = if self.lv.flows(self.ch2[SAMPLES - 1]) {
            OpStatus::ArcBeyondRecord
        } else {
            OpStatus::StillBouncing
        };
    }
}

/// The arc's duration and energy from its sums, into `out`.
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
