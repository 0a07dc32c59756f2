//! The operation sequence of the rig: the controller's outputs arriving ([`Rig::set_outputs`]), the
//! lift, the release with the whole make computed, and the make's completion with its truth
//! ([`Rig::advance`]).

use rand::RngExt;
use rand_distr::StandardNormal;
use station_time::Instant;

use super::{after, fresh_revision, rel_s, secs, Arm, Rig, RigOutputs, CIRCUIT_HISTORY};
use crate::circuit::{CircuitKind, CircuitModel};
use crate::event::{EventDraws, EventInput, MakeEvent};
use crate::mechanics::BounceDraws;
use crate::truth::{OperationTruth, ProbeTruth, TrueInterval};

impl Rig {
    /// Let the rig's own processes run up to `now` (completes a settled make).
    pub fn advance(&mut self, now: Instant) {
        let now = now.max(self.last_now);
        self.last_now = now;
        if let Arm::Make { t0, ev, .. } = &self.arm {
            if now >= self.settle.get(*t0, ev.settle_s) {
                self.finish_make(now, false);
            }
        }
    }

    /// Completes the make in progress at `now` (settled, or `interrupted` by a new lift): its truth,
    /// the surface it leaves and a possible weld on exposed copper.
    pub(super) fn finish_make(&mut self, now: Instant, interrupted: bool) {
        self.revision = fresh_revision();
        let arm = core::mem::replace(&mut self.arm, Arm::Resting);
        let Arm::Make {
            release,
            t0,
            op,
            ev,
        } = arm
        else {
            self.arm = arm;
            return;
        };
        let truth = self.make_truth(now, interrupted, release, t0, op, &ev);
        let circuit = ev.input.circuit;
        self.surface = ev.surface_after.clone();
        self.refresh_resistance();
        let load_a = (circuit.kind == CircuitKind::Load).then(|| circuit.nominal_current_a());
        self.stick_on_copper(interrupted, load_a.unwrap_or(0.0));
        self.truth = Some(truth);
        self.last_make = Some((t0, ev));
    }

    /// The truth of make `op`, released at `release` and first touching at `t0`, as far as it got by
    /// `now`.
    fn make_truth(
        &self,
        now: Instant,
        interrupted: bool,
        release: Instant,
        t0: Instant,
        op: u64,
        ev: &MakeEvent,
    ) -> OperationTruth {
        let cp = self.config.params.contact(self.config.contacts);
        let cut = if interrupted {
            rel_s(now, t0)
        } else {
            f64::INFINITY
        };
        let BounceTally {
            intervals,
            energy,
            extinctions,
            peak,
        } = BounceTally::of(ev, cut);
        let total: f64 = intervals.iter().map(|i| i.close_ms - i.open_ms).sum();
        let first = intervals.first().map_or(0.0, |i| i.close_ms - i.open_ms);
        let first_impact_ms = intervals
            .first()
            .map_or(ev.train.final_close_s * 1e3, |i| i.open_ms);
        let circuit = ev.input.circuit;
        OperationTruth {
            op,
            circuit: circuit.kind,
            supply: (circuit.kind == CircuitKind::Load).then_some(self.config.supply.kind),
            current_a: circuit.nominal_current_a(),
            stop_mm: self.config.stop_mm,
            force_n: ev.input.force_n,
            release,
            impact: t0,
            fall_ms: ev.fall_s * 1e3,
            impact_velocity_m_s: ev.impact_velocity_m_s,
            bounces: intervals.len(),
            intervals,
            first_impact_ms,
            true_first_bounce_ms: first,
            first_bounce_height_mm: ev
                .train
                .bounces
                .first()
                .filter(|b| b.open_s < cut)
                .map_or(0.0, |b| b.separation_velocity_m_s * b.duration_s() * 0.25e3),
            true_total_bounce_ms: total,
            true_subsequent_bounce_ms: total - first,
            duration_ms: ev.train.final_close_s.min(cut) * 1e3,
            true_arc_energy_j: energy,
            prestrike_energy_j: ev.prestrike.map_or(0.0, |s| s.energy_j),
            prestrike_us: ev.prestrike.map_or(0.0, |s| -s.start_s * 1e6),
            arc_extinctions: extinctions,
            min_arc_voltage_v: peak.map(|_| cp.arc.min_arc_voltage_v),
            peak_arc_voltage_v: peak,
            settled_resistance_ohm: ev.resistance_ohm,
            settled: after(t0, ev.settle_s).min(now),
            roughness: ev.input.surface.roughness,
            hardening: ev.input.surface.hardening,
            interrupted,
            relay_switched_under_load: self.relay_violations,
        }
    }

