//! What a host needs, beyond a [`CampaignPosition`], to continue a machine *exactly* as it would
//! have gone on: a simulation that checkpoints itself and must resume byte for byte.
//!
//! [`CampaignPosition`] is what a board keeps across a power cut: the recorder may have lost its
//! settings and the arm needs its cool-down, so a resumed board reloads its profiles and starts
//! when it is told. A [`Session`] adds what makes the continuation identical instead: when the next
//! operation starts, when the machine asked to be polled and which recorder profile the recorder
//! holds (so no extra load goes over the bus). Together with the last raw stores they rebuild the
//! machine through `Exp1::resume_session` / `Exp2::resume_session`.
//!
//! # Contract
//! - `Exp1::session` / `Exp2::session` are `Some` only where `checkpoint` is and the machine is
//!   between operations (not once finished).
//! - A machine rebuilt from a position, its session and its stores behaves exactly as the one they
//!   were taken from, given the same recorder and board state.
//!
//! [`CampaignPosition`]: super::CampaignPosition

use crate::time::Instant;
use serde::{Deserialize, Serialize};

/// The host-side rest of a machine's state between operations (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Session {
    /// When the next operation starts.
    pub start_at: Instant,
    /// When the machine asked for its next poll.
    pub wake: Option<Instant>,
    /// The recorder profile the recorder holds (experiment-specific code), if any.
    pub loaded: Option<u8>,
}
