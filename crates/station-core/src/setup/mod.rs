//! Station setup: from the campaign's settings (supply, stop height, force, load on-time) to the
//! recorder profiles, analysis levels and sequence timing of every kind of operation.
//!
//! One plan serves both contact pairs: it bounds the make with the bouncier pair's restitution law
//! (the rivets'; the pivot's line contact absorbs more) and the lower minimum arc voltage (the
//! rivets' 14 V against the pivot's 15 V), so the choice of contacts changes nothing here.
//!
//! The firmware chooses these itself, so the host simulation and a board run the same code. The
//! choice rests on an estimate of the make from the rig's nominal mechanics (thesis 2.4.3, 5.2):
//!
//! - **Impact velocity** `u` from the fall from the actual gap `h' = 1.204 h` under the spring, the
//!   static force and the plunger drag: `u^2 = (2/M_a)((F - f) h' + k h'^2 / 2)`.
//! - **Restitution** of the first impact `e = min(e_max, e_0 (u/u_0)^-p (F/F_0)^s)`.
//! - **Bounce**: the first bounce flies `B1 = 2 e u M_b / F_eff` (an arc's repulsion lowers the
//!   return force, `F_eff = F - min(c_arc I, 0.8 F)`), the bounces after it shrink geometrically, so
//!   the whole bounce is at most about `B1 / (1 - e)` (the thesis' `sum T = 2 (M/F) u e / (1 - e)`).
//!   The make (first touch to final closure, with the impacts between the bounces) is bounded by
//!   [`RigConstants::duration_factor`] times that plus [`RigConstants::duration_extra`].
//!
//! The record must hold the whole make with margin: the part before the trigger (d.c.: 10 % of the
//! record, so the open level and a pre-strike show; a.c.: more than half a mains period, because a
//! make in the wrong half-wave triggers only on the next one), then the make bound and the settle
//! time that tells the final closure from an impact. The sample period is the shortest 1-2-5 step,
//! and never below [`RigConstants::min_period`] (the thesis' 2 us), at which the 4096 samples hold
//! it. Channel ranges are the smallest that hold the signal: channel 1 the divided open-circuit
//! voltage (clipped by the zeners), channel 2 the peak current on the shunt; the slice level
//! follows the supply voltage (a 1 V d.c. supply still shows its bounces) and stays below the
//! minimum arc voltage (an arc counts as open); the arc-current threshold follows the load current.
//!
//! ```
//! use station_core::setup::{plan, RigConstants, StationSettings};
//! use station_core::spec::Supply;
//! use station_core::time::Duration;
//! let s = StationSettings {
//!     stop_mm: 0.75,
//!     force_n: 2.7,
//!     supply: Supply::dc(120.0, 12.0),
//!     load_on: Duration::from_millis(130),
//! };
//! let p = plan(&s, &RigConstants::MCBRIDE_1986).unwrap();
//! assert_eq!(p.electrical.settings.channels[0].range_v, 20.0); // 120 V x 0.125 = 15 V
//! assert!(p.make.duration_bound < Duration::from_millis(10));
//! assert!(p.mechanical.window() > p.make.duration_bound);
//! ```
//!
//! # Contract
//! - [`plan`] is pure and never panics; settings it cannot plan for (a value out of the documented
//!   range, a load on-time shorter than the make, a record that cannot hold the make at the longest
//!   sample period) are a [`PlanError`] naming the setting and the reason.
//! - The mechanical and electrical [`OpSetup`]s pass [`AnalysisConfig::check_resolution`], and the
//!   settings of all three encode on the DL1080 (1-2-5 period, ranges of [`RANGES_V`], level within
//!   range); a property test over the documented ranges checks it.
//! - [`widen_settings`] gives the next longer timebase of a profile (same time before the trigger,
//!   up to a longest period), or `None` at the limit: the experiments' auto-ranging.

use crate::analysis::AnalysisConfig;
use crate::capture::{Channel, ChannelSettings, Settings, Slope, SAMPLES};
use crate::dl1080::profile::RANGES_V;
use crate::operation::SupplyCheck;
use crate::spec::{CampaignSpec, Supply, SupplyType};
use crate::time::Duration;
use core::fmt;

mod rig;
pub use rig::RigConstants;

