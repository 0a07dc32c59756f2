//! Campaign files: the TOML description of a simulated test campaign, parsed and validated.
//!
//! ```
//! let text = r#"
//! name = "demo"
//! experiment = "exp1"
//! contacts = "rivet"
//! [rig]
//! stop_mm = 0.75
//! force_n = 2.7
//! [supply]
//! kind = "dc"
//! voltage_v = 120
//! current_a = 12
//! [sequence]
//! cycles = 2
//! mechanical_per_cycle = 5
//! electrical_per_cycle = 5
//! "#;
//! let c = contact_station::campaign::Campaign::parse(text, "demo.toml").unwrap();
//! assert_eq!(c.sequence.cycles, 2);
//! assert_eq!(c.stop_mm, vec![0.75]);
//! ```
//!
//! # Contract
//! - Every key is checked: unknown keys, wrong types, out-of-range values and keys that do not apply to the
//!   chosen experiment are errors. A [`CampaignError`] names the file, the line and column, the key, the
//!   offending value and the allowed range.
//! - Keys that are left out take the documented defaults (docs/campaigns.md), which are the thesis' values.

use hal_sim::faults::StuckPosition;
use serde::{Deserialize, Serialize};
use std::fmt;
use toml::Spanned;
use value::{Ctx, FaultList, Section, Tab, Val};

pub(crate) mod value;

/// Which experiment a campaign runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Experiment {
    /// Experiment 1: d.c. mechanical/electrical bounce cycles.
    Exp1,
    /// Experiment 2: a.c. make-only endurance with contact-resistance monitoring.
    Exp2,
}

/// Which contact pair is mounted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Contacts {
    /// Ag/Ni 80/20 overlay rivets on copper.
    Rivet,
    /// Copper pivot on a fine-silver-inlaid copper blade.
    Pivot,
}

/// Kind of load supply.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SupplyKind {
    /// Rectified d.c. supply (resistive load).
    Dc,
    /// 50 Hz a.c. through the isolating transformer.
    Ac,
}

/// The load supply.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Supply {
    /// d.c. or a.c.
    pub kind: SupplyKind,
    /// Open-circuit voltage (d.c.) or r.m.s. voltage (a.c.), volts.
    pub voltage_v: f64,
    /// Steady load current (d.c.) or r.m.s. current (a.c.), amperes.
    pub current_a: f64,
    /// Mains frequency (a.c.), hertz.
    pub frequency_hz: f64,
}

/// The operation sequence.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sequence {
    /// Number of cycles (Experiment 1) or make operations (Experiment 2).
    pub cycles: u32,
    /// Experiment 1: mechanical operations per cycle.
    pub mechanical_per_cycle: u16,
    /// Experiment 1: electrical operations per cycle.
    pub electrical_per_cycle: u16,
    /// Experiment 2: record one operation in this many.
    pub record_every: u32,
    /// Experiment 2: measure contact resistance every this many operations.
    pub resistance_every: u32,
    /// Experiment 1: additional unrecorded operations before each recorded one.
    pub additional_ops: u16,
    /// Load on-time after impact, milliseconds.
    pub load_on_ms: f64,
    /// Pause between operations, seconds.
    pub cooldown_s: f64,
}

/// A fault to inject into the simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FaultInjection {
    /// What fails.
    pub kind: FaultKind,
    /// From which operation number (1-based) on.
    pub at_op: u32,
    /// For `bus_errors`: how many transfers fail.
    pub count: u32,
    /// For `stuck_changeover` and `stuck_load`: where the relay stays.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position: Option<StuckPosition>,
}

/// The faults a campaign can inject.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// The contacts weld: they do not open on the lift.
    Weld,
    /// The solenoid does not lift the arm.
    SolenoidFailure,
    /// The recorder stops answering on the bus.
    RecorderSilent,
    /// Transfers on the bus fail.
    BusErrors,
    /// The supply change-over relay sticks (released by default, or energised).
    StuckChangeover,
    /// The load relays stick (released by default: they do not close; or energised).
    StuckLoad,
    /// The operator stops the test.
    OperatorStop,
}

impl FaultKind {
    const NAMES: &'static str =
        "weld, solenoid_failure, recorder_silent, bus_errors, stuck_changeover, stuck_load, operator_stop";

    fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "weld" => FaultKind::Weld,
            "solenoid_failure" => FaultKind::SolenoidFailure,
            "recorder_silent" => FaultKind::RecorderSilent,
            "bus_errors" => FaultKind::BusErrors,
            "stuck_changeover" => FaultKind::StuckChangeover,
            "stuck_load" => FaultKind::StuckLoad,
            "operator_stop" => FaultKind::OperatorStop,
            _ => return None,
        })
    }
}

/// A validated campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Campaign {
    /// Name, used in the summary and the default output directory.
    pub name: String,
    /// Which experiment.
    pub experiment: Experiment,
    /// Random seed of the simulation.
    pub seed: u64,
    /// Which contact pair.
    pub contacts: Contacts,
    /// Stop settings h in mm: one value, or one per block of cycles (a sweep).
    pub stop_mm: Vec<f64>,
    /// Static contact force F in newtons.
    pub force_n: f64,
    /// The load supply.
    pub supply: Supply,
    /// The operation sequence.
    pub sequence: Sequence,
    /// Operation numbers whose voltage and current traces are kept and plotted.
    pub trace_ops: Vec<u32>,
    /// Faults to inject.
    pub faults: Vec<FaultInjection>,
}

/// What is wrong with a campaign file, and where.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CampaignError {
    /// The file.
    pub file: String,
    /// 1-based line and column, when known.
    pub position: Option<(usize, usize)>,
    /// The key (dotted path), when known.
    pub key: Option<String>,
    /// What is wrong, with the value and the allowed range.
    pub message: String,
}

