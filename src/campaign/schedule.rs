//! The stop schedule: which stop setting h is in force in which cycle.

/// The stop settings of a campaign over its cycles (Experiment 2: its operations): one value, or
/// a sweep whose values take even blocks of the cycles in order (the hal-sim runner's rule: cycle
/// `c` of `n` runs stop `(c - 1) * len / n`).
///
/// ```
/// let c = contact_station::campaign::Campaign::parse(
///     "experiment = \"exp1\"\n[rig]\nstop_mm = [0.5, 1.0]\n[sequence]\ncycles = 4\n",
///     "c.toml",
/// )
/// .unwrap();
/// let s = c.stop_schedule();
/// assert_eq!(s.first_mm(), 0.5);
/// assert_eq!([1, 2, 3, 4].map(|cycle| s.at_cycle(cycle)), [0.5, 0.5, 1.0, 1.0]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopSchedule<'a> {
    stops_mm: &'a [f64],
    cycles: u32,
}

impl<'a> StopSchedule<'a> {
    /// The schedule of `stops_mm` (never empty in a validated campaign) over `cycles` cycles.
    pub(super) fn new(stops_mm: &'a [f64], cycles: u32) -> Self {
        StopSchedule { stops_mm, cycles }
    }

    /// The stop settings in order, mm.
    pub fn stops_mm(&self) -> &'a [f64] {
        self.stops_mm
    }

    /// The stop setting the campaign starts with, mm.
    pub fn first_mm(&self) -> f64 {
        self.at_cycle(1)
    }

    /// The stop setting in force in `cycle` (1-based; clamped into the campaign's cycles), mm.
    /// NaN only for an empty schedule, which a validated campaign never has (and the simulator
    /// refuses).
    pub fn at_cycle(&self, cycle: u32) -> f64 {
        let n = self.stops_mm.len() as u64;
        let cycles = self.cycles.max(1);
        let cycle = cycle.clamp(1, cycles);
        let block = (cycle as u64 - 1) * n / cycles as u64;
        let block = block.min(n.saturating_sub(1)) as usize;
        self.stops_mm.get(block).copied().unwrap_or(f64::NAN)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_are_even_and_in_order() {
        let stops = [0.3, 0.5, 0.75];
        let s = StopSchedule::new(&stops, 10);
        let got: Vec<f64> = (1..=10).map(|c| s.at_cycle(c)).collect();
        assert_eq!(got, [0.3, 0.3, 0.3, 0.3, 0.5, 0.5, 0.5, 0.75, 0.75, 0.75]);
        assert_eq!(s.at_cycle(0), 0.3, "clamped up to cycle 1");
        assert_eq!(s.at_cycle(11), 0.75, "clamped down to the last cycle");
        assert_eq!(StopSchedule::new(&[1.0], 5).at_cycle(5), 1.0);
        assert!(StopSchedule::new(&[], 5).first_mm().is_nan());
    }
}