/// What the station is set to for a block of operations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationSettings {
    /// Micrometer stop setting h, mm.
    pub stop_mm: f32,
    /// Static contact force F, N.
    pub force_n: f32,
    /// The load supply.
    pub supply: Supply,
    /// Load on-time after the impact.
    pub load_on: Duration,
}

/// The documented ranges of the settings (docs/campaigns.md).
pub mod ranges {
    /// Stop setting h, mm.
    pub const STOP_MM: (f32, f32) = (0.1, 5.0);
    /// Static force F, N.
    pub const FORCE_N: (f32, f32) = (0.5, 5.0);
    /// d.c. voltage, V.
    pub const DC_VOLTAGE_V: (f32, f32) = (1.0, 250.0);
    /// a.c. r.m.s. voltage, V.
    pub const AC_VOLTAGE_V: (f32, f32) = (50.0, 250.0);
    /// Load current, A.
    pub const CURRENT_A: (f32, f32) = (0.1, 40.0);
    /// Mains frequency, Hz.
    pub const FREQUENCY_HZ: (f32, f32) = (40.0, 70.0);
}

/// The estimate of one make.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MakeEstimate {
    /// Fall time from release to first touch (without the solenoid's release delay).
    pub fall: Duration,
    /// Impact velocity, m/s.
    pub impact_velocity_m_s: f32,
    /// First-impact restitution.
    pub restitution: f32,
    /// Estimated first bounce.
    pub first_bounce: Duration,
    /// Upper bound of first touch to final closure.
    pub duration_bound: Duration,
}

/// The recorder profile and analysis of one kind of operation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpSetup {
    /// The recorder settings.
    pub settings: Settings,
    /// The analysis config.
    pub analysis: AnalysisConfig,
    /// The pre-make check of the supply across the open contacts (`None` for the resistance
    /// measurement, made with the contacts closed).
    pub supply_check: Option<SupplyCheck>,
}

impl OpSetup {
    /// The record's length.
    pub fn window(&self) -> Duration {
        self.settings.sample_period.saturating_mul(SAMPLES as u64)
    }
    /// The time before the trigger.
    pub fn pre(&self) -> Duration {
        self.settings
            .sample_period
            .saturating_mul(self.settings.pretrigger_samples as u64)
    }
}

/// Everything the station chose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationPlan {
    /// Mechanical (signal-circuit) operations.
    pub mechanical: OpSetup,
    /// Electrical (load-circuit) operations.
    pub electrical: OpSetup,
    /// Contact-resistance measurements.
    pub resistance: OpSetup,
    /// The make estimate (electrical operations: with the arc's repulsion).
    pub make: MakeEstimate,
    /// Shortest load on-time that keeps the circuit powered through the make and its settle time.
    pub min_load_on: Duration,
    /// Give up waiting for the make this long after the release.
    pub make_timeout: Duration,
}

impl StationPlan {
    /// A plan that serves the settings of both `self` and `other` (a stop sweep): for each kind of
    /// make operation the profile with the longer record, the longer make timeout and the longer
    /// shortest load on-time.
    pub fn cover(mut self, other: StationPlan) -> StationPlan {
        self.include(&other);
        self
    }

    /// [`StationPlan::cover`] in place: this plan serves the settings of `other` as well.
    pub fn include(&mut self, other: &StationPlan) {
        if other.mechanical.window() > self.mechanical.window() {
            self.mechanical = other.mechanical;
        }
        if other.electrical.window() > self.electrical.window() {
            self.electrical = other.electrical;
            self.make = other.make;
        }
        self.make_timeout = self.make_timeout.max(other.make_timeout);
        self.min_load_on = self.min_load_on.max(other.min_load_on);
    }
}

