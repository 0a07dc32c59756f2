//! The conditions each figure is measured under: campaign files run through the firmware in
//! process (as `station run` runs them), or, where a campaign file cannot express the conditions
//! or the station does not measure the quantity, the rig alone ([`super::rig`]).
//!
//! A campaign is built as campaign-file text and parsed and checked as a file would be, so every
//! campaign here is one a user can write and run. Campaign `k` of a condition runs, for report
//! seed `s`, with the campaign seed [`crate::sweep::grid::point_seed`]`(s, k)` (the sweep's
//! derivation): each seed drives every random stream of every campaign of the figure, and two
//! report seeds share no campaign.

use crate::campaign::CampaignFile;
use crate::run::spec_of;
use hal_sim::rig::OperationTruth;
use station_core::record::{CycleRecord, OpKind, OpStatus, ResistanceRecord, ResistanceStatus};
use station_sim::runner::{FinishStatus, SimEvent, Simulation};

/// How a condition is run for one seed.
#[derive(Debug)]
pub enum Runs {
    /// Campaign files (TOML text), in order; run through the firmware.
    Campaigns(fn() -> Vec<String>),
    /// The rig driven directly (hal_sim's calibration harness) with the report seed; the values
    /// of the condition's figures, in the order the figures' measures expect.
    Rig(fn(u64) -> Vec<f64>),
}

/// A set of conditions one or more figures are measured under.
#[derive(Debug)]
pub struct Conditions {
    /// Short name (names the condition in errors and in the run-time line).
    pub name: &'static str,
    /// What is run.
    pub runs: Runs,
}

/// One recorded operation as the report keeps it: the firmware's record (all the report
/// measures from it) and the two quantities of the rig's truth that the station has no way
/// to measure.
#[derive(Clone, Debug)]
pub struct Op {
    /// Cycle number (1-based).
    pub cycle: u32,
    /// Mechanical or electrical.
    pub kind: OpKind,
    /// Whether the analysis found a complete make.
    pub ok: bool,
    /// First impact I1, ms (record).
    pub i1_ms: f64,
    /// First bounce B1, ms (record).
    pub b1_ms: f64,
    /// Total bounce T, ms (record).
    pub total_ms: f64,
    /// Subsequent bounce T', ms (record).
    pub subsequent_ms: f64,
    /// Arc energy, J (record).
    pub arc_energy_j: f64,
    /// Impact velocity, m/s (truth: the station has no velocity transducer).
    pub impact_velocity_m_s: Option<f64>,
    /// Arc extinctions during the bounces (truth).
    pub arc_extinctions: Option<u32>,
    /// Pre-strike arc duration, us (truth: shorter than the record's sample period).
    pub prestrike_us: Option<f64>,
}

/// What one campaign gave: its records, in order.
#[derive(Clone, Debug, Default)]
pub struct CampaignRun {
    /// Recorded operations.
    pub ops: Vec<Op>,
    /// Experiment 1 cycle records.
    pub cycles: Vec<CycleRecord>,
    /// Exact resistance measurements (status `ok`), mOhm, in order.
    pub resistance_mohm: Vec<f64>,
}

impl Op {
    fn of(r: &station_core::record::OperationRecord, t: Option<&OperationTruth>) -> Op {
        Op {
            cycle: r.cycle,
            kind: r.kind,
            ok: r.status == OpStatus::Ok,
            i1_ms: r.intervals[0].as_millis_f64(),
            b1_ms: r.intervals[1].as_millis_f64(),
            total_ms: r.total_bounce.as_millis_f64(),
            subsequent_ms: r.subsequent_bounce.as_millis_f64(),
            arc_energy_j: f64::from(r.arc_energy_j),
            impact_velocity_m_s: t.map(|t| t.impact_velocity_m_s),
            arc_extinctions: t.map(|t| t.arc_extinctions),
            prestrike_us: t.map(|t| t.prestrike_us),
        }
    }
}

