//! The `[sweep]` table of a sweep file and the grid of campaigns it makes.
//!
//! A sweep file is a campaign file (the base) with one more table:
//!
//! ```toml
//! [sweep]
//! contacts = ["rivet", "pivot"]
//! stop_mm = [0.3, 0.5, 0.75]
//! force_n = [1.4, 2.7]
//! current_a = [12, 20, 30]
//! mode = [1, 2]            # Experiment 1 cycle mode: 1 or 5 operations of each kind per cycle
//! ```
//!
//! Every key is optional and takes a list; the grid is their product, in the order contacts,
//! stop, force, current, mode (the last varies fastest). A point is the base campaign with those
//! values put in, named `<base name>-<index>`, with its own seed derived from the base seed and
//! its index ([`point_seed`]): the same point gets the same seed whatever the thread count.

use super::SweepError;
use crate::campaign::ranges;
use crate::campaign::value::{Ctx, Section, Tab, Val};
use crate::campaign::{CampaignError, CampaignFile, Contacts, ExperimentKind, ExperimentPlan};
use serde::Deserialize;
use std::fmt::Write as _;
use toml::Spanned;

/// Most campaigns one sweep may hold.
pub const MAX_POINTS: usize = 2_000;

#[derive(Deserialize)]
struct SweepOnly {
    sweep: Option<Spanned<Tab<RawSweep>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    contacts: Option<Spanned<Val>>,
    stop_mm: Option<Spanned<Val>>,
    force_n: Option<Spanned<Val>>,
    current_a: Option<Spanned<Val>>,
    mode: Option<Spanned<Val>>,
}

impl Section for RawSweep {
    const KEY: &'static str = "sweep";
    const HEADER: &'static str = "[sweep]";
    const KEYS: &'static str = "contacts, stop_mm, force_n, current_a, mode";
}

/// The values each swept key takes (a key not swept keeps the base campaign's value).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Axes {
    /// Contact pairs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contacts: Option<Vec<Contacts>>,
    /// Stop settings, mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop_mm: Option<Vec<f64>>,
    /// Static forces, N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_n: Option<Vec<f64>>,
    /// Load currents, A.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub current_a: Option<Vec<f64>>,
    /// Experiment 1 cycle modes (1: one operation of each kind per cycle, 2: five).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mode: Option<Vec<u8>>,
}

/// One campaign of the grid and the settings that made it.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Position in the grid, from 0.
    pub index: usize,
    /// The campaign (named `<base>-<index>`, seeded by [`point_seed`]).
    pub campaign: CampaignFile,
    /// Its cycle mode (Experiment 1), when the operations per cycle are those of a mode.
    pub mode: Option<u8>,
}

impl Point {
    /// A short text of the point's settings for directory names: `rivet-h0.75-F2.7-12A-m2`.
    pub fn label(&self) -> String {
        let c = &self.campaign;
        let mut s = format!(
            "{}-h{}-F{}-{}A",
            contacts_name(c.contacts),
            c.first_stop_mm(),
            c.rig.force_n,
            c.supply.current_a
        );
        if let Some(m) = self.mode {
            let _ = write!(s, "-m{m}");
        }
        s
    }
}

/// The contact pair's name as in campaign files.
pub fn contacts_name(c: Contacts) -> &'static str {
    match c {
        Contacts::Rivet => "rivet",
        Contacts::Pivot => "pivot",
    }
}

/// The seed of grid point `index` of a sweep with `base` seed (SplitMix64 of the pair; within the
/// file's 0..=2^63-1).
pub fn point_seed(base: u64, index: usize) -> u64 {
    let mut z = base ^ (index as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) & (i64::MAX as u64)
}