impl fmt::Display for CampaignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some((line, col)) = self.position {
            write!(f, ":{line}:{col}")?;
        }
        write!(f, ": ")?;
        if let Some(key) = &self.key {
            write!(f, "key `{key}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for CampaignError {}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCampaign {
    name: Option<Spanned<Val>>,
    experiment: Spanned<Val>,
    seed: Option<Spanned<Val>>,
    contacts: Option<Spanned<Val>>,
    rig: Option<Spanned<Tab<RawRig>>>,
    supply: Option<Spanned<Tab<RawSupply>>>,
    sequence: Option<Spanned<Tab<RawSequence>>>,
    output: Option<Spanned<Tab<RawOutput>>>,
    #[serde(default)]
    fault: FaultList<RawFault>,
    /// A sweep file's grid (`station sweep`); refused in a campaign file.
    sweep: Option<Spanned<Val>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRig {
    stop_mm: Option<Spanned<Val>>,
    force_n: Option<Spanned<Val>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSupply {
    kind: Option<Spanned<Val>>,
    voltage_v: Option<Spanned<Val>>,
    current_a: Option<Spanned<Val>>,
    frequency_hz: Option<Spanned<Val>>,
}

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSequence {
    cycles: Option<Spanned<Val>>,
    mechanical_per_cycle: Option<Spanned<Val>>,
    electrical_per_cycle: Option<Spanned<Val>>,
    record_every: Option<Spanned<Val>>,
    resistance_every: Option<Spanned<Val>>,
    additional_ops: Option<Spanned<Val>>,
    load_on_ms: Option<Spanned<Val>>,
    cooldown_s: Option<Spanned<Val>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    trace_ops: Option<Spanned<Val>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFault {
    kind: Spanned<Val>,
    at_op: Spanned<Val>,
    count: Option<Spanned<Val>>,
    position: Option<Spanned<Val>>,
}

macro_rules! section {
    ($t:ty, $key:literal, $header:literal, $keys:literal) => {
        impl Section for $t {
            const KEY: &'static str = $key;
            const HEADER: &'static str = $header;
            const KEYS: &'static str = $keys;
        }
    };
}
section!(RawRig, "rig", "[rig]", "stop_mm, force_n");
section!(
    RawSupply,
    "supply",
    "[supply]",
    "kind, voltage_v, current_a, frequency_hz"
);
section!(
    RawSequence,
    "sequence",
    "[sequence]",
    "cycles, mechanical_per_cycle, electrical_per_cycle, record_every, resistance_every, additional_ops, load_on_ms, cooldown_s"
);
section!(RawOutput, "output", "[output]", "trace_ops");
section!(
    RawFault,
    "fault",
    "[[fault]]",
    "kind, at_op, count, position"
);

/// Allowed ranges (inclusive), one place for the checks and the docs.
pub mod limits {
    /// Stop setting h, mm.
    pub const STOP_MM: (f64, f64) = (0.1, 5.0);
    /// Static force F, N.
    pub const FORCE_N: (f64, f64) = (0.5, 5.0);
    /// d.c. supply voltage, V.
    pub const DC_VOLTAGE_V: (f64, f64) = (1.0, 250.0);
    /// a.c. r.m.s. supply voltage, V.
    pub const AC_VOLTAGE_V: (f64, f64) = (50.0, 250.0);
    /// Load current, A (the load relays carry up to 40 A).
    pub const CURRENT_A: (f64, f64) = (0.1, 40.0);
    /// Mains frequency, Hz.
    pub const FREQUENCY_HZ: (f64, f64) = (40.0, 70.0);
    /// Cycles.
    pub const CYCLES: (i64, i64) = (1, 1_000_000);
    /// Operations of one kind per cycle.
    pub const PER_CYCLE: (i64, i64) = (0, 100);
    /// record_every / resistance_every.
    pub const EVERY: (i64, i64) = (1, 1_000_000);
    /// Additional unrecorded operations.
    pub const ADDITIONAL_OPS: (i64, i64) = (0, 1_000);
    /// Load on-time, ms.
    pub const LOAD_ON_MS: (f64, f64) = (1.0, 2_000.0);
    /// Cool-down, s.
    pub const COOLDOWN_S: (f64, f64) = (0.0, 3_600.0);
    /// How many stop settings a sweep may list.
    pub const MAX_SWEEP: usize = 100;
}

impl Campaign {
    /// Reads and validates a campaign file: a regular file of at most [`crate::input::MAX_BYTES`]
    /// of UTF-8 text ([`crate::input::read_campaign_file`]).
    pub fn load(path: &std::path::Path) -> Result<Campaign, CampaignError> {
        let text = crate::input::read_campaign_file(path)?;
        Campaign::parse(&text, &path.display().to_string())
    }

    /// Parses and validates campaign text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Campaign, CampaignError> {
        Campaign::parse_inner(text, file, false)
    }

    /// Parses and validates the campaign part of a sweep file (its `[sweep]` table is read by
    /// [`crate::sweep`]).
    pub(crate) fn parse_sweep_base(text: &str, file: &str) -> Result<Campaign, CampaignError> {
        Campaign::parse_inner(text, file, true)
    }

    /// Re-checks the plan of a campaign changed from a validated one (a sweep's grid point):
    /// errors name `file` and `key` (the sweep key whose values made the point).
    pub(crate) fn check_point(&self, file: &str, key: &str) -> Result<(), CampaignError> {
        let ctx = Ctx { file, text: "" };
        self.check_plan(&ctx, None).map_err(|mut e| {
            e.key = Some(e.key.map_or(key.to_string(), |k| format!("{key} -> {k}")));
            e
        })
    }

    fn parse_inner(text: &str, file: &str, sweep_allowed: bool) -> Result<Campaign, CampaignError> {
        let ctx = Ctx { file, text };
        let raw: RawCampaign = toml::from_str(text).map_err(|e| ctx.toml_error(&e))?;
        if let (Some(s), false) = (&raw.sweep, sweep_allowed) {
            return Err(ctx.err(
                Some(s.span()),
                "sweep",
                "a [sweep] table makes a sweep file: run it with `station sweep FILE`".into(),
            ));
        }

        let experiment = ctx.choice(
            &raw.experiment,
            "experiment",
            &[("exp1", Experiment::Exp1), ("exp2", Experiment::Exp2)],
        )?;
        let name = match &raw.name {
            Some(n) => {
                const RULE: &str = "1 to 80 characters: letters, digits, space, - _ .; not . or ..";
                let s = ctx.string(n, "name", RULE)?.trim();
                // The name is the default output directory out/<name>: one plain path component.
                let one_component = matches!(
                    std::path::Path::new(s).components().collect::<Vec<_>>()[..],
                    [std::path::Component::Normal(_)]
                );
                let ok = !s.is_empty()
                    && s.len() <= 80
                    && one_component
                    && s.chars()
                        .all(|c| c.is_ascii_alphanumeric() || "-_. ".contains(c));
                if !ok {
                    return Err(ctx.err(
                        Some(n.span()),
                        "name",
                        format!("value \"{}\" is not a valid name ({RULE})", value::short(s)),
                    ));
                }
                s.to_string()
            }
            None => match experiment {
                Experiment::Exp1 => "exp1".to_string(),
                Experiment::Exp2 => "exp2".to_string(),
            },
        };
        let seed = ctx.int(&raw.seed, "seed", (0, i64::MAX), 1)? as u64;
        let contacts = match &raw.contacts {
            Some(c) => ctx.choice(
                c,
                "contacts",
                &[("rivet", Contacts::Rivet), ("pivot", Contacts::Pivot)],
            )?,
            None => Contacts::Rivet,
        };

        // [rig]
        let (stop_mm, force_n) = match &raw.rig {
            None => (vec![0.75], 2.7),
            Some(rig) => {
                let rig = &rig.get_ref().0;
                let stops = match &rig.stop_mm {
                    None => vec![0.75],
                    Some(s) => {
                        let range = limits::STOP_MM;
                        let values: Vec<f64> = match s.get_ref() {
                            Val::Array(v) => v
                                .iter()
                                .map(|x| ctx.number_in(x, "rig.stop_mm", range, "mm"))
                                .collect::<Result<_, _>>()?,
                            Val::Int(_) | Val::Float(_) => {
                                vec![ctx.number_in(s, "rig.stop_mm", range, "mm")?]
                            }
                            _ => {
                                return Err(ctx.wrong_type(
                                    s,
                                    "rig.stop_mm",
                                    &format!(
                                    "a number or a list of 1 to {} numbers (allowed {} to {} mm)",
                                    limits::MAX_SWEEP,
                                    range.0,
                                    range.1
                                ),
                                ))
                            }
                        };
                        if values.is_empty() || values.len() > limits::MAX_SWEEP {
                            return Err(ctx.err(
                                Some(s.span()),
                                "rig.stop_mm",
                                format!(
                                    "a sweep lists 1 to {} stop settings, not {}",
                                    limits::MAX_SWEEP,
                                    values.len()
                                ),
                            ));
                        }
                        values
                    }
                };
                (
                    stops,
                    ctx.float(&rig.force_n, "rig.force_n", limits::FORCE_N, 2.7, "N")?,
                )
            }
        };

        // [supply]
        let default_kind = match experiment {
            Experiment::Exp1 => SupplyKind::Dc,
            Experiment::Exp2 => SupplyKind::Ac,
        };
        let supply = match &raw.supply {
            None => default_supply(default_kind),
            Some(sp) => {
                let span = sp.span();
                let sp = &sp.get_ref().0;
                let kind = match &sp.kind {
                    Some(k) => ctx.choice(
                        k,
                        "supply.kind",
                        &[("dc", SupplyKind::Dc), ("ac", SupplyKind::Ac)],
                    )?,
                    None => default_kind,
                };
                if experiment == Experiment::Exp1 && kind != SupplyKind::Dc {
                    return Err(ctx.err(
                        sp.kind.as_ref().map(|k| k.span()).or(Some(span)),
                        "supply.kind",
                        "Experiment 1 is the d.c. bounce study: the supply must be \"dc\""
                            .to_string(),
                    ));
                }
                let d = default_supply(kind);
                let (vrange, vunit) = match kind {
                    SupplyKind::Dc => (limits::DC_VOLTAGE_V, "V"),
                    SupplyKind::Ac => (limits::AC_VOLTAGE_V, "V r.m.s."),
                };
                let voltage_v = ctx.float(
                    &sp.voltage_v,
                    "supply.voltage_v",
                    vrange,
                    d.voltage_v,
                    vunit,
                )?;
                let current_a = ctx.float(
                    &sp.current_a,
                    "supply.current_a",
                    limits::CURRENT_A,
                    d.current_a,
                    "A",
                )?;
                let frequency_hz = match kind {
                    SupplyKind::Ac => ctx.float(
                        &sp.frequency_hz,
                        "supply.frequency_hz",
                        limits::FREQUENCY_HZ,
                        50.0,
                        "Hz",
                    )?,
                    SupplyKind::Dc => {
                        ctx.not_for(
                            &sp.frequency_hz,
                            "supply.frequency_hz",
                            "applies to an a.c. supply only",
                        )?;
                        0.0
                    }
                };
                Supply {
                    kind,
                    voltage_v,
                    current_a,
                    frequency_hz,
                }
            }
        };

        // [sequence]
        let empty = RawSequence::default();
        let (seq, seq_span) = match &raw.sequence {
            Some(s) => (&s.get_ref().0, Some(s.span())),
            None => (&empty, None),
        };
        let sequence = match experiment {
            Experiment::Exp1 => {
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
                let mech = ctx.int(
                    &seq.mechanical_per_cycle,
                    "sequence.mechanical_per_cycle",
                    limits::PER_CYCLE,
                    5,
                )?;
                let elec = ctx.int(
                    &seq.electrical_per_cycle,
                    "sequence.electrical_per_cycle",
                    limits::PER_CYCLE,
                    5,
                )?;
                if mech == 0 && elec == 0 {
                    return Err(ctx.err(
                        seq.mechanical_per_cycle.as_ref().map(|s| s.span()).or(seq_span),
                        "sequence.mechanical_per_cycle",
                        "a cycle needs at least one operation: mechanical_per_cycle and electrical_per_cycle are both 0"
                            .to_string(),
                    ));
                }
                Sequence {
                    cycles: ctx.int(&seq.cycles, "sequence.cycles", limits::CYCLES, 20)? as u32,
                    mechanical_per_cycle: mech as u16,
                    electrical_per_cycle: elec as u16,
                    record_every: 1,
                    resistance_every: 0,
                    additional_ops: ctx.int(
                        &seq.additional_ops,
                        "sequence.additional_ops",
                        limits::ADDITIONAL_OPS,
                        0,
                    )? as u16,
                    load_on_ms: ctx.float(
                        &seq.load_on_ms,
                        "sequence.load_on_ms",
                        limits::LOAD_ON_MS,
                        130.0,
                        "ms",
                    )?,
                    cooldown_s: ctx.float(
                        &seq.cooldown_s,
                        "sequence.cooldown_s",
                        limits::COOLDOWN_S,
                        90.0,
                        "s",
                    )?,
                }
            }
            Experiment::Exp2 => {
                ctx.not_for(
                    &seq.mechanical_per_cycle,
                    "sequence.mechanical_per_cycle",
                    "applies to exp1 only",
                )?;
                ctx.not_for(
                    &seq.electrical_per_cycle,
                    "sequence.electrical_per_cycle",
                    "applies to exp1 only",
                )?;
                ctx.not_for(
                    &seq.additional_ops,
                    "sequence.additional_ops",
                    "applies to exp1 only",
                )?;
                let cycles = ctx.int(&seq.cycles, "sequence.cycles", limits::CYCLES, 10_000)?;
                // More than `cycles` would never record (or measure) at all: refused, not clamped.
                // Left out, they default to 50, or to `cycles` when the campaign is shorter.
                let every = |v: &Option<Spanned<Val>>, key: &str, what: &str| match v {
                    None => Ok(50.min(cycles)),
                    Some(s) => ctx.int_in(
                        s,
                        key,
                        (limits::EVERY.0, cycles),
                        &format!(", sequence.cycles: more would never {what}"),
                    ),
                };
                Sequence {
                    cycles: cycles as u32,
                    mechanical_per_cycle: 0,
                    electrical_per_cycle: 0,
                    record_every: every(&seq.record_every, "sequence.record_every", "record")?
                        as u32,
                    resistance_every: every(
                        &seq.resistance_every,
                        "sequence.resistance_every",
                        "measure",
                    )? as u32,
                    additional_ops: 0,
                    load_on_ms: ctx.float(
                        &seq.load_on_ms,
                        "sequence.load_on_ms",
                        limits::LOAD_ON_MS,
                        130.0,
                        "ms",
                    )?,
                    cooldown_s: ctx.float(
                        &seq.cooldown_s,
                        "sequence.cooldown_s",
                        limits::COOLDOWN_S,
                        2.0,
                        "s",
                    )?,
                }
            }
        };

        // A sweep splits the cycles (exp2: operations) between its values: each needs one at least.
        if let (Some(rig), true) = (&raw.rig, stop_mm.len() as u64 > sequence.cycles as u64) {
            let span = rig.get_ref().0.stop_mm.as_ref().map(|s| s.span());
            return Err(ctx.err(
                span,
                "rig.stop_mm",
                format!(
                    "a sweep of {} stop settings needs at least as many cycles, not {} \
                     (sequence.cycles): the last values would never run",
                    stop_mm.len(),
                    sequence.cycles
                ),
            ));
        }

        let total_ops = total_operations(experiment, &sequence);
        let op_range = (1, total_ops.min(u32::MAX as u64) as i64);
        let mut trace_ops = Vec::new();
        if let Some(t) = raw
            .output
            .as_ref()
            .and_then(|o| o.get_ref().0.trace_ops.as_ref())
        {
            let key = "output.trace_ops";
            let why = ", the campaign's operations";
            let Val::Array(ops) = t.get_ref() else {
                return Err(ctx.wrong_type(
                    t,
                    key,
                    &format!("a list of integers (allowed 1 to {total_ops}{why})"),
                ));
            };
            for op in ops {
                trace_ops.push(ctx.int_in(op, key, op_range, why)? as u32);
            }
        }

        let mut faults = Vec::new();
        for (i, f) in raw.fault.0.iter().enumerate() {
            let fr = &f.get_ref().0;
            let key = |k: &str| format!("fault[{i}].{k}");
            let name = ctx.string(&fr.kind, &key("kind"), FaultKind::NAMES)?;
            let kind = FaultKind::from_name(name).ok_or_else(|| {
                ctx.err(
                    Some(fr.kind.span()),
                    &key("kind"),
                    format!(
                        "value \"{}\" is not one of {}",
                        value::short(name),
                        FaultKind::NAMES
                    ),
                )
            })?;
            let at_op = ctx.int_in(&fr.at_op, &key("at_op"), op_range, "")? as u32;
            let count = if kind == FaultKind::BusErrors {
                ctx.int(&fr.count, &key("count"), (1, 1_000_000), 1)? as u32
            } else {
                ctx.not_for(
                    &fr.count,
                    &key("count"),
                    "applies to kind = \"bus_errors\" only",
                )?;
                0
            };
            let position = if matches!(kind, FaultKind::StuckChangeover | FaultKind::StuckLoad) {
                Some(match &fr.position {
                    Some(p) => ctx.choice(
                        p,
                        &key("position"),
                        &[
                            ("released", StuckPosition::Released),
                            ("energised", StuckPosition::Energised),
                        ],
                    )?,
                    None => StuckPosition::Released,
                })
            } else {
                ctx.not_for(
                    &fr.position,
                    &key("position"),
                    "applies to kind = \"stuck_changeover\" or \"stuck_load\" only",
                )?;
                None
            };
            faults.push(FaultInjection {
                kind,
                at_op,
                count,
                position,
            });
        }

        let campaign = Campaign {
            name,
            experiment,
            seed,
            contacts,
            stop_mm,
            force_n,
            supply,
            sequence,
            trace_ops,
            faults,
        };
        campaign.check_plan(&ctx, seq.load_on_ms.as_ref().map(|s| s.span()).or(seq_span))?;
        Ok(campaign)
    }

    /// Refuses settings the firmware cannot set the station up for (docs/campaigns.md, "What the
    /// firmware chooses"): the same [`station_core::setup::plan`] the run uses.
    fn check_plan(
        &self,
        ctx: &Ctx<'_>,
        load_on_span: Option<std::ops::Range<usize>>,
    ) -> Result<(), CampaignError> {
        use station_core::setup::PlanError;
        match hal_sim::runner::plan(&crate::run::spec_of(self)) {
            Ok(_) => Ok(()),
            Err(e @ PlanError::LoadOnTooShort { .. }) => {
                Err(ctx.err(load_on_span, "sequence.load_on_ms", e.to_string()))
            }
            Err(e) => Err(CampaignError {
                file: ctx.file.to_string(),
                position: None,
                key: None,
                message: format!("the station cannot be set up for these settings: {e}"),
            }),
        }
    }

    /// The number of make operations the campaign performs (recorded or not).
    pub fn total_operations(&self) -> u64 {
        total_operations(self.experiment, &self.sequence)
    }
}

fn total_operations(experiment: Experiment, s: &Sequence) -> u64 {
    match experiment {
        Experiment::Exp1 => {
            s.cycles as u64
                * (s.mechanical_per_cycle as u64 + s.electrical_per_cycle as u64)
                * (1 + s.additional_ops as u64)
        }
        Experiment::Exp2 => s.cycles as u64,
    }
}

fn default_supply(kind: SupplyKind) -> Supply {
    match kind {
        SupplyKind::Dc => Supply {
            kind,
            voltage_v: 120.0,
            current_a: 12.0,
            frequency_hz: 0.0,
        },
        SupplyKind::Ac => Supply {
            kind,
            voltage_v: 200.0,
            current_a: 16.0,
            frequency_hz: 50.0,
        },
    }
}

/// The built-in default campaign: Experiment 1, cycle mode 2, rivets, 12 A d.c. (thesis Table 5.3's settings).
pub const DEFAULT_CAMPAIGN: &str = include_str!("../campaigns/default.toml");

#[cfg(test)]
mod robustness;

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = "experiment = \"exp1\"\n[sequence]\ncycles = 2\n";

    fn err(text: &str) -> CampaignError {
        Campaign::parse(text, "c.toml").unwrap_err()
    }

    #[test]
    fn default_campaign_is_valid() {
        let c = Campaign::parse(DEFAULT_CAMPAIGN, "default").unwrap();
        assert_eq!(c.experiment, Experiment::Exp1);
        assert_eq!(c.contacts, Contacts::Rivet);
        assert_eq!(c.supply.kind, SupplyKind::Dc);
        assert_eq!(c.supply.current_a, 12.0);
        assert_eq!(
            (
                c.sequence.mechanical_per_cycle,
                c.sequence.electrical_per_cycle
            ),
            (5, 5)
        );
    }

    #[test]
    fn defaults_are_the_thesis_values() {
        let c = Campaign::parse(BASE, "c.toml").unwrap();
        assert_eq!(c.sequence.load_on_ms, 130.0);
        assert_eq!(c.sequence.cooldown_s, 90.0);
        assert_eq!(c.supply.voltage_v, 120.0);
        assert_eq!(c.total_operations(), 20);
        let c = Campaign::parse("experiment = \"exp2\"\n", "c.toml").unwrap();
        assert_eq!(c.sequence.cycles, 10_000);
        assert_eq!(
            (c.sequence.record_every, c.sequence.resistance_every),
            (50, 50)
        );
        assert_eq!(c.supply.kind, SupplyKind::Ac);
        assert_eq!(
            (
                c.supply.voltage_v,
                c.supply.current_a,
                c.supply.frequency_hz
            ),
            (200.0, 16.0, 50.0)
        );
    }

    #[test]
    fn out_of_range_names_line_key_value_and_range() {
        let e = err("experiment = \"exp1\"\n[sequence]\ncycles = 0\n");
        assert_eq!(e.position, Some((3, 10)));
        assert_eq!(e.key.as_deref(), Some("sequence.cycles"));
        let s = e.to_string();
        assert!(
            s.starts_with("c.toml:3:10: key `sequence.cycles`: value 0"),
            "{s}"
        );
        assert!(s.contains("allowed 1 to 1000000"), "{s}");

        let e = err("experiment = \"exp1\"\n[rig]\nstop_mm = [0.5, 9]\n");
        assert_eq!(e.key.as_deref(), Some("rig.stop_mm"));
        assert!(e.message.contains("value 9"), "{}", e.message);
        assert_eq!(e.position.map(|p| p.0), Some(3));
    }

    #[test]
    fn unknown_keys_and_bad_types_are_refused_with_position() {
        let e = err("experiment = \"exp1\"\n[rig]\nstop = 1\n");
        assert_eq!(e.position.map(|p| p.0), Some(3));
        assert!(e.message.contains("unknown field `stop`"), "{}", e.message);
        let e = err("experiment = \"exp1\"\n[sequence]\ncycles = \"ten\"\n");
        assert_eq!(e.position.map(|p| p.0), Some(3));
        let e = err("experiment = \"exp3\"\n");
        assert_eq!(e.key.as_deref(), Some("experiment"));
        assert!(e.message.contains("\"exp1\", \"exp2\""));
        let e = err("experiment = \"exp1\"\n[sequence\n");
        assert_eq!(e.position.map(|p| p.0), Some(2));
    }

    #[test]
    fn keys_of_the_other_experiment_are_refused() {
        let e = err("experiment = \"exp1\"\n[sequence]\nrecord_every = 5\n");
        assert_eq!(e.key.as_deref(), Some("sequence.record_every"));
        let e = err("experiment = \"exp2\"\n[sequence]\nmechanical_per_cycle = 5\n");
        assert_eq!(e.key.as_deref(), Some("sequence.mechanical_per_cycle"));
        let e = err("experiment = \"exp1\"\n[supply]\nkind = \"ac\"\n");
        assert_eq!(e.key.as_deref(), Some("supply.kind"));
        let e = err("experiment = \"exp1\"\n[supply]\nfrequency_hz = 50\n");
        assert_eq!(e.key.as_deref(), Some("supply.frequency_hz"));
    }

    #[test]
    fn integers_are_accepted_for_real_values_and_sweeps_parse() {
        let c = Campaign::parse(
            "experiment = \"exp1\"\n[rig]\nstop_mm = [1, 0.75, 2]\nforce_n = 3\n",
            "c.toml",
        )
        .unwrap();
        assert_eq!(c.stop_mm, vec![1.0, 0.75, 2.0]);
        assert_eq!(c.force_n, 3.0);
    }

    #[test]
    fn faults_are_checked() {
        let c = Campaign::parse(
            "experiment = \"exp1\"\n[sequence]\ncycles = 2\n[[fault]]\nkind = \"bus_errors\"\nat_op = 3\ncount = 2\n",
            "c.toml",
        )
        .unwrap();
        assert_eq!(
            c.faults,
            vec![FaultInjection {
                kind: FaultKind::BusErrors,
                at_op: 3,
                count: 2,
                position: None,
            }]
        );
        let c = Campaign::parse(
            "experiment = \"exp2\"\n[sequence]\ncycles = 4\n[[fault]]\nkind = \"stuck_changeover\"\nat_op = 2\n[[fault]]\nkind = \"stuck_load\"\nat_op = 3\nposition = \"energised\"\n",
            "c.toml",
        )
        .unwrap();
        assert_eq!(c.faults[0].position, Some(StuckPosition::Released));
        assert_eq!(c.faults[1].position, Some(StuckPosition::Energised));
        let e = err("experiment = \"exp1\"\n[sequence]\ncycles = 2\n[[fault]]\nkind = \"weld\"\nat_op = 2\nposition = \"released\"\n").to_string();
        assert!(
            e.contains("fault[0].position") && e.contains("stuck_changeover"),
            "{e}"
        );
        let e = err("experiment = \"exp1\"\n[sequence]\ncycles = 2\n[[fault]]\nkind = \"stuck_load\"\nat_op = 2\nposition = \"open\"\n").to_string();
        assert!(
            e.contains("fault[0].position") && e.contains("\"released\", \"energised\""),
            "{e}"
        );
        let e = err("experiment = \"exp1\"\n[sequence]\ncycles = 2\n[[fault]]\nkind = \"weld\"\nat_op = 21\n");
        assert_eq!(e.key.as_deref(), Some("fault[0].at_op"));
        assert!(e.message.contains("allowed 1 to 20"), "{}", e.message);
        let e = err("experiment = \"exp1\"\n[[fault]]\nkind = \"melt\"\nat_op = 1\n");
        assert_eq!(e.key.as_deref(), Some("fault[0].kind"));
    }

    #[test]
    fn every_shipped_campaign_is_valid() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns");
        let mut n = 0;
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                Campaign::load(&path).unwrap_or_else(|e| panic!("{e}"));
                n += 1;
            }
        }
        assert!(n >= 5, "only {n} campaign files");
    }
}
