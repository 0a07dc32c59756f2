//! One make event, computed in full at release: fall, bounce train, arcs, and the closed-form
//! waveforms the recorder samples.
//!
//! [`MakeEvent::compute`] runs the mechanics (`mechanics`) with the circuit energised at impact and
//! the arc model (`arc`) over each open interval, and derives the surface state after the event
//! (`surface`). [`MakeEvent::contact_at`] then answers "what is across the contacts at time t" by a
//! binary search over the precomputed bounce edges: closed, open (no arc), or arcing (with the arc
//! voltage from the parabolic gap and the current from the circuit), all closed form.
//!
//! ```
//! use hal_sim::event::{EventDraws, EventInput, MakeEvent};
//! use hal_sim::circuit::{CircuitModel, SupplyConfig};
//! use hal_sim::params::{ContactKind, ModelParams};
//! use hal_sim::surface::SurfaceState;
//! let p = ModelParams::default();
//! let c = CircuitModel::load(&SupplyConfig::dc(120.0, 12.0), &p.circuit);
//! let s = SurfaceState::new(p.contact(ContactKind::Rivet));
//! let input = EventInput { kind: ContactKind::Rivet, gap_m: 0.9e-3, force_n: 2.7, fall_start_s: 0.0, circuit: c, surface: s };
//! let ev = MakeEvent::compute(&p, &input, &EventDraws::zero());
//! assert!(ev.train.bounces.len() >= 1);
//! assert!(ev.arc_energy_j() > 0.0);
//! ```
//!
//! # Contract
//! - `compute` is a pure function of its inputs and the draws: the same draws give the same event.
//! - `contact_at` is O(log n) in the number of bounces and allocates nothing.
//! - `piece_at` agrees with `contact_at` at every instant up to the edge it returns (tested).

use serde::{Deserialize, Serialize};

use crate::arc::{self, ArcSpan, PreStrike};
use crate::circuit::CircuitModel;
use crate::mechanics::{self, ArcDrive, BounceDraws, BounceInput, BounceTrain};
use crate::params::{ContactKind, ModelParams};
use crate::resistance;
use crate::surface::SurfaceState;

/// The random numbers of one make, drawn at release.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EventDraws {
    /// Bounce draws (restitution scatter, support frequency).
    pub bounce: BounceDraws,
    /// Uniform draw: does a pre-strike occur.
    pub prestrike_occurs: f64,
    /// Uniform draw: pre-strike length.
    pub prestrike_length: f64,
}

impl EventDraws {
    /// All draws neutral (no scatter, no pre-strike).
    pub fn zero() -> Self {
        EventDraws {
            bounce: BounceDraws {
                restitution: [0.0; 24],
                support_frequency: 0.0,
            },
            prestrike_occurs: 1.0,
            prestrike_length: 0.5,
        }
    }
}

/// What a make event is computed from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EventInput {
    /// Mounted contacts.
    pub kind: ContactKind,
    /// Gap the arm falls through, m.
    pub gap_m: f64,
    /// Static contact force, N.
    pub force_n: f64,
    /// Absolute time the arm starts to fall, s.
    pub fall_start_s: f64,
    /// The circuit energised at impact.
    pub circuit: CircuitModel,
    /// Surface state before the make.
    pub surface: SurfaceState,
}

/// What is across the contacts at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactState {
    /// Touching; carries current through the contact resistance.
    Closed,
    /// Apart, no arc: the gap holds the source voltage.
    Open,
    /// Apart with an arc of this signed voltage (sign = current direction).
    Arc {
        /// Signed arc voltage, V.
        volts: f64,
    },
}

/// A stretch of a make event over which the contact's state is one expression of time: a fixed
/// state, or the arc of one bounce (its voltage follows the gap).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Piece {
    /// The same state throughout.
    Fixed(ContactState),
    /// The arc of bounce `n` (index into the train and the arcs).
    Arc(usize),
}

