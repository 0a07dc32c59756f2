//! The fitted parameters of the rig model, with the calibrated defaults.
//!
//! Every number the physics uses lives here, grouped by mechanism. `ModelParams::default()` is the
//! calibrated set: each field's comment says what it is and what it was fitted to (a table or figure of
//! McBride 1986: sections 2.2-2.4, 3.4 and chapter 5) or where the value comes from (handbook
//! physics, the rig description). `docs/model.md` repeats the list with the equations.
//!
//! ```
//! use hal_sim::params::{ContactKind, ModelParams};
//! let p = ModelParams::default();
//! assert!((p.arm.gap_factor - 1.204).abs() < 1e-12);
//! assert!(p.contact(ContactKind::Pivot).arc.min_arc_voltage_v > p.contact(ContactKind::Rivet).arc.min_arc_voltage_v);
//! ```
//!
//! # Contract
//! - All values are SI (kg, m, s, N, V, A, ohm, J, K) unless the field name says otherwise.
//! - The structs are plain data (serde), so a campaign can carry a modified set; the model assumes
//!   physically sensible values (positive masses, stiffnesses, time constants) and clamps where a bad
//!   value would otherwise produce NaN.

use serde::{Deserialize, Serialize};

/// Which contact pair is mounted in the rig.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ContactKind {
    /// Domed rivets, 80/20 Ag/Ni overlay on Cu (thesis fig 5.1).
    Rivet,
    /// Copper pivot sectioned to a 1 mm line of contact on a fine-silver-inlaid copper blade (fig 5.7).
    Pivot,
}

/// The arm, spring, solenoid and stop: everything before the first impact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArmParams {
    /// Actual gap per unit stop setting, `h' = gap_factor * h` (thesis 5.2.1: 1.204).
    pub gap_factor: f64,
    /// Inertia of the whole arm (with solenoid plunger) referred to the contact radius, kg.
    /// Fitted with `spring_rate_n_per_m` and `plunger_drag_n` to the five impact velocities of
    /// Table 5.1 (max error 4 %) and the linear u(h) of fig 5.3.
    pub fall_mass_kg: f64,
    /// Stiffness of the force spring referred to the contact, N/m: the driving force at height x is
    /// `F + k x`. Fitted with `fall_mass_kg` (Table 5.1, fig 5.3).
    pub spring_rate_n_per_m: f64,
    /// Constant force opposing the fall while the arm moves (plunger friction in the solenoid tube and
    /// residual pull), N. Fitted with the two above: it is what makes u(h) nearly linear (fig 5.3).
    pub plunger_drag_n: f64,
    /// Delay from solenoid on to the contact parting (coil current rise), s. Rig description (3.4.2.5:
    /// "a few ms"); not calibrated.
    pub lift_open_delay_s: f64,
    /// Mean lifting speed of the arm once it moves, m/s (arm reaches the stop in a few ms).
    pub lift_speed_m_s: f64,
    /// Delay from solenoid off to the arm starting to fall (flux decay), s.
    pub release_delay_s: f64,
    /// Standard deviation of the release delay (seeded), s.
    pub release_jitter_s: f64,
    /// Time after the last closure until the rig reports "settled" (support ring-down), s.
    pub settle_margin_s: f64,
    /// Load-cell (static force) noise, standard deviation, N (strain indicator resolution).
    pub load_cell_noise_n: f64,
    /// Pull of the energised solenoid on the arm, referred to the contact, N. Not calibrated: it
    /// must exceed the spring force at the stop for the arm to lift; when welded contacts hold the
    /// arm down, the load cell reads the spring force less this pull (tension).
    #[serde(default = "default_solenoid_pull_n")]
    pub solenoid_pull_n: f64,
}

fn default_solenoid_pull_n() -> f64 {
    8.0
}

