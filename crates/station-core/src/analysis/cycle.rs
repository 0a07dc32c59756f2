//! Per-cycle means of Experiment 1 and the bounce reductions K = T_e - T_m, K1 = t(eb1) - t(mb1),
//! K' = T'_e - T'_m (thesis 5.3); the d.c. arc-energy estimate of eq. 2.26 and its inverse.

use super::{MakeAnalysis, OpStatus};
use crate::time::Duration;

/// Means over the operations of one kind in a cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SideMeans {
    /// Operations averaged.
    pub count: u16,
    /// Mean total bounce time (T_m or T_e).
    pub total_bounce: Duration,
    /// Mean first bounce time (t(mb1) or t(eb1)); a make without bounce counts as zero.
    pub first_bounce: Duration,
    /// Mean subsequent bounce time (T'_m or T'_e).
    pub subsequent_bounce: Duration,
}

/// The means of one cycle; a side is `None` when none of its operations analysed `Ok`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CycleMeans {
    /// Mechanical (signal-circuit) operations.
    pub mechanical: Option<SideMeans>,
    /// Electrical (load-circuit) operations.
    pub electrical: Option<SideMeans>,
    /// Operations pushed whose status was not `Ok` (not averaged).
    pub skipped: u16,
}

fn diff_ns(e: Duration, m: Duration) -> i64 {
    let (e, m) = (e.as_nanos() as i128, m.as_nanos() as i128);
    (e - m).clamp(i64::MIN as i128, i64::MAX as i128) as i64
}

impl CycleMeans {
    fn both<F: Fn(&SideMeans) -> Duration>(&self, f: F) -> Option<i64> {
        match (&self.mechanical, &self.electrical) {
            (Some(m), Some(e)) => Some(diff_ns(f(e), f(m))),
            _ => None,
        }
    }
    /// K = T_e - T_m in nanoseconds (negative: current reduces the bounce).
    pub fn k_ns(&self) -> Option<i64> {
        self.both(|s| s.total_bounce)
    }
    /// K1 = t(eb1) - t(mb1) in nanoseconds.
    pub fn k1_ns(&self) -> Option<i64> {
        self.both(|s| s.first_bounce)
    }
    /// K' = T'_e - T'_m in nanoseconds.
    pub fn k_sub_ns(&self) -> Option<i64> {
        self.both(|s| s.subsequent_bounce)
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
struct Side {
    count: u16,
    total: u64,
    first: u64,
    sub: u64,
}

impl Side {
    fn push<const N: usize>(&mut self, a: &MakeAnalysis<N>) {
        self.count = self.count.saturating_add(1);
        self.total = self.total.saturating_add(a.total_bounce.as_nanos());
        self.first = self.first.saturating_add(a.first_bounce().as_nanos());
        self.sub = self.sub.saturating_add(a.subsequent_bounce.as_nanos());
    }
    fn means(&self) -> Option<SideMeans> {
        let n = self.count as u64;
        (n > 0).then(|| SideMeans {
            count: self.count,
            total_bounce: Duration::from_nanos(self.total / n),
            first_bounce: Duration::from_nanos(self.first / n),
            subsequent_bounce: Duration::from_nanos(self.sub / n),
        })
    }
}

/// Accumulates the make analyses of one Experiment 1 cycle (1 + 1 in cycle mode 1, 5 + 5 in mode 2).
///
/// Only `Ok` analyses are averaged; others are counted in [`CycleMeans::skipped`]. Sums saturate,
/// nothing panics. Serialisable: a stored campaign position ([`crate::position`]) carries the running
/// sums of the cycle it was taken in.
///
/// ```
/// use station_core::analysis::{CycleStats, MakeAnalysis, OpStatus};
/// use station_core::time::Duration;
/// let mut m: MakeAnalysis = MakeAnalysis::empty(OpStatus::Ok);
/// m.total_bounce = Duration::from_micros(2_424);
/// let mut e: MakeAnalysis = MakeAnalysis::empty(OpStatus::Ok);
/// e.total_bounce = Duration::from_micros(2_112);
/// let mut c = CycleStats::new();
/// c.push_mechanical(&m);
/// c.push_electrical(&e);
/// assert_eq!(c.means().k_ns(), Some(-312_000));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CycleStats {
    mechanical: Side,
    electrical: Side,
    skipped: u16,
}

impl CycleStats {
    /// Every count and sum at its maximum (the largest encoding, for size tests).
    #[cfg(test)]
    pub(crate) const fn saturated() -> Self {
        let side = Side {
            count: u16::MAX,
            total: u64::MAX,
            first: u64::MAX,
            sub: u64::MAX,
        };
        CycleStats {
            mechanical: side,
            electrical: side,
            skipped: u16::MAX,
        }
    }