/// A computed make event.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MakeEvent {
    /// The inputs (kept so the event can be recomputed after a circuit change).
    pub input: EventInput,
    /// The draws (idem).
    pub draws: EventDraws,
    /// Fall duration, s.
    pub fall_s: f64,
    /// Impact velocity, m/s.
    pub impact_velocity_m_s: f64,
    /// Absolute time of first touch, s.
    pub t0_abs_s: f64,
    /// The bounce train, times in s since first touch.
    pub train: BounceTrain,
    /// The arc of each bounce (same length as `train.bounces`).
    pub arcs: Vec<ArcSpan>,
    /// Pre-strike arc, if any.
    pub prestrike: Option<PreStrike>,
    /// Closed-contact resistance during and after the event, ohm.
    pub resistance_ohm: f64,
    /// Settled, s since first touch.
    pub settle_s: f64,
    /// Surface state after the event.
    pub surface_after: SurfaceState,
}

impl MakeEvent {
    /// Compute the whole event.
    pub fn compute(p: &ModelParams, input: &EventInput, draws: &EventDraws) -> MakeEvent {
        let cp = p.contact(input.kind);
        let fall = mechanics::fall(&p.arm, input.gap_m, input.force_n);
        let t0_abs = input.fall_start_s + fall.duration_s;
        let mut surface = input.surface.clone();
        surface.cool_to(cp, t0_abs);
        let temp = surface.temperature_at(cp, t0_abs);
        let binp = BounceInput {
            impact_velocity_m_s: fall.impact_velocity_m_s,
            force_n: input.force_n,
            restitution_factor: surface.restitution_factor(cp, temp),
            later_restitution_factor: SurfaceState {
                roughness: 0.0,
                ..surface.clone()
            }
            .restitution_factor(cp, temp),
            impact_duration_factor: surface.impact_duration_factor(cp),
            arc_force_n_per_a: cp.arc.arc_force_n_per_a,
            molten_loss_j: cp.arc.molten_loss_j,
            melt_current_a: cp.arc.melt_current_a,
            molten_absorption: cp.arc.molten_absorption,
        };
        let circuit = input.circuit;
        // The source at the first partings (most makes have one or two), read for the ignition
        // and kept for the arc's span; a later parting's span reads it again.
        let mut partings = [(f64::NAN, None); 4];
        let mut n = 0;
        let train = mechanics::bounce_train(&cp.impact, &binp, &draws.bounce, |t| {
            let (current_a, v) = arc::ignition(&cp.arc, &circuit, t0_abs + t);
            if let Some(slot) = partings.get_mut(n) {
                *slot = (t, v);
            }
            n += 1;
            ArcDrive { current_a }
        });
        let arcs: Vec<ArcSpan> = train
            .bounces
            .iter()
            .enumerate()
            .map(|(k, b)| match partings.get(k) {
                Some(&(t, v)) if t.to_bits() == b.open_s.to_bits() => {
                    arc::arc_span_parted(&cp.arc, &circuit, b, t0_abs, v)
                }
                _ => arc::arc_span(&cp.arc, &circuit, b, t0_abs),
            })
            .collect();
        let prestrike = arc::pre_strike(
            &cp.arc,
            &circuit,
            t0_abs,
            draws.prestrike_occurs,
            draws.prestrike_length,
        );
        // The surface: the first impact is a mechanical closure (hardening, flattening), then the arcs.
        surface.mechanical_closure(cp);
        let e_arc: f64 =
            arcs.iter().map(|a| a.energy_j).sum::<f64>() + prestrike.map_or(0.0, |s| s.energy_j);
        surface.add_arc(cp, e_arc);
        let resistance_ohm = resistance::contact_resistance(
            &cp.resistance,
            input.force_n,
            surface.blocked_fraction(),
        );
        let settle_s = train.final_close_s + p.arm.settle_margin_s;
        MakeEvent {
            input: input.clone(),
            draws: *draws,
            fall_s: fall.duration_s,
            impact_velocity_m_s: fall.impact_velocity_m_s,
            t0_abs_s: t0_abs,
            train,
            arcs,
            prestrike,
            resistance_ohm,
            settle_s,
            surface_after: surface,
        }
    }

    /// Total true arc energy, J (bounces + pre-strike).
    pub fn arc_energy_j(&self) -> f64 {
        self.arcs.iter().map(|a| a.energy_j).sum::<f64>()
            + self.prestrike.map_or(0.0, |s| s.energy_j)
    }

