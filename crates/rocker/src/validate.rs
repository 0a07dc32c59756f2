//! Acceptance of a switch design: [`Switch::validate`], the documented ranges of [`crate::params`],
//! the start geometry of [`crate::geometry`] and the rest state of [`crate::statics`].
//!
//! The check lives here, above both modules, because it needs the geometry while the geometry needs the
//! switch's parameters.

use crate::geometry;
use crate::params::{ParamError, Switch, RANGES};
use crate::statics;

impl Switch {
    /// Checks every field against [`RANGES`] and the start geometry: what a run of the model needs.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.check_ranges()?;
        self.check_start_geometry()
    }

    /// [`Switch::validate`], and at rest the plunger holds the blade on its pivot: what a working
    /// switch needs, and what a switch file must describe.
    pub fn validate_design(&self) -> Result<(), ParamError> {
        self.validate()?;
        self.check_rest()
    }

    /// At rest the plunger presses the blade between the pivot and the main contact, so that both
    /// carry a share of its force (Eqs 4.1-4.3): `0 < s < R2`, `F1 > 0`.
    fn check_rest(&self) -> Result<(), ParamError> {
        let held = |s_m: f64| ParamError::NotHeldOnPivot {
            s_m,
            contact_arm_m: self.contact_arm_m,
        };
        match statics::forces(self) {
            Ok(f) if f.f1_pivot_n > 0.0 && f.arm_m < self.contact_arm_m => Ok(()),
            Ok(f) => Err(held(f.arm_m)),
            Err(_) => Err(held(f64::NAN)),
        }
    }

    /// Every parameter inside its documented range, and the rocker high enough for the plunger to fit.
    fn check_ranges(&self) -> Result<(), ParamError> {
        for r in RANGES {
            let v = self.get(r.param);
            if !(v.is_finite() && v >= r.min && v <= r.max) {
                return Err(ParamError::OutOfRange {
                    param: r.param,
                    value: v,
                    min: r.min,
                    max: r.max,
                });
            }
        }
        let c = self.tip_offset_m();
        if self.h_m < c + 5.0e-3 {
            return Err(ParamError::RockerTooLow {
                h_m: self.h_m,
                min_m: c + 5.0e-3,
            });
        }
        Ok(())
    }

    /// The plunger tip touches the blade at `alpha = 0`, `beta = beta_0`, its centre of gravity lies below
    /// the rocker pivot and the spring is compressed there.
    fn check_start_geometry(&self) -> Result<(), ParamError> {
        let x0 = geometry::extension_at(self, 0.0, self.beta0_rad)
            .map_err(|_| ParamError::NoStartGeometry)?;
        match geometry::pose(self, 0.0, x0) {
            Ok(p) if p.s > 1e-6 => {
                if p.g - self.plunger_cg_m - self.mu_bore * self.tip_radius_m < 0.5e-3 {
                    return Err(ParamError::PlungerCgOutside);
                }
            }
            _ => return Err(ParamError::NoStartGeometry),
        }
        let f0 = self.spring_force_n(x0);
        if f0 <= 0.0 {
            return Err(ParamError::SpringNotCompressed { force_n: f0 });
        }
        Ok(())
    }
}