fn resistance_of(r: &ResistanceRecord) -> Option<f64> {
    (r.status == ResistanceStatus::Ok).then_some(f64::from(r.resistance_mohm))
}

/// Parses campaign text `text` (the report's own, so an error is a bug named in the message) and
/// gives it `seed`.
pub fn campaign(text: &str, seed: u64) -> Result<CampaignFile, String> {
    let mut c = CampaignFile::parse(text, "model-report campaign")
        .map_err(|e| format!("a figure's campaign is not valid: {e}"))?;
    c.seed = seed;
    Ok(c)
}

/// Runs `campaign` through the firmware in process (the simulated station `station run` drives)
/// and keeps its records; a campaign a fault stopped is an error.
pub fn run_campaign(campaign: &CampaignFile) -> Result<CampaignRun, String> {
    let mut sim = Simulation::new(spec_of(campaign))
        .map_err(|e| format!("the simulator refused campaign {}: {e}", campaign.name))?;
    let mut out = CampaignRun::default();
    while let Some(event) = sim.next_event() {
        match event {
            SimEvent::Operation { record, truth, .. } => {
                out.ops.push(Op::of(&record, truth.as_ref()));
            }
            SimEvent::Cycle(c) => out.cycles.push(c),
            SimEvent::Resistance { record, .. } => {
                out.resistance_mohm.extend(resistance_of(&record));
            }
            SimEvent::Finished(FinishStatus::Stopped(fault)) => {
                return Err(format!(
                    "campaign {} (seed {}) stopped: {fault:?}",
                    campaign.name, campaign.seed
                ));
            }
            _ => {}
        }
    }
    Ok(out)
}

/// An Experiment 1 campaign's text: `contacts` at stop `h` mm, force `f` N, 120 V d.c. at
/// `i` A, `cycles` cycles of `mech` mechanical then `elec` electrical makes.
pub fn exp1(
    contacts: &str,
    (h, f, i): (f64, f64, f64),
    (cycles, mech, elec): (u32, u32, u32),
) -> String {
    format!(
        "name = \"model-report\"\nexperiment = \"exp1\"\ncontacts = \"{contacts}\"\n\
         [rig]\nstop_mm = {h:?}\nforce_n = {f:?}\n[supply]\nkind = \"dc\"\nvoltage_v = 120.0\n\
         current_a = {i:?}\n[sequence]\ncycles = {cycles}\nmechanical_per_cycle = {mech}\n\
         electrical_per_cycle = {elec}\n"
    )
}

/// An Experiment 2 campaign's text: `contacts` at stop `h` mm, force `f` N, 200 V 16 A 50 Hz,
/// `ops` makes, one in `record_every` recorded, the resistance every `resistance_every`.
pub fn exp2(contacts: &str, (h, f): (f64, f64), ops: u32, record_every: u32) -> String {
    exp2_with(contacts, (h, f), ops, (record_every, 50.min(ops)))
}

/// [`exp2`] with the resistance interval given.
pub fn exp2_with(
    contacts: &str,
    (h, f): (f64, f64),
    ops: u32,
    (record_every, resistance_every): (u32, u32),
) -> String {
    format!(
        "name = \"model-report\"\nexperiment = \"exp2\"\ncontacts = \"{contacts}\"\n\
         [rig]\nstop_mm = {h:?}\nforce_n = {f:?}\n[supply]\nkind = \"ac\"\nvoltage_v = 200.0\n\
         current_a = 16.0\nfrequency_hz = 50.0\n[sequence]\ncycles = {ops}\n\
         record_every = {record_every}\nresistance_every = {resistance_every}\n"
    )
}

// Table 5.1 (rivets; thesis 5.2.1, 5.2.2). Each film's make follows its surface history
// (worked-in contacts, then the operations the thesis names before the film).