    /// Sum of the open intervals, s.
    pub fn total_bounce_s(&self) -> f64 {
        self.train.bounces.iter().map(|b| b.duration_s()).sum()
    }

    /// Contact state at `t` seconds since first touch (negative: before; the fall is open).
    #[inline]
    pub fn contact_at(&self, p: &ModelParams, t: f64) -> ContactState {
        if t < 0.0 {
            if let Some(ps) = self.prestrike {
                if t >= ps.start_s {
                    let v = p.contact(self.input.kind).arc.min_arc_voltage_v;
                    return ContactState::Arc { volts: ps.sign * v };
                }
            }
            return ContactState::Open;
        }
        let bs = &self.train.bounces;
        let idx = bs.partition_point(|b| b.close_s <= t);
        if idx < bs.len() && t >= bs[idx].open_s {
            let a = &self.arcs[idx];
            if a.ignited && t < a.end_s {
                let v = arc::arc_voltage(&p.contact(self.input.kind).arc, bs[idx].gap_m(t));
                return ContactState::Arc { volts: a.sign * v };
            }
            return ContactState::Open;
        }
        ContactState::Closed
    }

    /// The contact's state at `t` s since first touch as a [`Piece`], and the time up to which
    /// (exclusive) that piece holds: for every `u` in `[t, edge)`, [`MakeEvent::contact_at`]`(u)`
    /// is [`MakeEvent::piece_state`] of the piece at `u`. Block sampling walks the pieces instead of
    /// searching the bounces at every sample.
    #[inline]
    pub fn piece_at(&self, p: &ModelParams, t: f64) -> (Piece, f64) {
        if t < 0.0 {
            return match self.prestrike {
                Some(ps) if t >= ps.start_s => {
                    let v = p.contact(self.input.kind).arc.min_arc_voltage_v;
                    (Piece::Fixed(ContactState::Arc { volts: ps.sign * v }), 0.0)
                }
                Some(ps) => (Piece::Fixed(ContactState::Open), ps.start_s),
                None => (Piece::Fixed(ContactState::Open), 0.0),
            };
        }
        let bs = &self.train.bounces;
        let idx = bs.partition_point(|b| b.close_s <= t);
        let Some(b) = bs.get(idx) else {
            return (Piece::Fixed(ContactState::Closed), f64::INFINITY);
        };
        if t < b.open_s {
            return (Piece::Fixed(ContactState::Closed), b.open_s);
        }
        let a = &self.arcs[idx];
        if a.ignited && t < a.end_s {
            (Piece::Arc(idx), a.end_s.min(b.close_s))
        } else {
            (Piece::Fixed(ContactState::Open), b.close_s)
        }
    }

    /// The contact state at `t` s since first touch within `piece` (as [`MakeEvent::contact_at`]).
    #[inline]
    pub fn piece_state(&self, p: &ModelParams, piece: Piece, t: f64) -> ContactState {
        match piece {
            Piece::Fixed(s) => s,
            Piece::Arc(idx) => {
                let v = arc::arc_voltage(
                    &p.contact(self.input.kind).arc,
                    self.train.bounces[idx].gap_m(t),
                );
                ContactState::Arc {
                    volts: self.arcs[idx].sign * v,
                }
            }
        }
    }

    /// Next bounce edge (or settle) strictly after `t` s since first touch.
    pub fn next_edge_after(&self, t: f64) -> Option<f64> {
        if t < 0.0 {
            return Some(0.0);
        }
        for b in &self.train.bounces {
            if b.open_s > t {
                return Some(b.open_s);
            }
            if b.close_s > t {
                return Some(b.close_s);
            }
        }
        if self.settle_s > t {
            Some(self.settle_s)
        } else {
            None
        }
    }