/// Impact, restitution and the vibrating support of the fixed contact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImpactParams {
    /// Effective mass of the arm tip in bounce flight, kg: the flight decelerates at `F / tip_mass`.
    /// From Table 5.1's Z1 and T1 pairs (parabolic flight, `a = 8 Z1 / T1^2`): mean 27 g.
    pub tip_mass_kg: f64,
    /// Restitution of a worked-in, smooth, cold surface at `restitution_ref_velocity_m_s`. Fitted to the
    /// first bounces T1 of Table 5.1 and t(mb1) of Table 5.3.
    pub restitution_ref: f64,
    /// Reference impact velocity of `restitution_ref`, m/s.
    pub restitution_ref_velocity_m_s: f64,
    /// Exponent of the velocity dependence `e ~ w^-p` (elastic-plastic impact; Johnson gives 1/4 for a
    /// fully plastic sphere). Fitted to T1 over Table 5.1 + Table 5.3 (u from 0.21 to 0.59 m/s).
    pub restitution_exponent: f64,
    /// Reference static force of `restitution_ref`, N.
    pub restitution_ref_force_n: f64,
    /// Exponent of an empirical preload dependence `e ~ (F / F_ref)^s`: the more heavily sprung arm
    /// keeps more of the impact in its elastic range. Fitted to film 1 (2.7 N) against films 2, 3, 5
    /// (1.4 N), whose first bounces need a higher restitution at 2.7 N than velocity alone gives.
    pub restitution_force_exponent: f64,
    /// Upper bound of the restitution of the later impacts at low velocity: they land, micrometres
    /// high, on a ringing support and an irregular, just-flattened spot, and part of their energy goes
    /// into the arm's other modes. Fitted with the adhesion, the roughness loss and the bridge energy
    /// to the T'_e relation of figs 5.15/5.16 (grid search, `model_sweep`).
    pub restitution_max: f64,
    /// Upper bound of the FIRST impact's restitution (elastic limit of an impact on a support at rest).
    /// The first impact reaches it only below ~0.12 m/s (h <= 0.35 mm at 2.7 N, h 0.5 mm at 1.4 N);
    /// bounded above by the d.c. subsequent-bounce settings of figs 5.15/5.16 (rivets, h 0.3 mm,
    /// F 2.7 N: T'_m must stay below 0.3 ms; 0.64 breaks it). Before it existed the first impact used
    /// `restitution_max` and the a.c. endurance bounce (h 0.5, 1.4 N) came out 43 % short.
    #[serde(default = "default_first_restitution_max")]
    pub first_restitution_max: f64,
    /// Adhesion "velocity": the rebound keeps `sqrt((e w)^2 - v_a^2)`, i.e. the work `M v_a^2 / 2` to
    /// part the cold-welded asperities, at the static force `adhesion_ref_force_n`. Fitted to T'_m of
    /// Table 5.3; it is what ends the bounce train.
    pub adhesion_velocity_m_s: f64,
    /// Static force at which `adhesion_velocity_m_s` holds, N. The cold-welded junctions cover the
    /// Holm load-bearing area `F / (xi H)` (plastic, as in `resistance`), so the work to part them,
    /// `M v_a^2 / 2`, is proportional to `F`: `v_a(F) = v_a sqrt(F / F_ref)`. 2.7 N: the force of
    /// every figure that fixes `v_a` (Table 5.3, figs 5.15/5.16).
    #[serde(default = "default_adhesion_ref_force_n")]
    pub adhesion_ref_force_n: f64,
    /// Scatter of the restitution of the first impact (asperity contact), relative standard deviation.
    /// Fitted to the spread of t(mb1) in Table 5.3 and the < 10 % CV of fig 5.8.
    pub first_impact_scatter: f64,
    /// Scatter of the restitution of later impacts (they land on a vibrating, irregular spot).
    pub later_impact_scatter: f64,
    /// First impact (closed) duration at `restitution_ref_velocity_m_s` on a smooth surface, s.
    /// Table 5.2 / 5.2.2: 0.73 ms (film 3) to 0.84 ms (film 2, rough), 0.81 ms (film 6).
    pub impact_duration_ref_s: f64,
    /// Exponent of the impact duration's velocity dependence `t ~ w^-q` (Hertz: 1/5).
    pub impact_duration_exponent: f64,
    /// Relative scatter of the impact duration (fig 5.8: first impact times consistent).
    pub impact_duration_scatter: f64,
    /// Shortest closed interval the model resolves, s (shorter touches merge into the flight).
    pub min_interval_s: f64,
    /// Natural frequency of the fixed-contact support (seat, load cell), Hz.
    pub support_frequency_hz: f64,
    /// Per-operation relative scatter of the support frequency (seating, temperature).
    pub support_frequency_jitter: f64,
    /// Decay rate of the support vibration, 1/s.
    pub support_decay_per_s: f64,
    /// Momentum ratio tip / support: each rebound kicks the support down by `ratio (1 + e) w`.
    /// Fitted to the scatter of the subsequent bounces (fig 5.8, Table 5.3).
    pub support_mass_ratio: f64,
    /// Most impacts simulated per make (the rest counts as settled).
    pub max_impacts: usize,
}

