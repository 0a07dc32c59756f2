//! Trace analysis: the DL1080's two raw 8-bit stores of one make operation turned into bounce times,
//! arc energy, minimum arc voltage and the settled current; contact volt drop from a resistance record;
//! per-cycle means and the bounce reductions K, K1, K' of Experiment 1 (thesis 2.4.5, 3.5.2, 5.3).
//!
//! The analysis works at the full recorder resolution (all [`SAMPLES`] of both channels). The slice
//! level is given in contact volts and converted once per call into per-code lookup tables, so the
//! sample loop is integer work: a table look-up, a compare, and integer sums for the energy and the
//! current (scaled to volts, amps and joules once at the end).
//!
//! # Example
//! ```
//! use station_core::analysis::{analyse_make, AnalysisConfig, OpStatus};
//! use station_core::capture::{Channel, ChannelSettings, Settings, Slope, SAMPLES};
//! use station_core::time::Duration;
//!
//! // Signal circuit: 2 V open circuit through the 0.125 divider = 0.25 V at the recorder input.
//! let settings = Settings {
//!     channels: [ChannelSettings { range_v: 0.5, offset_v: 0.0 }; 2],
//!     sample_period: Duration::from_micros(2),
//!     trigger_source: Channel::One,
//!     trigger_slope: Slope::Falling,
//!     trigger_level_v: 0.1,
//!     pretrigger_samples: 100,
//! };
//! let open = 128 + 64; // 0.25 V input = 2 V contact
//! let mut ch1 = [open; SAMPLES];
//! // impact at sample 100, open again 400..900 (1 ms bounce), final close from 900.
//! for (k, c) in ch1.iter_mut().enumerate() {
//!     if (100..400).contains(&k) || k >= 900 {
//!         *c = 128;
//!     }
//! }
//! let ch2 = [128u8; SAMPLES];
//! let a = analyse_make(&settings, &ch1, &ch2, &AnalysisConfig::signal()).unwrap();
//! assert_eq!(a.status, OpStatus::Ok);
//! assert_eq!(a.bounces, 1);
//! assert_eq!(a.intervals.as_slice(), &[Duration::from_micros(600), Duration::from_micros(1000)]);
//! assert_eq!(a.total_bounce, Duration::from_micros(1000));
//! assert_eq!(a.subsequent_bounce, Duration::ZERO);
//! ```
//!
//! # Contract
//! - The functions here never panic, for any store contents, any [`Settings`] and any config: settings
//!   or a config that cannot be used (zero or non-finite range, zero sample period, slice not above the
//!   hysteresis, ...) give an [`InvalidConfig`] error naming the field.
//! - Contact state: open while `|v| > slice_v`, closed again once `|v| < slice_v - hysteresis_v`
//!   (`v` = contact volts = input volts / divider). Both polarities count alike on every supply, so a
//!   reversed lead does not blind the analysis. Noise whose peak-to-peak span is below `hysteresis_v`
//!   cannot make a transition.
//! - Times are whole sample periods: an edge is the index of the first sample in the new state, so a
//!   measured edge lies within one sample period of the true one, and the intervals of an `Ok`
//!   analysis sum exactly to its `duration`.
//! - A make is complete ([`OpStatus::Ok`]) when a closed interval lasts `settle` or reaches the end of
//!   the record; what follows a settled closure is not part of the make.
//! - A trace that never shows the contact open, or whose codes do not move at all, is
//!   [`OpStatus::ZeroTrace`]; open but never closed is [`OpStatus::NoImpact`]; still open at the end of
//!   the record is [`OpStatus::StillBouncing`], or [`OpStatus::ArcBeyondRecord`] when current still
//!   flows there. For those the fields hold what was measured up to the end of the record.
//! - The arc is every sample where the contact is open and `|i| > min_arc_current_a`, a pre-strike
//!   arc before the first impact included; `vmin_v` only looks at bounces after the first impact.
//!   The arc energy sums `v i` over the open samples with `|i| > energy_current_a` (the noise
//!   floor): an arc from a supply barely above the arc voltage burns at a few amps, below the
//!   threshold that tells an arc from noise at the load current's range, and its energy still counts.
//!
//! # a.c. (the thesis' cross-referenced traces, 3.5.4)
//! An a.c. arc goes out at a current zero during a bounce; the open gap then holds the supply voltage,
//! which itself passes through zero. Voltage and current are read together:
//! - a "closure" on the voltage trace that reopens within `ac_zero_window` while no current flows is
//!   the supply crossing zero across the open gap, and the contact stays open - unless most of its
//!   samples show no voltage at all, for longer than a crossing's ramp would: then it was a touch on
//!   a current zero (a crossing's ramp shows gap voltage on all but its centre);
//! - a closure that does happen inside such a dip is placed after the last sample that still shows
//!   gap voltage (at least a quarter of the closed threshold), and a contact that parts near a current
//!   zero without an arc is placed at the first sample of the currentless stretch that shows gap
//!   voltage; a closed contact shows none. Both are exact to within the few microseconds in which the
//!   gap voltage is below one recorder step;
//! - a contact really closed carries the load current except within some tens of microseconds of a
//!   current zero, and shows no voltage; gap voltage below the slice without current is a contact
//!   that parted near a current zero without an arc (the supply ramping up from its zero).
//!
//! Near a supply zero an open gap's voltage stays inside the no-voltage band (`no_voltage_v`: half
//! a recorder step and five times the noise) for a blind window `ac_blind` on each side of the zero
//! (the band's edge over the supply's slope `V_peak 2 pi f`; 28 us at 54 V r.m.s., 46 Hz and the
//! +-20 V range the firmware takes for it). An edge inside that window leaves no mark of its own: a
//! gap that parts there first shows gap voltage at the window's end, one that closes there last
//! shows it at the window's start. When the first (last) voltage step is the smallest one, held for
//! the supply's whole ramp through it (twice the blind window), and a larger step follows (comes
//! before), the edge lay inside the window and is placed in its middle: the error is at most half
//! the window rather than all of it. A no-voltage stretch in a dip longer than an open gap can show
//! (the whole window and a sample) is a contact at rest: closed from the stretch's start. With the
//! current also within one step of zero (a low current at a zero), what remains is that half window
//! (18 us at the settings space's lowest voltage and frequency, 50 V and 40 Hz).
//!
//! # Cost
//! The slice, hysteresis, arc-current and zero-voltage levels become code ranges once per call (a
//! few dozen evaluations of the channel scaling); the stores are then scanned in 32-sample chunks with
//! integer min/max reductions and masked integer sums. A 2 x 4096-sample d.c. make with four
//! arcing bounces takes about 33,000 instructions (x86-64, counted with callgrind); see
//! `cargo bench -p station-core --bench analysis` for the time on your machine.
//!
//! [`SAMPLES`]: crate::capture::SAMPLES
//! [`Settings`]: crate::capture::Settings

