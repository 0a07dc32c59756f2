//! A switch under load: the mechanical pivot and main-contact bounce of [`rocker::bounce`] carried
//! through the rig model's current law, arc model and wear model (crate `hal_sim`), as thesis 5.3.6
//! proposes for the rocker switch.
//!
//! - **Electrical bounce** `T_e`: the first bounce unchanged (2.4.4 (3), 5.3.6), the subsequent ones
//!   cut by the rig's current law, [`hal_sim::current_law::electrical_subsequent_s`] at the load
//!   current and the contact's static force (pivot `F1`, main `F2`, Eqs 4.1-4.3); each subsequent
//!   interval is shortened in the same proportion.
//! - **Arc energy per make**, two ways: eq. 2.26, `E = V_m I_s (1 - V_m / V_s) T_e` (r.m.s. values on
//!   a.c., app. 1 §4.1's mean-current reading), and the rig's arc model,
//!   [`hal_sim::arc::arc_span`] over every electrical interval with its parabolic gap (arc voltage
//!   rising with the gap, a.c. extinction at a current zero; on a.c. the mean over 12 impact phases of
//!   one cycle).
//! - **Erosion per make**: the rig's erosion per joule of arc energy times the arc model's energy;
//!   **makes to wear through**: the eroded volume at which the rig's wear model
//!   ([`hal_sim::wear::exposed_fraction`]) first shows copper, divided by the erosion per make.
//!   The pivot pair is the rig's pivot (the blade's 0.06 mm silver inlay over the 9 mm line of
//!   contact), the main contact the rig's rivet pair.
//!
//! ```
//! use contact_station::rocker::load::{under_load, Load, LoadKind};
//! use rocker::{bounce, run, statics, Drive, NoTrace, Settings, Start, Switch};
//! let sw = Switch::standard();
//! let r = run(&sw, &Drive::hand(50.0), Start::Rest, &Settings::default(), &mut NoTrace).unwrap();
//! let post = bounce::post_impact(&sw, &r, &bounce::BounceParams::standard(), &mut |_| {}).unwrap();
//! let f = statics::forces(&sw).unwrap();
//! let load = Load { kind: LoadKind::Dc, voltage_v: 120.0, current_a: 12.0, frequency_hz: 0.0 };
//! let l = under_load(&load, &post, f.f1_pivot_n, f.f2_main_n);
//! assert!(l.pivot.electrical_bounce_s <= post.pivot_bounce_s());
//! assert!(l.pivot.arc_energy_j > 0.0 && l.pivot.makes_to_wear_through > 0.0);
//! ```
//!
//! # Contract
//! - Every figure is finite and non-negative except `makes_to_wear_through`, which is infinite when
//!   a make erodes nothing (no arc: a current below the minimum arc current, or a supply below the
//!   minimum arc voltage).

use hal_sim::arc::arc_span;
use hal_sim::circuit::CircuitModel;
use hal_sim::current_law::electrical_subsequent_s;
use hal_sim::mechanics::Bounce;
use hal_sim::params::{CircuitParams, WearParams};
use hal_sim::wear::exposed_fraction;
use hal_sim::{ContactKind, ModelParams, SupplyConfig};
use rocker::bounce::{Interval, Intervals, PostImpact};

/// d.c. or a.c.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoadKind {
    /// Resistive d.c. load.
    Dc,
    /// a.c. mains.
    Ac,
}

/// The `[load]` table of a switch file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Load {
    /// d.c. or a.c.
    pub kind: LoadKind,
    /// Supply voltage (r.m.s. on a.c.), V.
    pub voltage_v: f64,
    /// Load current (r.m.s. on a.c.), A.
    pub current_a: f64,
    /// Mains frequency, Hz (0 on d.c.).
    pub frequency_hz: f64,
}

impl Load {
    /// The rig's description of the supply.
    pub fn supply(&self) -> SupplyConfig {
        match self.kind {
            LoadKind::Dc => SupplyConfig::dc(self.voltage_v, self.current_a),
            LoadKind::Ac => SupplyConfig::ac(self.voltage_v, self.current_a, self.frequency_hz),
        }
    }
}

