//! Switch parameters: dimensions, spring, friction, masses and inertias, in SI units.
//!
//! [`Switch::standard`] is the switch of the thesis' appendix-5 listing (programme DYNAMICS, the
//! verification-2 and design-study switch), except `B_MAX`: 0.209 rad (the measured film value of
//! verification 1 and appendix 1) instead of the listing's 0.22, because it reproduces the computed
//! Table 4.3 better (docs/rocker.md); [`Switch::vert`] is the verification-1 set (programme VERT).
//! Every other design is a copy of one of these with some fields changed.
//!
//! ```
//! use rocker::Switch;
//! let mut sw = Switch::standard();
//! sw.k_n_per_m = 3.0e3; // SWITCH 1's spring
//! assert!(sw.validate().is_ok());
//! assert!((sw.spring_length_at_zero_m() - 5.76e-3).abs() < 1e-9);
//! sw.h_m = 1.0; // a metre: outside the documented range
//! assert!(sw.validate().is_err());
//! ```
//!
//! # Contract
//! - [`Switch::validate`] accepts exactly the parameter sets inside [`RANGES`] whose start geometry exists
//!   (the plunger tip can touch the blade at the start angle) and whose spring is compressed there. The
//!   integrator is only defined, and only property-tested, on validated sets.
//! - No field is derived from another except `e` when [`SpringSeat::FollowsH`] is chosen.

use core::fmt;

/// Where the spring's lower seat sits, which fixes `e`, the spring length at `x = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpringSeat {
    /// `e` is a fixed length (Table 4.3 "e = c": 5.76 mm whatever `h` is).
    Fixed {
        /// Spring length at `x = 0`, metres.
        e_m: f64,
    },
    /// `e = h - b - stack`: the spring length follows the rocker height (Table 4.3 "e = v"; the listing's
    /// `E = H - BLADE - 7.78D-3`).
    FollowsH {
        /// The fixed rocker/plunger length subtracted from `h - b`, metres (7.78 mm in DYNAMICS).
        stack_m: f64,
    },
}

/// The moment arm about the rocker pivot of the plunger-blade force (normal `R` and friction `mu1 R`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TipArm {
    /// `G sin(a+b) - mu1 G cos(a+b) - r`: the listing's `A(1)` (what the thesis ran).
    Listing,
    /// `G sin(a+b) - mu1 (G cos(a+b) + r)`: Eq 4.5 as printed.
    Eq45,
}

/// One rocker switch, single pole (a double-pole switch doubles `k_n_per_m` and `blade_inertia_kg_m2`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Switch {
    /// `h`: blade pivot to rocker (actuator) pivot, m.
    pub h_m: f64,
    /// `b`: blade thickness, m.
    pub blade_thickness_m: f64,
    /// `r`: plunger tip radius, m.
    pub tip_radius_m: f64,
    /// `K`: spring stiffness, N/m.
    pub k_n_per_m: f64,
    /// `l`: spring free length, m.
    pub free_length_m: f64,
    /// How `e` is fixed.
    pub seat: SpringSeat,
    /// `B_MAX`: blade angle at main-contact impact, rad.
    pub bmax_rad: f64,
    /// `beta_0`: blade angle when the actuator passes `alpha = 0` (left contact still closed), rad.
    pub beta0_rad: f64,
    /// `mu_1`: plunger-blade friction coefficient.
    pub mu_blade: f64,
    /// `mu_2`: plunger-bore friction coefficient.
    pub mu_bore: f64,
    /// `IB`: blade inertia about the pivot, kg m^2.
    pub blade_inertia_kg_m2: f64,
    /// `I_P`: real inertia of the actuator assembly about its pivot, kg m^2 (4.52e-7 measured).
    pub actuator_inertia_kg_m2: f64,
    /// `I_R`: rocker-body inertia in the bore-reaction equation, kg m^2 (equal to `I_P` in DYNAMICS).
    pub rocker_inertia_kg_m2: f64,
    /// `m`: plunger mass, kg.
    pub plunger_mass_kg: f64,
    /// `p`: plunger tip centre to plunger centre of gravity, m.
    pub plunger_cg_m: f64,
    /// `R2`: main (rivet) contact distance from the centre line, m; the arm of `F2` in the statics.
    pub contact_arm_m: f64,
    /// `alpha_s`: static actuator angle in the rest position, rad (18 degrees on the original switch).
    pub static_angle_rad: f64,
    /// Which form of the actuator moment arm the dynamics use.
    pub tip_arm: TipArm,
}