mod cycle;
mod levels;
mod make;
#[cfg(test)]
mod reference;
#[cfg(test)]
mod tests;
mod volt_drop;

pub use cycle::{
    dc_arc_energy_estimate, min_arc_voltage_estimate, CycleMeans, CycleStats, SideMeans,
};
pub use make::{analyse_make, analyse_make_n};
pub use volt_drop::{pulse_means, volt_drop, PulseMeans, VoltDrop, VoltDropError};

use crate::time::Duration;
use core::fmt;

/// Default capacity of [`MakeAnalysis::intervals`] (16 bounces).
pub const DEFAULT_INTERVALS: usize = 32;

/// The measurement chain of the rig (thesis 3.4.2.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasurementChain {
    /// Channel 1 input volts per contact volt in the make position (the 0.125 divider).
    pub divider: f32,
    /// The current shunt on channel 2, in ohms (0.1 ohm): amps = input volts / shunt.
    pub shunt_ohm: f32,
    /// Channel 1 input volts per contact volt in the probe (resistance) position: 1.0, the four-wire
    /// contact drop goes to the recorder directly.
    pub probe_gain: f32,
}

impl MeasurementChain {
    /// The rig of the thesis: divider 0.125, shunt 0.1 ohm, probe gain 1.
    pub const RIG: MeasurementChain = MeasurementChain {
        divider: 0.125,
        shunt_ohm: 0.1,
        probe_gain: 1.0,
    };
}

impl Default for MeasurementChain {
    fn default() -> Self {
        MeasurementChain::RIG
    }
}

/// Which supply fed the contact during the make.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SupplyKind {
    /// The 2 V / 4 mA signal circuit ("mechanical" operation): no arc is possible.
    Signal,
    /// A d.c. load supply ("electrical" operation, Experiment 1).
    Dc,
    /// An a.c. load supply (Experiment 2): the arc may go out at a current zero during a bounce.
    Ac,
}

