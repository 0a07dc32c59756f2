//! The energy check, Experiment 2's a.c. endurance, the contact resistance, wear, and the
//! figures of the rig's own mechanisms (a.c. extinction, pre-strike, load on-time).

use super::{Figure, BASE, EVERY_SEED, MARGIN};
use crate::model_report::conditions as c;
use crate::model_report::measures::{self as m, Resistance};
use crate::model_report::rig;
use crate::model_report::{Spread, Tolerance};

/// The arc's energy in the records against eq. 2.26 (5.4.4: 152.05 J measured against 155.07 J).
pub static ENERGY: [Figure; 3] = [
    Figure {
        name: "energy.pivot-12a",
        label: "eq. 2.26 vs v*i, 334 ops: pivot 12 A h 1 (v*i over eq. 2.26, less 1)",
        thesis: 152.05 / 155.07 - 1.0,
        thesis_text: "152.05 vs 155.07 J",
        unit: "",
        tolerance: Tolerance::Range(-0.05, 0.05),
        conditions: &c::ENERGY,
        measure: |o| m::energy(o, 0),
        ..BASE
    },
    Figure {
        name: "energy.rivet-12a",
        label: "same, rivet 12 A h 0.75",
        thesis: 0.0,
        thesis_text: "eq. 2.26",
        unit: "",
        tolerance: Tolerance::Range(-0.05, 0.05),
        conditions: &c::ENERGY,
        measure: |o| m::energy(o, 1),
        ..BASE
    },
    Figure {
        name: "energy.rivet-30a",
        label: "same, rivet 30 A h 1.5",
        thesis: 0.0,
        thesis_text: "eq. 2.26",
        unit: "",
        tolerance: Tolerance::Range(-0.05, 0.05),
        conditions: &c::ENERGY,
        measure: |o| m::energy(o, 2),
        ..BASE
    },
];

/// Experiment 2's mean bounce (5.4.2), 10,000 a.c. makes at h 0.5 mm, F 1.4 N.
pub static AC_ENDURANCE: [Figure; 3] = [
    Figure {
        name: "ac.rivet-bounce",
        label: "a.c. mean bounce, 10,000 ops (1 in 10 recorded), h 0.5, F 1.4: rivet",
        thesis: 2.13,
        thesis_text: "2.13",
        unit: "ms",
        tolerance: Tolerance::Relative(0.25),
        conditions: &c::AC_ENDURANCE,
        measure: |o| m::ac_bounce(o, 0),
        ..BASE
    },
    Figure {
        name: "ac.pivot-bounce",
        label: "same: pivot",
        thesis: 1.52,
        thesis_text: "1.52",
        unit: "ms",
        tolerance: Tolerance::Relative(0.25),
        conditions: &c::AC_ENDURANCE,
        measure: |o| m::ac_bounce(o, 1),
        ..BASE
    },
    Figure {
        name: "ac.rivet-over-pivot",
        label: "same: rivet / pivot",
        thesis: 2.13 / 1.52,
        thesis_text: "1.40",
        unit: "ratio",
        tolerance: Tolerance::Above(1.15),
        spread: Spread::OfMargin(0.5),
        spread_reason: MARGIN,
        digits: 2,
        conditions: &c::AC_ENDURANCE,
        measure: m::ac_ratio,
        ..BASE
    },
];

/// The contact resistance (figs 5.22, 5.25).
pub static RESISTANCE: [Figure; 7] = [
    Figure {
        name: "resistance.rivet-min",
        label: "rivet R over 10,000 a.c. ops (200 V 16 A, F 1.4), every 50: lowest",
        thesis: 0.3,
        thesis_text: "~0.3, stable",
        unit: "mOhm",
        tolerance: Tolerance::Above(0.2),
        spread: Spread::OfMargin(0.5),
        spread_reason: MARGIN,
        conditions: &c::AC_ENDURANCE,
        measure: |o| m::resistance(o, 0, Resistance::Min),
        ..BASE
    },
    Figure {
        name: "resistance.rivet-max",
        label: "same: highest",
        thesis: 0.3,
        thesis_text: "~0.3, stable",
        unit: "mOhm",
        tolerance: Tolerance::Below(0.5),
        spread: Spread::OfMargin(0.5),
        spread_reason: MARGIN,
        conditions: &c::AC_ENDURANCE,
        measure: |o| m::resistance(o, 0, Resistance::Max),
        ..BASE
    },
    Figure {
        name: "resistance.rivet-drift",
        label: "same: last 20 over first 20 measurements, less 1",
        thesis: 0.0,
        thesis_text: "stable",
        unit: "",
        tolerance: Tolerance::Range(-0.25, 0.25),
        conditions: &c::AC_ENDURANCE,
        measure: |o| m::resistance(o, 0, Resistance::Drift),
        ..BASE
    },
    Figure {
        name: "resistance.pivot-max",
        label: "pivot R, same conditions: highest",
        thesis_text: "< 1",
        unit: "mOhm",
        tolerance: Tolerance::Below(1.0),
        spread: Spread::Absolute(0.25),
        spread_reason: "a quarter of the bound",
        conditions: &c::AC_ENDURANCE,
        measure: |o| m::resistance(o, 1, Resistance::Max),
        ..BASE
    },
    Figure {
        name: "resistance.falls-with-force",
        label: "rivet R at F 0.5, 1, 1.4, 2, 3 N (200 a.c. ops each): steps that fall, of 4",
        thesis: 4.0,
        thesis_text: "falls",
        unit: "steps",
        tolerance: Tolerance::Range(4.0, 4.0),
        spread: Spread::Absolute(0.0),
        spread_reason: EVERY_SEED,
        digits: 1,
        conditions: &c::RESISTANCE_FORCE,
        measure: m::resistance_falls,
        ..BASE
    },
    Figure {
        name: "resistance.reseat-1",
        label: "re-seating at 2 N: R after the first over before",
        thesis: 0.48 / 0.24,
        thesis_text: "0.24 -> 0.48",
        unit: "ratio",
        tolerance: Tolerance::Above(1.5),
        spread: Spread::OfMargin(0.5),
        spread_reason: MARGIN,
        digits: 2,
        source: "truth (a campaign cannot re-seat the contacts)",
        conditions: &rig::RESEATING,
        measure: |o| m::rig_value(o, 0),
    },
    Figure {
        name: "resistance.reseat-2",
        label: "same: after the second over after the first",
        thesis: 0.9 / 0.48,
        thesis_text: "0.48 -> 0.9",
        unit: "ratio",
        tolerance: Tolerance::Above(1.5),
        spread: Spread::OfMargin(0.5),
        spread_reason: MARGIN,
        digits: 2,
        source: "truth (a campaign cannot re-seat the contacts)",
        conditions: &rig::RESEATING,
        measure: |o| m::rig_value(o, 1),
    },
];

