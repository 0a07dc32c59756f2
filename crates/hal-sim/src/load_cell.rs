//! The simulated static load cell (Sensotec 41 through its strain indicator) as the firmware's
//! [`station_core::hal::ForceSensor`].
//!
//! A reading takes `conversion` of virtual time: the first call starts it and gives `WouldBlock`,
//! a call at or after the end returns [`crate::Rig::static_force_reading`] at that instant (plus
//! an injectable offset). With a zero conversion time the reading is immediate.
//!
//! ```
//! use hal_sim::load_cell::SimLoadCell;
//! use hal_sim::{Rig, RigConfig, SharedRig};
//! use station_core::hal::ForceSensor;
//! use station_time::{Duration, Instant};
//! let rig = SharedRig::new(Rig::new(RigConfig::default(), 1));
//! let mut cell = SimLoadCell::new(rig, Duration::from_millis(2));
//! assert!(cell.read_force(Instant::ZERO).is_err()); // WouldBlock: converting
//! let f = cell.read_force(Instant::from_millis(2)).unwrap();
//! assert!((f - 2.7).abs() < 0.1);
//! ```
//!
//! # Contract
//! Readings are a pure function of the rig state and the time (the rig's noise is hashed from the
//! time), so a seeded campaign reads the same forces every run.

use station_core::hal::{ErrorKind, ErrorType, ForceSensor};
use station_time::{Duration, Instant};

use crate::rig::SharedRig;

/// The simulated load cell.
#[derive(Clone, Debug)]
pub struct SimLoadCell {
    rig: SharedRig,
    conversion: Duration,
    ready_at: Option<Instant>,
    offset_n: f64,
}

impl SimLoadCell {
    /// A load cell on `rig` whose readings take `conversion`.
    pub fn new(rig: SharedRig, conversion: Duration) -> Self {
        SimLoadCell {
            rig,
            conversion,
            ready_at: None,
            offset_n: 0.0,
        }
    }

    /// Fault: adds `offset_n` newtons to every reading (a drifting or mis-set indicator).
    pub fn set_offset_n(&mut self, offset_n: f64) {
        self.offset_n = offset_n;
    }

    /// When a started reading completes.
    pub fn ready_at(&self) -> Option<Instant> {
        self.ready_at
    }
}

impl ErrorType for SimLoadCell {
    type Error = ErrorKind;
}

impl ForceSensor for SimLoadCell {
    fn read_force(&mut self, now: Instant) -> nb::Result<f32, ErrorKind> {
        if self.conversion > Duration::ZERO {
            match self.ready_at {
                None => {
                    self.ready_at = Some(now + self.conversion);
                    return Err(nb::Error::WouldBlock);
                }
                Some(t) if now < t => return Err(nb::Error::WouldBlock),
                Some(_) => self.ready_at = None,
            }
        }
        let f = self.rig.0.borrow().static_force_reading(now) + self.offset_n;
        Ok(f as f32)
    }
}