/// Why the settings cannot be planned for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlanError {
    /// A setting is outside its documented range.
    OutOfRange {
        /// The setting.
        setting: &'static str,
        /// Its value.
        value: f32,
        /// Lowest allowed.
        min: f32,
        /// Highest allowed.
        max: f32,
    },
    /// The load goes off before the make is over: the bounces after it would not show.
    LoadOnTooShort {
        /// The setting.
        load_on: Duration,
        /// The shortest that works here.
        min: Duration,
    },
    /// No sample period up to the longest holds the make.
    MakeTooLong {
        /// The make bound.
        duration_bound: Duration,
    },
    /// The campaign has no stop setting.
    NoStops,
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlanError::OutOfRange {
                setting,
                value,
                min,
                max,
            } => write!(f, "{setting} {value} is out of range ({min} to {max})"),
            PlanError::LoadOnTooShort { load_on, min } => write!(
                f,
                "a load on-time of {:.1} ms ends before the make does at these settings: the \
                 recorder could not see the bounces after it; at least {:.1} ms is needed",
                load_on.as_millis_f64(),
                min.as_millis_f64()
            ),
            PlanError::MakeTooLong { duration_bound } => write!(
                f,
                "a make of up to {:.1} ms does not fit a record at the longest sample period",
                duration_bound.as_millis_f64()
            ),
            PlanError::NoStops => f.write_str("stop_mm: no stop setting"),
        }
    }
}

impl core::error::Error for PlanError {}

fn check(setting: &'static str, value: f32, (min, max): (f32, f32)) -> Result<(), PlanError> {
    if value.is_finite() && value >= min && value <= max {
        Ok(())
    } else {
        Err(PlanError::OutOfRange {
            setting,
            value,
            min,
            max,
        })
    }
}

fn validate(s: &StationSettings) -> Result<(), PlanError> {
    check("stop_mm", s.stop_mm, ranges::STOP_MM)?;
    check("force_n", s.force_n, ranges::FORCE_N)?;
    check("current_a", s.supply.amps(), ranges::CURRENT_A)?;
    match s.supply.kind {
        SupplyType::Dc => check("voltage_v", s.supply.volts(), ranges::DC_VOLTAGE_V),
        SupplyType::Ac => {
            check("voltage_v", s.supply.volts(), ranges::AC_VOLTAGE_V)?;
            check("frequency_hz", s.supply.hertz(), ranges::FREQUENCY_HZ)
        }
    }
}

fn secs(s: f32) -> Duration {
    Duration::from_nanos(libm::ceilf(s.max(0.0) * 1e9) as u64)
}

/// The make estimate at `s`; `arc_current_a` is the current an arc would carry (0: none).
pub fn estimate_make(s: &StationSettings, rig: &RigConstants, arc_current_a: f32) -> MakeEstimate {
    let m = rig.fall_mass_kg.max(1e-6);
    let k = rig.spring_rate_n_per_m.max(1e-6);
    let h = (s.stop_mm * 1e-3 * rig.gap_factor).max(0.0);
    let drive = s.force_n - rig.plunger_drag_n;
    let u2 = (2.0 / m) * (drive * h + 0.5 * k * h * h);
    let omega = libm::sqrtf(k / m);
    let (fall_s, u) = if u2 > rig.creep_velocity_m_s * rig.creep_velocity_m_s {
        let delta = drive / k;
        let y0 = h + delta;
        let c = if y0 > 0.0 {
            (delta / y0).clamp(-1.0, 1.0)
        } else {
            1.0
        };
        (libm::acosf(c) / omega, libm::sqrtf(u2))
    } else {
        (
            0.5 * core::f32::consts::PI / omega + h / rig.creep_velocity_m_s,
            rig.creep_velocity_m_s,
        )
    };
    let f = s.force_n.max(1e-3);
    let e = (rig.restitution_ref
        * libm::powf(
            (u / rig.restitution_ref_velocity_m_s).max(1e-3),
            -rig.restitution_exponent,
        )
        * libm::powf(
            (f / rig.restitution_ref_force_n).max(1e-3),
            rig.restitution_force_exponent,
        ))
    .min(rig.restitution_max);
    let f_eff = f - (rig.arc_force_n_per_a * arc_current_a).min(0.8 * f);
    let b1 = 2.0 * e * u * rig.tip_mass_kg / f_eff;
    let total = b1 / (1.0 - e).max(0.05);
    MakeEstimate {
        fall: secs(fall_s),
        impact_velocity_m_s: u,
        restitution: e,
        first_bounce: secs(b1),
        duration_bound: secs(rig.duration_factor * total) + rig.duration_extra,
    }
}

/// The smallest DL1080 range (+- volts at the input) holding `v`, or the largest.
pub fn range_for(v: f32) -> f32 {
    RANGES_V
        .iter()
        .copied()
        .find(|r| *r >= v)
        .unwrap_or(RANGES_V[RANGES_V.len() - 1])
}

