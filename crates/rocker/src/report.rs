//! The impact values as the thesis' programme ENERGY reported them, for comparisons with its tables.
//!
//! The thesis integrated with NAG D02BBF, which hands the state to a user routine only at fixed output
//! points: DYNAMICS used 40 of them over `XEND` = 4 ms, ENERGY 160 (4.7.2), a grid of 25 µs counted from
//! `alpha = 0`. At each output point the routine (`OUT`, appendix 5) evaluates the blade angle and
//! energy, and if `beta > B_MAX` it leaves through the non-local return *before printing*. DYNAMICS'
//! printed trajectory therefore ends at the last point before impact, but the impact values ENERGY
//! reports are the ones left in the common block: those of the **first output point after impact**.
//! [`energy_report`] reproduces that: it locates the impact as [`run`] does, carries the same motion on
//! past `B_MAX` (as the thesis' integration did; nothing in the equations stops the blade there) to the
//! next grid point, and returns the state there. With it Table 4.3 is reproduced within 1.1 % and in the
//! same rank order (docs/rocker.md); the located impact of [`run`] stays the model's own result.
//!
//! ```
//! use rocker::{report, run, Drive, NoTrace, Settings, Start, Switch};
//! let sw = Switch::standard();
//! let d = Drive::hand(30.0);
//! let exact = run(&sw, &d, Start::Rest, &Settings::default(), &mut NoTrace).unwrap();
//! let grid = report::energy_report(&sw, &d, &Settings::default()).unwrap().unwrap();
//! assert!(grid.t_s >= exact.end.t_s && grid.t_s < exact.end.t_s + report::ENERGY_GRID_S);
//! assert!(grid.beta_rad > sw.bmax_rad && grid.ke_j >= exact.end.ke_j);
//! let k = grid.t_s / report::ENERGY_GRID_S;
//! assert!((k - k.round()).abs() < 1e-6);
//! ```
//!
//! # Contract
//! - Returns `Ok(None)` when the run does not impact, or when the blade leaves the model before the grid
//!   point (it fails, or passes the largest admissible `B_MAX`, 0.35 rad, first), or when the actuator
//!   is moving backwards at impact (a free actuator; a drive cannot restart below zero speed).
//! - The returned sample's `t_s` is a multiple of [`ENERGY_GRID_S`] (to rounding) from the start.

use crate::params::{Param, RANGES};
use crate::simulate::{run, Drive, NoTrace, Outcome, RunError, Sample, Settings, Start};
use crate::Switch;

/// ENERGY's output interval: `XEND / 160` with `XEND` = 4 ms.
pub const ENERGY_GRID_S: f64 = 4.0e-3 / 160.0;

/// The first [`ENERGY_GRID_S`] output point after main-contact impact, from the listing's start
/// ([`Start::Rest`]); see the module docs.
pub fn energy_report(
    sw: &Switch,
    drive: &Drive,
    settings: &Settings,
) -> Result<Option<Sample>, RunError> {
    let located = run(sw, drive, Start::Rest, settings, &mut NoTrace)?;
    if located.outcome != Outcome::Impact {
        return Ok(None);
    }
    let t_imp = located.end.t_s;
    let t_grid = libm::floor(t_imp / ENERGY_GRID_S + 1.0) * ENERGY_GRID_S;
    // Carry the motion on from the impact state to the grid point, with the impact event moved out
    // of the way.
    let mut on = *sw;
    on.bmax_rad = RANGES
        .iter()
        .find(|r| r.param == Param::Bmax)
        .map_or(sw.bmax_rad, |r| r.max);
    let on_drive = Drive {
        alpha_dot_rad_s: located.end.alpha_dot_rad_s,
        actuator: drive.actuator,
    };
    let start = Start::At {
        alpha_rad: located.end.alpha_rad,
        beta_rad: located.end.beta_rad,
        beta_dot_rad_s: located.end.beta_dot_rad_s,
    };
    let rest = Settings {
        t_max_s: t_grid - t_imp,
        output_dt_s: 0.0,
        ..*settings
    };
    let carried = match run(&on, &on_drive, start, &rest, &mut NoTrace) {
        Ok(r) if r.outcome == Outcome::Timeout => r.end,
        _ => return Ok(None),
    };
    Ok(Some(Sample {
        t_s: t_imp + carried.t_s,
        ..carried
    }))
}