    /// Re-run the arc model for the bounces that part at or after `from_s` with a new circuit, and cut
    /// a bounce in progress at `from_s` (the load was switched mid-event).
    pub fn change_circuit(&mut self, p: &ModelParams, from_s: f64, circuit: CircuitModel) {
        let cp = p.contact(self.input.kind);
        for (b, a) in self.train.bounces.iter().zip(self.arcs.iter_mut()) {
            if b.open_s >= from_s {
                *a = arc::arc_span(&cp.arc, &circuit, b, self.t0_abs_s);
            } else if a.ignited && a.end_s > from_s {
                // Cut the running arc: recompute its energy up to from_s.
                let cut = self.input.circuit;
                let part = arc::integrate(b.open_s, from_s, 0.5e-3, |t| {
                    let v = arc::arc_voltage(&cp.arc, b.gap_m(t));
                    let i =
                        a.sign * (cut.source_v(self.t0_abs_s + t) - a.sign * v) / cut.series_ohm;
                    v * i.max(0.0)
                });
                a.energy_j = part;
                a.end_s = from_s;
                a.extinguished = true;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::circuit::SupplyConfig;

    fn event(circuit: CircuitModel) -> (ModelParams, MakeEvent) {
        event_with(circuit, &EventDraws::zero())
    }

    fn event_with(circuit: CircuitModel, draws: &EventDraws) -> (ModelParams, MakeEvent) {
        let p = ModelParams::default();
        let input = EventInput {
            kind: ContactKind::Rivet,
            gap_m: 1.2e-3,
            force_n: 2.7,
            fall_start_s: 1.0,
            circuit,
            surface: SurfaceState::new(p.contact(ContactKind::Rivet)),
        };
        let ev = MakeEvent::compute(&p, &input, draws);
        (p, ev)
    }

    #[test]
    fn contact_state_follows_the_edges() {
        let p0 = ModelParams::default();
        let (p, ev) = event(CircuitModel::load(
            &SupplyConfig::dc(120.0, 12.0),
            &p0.circuit,
        ));
        assert_eq!(ev.contact_at(&p, -1e-3), ContactState::Open);
        assert_eq!(ev.contact_at(&p, 1e-6), ContactState::Closed);
        let b = ev.train.bounces[0];
        match ev.contact_at(&p, 0.5 * (b.open_s + b.close_s)) {
            ContactState::Arc { volts } => assert!(volts > 14.0 && volts < 17.0),
            other => panic!("expected an arc, got {other:?}"),
        }
        assert_eq!(ev.contact_at(&p, ev.settle_s + 1.0), ContactState::Closed);
        // Edges come in order and end at the settle instant.
        let mut t = -1.0;
        let mut edges = vec![];
        while let Some(n) = ev.next_edge_after(t) {
            assert!(n > t);
            edges.push(n);
            t = n;
        }
        assert_eq!(edges.len(), 2 + 2 * ev.train.bounces.len());
        assert_eq!(*edges.last().unwrap(), ev.settle_s);
    }

    #[test]
    fn signal_make_has_no_arc_and_same_first_bounce_scale() {
        let p0 = ModelParams::default();
        let (p, m) = event(CircuitModel::signal(&p0.circuit));
        let (_, e) = event(CircuitModel::load(
            &SupplyConfig::dc(120.0, 12.0),
            &p0.circuit,
        ));
        assert_eq!(m.arc_energy_j(), 0.0);
        let b = m.train.bounces[0];
        assert_eq!(
            m.contact_at(&p, 0.5 * (b.open_s + b.close_s)),
            ContactState::Open
        );
        let (tm, te) = (
            m.train.bounces[0].duration_s(),
            e.train.bounces[0].duration_s(),
        );
        assert!(
            te > tm && te < tm * 1.1,
            "arc force lengthens B1 slightly: {tm} {te}"
        );
    }

    #[test]
    fn switching_the_load_off_mid_bounce_cuts_the_arc() {
        let p0 = ModelParams::default();
        let (p, mut ev) = event(CircuitModel::load(
            &SupplyConfig::dc(120.0, 12.0),
            &p0.circuit,
        ));
        let full = ev.arc_energy_j();
        let b = ev.train.bounces[0];
        let mid = 0.5 * (b.open_s + b.close_s);
        ev.change_circuit(&p, mid, CircuitModel::NONE);
        assert!(ev.arc_energy_j() < 0.6 * full && ev.arc_energy_j() > 0.3 * full);
        assert!(ev.arcs.iter().skip(1).all(|a| !a.ignited));
    }

    /// `piece_at` and `piece_state` give `contact_at` at every instant, and a piece holds up to
    /// its edge: on a fine grid, at every edge and just before it, for d.c. and a.c. events with
    /// and without a pre-strike.
    #[test]
    fn pieces_agree_with_contact_at() {
        let p0 = ModelParams::default();
        let mut draws = EventDraws::zero();
        for (supply, prestrike) in [
            (SupplyConfig::dc(120.0, 12.0), 1.0),
            (SupplyConfig::dc(120.0, 30.0), 0.0),
            (SupplyConfig::ac(200.0, 16.0, 50.0), 0.0),
            (SupplyConfig::ac(60.0, 2.0, 46.3), 1.0),
        ] {
            draws.prestrike_occurs = prestrike;
            let (p, ev) = event_with(CircuitModel::load(&supply, &p0.circuit), &draws);
            let mut times: Vec<f64> = (-2000..20_000).map(|k| k as f64 * 0.25e-6).collect();
            for b in &ev.train.bounces {
                times.extend([b.open_s, b.close_s]);
            }
            times.extend(ev.arcs.iter().map(|a| a.end_s));
            times.extend(ev.prestrike.map(|s| s.start_s));
            for t in times {
                let (piece, edge) = ev.piece_at(&p, t);
                assert!(edge > t, "edge {edge} after {t}");
                assert_eq!(ev.piece_state(&p, piece, t), ev.contact_at(&p, t), "at {t}");
                let before = edge.next_down().max(t);
                if edge.is_finite() {
                    assert_eq!(
                        ev.piece_state(&p, piece, before),
                        ev.contact_at(&p, before),
                        "just before the edge {edge}"
                    );
                }
            }
        }
    }
    /// The arcs `compute` works out from the source read at the ignition are the ones
    /// `arc::arc_span` works out reading it again, for every bounce (past the four kept partings
    /// too) on d.c., a.c. and signal circuits, over scattered draws.
    #[test]
    fn kept_partings_give_the_same_arcs() {
        // Livelier contacts than the calibrated ones, for trains past the kept partings.
        let mut p0 = ModelParams::default();
        let imp = &mut p0.rivet.impact;
        (imp.adhesion_velocity_m_s, imp.restitution_ref) = (0.0, 0.9);
        (imp.restitution_max, imp.first_restitution_max) = (0.9, 0.9);
        let cp = p0.contact(ContactKind::Rivet);
        let mut draws = EventDraws::zero();
        let (mut bounces, mut longest) = (0, 0);
        for k in 0..60 {
            for (n, r) in draws.bounce.restitution.iter_mut().enumerate() {
                *r = ((k * 31 + n * 17) % 23) as f64 / 11.0 - 1.0;
            }
            draws.bounce.support_frequency = (k % 7) as f64 / 3.0 - 1.0;
            for circuit in [
                CircuitModel::load(&SupplyConfig::dc(120.0, 12.0), &p0.circuit),
                CircuitModel::load(&SupplyConfig::ac(200.0, 16.0, 50.0), &p0.circuit),
                CircuitModel::signal(&p0.circuit),
            ] {
                let input = EventInput {
                    kind: ContactKind::Rivet,
                    gap_m: [0.3e-3, 1.2e-3][k % 2],
                    force_n: [0.5, 1.4, 2.7][k % 3],
                    fall_start_s: 1.0 + k as f64 * 0.0137,
                    circuit,
                    surface: SurfaceState::new(cp),
                };
                let ev = MakeEvent::compute(&p0, &input, &draws);
                for (b, a) in ev.train.bounces.iter().zip(&ev.arcs) {
                    assert_eq!(*a, arc::arc_span(&cp.arc, &circuit, b, ev.t0_abs_s));
                }
                bounces += ev.train.bounces.len();
                longest = longest.max(ev.train.bounces.len());
            }
        }
        assert!(
            bounces > 200 && longest > 4,
            "{bounces} bounces, {longest} at most"
        );
    }
}