/// How to analyse one make transient.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalysisConfig {
    /// The measurement chain.
    pub chain: MeasurementChain,
    /// The supply of this operation.
    pub supply: SupplyKind,
    /// Slice level in contact volts: the contact is open while `|v|` is above it.
    pub slice_v: f32,
    /// Hysteresis in contact volts: an open contact counts as closed again only below
    /// `slice_v - hysteresis_v`. `0 <= hysteresis_v < slice_v`.
    pub hysteresis_v: f32,
    /// Current (amps) above which an open contact is taken to carry an arc (the arc duration,
    /// V_min and the a.c. readings count these samples).
    pub min_arc_current_a: f32,
    /// Current (amps) above which an open sample adds its `v i` to the arc energy: the noise
    /// floor, so an arc's weak tails (a supply barely above the arc voltage) are not lost.
    pub energy_current_a: f32,
    /// A closed interval this long is the final closure (the make is over).
    pub settle: Duration,
    /// a.c. only: a "closure" shorter than this during which no current flows is the supply voltage
    /// passing through zero across an open contact (arc out), not an impact; it stays open.
    pub ac_zero_window: Duration,
    /// a.c. only: `|v|` (contact volts) at most this is no gap voltage at all, the codes a contact
    /// with zero volts across it reads as (half a recorder step and five times the noise). Near a
    /// supply zero an open gap shows less than the slice: the first or last sample above this
    /// level places the edge, so it should be as low as the recorder resolves.
    pub no_voltage_v: f32,
    /// a.c. only: how long the supply's voltage across an open gap stays inside the no-voltage band
    /// after (and before) each of its zeros. An edge inside that blind window cannot be seen: a gap
    /// that parts (or closes) there shows its first (or last) voltage step at the window's end (or
    /// start), and the analysis places such an edge in the window's middle, halving the worst error
    /// (see the [module docs](self)). Zero: no correction.
    pub ac_blind: Duration,
    /// Samples this close to either end of an open interval are left out of the minimum arc voltage
    /// (the voltage is still rising from or collapsing to zero there).
    pub arc_edge_skip: Duration,
}

impl AnalysisConfig {
    /// The signal ("mechanical") circuit: 2 V open circuit. Slice 1.0 V, half the open-circuit
    /// voltage (equal margin to the open and the closed level; the thesis' 0.5 V is meant for load
    /// circuits), hysteresis 0.3 V.
    pub const fn signal() -> Self {
        AnalysisConfig {
            chain: MeasurementChain::RIG,
            supply: SupplyKind::Signal,
            slice_v: 1.0,
            hysteresis_v: 0.3,
            min_arc_current_a: 0.5,
            energy_current_a: 0.1,
            settle: Duration::from_millis(5),
            ac_zero_window: Duration::from_micros(100),
            no_voltage_v: 0.75,
            ac_blind: Duration::ZERO,
            arc_edge_skip: Duration::from_micros(8),
        }
    }

    /// A d.c. load circuit (120 V, 1-30 A). Slice 5 V, hysteresis 2 V: a third of the minimum arc
    /// voltage (14-15 V) and far above the melting voltage of a hot closed contact (< 1 V). The 0.5 V
    /// of the 1985 paper lies below one recorder step at a range that takes the 120 V open circuit
    /// (15 V at the input, 0.16 V = 1.25 contact volts per step at +-20 V), so it would read noise.
    pub const fn dc() -> Self {
        AnalysisConfig {
            supply: SupplyKind::Dc,
            slice_v: 5.0,
            hysteresis_v: 2.0,
            ..Self::signal()
        }
    }

    /// An a.c. load circuit (200-240 V 50 Hz, 16 A): as [`AnalysisConfig::dc`], with the
    /// current cross-reference of the a.c. analysis.
    pub const fn ac() -> Self {
        AnalysisConfig {
            supply: SupplyKind::Ac,
            ..Self::dc()
        }
    }

    /// The default config for `supply`.
    pub const fn for_supply(supply: SupplyKind) -> Self {
        match supply {
            SupplyKind::Signal => Self::signal(),
            SupplyKind::Dc => Self::dc(),
            SupplyKind::Ac => Self::ac(),
        }
    }
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        Self::dc()
    }
}

/// The outcome of one make analysis (the safety checks of the original software, thesis 3.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OpStatus {
    /// A complete make: impact, bounces, final closure.
    Ok,
    /// "Switch not closed": the contact never closed within the record.
    NoImpact,
    /// "Switch still bouncing": the contact is open at the end of the record, no arc.
    StillBouncing,
    /// "Zero voltage trace": the voltage trace never shows the contact open, or does not move at all.
    ZeroTrace,
    /// "Arc continues beyond the recording period": open with current flowing at the end.
    ArcBeyondRecord,
    /// A status code this firmware does not know (only from decoding a newer record).
    Unknown(u8),
}