    /// The random numbers of one make, drawn at its release.
    fn draws(&mut self) -> EventDraws {
        let mut restitution = [0.0; 24];
        for r in restitution.iter_mut() {
            *r = self.rng.sample(StandardNormal);
        }
        let support_frequency = self.rng.sample(StandardNormal);
        EventDraws {
            bounce: BounceDraws {
                restitution,
                support_frequency,
            },
            prestrike_occurs: self.rng.random::<f64>(),
            prestrike_length: self.rng.random::<f64>(),
        }
    }

    /// Apply the controller's outputs at `now`.
    pub fn set_outputs(&mut self, now: Instant, out: RigOutputs) {
        self.revision = fresh_revision();
        self.advance(now);
        let now = self.last_now;
        let old = self.outputs;
        if old.load && (old.changeover != out.changeover || old.probe != out.probe) {
            self.relay_violations += 1;
        }
        // Joule heating of the closed contacts while a circuit was live.
        let prev = self.current_circuit();
        if prev.is_live() && self.contact_closed(now) {
            let since = self.circuits.back().map_or(now, |c| c.0);
            let dt = rel_s(now, since).max(0.0);
            let i = prev.nominal_current_a();
            // (a borrow of the parameters beside the surface, not a copy of them)
            let r_closed = self.contact_resistance_ohm();
            let cp = self.config.params.contact(self.config.contacts);
            self.surface.cool_to(cp, secs(now));
            let r_heat = cp.surface.joule_heating_ohm + r_closed;
            self.surface.add_heat(cp, i * i * r_heat * dt);
        }
        self.outputs = out;
        let new_circuit = self.circuit_for(out.circuit_kind());
        if new_circuit != prev {
            if self.circuits.len() >= CIRCUIT_HISTORY {
                self.circuits.pop_front();
            }
            self.circuits.push_back((now, new_circuit));
            self.on_circuit_change(now, new_circuit);
            if out.circuit_kind() == CircuitKind::Resistance {
                self.last_probe = Some(ProbeTruth {
                    at: now,
                    resistance_ohm: self.contact_resistance_ohm(),
                    closed: self.contact_closed(now),
                });
            }
        }
        if out.solenoid && !old.solenoid {
            self.on_solenoid_on(now);
        } else if !out.solenoid && old.solenoid {
            self.on_solenoid_off(now);
        }
    }

    /// A new circuit at `now`: a make still falling is computed again with it, one under way goes on
    /// with it from `now`.
    fn on_circuit_change(&mut self, now: Instant, c: CircuitModel) {
        let params = &self.config.params;
        if let Arm::Make { t0, ev, .. } = &mut self.arm {
            if now < *t0 {
                let mut input = ev.input.clone();
                input.circuit = c;
                **ev = MakeEvent::compute(params, &input, &ev.draws);
            } else {
                ev.change_circuit(params, rel_s(now, *t0), c);
            }
        }
    }