/// The surface state mechanisms: work hardening, roughening, flattening, heating, erosion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SurfaceParams {
    /// Restitution deficit of brand-new (unhardened) contacts: `e *= 1 - deficit (1 - W)`.
    /// Fitted to the rise of t(mb1) over the first ~30 operations (fig 5.8).
    pub new_contact_restitution_deficit: f64,
    /// Operations over which work hardening saturates (`W = 1 - exp(-n / n_w)`).
    pub hardening_ops: f64,
    /// Restitution loss of the first impact on a fully roughened (arced) surface: `e *= 1 - loss R`
    /// (the later impacts land on the spot the first one flattened). Fitted with the molten-bridge
    /// energy so that T'_e = T'_m - 0.3 ms holds in both cycle modes (figs 5.15/5.16); gives films 2
    /// vs 3 (5.2.2) and K1 > 0 in mode 1 (fig 5.13), smaller in mode 2.
    pub roughness_restitution_loss: f64,
    /// Longer impact on a rough surface: `t_i *= 1 + gain R` (film 2: 0.84 vs film 3: 0.728 ms).
    pub roughness_impact_gain: f64,
    /// Arc energy that roughens the surface by 1 - 1/e of what is left, J.
    pub roughening_energy_j: f64,
    /// Fraction of the roughness flattened by one mechanical closure (Table 5.3: t(mb1) grows over
    /// the five mechanical operations that follow the electrical ones).
    pub flattening_per_closure: f64,
    /// Heat capacity of the contact region that arcs and Joule heat warm, J/K.
    pub heat_capacity_j_per_k: f64,
    /// Resistance whose Joule heat warms the contact region while the load flows, ohm: the contact
    /// itself plus the brass supports, bolted terminals and flexible leads next to it (3.4.2.3).
    /// Sized so that the 40 s on-time of 5.3.2 softens the next impact by several per cent.
    pub joule_heating_ohm: f64,
    /// Cooling time constant of the contacts, s (the thesis allows ~90 s between operations).
    pub cooling_time_s: f64,
    /// Restitution loss per kelvin of surface temperature rise (thermal softening, 5.3.2).
    pub softening_per_k: f64,
    /// Largest restitution loss from heating.
    pub softening_max: f64,
    /// Eroded volume per joule of arc energy, m^3/J (Ag-based contacts, order 1e-13 m^3/J).
    pub erosion_m3_per_j: f64,
}

/// The arc at make.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArcParams {
    /// Minimum arc voltage (the plateau), V: rivet 14 V, pivot 15 V (5.2.3).
    pub min_arc_voltage_v: f64,
    /// Rise of the arc voltage with the gap, V/m: film 6, 16.24 V at the 0.122 mm first-bounce peak.
    pub arc_voltage_per_m: f64,
    /// Minimum arc current, A (Holm: Ag 0.4 A, Cu 0.43 A); below it no arc burns.
    pub min_arc_current_a: f64,
    /// Repulsive force of the arc (vapour pressure, electrodynamic blow-off) per ampere of arc current,
    /// N/A: lengthens the arcing first bounce. Fitted to K1 = +66 us (12 A, mode 1, fig 5.13).
    pub arc_force_n_per_a: f64,
    /// Work to tear the weld the molten pool of the make's first melting arc leaves at the second
    /// impact (Erk and Finke's dynamic weld), per unit of the pool's depth factor
    /// `I / I_m - I_m / I`, J: the pool's depth under a root of radius `a` is
    /// `(a / 2)(I / I_m - I_m / I)` (the steady on-axis temperature of a uniform disc heat source on a
    /// half-space reaches the melting point there). Fitted with `molten_absorption` to
    /// T'_e = T'_m - 0.3 ms at 12 A (figs 5.15/5.16) over 8 seeds and T'_e of Table 5.3; it predicts
    /// the cut at other currents and forces.
    pub molten_loss_j: f64,
    /// Share of the rebound the impact onto the pool absorbs per unit of its depth factor
    /// `I / I_m - I_m / I`: the molten and softened layer deforms plastically under the impact (5.3.4:
    /// the second impact's kinetic energy is "more easily absorbed"), a loss in proportion to the
    /// impact's energy, beside the weld's fixed work `W_0`. Fitted with `W_0`: the two set the offset
    /// and the slope of T'_e against T'_m at 12 A (figs 5.15/5.16).
    pub molten_absorption: f64,
    /// Arc current below which the arc root's heat is conducted away without melting the surface, A:
    /// the disc source's centre reaches the melting point at `I_m = pi a k dT_m / U_e` (Holm's spot
    /// balance; root radius `a` 40 um, the load-bearing radius at 1-2 N; electrode heating voltage
    /// `U_e` half the minimum arc voltage). Rivet Ag/Ni (k 300 W/m K, dT_m 940 K, U_e 7 V): 5.1 A;
    /// the blade's fine silver (k 420, U_e 7.5 V): 6.6 A. One value for both, as the thesis finds
    /// one relation for both pairs at 12 A. Derived, not fitted.
    pub melt_current_a: f64,
    /// Probability of a pre-strike arc before the first touch of a loaded make (5.2.3).
    pub prestrike_probability: f64,
    /// Longest pre-strike arc, s ("typically less than ten microseconds").
    pub prestrike_max_s: f64,
    /// Lowest instantaneous supply voltage at which a pre-strike breaks down the closing gap, V
    /// (2.4.1: ~50 V for very small gaps).
    pub prestrike_min_voltage_v: f64,
}

