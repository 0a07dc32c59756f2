//! The `[supply]` table: the load supply.

use super::value::{Ctx, Section, Tab, Val};
use super::{ranges, CampaignError, ExperimentKind};
use serde::Deserialize;
pub use station_core::spec::Supply;
use station_core::spec::SupplyType;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSupply {
    kind: Option<Spanned<Val>>,
    voltage_v: Option<Spanned<Val>>,
    current_a: Option<Spanned<Val>>,
    frequency_hz: Option<Spanned<Val>>,
}

impl Section for RawSupply {
    const KEY: &'static str = "supply";
    const HEADER: &'static str = "[supply]";
    const KEYS: &'static str = "kind, voltage_v, current_a, frequency_hz";
}

/// The thesis' supply of each kind.
fn default_supply(kind: SupplyType) -> Supply {
    match kind {
        SupplyType::Dc => Supply {
            kind,
            voltage_v: 120.0,
            current_a: 12.0,
            frequency_hz: 0.0,
        },
        SupplyType::Ac => Supply {
            kind,
            voltage_v: 200.0,
            current_a: 16.0,
            frequency_hz: 50.0,
        },
    }
}

/// The `[supply]` table of an `experiment` campaign (d.c. for Experiment 1, a.c. by default for 2).
pub(super) fn parse(
    ctx: &Ctx<'_>,
    raw: Option<&Spanned<Tab<RawSupply>>>,
    experiment: ExperimentKind,
) -> Result<Supply, CampaignError> {
    let default_kind = match experiment {
        ExperimentKind::Exp1 => SupplyType::Dc,
        ExperimentKind::Exp2 => SupplyType::Ac,
    };
    let Some(table) = raw else {
        return Ok(default_supply(default_kind));
    };
    let sp = &table.get_ref().0;
    let kind = match &sp.kind {
        Some(k) => ctx.choice(
            k,
            "supply.kind",
            &[("dc", SupplyType::Dc), ("ac", SupplyType::Ac)],
        )?,
        None => default_kind,
    };
    if experiment == ExperimentKind::Exp1 && kind != SupplyType::Dc {
        return Err(ctx.err(
            sp.kind.as_ref().map(|k| k.span()).or(Some(table.span())),
            "supply.kind",
            "Experiment 1 is the d.c. bounce study: the supply must be \"dc\"".to_string(),
        ));
    }
    parse_values(ctx, sp, kind)
}

/// Voltage, current and (a.c.) frequency of a supply of `kind`.
fn parse_values(ctx: &Ctx<'_>, sp: &RawSupply, kind: SupplyType) -> Result<Supply, CampaignError> {
    let d = default_supply(kind);
    let (vrange, vunit) = match kind {
        SupplyType::Dc => (ranges::DC_VOLTAGE_V, "V"),
        SupplyType::Ac => (ranges::AC_VOLTAGE_V, "V r.m.s."),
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
        ranges::CURRENT_A,
        d.current_a,
        "A",
    )?;
    let frequency_hz = match kind {
        SupplyType::Ac => ctx.float(
            &sp.frequency_hz,
            "supply.frequency_hz",
            ranges::FREQUENCY_HZ,
            50.0,
            "Hz",
        )?,
        SupplyType::Dc => {
            ctx.not_for(
                &sp.frequency_hz,
                "supply.frequency_hz",
                "applies to an a.c. supply only",
            )?;
            0.0
        }
    };
    Ok(Supply {
        kind,
        voltage_v,
        current_a,
        frequency_hz,
    })
}
