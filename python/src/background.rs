//! Threads that work beside the caller: the lowest scheduling priority for helpers, and the
//! caller moved off the CPU of a thread it works beside.
//!
//! The scheduler tends to wake a thread on the core of the thread that woke it, and a newly woken
//! thread of normal priority preempts the one running there: a removal or a parse handed to a
//! helper thread would then run on the caller's core while the caller waits for it, the other
//! core idle. A helper at idle priority (`SCHED_IDLE` on Linux) never preempts the caller; it runs
//! on a free core, or when the caller waits for it.

/// Gives the calling thread the lowest scheduling priority (a no-op off Linux, or when refused).
pub fn lower_this_thread() {
    #[cfg(target_os = "linux")]
    {
        let param = libc::sched_param { sched_priority: 0 };
        // SAFETY: `sched_setscheduler` with pid 0 changes only the calling thread, reading
        // `param`, which lives across the call.
        let _ = unsafe { libc::sched_setscheduler(0, libc::SCHED_IDLE, &param) };
    }
}

/// Spawns `f` on a thread named `name` at the lowest priority; `false` when no thread could be
/// started.
pub fn spawn(name: &str, f: impl FnOnce() + Send + 'static) -> bool {
    std::thread::Builder::new()
        .name(name.into())
        .spawn(move || {
            lower_this_thread();
            f()
        })
        .is_ok()
}

/// The CPU the calling thread runs on (`None` off Linux).
pub fn current_cpu() -> Option<usize> {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: `sched_getcpu` has no arguments and only reads the calling thread's state.
        let c = unsafe { libc::sched_getcpu() };
        usize::try_from(c).ok()
    }
    #[cfg(not(target_os = "linux"))]
    None
}

/// The calling thread kept off one CPU until this guard drops, which gives the thread its own
/// CPUs back. The scheduler tends to wake a thread on the CPU of the thread that woke it; when
/// both then have work, one waits for the other until the next rebalance (milliseconds), the
/// other CPU idle. Moving the woken thread away for the work lets both run.
pub struct AwayFrom {
    #[cfg(target_os = "linux")]
    saved: libc::cpu_set_t,
}

impl AwayFrom {
    /// Moves the calling thread off `cpu` when it runs there and may run elsewhere; `None` when
    /// it need not or cannot move.
    pub fn cpu(cpu: usize) -> Option<AwayFrom> {
        #[cfg(target_os = "linux")]
        {
            if current_cpu()? != cpu || cpu >= libc::CPU_SETSIZE as usize {
                return None;
            }
            let size = std::mem::size_of::<libc::cpu_set_t>();
            // SAFETY: a zeroed `cpu_set_t` is the empty set; `sched_getaffinity` and
            // `sched_setaffinity` with pid 0 read and change only the calling thread's mask,
            // through pointers to sets that live across the calls.
            unsafe {
                let mut saved: libc::cpu_set_t = std::mem::zeroed();
                if libc::sched_getaffinity(0, size, &mut saved) != 0 {
                    return None;
                }
                let mut away = saved;
                libc::CPU_CLR(cpu, &mut away);
                if libc::CPU_COUNT(&away) == 0 || libc::sched_setaffinity(0, size, &away) != 0 {
                    return None;
                }
                Some(AwayFrom { saved })
            }
        }
        #[cfg(not(target_os = "linux"))]
        {
            let _ = cpu;
            None
        }
    }
}

impl Drop for AwayFrom {
    fn drop(&mut self) {
        #[cfg(target_os = "linux")]
        // SAFETY: as in `AwayFrom::cpu`: the calling thread's own mask, restored from `saved`.
        unsafe {
            libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &self.saved);
        }
    }
}

#[cfg(all(test, target_os = "linux"))]
mod tests {
    use super::*;

    fn mask() -> Vec<usize> {
        let mut set: libc::cpu_set_t = unsafe { std::mem::zeroed() };
        let size = std::mem::size_of::<libc::cpu_set_t>();
        assert_eq!(unsafe { libc::sched_getaffinity(0, size, &mut set) }, 0);
        (0..libc::CPU_SETSIZE as usize)
            .filter(|&c| unsafe { libc::CPU_ISSET(c, &set) })
            .collect()
    }

    #[test]
    fn the_thread_leaves_the_cpu_and_gets_its_cpus_back() {
        let before = mask();
        let here = current_cpu().unwrap();
        match AwayFrom::cpu(here) {
            Some(away) => {
                assert_ne!(current_cpu(), Some(here), "still on {here}");
                assert!(!mask().contains(&here));
                drop(away);
            }
            // A thread allowed one CPU only stays where it is.
            None => assert_eq!(before.len(), 1, "{before:?}"),
        }
        assert_eq!(mask(), before);
        // Off another CPU than its own there is nothing to do.
        let other = before.iter().copied().find(|&c| Some(c) != current_cpu());
        if let Some(c) = other {
            assert!(AwayFrom::cpu(c).is_none());
        }
    }
}