/// Film 1 (20 A, h 3 mm, F 2.7 N, after 20 A makes): cycles of 10 mechanical then 6 electrical
/// makes; the film is each cycle's sixth electrical make.
pub static FILM_1: Conditions = Conditions {
    name: "table51-film1",
    runs: Runs::Campaigns(|| vec![exp1("rivet", (3.0, 2.7, 20.0), (12, 10, 6))]),
};

/// Films 2 and 3 (20 A, h 3 mm, F 1.4 N): cycles of 3 mechanical then 6 electrical makes. Film 3
/// (after 20 A makes, then 3 mechanical ones) is each cycle's first electrical make, film 2
/// (after 20 A makes) its sixth; the first 3 cycles work the new contacts in.
pub static FILMS_2_3: Conditions = Conditions {
    name: "table51-films2-3",
    runs: Runs::Campaigns(|| vec![exp1("rivet", (3.0, 1.4, 20.0), (15, 3, 6))]),
};

/// Film 5 (no current, h 3.5 mm, F 1.4 N): 60 mechanical makes; the film is any of the last 20.
pub static FILM_5: Conditions = Conditions {
    name: "table51-film5",
    runs: Runs::Campaigns(|| vec![exp1("rivet", (3.5, 1.4, 1.0), (1, 60, 0))]),
};

/// Film 6 (30 A, h 2 mm, F 1.4 N): as film 1.
pub static FILM_6: Conditions = Conditions {
    name: "table51-film6",
    runs: Runs::Campaigns(|| vec![exp1("rivet", (2.0, 1.4, 30.0), (12, 10, 6))]),
};

/// Table 5.3: rivets, h 0.75 mm, F 2.7 N, 12 A, cycle mode 2; 25 cycles, the first 4 dropped
/// while the new contacts harden and the mode-2 surface cycle sets in.
pub static TABLE_5_3: Conditions = Conditions {
    name: "table53",
    runs: Runs::Campaigns(|| vec![exp1("rivet", (0.75, 2.7, 12.0), (25, 5, 5))]),
};

/// Stop settings of the T'_e relation (figs 5.15/5.16) per contact pair and cycle mode, spanning
/// mean T'_m from about 0.2 to 1.5 ms; with the cycles run (cycle mode 2: 4 dropped at the start,
/// mode 1: 20).
pub const RELATION: [(&str, u32, &[f64], u32); 4] = [
    ("rivet", 2, &[0.3, 0.4, 0.6, 0.75, 1.0, 1.5, 1.75], 154),
    ("rivet", 1, &[0.3, 0.5, 0.75, 1.0, 1.5], 520),
    ("pivot", 1, &[0.5, 1.0, 1.75, 2.5, 3.0], 520),
    ("pivot", 2, &[0.4, 0.75, 1.2, 2.0], 124),
];

/// The campaigns of [`RELATION`] entry `k`: one per stop setting, 12 A, F 2.7 N.
pub fn relation_campaigns(k: usize) -> Vec<String> {
    let (contacts, mode, stops, cycles) = RELATION[k];
    let per = if mode == 1 { 1 } else { 5 };
    stops
        .iter()
        .map(|&h| exp1(contacts, (h, 2.7, 12.0), (cycles, per, per)))
        .collect()
}

/// T'_e relation, rivets, cycle mode 2.
pub static RELATION_RIVET_2: Conditions = Conditions {
    name: "relation-rivet-mode2",
    runs: Runs::Campaigns(|| relation_campaigns(0)),
};
/// T'_e relation, rivets, cycle mode 1.
pub static RELATION_RIVET_1: Conditions = Conditions {
    name: "relation-rivet-mode1",
    runs: Runs::Campaigns(|| relation_campaigns(1)),
};
/// T'_e relation, pivots, cycle mode 1.
pub static RELATION_PIVOT_1: Conditions = Conditions {
    name: "relation-pivot-mode1",
    runs: Runs::Campaigns(|| relation_campaigns(2)),
};
/// T'_e relation, pivots, cycle mode 2.
pub static RELATION_PIVOT_2: Conditions = Conditions {
    name: "relation-pivot-mode2",
    runs: Runs::Campaigns(|| relation_campaigns(3)),
};

