//! The recorder's pre-trigger ring: the codes of the last `pretrigger` samples taken while
//! waiting for the trigger, in a fixed buffer per channel written in runs.
//!
//! The two channels are kept apart (as the record stores them), so a run of one repeated code is
//! a fill of each channel's bytes and the record's pre-trigger part is two copies per channel. A
//! run that overwrites the whole ring (a quiet span while waiting) is only noted: the ring is
//! filled with its code when it is next written in part, or read.

/// The codes of the last `cap` samples taken while waiting (the pre-trigger part of the record):
/// a fixed ring per channel written in runs, oldest overwritten first.
#[derive(Debug)]
pub(crate) struct PreRing {
    buf: [Vec<u8>; 2],
    cap: usize,
    /// Where the next code goes.
    head: usize,
    len: usize,
    /// The code every slot holds, when the last run overwrote them all (not written to `buf`).
    filled_with: Option<[u8; 2]>,
}

impl PreRing {
    pub(crate) fn new(cap: usize) -> Self {
        PreRing {
            buf: [vec![0; cap], vec![0; cap]],
            cap,
            head: 0,
            len: 0,
            filled_with: None,
        }
    }

    /// Writes out a noted fill.
    fn fill_out(&mut self) {
        if let Some(c) = self.filled_with.take() {
            for (buf, &code) in self.buf.iter_mut().zip(&c) {
                buf.fill(code);
            }
        }
    }

    /// Appends `n` copies of `c`.
    pub(crate) fn push_repeat(&mut self, c: [u8; 2], n: u64) {
        if self.cap == 0 || n == 0 {
            return;
        }
        let n = usize::try_from(n).unwrap_or(usize::MAX);
        if n >= self.cap {
            self.filled_with = Some(c);
            (self.head, self.len) = (0, self.cap);
            return;
        }
        self.fill_out();
        let first = n.min(self.cap - self.head);
        for (buf, &code) in self.buf.iter_mut().zip(&c) {
            buf[self.head..self.head + first].fill(code);
            buf[..n - first].fill(code);
        }
        self.advance(n);
    }

    /// Appends the codes `cs` in order.
    pub(crate) fn push_slice(&mut self, cs: &[[u8; 2]]) {
        if self.cap == 0 || cs.is_empty() {
            return;
        }
        self.fill_out();
        let cs = &cs[cs.len().saturating_sub(self.cap)..];
        let first = cs.len().min(self.cap - self.head);
        let (to_end, from_start) = cs.split_at(first);
        let [a, b] = &mut self.buf;
        let (a_older, a_newer) = a.split_at_mut(self.head);
        let (b_older, b_newer) = b.split_at_mut(self.head);
        // both channels in one pass over the codes
        for (a, b, cs) in [(a_newer, b_newer, to_end), (a_older, b_older, from_start)] {
            for ((a, b), c) in a.iter_mut().zip(b.iter_mut()).zip(cs) {
                (*a, *b) = (c[0], c[1]);
            }
        }
        self.advance(cs.len());
    }

    pub(crate) fn clear(&mut self) {
        (self.head, self.len, self.filled_with) = (0, 0, None);
    }

    fn advance(&mut self, n: usize) {
        self.head = (self.head + n) % self.cap;
        self.len = (self.len + n).min(self.cap);
    }

    /// Appends channel `ch`'s codes held, oldest first, to `out`.
    pub(crate) fn append_to(&self, ch: usize, out: &mut Vec<u8>) {
        let buf = &self.buf[ch];
        if let Some(c) = self.filled_with {
            out.resize(out.len() + self.cap, c[ch]);
        } else if self.len < self.cap {
            out.extend_from_slice(&buf[..self.len]);
        } else {
            let (newer, older) = buf.split_at(self.head);
            out.extend_from_slice(older);
            out.extend_from_slice(newer);
        }
    }
}
