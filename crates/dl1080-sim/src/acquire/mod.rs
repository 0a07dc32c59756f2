//! The acquisition engine: sampling an [`AnalogSource`] on the sample clock, the trigger search and
//! the post-trigger record, in virtual time and without scanning quiet spans sample by sample.
//!
//! Samples are taken at `armed_at + k x period`. While waiting for the trigger the engine asks the
//! source how long its inputs stay constant ([`AnalogSource::quiet_until`]) and treats a constant
//! span as one value repeated: a 90 s cool-down costs one query, not 45 million samples. The last
//! `pretrigger` samples are kept in a ring, so the pre-trigger part of the record never needs
//! history from the source. Busy inputs are taken in blocks of up to 256 samples
//! ([`AnalogSource::sample_block`], the values of sampling one by one), with one
//! `quiet_until` query per block.
//!
//! The completion hint ([`Acquisition::predict_completion`]: its trigger look-ahead, kept while
//! the inputs stay the same, and the prediction kept for a capture inside a quiet span) is in the
//! submodule `predict`; the trigger search over a run of codes in `trigger`.
//!
//! # Contract
//! - [`Acquisition::run_to`] processes exactly the samples with `t <= limit` and queries the source
//!   only at times it has not passed yet (monotone), as the [`AnalogSource`] contract asks.
//! - A trigger is accepted only once `pretrigger` samples have been taken since arming; the
//!   trigger sample is record index `pretrigger`.
//! - Level triggers compare codes of the trigger channel: rising when the previous sample was below
//!   the level and this one is at or above it; falling mirrored. A manual trigger fires at the first
//!   sample at or after the request (once the pre-trigger ring is full).
//! - [`Acquisition::predict_completion`] calls [`AnalogSource::quiet_until`] only at the next
//!   unprocessed sample time (where [`Acquisition::run_to`] resumes) and otherwise only
//!   [`AnalogSource::sample`], so predicting does not move the source's history horizon.

use crate::panel::{Coupling, Panel, TriggerSource, INPUT_LIMIT_V, SAMPLES};
use crate::ring::PreRing;
use crate::scanned::{Scanned, LOOKAHEAD};
use crate::AnalogSource;
use station_time::Instant;

/// The look-ahead is synthesised this many samples at a time (a divisor of [`LOOKAHEAD`]).
const LOOKAHEAD_CHUNK: usize = 32;

/// Input scaling of both channels: volts to codes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantizer {
    per_volt: [f32; 2],
    offset: [f32; 2],
    ground: [bool; 2],
}

impl Quantizer {
    /// The scaling of a panel.
    pub fn new(p: &Panel) -> Self {
        Quantizer {
            per_volt: [1.0 / p.lsb_v(0), 1.0 / p.lsb_v(1)],
            offset: [p.offset_v(0), p.offset_v(1)],
            ground: [
                p.coupling[0] == Coupling::Ground,
                p.coupling[1] == Coupling::Ground,
            ],
        }
    }

    /// Code of one input: `round(128 + (v - offset) / lsb)` clipped to 0..=255 (round half away
    /// from zero), and whether the input exceeded the protection limit.
    #[inline]
    fn code(&self, ch: usize, v: f32) -> (u8, bool) {
        code_of(self.ground[ch], self.offset[ch], self.per_volt[ch], v)
    }

    /// Codes of both inputs, and whether an input exceeded the protection limit.
    #[inline]
    pub fn codes(&self, v: [f32; 2]) -> ([u8; 2], bool) {
        let (a, oa) = self.code(0, v[0]);
        let (b, ob) = self.code(1, v[1]);
        ([a, b], oa | ob)
    }

    /// Codes of a block of samples (`v[ch][k]`: input `ch + 1` of sample `k`) into `codes` (one
    /// per sample), with per sample whether an input exceeded the protection limit: the same as
    /// [`Quantizer::codes`] on each sample, computed a channel at a time (so the loop vectorises).
    pub fn codes_each(&self, v: [&[f32]; 2], codes: &mut [[u8; 2]], over: &mut [bool]) {
        simd_dispatch::widest(
            #[inline(always)]
            || self.codes_each_here(v, codes, over),
        )
    }