/// Reads the `[sweep]` table of `text` (its values checked against the campaign ranges, at their
/// place in the file).
pub fn axes(text: &str, file: &str, experiment: ExperimentKind) -> Result<Axes, SweepError> {
    let ctx = Ctx { file, text };
    let raw: SweepOnly = toml::from_str(text).map_err(|e| ctx.toml_error(&e))?;
    let Some(sweep) = raw.sweep else {
        return Err(SweepError::Campaign(CampaignError {
            file: file.to_string(),
            position: None,
            key: Some("sweep".into()),
            message: "a sweep file needs a [sweep] table (keys contacts, stop_mm, force_n, \
                      current_a, mode), each a list of values"
                .into(),
        }));
    };
    let span = sweep.span();
    let r = &sweep.get_ref().0;
    let numbers = |v: &Option<Spanned<Val>>, key: &str, range: (f64, f64), unit: &str| {
        v.as_ref()
            .map(|s| {
                list(&ctx, s, key)?
                    .iter()
                    .map(|x| ctx.number_in(x, key, range, unit))
                    .collect::<Result<Vec<_>, _>>()
            })
            .transpose()
    };
    let contacts = contacts_axis(&ctx, r.contacts.as_ref())?;
    let mode = mode_axis(&ctx, r.mode.as_ref(), experiment)?;
    let axes = Axes {
        contacts,
        stop_mm: numbers(&r.stop_mm, "sweep.stop_mm", ranges::STOP_MM, "mm")?,
        force_n: numbers(&r.force_n, "sweep.force_n", ranges::FORCE_N, "N")?,
        current_a: numbers(&r.current_a, "sweep.current_a", ranges::CURRENT_A, "A")?,
        mode,
    };
    let n = axes.len();
    if n > MAX_POINTS {
        return Err(ctx
            .err(
                Some(span),
                "sweep",
                format!("the grid has {n} campaigns; a sweep holds at most {MAX_POINTS}"),
            )
            .into());
    }
    Ok(axes)
}

/// The `sweep.contacts` list, when given.
fn contacts_axis(
    ctx: &Ctx<'_>,
    v: Option<&Spanned<Val>>,
) -> Result<Option<Vec<Contacts>>, SweepError> {
    v.map(|s| {
        list(ctx, s, "sweep.contacts")?
            .iter()
            .map(|x| {
                ctx.choice(
                    x,
                    "sweep.contacts",
                    &[("rivet", Contacts::Rivet), ("pivot", Contacts::Pivot)],
                )
            })
            .collect::<Result<Vec<_>, _>>()
    })
    .transpose()
    .map_err(Into::into)
}

/// The `sweep.mode` list, when given (Experiment 1 only).
fn mode_axis(
    ctx: &Ctx<'_>,
    v: Option<&Spanned<Val>>,
    experiment: ExperimentKind,
) -> Result<Option<Vec<u8>>, SweepError> {
    match v {
        Some(s) if experiment == ExperimentKind::Exp2 => Err(ctx
            .err(
                Some(s.span()),
                "sweep.mode",
                "the cycle mode is Experiment 1's; remove it".into(),
            )
            .into()),
        Some(s) => Ok(Some(
            list(ctx, s, "sweep.mode")?
                .iter()
                .map(|x| {
                    ctx.int_in(
                        x,
                        "sweep.mode",
                        (1, 2),
                        " (1: one, 2: five operations of each kind per cycle)",
                    )
                    .map(|m| m as u8)
                })
                .collect::<Result<Vec<_>, _>>()?,
        )),
        None => Ok(None),
    }
}

/// A non-empty list of at most [`ranges::MAX_SWEEP`] values.
fn list<'v>(
    ctx: &Ctx<'_>,
    s: &'v Spanned<Val>,
    key: &str,
) -> Result<&'v [Spanned<Val>], CampaignError> {
    match s.get_ref() {
        Val::Array(v) if !v.is_empty() && v.len() <= ranges::MAX_SWEEP => Ok(v),
        Val::Array(v) => Err(ctx.err(
            Some(s.span()),
            key,
            format!(
                "a list of 1 to {} values, found {}",
                ranges::MAX_SWEEP,
                v.len()
            ),
        )),
        _ => Err(ctx.wrong_type(s, key, "a list of values")),
    }
}

