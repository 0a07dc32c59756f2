//! The thesis' analysis of an Experiment 1 sweep (chapter 5.3): the reduction of the subsequent
//! bounce by the arc, and the energy check of eq. 2.26.
//!
//! **Reduction.** Figs 5.15-5.18 plot the cycle means of the subsequent electrical bounce T'_e
//! against the mechanical T'_m; at 12 A the points follow `T'_e = max(0, T'_m - c)` with c about
//! 0.3 ms. [`fit_reduction`] finds the least-squares c over a set of cycle means exactly (the sum
//! of squares is piecewise quadratic in c, with breaks at the T'_m values), and
//! [`bootstrap_sd`] its standard error by resampling the cycles.
//!
//! **Energy.** With the arc at its minimum voltage V_m for the whole bounce of a d.c. make from a
//! supply V_s with the steady current I_s, the arc energy of a set of makes is
//! `E = V_m I_s (1 - V_m / V_s) sum(T_e)` (eq. 2.26); [`eq_2_26`] gives it, to compare with the
//! energy the recorder integrated.
//!
//! ```
//! use contact_station::sweep::analysis::fit_reduction;
//! let points: Vec<(f64, f64)> = [0.1, 0.2, 0.5, 0.8, 1.0].iter().map(|&m| (m, (m - 0.3f64).max(0.0))).collect();
//! let fit = fit_reduction(&points).unwrap();
//! assert!((fit.c_ms - 0.3).abs() < 1e-9 && fit.rms_ms < 1e-9);
//! ```

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// A fitted reduction `T'_e = max(0, T'_m - c)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Reduction {
    /// The reduction c, ms.
    pub c_ms: f64,
    /// Root mean square residual, ms.
    pub rms_ms: f64,
    /// Cycle means fitted.
    pub cycles: usize,
}

/// The least-squares c of `T'_e = max(0, T'_m - c)` over `(T'_m, T'_e)` points (ms), c >= 0;
/// `None` without points.
pub fn fit_reduction(points: &[(f64, f64)]) -> Option<Reduction> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    if pts.is_empty() {
        return None;
    }
    let sse = |c: f64| -> f64 {
        pts.iter()
            .map(|&(x, y)| {
                let r = y - (x - c).max(0.0);
                r * r
            })
            .sum()
    };
    // Between consecutive breaks the points with x > c are fixed: the optimum there is the mean
    // of their (x - y), clamped into the interval. Try every interval and keep the best.
    let mut breaks: Vec<f64> = pts.iter().map(|p| p.0.max(0.0)).collect();
    breaks.push(0.0);
    breaks.sort_by(f64::total_cmp);
    breaks.dedup();
    let mut best = (0.0, sse(0.0));
    for (k, &lo) in breaks.iter().enumerate() {
        let hi = breaks.get(k + 1).copied().unwrap_or(f64::INFINITY);
        let active: Vec<f64> = pts.iter().filter(|p| p.0 > lo).map(|p| p.0 - p.1).collect();
        let c = if active.is_empty() {
            lo
        } else {
            (active.iter().sum::<f64>() / active.len() as f64).clamp(lo, hi)
        };
        let e = sse(c);
        if e < best.1 {
            best = (c, e);
        }
    }
    Some(Reduction {
        c_ms: best.0,
        rms_ms: (best.1 / pts.len() as f64).sqrt(),
        cycles: pts.len(),
    })
}

/// Standard deviation of the fitted c over `resamples` bootstrap resamples of `points` (drawn
/// with a generator seeded by `seed`: the same figure every run); `None` below two points.
pub fn bootstrap_sd(points: &[(f64, f64)], resamples: usize, seed: u64) -> Option<f64> {
    if points.len() < 2 || resamples < 2 {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut cs = Vec::with_capacity(resamples);
    let mut sample = vec![(0.0, 0.0); points.len()];
    for _ in 0..resamples {
        for s in sample.iter_mut() {
            *s = points[rng.random_range(0..points.len())];
        }
        if let Some(f) = fit_reduction(&sample) {
            cs.push(f.c_ms);
        }
    }
    let n = cs.len() as f64;
    let mean = cs.iter().sum::<f64>() / n;
    Some((cs.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt())
}

/// Eq. 2.26: the arc energy (J) of d.c. makes whose total bounce times add up to `sum_bounce_s`,
/// at minimum arc voltage `v_m`, supply `v_s` and steady current `i_s`.
pub fn eq_2_26(v_m: f64, v_s: f64, i_s: f64, sum_bounce_s: f64) -> f64 {
    if v_s <= v_m {
        return 0.0;
    }
    v_m * i_s * (1.0 - v_m / v_s) * sum_bounce_s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_finds_the_reduction_of_noisy_points() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let pts: Vec<(f64, f64)> = (0..200)
            .map(|_| {
                let m: f64 = rng.random_range(0.0..1.2);
                let noise: f64 = rng.random_range(-0.05..0.05);
                (m, ((m - 0.3).max(0.0) + noise).max(0.0))
            })
            .collect();
        let f = fit_reduction(&pts).unwrap();
        assert!((f.c_ms - 0.3).abs() < 0.02, "{f:?}");
        assert!(f.rms_ms < 0.05, "{f:?}");
        let sd = bootstrap_sd(&pts, 100, 1).unwrap();
        assert!(sd > 0.0 && sd < 0.02, "{sd}");
        assert_eq!(
            bootstrap_sd(&pts, 100, 1),
            Some(sd),
            "seeded: the same figure"
        );
    }

    #[test]
    fn no_reduction_and_all_reduced_are_the_ends() {
        let same: Vec<(f64, f64)> = [0.2, 0.4, 0.9].iter().map(|&m| (m, m)).collect();
        assert_eq!(fit_reduction(&same).unwrap().c_ms, 0.0);
        let zero: Vec<(f64, f64)> = [0.2, 0.4, 0.9].iter().map(|&m| (m, 0.0)).collect();
        let f = fit_reduction(&zero).unwrap();
        assert!(f.c_ms >= 0.9 && f.rms_ms < 1e-12, "{f:?}");
        assert_eq!(fit_reduction(&[]), None);
        assert_eq!(bootstrap_sd(&zero[..1], 10, 0), None);
    }

    #[test]
    fn eq_2_26_matches_the_thesis_check() {
        // Pivot, 12 A, V_m 15 V, 334 operations of mean bounce 2.948 ms at 120 V: 155.07 J.
        let e = eq_2_26(15.0, 120.0, 12.0, 334.0 * 2.948e-3);
        assert!((e - 155.07).abs() < 0.05, "{e}");
        assert_eq!(eq_2_26(15.0, 10.0, 12.0, 1.0), 0.0);
    }
}
