//! The `[sequence]` table: the operation sequence, shared part and the experiment's own.

use super::value::{Ctx, Section, Tab, Val};
use super::{ranges, CampaignError, ExperimentKind};
use serde::{Deserialize, Serialize};
use std::ops::Range;
use toml::Spanned;

/// The part of the operation sequence both experiments have.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sequence {
    /// Number of cycles (Experiment 1) or make operations (Experiment 2).
    pub cycles: u32,
    /// Load on-time after impact, milliseconds.
    pub load_on_ms: f64,
    /// Pause between operations, seconds.
    pub cooldown_s: f64,
}

/// What Experiment 1 does in each cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Exp1Plan {
    /// Mechanical operations per cycle.
    pub mechanical_per_cycle: u16,
    /// Electrical operations per cycle.
    pub electrical_per_cycle: u16,
    /// Additional unrecorded operations before each recorded one.
    pub additional_ops: u16,
}

/// What Experiment 2 records and measures among its operations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Exp2Plan {
    /// Record one operation in this many.
    pub record_every: u32,
    /// Measure contact resistance every this many operations.
    pub resistance_every: u32,
}

/// The experiment a campaign runs, with what only that experiment has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ExperimentPlan {
    /// Experiment 1: d.c. mechanical/electrical bounce cycles.
    Exp1(Exp1Plan),
    /// Experiment 2: a.c. make-only endurance with contact-resistance monitoring.
    Exp2(Exp2Plan),
}

impl ExperimentPlan {
    /// Which experiment.
    pub fn experiment(&self) -> ExperimentKind {
        match self {
            ExperimentPlan::Exp1(_) => ExperimentKind::Exp1,
            ExperimentPlan::Exp2(_) => ExperimentKind::Exp2,
        }
    }

    /// The make operations (recorded or not) of `cycles` cycles (Experiment 2: operations).
    pub fn total_operations(&self, cycles: u32) -> u64 {
        match self {
            ExperimentPlan::Exp1(p) => {
                cycles as u64
                    * (p.mechanical_per_cycle as u64 + p.electrical_per_cycle as u64)
                    * (1 + p.additional_ops as u64)
            }
            ExperimentPlan::Exp2(_) => cycles as u64,
        }
    }
}

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSequence {
    cycles: Option<Spanned<Val>>,
    mechanical_per_cycle: Option<Spanned<Val>>,
    electrical_per_cycle: Option<Spanned<Val>>,
    record_every: Option<Spanned<Val>>,
    resistance_every: Option<Spanned<Val>>,
    additional_ops: Option<Spanned<Val>>,
    pub(super) load_on_ms: Option<Spanned<Val>>,
    cooldown_s: Option<Spanned<Val>>,
}

impl Section for RawSequence {
    const KEY: &'static str = "sequence";
    const HEADER: &'static str = "[sequence]";
    const KEYS: &'static str = "cycles, mechanical_per_cycle, electrical_per_cycle, record_every, resistance_every, additional_ops, load_on_ms, cooldown_s";
}

/// The `[sequence]` table as given (empty when the file has none), with its span.
pub(super) struct SequenceTable<'r> {
    pub(super) raw: &'r RawSequence,
    pub(super) span: Option<Range<usize>>,
}

impl<'r> SequenceTable<'r> {
    /// The table of `raw`, or `empty` when the file has none.
    pub(super) fn of(raw: Option<&'r Spanned<Tab<RawSequence>>>, empty: &'r RawSequence) -> Self {
        match raw {
            Some(s) => SequenceTable {
                raw: &s.get_ref().0,
                span: Some(s.span()),
            },
            None => SequenceTable {
                raw: empty,
                span: None,
            },
        }
    }

    /// Where an error about the load on-time points: the key, else the table.
    pub(super) fn load_on_span(&self) -> Option<Range<usize>> {
        self.raw
            .load_on_ms
            .as_ref()
            .map(|s| s.span())
            .or(self.span.clone())
    }
}

/// The sequence of an `experiment` campaign: the shared part and the experiment's plan.
pub(super) fn parse(
    ctx: &Ctx<'_>,
    table: &SequenceTable<'_>,
    experiment: ExperimentKind,
) -> Result<(Sequence, ExperimentPlan), CampaignError> {
    match experiment {
        ExperimentKind::Exp1 => parse_exp1(ctx, table),
        ExperimentKind::Exp2 => parse_exp2(ctx, table),
    }
}