/// One contact pair under load, per make.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLoad {
    /// Electrical bounce `T_e`, s.
    pub electrical_bounce_s: f64,
    /// Arc energy by the rig's arc model, J.
    pub arc_energy_j: f64,
    /// Arc energy by eq. 2.26, J.
    pub arc_energy_eq226_j: f64,
    /// Eroded volume, m^3.
    pub erosion_m3_per_make: f64,
    /// Makes until copper shows through the contact layer (infinite without erosion).
    pub makes_to_wear_through: f64,
}

/// The pivot and the main contact under load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadResult {
    /// The pivot pair (the blade's silver inlay on the copper pivot).
    pub pivot: ContactLoad,
    /// The main contact (rivets).
    pub main: ContactLoad,
}

/// Impact phases averaged on a.c.
const AC_PHASES: usize = 12;

/// The pivot and main contact of a make whose mechanical bounce is `post`, under `load`, with static
/// forces `f1_pivot_n` and `f2_main_n`.
pub fn under_load(load: &Load, post: &PostImpact, f1_pivot_n: f64, f2_main_n: f64) -> LoadResult {
    let p = ModelParams::default();
    LoadResult {
        pivot: contact(&p, ContactKind::Pivot, load, &post.pivot, f1_pivot_n),
        main: contact(&p, ContactKind::Rivet, load, &post.main, f2_main_n),
    }
}

fn contact(
    p: &ModelParams,
    kind: ContactKind,
    load: &Load,
    iv: &Intervals,
    force_n: f64,
) -> ContactLoad {
    let first = iv.as_slice().first().map_or(0.0, Interval::duration_s);
    let subsequent = (iv.total_s() - first).max(0.0);
    let cut = electrical_subsequent_s(p, kind, subsequent, load.current_a, force_n.max(1e-3));
    let ratio = if subsequent > 0.0 {
        cut / subsequent
    } else {
        1.0
    };
    let electrical_bounce_s = first + cut;
    let c = p.contact(kind);
    let arc_energy_j = arc_model_energy(p, kind, load, iv.as_slice(), ratio);
    let erosion = c.surface.erosion_m3_per_j * arc_energy_j;
    ContactLoad {
        electrical_bounce_s,
        arc_energy_j,
        arc_energy_eq226_j: eq_2_26(c.arc.min_arc_voltage_v, load, electrical_bounce_s),
        erosion_m3_per_make: erosion,
        makes_to_wear_through: if erosion > 0.0 {
            wear_through_m3(&c.wear) / erosion
        } else {
            f64::INFINITY
        },
    }
}

/// Eq. 2.26 for one make: `V_m I_s (1 - V_m / V_s) T_e`; zero when the supply cannot hold an arc.
pub fn eq_2_26(v_m: f64, load: &Load, t_e: f64) -> f64 {
    if load.voltage_v.is_nan() || load.voltage_v <= v_m {
        return 0.0;
    }
    v_m * load.current_a * (1.0 - v_m / load.voltage_v) * t_e
}

/// The rig's arc energy over the electrical intervals: the first as the mechanical one, the later ones
/// shortened by `ratio`, each with the parabolic gap whose top is its mechanical peak scaled as a
/// flight of the same deceleration (`Z ~ T^2`).
fn arc_model_energy(
    p: &ModelParams,
    kind: ContactKind,
    load: &Load,
    iv: &[Interval],
    ratio: f64,
) -> f64 {
    let circuit = CircuitModel::load(&load.supply(), &CircuitParams::default());
    let arc = &p.contact(kind).arc;
    let bounces = iv.iter().enumerate().filter_map(|(i, m)| {
        let q = if i == 0 { 1.0 } else { ratio };
        let dur = m.duration_s() * q;
        (dur > 0.0).then(|| {
            let peak = m.peak_gap_m * q * q;
            let v = 4.0 * peak / dur;
            Bounce {
                open_s: m.open_s,
                close_s: m.open_s + dur,
                separation_velocity_m_s: v,
                closing_velocity_m_s: v,
                arc_current_a: load.current_a,
            }
        })
    });
    let phases = match load.kind {
        LoadKind::Dc => 1,
        LoadKind::Ac => AC_PHASES,
    };
    let period = if load.frequency_hz > 0.0 {
        1.0 / load.frequency_hz
    } else {
        0.0
    };
    let mut total = 0.0;
    for b in bounces {
        for k in 0..phases {
            let t0 = period * k as f64 / phases as f64;
            total += arc_span(arc, &circuit, &b, t0).energy_j;
        }
    }
    total / phases as f64
}

