//! The recorder's completion hint: [`Acquisition::predict_completion`], from a short trigger
//! search ahead of the capture ([`Acquisition::scan`]) that is kept while the inputs stay the same
//! (the look-ahead, its codes in [`Scanned`]) and, for a capture inside a quiet span, the
//! prediction made at the span's start ([`QuietPrediction`]).

use super::{Acquisition, Lookahead, Phase, WaitState, LOOKAHEAD, LOOKAHEAD_CHUNK};
use crate::scanned::{Key, Scanned};
use crate::AnalogSource;
use station_time::Instant;

/// A prediction made at the start `st` of a span quiet until `q` (samples `st.k .. end_k`, codes
/// `c`) from the inputs `key`, that a prediction at any later state inside the span gives again
/// without working anything out: the trigger fires inside the span (at the same sample), or
/// nothing will change, or the kept look-ahead after the span holds the sample that fires
/// (predicting from inside the span skips to the same sample after it, with the same state).
#[derive(Clone, Copy, Debug)]
pub(super) struct QuietPrediction {
    key: Key,
    st: WaitState,
    q: Instant,
    end_k: u64,
    c: [u8; 2],
    answer: Option<Instant>,
}

impl QuietPrediction {
    /// Whether a prediction at `now` (from the inputs `key`, quiet until `q`) is this one: the
    /// same inputs and span, and `now` the state of taking the span's codes from `st` on (the
    /// trigger on channel `ch`).
    pub(super) fn holds(&self, key: Key, now: &WaitState, q: Instant, ch: usize) -> bool {
        let st = &self.st;
        let inside = if now.k == st.k {
            now.filled == st.filled && now.prev == st.prev
        } else {
            st.k < now.k
                && now.k < self.end_k
                && now.filled == st.filled.saturating_add(now.k - st.k)
                && now.prev == Some(self.c[ch])
        };
        inside && key == self.key && q == self.q
    }
}

impl Acquisition {
    /// When the capture will be complete (a hint): exact once triggered; while waiting, from a
    /// short look-ahead of the current inputs, else the end of the look-ahead; `None` when nothing
    /// will change (the inputs are quiet for ever and no manual trigger is pending).
    ///
    /// A look-ahead is kept while the source's [`AnalogSource::revision`] stays the same: a
    /// later prediction from inside it continues where it stopped (or returns the trigger it
    /// found) instead of synthesising the same samples again. A prediction made at the start of
    /// a quiet span is kept too, when one from later in the span would give it without working
    /// anything out: asked again while the capture is inside the same span (the same inputs,
    /// the same [`AnalogSource::quiet_until`]), it is the answer, with no sample taken.
    pub fn predict_completion<S: AnalogSource + ?Sized>(&self, src: &S) -> Option<Instant> {
        match self.phase {
            Phase::Done => None,
            Phase::Post { trigger_k, .. } => Some(self.completion_for(trigger_k)),
            Phase::Waiting(st) => {
                let t0 = self.t(st.k);
                let q = src.quiet_until(t0);
                let key = src.revision().map(|r| (r, self.forced_at));
                let kept = self.quiet.take();
                if let (Some(p), Some(key)) = (kept, key) {
                    if q > t0 && p.holds(key, &st, q, self.trig_ch.unwrap_or(0)) {
                        self.quiet.set(kept);
                        return p.answer;
                    }
                }
                self.predict_waiting(src, st, (t0, q), key)
            }
        }
    }