impl Switch {
    /// The appendix-5 (DYNAMICS) switch: the standard switch of the design study.
    pub const fn standard() -> Self {
        Switch {
            h_m: 14.35e-3,
            blade_thickness_m: 0.81e-3,
            tip_radius_m: 1.82e-3,
            k_n_per_m: 1.308e3,
            free_length_m: 8.73e-3,
            seat: SpringSeat::FollowsH { stack_m: 7.78e-3 },
            bmax_rad: 0.209,
            beta0_rad: -1.83e-2,
            mu_blade: 0.1,
            mu_bore: 0.1,
            blade_inertia_kg_m2: 41.0e-9,
            actuator_inertia_kg_m2: 4.52e-7,
            rocker_inertia_kg_m2: 4.52e-7,
            plunger_mass_kg: 0.2196e-3,
            plunger_cg_m: 3.96e-3,
            contact_arm_m: 9.4e-3,
            static_angle_rad: 18.0 * core::f64::consts::PI / 180.0,
            tip_arm: TipArm::Listing,
        }
    }

    /// The verification-1 switch (programme VERT): `h` 14.68 mm, `K` 1.6 N/mm, `l` 8.7 mm, `e` 6.07 mm,
    /// `I_P` 4.52e-7, `I_R` 4.1e-7, impact at 0.209 rad. `r`, `m`, `beta_0` are not listed for VERT and
    /// keep the DYNAMICS values.
    pub const fn vert() -> Self {
        let mut s = Self::standard();
        s.h_m = 14.68e-3;
        s.k_n_per_m = 1.6e3;
        s.free_length_m = 8.7e-3;
        s.seat = SpringSeat::Fixed { e_m: 6.07e-3 };
        s.bmax_rad = 0.209;
        s.rocker_inertia_kg_m2 = 0.41e-6;
        s
    }

    /// `r + b`: distance of the tip centre from the blade's underside line.
    pub fn tip_offset_m(&self) -> f64 {
        self.tip_radius_m + self.blade_thickness_m
    }

    /// `e`: the spring length at `x = 0`, m.
    pub fn spring_length_at_zero_m(&self) -> f64 {
        match self.seat {
            SpringSeat::Fixed { e_m } => e_m,
            SpringSeat::FollowsH { stack_m } => self.h_m - self.blade_thickness_m - stack_m,
        }
    }

    /// Spring force `K (l - e - x)` at extension `x`, N (negative would mean tension).
    pub fn spring_force_n(&self, x_m: f64) -> f64 {
        self.k_n_per_m * (self.free_length_m - self.spring_length_at_zero_m() - x_m)
    }

    /// The value of one parameter, in SI units.
    pub fn get(&self, p: Param) -> f64 {
        match p {
            Param::H => self.h_m,
            Param::BladeThickness => self.blade_thickness_m,
            Param::TipRadius => self.tip_radius_m,
            Param::K => self.k_n_per_m,
            Param::FreeLength => self.free_length_m,
            Param::SpringLengthAtZero => self.spring_length_at_zero_m(),
            Param::Bmax => self.bmax_rad,
            Param::Beta0 => self.beta0_rad,
            Param::MuBlade => self.mu_blade,
            Param::MuBore => self.mu_bore,
            Param::BladeInertia => self.blade_inertia_kg_m2,
            Param::ActuatorInertia => self.actuator_inertia_kg_m2,
            Param::RockerInertia => self.rocker_inertia_kg_m2,
            Param::PlungerMass => self.plunger_mass_kg,
            Param::PlungerCg => self.plunger_cg_m,
            Param::ContactArm => self.contact_arm_m,
            Param::StaticAngle => self.static_angle_rad,
        }
    }
}

impl Default for Switch {
    fn default() -> Self {
        Self::standard()
    }
}

/// A switch parameter, for ranges and error messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Param {
    /// `h`.
    H,
    /// `b`.
    BladeThickness,
    /// `r`.
    TipRadius,
    /// `K`.
    K,
    /// `l`.
    FreeLength,
    /// `e`.
    SpringLengthAtZero,
    /// `B_MAX`.
    Bmax,
    /// `beta_0`.
    Beta0,
    /// `mu_1`.
    MuBlade,
    /// `mu_2`.
    MuBore,
    /// `IB`.
    BladeInertia,
    /// `I_P`.
    ActuatorInertia,
    /// `I_R`.
    RockerInertia,
    /// `m`.
    PlungerMass,
    /// `p`.
    PlungerCg,
    /// `R2`.
    ContactArm,
    /// `alpha_s`.
    StaticAngle,
}

impl Param {
    /// The thesis symbol.
    pub fn symbol(self) -> &'static str {
        match self {
            Param::H => "h",
            Param::BladeThickness => "b",
            Param::TipRadius => "r",
            Param::K => "K",
            Param::FreeLength => "l",
            Param::SpringLengthAtZero => "e",
            Param::Bmax => "B_MAX",
            Param::Beta0 => "beta_0",
            Param::MuBlade => "mu_1",
            Param::MuBore => "mu_2",
            Param::BladeInertia => "IB",
            Param::ActuatorInertia => "I_P",
            Param::RockerInertia => "I_R",
            Param::PlungerMass => "m",
            Param::PlungerCg => "p",
            Param::ContactArm => "R2",
            Param::StaticAngle => "alpha_s",
        }
    }
}

/// The documented range of one parameter (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Which parameter.
    pub param: Param,
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
}

