//! The `[[fault]]` tables: faults to inject into the simulation.

use super::value::{self, Ctx, FaultList, Section, Val};
use super::CampaignError;
use serde::{Deserialize, Serialize};
use station_sim::injection::StuckPosition;
use toml::Spanned;

/// A fault to inject into the simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Injection {
    /// What fails.
    pub kind: InjectionKind,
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
pub enum InjectionKind {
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

impl InjectionKind {
    const NAMES: &'static str =
        "weld, solenoid_failure, recorder_silent, bus_errors, stuck_changeover, stuck_load, operator_stop";

    /// The name campaign files use.
    pub fn name(self) -> &'static str {
        match self {
            InjectionKind::Weld => "weld",
            InjectionKind::SolenoidFailure => "solenoid_failure",
            InjectionKind::RecorderSilent => "recorder_silent",
            InjectionKind::BusErrors => "bus_errors",
            InjectionKind::StuckChangeover => "stuck_changeover",
            InjectionKind::StuckLoad => "stuck_load",
            InjectionKind::OperatorStop => "operator_stop",
        }
    }

    fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "weld" => InjectionKind::Weld,
            "solenoid_failure" => InjectionKind::SolenoidFailure,
            "recorder_silent" => InjectionKind::RecorderSilent,
            "bus_errors" => InjectionKind::BusErrors,
            "stuck_changeover" => InjectionKind::StuckChangeover,
            "stuck_load" => InjectionKind::StuckLoad,
            "operator_stop" => InjectionKind::OperatorStop,
            _ => return None,
        })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFault {
    kind: Spanned<Val>,
    at_op: Spanned<Val>,
    count: Option<Spanned<Val>>,
    position: Option<Spanned<Val>>,
}

impl Section for RawFault {
    const KEY: &'static str = "fault";
    const HEADER: &'static str = "[[fault]]";
    const KEYS: &'static str = "kind, at_op, count, position";
}

/// Every `[[fault]]` table, in order; `op_range` is the campaign's operation numbers.
pub(super) fn parse(
    ctx: &Ctx<'_>,
    raw: &FaultList<RawFault>,
    op_range: (i64, i64),
) -> Result<Vec<Injection>, CampaignError> {
    let faults = raw
        .0
        .iter()
        .enumerate()
        .map(|(i, f)| parse_one(ctx, &f.get_ref().0, i, op_range))
        .collect::<Result<Vec<_>, _>>()?;
    refuse_repeats(ctx, raw, &faults)?;
    Ok(faults)
}

/// Two faults of one kind at one operation would replace each other in the simulation (one
/// `bus_errors` count would be lost): the second is refused, naming the first.
fn refuse_repeats(
    ctx: &Ctx<'_>,
    raw: &FaultList<RawFault>,
    faults: &[Injection],
) -> Result<(), CampaignError> {
    for (j, b) in faults.iter().enumerate() {
        let Some(i) = faults[..j]
            .iter()
            .position(|a| a.kind == b.kind && a.at_op == b.at_op)
        else {
            continue;
        };
        let (first, second) = (&raw.0[i].get_ref().0, &raw.0[j].get_ref().0);
        let (line, _) = ctx.position(&first.at_op.span());
        let merge = if b.kind == InjectionKind::BusErrors {
            ", with the counts added in one count"
        } else {
            ""
        };
        return Err(ctx.err(
            Some(second.at_op.span()),
            &format!("fault[{j}].at_op"),
            format!(
                "fault[{j}] repeats fault[{i}] (line {line}): both are {} at operation {}, and \
                 one would replace the other; give one [[fault]]{merge}",
                b.kind.name(),
                b.at_op
            ),
        ));
    }
    Ok(())
}

/// The `i`-th `[[fault]]` table.
fn parse_one(
    ctx: &Ctx<'_>,
    fr: &RawFault,
    i: usize,
    op_range: (i64, i64),
) -> Result<Injection, CampaignError> {
    let key = |k: &str| format!("fault[{i}].{k}");
    let name = ctx.string(&fr.kind, &key("kind"), InjectionKind::NAMES)?;
    let kind = InjectionKind::from_name(name).ok_or_else(|| {
        ctx.err(
            Some(fr.kind.span()),
            &key("kind"),
            format!(
                "value \"{}\" is not one of {}",
                value::short(name),
                InjectionKind::NAMES
            ),
        )
    })?;
    let at_op = ctx.int_in(&fr.at_op, &key("at_op"), op_range, "")? as u32;
    let count = if kind == InjectionKind::BusErrors {
        ctx.int(&fr.count, &key("count"), (1, 1_000_000), 1)? as u32
    } else {
        ctx.not_for(
            &fr.count,
            &key("count"),
            "applies to kind = \"bus_errors\" only",
        )?;
        0
    };
    let position = parse_position(ctx, fr, kind, &key("position"))?;
    Ok(Injection {
        kind,
        at_op,
        count,
        position,
    })
}

/// Where a stuck relay stays (released when left out); refused for the other kinds.
fn parse_position(
    ctx: &Ctx<'_>,
    fr: &RawFault,
    kind: InjectionKind,
    key: &str,
) -> Result<Option<StuckPosition>, CampaignError> {
    if !matches!(
        kind,
        InjectionKind::StuckChangeover | InjectionKind::StuckLoad
    ) {
        ctx.not_for(
            &fr.position,
            key,
            "applies to kind = \"stuck_changeover\" or \"stuck_load\" only",
        )?;
        return Ok(None);
    }
    Ok(Some(match &fr.position {
        Some(p) => ctx.choice(
            p,
            key,
            &[
                ("released", StuckPosition::Released),
                ("energised", StuckPosition::Energised),
            ],
        )?,
        None => StuckPosition::Released,
    }))
}