impl Axes {
    /// How many campaigns the grid holds.
    pub fn len(&self) -> usize {
        let n = |v: Option<usize>| v.unwrap_or(1).max(1);
        n(self.contacts.as_ref().map(Vec::len))
            * n(self.stop_mm.as_ref().map(Vec::len))
            * n(self.force_n.as_ref().map(Vec::len))
            * n(self.current_a.as_ref().map(Vec::len))
            * n(self.mode.as_ref().map(Vec::len))
    }

    /// The swept keys of one point with their values, as a sweep file writes them:
    /// `contacts = "pivot", mode = 1`.
    fn swept(&self, c: Contacts, h: Option<f64>, f: f64, i: f64, m: Option<u8>) -> String {
        let show = crate::show::num;
        let mut parts = Vec::new();
        if self.contacts.is_some() {
            parts.push(format!("contacts = \"{}\"", contacts_name(c)));
        }
        if let Some(h) = h {
            parts.push(format!("stop_mm = {}", show(h)));
        }
        if self.force_n.is_some() {
            parts.push(format!("force_n = {}", show(f)));
        }
        if self.current_a.is_some() {
            parts.push(format!("current_a = {}", show(i)));
        }
        if let Some(m) = m {
            parts.push(format!("mode = {m}"));
        }
        parts.join(", ")
    }

    /// True when the grid is a single campaign (no key swept).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The grid's campaigns: `base` with each combination put in, checked like a campaign file
    /// (a combination the station cannot be set up for is an error naming it).
    pub fn points(&self, base: &CampaignFile, file: &str) -> Result<Vec<Point>, SweepError> {
        let one = |v: &Option<Vec<f64>>, b: f64| v.clone().unwrap_or_else(|| vec![b]);
        let contacts = self.contacts.clone().unwrap_or_else(|| vec![base.contacts]);
        let stops = self
            .stop_mm
            .clone()
            .map(|v| v.into_iter().map(Some).collect::<Vec<_>>());
        let stops = stops.unwrap_or_else(|| vec![None]);
        let forces = one(&self.force_n, base.rig.force_n);
        let currents = one(&self.current_a, base.supply.current_a);
        let modes: Vec<Option<u8>> = match &self.mode {
            Some(m) => m.iter().copied().map(Some).collect(),
            None => vec![None],
        };
        let mut out = Vec::with_capacity(self.len());
        for &c in &contacts {
            for &h in &stops {
                for &f in &forces {
                    for &i in &currents {
                        for &m in &modes {
                            let index = out.len();
                            let mut campaign = base.clone();
                            campaign.name = format!("{}-{index:03}", base.name);
                            campaign.seed = point_seed(base.seed, index);
                            campaign.contacts = c;
                            if let Some(h) = h {
                                campaign.set_stop_mm(h);
                            }
                            campaign.rig.force_n = f;
                            campaign.supply.current_a = i;
                            if let Some(m) = m {
                                if let ExperimentPlan::Exp1(p) = &mut campaign.plan {
                                    let per = if m == 1 { 1 } else { 5 };
                                    p.mechanical_per_cycle = per;
                                    p.electrical_per_cycle = per;
                                }
                            }
                            let point = Point {
                                index,
                                campaign,
                                mode: m.or_else(|| mode_of(base)),
                            };
                            let swept = self.swept(c, h, f, i, m);
                            point
                                .campaign
                                .check_point(file, &format!("sweep point {index} ({swept})"))?;
                            out.push(point);
                        }
                    }
                }
            }
        }
        Ok(out)
    }
}

/// The cycle mode of an Experiment 1 campaign whose operations per cycle are a mode's (1 or 5 of
/// each kind).
fn mode_of(c: &CampaignFile) -> Option<u8> {
    match c.plan {
        ExperimentPlan::Exp1(p) => match (p.mechanical_per_cycle, p.electrical_per_cycle) {
            (1, 1) => Some(1),
            (5, 5) => Some(2),
            _ => None,
        },
        ExperimentPlan::Exp2(_) => None,
    }
}
