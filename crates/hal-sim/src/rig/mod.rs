//! The rig facade: what the simulated pins move and what the simulated DL1080 samples.
//!
//! [`Rig`] ties the model together. The firmware's outputs arrive through [`Rig::set_outputs`] with
//! the virtual time; the rig answers the contact-status input ([`Rig::contact_closed`]), the load cell
//! ([`Rig::static_force_reading`]), the two recorder inputs ([`Rig::inputs_at`], and the
//! `dl1080_sim::AnalogSource` impls), and keeps the true per-operation values apart
//! ([`Rig::take_truth`]).
//!
//! Sequence of one operation (appendix 4): solenoid on -> after `lift_open_delay` the contact parts,
//! the arm rises to the stop -> load relays on -> solenoid off -> after the release delay the arm
//! falls; the whole make event (fall, impact, bounce train, arcs, settled resistance) is computed at
//! that moment with the circuit then energised, and recomputed if the circuit changes before the
//! impact -> bounce edges -> settled -> load off.
//!
//! The rig's parts, one submodule each: `sequence` (the outputs arriving, lift, release, the make
//! and its completion with its truth), `sample` (the recorder's view of the rig at one instant and
//! the `dl1080_sim::AnalogSource` impls) and `block` (blocks of samples in passes over arrays).
//! The rig I/O unit that puts the rig's port on the GP-IB bus is an instrument of its own,
//! [`crate::rig_io`].
//!
//! ```
//! use hal_sim::{Rig, RigConfig, RigOutputs};
//! use station_time::{Duration, Instant};
//! let mut rig = Rig::new(RigConfig::default(), 1);
//! let t = Instant::ZERO;
//! rig.set_outputs(t, RigOutputs { solenoid: true, ..RigOutputs::default() });
//! let t = t + Duration::from_millis(50);
//! assert!(!rig.contact_closed(t));
//! rig.set_outputs(t, RigOutputs { solenoid: false, load: true, changeover: false, probe: false });
//! let mut now = t;
//! while let Some(next) = rig.next_event(now) { now = next; rig.advance(now); }
//! assert!(rig.contact_closed(now));
//! let truth = rig.take_truth().expect("a completed make");
//! assert!(truth.impact_velocity_m_s > 0.1 && truth.true_first_bounce_ms > 0.5);
//! ```
//!
//! # Contract
//! - Deterministic: the same config, seed and call sequence give bit-identical results; the whole
//!   state (including the RNG) is serde-serialisable for checkpoints.
//! - Calls must come in non-decreasing `now`; a call with an earlier time is treated as `now` = the
//!   latest time seen. Sampling (`inputs_at`) may look back in time within the current operation.
//! - A make is "completed" (its truth available) once the rig has been advanced past its settle
//!   instant, by [`Rig::advance`] or any method that takes `&mut self` and `now`; a make interrupted
//!   by lifting the arm again is completed at that moment with `interrupted = true`.
//! - `inputs_at` and `quiet_until_at` are O(log n) and do not allocate.

use std::collections::VecDeque;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use station_time::{Duration, Instant};

use crate::circuit::{CircuitKind, CircuitModel, SupplyConfig};
use crate::event::{ContactState, MakeEvent};
use crate::measurement::{gauss_hash, mix64};
use crate::params::{ContactKind, ModelParams};
use crate::resistance;
use crate::surface::SurfaceState;

/// Configuration of the simulated rig.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RigConfig {
    /// Mounted contact pair.
    pub contacts: ContactKind,
    /// Micrometer stop setting h, mm (actual gap 1.204 h).
    pub stop_mm: f64,
    /// Static contact force F set by the spring, N.
    pub force_n: f64,
    /// The load ("electrical") supply.
    pub supply: SupplyConfig,
    /// Model parameters (default: calibrated).
    pub params: ModelParams,
}

impl RigConfig {
    /// The rig as `campaign` starts: `contacts` mounted, the model `params`, set to the
    /// campaign's first stop setting, its force and its supply.
    pub fn for_campaign<const N: usize>(
        contacts: ContactKind,
        campaign: &station_core::spec::CampaignSpec<N>,
        params: ModelParams,
    ) -> Self {
        RigConfig {
            contacts,
            stop_mm: campaign.stops.first(),
            force_n: campaign.force_n,
            supply: campaign.supply,
            params,
        }
    }
}