    /// [`Quantizer::codes_each`], inlined into [`simd_dispatch::widest`]'s copies.
    #[inline(always)]
    fn codes_each_here(&self, v: [&[f32]; 2], codes: &mut [[u8; 2]], over: &mut [bool]) {
        let n = v[0].len().min(v[1].len()).min(codes.len()).min(over.len());
        let mut start = 0;
        while start < n {
            let m = (n - start).min(BLOCK);
            let mut c = [[0u8; BLOCK]; 2];
            let mut o = [[false; BLOCK]; 2];
            for ch in 0..2 {
                self.channel(
                    ch,
                    &v[ch][start..start + m],
                    &mut c[ch][..m],
                    &mut o[ch][..m],
                );
            }
            for j in 0..m {
                codes[start + j] = [c[0][j], c[1][j]];
                over[start + j] = o[0][j] | o[1][j];
            }
            start += m;
        }
    }

    /// Codes of a block of samples (`v[ch][k]`: input `ch + 1` of sample `k`), appended channel by
    /// channel to `store`; whether an input exceeded the protection limit. The same codes as
    /// [`Quantizer::codes`] on each sample.
    pub fn codes_block(&self, v: [&[f32]; 2], store: &mut [Vec<u8>; 2]) -> bool {
        simd_dispatch::widest(
            #[inline(always)]
            || self.codes_block_here(v, store),
        )
    }

    /// [`Quantizer::codes_block`], inlined into [`simd_dispatch::widest`]'s copies.
    #[inline(always)]
    fn codes_block_here(&self, v: [&[f32]; 2], store: &mut [Vec<u8>; 2]) -> bool {
        let mut over = false;
        for (ch, st) in store.iter_mut().enumerate() {
            let law = self.law(ch);
            let start = st.len();
            st.resize(start + v[ch].len(), 0);
            for (c, &x) in st[start..].iter_mut().zip(v[ch]) {
                let (code, o) = law.code(x);
                over |= o;
                *c = code;
            }
        }
        over
    }

    /// One channel's codes of `v` into `codes`, and per sample whether it exceeded the limit.
    #[inline(always)]
    fn channel(&self, ch: usize, v: &[f32], codes: &mut [u8], over: &mut [bool]) {
        let law = self.law(ch);
        for ((c, o), &x) in codes.iter_mut().zip(over.iter_mut()).zip(v) {
            (*c, *o) = law.code(x);
        }
    }

    /// Channel `ch`'s code law folded for a loop over its inputs.
    #[inline(always)]
    fn law(&self, ch: usize) -> Law {
        let (offset, per_volt) = (self.offset[ch], self.per_volt[ch]);
        let y = |x: f32| (128.0 + (x - offset) * per_volt).clamp(0.0, 255.0);
        Law {
            ground: self.ground[ch],
            offset,
            per_volt,
            lo: y(-INPUT_LIMIT_V),
            hi: y(INPUT_LIMIT_V),
        }
    }
}

/// One channel's code law in a form that vectorises: [`Quantizer::codes`]' two clamps (the input
/// to the protection limit, the code to 0..=255) folded into one of the code to `lo..=hi`, the
/// codes of the limits. The same codes: rounding is monotone, so the code of a clamped input is the
/// clamped code.
#[derive(Clone, Copy)]
struct Law {
    ground: bool,
    offset: f32,
    per_volt: f32,
    lo: f32,
    hi: f32,
}

impl Law {
    /// The code of `v` and whether it exceeded the protection limit (as [`code_inline`]).
    #[inline(always)]
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // the negation is what takes NaN in
    fn code(&self, v: f32) -> (u8, bool) {
        let x = if self.ground { 0.0 } else { v };
        // over the limit or NaN, in one unordered comparison
        let over = !(x.abs() <= INPUT_LIMIT_V);
        let x = if x.is_nan() { 0.0 } else { x };
        let y = 128.0 + (x - self.offset) * self.per_volt;
        let y = if y < self.lo { self.lo } else { y };
        let y = if y > self.hi { self.hi } else { y };
        (round_code(y) as u8, over)
    }
}

/// Samples per block in the post-trigger record and the busy trigger search.
const BLOCK: usize = 256;

/// One channel's code (see [`Quantizer::codes`]). Kept out of line in the per-sample path so the
/// compiler does not pack the two channels into one SIMD register with undefined upper lanes:
/// arithmetic on those lanes (often denormal bit patterns) costs a microcode assist per sample.
/// The block path ([`Quantizer::codes_block`]) inlines it into a loop over one channel.
#[inline(never)]
fn code_of(ground: bool, offset: f32, per_volt: f32, v: f32) -> (u8, bool) {
    code_inline(ground, offset, per_volt, v)
}