/// Contact resistance when closed: Holm constriction + film.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResistanceParams {
    /// Mean resistivity of the two contact materials, ohm m (Ag/Ni 80/20 ~2.3e-8, Cu/Ag ~1.7e-8).
    pub resistivity_ohm_m: f64,
    /// Effective flow pressure `xi H` of the load-bearing spots, Pa (Holm's `F = xi H pi a^2`).
    /// Fitted: 0.3 mOhm for rivets at 1.4 N (fig 5.22), below 1 mOhm for pivots.
    pub flow_pressure_pa: f64,
    /// Bulk resistance between the four-wire probe points, ohm.
    pub bulk_ohm: f64,
    /// Film coverage of new contacts (fraction of the load-bearing area not conducting).
    pub initial_film: f64,
    /// Fraction of the remaining clean area a re-seating lands on filmed/eroded ground.
    /// Fitted: 0.24 -> 0.48 mOhm at the first re-seat (fig 5.25); predicts ~0.9 at the second.
    pub reseat_film_gain: f64,
    /// Film growth per joule of arc energy (debris, oxide): `phi += g E (1 - phi)`.
    pub film_growth_per_j: f64,
    /// Film cleaned off per joule of arc energy (arc fritting): `phi -= c E phi`.
    pub film_cleaning_per_j: f64,
}

/// Parameters of one contact pair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactParams {
    /// Impact and bounce.
    pub impact: ImpactParams,
    /// Surface mechanisms.
    pub surface: SurfaceParams,
    /// Arc at make.
    pub arc: ArcParams,
    /// Closed-contact resistance.
    pub resistance: ResistanceParams,
    /// Wear-out: the contact layer over the copper base ([`crate::wear`]).
    pub wear: WearParams,
}

/// The contact layer over the copper base and what exposed copper does ([`crate::wear`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WearParams {
    /// Thickness of the silver-based layer over the copper, m: rivets 0.010 in (0.254 mm) of
    /// Ag/Ni 80/20 at least (fig 5.1); the blade's fine-silver inlay 0.06 mm (1.1).
    pub layer_thickness_m: f64,
    /// Area the arc roots wander over and erode, m^2. Rivets: the part of the domed faces (dome
    /// radius R = 0.312 in) whose gap stays below the first bounce's height z ~ 0.13 mm (Table
    /// 5.1), `pi R z` = 3.2 mm^2. Pivot: the full pivot's 9 mm line of contact (5.4.4) by the
    /// 1 mm width of its sectioned face, 9 mm^2.
    pub footprint_m2: f64,
    /// Scatter of the eroded depth over the footprint: local depths lie within `(1 ± s)` of the
    /// mean (burning concentrates, 2.5.5). 0.5: copper shows at 2/3 of the layer's mean depth.
    pub depth_scatter: f64,
    /// Oxide and debris film growth on exposed copper per joule of arc energy (4.9.2: blackened,
    /// oxidised copper). Twenty times the silver's.
    pub copper_film_growth_per_j: f64,
    /// Film the arcs clean off exposed copper per joule (copper oxide does not frit off as the
    /// silver's film does: a fiftieth of the silver's cleaning).
    pub copper_film_cleaning_per_j: f64,
    /// Probability that a make on fully exposed copper at `weld_ref_current_a` welds the contacts
    /// so that the solenoid cannot part them (welding failure, 2.5.5). Not calibrated (the thesis
    /// ran no test to welding): an order of magnitude for bare copper at medium duty.
    pub copper_weld_probability: f64,
    /// Reference current of `copper_weld_probability`, A (the endurance tests' 16 A).
    pub weld_ref_current_a: f64,
}

