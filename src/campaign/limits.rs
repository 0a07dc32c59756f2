//! The `[limits]` table: pass/fail bounds on what the station measures, each with what exceeding it
//! does. The firmware judges them ([`station_core::limits`]); the campaign only carries them.
//!
//! ```toml
//! [limits]
//! resistance_mohm = { max = 1.0, action = "stop", consecutive = 2 }
//! total_bounce_ms = { max = 5.0 }                  # action = "flag" when left out
//! failed_makes = { action = "stop", total = 3 }    # no max: every failed make counts
//! ```

use super::value::{Ctx, Section, Tab, Val};
use super::CampaignError;
use serde::{Deserialize, Serialize};
use station_core::limits::{self as fw, LimitKind};
use std::collections::BTreeMap;
use std::marker::PhantomData;
use toml::Spanned;

/// What exceeding a bound does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitAction {
    /// Mark the row; the campaign goes on.
    Flag,
    /// Mark the row, and stop the campaign after `consecutive` violations in a row or `total` in
    /// all (end of life).
    Stop,
}

/// One bound of a campaign.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LimitSpec {
    /// The largest value that passes, in the key's unit (0 for `failed_makes`).
    pub max: f64,
    /// What exceeding it does.
    pub action: LimitAction,
    /// Stop after this many violations in a row (0: not used).
    pub consecutive: u16,
    /// Stop after this many violations in all (0: not used).
    pub total: u16,
}

/// The bounds of a campaign by key (`resistance_mohm`, ...): the `[limits]` table as read.
pub type LimitTable = BTreeMap<String, LimitSpec>;

/// The largest `max` a bound takes, per key (a bound above it could never be reached).
fn max_range(kind: LimitKind) -> (f64, f64, &'static str) {
    match kind {
        LimitKind::ResistanceMohm | LimitKind::ResistanceRiseMohm => (0.0, 1e6, "mOhm"),
        LimitKind::TotalBounceMs | LimitKind::SubsequentBounceMs => (0.0, 1e4, "ms"),
        LimitKind::Bounces => (0.0, 65_535.0, ""),
        LimitKind::ArcEnergyJ => (0.0, 1e4, "J"),
        LimitKind::FailedMakes => (0.0, 0.0, ""),
    }
}

/// The most violations a stop count takes.
const MAX_COUNT: i64 = u16::MAX as i64;

/// Names a `[limits]` key for the messages of its table.
pub(super) trait LimitKey {
    const KEY: &'static str;
}

macro_rules! limit_keys {
    ($($ty:ident = $key:literal),* $(,)?) => {
        $(pub(super) struct $ty;
        impl LimitKey for $ty {
            const KEY: &'static str = $key;
        })*
    };
}

limit_keys!(
    ResistanceKey = "limits.resistance_mohm",
    RiseKey = "limits.resistance_rise_mohm",
    TotalKey = "limits.total_bounce_ms",
    SubsequentKey = "limits.subsequent_bounce_ms",
    BouncesKey = "limits.bounces",
    EnergyKey = "limits.arc_energy_j",
    FailedKey = "limits.failed_makes",
);

#[derive(Deserialize)]
#[serde(deny_unknown_fields, bound = "")]
pub(super) struct RawLimit<K> {
    max: Option<Spanned<Val>>,
    action: Option<Spanned<Val>>,
    consecutive: Option<Spanned<Val>>,
    total: Option<Spanned<Val>>,
    #[serde(skip)]
    key: PhantomData<K>,
}

impl<K: LimitKey> Section for RawLimit<K> {
    const KEY: &'static str = K::KEY;
    const HEADER: &'static str = "{ max = .., action = \"flag\" | \"stop\", .. }";
    const KEYS: &'static str = "max, action, consecutive, total";
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLimits {
    resistance_mohm: Option<Spanned<Tab<RawLimit<ResistanceKey>>>>,
    resistance_rise_mohm: Option<Spanned<Tab<RawLimit<RiseKey>>>>,
    total_bounce_ms: Option<Spanned<Tab<RawLimit<TotalKey>>>>,
    subsequent_bounce_ms: Option<Spanned<Tab<RawLimit<SubsequentKey>>>>,
    bounces: Option<Spanned<Tab<RawLimit<BouncesKey>>>>,
    arc_energy_j: Option<Spanned<Tab<RawLimit<EnergyKey>>>>,
    failed_makes: Option<Spanned<Tab<RawLimit<FailedKey>>>>,
}

impl Section for RawLimits {
    const KEY: &'static str = "limits";
    const HEADER: &'static str = "[limits]";
    const KEYS: &'static str = "resistance_mohm, resistance_rise_mohm, total_bounce_ms, \
        subsequent_bounce_ms, bounces, arc_energy_j, failed_makes";
}

/// The raw fields of one bound, whichever its key.
struct Fields<'a> {
    max: &'a Option<Spanned<Val>>,
    action: &'a Option<Spanned<Val>>,
    consecutive: &'a Option<Spanned<Val>>,
    total: &'a Option<Spanned<Val>>,
    span: std::ops::Range<usize>,
}

fn fields<K>(t: &Spanned<Tab<RawLimit<K>>>) -> Fields<'_> {
    let r = &t.get_ref().0;
    Fields {
        max: &r.max,
        action: &r.action,
        consecutive: &r.consecutive,
        total: &r.total,
        span: t.span(),
    }
}

