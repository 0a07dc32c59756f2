//! The recorder's pre-trigger ring: the codes of the last `pretrigger` samples taken while
//! waiting for the trigger, in a fixed buffer written in runs.

/// The codes of the last `cap` samples taken while waiting (the pre-trigger part of the record):
/// a fixed ring written in runs, oldest overwritten first.
#[derive(Debug)]
pub(crate) struct PreRing {
    buf: Vec<[u8; 2]>,
    cap: usize,
    /// Where the next code goes.
    head: usize,
    len: usize,
}

impl PreRing {
    pub(crate) fn new(cap: usize) -> Self {
        PreRing {
            buf: vec![[0; 2]; cap],
            cap,
            head: 0,
            len: 0,
        }
    }

    /// Appends `n` copies of `c`.
    pub(crate) fn push_repeat(&mut self, c: [u8; 2], n: u64) {
        if self.cap == 0 || n == 0 {
            return;
        }
        let n = usize::try_from(n).unwrap_or(usize::MAX);
        if n >= self.cap {
            self.buf.fill(c);
            (self.head, self.len) = (0, self.cap);
            return;
        }
        let first = n.min(self.cap - self.head);
        self.buf[self.head..self.head + first].fill(c);
        self.buf[..n - first].fill(c);
        self.advance(n);
    }

    /// Appends the codes `cs` in order.
    pub(crate) fn push_slice(&mut self, cs: &[[u8; 2]]) {
        if self.cap == 0 || cs.is_empty() {
            return;
        }
        let cs = &cs[cs.len().saturating_sub(self.cap)..];
        let first = cs.len().min(self.cap - self.head);
        self.buf[self.head..self.head + first].copy_from_slice(&cs[..first]);
        self.buf[..cs.len() - first].copy_from_slice(&cs[first..]);
        self.advance(cs.len());
    }

    pub(crate) fn clear(&mut self) {
        (self.head, self.len) = (0, 0);
    }

    pub(crate) fn advance(&mut self, n: usize) {
        self.head = (self.head + n) % self.cap;
        self.len = (self.len + n).min(self.cap);
    }

    /// The codes held, oldest first, as two runs.
    pub(crate) fn halves(&self) -> (&[[u8; 2]], &[[u8; 2]]) {
        if self.len < self.cap {
            (&self.buf[..self.len], &[])
        } else {
            let (newer, older) = self.buf.split_at(self.head);
            (older, newer)
        }
    }
}
