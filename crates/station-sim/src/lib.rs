//! The simulated contact test station: the real firmware (`station_core`'s Experiment 1/2 state
//! machines) wired to `hal_sim`'s rig and pins, the simulated GP-IB bus (`gpib::sim`) and the
//! simulated DL1080 (`dl1080_sim`), run as a discrete-event loop in virtual time.
//!
//! `hal_sim` is the rig and its HAL side (pins, clock, load cell, flash); this crate is the
//! station around it:
//!
//! | module | what it is |
//! |---|---|
//! | [`runner`] | [`runner::Simulation`]: the virtual-time runner, its [`runner::SimSpec`], events, interlock counters and snapshot/resume |
//! | [`injection`] | the faults a campaign can inject ([`injection::Injection`]) and when each strikes |
//! | [`faults`] | the fault injectors: wrappers around the bus and the recorder that inject those faults |
//! | [`firmware`] | the campaign's firmware as the runners build it ([`firmware::build`], [`firmware::start_of`]) |
//! | [`remote`] | the host side of the remote HAL link: the firmware on a board, its peripherals served from the simulation |
//! | [`sink`] | the simulated record sink (framed records into a shared byte stream) |
//!
//! ```
//! use station_sim::runner::{FinishStatus, SimEvent, SimSpec, Simulation};
//! use station_core::config::Exp1Config;
//! use station_core::spec::{CampaignSpec, Experiment, Stops, Supply};
//! use station_time::Duration;
//! let campaign = CampaignSpec {
//!     experiment: Experiment::Exp1(Exp1Config {
//!         cycles: 1, mechanical_per_cycle: 1, electrical_per_cycle: 1, additional_ops: 0,
//!         load_on: Duration::from_millis(130), cooldown: Duration::from_secs(1),
//!     }),
//!     stops: Stops::one(0.75), force_n: 2.7, supply: Supply::dc(120.0, 12.0), seed: 2,
//!     limits: Default::default(),
//! };
//! let spec = SimSpec::new("lib", campaign, hal_sim::ContactKind::Rivet);
//! let mut sim = Simulation::new(spec).unwrap();
//! let last = std::iter::from_fn(|| sim.next_event()).last();
//! assert_eq!(last, Some(SimEvent::Finished(FinishStatus::Completed)));
//! ```
//!
//! # Contract
//! - Seeded and deterministic: the same spec gives the same events, bit for bit, in process, on a
//!   board over the link, and resumed from a snapshot.
#![deny(unsafe_code)]
#![warn(missing_docs)]

mod driver;
pub mod faults;
pub mod firmware;
pub mod injection;
pub mod remote;
pub mod runner;
pub mod sink;
mod spec;
mod wiring;