/// The `[limits]` table; `experiment_has_resistance`: the campaign measures contact resistance
/// (Experiment 2), so its resistance bounds can apply.
pub(super) fn parse(
    ctx: &Ctx<'_>,
    raw: Option<&Spanned<Tab<RawLimits>>>,
    experiment_has_resistance: bool,
) -> Result<LimitTable, CampaignError> {
    let mut table = LimitTable::new();
    let Some(raw) = raw else { return Ok(table) };
    let r = &raw.get_ref().0;
    let each = [
        (
            LimitKind::ResistanceMohm,
            r.resistance_mohm.as_ref().map(fields),
        ),
        (
            LimitKind::ResistanceRiseMohm,
            r.resistance_rise_mohm.as_ref().map(fields),
        ),
        (
            LimitKind::TotalBounceMs,
            r.total_bounce_ms.as_ref().map(fields),
        ),
        (
            LimitKind::SubsequentBounceMs,
            r.subsequent_bounce_ms.as_ref().map(fields),
        ),
        (LimitKind::Bounces, r.bounces.as_ref().map(fields)),
        (LimitKind::ArcEnergyJ, r.arc_energy_j.as_ref().map(fields)),
        (LimitKind::FailedMakes, r.failed_makes.as_ref().map(fields)),
    ];
    for (kind, f) in each {
        let Some(f) = f else { continue };
        let key = format!("limits.{}", kind.name());
        if kind.on_resistance() && !experiment_has_resistance {
            return Err(ctx.err(
                Some(f.span),
                &key,
                "this key applies to experiment = \"exp2\" only (Experiment 1 measures no \
                 contact resistance); remove it"
                    .into(),
            ));
        }
        table.insert(kind.name().to_string(), parse_one(ctx, kind, &key, &f)?);
    }
    Ok(table)
}

fn parse_one(
    ctx: &Ctx<'_>,
    kind: LimitKind,
    key: &str,
    f: &Fields<'_>,
) -> Result<LimitSpec, CampaignError> {
    let (lo, hi, unit) = max_range(kind);
    let max = if kind == LimitKind::FailedMakes {
        ctx.not_for(
            f.max,
            &format!("{key}.max"),
            "does not apply to failed_makes (every failed make is one violation)",
        )?;
        0.0
    } else {
        let Some(m) = f.max else {
            return Err(ctx.err(
                Some(f.span.clone()),
                &format!("{key}.max"),
                format!("missing: the largest value that passes ({lo} to {hi} {unit})"),
            ));
        };
        ctx.number_in(m, &format!("{key}.max"), (lo, hi), unit)?
    };
    let action = match f.action {
        None => LimitAction::Flag,
        Some(a) => ctx.choice(
            a,
            &format!("{key}.action"),
            &[("flag", LimitAction::Flag), ("stop", LimitAction::Stop)],
        )?,
    };
    let count = |v: &Option<Spanned<Val>>, name: &str| -> Result<u16, CampaignError> {
        let k = format!("{key}.{name}");
        if action == LimitAction::Flag {
            ctx.not_for(v, &k, "applies to action = \"stop\" only")?;
            return Ok(0);
        }
        Ok(ctx.int(v, &k, (1, MAX_COUNT), 0)? as u16)
    };
    let consecutive = count(f.consecutive, "consecutive")?;
    let total = count(f.total, "total")?;
    // A stop with neither count stops at the first violation.
    let consecutive = if action == LimitAction::Stop && consecutive == 0 && total == 0 {
        1
    } else {
        consecutive
    };
    Ok(LimitSpec {
        max,
        action,
        consecutive,
        total,
    })
}

/// The bounds in words, one per line (`station check`): `resistance_mohm <= 0.75: stop after 3 in a
/// row`; `None` without any.
pub fn describe_limits(table: &LimitTable) -> Option<String> {
    if table.is_empty() {
        return None;
    }
    let lines: Vec<String> = LimitKind::ALL
        .into_iter()
        .filter_map(|kind| table.get(kind.name()).map(|s| (kind, s)))
        .map(|(kind, s)| {
            let bound = if kind == LimitKind::FailedMakes {
                "failed_makes (every make that does not close)".to_string()
            } else {
                format!("{} <= {}", kind.name(), crate::show::num(s.max))
            };
            let action = match (s.action, s.consecutive, s.total) {
                (LimitAction::Flag, _, _) => "flag the row".to_string(),
                (LimitAction::Stop, c, 0) => format!("stop after {c} in a row"),
                (LimitAction::Stop, 0, t) => format!("stop after {t} in all"),
                (LimitAction::Stop, c, t) => format!("stop after {c} in a row or {t} in all"),
            };
            format!("  {bound}: {action}")
        })
        .collect();
    Some(format!(
        "limits (judged by the firmware):\n{}",
        lines.join("\n")
    ))
}

/// The firmware's form of a campaign's bounds (keys not named by [`LimitKind::name`] are ignored;
/// the parser writes none).
pub fn firmware_limits(table: &LimitTable) -> fw::Limits {
    LimitKind::ALL
        .into_iter()
        .fold(fw::Limits::NONE, |acc, kind| match table.get(kind.name()) {
            None => acc,
            Some(s) => acc.with(
                kind,
                fw::Limit {
                    max: s.max as f32,
                    action: match s.action {
                        LimitAction::Flag => fw::Action::Flag,
                        LimitAction::Stop => fw::Action::Stop {
                            consecutive: s.consecutive,
                            total: s.total,
                        },
                    },
                },
            ),
        })
}