#[inline(always)]
fn code_inline(ground: bool, offset: f32, per_volt: f32, v: f32) -> (u8, bool) {
    // Selects, min/max and an i32 conversion rather than branches.
    let x = if ground { 0.0 } else { v };
    let nan = x.is_nan();
    let x = if nan { 0.0 } else { x };
    let over = nan | (x.abs() > INPUT_LIMIT_V);
    let x = x.clamp(-INPUT_LIMIT_V, INPUT_LIMIT_V);
    let c = (128.0 + (x - offset) * per_volt).clamp(0.0, 255.0);
    (round_code(c).min(255) as u8, over)
}

/// `c` in `0.0..=255.0` rounded to the nearest integer, halves away from zero, without a libm call
/// or a float-to-integer conversion (neither vectorises): adding 2^23 leaves `c` rounded to an
/// integer (ties to even) in the low mantissa bits, and a tie that went down is taken up.
#[inline(always)]
fn round_code(c: f32) -> u32 {
    const TWO_23: f32 = 8_388_608.0;
    let t = c + TWO_23;
    let r = t - TWO_23; // exact
    (t.to_bits() - TWO_23.to_bits()) + u32::from(c - r >= 0.5)
}

#[derive(Clone, Copy, Debug)]
struct WaitState {
    k: u64,
    filled: u64,
    prev: Option<u8>,
}

#[derive(Debug)]
enum Phase {
    Waiting(WaitState),
    Post { trigger_k: u64, k: u64 },
    Done,
}

/// One capture in progress.
#[derive(Debug)]
pub struct Acquisition {
    armed_at: Instant,
    period_ns: u64,
    pre: usize,
    level: u8,
    rising: bool,
    trig_ch: Option<usize>,
    q: Quantizer,
    forced_at: Option<Instant>,
    ring: PreRing,
    store: [Vec<u8>; 2],
    phase: Phase,
    overload: bool,
    trigger_time: Option<Instant>,
    /// The last look-ahead of [`Acquisition::predict_completion`].
    lookahead: std::cell::Cell<Option<Lookahead>>,
    /// The codes the look-ahead synthesised, for the capture to take.
    scanned: std::cell::RefCell<Scanned>,
    /// The last prediction made from a quiet span, if a later one inside it gives it again.
    quiet: std::cell::Cell<Option<predict::QuietPrediction>>,
    /// The quiet span the capture last took (made from inputs with a revision).
    quiet_span: Option<QuietSpan>,
}

/// A span of the inputs `revision` quiet from `from` until `until` (the source's
/// [`AnalogSource::quiet_until`] at `from`), with the codes of its samples: the codes at any later
/// time inside it, as long as the inputs are the same.
#[derive(Clone, Copy, Debug)]
struct QuietSpan {
    revision: u64,
    from: Instant,
    until: Instant,
    codes: [u8; 2],
}

/// A trigger search ahead of the capture: begun at sample `from` for the inputs `key` (the
/// source's revision and the manual trigger request), it either found the sample that fires or
/// stopped at a state.
#[derive(Clone, Copy, Debug)]
struct Lookahead {
    key: (u64, Option<Instant>),
    from: u64,
    outcome: Result<u64, WaitState>,
}

impl Lookahead {
    /// The last sample a prediction can continue from.
    fn reached(&self) -> u64 {
        match self.outcome {
            Ok(fire_k) => fire_k,
            Err(end) => end.k,
        }
    }
}

impl Acquisition {
    /// Arms with the panel's settings at `now`.
    pub fn new(p: &Panel, now: Instant) -> Self {
        Acquisition {
            armed_at: now,
            period_ns: p.period_duration().as_nanos().max(1),
            pre: p.pretrigger as usize,
            level: p.level,
            rising: p.rising,
            trig_ch: match p.trigger_source {
                TriggerSource::A => Some(0),
                TriggerSource::B => Some(1),
                TriggerSource::Manual => None,
            },
            q: Quantizer::new(p),
            forced_at: None,
            ring: PreRing::new(p.pretrigger as usize),
            store: [Vec::with_capacity(SAMPLES), Vec::with_capacity(SAMPLES)],
            phase: Phase::Waiting(WaitState {
                k: 0,
                filled: 0,
                prev: None,
            }),
            overload: false,
            trigger_time: None,
            lookahead: std::cell::Cell::new(None),
            scanned: std::cell::RefCell::new(Scanned::new()),
            quiet: std::cell::Cell::new(None),
            quiet_span: None,
        }
    }

