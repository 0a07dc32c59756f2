//! The trigger search over a run of codes: which sample fires first, found from the run as a
//! whole rather than by asking [`Acquisition::fires`] of each sample in turn. A sample fires when
//! the pre-trigger ring is full and either the manual trigger's time has come (the first such
//! sample is found by bisection: time grows with the index) or the trigger channel crosses the
//! level from the previous sample (a scan over adjacent pairs of codes).

use super::{Acquisition, WaitState};

impl Acquisition {
    /// Index of the first of `codes` (the samples from `st.k`) that fires: the same sample as
    /// [`Acquisition::fires`] tried on each in turn with the state advanced over those before.
    pub(super) fn first_firing(&self, st: &WaitState, codes: &[[u8; 2]]) -> Option<usize> {
        let n = codes.len();
        // the first sample with the ring full
        let start = usize::try_from((self.pre as u64).saturating_sub(st.filled))
            .unwrap_or(usize::MAX)
            .min(n);
        // the first sample at or after the manual trigger's time
        let by_time = match self.forced_at {
            Some(f) => {
                let (mut lo, mut hi) = (start, n);
                while lo < hi {
                    let mid = lo + (hi - lo) / 2;
                    if self.t(st.k + mid as u64) < f {
                        lo = mid + 1;
                    } else {
                        hi = mid;
                    }
                }
                lo
            }
            None => n,
        };
        let by_level = self.trig_ch.and_then(|ch| {
            let crosses = |p: u8, x: u8| {
                if self.rising {
                    p < self.level && x >= self.level
                } else {
                    p > self.level && x <= self.level
                }
            };
            if start >= by_time {
                return None;
            }
            if start == 0 && st.prev.is_some_and(|p| crosses(p, codes[0][ch])) {
                return Some(0);
            }
            let from = start.max(1);
            if from >= by_time {
                return None;
            }
            codes[from - 1..by_time]
                .windows(2)
                .position(|w| crosses(w[0][ch], w[1][ch]))
                .map(|j| j + from)
        });
        by_level.or((by_time < n).then_some(by_time))
    }

    /// `st` advanced over `codes`, none of which fires.
    pub(super) fn advance(&self, st: &mut WaitState, codes: &[[u8; 2]]) {
        if let Some(last) = codes.last() {
            st.k += codes.len() as u64;
            st.filled = st.filled.saturating_add(codes.len() as u64);
            st.prev = Some(last[self.trig_ch.unwrap_or(0)]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Acquisition, WaitState};
    use crate::panel::{Panel, Period, TriggerSource};
    use proptest::prelude::*;
    use station_time::{Duration, Instant};

    /// The oracle: [`Acquisition::fires`] on each sample in turn, the state advanced after each.
    fn each(a: &Acquisition, mut st: WaitState, codes: &[[u8; 2]]) -> (Option<usize>, WaitState) {
        for (j, &c) in codes.iter().enumerate() {
            if a.fires(&st, c) {
                return (Some(j), st);
            }
            st.k += 1;
            st.filled += 1;
            st.prev = Some(c[a.trig_ch.unwrap_or(0)]);
        }
        (None, st)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn the_run_search_finds_the_sample_each_would(
            source in 0u8..3, rising in any::<bool>(), level in 120u8..136, pre in 0u16..40,
            k in 0u64..100, filled in 0u64..60, prev in proptest::option::of(115u8..141),
            forced in proptest::option::of(0u64..400),
            codes in proptest::collection::vec((115u8..141, 115u8..141), 0..300),
        ) {
            let p = Panel {
                period: Period::from_nanos(1000).unwrap(),
                trigger_source: [TriggerSource::A, TriggerSource::B, TriggerSource::Manual]
                    [source as usize],
                rising,
                level,
                pretrigger: pre,
                ..Panel::default()
            };
            let mut a = Acquisition::new(&p, Instant::ZERO);
            a.forced_at = forced.map(|us| Instant::ZERO + Duration::from_micros(us));
            let codes: Vec<[u8; 2]> = codes.into_iter().map(|(x, y)| [x, y]).collect();
            let st = WaitState { k, filled, prev };
            let (want, want_st) = each(&a, st, &codes);
            let got = a.first_firing(&st, &codes);
            prop_assert_eq!(got, want);
            let mut got_st = st;
            a.advance(&mut got_st, &codes[..got.unwrap_or(codes.len())]);
            prop_assert_eq!(
                (got_st.k, got_st.filled, got_st.prev),
                (want_st.k, want_st.filled, want_st.prev)
            );
        }
    }
}
