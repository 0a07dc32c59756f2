//! A small harness that drives a [`Rig`] directly through the thesis' operation sequences, for the
//! calibration tests (`tests/model_*.rs`) and for exploring parameter sets.
//!
//! One operation is the appendix-4 sequence: lift (solenoid on) -> wait for the arm -> select the
//! circuit (change-over relay, with the load off) -> power on -> release -> run the rig's own events
//! until it settles -> keep the load on for the on-time after impact -> power off -> change-over back
//! -> cool down. Experiment 1's cycle modes and Experiment 2's resistance measurement are built on it.
//!
//! ```
//! use hal_sim::calibration::{Harness, OpKind};
//! use hal_sim::RigConfig;
//! let mut h = Harness::new(RigConfig::default(), 3);
//! let m = h.op(OpKind::Mechanical);
//! let e = h.op(OpKind::Electrical);
//! assert_eq!(m.true_arc_energy_j, 0.0);
//! assert!(e.true_arc_energy_j > 0.0);
//! assert_eq!(h.rig.relay_switched_under_load(), 0);
//! ```
//!
//! # Contract
//! - Never moves the change-over or probe relay with the load on.
//! - Every `op` returns the truth of exactly that operation (it panics only if the rig failed to
//!   complete a make, which is a model bug the tests should catch).

use station_time::{Duration, Instant};

use crate::rig::{OperationTruth, Rig, RigConfig, RigOutputs};

/// Which circuit an operation makes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OpKind {
    /// Signal circuit (2 V, 4 mA).
    Mechanical,
    /// The campaign's load supply.
    Electrical,
}

/// Drives a rig through operations in virtual time.
#[derive(Clone, Debug)]
pub struct Harness {
    /// The rig.
    pub rig: Rig,
    /// Current virtual time.
    pub now: Instant,
    /// Load on-time after impact (thesis: 130 ms).
    pub load_on: Duration,
    /// Pause between operations (thesis: ~1.5 min).
    pub cooldown: Duration,
    /// Time the arm is held at the stop before release.
    pub lift_wait: Duration,
}

impl Harness {
    /// A harness with the thesis timings.
    pub fn new(config: RigConfig, seed: u64) -> Self {
        Harness {
            rig: Rig::new(config, seed),
            now: Instant::ZERO,
            load_on: Duration::from_millis(130),
            cooldown: Duration::from_secs(90),
            lift_wait: Duration::from_millis(60),
        }
    }

    fn set(&mut self, out: RigOutputs) {
        self.rig.set_outputs(self.now, out);
    }

    fn wait(&mut self, d: Duration) {
        self.now += d;
        self.rig.advance(self.now);
    }

    /// One make operation; returns its truth.
    pub fn op(&mut self, kind: OpKind) -> OperationTruth {
        let changeover = kind == OpKind::Electrical;
        let mut out = RigOutputs {
            solenoid: true,
            load: false,
            changeover: false,
            probe: false,
        };
        self.set(out);
        self.wait(self.lift_wait);
        out.changeover = changeover;
        self.set(out);
        self.wait(Duration::from_millis(5));
        out.load = true;
        self.set(out);
        self.wait(Duration::from_millis(5));
        out.solenoid = false;
        self.set(out);
        let released = self.now;
        // Run the rig's own events until the make settles.
        let mut guard = 0;
        while let Some(t) = self.rig.next_event(self.now) {
            self.now = t;
            self.rig.advance(t);
            guard += 1;
            if guard > 10_000 {
                break;
            }
        }
        let truth = self.rig.take_truth().expect("the rig completed the make");
        let off_at = truth.impact + self.load_on;
        if off_at > self.now {
            self.now = off_at;
        }
        out.load = false;
        self.set(out);
        self.wait(Duration::from_millis(5));
        out.changeover = false;
        self.set(out);
        debug_assert!(self.now >= released);
        self.wait(self.cooldown);
        truth
    }

    /// Measure the contact resistance the way Experiment 2 does: probe relay on (load off), 24 V pulse
    /// for 100 ms, mean volt drop over the second half divided by the current. Returns ohms.
    pub fn measure_resistance(&mut self) -> f64 {
        let mut out = RigOutputs {
            solenoid: false,
            load: false,
            changeover: false,
            probe: true,
        };
        self.set(out);
        self.wait(Duration::from_millis(5));
        out.load = true;
        self.set(out);
        let start = self.now;
        let (mut v, mut i) = (0.0, 0.0);
        let n = 100;
        for k in 0..n {
            let t = start + Duration::from_micros(50_000 + k * 500);
            let [a, b] = self.rig.inputs_at(t);
            v += a;
            i += b / self.rig.config().params.circuit.shunt_ohm;
        }
        self.wait(Duration::from_millis(100));
        out.load = false;
        self.set(out);
        self.wait(Duration::from_millis(5));
        out.probe = false;
        self.set(out);
        if i.abs() > 0.0 {
            v / i
        } else {
            f64::INFINITY
        }
    }
}

/// Mean of a slice (0 for an empty one).
pub fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        x.iter().sum::<f64>() / x.len() as f64
    }
}

/// Coefficient of variation (standard deviation / mean).
pub fn cv(x: &[f64]) -> f64 {
    let m = mean(x);
    if x.len() < 2 || m == 0.0 {
        return 0.0;
    }
    let var = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64;
    var.sqrt() / m.abs()
}

/// The cycle means `(T'_m, T'_e)`, ms, of an Experiment 1 campaign in cycle mode 2 (5 mechanical
/// then 5 electrical operations a cycle) of `cycles` cycles, after the first `skip` (new contacts
/// hardening).
pub fn mode2_cycle_means(
    cfg: RigConfig,
    (cycles, skip): (usize, usize),
    seed: u64,
) -> Vec<(f64, f64)> {
    let mut h = Harness::new(cfg, seed);
    let mut out = Vec::with_capacity(cycles);
    for c in 0..cycles {
        let m: Vec<f64> = (0..5)
            .map(|_| h.op(OpKind::Mechanical).true_subsequent_bounce_ms)
            .collect();
        let e: Vec<f64> = (0..5)
            .map(|_| h.op(OpKind::Electrical).true_subsequent_bounce_ms)
            .collect();
        if c >= skip {
            out.push((mean(&m), mean(&e)));
        }
    }
    out
}

/// The least-squares cut `c`, ms, of `T'_e = max(0, T'_m - c)` over `(T'_m, T'_e)` pairs in ms
/// (searched over 0..3 ms in 1 us steps).
pub fn fit_subsequent_cut(points: &[(f64, f64)]) -> f64 {
    let sse = |c: f64| -> f64 {
        points
            .iter()
            .map(|(m, e)| (e - (m - c).max(0.0)).powi(2))
            .sum()
    };
    (0..=3000)
        .map(|k| f64::from(k) * 1e-3)
        .min_by(|a, b| sse(*a).total_cmp(&sse(*b)))
        .unwrap_or(0.0)
}
