//! The figures of docs/model.md's table "Thesis figures against the model", as data: what each
//! is, the thesis' value, the tolerance the model must meet, the conditions it is measured under,
//! how it is measured, and the bound on its spread over the seeds.
//!
//! The spread bounds follow three rules, each stated in the row's `spread_reason`:
//! - two-sided tolerance: the standard deviation over the seeds at most half the tolerance's
//!   half-width, so one seed's figure lies within the band at two standard deviations of a
//!   centred mean;
//! - one-sided tolerance with a thesis value: at most half the thesis value's margin over the
//!   bound, so one seed tells the direction the thesis reports;
//! - a qualitative thesis statement, or a count that every seed must show: an absolute bound.

mod ac;
mod dc;

use super::conditions::{self as c, Conditions};
use super::{Outcome, Spread, Tolerance};

/// One figure of the table.
#[derive(Clone, Debug)]
pub struct Figure {
    /// Identifier (`--only`): `<group>.<figure>`.
    pub name: &'static str,
    /// What it is, as the table names it.
    pub label: &'static str,
    /// The thesis' value (NaN where the thesis states a direction only).
    pub thesis: f64,
    /// The thesis' value or statement as the table shows it.
    pub thesis_text: &'static str,
    /// Unit of the figure.
    pub unit: &'static str,
    /// What the mean over the seeds must meet.
    pub tolerance: Tolerance,
    /// The bound on the standard deviation over the seeds.
    pub spread: Spread,
    /// Why that bound.
    pub spread_reason: &'static str,
    /// What it is measured on: the firmware's records, or the rig's truth and why.
    pub source: &'static str,
    /// Decimal places of the table.
    pub digits: usize,
    /// The conditions it is measured under.
    pub conditions: &'static Conditions,
    /// Its value for one seed.
    pub measure: fn(&Outcome) -> Result<f64, String>,
}

pub(super) const TWO_SIDED: &str = "half the tolerance's half-width";
pub(super) const MARGIN: &str = "half the thesis value's margin over the bound";
pub(super) const RECORDS: &str = "records";
pub(super) const VELOCITY: &str = "truth (the station has no velocity transducer)";
pub(super) const EVERY_SEED: &str = "0: every seed";

/// The base of the rows (each row gives every field that matters).
pub(super) const BASE: Figure = Figure {
    name: "",
    label: "",
    thesis: f64::NAN,
    thesis_text: "",
    unit: "",
    tolerance: Tolerance::Relative(0.2),
    spread: Spread::OfTolerance(0.5),
    spread_reason: TWO_SIDED,
    source: RECORDS,
    digits: 3,
    conditions: &c::FILM_1,
    measure: |_| Err("no measure".into()),
};

/// Every figure, in the table's order.
pub fn all() -> Vec<&'static Figure> {
    let groups: [&'static [Figure]; 8] = [
        &dc::TABLE_5_1,
        &dc::TABLE_5_3,
        &dc::SUBSEQUENT,
        &dc::PIVOT_MECHANICAL,
        &ac::ENERGY,
        &ac::AC_ENDURANCE,
        &ac::RESISTANCE,
        &ac::RIG,
    ];
    groups.iter().flat_map(|g| g.iter()).collect()
}
