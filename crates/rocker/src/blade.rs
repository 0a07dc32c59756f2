//! Blade inertia from its shape (Eq 4.20) and the scaled-down blades of Table 4.5.
//!
//! `IB = L1^2 M1 / 12 + 2 R2^2 M2` with total mass `M = M1 + 2 M2`: a uniform strip of length `L1` and
//! mass `M1` plus two contacts of mass `M2` at `R2` from the pivot. The listing uses it backwards: from
//! `IB = 41e-9`, `L1^2 M1 / 12 = 22.44e-9` and `M1 = 0.61 g` it finds `M2` and `M`.
//!
//! ```
//! use rocker::blade::Blade;
//! let b = Blade::standard();
//! assert!((b.inertia_kg_m2() - 41.0e-9).abs() < 1e-12);
//! assert!((b.length_m - 21.01e-3).abs() < 1e-5);
//! let half = b.scaled(2.0); // Table 4.5, X2 = 2
//! assert!((half.inertia_kg_m2() - 0.5125e-8).abs() < 1e-11);
//! ```
//!
//! # Contract
//! - Pure arithmetic; `scaled(x2)` divides every length and mass by `x2`, so `IB` falls as `1/x2^3`.

/// A blade as a strip plus two contacts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Blade {
    /// `L1`: strip length, m.
    pub length_m: f64,
    /// `M1`: strip mass without contacts, kg.
    pub strip_mass_kg: f64,
    /// `M2`: mass of one contact, kg.
    pub contact_mass_kg: f64,
    /// `R2`: contact distance from the pivot, m.
    pub contact_arm_m: f64,
}

impl Blade {
    /// The listing's blade, with `M2` chosen so that `IB = 41e-9 kg m^2`.
    pub fn standard() -> Self {
        Self::matching(41.0e-9, 0.61e-3, 22.44e-9, 9.4e-3)
    }

    /// The blade with strip mass `m1` and strip inertia `strip_inertia` whose contacts bring the total
    /// inertia to `ib` (the listing's calculation).
    pub fn matching(ib: f64, m1: f64, strip_inertia: f64, r2: f64) -> Self {
        Blade {
            length_m: libm::sqrt(12.0 * strip_inertia / m1),
            strip_mass_kg: m1,
            contact_mass_kg: (ib - strip_inertia) / (2.0 * r2 * r2),
            contact_arm_m: r2,
        }
    }

    /// Eq 4.20.
    pub fn inertia_kg_m2(&self) -> f64 {
        self.length_m * self.length_m * self.strip_mass_kg / 12.0
            + 2.0 * self.contact_arm_m * self.contact_arm_m * self.contact_mass_kg
    }

    /// `M = M1 + 2 M2`.
    pub fn total_mass_kg(&self) -> f64 {
        self.strip_mass_kg + 2.0 * self.contact_mass_kg
    }

    /// Every length and mass divided by `x2` (Table 4.5).
    pub fn scaled(&self, x2: f64) -> Self {
        Blade {
            length_m: self.length_m / x2,
            strip_mass_kg: self.strip_mass_kg / x2,
            contact_mass_kg: self.contact_mass_kg / x2,
            contact_arm_m: self.contact_arm_m / x2,
        }
    }
}
