//! The rig's nominal constants the station plan works from ([`RigConstants`]): its mechanics,
//! circuits and measurement chain, the thesis' rig by default.

use crate::analysis::MeasurementChain;
use crate::time::Duration;

/// The rig's nominal constants the plan works from: its mechanics, its circuits and the
/// measurement chain. A board with another rig states its own.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigConstants {
    /// The measurement chain (divider, shunt, probe gain).
    pub chain: MeasurementChain,
    /// Actual gap per stop setting (thesis 5.2.1: 1.204).
    pub gap_factor: f32,
    /// Arm inertia referred to the contact during the fall, kg.
    pub fall_mass_kg: f32,
    /// Spring rate at the contact, N/m.
    pub spring_rate_n_per_m: f32,
    /// Plunger drag during the fall, N.
    pub plunger_drag_n: f32,
    /// Slowest impact of a creeping arm, m/s.
    pub creep_velocity_m_s: f32,
    /// Moving contact tip mass in the bounce, kg.
    pub tip_mass_kg: f32,
    /// Restitution at the reference velocity and force.
    pub restitution_ref: f32,
    /// Reference impact velocity of the restitution law, m/s.
    pub restitution_ref_velocity_m_s: f32,
    /// Velocity exponent of the restitution law.
    pub restitution_exponent: f32,
    /// Reference force of the restitution law, N.
    pub restitution_ref_force_n: f32,
    /// Force exponent of the restitution law.
    pub restitution_force_exponent: f32,
    /// Highest first-impact restitution.
    pub restitution_max: f32,
    /// Arc repulsion per ampere, N/A.
    pub arc_force_n_per_a: f32,
    /// Lowest minimum arc voltage of the contact materials, V (rivet 14 V, pivot 15 V).
    pub min_arc_voltage_v: f32,
    /// Make bound = `duration_factor` x the geometric bounce estimate + `duration_extra`.
    pub duration_factor: f32,
    /// See [`RigConstants::duration_factor`].
    pub duration_extra: Duration,
    /// Signal-circuit open-circuit voltage, V.
    pub signal_voltage_v: f32,
    /// Resistance-circuit battery current, A.
    pub battery_current_a: f32,
    /// Zener clipping level at the recorder input, V.
    pub clip_v: f32,
    /// Noise floor (r.m.s.) at the recorder inputs, V: channel 1, channel 2. Thresholds stay five
    /// times above it.
    pub noise_v: [f32; 2],
    /// A closed interval this long is the final closure.
    pub settle: Duration,
    /// Shortest sample period the plan uses.
    pub min_period: Duration,
    /// Longest sample period the plan (and auto-ranging) uses.
    pub max_period: Duration,
}

impl RigConstants {
    /// The rig of the thesis (chapters 3 and 5): arm fit to Table 5.1, restitution law to
    /// Tables 5.1 and 5.3, 0.125 divider, 0.1 ohm shunt, 20 V zeners, 2 V signal circuit,
    /// 16.4 A battery pulse.
    pub const MCBRIDE_1986: RigConstants = RigConstants {
        chain: MeasurementChain::RIG,
        gap_factor: 1.204,
        fall_mass_kg: 0.080,
        spring_rate_n_per_m: 1350.0,
        plunger_drag_n: 1.30,
        creep_velocity_m_s: 0.005,
        tip_mass_kg: 0.027,
        restitution_ref: 0.36,
        restitution_ref_velocity_m_s: 0.3,
        restitution_exponent: 0.5,
        restitution_ref_force_n: 1.4,
        restitution_force_exponent: 0.2,
        restitution_max: 0.62,
        arc_force_n_per_a: 0.004,
        min_arc_voltage_v: 14.0,
        duration_factor: 1.5,
        duration_extra: Duration::from_millis(2),
        signal_voltage_v: 2.0,
        battery_current_a: 16.4,
        clip_v: 20.0,
        noise_v: [0.004, 0.002],
        settle: Duration::from_millis(5),
        min_period: Duration::from_micros(2),
        max_period: crate::timing::LONGEST_SAMPLE_PERIOD,
    };
}