/// The shortest 1-2-5 period at or above `p`.
fn period_at_least(p: Duration) -> Duration {
    let want = p.as_nanos().max(50);
    let mut decade = 10u64;
    loop {
        for m in [1u64, 2, 5] {
            let c = m.saturating_mul(decade);
            if c >= want {
                return Duration::from_nanos(c);
            }
        }
        match decade.checked_mul(10) {
            Some(d) => decade = d,
            None => return Duration::from_nanos(u64::MAX),
        }
    }
}

/// The next 1-2-5 period above `p`.
fn next_period(p: Duration) -> Duration {
    period_at_least(Duration::from_nanos(p.as_nanos().saturating_add(1)))
}

/// Timebase for a record with `pre` before the trigger and `post` after it: the period and
/// the pre-trigger samples.
fn timebase(pre: Duration, post: Duration, rig: &RigConstants) -> Option<(Duration, u16)> {
    let total = pre.saturating_add(post);
    let per_sample = Duration::from_nanos(total.as_nanos().div_ceil(SAMPLES as u64 - 1));
    let period = period_at_least(per_sample).max(rig.min_period);
    if period > rig.max_period {
        return None;
    }
    let pre_samples = pre
        .as_nanos()
        .div_ceil(period.as_nanos())
        .min(SAMPLES as u64 - 1);
    Some((period, pre_samples as u16))
}

/// The slice level and hysteresis, contact volts, for an open-circuit level `open_v`: 40 % of it,
/// at most 5 V (a third of the minimum arc voltage, so an arc reads open), hysteresis 40 % of the
/// slice.
fn slice_for(open_v: f32) -> (f32, f32) {
    let slice = (0.4 * open_v).min(5.0);
    (slice, 0.4 * slice)
}

/// How late after its final closure an a.c. make can trigger on the current rising through a
/// fifth of its peak: half a period, the rise to the level (a fifth of that) and 1 ms of margin.
fn ac_trigger_latency(supply: &Supply) -> Duration {
    let half = secs(0.5 / supply.hertz().max(1.0));
    half + Duration::from_nanos(half.as_nanos() / 5) + Duration::from_millis(1)
}

/// How long the open-circuit voltage of an a.c. `supply` stays below `slice_v` around each of its
/// zeros (`2 slice / (V_peak 2 pi f)`), with half as much again and three samples of margin: a
/// voltage "closure" this short without current is the supply crossing zero across an open gap.
fn zero_window(supply: &Supply, slice_v: f32, period: Duration) -> Duration {
    let slope = supply.peak_voltage_v() * 2.0 * core::f32::consts::PI * supply.hertz();
    let dip = 2.0 * slice_v / slope.max(1.0);
    (secs(1.5 * dip) + period.saturating_mul(3)).max(Duration::from_micros(100))
}

/// The largest contact voltage channel 1 at `range_v` reads as zero volts: half a recorder step
/// (a smaller voltage rounds to the zero code) and five times the noise. Near a supply zero an open
/// gap shows only a few steps; this level finds the first and last sample that shows any.
fn no_voltage_v(range_v: f32, rig: &RigConstants) -> f32 {
    (0.5 * range_v / 128.0 + 5.0 * rig.noise_v[0]) / rig.chain.divider
}

/// How long an open gap's voltage stays in the no-voltage band after a zero of the a.c. `supply`
/// recorded at `range_v`: the band's edge (the codes [`no_voltage_v`] takes in, plus half a step)
/// over the voltage's slope at the zero, `V_peak 2 pi f`.
fn blind_window(supply: &Supply, range_v: f32, rig: &RigConstants) -> Duration {
    let lsb = range_v / 128.0 / rig.chain.divider;
    let steps = libm::floorf(no_voltage_v(range_v, rig) / lsb);
    let slope = supply.peak_voltage_v() * 2.0 * core::f32::consts::PI * supply.hertz();
    secs((steps + 0.5) * lsb / slope.max(1.0))
}

/// A ninth of `d`: the pre-trigger part when it is a tenth of the record.
fn ninth(d: Duration) -> Duration {
    Duration::from_nanos(d.as_nanos() / 9)
}

