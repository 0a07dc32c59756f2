//! The `[rig]` table: the stop settings and the static contact force. [`RigSettings`] owns its
//! keys from end to end: their parsing, their JSON form (flattened into the campaign's), their
//! names in a resume's difference, and their part of the firmware's description.

use super::value::{Ctx, Section, Tab, Val};
use super::{ranges, CampaignError};
use serde::{Deserialize, Serialize};
use station_core::spec::{CampaignSpec, Stops};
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

/// The `[rig]` table's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RigSettings {
    /// Stop settings h in mm: one value, or one per block of cycles (a sweep); never empty.
    /// Read through [`RigSettings::stop_mm`].
    stop_mm: Vec<f64>,
    /// Static contact force F in newtons.
    pub force_n: f64,
}

impl RigSettings {
    /// The keys of the campaign's JSON form that are `[rig]` keys.
    pub(super) const JSON_KEYS: [&'static str; 2] = ["stop_mm", "force_n"];

    /// The stop settings in the order they run, mm (one per block of cycles).
    pub fn stop_mm(&self) -> &[f64] {
        &self.stop_mm
    }

    /// One stop setting for the whole campaign (a sweep's grid point).
    pub(super) fn set_stop_mm(&mut self, h: f64) {
        self.stop_mm = vec![h];
    }

    /// Checks the JSON form read back: at least one stop setting.
    pub(super) fn check(&self) -> Result<(), &'static str> {
        if self.stop_mm.is_empty() {
            return Err("a campaign needs at least one stop setting (stop_mm)");
        }
        Ok(())
    }

    /// Sets the firmware description's part of the `[rig]` table: its stops and force. A
    /// validated campaign has 1 to `MAX_SWEEP` stop settings; a NaN stop is refused by the
    /// simulator, never run.
    pub(super) fn describe(&self, spec: &mut CampaignSpec) {
        spec.stops = Stops::from_slice(&self.stop_mm).unwrap_or_else(|| Stops::one(f64::NAN));
        spec.force_n = self.force_n;
    }
}

/// The stop settings (one, or a sweep's list) and the force of the `[rig]` table.
pub(super) fn parse(
    ctx: &Ctx<'_>,
    raw: Option<&Spanned<Tab<RawRig>>>,
) -> Result<RigSettings, CampaignError> {
    let Some(rig) = raw else {
        return Ok(RigSettings {
            stop_mm: vec![DEFAULT_STOP_MM],
            force_n: DEFAULT_FORCE_N,
        });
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
    Ok(RigSettings {
        stop_mm: stops,
        force_n,
    })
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
