//! The d.c. figures: Table 5.1, Table 5.3, the subsequent-bounce relation and K1, the pivots'
//! mechanical run.

use super::{Figure, BASE, MARGIN, VELOCITY};
use crate::model_report::conditions::{self as c, Conditions};
use crate::model_report::measures::{self as m, Mean, PivotStat};
use crate::model_report::{Outcome, Spread, Tolerance};

/// Table 5.1's rows: impact velocity (15 %) and first bounce (20 %) of each film.
pub static TABLE_5_1: [Figure; 11] = [
    Figure {
        name: "table51.film1.u",
        label: "Table 5.1 film 1 (20 A, h 3, F 2.7): u",
        thesis: 0.59,
        thesis_text: "0.59",
        unit: "m/s",
        tolerance: Tolerance::Relative(0.15),
        source: VELOCITY,
        measure: |o| m::film_u(o, Some(5), 1),
        ..BASE
    },
    Figure {
        name: "table51.film1.t1",
        label: "film 1: T1",
        thesis: 3.488,
        thesis_text: "3.488",
        unit: "ms",
        measure: |o| m::film_t1(o, Some(5), 1),
        ..BASE
    },
    Figure {
        name: "table51.film2.u",
        label: "film 2 (20 A, h 3, F 1.4, after 20 A makes): u",
        thesis: 0.46,
        thesis_text: "0.46",
        unit: "m/s",
        tolerance: Tolerance::Relative(0.15),
        source: VELOCITY,
        conditions: &c::FILMS_2_3,
        measure: |o| m::film_u(o, Some(5), 4),
        ..BASE
    },
    Figure {
        name: "table51.film2.t1",
        label: "film 2: T1",
        thesis: 4.87,
        thesis_text: "4.87",
        unit: "ms",
        conditions: &c::FILMS_2_3,
        measure: |o| m::film_t1(o, Some(5), 4),
        ..BASE
    },
    Figure {
        name: "table51.film3.u",
        label: "film 3 (same, after 3 mechanical makes): u",
        thesis: 0.475,
        thesis_text: "0.475",
        unit: "m/s",
        tolerance: Tolerance::Relative(0.15),
        source: VELOCITY,
        conditions: &c::FILMS_2_3,
        measure: |o| m::film_u(o, Some(0), 4),
        ..BASE
    },
    Figure {
        name: "table51.film3.t1",
        label: "film 3: T1",
        thesis: 5.376,
        thesis_text: "5.376",
        unit: "ms",
        conditions: &c::FILMS_2_3,
        measure: |o| m::film_t1(o, Some(0), 4),
        ..BASE
    },
    Figure {
        name: "table51.film5.u",
        label: "film 5 (0 A, h 3.5, F 1.4): u",
        thesis: 0.571,
        thesis_text: "0.571",
        unit: "m/s",
        tolerance: Tolerance::Relative(0.15),
        source: VELOCITY,
        conditions: &c::FILM_5,
        measure: |o| m::film_u(o, None, 1),
        ..BASE
    },
    Figure {
        name: "table51.film5.t1",
        label: "film 5: T1",
        thesis: 5.429,
        thesis_text: "5.429",
        unit: "ms",
        conditions: &c::FILM_5,
        measure: |o| m::film_t1(o, None, 1),
        ..BASE
    },
    Figure {
        name: "table51.film6.u",
        label: "film 6 (30 A, h 2, F 1.4): u",
        thesis: 0.306,
        thesis_text: "0.306",
        unit: "m/s",
        tolerance: Tolerance::Relative(0.15),
        source: VELOCITY,
        conditions: &c::FILM_6,
        measure: |o| m::film_u(o, Some(5), 1),
        ..BASE
    },
    Figure {
        name: "table51.film6.t1",
        label: "film 6: T1",
        thesis: 4.326,
        thesis_text: "4.326",
        unit: "ms",
        conditions: &c::FILM_6,
        measure: |o| m::film_t1(o, Some(5), 1),
        ..BASE
    },
    Figure {
        name: "table51.rough-impact",
        label: "first impact I1, film 2 (rough) over film 3",
        thesis: 0.84 / 0.728,
        thesis_text: "0.84 / 0.728 ms",
        unit: "ratio",
        tolerance: Tolerance::Above(1.0),
        spread: Spread::OfMargin(0.5),
        spread_reason: MARGIN,
        conditions: &c::FILMS_2_3,
        measure: m::film2_over_film3_i1,
        ..BASE
    },
];

