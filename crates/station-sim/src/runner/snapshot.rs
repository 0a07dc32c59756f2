//! A checkpoint of a whole [`Simulation`] at an operation boundary, and the simulation rebuilt
//! from it.
//!
//! [`Simulation::snapshot`] is `Some` only at a [`Polled::Boundary`]-like moment: the firmware
//! between operations with every record handed out, the bus, the recorder and its driver idle.
//! The [`SimSnapshot`] then holds everything that decides what the simulation does next: the
//! firmware's position, session and last stores (`station_core::position`), the rig with its
//! surface and random stream, the virtual clock, the board's port, the bus and the recorder's
//! state (its loaded panel settings among it), the output guard, which faults have struck and the
//! fault injectors' state (stuck relays, transfers still to fail, a silenced recorder), and the
//! runner's own counters and unmatched truths. [`Simulation::restore`] builds the simulation of the
//! same [`SimSpec`] and puts it into that state: from there it hands out exactly the events
//! the original would have.
//!
//! ```
//! use station_sim::runner::{Polled, SimSpec, Simulation};
//! use station_core::config::Exp1Config;
//! use station_core::spec::{CampaignSpec, Experiment, Stops, Supply};
//! use station_time::Duration;
//! let campaign = CampaignSpec {
//!     experiment: Experiment::Exp1(Exp1Config {
//!         cycles: 2, mechanical_per_cycle: 1, electrical_per_cycle: 1, additional_ops: 0,
//!         load_on: Duration::from_millis(130), cooldown: Duration::from_secs(1),
//!     }),
//!     stops: Stops::one(0.75), force_n: 2.7, supply: Supply::dc(120.0, 12.0), seed: 3,
//!     limits: Default::default(),
//! };
//! let spec = SimSpec::new("doc", campaign, hal_sim::ContactKind::Rivet);
//! let mut sim = Simulation::new(spec.clone()).unwrap();
//! let snap = loop {
//!     if let Some(Polled::Boundary) = sim.poll_event() {
//!         break sim.snapshot().unwrap();
//!     }
//! };
//! let mut resumed = Simulation::restore(spec, &snap).unwrap();
//! let rest = |s: &mut Simulation| std::iter::from_fn(|| s.next_event()).collect::<Vec<_>>();
//! assert_eq!(rest(&mut sim), rest(&mut resumed));
//! ```
//!
//! # Contract
//! - Restoring a snapshot into the simulation of the same spec continues it event for event, bit
//!   for bit (tested at every boundary of both experiments, `tests/snapshot.rs`).
//! - [`Simulation::restore`] refuses ([`RestoreError`]) a snapshot the spec's firmware does not
//!   accept (another campaign) or whose parts do not fit (fault plan, recorder stores).
//! - The board's event log is not part of a snapshot.

use std::fmt;

use dl1080_sim::DeviceState;
use gpib::sim::{BusState, BusStats};
use gpib::Address;
use serde::{Deserialize, Serialize};
use station_core::capture::SAMPLES;
use station_core::dl1080::DriverState;
use station_core::position::{CampaignPosition, Session};
use station_core::safety::SavedOutputs;
use station_time::{Duration, Instant};

use super::{SimRecorder, Simulation, RECORDER_ADDRESS};
use crate::driver::Driver;
use hal_sim::pins::BoardState;
use hal_sim::rig::RigOutputs;
use hal_sim::rig::{OperationTruth, Rig};

/// The firmware's part of a snapshot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FirmwareSnapshot {
    /// Where the campaign is.
    pub position: CampaignPosition,
    /// The rest of the machine's state between operations.
    pub session: Session,
    /// The last raw stores (channel 1, channel 2).
    pub stores: [Vec<u8>; 2],
}

/// The simulated bus's own state (`gpib::sim::BusState`, serde).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BusSnapshot {
    /// The latest time the bus has seen.
    pub now: Instant,
    /// Transfers still to fail (the station's [`crate::faults::BusFaults`]).
    pub fail_next: u32,
    /// REN asserted.
    pub remote: bool,
    /// Operations, data bytes, command bytes, errors.
    pub counts: [u64; 4],
    /// Bus time charged.
    pub busy: Duration,
}

