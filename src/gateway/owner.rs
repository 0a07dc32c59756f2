//! Who owns the bus: one client at a time, the others wait (bounded) or hear that it is busy.
//!
//! A client becomes the owner with its first bus operation and stays the owner while it is
//! connected and keeps using the bus; it loses the bus when it disconnects or after `lease` without
//! a bus operation, when another client is waiting. Whoever takes over a bus that someone else used
//! last is told so ([`Acquired::TookOver`]), so the rig's port can be driven safe first.
//!
//! # Contract
//! - [`Owner::acquire`] returns within `wait` (plus scheduling).
//! - At most one client holds the bus at any time.

use std::sync::{Condvar, Mutex};
use std::time::{Duration, Instant};

/// The outcome of [`Owner::acquire`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Acquired {
    /// The client already owned the bus, or it was free and nobody else had used it.
    Kept,
    /// The client took the bus over from another (or after another had used it).
    TookOver,
}

#[derive(Debug)]
struct State {
    owner: Option<u64>,
    last_user: Option<u64>,
    last_use: Instant,
}

/// The bus ownership, shared by every connection.
#[derive(Debug)]
pub struct Owner {
    state: Mutex<State>,
    freed: Condvar,
    lease: Duration,
}

impl Owner {
    /// Ownership with the given idle lease.
    pub fn new(lease: Duration) -> Self {
        Owner {
            state: Mutex::new(State {
                owner: None,
                last_user: None,
                last_use: Instant::now(),
            }),
            freed: Condvar::new(),
            lease,
        }
    }

    /// Makes `client` the owner, waiting up to `wait`; `None` when the bus stayed busy.
    pub fn acquire(&self, client: u64, wait: Duration) -> Option<Acquired> {
        let deadline = Instant::now() + wait;
        let mut s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        loop {
            let now = Instant::now();
            let free = match s.owner {
                None => true,
                Some(c) if c == client => true,
                Some(_) => now.duration_since(s.last_use) >= self.lease,
            };
            if free {
                let took = s.last_user.is_some_and(|c| c != client);
                s.owner = Some(client);
                s.last_user = Some(client);
                s.last_use = now;
                return Some(if took {
                    Acquired::TookOver
                } else {
                    Acquired::Kept
                });
            }
            if now >= deadline {
                return None;
            }
            let until_lease = (s.last_use + self.lease).saturating_duration_since(now);
            let nap = deadline
                .duration_since(now)
                .min(until_lease)
                .max(Duration::from_millis(1));
            s = self
                .freed
                .wait_timeout(s, nap)
                .unwrap_or_else(|e| e.into_inner())
                .0;
        }
    }

    /// `client` is gone: frees the bus if it held it; true if it did.
    pub fn release(&self, client: u64) -> bool {
        let mut s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        if s.owner == Some(client) {
            s.owner = None;
            self.freed.notify_all();
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_owner_others_wait_then_take_over() {
        let o = Owner::new(Duration::from_millis(50));
        assert_eq!(o.acquire(1, Duration::ZERO), Some(Acquired::Kept));
        assert_eq!(o.acquire(2, Duration::from_millis(5)), None);
        assert_eq!(o.acquire(1, Duration::ZERO), Some(Acquired::Kept));
        // after the lease, a waiting client gets it
        assert_eq!(
            o.acquire(2, Duration::from_millis(500)),
            Some(Acquired::TookOver)
        );
        assert!(!o.release(1));
        assert!(o.release(2));
        assert_eq!(o.acquire(2, Duration::ZERO), Some(Acquired::Kept));
    }
}