impl WearParams {
    fn rivet() -> Self {
        WearParams {
            layer_thickness_m: 0.254e-3,
            footprint_m2: 3.2e-6,
            depth_scatter: 0.5,
            copper_film_growth_per_j: 0.2,
            copper_film_cleaning_per_j: 0.001,
            copper_weld_probability: 5e-5,
            weld_ref_current_a: 16.0,
        }
    }
    fn pivot() -> Self {
        WearParams {
            layer_thickness_m: 0.06e-3,
            footprint_m2: 9.0e-6,
            ..WearParams::rivet()
        }
    }
}

/// The circuits and the measurement chain (rig description 3.4.2.4, fig 3.17).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CircuitParams {
    /// Signal ("mechanical") supply open-circuit voltage, V (2 V).
    pub signal_voltage_v: f64,
    /// Signal supply closed-circuit current, A (4 mA).
    pub signal_current_a: f64,
    /// Relative d.c. ripple per ampere of load current (rectified supply; 5.2.3 shows it at 30 A).
    pub dc_ripple_per_a: f64,
    /// Ripple frequency of the rectified supply, Hz (full-wave, 50 Hz mains).
    pub dc_ripple_hz: f64,
    /// Resistance-measurement battery, V (24 V).
    pub battery_voltage_v: f64,
    /// Resistance-measurement pulse current with the contacts closed, A (16.4 A, 5.4.2).
    pub battery_current_a: f64,
    /// Voltage divider factor of input 1 (0.125, fig 3.18).
    pub divider: f64,
    /// Zener clipping level at the recorder input, V (DL1080: 20 V max).
    pub clip_v: f64,
    /// Current shunt, ohm (0.1 ohm).
    pub shunt_ohm: f64,
    /// Noise on input 1 (after the divider) during a make transient, V rms.
    pub ch1_noise_v: f64,
    /// Noise on input 2 during a make transient, V rms.
    pub ch2_noise_v: f64,
}

/// The whole calibrated parameter set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelParams {
    /// Arm mechanics (shared by both contact pairs).
    pub arm: ArmParams,
    /// Rivet contact pair.
    pub rivet: ContactParams,
    /// Pivot contact pair.
    pub pivot: ContactParams,
    /// Circuits and measurement chain.
    pub circuit: CircuitParams,
}

impl ModelParams {
    /// The parameters of one contact pair.
    pub fn contact(&self, kind: ContactKind) -> &ContactParams {
        match kind {
            ContactKind::Rivet => &self.rivet,
            ContactKind::Pivot => &self.pivot,
        }
    }
}

impl Default for ArmParams {
    fn default() -> Self {
        ArmParams {
            gap_factor: 1.204,
            // Least-squares (minimax) fit of u^2 = (2/M)((F - f) h' + k h'^2 / 2) to Table 5.1.
            fall_mass_kg: 0.080,
            spring_rate_n_per_m: 1350.0,
            plunger_drag_n: 1.30,
            lift_open_delay_s: 0.003,
            lift_speed_m_s: 0.8,
            release_delay_s: 0.002,
            release_jitter_s: 0.0002,
            settle_margin_s: 0.0005,
            load_cell_noise_n: 0.01,
            solenoid_pull_n: default_solenoid_pull_n(),
        }
    }
}

fn default_first_restitution_max() -> f64 {
    0.62
}

fn default_adhesion_ref_force_n() -> f64 {
    2.7
}