const LAYER: &str = "truth (the station does not see the contact layer)";

/// Wear, and the rig's own mechanisms.
pub static RIG: [Figure; 8] = [
    Figure {
        name: "wear.rivet-10k",
        label: "rivet layer worn to copper in 10,000 a.c. makes, 200 V 16 A (1 yes, 0 no)",
        thesis: 0.0,
        thesis_text: "no (fig 5.23)",
        unit: "",
        tolerance: Tolerance::Range(0.0, 0.0),
        spread: Spread::Absolute(0.0),
        spread_reason: EVERY_SEED,
        digits: 1,
        source: LAYER,
        conditions: &rig::WEAR,
        measure: |o| m::rig_value(o, 0),
    },
    Figure {
        name: "wear.pivot-10k",
        label: "pivot inlay, same",
        thesis: 0.0,
        thesis_text: "no (fig 5.24)",
        unit: "",
        tolerance: Tolerance::Range(0.0, 0.0),
        spread: Spread::Absolute(0.0),
        spread_reason: EVERY_SEED,
        digits: 1,
        source: LAYER,
        conditions: &rig::WEAR,
        measure: |o| m::rig_value(o, 1),
    },
    Figure {
        name: "wear.inlay-through",
        label: "thin (0.06 mm) inlay worn to copper, 16 A: rig make",
        thesis_text: "~1,000 hand makes, 10x the rig's severity",
        unit: "makes",
        tolerance: Tolerance::Range(10_000.0, 20_000.0),
        digits: 0,
        source: LAYER,
        conditions: &rig::WEAR,
        measure: |o| m::rig_value(o, 2),
        ..BASE
    },
    Figure {
        name: "wear.copper-resistance",
        label: "pivot R 3,000 makes after copper shows over R new",
        thesis_text: "rises (2.5.5, 4.9.2)",
        unit: "ratio",
        tolerance: Tolerance::Above(1.2),
        spread: Spread::Absolute(0.1),
        spread_reason: "half the bound's distance from 1 (no rise)",
        digits: 2,
        source: "truth (the rig's resistance, probed as Experiment 2 does)",
        conditions: &rig::WEAR,
        measure: |o| m::rig_value(o, 3),
        ..BASE
    },
    Figure {
        name: "rig.ac-extinction",
        label: "a.c. arcs out during a bounce (rivet h 1, F 1.4, 200 makes): share of makes",
        thesis_text: "some, not all",
        unit: "",
        tolerance: Tolerance::Range(0.05, 0.95),
        source: "truth (the records do not say why an arc ended)",
        conditions: &c::AC_ARCS,
        measure: m::extinction_share,
        ..BASE
    },
    Figure {
        name: "rig.prestrike-share",
        label: "same: share of makes with a pre-strike arc",
        thesis_text: "happens",
        unit: "",
        tolerance: Tolerance::Above(0.0),
        spread: Spread::Absolute(0.15),
        spread_reason: "half the model's pre-strike probability",
        source: "truth (a pre-strike is shorter than the record's sample period)",
        conditions: &c::AC_ARCS,
        measure: m::prestrike_share,
        ..BASE
    },
    Figure {
        name: "rig.prestrike-longest",
        label: "same: longest pre-strike arc",
        thesis: 10.0,
        thesis_text: "< 10",
        unit: "us",
        tolerance: Tolerance::Below(10.0),
        spread: Spread::Absolute(2.5),
        spread_reason: "a quarter of the bound",
        digits: 2,
        source: "truth (a pre-strike is shorter than the record's sample period)",
        conditions: &c::AC_ARCS,
        measure: m::prestrike_longest,
    },
    Figure {
        name: "rig.load-on-time",
        label: "next mechanical B1 after a 40 s load on-time over after 130 ms, less 1",
        thesis_text: "softened (5.3.2)",
        unit: "",
        tolerance: Tolerance::Below(-0.03),
        spread: Spread::Absolute(0.015),
        spread_reason: "half the bound",
        source: "truth (a campaign's load on-time is at most 2 s)",
        conditions: &rig::LOAD_ON_TIME,
        measure: |o| m::rig_value(o, 0),
        ..BASE
    },
];
