//! The `[rig]` table: the stop settings and the static contact force.

use super::value::{Ctx, Section, Tab, Val};
use super::{ranges, CampaignError};
use serde::Deserialize;
use toml::Spanned;

/// The thesis' stop setting h, mm, and static force F, N.
const DEFAULT_STOP_MM: f64 = 0.75;
const DEFAULT_FORCE_N: f64 = 2.7;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRig {
    pub(super) stop_mm: Option<Spanned<Val>>,
    force_n: Option<Spanned<Val>>,
}

impl Section for RawRig {
    const KEY: &'static str = "rig";
    const HEADER: &'static str = "[rig]";
    const KEYS: &'static str = "stop_mm, force_n";
}

/// The stop settings (one, or a sweep's list) and the force of the `[rig]` table.
pub(super) fn parse(
    ctx: &Ctx<'_>,
    raw: Option<&Spanned<Tab<RawRig>>>,
) -> Result<(Vec<f64>, f64), CampaignError> {
    let Some(rig) = raw else {
        return Ok((vec![DEFAULT_STOP_MM], DEFAULT_FORCE_N));
    };
    let rig = &rig.get_ref().0;
    let stops = match &rig.stop_mm {
        None => vec![DEFAULT_STOP_MM],
        Some(s) => parse_stops(ctx, s)?,
    };
    let force_n = ctx.float(
        &rig.force_n,
        "rig.force_n",
        ranges::FORCE_N,
        DEFAULT_FORCE_N,
        "N",
    )?;
    Ok((stops, force_n))
}

/// `rig.stop_mm`: a number, or a list of 1 to [`ranges::MAX_SWEEP`] numbers.
fn parse_stops(ctx: &Ctx<'_>, s: &Spanned<Val>) -> Result<Vec<f64>, CampaignError> {
    let range = ranges::STOP_MM;
    let values: Vec<f64> = match s.get_ref() {
        Val::Array(v) => v
            .iter()
            .map(|x| ctx.number_in(x, "rig.stop_mm", range, "mm"))
            .collect::<Result<_, _>>()?,
        Val::Int(_) | Val::Float(_) => vec![ctx.number_in(s, "rig.stop_mm", range, "mm")?],
        _ => {
            return Err(ctx.wrong_type(
                s,
                "rig.stop_mm",
                &format!(
                    "a number or a list of 1 to {} numbers (allowed {} to {} mm)",
                    ranges::MAX_SWEEP,
                    range.0,
                    range.1
                ),
            ))
        }
    };
    if values.is_empty() || values.len() > ranges::MAX_SWEEP {
        return Err(ctx.err(
            Some(s.span()),
            "rig.stop_mm",
            format!(
                "a sweep lists 1 to {} stop settings, not {}",
                ranges::MAX_SWEEP,
                values.len()
            ),
        ));
    }
    Ok(values)
}
