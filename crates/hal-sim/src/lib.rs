//! The simulated rig of the contact test station: the calibrated physical model of McBride's (1986)
//! test apparatus, and its HAL side: the sim pins, clock, load cell, rig I/O unit and NOR
//! flash. The station around it (the firmware on these pins, the virtual-time runner, fault
//! injection, snapshots, the remote link's host side) is the `station-sim` crate.
//!
//! The model is physical: every behaviour comes from a mechanism with fitted parameters
//! (`params`), documented with its equations in `docs/model.md`:
//!
//! | module | mechanism |
//! |---|---|
//! | [`mechanics`] | solenoid lift, fall under gravity + spring against plunger drag, velocity-dependent restitution with adhesion, bounce flight, vibrating support |
//! | [`surface`] | work hardening, arc roughening and heating, flattening by closures, erosion, film |
//! | [`wear`] | the contact layer eroded through to copper: copper film, resistance rise, welding |
//! | [`arc`] | arc at make: minimum arc voltage rising with the gap, minimum arc current, a.c. extinction, pre-strike, energy |
//! | [`circuit`] | signal 2 V / 4 mA, d.c. load with ripple, a.c. load, 24 V resistance pulse |
//! | [`resistance`] | Holm constriction + film, re-seating |
//! | [`measurement`] | divider 0.125 + zener clip, 0.1 ohm shunt, probe position, seeded hash noise |
//! | [`event`] | one make computed at release; O(log n) closed-form waveforms |
//! | [`rig`] | the [`Rig`] facade, [`OperationTruth`], the `dl1080_sim::AnalogSource` impls |
//! | [`rig_io`] | the rig I/O unit: a GP-IB digital I/O instrument whose port drives the rig (the gateway's) |
//! | [`pins`], [`clock`], [`load_cell`] | the board's output lines and contact input, the virtual clock, the load cell: embedded-hal / `station_core::hal` devices on the rig |
//! | [`calibration`] | harness that drives a [`Rig`] through the thesis' operation sequences (tests, fitting) |
//!
//! Public API used by the pins and the station's runner (`station_sim::runner`): [`Rig::new`], [`Rig::set_outputs`] with
//! [`RigOutputs`], [`Rig::contact_closed`], [`Rig::next_event`], [`Rig::advance`],
//! [`Rig::static_force_reading`], [`Rig::set_stop_mm`], [`Rig::set_force_n`], [`Rig::reseat`],
//! [`Rig::take_truth`], [`Rig::relay_switched_under_load`], the faults [`Rig::inject_weld`] and
//! [`Rig::inject_solenoid_failure`], and [`SharedRig`] (an `Rc<RefCell<Rig>>` that implements
//! `dl1080_sim::AnalogSource`; [`Rig`] implements it too). [`flash::SimFlash`] is a NOR flash that
//! loses power at a chosen write or erase step, for the firmware's stored campaign position.
//!
//! ```
//! use hal_sim::{ContactKind, Rig, RigConfig, RigOutputs, SupplyConfig};
//! use station_time::{Duration, Instant};
//! let cfg = RigConfig { contacts: ContactKind::Pivot, stop_mm: 1.0, force_n: 2.7,
//!                       supply: SupplyConfig::dc(120.0, 12.0), ..RigConfig::default() };
//! let mut rig = Rig::new(cfg, 7);
//! let lift = RigOutputs { solenoid: true, ..RigOutputs::default() };
//! rig.set_outputs(Instant::ZERO, lift);
//! let t = Instant::ZERO + Duration::from_millis(30);
//! rig.set_outputs(t, RigOutputs { solenoid: true, load: true, changeover: true, probe: false });
//! rig.set_outputs(t, RigOutputs { solenoid: false, load: true, changeover: true, probe: false });
//! rig.advance(t + Duration::from_millis(130));
//! let truth = rig.take_truth().unwrap();
//! assert!(truth.true_arc_energy_j > 0.0);
//! assert_eq!(rig.relay_switched_under_load(), 0);
//! ```
//!
//! # Contract
//! - Seeded and deterministic; the whole rig state is serde-serialisable.
//! - The truth (`OperationTruth`) is kept apart from what the recorder measures.
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod arc;
pub mod calibration;
pub mod circuit;
pub mod clock;
pub mod current_law;
pub mod event;
pub mod flash;
pub mod load_cell;
pub mod measurement;
pub mod mechanics;
pub mod params;
pub mod pins;
pub mod resistance;
pub mod rig;
pub mod rig_io;
pub mod surface;
pub mod truth;
pub mod wear;

pub use circuit::{CircuitKind, SupplyConfig};
pub use params::{ContactKind, ModelParams};
pub use rig::{OperationTruth, ProbeTruth, Rig, RigConfig, RigOutputs, SharedRig, TrueInterval};
