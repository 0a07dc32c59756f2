//! Threads that work behind the caller: lowest scheduling priority.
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
