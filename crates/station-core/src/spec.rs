//! What the firmware is asked to do: one campaign, described once ([`CampaignSpec`]), from the
//! host's campaign file to the board.
//!
//! The description holds the experiment with its sequence, the stop settings with the rule of
//! which one is in force in which cycle, the static force, the load supply, the seed and the
//! pass/fail limits. The host's CLI builds it from a campaign file; the link sends it to a board
//! as it is; the simulator's campaign is this description plus the rig's physics. Everything the
//! firmware derives from it is the firmware's own: the station plan
//! ([`CampaignSpec::plan`], in [`crate::setup`]), the accepted force range
//! ([`CampaignSpec::force_range_n`]) and the machine ([`crate::machine`]).
//!
//! The values are the user's, in double precision: the simulated rig works with exactly the
//! numbers of the campaign file. The firmware plans in single precision; the conversion is in one
//! place, [`CampaignSpec::settings_at`] and [`Supply`]'s accessors.
//!
//! ```
//! use station_core::config::Exp1Config;
//! use station_core::spec::{CampaignSpec, Experiment, Stops, Supply};
//! use station_core::time::Duration;
//! let spec: CampaignSpec = CampaignSpec {
//!     experiment: Experiment::Exp1(Exp1Config {
//!         cycles: 4, mechanical_per_cycle: 1, electrical_per_cycle: 1, additional_ops: 0,
//!         load_on: Duration::from_millis(130), cooldown: Duration::from_secs(90),
//!     }),
//!     stops: Stops::from_slice(&[0.5, 1.0]).unwrap(),
//!     force_n: 2.7,
//!     supply: Supply::dc(120.0, 12.0),
//!     seed: 1,
//!     limits: Default::default(),
//! };
//! assert_eq!([1, 2, 3, 4].map(|c| spec.stop_at_cycle(c)), [0.5, 0.5, 1.0, 1.0]);
//! assert!(spec.plan().unwrap().electrical.window() > spec.plan().unwrap().make.duration_bound);
//! ```
//!
//! # Contract
//! - [`Stops::at_cycle`] is the one stop-schedule rule: `n` stop settings take even blocks of the
//!   cycles in order, cycle `c` of `C` (1-based) running setting `(c - 1) n / C`.
//! - The description serialises (serde) the same at every capacity `N`: a host's description
//!   decodes into a board's smaller one when its stops fit ([`CampaignSpec::with_capacity`]).

use crate::config::{ConfigError, Exp1Config, Exp2Config};
use crate::limits::Limits;
use crate::time::Duration;
use serde::{Deserialize, Serialize};

/// Most stop settings of a campaign on the host (the campaign file's limit).
pub const HOST_STOPS: usize = 100;

/// Most stop settings a board takes (what fits one link message beside the rest of the
/// description, and the board's RAM at start).
pub const BOARD_STOPS: usize = 24;

/// The experiment and its sequence: the one choice between Experiment 1 and 2.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Experiment {
    /// Experiment 1: d.c. mechanical/electrical bounce cycles.
    Exp1(Exp1Config),
    /// Experiment 2: a.c. make-only endurance with resistance monitoring.
    Exp2(Exp2Config),
}

impl Experiment {
    /// Cycles of the campaign (Experiment 2: its make operations).
    pub fn cycles(&self) -> u32 {
        match self {
            Experiment::Exp1(c) => c.cycles,
            Experiment::Exp2(c) => c.cycles,
        }
    }

    /// Load on-time after the impact.
    pub fn load_on(&self) -> Duration {
        match self {
            Experiment::Exp1(c) => c.load_on,
            Experiment::Exp2(c) => c.load_on,
        }
    }

    /// Checks the sequence's fields.
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            Experiment::Exp1(c) => c.validate(),
            Experiment::Exp2(c) => c.validate(),
        }
        .map_err(ConfigError)
    }
}

/// The kind of load supply. Not [`crate::analysis::SupplyKind`], the circuit one make operation
/// closed onto (signal or load). Spelt `"dc"` and `"ac"` in self-describing formats, as in a
/// campaign file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SupplyType {
    /// d.c. (resistive load).
    Dc,
    /// a.c. mains through the isolating transformer.
    Ac,
}