    fn t(&self, k: u64) -> Instant {
        self.armed_at + station_time::Duration::from_nanos(k.saturating_mul(self.period_ns))
    }

    /// Number of grid points with index >= k and time <= limit (0 if none).
    fn points_to(&self, k: u64, limit: Instant) -> u64 {
        let t = self.t(k);
        if t > limit {
            0
        } else {
            (limit - t).as_nanos() / self.period_ns + 1
        }
    }

    /// Number of grid points with index >= k in `[t_k, q)` (at least 1).
    fn points_before(&self, k: u64, q: Instant) -> u64 {
        let t = self.t(k);
        if q <= t {
            1
        } else {
            (q - t).as_nanos().div_ceil(self.period_ns).max(1)
        }
    }

    /// Requests a manual trigger at the first sample at or after `at`.
    pub fn force_trigger(&mut self, at: Instant) {
        if self.forced_at.is_none() {
            self.forced_at = Some(at);
        }
    }

    /// True while still waiting for the trigger.
    pub fn waiting(&self) -> bool {
        matches!(self.phase, Phase::Waiting(_))
    }

    /// True once the record is full.
    pub fn done(&self) -> bool {
        matches!(self.phase, Phase::Done)
    }

    /// Whether an input exceeded its limit during the capture.
    pub fn overload(&self) -> bool {
        self.overload
    }

    /// The time of the trigger sample, once triggered.
    pub fn trigger_time(&self) -> Option<Instant> {
        self.trigger_time
    }

    /// Whether sample `k` (codes `c`) triggers, given the state before it.
    fn fires(&self, st: &WaitState, c: [u8; 2]) -> bool {
        if (st.filled as usize) < self.pre {
            return false;
        }
        if let Some(f) = self.forced_at {
            if self.t(st.k) >= f {
                return true;
            }
        }
        let (Some(ch), Some(p)) = (self.trig_ch, st.prev) else {
            return false;
        };
        let x = c[ch];
        if self.rising {
            p < self.level && x >= self.level
        } else {
            p > self.level && x <= self.level
        }
    }

    /// Within a constant span of `m` points starting at `st.k` with codes `c`: the index of the
    /// point that triggers, if any.
    fn fires_in_span(&self, st: &WaitState, c: [u8; 2], m: u64) -> Option<u64> {
        if self.fires(st, c) {
            return Some(0);
        }
        let f = self.forced_at?;
        let need_fill = (self.pre as u64).saturating_sub(st.filled);
        let tk = self.t(st.k);
        let need_time = if f <= tk {
            0
        } else {
            (f - tk).as_nanos().div_ceil(self.period_ns)
        };
        let j = need_fill.max(need_time);
        (j < m).then_some(j)
    }

    fn push_ring(&mut self, c: [u8; 2], n: u64) {
        self.ring.push_repeat(c, n);
    }

    fn start_post(&mut self, trigger_k: u64, c: [u8; 2]) {
        for (ch, (store, &code)) in self.store.iter_mut().zip(&c).enumerate() {
            store.clear();
            // The ring holds exactly `pre` samples once a trigger is accepted.
            self.ring.append_to(ch, store);
            store.push(code);
        }
        self.ring.clear();
        self.trigger_time = Some(self.t(trigger_k));
        self.phase = if self.store[0].len() >= SAMPLES {
            Phase::Done
        } else {
            Phase::Post {
                trigger_k,
                k: trigger_k + 1,
            }
        };
    }

    fn codes_at<S: AnalogSource + ?Sized>(&mut self, src: &S, t: Instant) -> [u8; 2] {
        let (c, over) = self.q.codes(src.sample(t));
        self.overload |= over;
        c
    }

