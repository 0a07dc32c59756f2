//! Run-time choice of the vector unit for the simulator's hot loops.
//!
//! The host binary is built for the x86-64 baseline (SSE2), so it runs on any x86-64 machine. The
//! recorder's synthesis and quantizer are plain loops over arrays that the compiler vectorises;
//! on the baseline they get two `f64` (four `f32`) lanes and no vector 64-bit multiply, so the
//! noise hash is emulated. [`widest`] runs a closure through a copy compiled with AVX2 when the CPU
//! has it (checked once, cached by `std`), else through the baseline copy.
//!
//! The results are the same bit for bit on either path: AVX2 changes only how many lanes an
//! operation takes, not the IEEE arithmetic (Rust does not contract `a * b + c` into a fused
//! multiply-add, and FMA is not enabled here).
//!
//! [`baseline_only`] runs a closure with the choice turned off on its thread, so tests can compare
//! the two paths bit for bit.
//!
//! The closure's code is compiled into the AVX2 copy only where it is inlined into it, so the
//! closure and the functions it calls in its loops are `#[inline(always)]` (or small enough to be
//! inlined): a call that is not inlined runs its baseline code.
//!
//! ```
//! let mut x = [1.0f64; 64];
//! simd_dispatch::widest(
//!     #[inline(always)]
//!     || x.iter_mut().for_each(|v| *v *= 2.0),
//! );
//! assert!(x.iter().all(|v| *v == 2.0));
//! ```
#![deny(missing_docs)]

use std::cell::Cell;

std::thread_local! {
    /// Whether [`widest`] takes the baseline path on this thread ([`baseline_only`]).
    static BASELINE: Cell<bool> = const { Cell::new(false) };
}

/// Runs `f` with every [`widest`] inside it (on this thread) taking the baseline path.
pub fn baseline_only<R>(f: impl FnOnce() -> R) -> R {
    let was = BASELINE.replace(true);
    let r = f();
    BASELINE.set(was);
    r
}

/// Runs `f`, compiled for AVX2 when the CPU has it, else for the build's baseline.
#[inline(always)]
pub fn widest<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        if !BASELINE.get() && std::is_x86_feature_detected!("avx2") {
            // SAFETY: `avx2` needs the AVX2 instructions, and the CPU has them (checked above).
            #[allow(unsafe_code)]
            return unsafe { avx2(f) };
        }
    }
    f()
}

/// `f()` compiled with AVX2 (its body is `f` inlined).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}

#[cfg(test)]
mod tests {
    use super::{baseline_only, widest};

    /// The noise hash's kind of loop (64-bit multiplies, float conversion) gives the same bits on
    /// the dispatched path as on the baseline.
    #[test]
    fn the_dispatched_loop_gives_the_baseline_bits() {
        let run = |out: &mut [f64]| {
            for (k, o) in out.iter_mut().enumerate() {
                let h = (k as u64 ^ 0x9E37_79B9_7F4A_7C15).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                *o = (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64) * 3.7 + 0.1 / (k as f64 + 1.0);
            }
        };
        let mut base = vec![0.0; 1000];
        let mut wide = vec![0.0; 1000];
        baseline_only(|| {
            widest(
                #[inline(always)]
                || run(&mut base),
            )
        });
        widest(
            #[inline(always)]
            || run(&mut wide),
        );
        assert_eq!(
            base.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            wide.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
    }
}