    /// An empty cycle.
    pub const fn new() -> Self {
        let side = Side {
            count: 0,
            total: 0,
            first: 0,
            sub: 0,
        };
        CycleStats {
            mechanical: side,
            electrical: side,
            skipped: 0,
        }
    }

    fn push_to<const N: usize>(&mut self, electrical: bool, a: &MakeAnalysis<N>) -> bool {
        if a.status != OpStatus::Ok {
            self.skipped = self.skipped.saturating_add(1);
            return false;
        }
        if electrical {
            self.electrical.push(a);
        } else {
            self.mechanical.push(a);
        }
        true
    }

    /// Adds a mechanical (signal-circuit) make; `false` when it was not `Ok` and is not averaged.
    pub fn push_mechanical<const N: usize>(&mut self, a: &MakeAnalysis<N>) -> bool {
        self.push_to(false, a)
    }

    /// Adds an electrical (load-circuit) make; `false` when it was not `Ok` and is not averaged.
    pub fn push_electrical<const N: usize>(&mut self, a: &MakeAnalysis<N>) -> bool {
        self.push_to(true, a)
    }

    /// The means so far.
    pub fn means(&self) -> CycleMeans {
        CycleMeans {
            mechanical: self.mechanical.means(),
            electrical: self.electrical.means(),
            skipped: self.skipped,
        }
    }

    /// Starts the next cycle.
    pub fn reset(&mut self) {
        *self = Self::new();
    }
}

/// d.c. arc energy estimate, thesis eq. 2.26: E = V_m I_s (1 - V_m / V_s) sum(T_e), joules.
///
/// `vm_v` minimum arc voltage, `is_a` steady circuit current, `vs_v` supply voltage, `sum_te` the
/// summed electrical bounce time of the operations. A zero or non-finite `vs_v` gives NaN.
///
/// ```
/// use station_core::analysis::dc_arc_energy_estimate;
/// use station_core::time::Duration;
/// // thesis 5.3: pivot, 12 A, V_m 15 V, 120 V, 334 operations of mean bounce 2.948 ms: 155.07 J
/// let e = dc_arc_energy_estimate(15.0, 12.0, 120.0, Duration::from_micros(334 * 2_948));
/// assert!((e - 155.07).abs() < 0.01);
/// ```
pub fn dc_arc_energy_estimate(vm_v: f32, is_a: f32, vs_v: f32, sum_te: Duration) -> f32 {
    let (vm, is, vs) = (vm_v as f64, is_a as f64, vs_v as f64);
    if !(vs.is_finite() && vs != 0.0) {
        return f32::NAN;
    }
    (vm * is * (1.0 - vm / vs) * sum_te.as_secs_f64()) as f32
}

/// The minimum arc voltage that eq. 2.26 implies for a measured arc energy: the smaller root of
/// `V_m^2 - V_s V_m + V_s E / (I_s T) = 0`. `None` when there is no real root (the energy is more
/// than the circuit can dissipate in that time) or an input is not positive and finite.
///
/// ```
/// use station_core::analysis::{dc_arc_energy_estimate, min_arc_voltage_estimate};
/// use station_core::time::Duration;
/// let t = Duration::from_micros(2_948);
/// let e = dc_arc_energy_estimate(15.0, 12.0, 120.0, t);
/// let vm = min_arc_voltage_estimate(e, 12.0, 120.0, t).unwrap();
/// assert!((vm - 15.0).abs() < 1e-3);
/// ```
pub fn min_arc_voltage_estimate(
    energy_j: f32,
    is_a: f32,
    vs_v: f32,
    sum_te: Duration,
) -> Option<f32> {
    let (e, is, vs, t) = (
        energy_j as f64,
        is_a as f64,
        vs_v as f64,
        sum_te.as_secs_f64(),
    );
    let ok = |x: f64| x.is_finite() && x > 0.0;
    if !(ok(is) && ok(vs) && ok(t) && e.is_finite() && e >= 0.0) {
        return None;
    }
    let disc = vs * vs - 4.0 * vs * e / (is * t);
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    Some(((vs - libm::sqrt(disc)) / 2.0) as f32)
}