    /// The codes of the span from `t` quiet until `q`: those of the quiet span the capture last
    /// took, if `t` is inside it (the inputs are the same: the same revision, and `q` its end),
    /// else the codes of a sample at `t`.
    fn quiet_codes<S: AnalogSource + ?Sized>(
        &mut self,
        src: &S,
        t: Instant,
        q: Instant,
    ) -> [u8; 2] {
        let revision = src.revision();
        if let Some(span) = self.quiet_span {
            if revision == Some(span.revision) && span.from <= t && q == span.until {
                return span.codes;
            }
        }
        let codes = self.codes_at(src, t);
        self.quiet_span = revision.map(|revision| QuietSpan {
            revision,
            from: t,
            until: q,
            codes,
        });
        codes
    }

    /// The trigger search over up to [`BLOCK`] busy samples from `st.k` (at most `avail`): each
    /// sample is processed exactly as a one-point span would be; the phase is left waiting after
    /// the last one, or in the post-trigger record from the sample that fires.
    fn wait_block<S: AnalogSource + ?Sized>(&mut self, src: &S, st: WaitState, avail: u64) {
        let mut buf = [[0.0f32; BLOCK]; 2];
        let b = avail.min(BLOCK as u64) as usize;
        let [b1, b2] = &mut buf;
        src.sample_block(self.t(st.k), self.period_ns, [&mut b1[..b], &mut b2[..b]]);
        let mut codes = [[0u8; 2]; BLOCK];
        let mut overs = [false; BLOCK];
        self.q
            .codes_each([&b1[..b], &b2[..b]], &mut codes[..b], &mut overs[..b]);
        self.take_codes(st, &codes[..b], &overs[..b]);
    }

    /// The trigger search over the codes `codes` of the samples from `st.k` (with their
    /// protection-limit flags `overs`): the phase is left waiting after the last one, or in the
    /// post-trigger record from the sample that fires.
    fn take_codes(&mut self, mut st: WaitState, codes: &[[u8; 2]], overs: &[bool]) {
        // the samples before the one that fires (all of them if none does) go to the ring at once
        let fired = self.first_firing(&st, codes);
        let taken = fired.unwrap_or(codes.len());
        // the protection limit counts up to the sample that fires, that one included
        let seen = fired.map_or(codes.len(), |j| j + 1);
        self.overload |= overs[..seen].iter().any(|&o| o);
        self.advance(&mut st, &codes[..taken]);
        self.ring.push_slice(&codes[..taken]);
        match fired {
            Some(j) => self.start_post(st.k, codes[j]),
            None => self.phase = Phase::Waiting(st),
        }
    }

    /// Within a span in which the trigger input stays constant ([`AnalogSource::steady_until`]),
    /// from `st.k` (at most `avail` samples): the first sample is taken as usual (it may fire on
    /// the way into the span), then the samples before the last `pretrigger` ones of the span or of
    /// the run (whichever ends first) are counted without being made. No sample in the span after
    /// the first can fire, and the ring drops them all before any trigger comes (the last
    /// `pretrigger` samples, all final, follow), so the record is the one of taking every sample.
    /// Whether it took any.
    fn skip_steady<S: AnalogSource + ?Sized>(
        &mut self,
        src: &S,
        mut st: WaitState,
        avail: u64,
    ) -> bool {
        let Some(m) = self.steady_span(src, &st, st.k + avail) else {
            return false;
        };
        // the last `pretrigger` samples before the end of the span or of this run (whichever
        // comes first: the inputs after `limit` may still change) are taken as usual
        let skip = m.saturating_sub(1 + self.pre as u64);
        if skip == 0 {
            return false;
        }
        let t = self.t(st.k);
        let c = self.codes_at(src, t);
        if self.fires(&st, c) {
            self.start_post(st.k, c);
            return true;
        }
        // the skipped samples' place in the ring, overwritten before it is read
        self.push_ring(c, 1 + skip);
        st.k += 1 + skip;
        st.filled = st.filled.saturating_add(1 + skip);
        st.prev = Some(c[self.trig_ch.unwrap_or(0)]);
        self.phase = Phase::Waiting(st);
        true
    }

    /// [`Acquisition::take_codes`] over the codes a look-ahead left for the samples from `st.k`
    /// (at most `avail`), if it was made from the inputs the source has now; whether it had any.
    fn take_scanned<S: AnalogSource + ?Sized>(
        &mut self,
        src: &S,
        st: WaitState,
        avail: u64,
    ) -> bool {
        let Some(key) = src.revision().map(|r| (r, self.forced_at)) else {
            return false;
        };
        let held = self.scanned.borrow();
        let Some((c, o)) = held.get(key, st.k, avail.min(BLOCK as u64) as usize) else {
            return false;
        };
        // the buffers are made (and zeroed) only once there are codes to take
        let mut codes = [[0u8; 2]; BLOCK];
        let mut overs = [false; BLOCK];
        let n = {
            codes[..c.len()].copy_from_slice(c);
            overs[..o.len()].copy_from_slice(o);
            c.len()
        };
        drop(held);
        self.take_codes(st, &codes[..n], &overs[..n]);
        true
    }