/// The eroded volume at which copper first shows, m^3: the smallest volume whose
/// [`exposed_fraction`] is not zero, by bisection on the rig's wear model.
pub fn wear_through_m3(w: &WearParams) -> f64 {
    let mut hi = w.layer_thickness_m * w.footprint_m2 * 4.0;
    let mut lo = 0.0;
    if exposed_fraction(w, hi) <= 0.0 {
        return hi;
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if exposed_fraction(w, mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rocker::bounce::{post_impact, BounceParams};
    use rocker::{run, statics, Drive, NoTrace, Outcome, Settings, Start, Switch};

    fn load() -> impl Strategy<Value = Load> {
        let dc = (1.0..=1000.0f64, 0.01..=100.0f64).prop_map(|(v, i)| Load {
            kind: LoadKind::Dc,
            voltage_v: v,
            current_a: i,
            frequency_hz: 0.0,
        });
        let ac = (1.0..=1000.0f64, 0.01..=100.0f64, 1.0..=1000.0f64).prop_map(|(v, i, f)| Load {
            kind: LoadKind::Ac,
            voltage_v: v,
            current_a: i,
            frequency_hz: f,
        });
        prop_oneof![dc, ac]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]

        /// Over the `[load]` ranges a switch file allows, and hand speeds from a gentle to a hard
        /// operation of a soft and a stiff spring: every figure finite and non-negative, the
        /// electrical bounce within the mechanical one, wear-through positive (infinite only
        /// without erosion).
        #[test]
        fn figures_are_finite_and_within_the_mechanics(l in load(), ad in 15.0..120.0f64, stiff in any::<bool>()) {
            let mut sw = Switch::standard();
            if stiff {
                sw.k_n_per_m = 3.0e3;
            }
            let r = run(&sw, &Drive::hand(ad), Start::Rest, &Settings::default(), &mut NoTrace).unwrap();
            // The stiff spring overtakes a gentle hand: no impact, nothing under load.
            prop_assume!(r.outcome == Outcome::Impact);
            let post = post_impact(&sw, &r, &BounceParams::standard(), &mut |_| {}).unwrap();
            let f = statics::forces(&sw).unwrap();
            let res = under_load(&l, &post, f.f1_pivot_n, f.f2_main_n);
            let p = ModelParams::default();
            for (c, mech, kind) in [
                (res.pivot, &post.pivot, ContactKind::Pivot),
                (res.main, &post.main, ContactKind::Rivet),
            ] {
                for v in [c.electrical_bounce_s, c.arc_energy_j, c.arc_energy_eq226_j, c.erosion_m3_per_make] {
                    prop_assert!(v.is_finite() && v >= 0.0, "{c:?}");
                }
                prop_assert!(c.electrical_bounce_s <= mech.total_s() + 1e-12, "{c:?}");
                prop_assert!(c.makes_to_wear_through > 0.0, "{c:?}");
                prop_assert_eq!(c.makes_to_wear_through.is_infinite(), c.erosion_m3_per_make == 0.0);
                // Eq. 2.26 holds no arc on a supply at or below the minimum arc voltage.
                if l.voltage_v <= p.contact(kind).arc.min_arc_voltage_v {
                    prop_assert_eq!(c.arc_energy_eq226_j, 0.0);
                }
            }
        }
    }
}