    /// The solenoid energised at `now`: a make in progress ends interrupted, and the arm lifts (or
    /// stays held by a weld).
    fn on_solenoid_on(&mut self, now: Instant) {
        if self.solenoid_failed {
            return;
        }
        if matches!(self.arm, Arm::Make { .. }) {
            self.finish_make(now, true);
        }
        if let Arm::Lifted { .. } = self.arm {
            return;
        }
        let a = &self.config.params.arm;
        if self.weld {
            self.arm = Arm::Lifted {
                on_at: now,
                open_at: Instant::MAX,
                stop_at: Instant::MAX,
            };
            return;
        }
        let open_at = after(now, a.lift_open_delay_s);
        let gap = self.config.stop_mm * 1e-3 * a.gap_factor;
        let stop_at = after(open_at, gap / a.lift_speed_m_s.max(1e-6));
        self.arm = Arm::Lifted {
            on_at: now,
            open_at,
            stop_at,
        };
    }

    /// The solenoid released at `now`: the arm falls from the height it reached and the whole make
    /// is computed.
    fn on_solenoid_off(&mut self, now: Instant) {
        let Arm::Lifted {
            open_at, stop_at, ..
        } = self.arm
        else {
            return;
        };
        if now < open_at {
            // The contact never parted: the arm just stays down.
            self.arm = Arm::Resting;
            return;
        }
        let a = self.config.params.arm.clone();
        let full = self.config.stop_mm * 1e-3 * a.gap_factor;
        let gap = if now >= stop_at {
            full
        } else {
            (rel_s(now, open_at) * a.lift_speed_m_s).clamp(0.0, full)
        };
        let draws = self.draws();
        let jitter = self.rng.sample::<f64, _>(StandardNormal) * a.release_jitter_s;
        let fall_start = after(now, (a.release_delay_s + jitter).max(0.0));
        self.ops += 1;
        let input = EventInput {
            kind: self.config.contacts,
            gap_m: gap,
            force_n: self.config.force_n,
            fall_start_s: secs(fall_start),
            circuit: self.current_circuit(),
            surface: self.surface.clone(),
        };
        let ev = MakeEvent::compute(&self.config.params, &input, &draws);
        let t0 = after(fall_start, ev.fall_s);
        self.arm = Arm::Make {
            release: now,
            t0,
            op: self.ops,
            ev: Box::new(ev),
        };
    }

    /// A completed make at load current `current_a` on exposed copper may weld the contacts
    /// ([`crate::wear::weld_probability`]); the draw is made only when copper shows, so the
    /// random streams of unworn contacts are untouched.
    fn stick_on_copper(&mut self, interrupted: bool, current_a: f64) {
        let cp = self.config.params.contact(self.config.contacts);
        let p = crate::wear::weld_probability(&cp.wear, self.surface.copper_exposed, current_a);
        if interrupted || p <= 0.0 {
            return;
        }
        if self.rng.random::<f64>() < p {
            self.weld = true;
        }
    }
}

/// What the bounces of a make did before `cut` (s since first touch, infinite for a make that
/// settled): their open intervals, the arc energy with the pre-strike's, the arcs put out by a
/// current zero and the highest arc voltage.
struct BounceTally {
    intervals: Vec<TrueInterval>,
    energy: f64,
    extinctions: u32,
    peak: Option<f64>,
}

impl BounceTally {
    /// Tallies the bounces of `ev` that opened before `cut`.
    fn of(ev: &MakeEvent, cut: f64) -> BounceTally {
        let mut intervals = Vec::with_capacity(ev.train.bounces.len());
        let mut energy = ev.prestrike.map_or(0.0, |s| s.energy_j);
        let mut extinctions = 0;
        let mut peak: Option<f64> = None;
        for (b, a) in ev.train.bounces.iter().zip(ev.arcs.iter()) {
            if b.open_s >= cut {
                break;
            }
            intervals.push(TrueInterval {
                open_ms: b.open_s * 1e3,
                close_ms: b.close_s.min(cut) * 1e3,
            });
            if a.ignited {
                energy += a.energy_j;
                if a.extinguished {
                    extinctions += 1;
                }
                peak = Some(peak.map_or(a.peak_voltage_v, |p: f64| p.max(a.peak_voltage_v)));
            }
        }
        BounceTally {
            intervals,
            energy,
            extinctions,
            peak,
        }
    }
}