/// Experiment 1: cycles of mechanical and electrical operations, every one recorded.
fn parse_exp1(
    ctx: &Ctx<'_>,
    table: &SequenceTable<'_>,
) -> Result<(Sequence, ExperimentPlan), CampaignError> {
    let seq = table.raw;
    ctx.not_for(
        &seq.record_every,
        "sequence.record_every",
        "applies to exp2 only (exp1 records every operation)",
    )?;
    ctx.not_for(
        &seq.resistance_every,
        "sequence.resistance_every",
        "applies to exp2 only",
    )?;
    let per_cycle = |v: &Option<Spanned<Val>>, key: &str| ctx.int(v, key, ranges::PER_CYCLE, 5);
    let mech = per_cycle(&seq.mechanical_per_cycle, "sequence.mechanical_per_cycle")?;
    let elec = per_cycle(&seq.electrical_per_cycle, "sequence.electrical_per_cycle")?;
    if mech == 0 && elec == 0 {
        return Err(ctx.err(
            seq.mechanical_per_cycle
                .as_ref()
                .map(|s| s.span())
                .or(table.span.clone()),
            "sequence.mechanical_per_cycle",
            "a cycle needs at least one operation: mechanical_per_cycle and electrical_per_cycle are both 0"
                .to_string(),
        ));
    }
    let cycles = ctx.int(&seq.cycles, "sequence.cycles", ranges::CYCLES, 20)? as u32;
    let additional_ops = ctx.int(
        &seq.additional_ops,
        "sequence.additional_ops",
        ranges::ADDITIONAL_OPS,
        0,
    )? as u16;
    let sequence = parse_timing(ctx, seq, cycles, 90.0)?;
    let plan = Exp1Plan {
        mechanical_per_cycle: mech as u16,
        electrical_per_cycle: elec as u16,
        additional_ops,
    };
    Ok((sequence, ExperimentPlan::Exp1(plan)))
}

/// Experiment 2: make operations, one in `record_every` recorded, a resistance measurement every
/// `resistance_every`.
fn parse_exp2(
    ctx: &Ctx<'_>,
    table: &SequenceTable<'_>,
) -> Result<(Sequence, ExperimentPlan), CampaignError> {
    let seq = table.raw;
    for (v, key) in [
        (&seq.mechanical_per_cycle, "sequence.mechanical_per_cycle"),
        (&seq.electrical_per_cycle, "sequence.electrical_per_cycle"),
        (&seq.additional_ops, "sequence.additional_ops"),
    ] {
        ctx.not_for(v, key, "applies to exp1 only")?;
    }
    let cycles = ctx.int(&seq.cycles, "sequence.cycles", ranges::CYCLES, 10_000)?;
    // More than `cycles` would never record (or measure) at all: refused, not clamped.
    // Left out, they default to 50, or to `cycles` when the campaign is shorter.
    let every = |v: &Option<Spanned<Val>>, key: &str, what: &str| match v {
        None => Ok(50.min(cycles)),
        Some(s) => ctx.int_in(
            s,
            key,
            (ranges::EVERY.0, cycles),
            &format!(", sequence.cycles: more would never {what}"),
        ),
    };
    let record_every = every(&seq.record_every, "sequence.record_every", "record")? as u32;
    let resistance_every = every(
        &seq.resistance_every,
        "sequence.resistance_every",
        "measure",
    )? as u32;
    let sequence = parse_timing(ctx, seq, cycles as u32, 2.0)?;
    let plan = Exp2Plan {
        record_every,
        resistance_every,
    };
    Ok((sequence, ExperimentPlan::Exp2(plan)))
}

/// The shared part: `cycles`, the load on-time and the cool-down (`cooldown_default_s` when left out).
fn parse_timing(
    ctx: &Ctx<'_>,
    seq: &RawSequence,
    cycles: u32,
    cooldown_default_s: f64,
) -> Result<Sequence, CampaignError> {
    let load_on_ms = ctx.float(
        &seq.load_on_ms,
        "sequence.load_on_ms",
        ranges::LOAD_ON_MS,
        130.0,
        "ms",
    )?;
    let cooldown_s = ctx.float(
        &seq.cooldown_s,
        "sequence.cooldown_s",
        ranges::COOLDOWN_S,
        cooldown_default_s,
        "s",
    )?;
    Ok(Sequence {
        cycles,
        load_on_ms,
        cooldown_s,
    })
}