impl OpStatus {
    /// `true` for [`OpStatus::Ok`].
    pub const fn is_ok(self) -> bool {
        matches!(self, OpStatus::Ok)
    }
}

impl fmt::Display for OpStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OpStatus::Ok => f.write_str("ok"),
            OpStatus::NoImpact => f.write_str("switch not closed"),
            OpStatus::StillBouncing => f.write_str("switch still bouncing"),
            OpStatus::ZeroTrace => f.write_str("zero voltage trace"),
            OpStatus::ArcBeyondRecord => f.write_str("arc continues beyond the record"),
            OpStatus::Unknown(c) => write!(f, "unknown status {c}"),
        }
    }
}

/// The measurements of one make transient.
#[derive(Clone, Debug, PartialEq)]
pub struct MakeAnalysis<const N: usize = DEFAULT_INTERVALS> {
    /// What was found.
    pub status: OpStatus,
    /// Number of bounces n (open intervals after the first impact).
    pub bounces: u16,
    /// Sample index of the first impact (t1), if the contact closed.
    pub first_impact_index: Option<u16>,
    /// Sample index where the final closure begins, for [`OpStatus::Ok`].
    pub final_close_index: Option<u16>,
    /// I1, B1, I2, B2, ...: alternating closed and open durations after the first impact (the
    /// first `N`; the totals count them all).
    pub intervals: heapless::Vec<Duration, N>,
    /// `true` when there were more than `N` intervals.
    pub intervals_truncated: bool,
    /// Total bounce time T: sum of the open intervals.
    pub total_bounce: Duration,
    /// Subsequent bounce time T' = T - B1.
    pub subsequent_bounce: Duration,
    /// First impact to final closure (to the end of the record when not `Ok`).
    pub duration: Duration,
    /// Arc energy: sum of v * i * dt over the samples where the contact is open and current flows
    /// (including a pre-strike arc before the first impact), joules.
    pub arc_energy_j: f32,
    /// Total time of those arc samples.
    pub arc_duration: Duration,
    /// Minimum `|v|` of the arc after the first impact, away from the interval edges, volts.
    pub vmin_v: Option<f32>,
    /// Steady closed current: mean (a.c.: r.m.s.) magnitude over the final closed interval up to the
    /// contact's next opening or the end of the record, amps. On a.c. that is the recorded part of
    /// the closure, less than a mains period in an 8 ms record, so it varies with the impact phase.
    pub current_a: f32,
}

impl<const N: usize> MakeAnalysis<N> {
    /// An analysis with nothing measured yet.
    pub const fn empty(status: OpStatus) -> Self {
        MakeAnalysis {
            status,
            bounces: 0,
            first_impact_index: None,
            final_close_index: None,
            intervals: heapless::Vec::new(),
            intervals_truncated: false,
            total_bounce: Duration::ZERO,
            subsequent_bounce: Duration::ZERO,
            duration: Duration::ZERO,
            arc_energy_j: 0.0,
            arc_duration: Duration::ZERO,
            vmin_v: None,
            current_a: 0.0,
        }
    }

    /// Impact (closed) interval `k` (1-based: I1 = `impact(1)`), if recorded.
    pub fn impact(&self, k: usize) -> Option<Duration> {
        k.checked_sub(1)
            .and_then(|i| self.intervals.get(2 * i))
            .copied()
    }

    /// Bounce (open) interval `k` (1-based: B1 = `bounce(1)`), if recorded.
    pub fn bounce(&self, k: usize) -> Option<Duration> {
        k.checked_sub(1)
            .and_then(|i| self.intervals.get(2 * i + 1))
            .copied()
    }

    /// First bounce time t(b1) = B1, zero when the make did not bounce.
    pub fn first_bounce(&self) -> Duration {
        self.bounce(1).unwrap_or(Duration::ZERO)
    }
}

/// A settings or config field the analysis cannot work with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidConfig {
    /// The field.
    pub field: &'static str,
}

impl fmt::Display for InvalidConfig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "analysis cannot use {}", self.field)
    }
}

impl core::error::Error for InvalidConfig {}

fn finite_pos(x: f32) -> bool {
    x.is_finite() && x > 0.0
}