impl Default for RigConfig {
    /// Rivets, h = 0.75 mm, F = 2.7 N, 120 V 12 A d.c. (Table 5.3's settings).
    fn default() -> Self {
        RigConfig {
            contacts: ContactKind::Rivet,
            stop_mm: 0.75,
            force_n: 2.7,
            supply: SupplyConfig::default(),
            params: ModelParams::default(),
        }
    }
}

/// The controller's output port as the rig sees it (high = energised).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct RigOutputs {
    /// Solenoid: arm lifted to the stop.
    pub solenoid: bool,
    /// Load power relays.
    pub load: bool,
    /// Supply change-over relay: false = signal circuit, true = load circuit.
    pub changeover: bool,
    /// Probe relay: resistance circuit, four-wire volt drop on input 1.
    pub probe: bool,
}

impl RigOutputs {
    /// The circuit these outputs select (docs/architecture.md, circuit-selection table).
    pub fn circuit_kind(&self) -> CircuitKind {
        match (self.load, self.probe, self.changeover) {
            (false, _, _) => CircuitKind::None,
            (true, true, _) => CircuitKind::Resistance,
            (true, false, true) => CircuitKind::Load,
            (true, false, false) => CircuitKind::Signal,
        }
    }
}

pub use crate::truth::{OperationTruth, ProbeTruth, TrueInterval};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
enum Arm {
    /// Resting on the fixed contact at force F.
    Resting,
    /// Solenoid on: the contact parts at `open_at`, the arm reaches the stop at `stop_at`.
    Lifted {
        on_at: Instant,
        open_at: Instant,
        stop_at: Instant,
    },
    /// Released: the make event.
    Make {
        release: Instant,
        t0: Instant,
        op: u64,
        ev: Box<MakeEvent>,
    },
}

/// The simulated rig (see the module docs).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Rig {
    config: RigConfig,
    seed: u64,
    rng: ChaCha8Rng,
    noise_key: u64,
    outputs: RigOutputs,
    arm: Arm,
    surface: SurfaceState,
    circuits: VecDeque<(Instant, CircuitModel)>,
    truth: Option<OperationTruth>,
    last_make: Option<(Instant, Box<MakeEvent>)>,
    r_closed: f64,
    relay_violations: u64,
    ops: u64,
    weld: bool,
    solenoid_failed: bool,
    last_now: Instant,
    /// What the last resistance pulse met.
    #[serde(default)]
    last_probe: Option<ProbeTruth>,
    /// Changes whenever the inputs the recorder would see may change (see [`Rig::revision`]).
    #[serde(skip, default = "fresh_revision")]
    revision: u64,
    /// Working arrays of block sampling (not state: a clone or a restored rig gets its own).
    #[serde(skip)]
    scratch: block::Scratch,
    /// The settle instant of the make in progress, for [`Rig::advance`] (not state: a memo).
    #[serde(skip)]
    settle: SettleMemo,
}

/// A memo of `after(t0, settle_s)` (the instant a make settles, which [`Rig::advance`] asks at
/// every call) with the arguments it was worked out from, `(t0, settle_s bits, instant)`: worked
/// out again when they differ, so never stale (the default, zero for `(0, 0.0)`, is right too).
#[derive(Clone, Copy, Debug, Default)]
struct SettleMemo(Instant, u64, Instant);

impl SettleMemo {
    #[inline]
    fn get(&mut self, t0: Instant, settle_s: f64) -> Instant {
        if self.0 != t0 || self.1 != settle_s.to_bits() {
            *self = SettleMemo(t0, settle_s.to_bits(), after(t0, settle_s));
        }
        self.2
    }
}

/// A revision number no rig has had yet in this process.
fn fresh_revision() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

const NOISE_PRE: Duration = Duration::from_micros(50);
const CIRCUIT_HISTORY: usize = 16;

#[inline]
fn secs(t: Instant) -> f64 {
    t.as_nanos() as f64 * 1e-9
}

#[inline]
fn rel_s(t: Instant, t0: Instant) -> f64 {
    // signed difference without i128 (its conversion to f64 is a slow library call)
    let (a, b) = (t.as_nanos(), t0.as_nanos());
    if a >= b {
        (a - b) as f64 * 1e-9
    } else {
        -((b - a) as f64) * 1e-9
    }
}

#[inline]
fn after(t: Instant, s: f64) -> Instant {
    if s >= 0.0 {
        t + Duration::from_secs_f64(s)
    } else {
        t.saturating_sub(Duration::from_secs_f64(-s))
    }
}