/// The board's port and which relays are stuck (`hal_sim::pins::BoardState` and the station's
/// [`crate::faults::StuckRelays`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BoardSnapshot {
    /// The levels at the port.
    pub out: RigOutputs,
    /// Lines stuck (solenoid, load, change-over, probe).
    pub stuck: [bool; 4],
    /// Pin writes still to fail.
    pub fail_writes: u32,
    /// Relay changes under load.
    pub under_load: u64,
    /// Pin writes.
    pub writes: u64,
}

/// The runner's own counters and queues.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunnerSnapshot {
    /// Truths not yet paired with a record.
    pub truths: Vec<OperationTruth>,
    /// The stop setting in force, mm.
    pub stop_mm: f64,
    /// Loop steps.
    pub steps: u64,
    /// Steps at the same instant in a row.
    pub same_instant: u32,
    /// Frames the decoder refused.
    pub decode_errors: u64,
    /// Polls after a fault with an output energised.
    pub unsafe_after_fault: u64,
    /// The last operation count reported as a boundary.
    pub boundary_ops: Option<u64>,
    /// Which faults have struck.
    pub struck: Vec<bool>,
    /// The recorder is silenced ([`crate::faults::Silence`]).
    pub recorder_silent: bool,
}

/// A whole simulation between operations (see the module docs).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SimSnapshot {
    /// The firmware.
    pub firmware: FirmwareSnapshot,
    /// The rig, its surface and random stream.
    pub rig: Rig,
    /// Virtual time.
    pub now: Instant,
    /// The board's port and stuck relays.
    pub board: BoardSnapshot,
    /// The output guard.
    pub outputs: SavedOutputs,
    /// The bus.
    pub bus: BusSnapshot,
    /// The recorder.
    pub recorder: DeviceState,
    /// The recorder driver.
    pub driver: DriverState,
    /// The runner.
    pub runner: RunnerSnapshot,
}

/// Why a snapshot cannot be restored.
#[derive(Debug)]
pub enum RestoreError {
    /// The campaign itself cannot be set up.
    Setup(super::SetupError),
    /// The firmware refused the position or session.
    Firmware(station_core::config::ConfigError),
    /// A part does not fit this campaign's simulation.
    Part(&'static str),
}

impl fmt::Display for RestoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RestoreError::Setup(e) => write!(f, "{e}"),
            RestoreError::Firmware(e) => write!(f, "the firmware refuses the checkpoint: {e}"),
            RestoreError::Part(what) => write!(f, "the checkpoint does not fit: {what}"),
        }
    }
}

impl std::error::Error for RestoreError {}

fn board_snapshot(b: BoardState, stuck: [bool; 4]) -> BoardSnapshot {
    BoardSnapshot {
        out: b.out,
        stuck,
        fail_writes: b.fail_writes,
        under_load: b.under_load,
        writes: b.writes,
    }
}

fn stores_of(s: &[[u8; SAMPLES]; 2]) -> [Vec<u8>; 2] {
    [s[0].to_vec(), s[1].to_vec()]
}

fn stores_from(s: &[Vec<u8>; 2]) -> Result<[[u8; SAMPLES]; 2], RestoreError> {
    let one = |v: &Vec<u8>| <[u8; SAMPLES]>::try_from(&v[..]).map_err(|_| "firmware stores");
    Ok([
        one(&s[0]).map_err(RestoreError::Part)?,
        one(&s[1]).map_err(RestoreError::Part)?,
    ])
}