/// K1 at 12 A, h 1 mm, F 2.7 N (fig 5.13, Table 5.3): pivots and rivets in cycle mode 1 (120
/// cycles, the first 20 dropped), rivets in cycle mode 2 (24 cycles, the first 4 dropped).
pub static K1: Conditions = Conditions {
    name: "k1",
    runs: Runs::Campaigns(|| {
        vec![
            exp1("pivot", (1.0, 2.7, 12.0), (120, 1, 1)),
            exp1("rivet", (1.0, 2.7, 12.0), (120, 1, 1)),
            exp1("rivet", (1.0, 2.7, 12.0), (24, 5, 5)),
        ]
    }),
};

/// 1000 mechanical makes on new pivot contacts, h 1 mm, F 2.7 N (fig 5.8).
pub static PIVOT_MECHANICAL: Conditions = Conditions {
    name: "pivot-mechanical",
    runs: Runs::Campaigns(|| vec![exp1("pivot", (1.0, 2.7, 20.0), (1000, 1, 0))]),
};

/// Two 20 A makes inside a run of mechanical ones (fig 5.10): pivots, h 1 mm, F 2.7 N; cycles
/// of 40 mechanical then 2 electrical makes.
pub static TWO_LOAD_MAKES: Conditions = Conditions {
    name: "fig5.10",
    runs: Runs::Campaigns(|| vec![exp1("pivot", (1.0, 2.7, 20.0), (6, 40, 2))]),
};

/// The eq. 2.26 energy check (5.4.4): 334 electrical makes each, pivots 12 A h 1 mm, rivets
/// 12 A h 0.75 mm, rivets 30 A h 1.5 mm; F 2.7 N.
pub static ENERGY: Conditions = Conditions {
    name: "energy",
    runs: Runs::Campaigns(|| {
        vec![
            exp1("pivot", (1.0, 2.7, 12.0), (334, 0, 1)),
            exp1("rivet", (0.75, 2.7, 12.0), (334, 0, 1)),
            exp1("rivet", (1.5, 2.7, 30.0), (334, 0, 1)),
        ]
    }),
};

/// Experiment 2 (5.4): a.c. make-only endurance, 200 V 16 A 50 Hz, h 0.5 mm, F 1.4 N, 10,000
/// makes, one in 10 recorded, the resistance every 50; rivets then pivots.
pub static AC_ENDURANCE: Conditions = Conditions {
    name: "ac-endurance",
    runs: Runs::Campaigns(|| {
        vec![
            exp2("rivet", (0.5, 1.4), 10_000, 10),
            exp2("pivot", (0.5, 1.4), 10_000, 10),
        ]
    }),
};

/// Forces of the resistance-against-force figure (fig 5.25), N.
pub const FORCES: [f64; 5] = [0.5, 1.0, 1.4, 2.0, 3.0];

/// Resistance against force (fig 5.25): one a.c. endurance campaign of 200 makes per force
/// (rivets, h 0.5 mm), the resistance every 50.
pub static RESISTANCE_FORCE: Conditions = Conditions {
    name: "resistance-force",
    runs: Runs::Campaigns(|| {
        FORCES
            .iter()
            .map(|&f| exp2("rivet", (0.5, f), 200, 50))
            .collect()
    }),
};

/// a.c. arcs at a larger gap (rivets, h 1 mm, F 1.4 N): 200 makes, every one recorded.
pub static AC_ARCS: Conditions = Conditions {
    name: "ac-arcs",
    runs: Runs::Campaigns(|| vec![exp2_with("rivet", (1.0, 1.4), 200, (1, 200))]),
};