impl Rig {
    /// A rig with new contacts resting closed at force F, all outputs off, at time zero.
    pub fn new(config: RigConfig, seed: u64) -> Rig {
        let surface = SurfaceState::new(config.params.contact(config.contacts));
        let mut circuits = VecDeque::with_capacity(CIRCUIT_HISTORY);
        circuits.push_back((Instant::ZERO, CircuitModel::NONE));
        let mut rig = Rig {
            config,
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
            noise_key: mix64(seed ^ 0x5EED_0F4A_1100),
            outputs: RigOutputs::default(),
            arm: Arm::Resting,
            surface,
            circuits,
            truth: None,
            last_make: None,
            r_closed: 0.0,
            relay_violations: 0,
            ops: 0,
            weld: false,
            solenoid_failed: false,
            last_now: Instant::ZERO,
            last_probe: None,
            revision: fresh_revision(),
            scratch: block::Scratch::default(),
            settle: SettleMemo::default(),
        };
        rig.refresh_resistance();
        rig
    }

    /// The configuration.
    pub fn config(&self) -> &RigConfig {
        &self.config
    }

    /// The seed the rig was built with.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The current outputs.
    pub fn outputs(&self) -> RigOutputs {
        self.outputs
    }

    /// The surface state of the mounted contacts (as of the last completed make).
    pub fn surface(&self) -> &SurfaceState {
        &self.surface
    }

    /// Makes so far.
    pub fn operations(&self) -> u64 {
        self.ops
    }

    /// Times the change-over or probe relay moved while the load was on (interlock violations).
    pub fn relay_switched_under_load(&self) -> u64 {
        self.relay_violations
    }

    /// True closed-contact resistance at the present force and surface, ohm.
    pub fn contact_resistance_ohm(&self) -> f64 {
        self.r_closed
    }

    fn refresh_resistance(&mut self) {
        let cp = self.config.params.contact(self.config.contacts);
        self.r_closed = resistance::contact_resistance(
            &cp.resistance,
            self.config.force_n,
            self.surface.blocked_fraction(),
        );
    }

    /// Change the stop setting (takes effect at the next release).
    pub fn set_stop_mm(&mut self, h: f64) {
        self.revision = fresh_revision();
        self.config.stop_mm = h.max(0.0);
    }

    /// Change the spring force (static force and fall drive).
    pub fn set_force_n(&mut self, f: f64) {
        self.revision = fresh_revision();
        self.config.force_n = f.max(0.0);
        self.refresh_resistance();
    }

    /// Change the load supply (takes effect at the next circuit change).
    pub fn set_supply(&mut self, s: SupplyConfig) {
        self.revision = fresh_revision();
        self.config.supply = s;
    }

    /// Re-seat the contacts (force to zero and back): they land partly on filmed, eroded ground,
    /// which raises the resistance (fig 5.25).
    pub fn reseat(&mut self) {
        self.revision = fresh_revision();
        let cp = self.config.params.contact(self.config.contacts);
        self.surface.film = resistance::reseat_film(&cp.resistance, self.surface.film);
        self.refresh_resistance();
    }

    /// Fault: the contacts are welded and do not part when the arm is lifted.
    pub fn inject_weld(&mut self, on: bool) {
        self.revision = fresh_revision();
        self.weld = on;
    }

    /// True once the contacts are welded (injected, or stuck on worn-through copper,
    /// [`crate::wear`]): the next lift does not part them.
    pub fn welded(&self) -> bool {
        self.weld
    }

    /// Fault: the solenoid does not lift the arm.
    pub fn inject_solenoid_failure(&mut self, on: bool) {
        self.revision = fresh_revision();
        self.solenoid_failed = on;
    }

    /// What the last resistance pulse met (the truth of the last resistance measurement).
    pub fn last_probe(&self) -> Option<ProbeTruth> {
        self.last_probe
    }

    /// Truth of the last completed make (taken once).
    pub fn take_truth(&mut self) -> Option<OperationTruth> {
        self.truth.take()
    }

    fn circuit_for(&self, kind: CircuitKind) -> CircuitModel {
        let p = &self.config.params.circuit;
        match kind {
            CircuitKind::None => CircuitModel::NONE,
            CircuitKind::Signal => CircuitModel::signal(p),
            CircuitKind::Load => CircuitModel::load(&self.config.supply, p),
            CircuitKind::Resistance => CircuitModel::resistance(p),
        }
    }

