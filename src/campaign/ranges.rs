//! Allowed ranges (inclusive), one place for the checks and the docs.

/// Stop setting h, mm.
pub const STOP_MM: (f64, f64) = (0.1, 5.0);
/// Static force F, N.
pub const FORCE_N: (f64, f64) = (0.5, 5.0);
/// d.c. supply voltage, V.
pub const DC_VOLTAGE_V: (f64, f64) = (1.0, 250.0);
/// a.c. r.m.s. supply voltage, V.
pub const AC_VOLTAGE_V: (f64, f64) = (50.0, 250.0);
/// Load current, A (the load relays carry up to 40 A).
pub const CURRENT_A: (f64, f64) = (0.1, 40.0);
/// Mains frequency, Hz.
pub const FREQUENCY_HZ: (f64, f64) = (40.0, 70.0);
/// Cycles.
pub const CYCLES: (i64, i64) = (1, 1_000_000);
/// Operations of one kind per cycle.
pub const PER_CYCLE: (i64, i64) = (0, 100);
/// record_every / resistance_every.
pub const EVERY: (i64, i64) = (1, 1_000_000);
/// Additional unrecorded operations.
pub const ADDITIONAL_OPS: (i64, i64) = (0, 1_000);
/// Load on-time, ms: from 1 ms to the firmware's longest planned on-time,
/// [`station_core::config::MAX_LOAD_ON`].
pub const LOAD_ON_MS: (f64, f64) = (1.0, station_core::config::MAX_LOAD_ON.as_millis() as f64);
/// Cool-down, s.
pub const COOLDOWN_S: (f64, f64) = (0.0, 3_600.0);
/// How many stop settings a sweep may list.
pub const MAX_SWEEP: usize = 100;