    /// [`Acquisition::predict_completion`] while waiting at `st` (sample time `t0`, quiet until
    /// `q`), worked out; kept as a [`QuietPrediction`] when made from a quiet span and a later
    /// prediction inside the span would give it again without working anything out.
    fn predict_waiting<S: AnalogSource + ?Sized>(
        &self,
        src: &S,
        st: WaitState,
        (t0, q): (Instant, Instant),
        key: Option<Key>,
    ) -> Option<Instant> {
        let at = st.k; // where the capture stands
        let mut span = None;
        let mut next = st;
        if q > t0 {
            let m = self.points_before(st.k, q);
            let (c, _) = self.q.codes(src.sample(t0));
            let keep = move |answer| {
                if let Some(key) = key {
                    let end_k = st.k + m;
                    let p = QuietPrediction {
                        key,
                        st,
                        q,
                        end_k,
                        c,
                        answer,
                    };
                    self.quiet.set(Some(p));
                }
                answer
            };
            if let Some(j) = self.fires_in_span(&st, c, m) {
                return keep(Some(self.completion_for(st.k + j)));
            }
            if q == Instant::MAX {
                return keep(None);
            }
            // Skip the quiet span, then look ahead into what follows it.
            next.prev = Some(c[self.trig_ch.unwrap_or(0)]);
            next.filled = next.filled.saturating_add(m);
            next.k += m;
            span = Some(keep);
        }
        let until = next.k + LOOKAHEAD;
        let kept = self
            .lookahead
            .get()
            .filter(|la| Some(la.key) == key && la.from <= next.k && next.k <= la.reached());
        let outcome = match (kept, key) {
            // Inside a look-ahead made from the same inputs: go on from where it stopped.
            (Some(la), _) => match la.outcome {
                Ok(fire_k) => Ok(fire_k),
                Err(end) => self.resume_lookahead(src, la.key, (la.from, at), end, until),
            },
            (None, Some(key)) => self.resume_lookahead(src, key, (next.k, at), next, until),
            (None, None) => return Some(self.scan_time(self.scan(src, next, until, None))),
        };
        let answer = Some(self.scan_time(outcome));
        match (span, outcome) {
            // a prediction from inside the span finds the trigger in the kept look-ahead
            (Some(keep), Ok(_)) => keep(answer),
            _ => answer,
        }
    }

    /// Scans from `st` up to sample `until` and keeps the look-ahead (begun at sample `from`) for
    /// the inputs `key`, and its codes for the capture (which stands at sample `at`); the
    /// sample that fires, else the state at `until`.
    fn resume_lookahead<S: AnalogSource + ?Sized>(
        &self,
        src: &S,
        key: Key,
        (from, at): (u64, u64),
        st: WaitState,
        until: u64,
    ) -> Result<u64, WaitState> {
        let mut held = self.scanned.borrow_mut();
        held.begin(key, st.k, at);
        let outcome = self.scan(src, st, until, Some(&mut held));
        self.lookahead.set(Some(Lookahead { key, from, outcome }));
        outcome
    }

    /// What a look-ahead predicts: the completion for the sample that fires, else the time the
    /// scan reached.
    fn scan_time(&self, outcome: Result<u64, WaitState>) -> Instant {
        match outcome {
            Ok(fire_k) => self.completion_for(fire_k),
            Err(end) => self.t(end.k),
        }
    }

    /// The trigger search over the samples from `st.k` up to (not including) `until`, in short
    /// blocks as the capture itself takes its samples (a trigger often comes early: no need to
    /// synthesise the whole look-ahead): the sample that fires, or the state at `until`. The
    /// codes made go to `keep`, if given.
    fn scan<S: AnalogSource + ?Sized>(
        &self,
        src: &S,
        mut st: WaitState,
        until: u64,
        mut keep: Option<&mut Scanned>,
    ) -> Result<u64, WaitState> {
        let mut buf = [[0.0f32; LOOKAHEAD_CHUNK]; 2];
        let [b1, b2] = &mut buf;
        let mut codes = [[0u8; 2]; LOOKAHEAD_CHUNK];
        let mut overs = [false; LOOKAHEAD_CHUNK];
        while st.k < until {
            if let Some(m) = self.steady_span(src, &st, until) {
                // the trigger input stays the same: only the span's first sample can fire
                let (c, _) = self.q.codes(src.sample(self.t(st.k)));
                if self.fires(&st, c) {
                    return Ok(st.k);
                }
                st.prev = Some(c[self.trig_ch.unwrap_or(0)]);
                st.filled += m;
                st.k += m;
                if let Some(keep) = keep.as_deref_mut() {
                    keep.skip_to(st.k);
                }
                continue;
            }
            let b = (until - st.k).min(LOOKAHEAD_CHUNK as u64) as usize;
            src.sample_block(self.t(st.k), self.period_ns, [&mut b1[..b], &mut b2[..b]]);
            self.q
                .codes_each([&b1[..b], &b2[..b]], &mut codes[..b], &mut overs[..b]);
            if let Some(keep) = keep.as_deref_mut() {
                keep.push(&codes[..b], &overs[..b]);
            }
            match self.first_firing(&st, &codes[..b]) {
                Some(j) => return Ok(st.k + j as u64),
                None => self.advance(&mut st, &codes[..b]),
            }
        }
        Err(st)
    }
}