impl ImpactParams {
    fn rivet() -> Self {
        ImpactParams {
            tip_mass_kg: 0.027,
            restitution_ref: 0.36,
            restitution_ref_velocity_m_s: 0.3,
            restitution_exponent: 0.5,
            restitution_ref_force_n: 1.4,
            restitution_force_exponent: 0.2,
            restitution_max: 0.565,
            first_restitution_max: default_first_restitution_max(),
            adhesion_velocity_m_s: 0.035,
            adhesion_ref_force_n: default_adhesion_ref_force_n(),
            first_impact_scatter: 0.025,
            later_impact_scatter: 0.15,
            impact_duration_ref_s: 0.73e-3,
            impact_duration_exponent: 0.2,
            impact_duration_scatter: 0.02,
            min_interval_s: 2e-6,
            support_frequency_hz: 3000.0,
            support_frequency_jitter: 0.08,
            support_decay_per_s: 800.0,
            support_mass_ratio: 0.15,
            max_impacts: 24,
        }
    }
    fn pivot() -> Self {
        ImpactParams {
            // Same arm geometry; the line contact on the silver inlay absorbs more (Exp 2: pivot mean
            // bounce 1.52 ms against 2.13 ms for rivets at the same settings).
            restitution_ref: 0.29,
            ..ImpactParams::rivet()
        }
    }
}

impl SurfaceParams {
    fn rivet() -> Self {
        SurfaceParams {
            new_contact_restitution_deficit: 0.15,
            hardening_ops: 10.0,
            roughness_restitution_loss: 0.05,
            roughness_impact_gain: 0.2,
            roughening_energy_j: 0.3,
            flattening_per_closure: 0.3,
            heat_capacity_j_per_k: 1.5,
            joule_heating_ohm: 2.0e-3,
            cooling_time_s: 20.0,
            softening_per_k: 0.01,
            softening_max: 0.3,
            erosion_m3_per_j: 1.0e-13,
        }
    }
    fn pivot() -> Self {
        SurfaceParams {
            // Copper pivot and fine-silver blade are softer than Ag/Ni: they harden more.
            new_contact_restitution_deficit: 0.18,
            ..SurfaceParams::rivet()
        }
    }
}

impl ArcParams {
    fn rivet() -> Self {
        ArcParams {
            min_arc_voltage_v: 14.0,
            arc_voltage_per_m: 18.4e3,
            min_arc_current_a: 0.4,
            arc_force_n_per_a: 0.004,
            molten_loss_j: 0.5e-5,
            melt_current_a: 5.0,
            molten_absorption: 0.02,
            prestrike_probability: 0.3,
            prestrike_max_s: 8e-6,
            prestrike_min_voltage_v: 50.0,
        }
    }
    fn pivot() -> Self {
        ArcParams {
            min_arc_voltage_v: 15.0,
            min_arc_current_a: 0.43,
            ..ArcParams::rivet()
        }
    }
}

impl ResistanceParams {
    fn rivet() -> Self {
        ResistanceParams {
            resistivity_ohm_m: 2.3e-8,
            flow_pressure_pa: 2.3e8,
            bulk_ohm: 0.01e-3,
            initial_film: 0.1,
            reseat_film_gain: 0.5,
            film_growth_per_j: 0.01,
            film_cleaning_per_j: 0.05,
        }
    }
    fn pivot() -> Self {
        ResistanceParams {
            resistivity_ohm_m: 1.7e-8,
            flow_pressure_pa: 4.0e8,
            ..ResistanceParams::rivet()
        }
    }
}

impl Default for CircuitParams {
    fn default() -> Self {
        CircuitParams {
            signal_voltage_v: 2.0,
            signal_current_a: 0.004,
            dc_ripple_per_a: 0.0015,
            dc_ripple_hz: 100.0,
            battery_voltage_v: 24.0,
            battery_current_a: 16.4,
            divider: 0.125,
            clip_v: 20.0,
            shunt_ohm: 0.1,
            ch1_noise_v: 0.004,
            ch2_noise_v: 0.002,
        }
    }
}

impl Default for ModelParams {
    fn default() -> Self {
        ModelParams {
            arm: ArmParams::default(),
            rivet: ContactParams {
                impact: ImpactParams::rivet(),
                surface: SurfaceParams::rivet(),
                arc: ArcParams::rivet(),
                resistance: ResistanceParams::rivet(),
                wear: WearParams::rivet(),
            },
            pivot: ContactParams {
                impact: ImpactParams::pivot(),
                surface: SurfaceParams::pivot(),
                arc: ArcParams::pivot(),
                resistance: ResistanceParams::pivot(),
                wear: WearParams::pivot(),
            },
            circuit: CircuitParams::default(),
        }
    }
}