impl AnalysisConfig {
    /// Checks the fields the make analysis uses.
    pub fn validate(&self) -> Result<(), InvalidConfig> {
        if !finite_pos(self.chain.divider) {
            return Err(InvalidConfig {
                field: "chain.divider",
            });
        }
        if !finite_pos(self.chain.shunt_ohm) {
            return Err(InvalidConfig {
                field: "chain.shunt_ohm",
            });
        }
        if !finite_pos(self.slice_v) {
            return Err(InvalidConfig { field: "slice_v" });
        }
        if !(self.hysteresis_v.is_finite()
            && self.hysteresis_v >= 0.0
            && self.hysteresis_v < self.slice_v)
        {
            return Err(InvalidConfig {
                field: "hysteresis_v",
            });
        }
        if !(self.min_arc_current_a.is_finite() && self.min_arc_current_a >= 0.0) {
            return Err(InvalidConfig {
                field: "min_arc_current_a",
            });
        }
        if !(self.no_voltage_v.is_finite() && self.no_voltage_v >= 0.0) {
            return Err(InvalidConfig {
                field: "no_voltage_v",
            });
        }
        if !(self.energy_current_a.is_finite() && self.energy_current_a >= 0.0) {
            return Err(InvalidConfig {
                field: "energy_current_a",
            });
        }
        Ok(())
    }
}

impl AnalysisConfig {
    /// Checks that the recorder `settings` can resolve this config's levels on channel 1: some code
    /// must read as closed (`|v| < slice_v - hysteresis_v`) and some as open (`|v| > slice_v`). A
    /// slice beyond full scale or a closed threshold below one step around the offset would make
    /// every record [`OpStatus::ZeroTrace`] or [`OpStatus::NoImpact`].
    ///
    /// ```
    /// use station_core::analysis::AnalysisConfig;
    /// use station_core::capture::{Channel, ChannelSettings, Settings, Slope};
    /// use station_core::time::Duration;
    /// let mut s = Settings {
    ///     channels: [ChannelSettings { range_v: 20.0, offset_v: 0.0 }; 2],
    ///     sample_period: Duration::from_micros(2),
    ///     trigger_source: Channel::One,
    ///     trigger_slope: Slope::Falling,
    ///     trigger_level_v: 1.0,
    ///     pretrigger_samples: 100,
    /// };
    /// assert!(AnalysisConfig::dc().check_resolution(&s).is_ok());
    /// // +-0.5 V at the input is +-4 contact volts: the 5 V slice is off scale
    /// s.channels[0].range_v = 0.5;
    /// assert!(AnalysisConfig::dc().check_resolution(&s).is_err());
    /// assert!(AnalysisConfig::signal().check_resolution(&s).is_ok());
    /// ```
    pub fn check_resolution(
        &self,
        settings: &crate::capture::Settings,
    ) -> Result<(), InvalidConfig> {
        self.validate()?;
        validate_settings(settings)?;
        let v = levels::Linear::new(settings, crate::capture::Channel::One, self.chain.divider);
        if v.range_within(self.slice_v - self.hysteresis_v, true).empty {
            return Err(InvalidConfig {
                field: "hysteresis_v (no recorder code reads as closed)",
            });
        }
        let not_open = v.range_within(self.slice_v, false);
        if !not_open.empty && not_open.lo == 0 && not_open.span == u8::MAX {
            return Err(InvalidConfig {
                field: "slice_v (beyond the recorder's full scale)",
            });
        }
        Ok(())
    }
}

pub(crate) fn validate_settings(s: &crate::capture::Settings) -> Result<(), InvalidConfig> {
    if s.sample_period == Duration::ZERO {
        return Err(InvalidConfig {
            field: "settings.sample_period",
        });
    }
    for (i, c) in s.channels.iter().enumerate() {
        if !(c.range_v.is_finite() && c.range_v != 0.0) {
            return Err(InvalidConfig {
                field: if i == 0 {
                    "settings.channels[0].range_v"
                } else {
                    "settings.channels[1].range_v"
                },
            });
        }
        if !c.offset_v.is_finite() {
            return Err(InvalidConfig {
                field: if i == 0 {
                    "settings.channels[0].offset_v"
                } else {
                    "settings.channels[1].offset_v"
                },
            });
        }
    }
    Ok(())
}

/// Whether a currentless dip of `len` samples that reopened within the zero window (`window`
/// samples), `no_v` of them with no voltage at all, was a touch rather than the supply crossing zero
/// across the open gap: a crossing shows no voltage only within about a sixth of the window's
/// below-slice part of its centre (a quarter of the slice on a linear ramp); a touch on most samples.
pub(crate) fn touch_in_dip(no_v: usize, len: usize, window: usize) -> bool {
    let crossing = window.saturating_sub(3) / 6 + 2;
    no_v > crossing && 2 * no_v > len
}