/// One channel at `range_v`, no offset.
fn ch(range_v: f32) -> ChannelSettings {
    ChannelSettings {
        range_v,
        offset_v: 0.0,
    }
}

/// The pre-make supply check of a circuit with peak open-circuit voltage `open_v` recorded with
/// `settings`: the level channel 1 can show (the input clamp referred to the contacts at most), a
/// threshold of one recorder step and five times the noise for "nothing there", and for an a.c.
/// supply 8 readings a sixteenth of a period apart (7/16 of a period: the crest within 2 %).
fn supply_check(
    open_v: f32,
    settings: &Settings,
    rig: &RigConstants,
    ac_hz: Option<f32>,
) -> SupplyCheck {
    let div = rig.chain.divider;
    let (readings, spacing) = match ac_hz {
        Some(f) => (8, secs(1.0 / (16.0 * f.max(1.0)))),
        None => (1, Duration::ZERO),
    };
    SupplyCheck {
        open_v: open_v.min(rig.clip_v / div),
        divider: div,
        none_below_v: (settings.volts_per_lsb(Channel::One) + 5.0 * rig.noise_v[0]) / div,
        readings,
        spacing,
    }
}

/// The record after a make: the make's bound and the settling time.
fn post(m: &MakeEstimate, rig: &RigConstants) -> Duration {
    m.duration_bound.saturating_add(rig.settle)
}

/// The refusal of a make too long for any record.
fn too_long(m: &MakeEstimate) -> PlanError {
    PlanError::MakeTooLong {
        duration_bound: m.duration_bound,
    }
}

/// The mechanical (signal-circuit) make profile of [`plan`].
fn mechanical_setup(
    rig: &RigConstants,
    mech_make: &MakeEstimate,
    mech_post: Duration,
) -> Result<OpSetup, PlanError> {
    let chain = rig.chain;
    // Mechanical: the 2 V signal circuit, trigger on the fall of channel 1 through half the open
    // level, a tenth of the record before it.
    let open_sig = rig.signal_voltage_v * chain.divider;
    let (period, pre) = timebase(ninth(mech_post), mech_post, rig).ok_or(too_long(mech_make))?;
    let (slice, hyst) = slice_for(rig.signal_voltage_v);
    let mut mechanical = OpSetup {
        settings: Settings {
            channels: [ch(range_for(open_sig * 1.2)), ch(RANGES_V[0])],
            sample_period: period,
            trigger_source: Channel::One,
            trigger_slope: Slope::Falling,
            trigger_level_v: open_sig / 2.0,
            pretrigger_samples: pre,
        },
        analysis: AnalysisConfig {
            slice_v: slice,
            hysteresis_v: hyst,
            chain,
            ..AnalysisConfig::signal()
        },
        supply_check: None,
    };
    mechanical.supply_check = Some(supply_check(
        rig.signal_voltage_v,
        &mechanical.settings,
        rig,
        None,
    ));
    Ok(mechanical)
}

/// The load circuit's levels both electrical profiles share: the current range, the arc and
/// noise currents, the open-circuit peak voltage and the slice level with its hysteresis.
struct LoadLevels {
    i_pk: f32,
    i_range: f32,
    noise_a: f32,
    floor_a: f32,
    min_arc_a: f32,
    open_v: f32,
    slice: f32,
    hyst: f32,
}

impl LoadLevels {
    #[inline(always)]
    fn of(supply: &Supply, rig: &RigConstants) -> Self {
        let chain = rig.chain;
        let i_pk = supply.peak_current_a();
        let i_range = range_for(i_pk * 1.5 * chain.shunt_ohm);
        // An open contact carries an arc above this current: at most 0.5 A (below Holm's minimum
        // arc currents of 0.4-0.43 A nothing burns), a quarter of a small load's peak, and at
        // least four recorder steps and five times the noise above zero.
        let lsb_a = i_range / 128.0 / chain.shunt_ohm;
        // Five times the current channel's noise: below it a sample adds no arc energy.
        let noise_a = 5.0 * rig.noise_v[1] / chain.shunt_ohm;
        let floor_a = (4.0 * lsb_a).max(noise_a);
        let min_arc_a = (0.25 * i_pk).min(0.5).max(floor_a);
        let open_v = supply.peak_voltage_v();
        let (slice, hyst) = slice_for(open_v);
        LoadLevels {
            i_pk,
            i_range,
            noise_a,
            floor_a,
            min_arc_a,
            open_v,
            slice,
            hyst,
        }
    }
}

