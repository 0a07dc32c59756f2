//! Shared by the property tests: a rig over the documented settings range.

use hal_sim::{ContactKind, RigConfig, SupplyConfig};

/// Pivot or rivet contacts, stop `h` mm, force `f` N, `i` A from the 120 V d.c. or the 240 V
/// 50 Hz a.c. supply, with the calibrated model.
pub fn config(pivot: bool, h: f64, f: f64, i: f64, ac: bool) -> RigConfig {
    RigConfig {
        contacts: if pivot {
            ContactKind::Pivot
        } else {
            ContactKind::Rivet
        },
        stop_mm: h,
        force_n: f,
        supply: if ac {
            SupplyConfig::ac(240.0, i, 50.0)
        } else {
            SupplyConfig::dc(120.0, i)
        },
        ..RigConfig::default()
    }
}