/// The load supply of electrical operations: the one description of it, for the campaign file,
/// the firmware and the simulated rig.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Supply {
    /// d.c. or a.c.
    pub kind: SupplyType,
    /// Open-circuit (d.c.) or r.m.s. (a.c.) voltage, V.
    pub voltage_v: f64,
    /// Steady (d.c.) or r.m.s. (a.c.) load current, A.
    pub current_a: f64,
    /// Mains frequency (a.c.), Hz; 0 for d.c.
    pub frequency_hz: f64,
}

impl Default for Supply {
    /// Experiment 1's 120 V, 12 A d.c.
    fn default() -> Self {
        Supply::dc(120.0, 12.0)
    }
}

impl Supply {
    /// A d.c. supply.
    pub const fn dc(voltage_v: f64, current_a: f64) -> Self {
        Supply {
            kind: SupplyType::Dc,
            voltage_v,
            current_a,
            frequency_hz: 0.0,
        }
    }

    /// An a.c. supply (r.m.s. values).
    pub const fn ac(voltage_v: f64, current_a: f64, frequency_hz: f64) -> Self {
        Supply {
            kind: SupplyType::Ac,
            voltage_v,
            current_a,
            frequency_hz,
        }
    }

    /// The voltage in the firmware's single precision, V.
    pub fn volts(&self) -> f32 {
        self.voltage_v as f32
    }

    /// The current in the firmware's single precision, A.
    pub fn amps(&self) -> f32 {
        self.current_a as f32
    }

    /// The frequency in the firmware's single precision, Hz.
    pub fn hertz(&self) -> f32 {
        self.frequency_hz as f32
    }

    /// Peak load current, A (single precision).
    pub fn peak_current_a(&self) -> f32 {
        match self.kind {
            SupplyType::Dc => self.amps(),
            SupplyType::Ac => self.amps() * core::f32::consts::SQRT_2,
        }
    }

    /// Peak open-circuit voltage, V (single precision).
    pub fn peak_voltage_v(&self) -> f32 {
        match self.kind {
            SupplyType::Dc => self.volts(),
            SupplyType::Ac => self.volts() * core::f32::consts::SQRT_2,
        }
    }
}

/// The stop settings h of a campaign in the order they run, mm: one value, or a schedule whose
/// values take even blocks of the cycles ([`Stops::at_cycle`]). At most `N` values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stops<const N: usize = HOST_STOPS> {
    mm: heapless::Vec<f64, N>,
}

impl<const N: usize> Stops<N> {
    /// One stop setting for the whole campaign.
    pub fn one(mm: f64) -> Self {
        let mut v = heapless::Vec::new();
        // A capacity of 0 holds nothing: such a description plans nothing (no stop setting).
        let _ = v.push(mm);
        Stops { mm: v }
    }

    /// These stop settings in order; `None` for more than `N`.
    pub fn from_slice(mm: &[f64]) -> Option<Self> {
        heapless::Vec::from_slice(mm).ok().map(|mm| Stops { mm })
    }

    /// The stop settings in order, mm.
    pub fn as_slice(&self) -> &[f64] {
        &self.mm
    }

    /// The stop setting the campaign starts with, mm (NaN for none).
    pub fn first(&self) -> f64 {
        self.mm.first().copied().unwrap_or(f64::NAN)
    }

    /// The stop setting in force in `cycle` (1-based, clamped into `1..=cycles`) of `cycles`, mm;
    /// NaN for no stop settings.
    pub fn at_cycle(&self, cycle: u32, cycles: u32) -> f64 {
        let n = self.mm.len() as u64;
        let cycles = cycles.max(1);
        let cycle = cycle.clamp(1, cycles);
        let block = ((cycle as u64 - 1) * n / cycles as u64).min(n.saturating_sub(1)) as usize;
        self.mm.get(block).copied().unwrap_or(f64::NAN)
    }
}

/// A description whose stop settings do not fit the capacity asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TooManyStops {
    /// Stop settings in the description.
    pub stops: usize,
    /// Most the capacity holds.
    pub max: usize,
}

impl core::fmt::Display for TooManyStops {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "stop_mm: {} stop settings, a board takes at most {}",
            self.stops, self.max
        )
    }
}

impl core::error::Error for TooManyStops {}