impl Simulation {
    /// The whole simulation, when it is between operations with every event handed out and the
    /// bus and recorder idle; `None` otherwise, and always for a firmware on a board (its state
    /// is there).
    pub fn snapshot(&self) -> Option<SimSnapshot> {
        if !self.staged.is_empty() || self.finished.is_some() {
            return None;
        }
        let fw = self.fw.local()?;
        let (position, session) = (fw.checkpoint()?, fw.session()?);
        let bus = self.bus.borrow().idle_state()?;
        if !self.io.recorder.controller().is_idle() {
            return None;
        }
        let recorder = self.recorder_device(|d| d.device_state())??;
        Some(SimSnapshot {
            firmware: FirmwareSnapshot {
                position,
                session,
                stores: stores_of(self.fw.stores()?),
            },
            rig: self.rig.0.borrow().clone(),
            now: self.clock.now(),
            board: board_snapshot(self.board.state(), self.relays.stuck()),
            outputs: self.io.outputs.saved(),
            bus: BusSnapshot {
                now: bus.now,
                fail_next: self.bus_faults.remaining(),
                remote: bus.remote,
                counts: [
                    bus.stats.operations,
                    bus.stats.data_bytes,
                    bus.stats.command_bytes,
                    bus.stats.errors,
                ],
                busy: bus.stats.busy,
            },
            recorder,
            driver: self.io.recorder.idle_state()?,
            runner: RunnerSnapshot {
                truths: self.truths.iter().cloned().collect(),
                stop_mm: self.stop_mm,
                steps: self.steps,
                same_instant: self.same_instant,
                decode_errors: self.decode_errors,
                unsafe_after_fault: self.unsafe_after_fault,
                boundary_ops: self.boundary_ops,
                struck: self.plan.struck(),
                recorder_silent: self.silence.is_silent(),
            },
        })
    }

    /// The simulation of `spec` in the state of `snap` (a [`Simulation::snapshot`] of a
    /// simulation of the same spec).
    pub fn restore(spec: super::SimSpec, snap: &SimSnapshot) -> Result<Self, RestoreError> {
        let mut sim = Simulation::new(spec).map_err(RestoreError::Setup)?;
        let f = &snap.firmware;
        let stores = stores_from(&f.stores)?;
        let refused = RestoreError::Firmware;
        match &mut sim.fw {
            Driver::Local(fw) => fw
                .resume_session(&f.position, &f.session, &stores)
                .map_err(refused)?,
            Driver::Remote(_) => return Err(RestoreError::Part("firmware on a board")),
        }
        sim.io
            .outputs
            .restore(&snap.outputs)
            .map_err(|_| RestoreError::Part("outputs"))?;
        *sim.rig.0.borrow_mut() = snap.rig.clone();
        let board = &snap.board;
        sim.board.restore_state(&BoardState {
            out: board.out,
            fail_writes: board.fail_writes,
            under_load: board.under_load,
            writes: board.writes,
        });
        sim.relays.restore(&board.stuck);
        sim.clock.advance_to(snap.now);
        let b = &snap.bus;
        sim.bus.borrow_mut().restore_idle_state(BusState {
            now: b.now,
            remote: b.remote,
            stats: BusStats {
                operations: b.counts[0],
                data_bytes: b.counts[1],
                command_bytes: b.counts[2],
                busy: b.busy,
                errors: b.counts[3],
            },
        });
        sim.bus_faults.fail_next_transfers(b.fail_next);
        sim.silence.set(snap.runner.recorder_silent);
        sim.recorder_device(|d| d.restore_state(snap.recorder.clone()))
            .ok_or(RestoreError::Part("recorder"))?
            .map_err(RestoreError::Part)?;
        sim.io.recorder.restore_idle_state(&snap.driver);
        let r = &snap.runner;
        sim.plan
            .restore_struck(&r.struck)
            .map_err(RestoreError::Part)?;
        sim.truths = r.truths.iter().cloned().collect();
        (sim.stop_mm, sim.steps, sim.same_instant) = (r.stop_mm, r.steps, r.same_instant);
        (sim.decode_errors, sim.unsafe_after_fault) = (r.decode_errors, r.unsafe_after_fault);
        sim.boundary_ops = r.boundary_ops;
        Ok(sim)
    }

    /// Runs `f` on the simulated DL1080 (`None` if it is not on the bus).
    fn recorder_device<T>(
        &self,
        f: impl FnOnce(&mut dl1080_sim::SimDl1080<hal_sim::SharedRig>) -> T,
    ) -> Option<T> {
        let address = Address::new(RECORDER_ADDRESS)?;
        let mut bus = self.bus.borrow_mut();
        bus.device_mut::<SimRecorder>(address)
            .map(|d| f(d.inner_mut()))
    }
}