/// The electrical (load-circuit) make profile of [`plan`], d.c. or a.c.
fn electrical_setup(
    supply: &Supply,
    rig: &RigConstants,
    elec_make: &MakeEstimate,
    elec_post: Duration,
) -> Result<OpSetup, PlanError> {
    let l = LoadLevels::of(supply, rig);
    let mut electrical = match supply.kind {
        SupplyType::Dc => dc_electrical(&l, rig, elec_make, elec_post)?,
        SupplyType::Ac => ac_electrical(&l, supply, rig, elec_make, elec_post)?,
    };
    let ac_hz = (supply.kind == SupplyType::Ac).then_some(supply.hertz());
    electrical.supply_check = Some(supply_check(l.open_v, &electrical.settings, rig, ac_hz));
    Ok(electrical)
}

/// The d.c. electrical profile: trigger on the contact voltage falling through half its open
/// level, the make after a ninth of the record.
#[inline(always)]
fn dc_electrical(
    l: &LoadLevels,
    rig: &RigConstants,
    elec_make: &MakeEstimate,
    elec_post: Duration,
) -> Result<OpSetup, PlanError> {
    let chain = rig.chain;
    let open_in = (l.open_v * chain.divider).min(rig.clip_v);
    let (period, pre) = timebase(ninth(elec_post), elec_post, rig).ok_or(too_long(elec_make))?;
    Ok(OpSetup {
        settings: Settings {
            channels: [ch(range_for(open_in * 1.1)), ch(l.i_range)],
            sample_period: period,
            trigger_source: Channel::One,
            trigger_slope: Slope::Falling,
            trigger_level_v: open_in / 2.0,
            pretrigger_samples: pre,
        },
        analysis: AnalysisConfig {
            chain,
            slice_v: l.slice,
            hysteresis_v: l.hyst,
            min_arc_current_a: l.min_arc_a,
            energy_current_a: l.noise_a,
            ..AnalysisConfig::dc()
        },
        supply_check: None,
    })
}

/// The a.c. electrical profile. It triggers on the current rising through a fifth of its peak.
/// Current flows only while the contact is closed (or an arc burns) in a positive half-wave: a
/// first touch in the negative half-wave followed by a bounce that spans the next positive one (no
/// arc at a low current, or a long bounce) triggers only at a later closure, at worst the final
/// one, and then up to half a period (plus the rise to the level) late. So the whole make bound
/// and more than half a period are kept before the trigger.
#[inline(always)]
fn ac_electrical(
    l: &LoadLevels,
    supply: &Supply,
    rig: &RigConstants,
    elec_make: &MakeEstimate,
    elec_post: Duration,
) -> Result<OpSetup, PlanError> {
    let chain = rig.chain;
    let pre_t = ac_trigger_latency(supply) + elec_make.duration_bound;
    let (period, pre) = timebase(pre_t, elec_post, rig).ok_or(too_long(elec_make))?;
    let ac_ch1_range = range_for((l.open_v * chain.divider).min(rig.clip_v) * 1.1);
    Ok(OpSetup {
        settings: Settings {
            channels: [ch(ac_ch1_range), ch(l.i_range)],
            sample_period: period,
            trigger_source: Channel::Two,
            trigger_slope: Slope::Rising,
            trigger_level_v: 0.2 * l.i_pk * chain.shunt_ohm,
            pretrigger_samples: pre,
        },
        analysis: AnalysisConfig {
            chain,
            slice_v: l.slice,
            hysteresis_v: l.hyst,
            min_arc_current_a: (0.1 * l.i_pk).min(0.5).max(l.floor_a),
            energy_current_a: l.noise_a,
            ac_zero_window: zero_window(supply, l.slice, period),
            no_voltage_v: no_voltage_v(ac_ch1_range, rig),
            ac_blind: blind_window(supply, ac_ch1_range, rig),
            ..AnalysisConfig::ac()
        },
        supply_check: None,
    })
}