    /// Processes every sample with `t <= limit`.
    pub fn run_to<S: AnalogSource + ?Sized>(&mut self, src: &S, limit: Instant) {
        loop {
            match self.phase {
                Phase::Done => return,
                Phase::Waiting(mut st) => {
                    let avail = self.points_to(st.k, limit);
                    if avail == 0 {
                        return;
                    }
                    if self.take_scanned(src, st, avail) || self.skip_steady(src, st, avail) {
                        // samples the look-ahead already made from the same inputs, or a span
                        // in which the trigger input stays the same
                        continue;
                    }
                    let t = self.t(st.k);
                    let src_q = src.quiet_until(t);
                    let m = self.points_before(st.k, src_q).min(avail);
                    if m == 1 {
                        // Busy inputs: a block of samples, searched one by one.
                        self.wait_block(src, st, avail);
                        continue;
                    }
                    let c = self.quiet_codes(src, t, src_q);
                    match self.fires_in_span(&st, c, m) {
                        Some(j) => {
                            self.push_ring(c, j);
                            st.k += j;
                            self.start_post(st.k, c);
                        }
                        None => {
                            self.push_ring(c, m);
                            st.k += m;
                            st.filled = st.filled.saturating_add(m);
                            st.prev = Some(c[self.trig_ch.unwrap_or(0)]);
                            self.phase = Phase::Waiting(st);
                        }
                    }
                }
                Phase::Post { trigger_k, k } => {
                    let avail = self.points_to(k, limit);
                    if avail == 0 {
                        return;
                    }
                    let need = (SAMPLES - self.store[0].len()) as u64;
                    let n = avail.min(need);
                    let mut buf = [[0.0f32; BLOCK]; 2];
                    let [b1, b2] = &mut buf;
                    let mut j = 0u64;
                    while j < n {
                        let t = self.t(k + j);
                        let q = src.quiet_until(t);
                        let m = self.points_before(k + j, q).min(n - j);
                        if m > 1 {
                            // A constant span: the same codes at every point in it.
                            let c = self.quiet_codes(src, t, q);
                            for (store, &code) in self.store.iter_mut().zip(c.iter()) {
                                store.extend(std::iter::repeat_n(code, m as usize));
                            }
                            j += m;
                        } else {
                            let b = (n - j).min(BLOCK as u64) as usize;
                            src.sample_block(t, self.period_ns, [&mut b1[..b], &mut b2[..b]]);
                            self.overload |=
                                self.q.codes_block([&b1[..b], &b2[..b]], &mut self.store);
                            j += b as u64;
                        }
                    }
                    self.phase = if self.store[0].len() >= SAMPLES {
                        Phase::Done
                    } else {
                        Phase::Post {
                            trigger_k,
                            k: k + n,
                        }
                    };
                }
            }
        }
    }

    /// The time of the last sample of the record for a trigger at sample `trigger_k`.
    fn completion_for(&self, trigger_k: u64) -> Instant {
        self.t(trigger_k + (SAMPLES - self.pre - 1) as u64)
    }

    /// The samples from `st.k` (up to `until`) in a span in which the trigger input stays
    /// constant, when there are two or more and no manual trigger is pending.
    fn steady_span<S: AnalogSource + ?Sized>(
        &self,
        src: &S,
        st: &WaitState,
        until: u64,
    ) -> Option<u64> {
        let (Some(ch), None) = (self.trig_ch, self.forced_at) else {
            return None;
        };
        let t = self.t(st.k);
        let q = src.steady_until(t, ch);
        let m = if q > t {
            self.points_before(st.k, q).min(until - st.k)
        } else {
            0
        };
        (m > 1).then_some(m)
    }

    /// The finished record of both channels.
    pub fn into_store(self) -> Option<[Vec<u8>; 2]> {
        self.done().then_some(self.store)
    }
}

mod predict;
mod trigger;

#[cfg(test)]
mod tests;