const fn range(param: Param, min: f64, max: f64) -> Range {
    Range { param, min, max }
}

/// One degree in radians: `alpha_s` is bounded in whole tenths of a degree, as switch files give it.
const DEG: f64 = core::f64::consts::PI / 180.0;

/// The documented parameter ranges: roughly a factor of two to five around the thesis' switches, wide
/// enough for the design study and Table 4.3/4.5, narrow enough that the model's assumptions hold.
pub const RANGES: &[Range] = &[
    range(Param::H, 10.0e-3, 20.0e-3),
    range(Param::BladeThickness, 0.3e-3, 1.5e-3),
    range(Param::TipRadius, 0.3e-3, 3.0e-3),
    range(Param::K, 0.3e3, 6.0e3),
    range(Param::FreeLength, 5.0e-3, 15.0e-3),
    range(Param::SpringLengthAtZero, 3.0e-3, 10.0e-3),
    range(Param::Bmax, 0.10, 0.35),
    range(Param::Beta0, -0.05, -0.002),
    range(Param::MuBlade, 0.0, 0.3),
    range(Param::MuBore, 0.0, 0.3),
    range(Param::BladeInertia, 5.0e-9, 100.0e-9),
    range(Param::ActuatorInertia, 1.0e-7, 1.0e-5),
    range(Param::RockerInertia, 1.0e-7, 1.0e-5),
    range(Param::PlungerMass, 0.0, 1.0e-3),
    range(Param::PlungerCg, 0.0, 8.0e-3),
    range(Param::ContactArm, 4.0e-3, 15.0e-3),
    range(Param::StaticAngle, 5.7 * DEG, 22.9 * DEG),
];

/// The range of one parameter.
pub fn range_of(p: Param) -> Range {
    let mut out = RANGES[0];
    for r in RANGES {
        if r.param == p {
            out = *r;
        }
    }
    out
}

/// Why a parameter set is not accepted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamError {
    /// A value outside its documented range (or not finite).
    OutOfRange {
        /// Which parameter.
        param: Param,
        /// Its value (SI).
        value: f64,
        /// Smallest accepted value (SI).
        min: f64,
        /// Largest accepted value (SI).
        max: f64,
    },
    /// The rocker pivot is too close to the blade for the plunger to fit (`h < r + b + 5 mm`).
    RockerTooLow {
        /// `h`.
        h_m: f64,
        /// The smallest `h` for this tip and blade.
        min_m: f64,
    },
    /// The plunger tip cannot touch the blade at `alpha = 0`, `beta = beta_0`.
    NoStartGeometry,
    /// The plunger's centre of gravity is not at least 0.5 mm below the rocker pivot (`G - p - mu2 r`).
    PlungerCgOutside,
    /// The spring is not compressed at the start: nothing drives the blade.
    SpringNotCompressed {
        /// Spring force at the start, N.
        force_n: f64,
    },
    /// At rest (the actuator at `alpha_s`, the blade at `B_MAX`) the plunger does not hold the blade
    /// on its pivot: its tip has no contact with the blade there, or presses it at or beyond the
    /// main contact, so the pivot force `F1` is not positive and the blade would tip off the pivot.
    NotHeldOnPivot {
        /// Where the tip presses the blade at rest, from the pivot, m (NaN without a contact).
        s_m: f64,
        /// `R2`.
        contact_arm_m: f64,
    },
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ParamError::OutOfRange {
                param,
                value,
                min,
                max,
            } => write!(
                f,
                "{} = {value:e} is outside [{min:e}, {max:e}] (SI units)",
                param.symbol()
            ),
            ParamError::RockerTooLow { h_m, min_m } => write!(
                f,
                "h = {:.3} mm is too low for this tip and blade (at least {:.3} mm)",
                h_m * 1e3,
                min_m * 1e3
            ),
            ParamError::NoStartGeometry => {
                write!(f, "the plunger tip cannot touch the blade at the start angle")
            }
            ParamError::PlungerCgOutside => write!(
                f,
                "p is too long: the plunger's centre of gravity must lie at least 0.5 mm below the rocker pivot"
            ),
            ParamError::SpringNotCompressed { force_n } => write!(
                f,
                "the spring is not compressed at the start (force {force_n:.3} N): shorten e or lengthen l"
            ),
            ParamError::NotHeldOnPivot { s_m, contact_arm_m } if s_m.is_nan() => write!(
                f,
                "at rest the plunger tip does not touch the blade (R2 = {:.3} mm): the blade is not held on its pivot",
                contact_arm_m * 1e3
            ),
            ParamError::NotHeldOnPivot { s_m, contact_arm_m } => write!(
                f,
                "at rest the plunger presses the blade {:.3} mm from the pivot, not inside the main contact's R2 = {:.3} mm: the blade would tip off its pivot (lengthen R2 or change alpha_s, h, r)",
                s_m * 1e3,
                contact_arm_m * 1e3
            ),
        }
    }
}

impl core::error::Error for ParamError {}