/// One campaign as the firmware is asked to run it. `N` is the most stop settings it holds:
/// [`HOST_STOPS`] on the host, [`BOARD_STOPS`] on a board.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignSpec<const N: usize = HOST_STOPS> {
    /// Experiment 1 or 2 with its sequence.
    pub experiment: Experiment,
    /// The stop settings and their schedule.
    pub stops: Stops<N>,
    /// Static contact force F, N.
    pub force_n: f64,
    /// The load supply.
    pub supply: Supply,
    /// Seed of the campaign (Experiment 2's random delay is seeded from it; the simulated rig's
    /// randomness too).
    pub seed: u64,
    /// The pass/fail limits the firmware judges.
    pub limits: Limits,
}

impl<const N: usize> CampaignSpec<N> {
    /// A campaign of `experiment` at the settings of the thesis' Table 5.3 (h 0.75 mm, F 2.7 N,
    /// 120 V 12 A d.c.), seed 0 and no limits: a base that a host sets part by part.
    pub fn new(experiment: Experiment) -> Self {
        CampaignSpec {
            experiment,
            stops: Stops::one(0.75),
            force_n: 2.7,
            supply: Supply::default(),
            seed: 0,
            limits: Limits::NONE,
        }
    }

    /// The stop setting in force in `cycle` (1-based), mm.
    pub fn stop_at_cycle(&self, cycle: u32) -> f64 {
        self.stops.at_cycle(cycle, self.experiment.cycles())
    }

    /// The static force range the firmware accepts before each operation, N: half the set force
    /// to one and a half times it plus 0.5 N (a spring out of adjustment or a load cell gone
    /// wrong is a fault, the set force's own scatter is not).
    pub fn force_range_n(&self) -> (f32, f32) {
        (
            (self.force_n * 0.5) as f32,
            (self.force_n * 1.5 + 0.5) as f32,
        )
    }

    /// The same description with capacity `M` (a board's), or why its stops do not fit.
    pub fn with_capacity<const M: usize>(&self) -> Result<CampaignSpec<M>, TooManyStops> {
        let stops = Stops::from_slice(self.stops.as_slice()).ok_or(TooManyStops {
            stops: self.stops.as_slice().len(),
            max: M,
        })?;
        Ok(CampaignSpec {
            experiment: self.experiment,
            stops,
            force_n: self.force_n,
            supply: self.supply,
            seed: self.seed,
            limits: self.limits,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_are_even_and_in_order() {
        let s = Stops::<8>::from_slice(&[0.3, 0.5, 0.75]).unwrap();
        let got: [f64; 10] = core::array::from_fn(|i| s.at_cycle(i as u32 + 1, 10));
        assert_eq!(got, [0.3, 0.3, 0.3, 0.3, 0.5, 0.5, 0.5, 0.75, 0.75, 0.75]);
        assert_eq!(s.at_cycle(0, 10), 0.3, "clamped up to cycle 1");
        assert_eq!(s.at_cycle(11, 10), 0.75, "clamped down to the last cycle");
        assert_eq!(Stops::<8>::one(1.0).at_cycle(5, 5), 1.0);
        assert!(Stops::<8>::from_slice(&[]).unwrap().first().is_nan());
        assert!(Stops::<2>::from_slice(&[1.0, 2.0, 3.0]).is_none());
    }

    #[test]
    fn a_host_description_fits_a_board_when_its_stops_do() {
        let mut spec: CampaignSpec = CampaignSpec {
            experiment: Experiment::Exp2(Exp2Config {
                cycles: 10,
                record_every: 1,
                resistance_every: 1,
                load_on: Duration::from_millis(100),
                cooldown: Duration::from_millis(100),
                max_random_delay: Duration::from_millis(20),
            }),
            stops: Stops::one(0.75),
            force_n: 2.7,
            supply: Supply::ac(240.0, 20.0, 50.0),
            seed: 7,
            limits: Limits::NONE,
        };
        let board: CampaignSpec<BOARD_STOPS> = spec.with_capacity().unwrap();
        assert_eq!(board.stops.as_slice(), spec.stops.as_slice());
        let many = [0.5; BOARD_STOPS + 1];
        spec.stops = Stops::from_slice(&many).unwrap();
        let e = spec.with_capacity::<BOARD_STOPS>().unwrap_err();
        assert_eq!((e.stops, e.max), (BOARD_STOPS + 1, BOARD_STOPS));
        assert_eq!(spec.force_range_n(), (1.35, 4.55));
    }
}
