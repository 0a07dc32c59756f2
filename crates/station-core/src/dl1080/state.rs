//! The driver's state between methods, for a checkpoint of a simulation: the settings it loaded
//! (the firmware decides from them whether a profile must be loaded again) and the last status
//! byte.

use super::Dl1080;
use crate::capture::Settings;
use serde::{Deserialize, Serialize};

/// What a [`Dl1080`] driver keeps between methods ([`Dl1080::idle_state`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriverState {
    /// The settings last loaded successfully.
    pub loaded: Option<Settings>,
    /// The status byte of the last serial poll.
    pub last_status: u8,
}

impl<C> Dl1080<C> {
    /// The driver's state while no method is in progress; `None` during one.
    pub fn idle_state(&self) -> Option<DriverState> {
        if self.op.method.is_some() {
            return None;
        }
        Some(DriverState {
            loaded: self.loaded,
            last_status: self.last_status,
        })
    }

    /// Puts an idle driver into `state` (an [`Dl1080::idle_state`]).
    pub fn restore_idle_state(&mut self, state: &DriverState) {
        self.op.method = None;
        self.loaded = state.loaded;
        self.last_status = state.last_status;
    }
}