/// The resistance-measurement profile of [`plan`].
fn resistance_setup(rig: &RigConstants) -> OpSetup {
    // Resistance: the 24 V battery pulse, four-wire drop on channel 1 (no divider), trigger on the
    // pulse current, the whole pulse in the record.
    let chain = rig.chain;
    let bat_range = range_for(rig.battery_current_a * 1.25 * chain.shunt_ohm);
    OpSetup {
        settings: Settings {
            channels: [ch(0.02), ch(bat_range)],
            sample_period: Duration::from_micros(20),
            trigger_source: Channel::Two,
            trigger_slope: Slope::Rising,
            trigger_level_v: 2.0 * chain.shunt_ohm,
            pretrigger_samples: 0,
        },
        analysis: AnalysisConfig {
            chain,
            ..AnalysisConfig::dc()
        },
        supply_check: None,
    }
}

/// Plans the station for `s` on `rig`.
pub fn plan(s: &StationSettings, rig: &RigConstants) -> Result<StationPlan, PlanError> {
    validate(s)?;
    let supply = s.supply;
    let arcs = supply.peak_voltage_v() > rig.min_arc_voltage_v;
    let mech_make = estimate_make(s, rig, 0.0);
    let elec_make = estimate_make(s, rig, if arcs { supply.peak_current_a() } else { 0.0 });
    let mech_post = post(&mech_make, rig);
    let elec_post = post(&elec_make, rig);
    let mechanical = mechanical_setup(rig, &mech_make, mech_post)?;
    let electrical = electrical_setup(&supply, rig, &elec_make, elec_post)?;
    let resistance = resistance_setup(rig);

    // The load must stay on until the recorder has triggered: an a.c. make may trigger up to the
    // make bound plus half a period (and the rise to the level) after its first touch.
    let trigger_latency = match supply.kind {
        SupplyType::Dc => Duration::ZERO,
        SupplyType::Ac => ac_trigger_latency(&supply),
    };
    let min_load_on = mech_post.max(elec_post.saturating_add(trigger_latency));
    if s.load_on < min_load_on {
        return Err(PlanError::LoadOnTooShort {
            load_on: s.load_on,
            min: min_load_on,
        });
    }
    let make_timeout = (mech_make.fall.max(elec_make.fall).saturating_mul(4)
        + Duration::from_millis(100))
    .max(Duration::from_millis(500));
    Ok(StationPlan {
        mechanical,
        electrical,
        resistance,
        make: elec_make,
        min_load_on,
        make_timeout,
    })
}

impl<const N: usize> CampaignSpec<N> {
    /// The station's settings at stop `stop_mm`, in the firmware's single precision.
    pub fn settings_at(&self, stop_mm: f64) -> StationSettings {
        StationSettings {
            stop_mm: stop_mm as f32,
            force_n: self.force_n as f32,
            supply: self.supply,
            load_on: self.experiment.load_on(),
        }
    }

    /// The station's plan for the whole campaign on the thesis' rig: with several stop settings,
    /// for each kind of operation the plan of the one that needs the longest records
    /// ([`StationPlan::include`]). Not inlined: the plans' temporaries are gone once it returns.
    #[inline(never)]
    pub fn plan(&self) -> Result<StationPlan, PlanError> {
        let at = |h: f64| plan(&self.settings_at(h), &RigConstants::MCBRIDE_1986);
        let (first, rest) = self
            .stops
            .as_slice()
            .split_first()
            .ok_or(PlanError::NoStops)?;
        let mut plan = at(*first)?;
        for &h in rest {
            plan.include(&at(h)?);
        }
        Ok(plan)
    }
}

/// The next longer timebase of `settings`: the next 1-2-5 sample period, the same time before the
/// trigger (at most half the record); `None` beyond `max_period`.
pub fn widen_settings(settings: &Settings, max_period: Duration) -> Option<Settings> {
    let period = next_period(settings.sample_period);
    if period > max_period {
        return None;
    }
    let pre = settings
        .sample_period
        .saturating_mul(settings.pretrigger_samples as u64);
    let pre_samples = pre
        .as_nanos()
        .div_ceil(period.as_nanos().max(1))
        .min(SAMPLES as u64 / 2);
    let mut out = *settings;
    out.sample_period = period;
    out.pretrigger_samples = pre_samples as u16;
    Some(out)
}

#[cfg(test)]
mod tests;
