//! The codes a trigger look-ahead synthesised, kept for the capture itself.
//!
//! While the recorder waits for its trigger, `Acquisition::predict_completion` scans ahead of the
//! capture to find the sample that fires; `Acquisition::run_to` later takes those same samples.
//! When the source's inputs have not changed in between (the same `AnalogSource::revision` and
//! manual trigger request), the capture takes the codes the scan left here instead of
//! synthesising the samples a second time.

use station_time::Instant;

/// Samples the trigger prediction looks ahead while the inputs change.
pub(crate) const LOOKAHEAD: u64 = 256;

/// Samples held: a look-ahead and the part of the one before it the capture has not reached.
const CAP: usize = 2 * LOOKAHEAD as usize;

/// The inputs a scan was made from: the source's revision and the manual trigger request.
pub(crate) type Key = (u64, Option<Instant>);

/// The codes (and protection-limit flags) of samples `from .. from + len`, made from the
/// inputs `key`.
#[derive(Debug)]
pub(crate) struct Scanned {
    key: Option<Key>,
    from: u64,
    len: usize,
    codes: [[u8; 2]; CAP],
    over: [bool; CAP],
}

impl Scanned {
    /// Nothing held.
    pub(crate) fn new() -> Self {
        Scanned {
            key: None,
            from: 0,
            len: 0,
            codes: [[0; 2]; CAP],
            over: [false; CAP],
        }
    }

    /// Readies for codes from sample `k` on, made from the inputs `key`: what is held from sample
    /// `keep` (where the capture stands) up to `k` stays if it was made from the same inputs and
    /// ends at `k`; everything else is dropped.
    pub(crate) fn begin(&mut self, key: Key, k: u64, keep: u64) {
        let end = self.from + self.len as u64;
        if self.key == Some(key) && end == k && (self.from..=k).contains(&keep) {
            self.drop_before(keep);
        } else {
            (self.key, self.from, self.len) = (Some(key), k, 0);
        }
    }

    /// Goes on from sample `k` (the samples before it skipped): what is held stays only if it
    /// ends at `k`.
    pub(crate) fn skip_to(&mut self, k: u64) {
        if self.from + self.len as u64 != k {
            (self.from, self.len) = (k, 0);
        }
    }

    /// Appends the codes of the next samples (the oldest are dropped when full).
    pub(crate) fn push(&mut self, codes: &[[u8; 2]], over: &[bool]) {
        let n = codes.len().min(over.len()).min(CAP);
        if self.len + n > CAP {
            self.drop_before(self.from + (self.len + n - CAP) as u64);
        }
        self.codes[self.len..self.len + n].copy_from_slice(&codes[..n]);
        self.over[self.len..self.len + n].copy_from_slice(&over[..n]);
        self.len += n;
    }

    /// The codes and flags held for the samples from `k` on (at most `n` of them), if made from
    /// the inputs `key`.
    pub(crate) fn get(&self, key: Key, k: u64, n: usize) -> Option<(&[[u8; 2]], &[bool])> {
        if self.key != Some(key) || k < self.from {
            return None;
        }
        let j = usize::try_from(k - self.from)
            .ok()
            .filter(|&j| j < self.len)?;
        let m = (self.len - j).min(n);
        Some((&self.codes[j..j + m], &self.over[j..j + m]))
    }

    fn drop_before(&mut self, k: u64) {
        let d = usize::try_from(k.saturating_sub(self.from)).map_or(self.len, |d| d.min(self.len));
        self.codes.copy_within(d..self.len, 0);
        self.over.copy_within(d..self.len, 0);
        self.from += d as u64;
        self.len -= d;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn codes(from: u8, n: usize) -> Vec<[u8; 2]> {
        (0..n).map(|j| [from.wrapping_add(j as u8), 0]).collect()
    }

    #[test]
    fn holds_contiguous_scans_of_the_same_inputs() {
        let key = (7, None);
        let mut s = Scanned::new();
        s.begin(key, 100, 100);
        s.push(&codes(0, 256), &[false; 256]);
        assert_eq!(s.get(key, 150, 10).unwrap().0, &codes(50, 10)[..]);
        assert!(s.get((8, None), 150, 10).is_none(), "other inputs");
        assert!(s.get(key, 99, 10).is_none() && s.get(key, 356, 1).is_none());
        // the capture reached 300; a scan goes on from 356
        s.begin(key, 356, 300);
        s.push(&codes(0, 256), &[true; 256]);
        assert!(s.get(key, 299, 1).is_none(), "dropped before the capture");
        let (c, o) = s.get(key, 350, 20).unwrap();
        assert_eq!(c, &[codes(250, 6), codes(0, 14)].concat()[..]);
        assert_eq!(o, &[[false; 6].as_slice(), &[true; 14]].concat()[..]);
        // a scan that does not continue the held samples replaces them
        s.begin(key, 1000, 400);
        assert!(s.get(key, 400, 1).is_none());
    }

    #[test]
    fn keeps_the_newest_when_full() {
        let key = (1, Some(Instant::from_millis(3)));
        let mut s = Scanned::new();
        s.begin(key, 0, 0);
        for k in 0..5 {
            s.push(&codes((k * 200) as u8, 200), &[false; 200]);
        }
        assert!(s.get(key, 1000 - CAP as u64 - 1, 1).is_none());
        assert_eq!(
            s.get(key, 999, 5).unwrap().0,
            &codes((999 % 256) as u8, 1)[..]
        );
    }
}