/// Table 5.3's rows (20 %): cycle means of cycle mode 2 (cycle records).
pub static TABLE_5_3: [Figure; 6] = [
    t53("table53.t_m", "Table 5.3 T_m", 2.55, false, Mean::Total),
    t53("table53.mb1", "Table 5.3 t(mb1)", 1.78, false, Mean::First),
    t53(
        "table53.tp_m",
        "Table 5.3 T'_m",
        0.768,
        false,
        Mean::Subsequent,
    ),
    t53("table53.t_e", "Table 5.3 T_e", 2.244, true, Mean::Total),
    t53("table53.eb1", "Table 5.3 t(eb1)", 1.692, true, Mean::First),
    t53(
        "table53.tp_e",
        "Table 5.3 T'_e",
        0.552,
        true,
        Mean::Subsequent,
    ),
];

const fn t53(
    name: &'static str,
    label: &'static str,
    thesis: f64,
    electrical: bool,
    which: Mean,
) -> Figure {
    // A const fn cannot build a closure over its arguments: one measure per row.
    let measure: fn(&Outcome) -> Result<f64, String> = match (electrical, which) {
        (false, Mean::Total) => |o| m::table53(o, false, Mean::Total),
        (false, Mean::First) => |o| m::table53(o, false, Mean::First),
        (false, Mean::Subsequent) => |o| m::table53(o, false, Mean::Subsequent),
        (true, Mean::Total) => |o| m::table53(o, true, Mean::Total),
        (true, Mean::First) => |o| m::table53(o, true, Mean::First),
        (true, Mean::Subsequent) => |o| m::table53(o, true, Mean::Subsequent),
    };
    Figure {
        name,
        label,
        thesis,
        thesis_text: "",
        unit: "ms",
        conditions: &c::TABLE_5_3,
        measure,
        ..BASE
    }
}

/// The relation T'_e = max(0, T'_m - 0.3 ms) at 12 A (figs 5.15/5.16) and K1 (fig 5.13).
pub static SUBSEQUENT: [Figure; 7] = [
    relation(
        "relation.rivet-mode2",
        "largest deviation of T'_e from max(0, T'_m - 0.3), 12 A, rivet mode 2 (7 settings)",
        &c::RELATION_RIVET_2,
        |o| m::relation(o, 0),
    ),
    relation(
        "relation.rivet-mode1",
        "same, rivet mode 1 (5 settings)",
        &c::RELATION_RIVET_1,
        |o| m::relation(o, 1),
    ),
    relation(
        "relation.pivot-mode1",
        "same, pivot mode 1 (5 settings)",
        &c::RELATION_PIVOT_1,
        |o| m::relation(o, 2),
    ),
    relation(
        "relation.pivot-mode2",
        "same, pivot mode 2 (4 settings)",
        &c::RELATION_PIVOT_2,
        |o| m::relation(o, 3),
    ),
    Figure {
        name: "k1.pivot-mode1",
        label: "mode 1 K1, 12 A, h 1, pivot",
        thesis: 0.066,
        thesis_text: "+0.066",
        unit: "ms",
        tolerance: Tolerance::Range(0.0, 0.15),
        conditions: &c::K1,
        measure: |o| m::k1_mode1(o, 0),
        ..BASE
    },
    Figure {
        name: "k1.rivet-mode1",
        label: "mode 1 K1, 12 A, h 1, rivet",
        thesis: 0.066,
        thesis_text: "+0.066 (pivots)",
        unit: "ms",
        tolerance: Tolerance::Range(0.0, 0.15),
        conditions: &c::K1,
        measure: |o| m::k1_mode1(o, 1),
        ..BASE
    },
    Figure {
        name: "k1.mode1-less-mode2",
        label: "rivet K1, mode 1 less mode 2 (h 1)",
        thesis: 0.066 + 0.056,
        thesis_text: "+0.066 - (-0.056)",
        unit: "ms",
        tolerance: Tolerance::Above(0.03),
        spread: Spread::OfMargin(0.5),
        spread_reason: MARGIN,
        conditions: &c::K1,
        measure: m::k1_mode1_less_mode2,
        ..BASE
    },
];

