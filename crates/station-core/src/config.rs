//! Experiment settings, as the firmware takes them (the host CLI maps campaign files onto these).
//!
//! # Contract
//! [`Exp1Config::validate`] and [`Exp2Config::validate`] say which field is out of range; the state
//! machines refuse a config that does not validate.

use crate::time::Duration;
use serde::{Deserialize, Serialize};

/// Experiment 1: d.c. mechanical/electrical bounce cycles (thesis 3.5, 5.3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Exp1Config {
    /// Number of cycles.
    pub cycles: u32,
    /// Mechanical (signal-circuit) make operations per cycle: mode 1 = 1, mode 2 = 5.
    pub mechanical_per_cycle: u16,
    /// Electrical (load-circuit) make operations per cycle: mode 1 = 1, mode 2 = 5.
    pub electrical_per_cycle: u16,
    /// Additional unrecorded operations before each recorded one.
    pub additional_ops: u16,
    /// Load on-time after the impact (thesis: 130 ms).
    pub load_on: Duration,
    /// Cool-down between operations (thesis: about 90 s).
    pub cooldown: Duration,
}

/// Experiment 2: a.c. make-only endurance with contact-resistance monitoring (thesis 5.4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Exp2Config {
    /// Number of make operations (cycles).
    pub cycles: u32,
    /// Record and analyse one operation in this many (thesis: 50).
    pub record_every: u32,
    /// Measure contact resistance every this many operations (thesis: 50).
    pub resistance_every: u32,
    /// Load on-time after the impact.
    pub load_on: Duration,
    /// Pause between operations.
    pub cooldown: Duration,
    /// Upper bound of the random delay before each release, so the impact phase on the a.c. wave is
    /// random (at least one mains period).
    pub max_random_delay: Duration,
}

/// A config field that is out of range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidField {
    /// The field's name.
    pub field: &'static str,
    /// What the field must be.
    pub expected: &'static str,
}

impl core::fmt::Display for InvalidField {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} must be {}", self.field, self.expected)
    }
}

impl core::error::Error for InvalidField {}

/// The longest planned load on-time (after the impact) a configuration may ask for. The host's
/// campaign check uses this limit too (`contact_station::campaign::ranges::LOAD_ON_MS`); the
/// interlock's own bound on one load on-time, which adds the fall of the arm and the margin, is
/// [`crate::safety::MAX_LOAD_ON_TOTAL`].
pub const MAX_LOAD_ON: Duration = Duration::from_millis(2_000);

impl Exp1Config {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), InvalidField> {
        if self.cycles == 0 {
            return Err(InvalidField {
                field: "cycles",
                expected: "at least 1",
            });
        }
        if self.mechanical_per_cycle == 0 && self.electrical_per_cycle == 0 {
            return Err(InvalidField {
                field: "mechanical_per_cycle",
                expected: "at least 1 when electrical_per_cycle is 0",
            });
        }
        if self.load_on.as_nanos() == 0 || self.load_on > MAX_LOAD_ON {
            return Err(InvalidField {
                field: "load_on",
                expected: "above zero and at most 2000 ms (MAX_LOAD_ON)",
            });
        }
        Ok(())
    }
}

impl Exp2Config {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), InvalidField> {
        if self.cycles == 0 {
            return Err(InvalidField {
                field: "cycles",
                expected: "at least 1",
            });
        }
        if self.record_every == 0 {
            return Err(InvalidField {
                field: "record_every",
                expected: "at least 1",
            });
        }
        if self.resistance_every == 0 {
            return Err(InvalidField {
                field: "resistance_every",
                expected: "at least 1",
            });
        }
        if self.load_on.as_nanos() == 0 || self.load_on > MAX_LOAD_ON {
            return Err(InvalidField {
                field: "load_on",
                expected: "above zero and at most 2000 ms (MAX_LOAD_ON)",
            });
        }
        Ok(())
    }
}

/// Why a constructor refused its arguments.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ConfigError(pub InvalidField);

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "invalid configuration: {}", self.0)
    }
}

impl core::error::Error for ConfigError {}

impl From<InvalidField> for ConfigError {
    fn from(e: InvalidField) -> Self {
        ConfigError(e)
    }
}