    fn current_circuit(&self) -> CircuitModel {
        self.circuits.back().map_or(CircuitModel::NONE, |c| c.1)
    }

    /// The circuit in force at time `t` (from the recent history).
    fn circuit_at(&self, t: Instant) -> CircuitModel {
        for (since, c) in self.circuits.iter().rev() {
            if *since <= t {
                return *c;
            }
        }
        self.circuits.front().map_or(CircuitModel::NONE, |c| c.1)
    }

    /// A number that changes whenever the recorder's inputs at times not yet sampled may change
    /// (an output, a setting, an injected fault, a make completing), and is new to the process
    /// each time: equal revisions mean the same inputs, so the recorder may keep what it worked
    /// out from them.
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Contact-status input: true while the contacts touch.
    pub fn contact_closed(&self, now: Instant) -> bool {
        match &self.arm {
            Arm::Resting => true,
            Arm::Lifted { open_at, .. } => now < *open_at,
            Arm::Make { t0, ev, .. } => {
                now >= *t0
                    && matches!(
                        ev.contact_at(&self.config.params, rel_s(now, *t0)),
                        ContactState::Closed
                    )
            }
        }
    }

    /// The next instant after `now` at which the rig changes by itself (contact parts on lift, arm at
    /// the stop, first touch, each bounce edge, settled), or `None` when nothing is scheduled.
    pub fn next_event(&self, now: Instant) -> Option<Instant> {
        match &self.arm {
            Arm::Resting => None,
            Arm::Lifted {
                open_at, stop_at, ..
            } => [*open_at, *stop_at]
                .into_iter()
                .find(|t| *t > now && *t != Instant::MAX),
            Arm::Make { t0, ev, .. } => {
                let rel = rel_s(now, *t0);
                let mut t = ev.next_edge_after(rel).map(|s| after(*t0, s))?;
                if t <= now {
                    // Rounding to whole nanoseconds: step past `now`.
                    let next = ev.next_edge_after(rel + 1e-9).map(|s| after(*t0, s))?;
                    t = next.max(now + Duration::from_nanos(1));
                }
                Some(t)
            }
        }
    }

    /// Load-cell reading: the static force while the arm rests on the fixed contact (also when the
    /// solenoid fails to lift it), nothing while it is lifted, tension (force less the solenoid's
    /// pull) while the solenoid pulls against welded contacts; with noise.
    pub fn static_force_reading(&self, now: Instant) -> f64 {
        let noise = self.config.params.arm.load_cell_noise_n
            * gauss_hash(self.noise_key ^ 0xF0, now.as_nanos());
        let arm = &self.config.params.arm;
        let resting = match &self.arm {
            Arm::Resting => true,
            // Welded: once the coil pulls, the weld holds the arm against the solenoid.
            Arm::Lifted { on_at, open_at, .. } if *open_at == Instant::MAX => {
                if now >= after(*on_at, arm.lift_open_delay_s) {
                    return self.config.force_n - arm.solenoid_pull_n + noise;
                }
                true
            }
            Arm::Lifted { open_at, .. } => now < *open_at,
            Arm::Make { t0, ev, .. } => now >= after(*t0, ev.settle_s),
        };
        if resting {
            self.config.force_n + noise
        } else {
            noise
        }
    }

    /// What the contacts were doing at `t`: the current make, or the last one when `t` falls inside
    /// it (the recorder may sample a settled make after the rig has moved on).
    fn view_at(&self, t: Instant) -> View<'_> {
        let past = || match &self.last_make {
            Some((t0, ev)) if t <= after(*t0, ev.settle_s) => Some(View::Event(*t0, ev)),
            _ => None,
        };
        match &self.arm {
            Arm::Make { t0, ev, .. } => View::Event(*t0, ev),
            Arm::Lifted { on_at, open_at, .. } => {
                if t < *on_at {
                    if let Some(v) = past() {
                        return v;
                    }
                }
                if t < *open_at {
                    View::Closed
                } else {
                    View::Open
                }
            }
            Arm::Resting => past().unwrap_or(View::Closed),
        }
    }
}

mod block;
mod sample;
mod sequence;
pub use sample::SharedRig;

enum View<'a> {
    Closed,
    Open,
    Event(Instant, &'a MakeEvent),
}