const fn relation(
    name: &'static str,
    label: &'static str,
    conditions: &'static Conditions,
    measure: fn(&Outcome) -> Result<f64, String>,
) -> Figure {
    Figure {
        name,
        label,
        thesis: 0.0,
        thesis_text: "0",
        unit: "ms",
        tolerance: Tolerance::Below(0.1),
        spread: Spread::OfMargin(0.5),
        spread_reason: MARGIN,
        conditions,
        measure,
        ..BASE
    }
}

/// 1000 mechanical makes on new pivots (fig 5.8) and two load makes among mechanical ones
/// (fig 5.10).
pub static PIVOT_MECHANICAL: [Figure; 6] = [
    Figure {
        name: "pivot.b1-cv",
        label: "pivot 1000 mech ops, h 1, F 2.7: B1 CV",
        thesis_text: "consistent",
        unit: "",
        tolerance: Tolerance::Below(0.10),
        spread: Spread::Absolute(0.025),
        spread_reason: "a quarter of the bound",
        conditions: &c::PIVOT_MECHANICAL,
        measure: |o| m::pivot_mechanical(o, PivotStat::B1Cv),
        ..BASE
    },
    Figure {
        name: "pivot.i1-cv",
        label: "same: I1 CV",
        thesis_text: "consistent",
        unit: "",
        tolerance: Tolerance::Below(0.10),
        spread: Spread::Absolute(0.025),
        spread_reason: "a quarter of the bound",
        conditions: &c::PIVOT_MECHANICAL,
        measure: |o| m::pivot_mechanical(o, PivotStat::I1Cv),
        ..BASE
    },
    Figure {
        name: "pivot.t-cv-over-b1-cv",
        label: "same: T CV over B1 CV",
        thesis_text: "T scattered",
        unit: "ratio",
        tolerance: Tolerance::Above(2.0),
        spread: Spread::Absolute(0.5),
        spread_reason: "half the bound's distance from 1 (no extra scatter)",
        digits: 2,
        conditions: &c::PIVOT_MECHANICAL,
        measure: |o| m::pivot_mechanical(o, PivotStat::TotalCvOverB1Cv),
        ..BASE
    },
    Figure {
        name: "pivot.tp-cv",
        label: "same: T' CV",
        thesis_text: "random",
        unit: "",
        tolerance: Tolerance::Above(0.25),
        spread: Spread::Absolute(0.0625),
        spread_reason: "a quarter of the bound",
        conditions: &c::PIVOT_MECHANICAL,
        measure: |o| m::pivot_mechanical(o, PivotStat::SubsequentCv),
        ..BASE
    },
    Figure {
        name: "pivot.b1-rise",
        label: "same: B1 ops 31-60 over ops 1-5, less 1",
        thesis_text: "rises",
        unit: "",
        tolerance: Tolerance::Above(0.05),
        spread: Spread::Absolute(0.025),
        spread_reason: "half the bound",
        conditions: &c::PIVOT_MECHANICAL,
        measure: |o| m::pivot_mechanical(o, PivotStat::B1Rise),
        ..BASE
    },
    Figure {
        name: "fig510.after-load",
        label: "fig 5.10: T_m after two 20 A ops over T_m before",
        thesis_text: "shorter after",
        unit: "ratio",
        tolerance: Tolerance::Below(1.0),
        spread: Spread::Absolute(0.1),
        spread_reason: "a tenth of T_m",
        conditions: &c::TWO_LOAD_MAKES,
        measure: m::after_load_makes,
        ..BASE
    },
];
