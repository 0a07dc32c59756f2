//! The whole campaign file, in the order it is checked: the top-level keys, `[rig]`, `[supply]`,
//! `[sequence]`, `[output]`, `[[fault]]`, `[limits]`, then the firmware's own check of the settings.

use super::faults::RawFault;
use super::limits::RawLimits;
use super::rig::RawRig;
use super::sequence::{RawSequence, SequenceTable};
use super::supply::RawSupply;
use super::value::{self, Ctx, FaultList, Section, Tab, Val};
use super::{
    faults, limits, rig, sequence, supply, CampaignError, CampaignFile, Contacts, ExperimentKind,
};
use serde::Deserialize;
use std::ops::Range;
use toml::Spanned;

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
    limits: Option<Spanned<Tab<RawLimits>>>,
    /// A sweep file's grid (`station sweep`); refused in a campaign file.
    sweep: Option<Spanned<Val>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    trace_ops: Option<Spanned<Val>>,
}

impl Section for RawOutput {
    const KEY: &'static str = "output";
    const HEADER: &'static str = "[output]";
    const KEYS: &'static str = "trace_ops";
}

/// Parses and validates campaign text (`sweep_allowed`: the campaign part of a sweep file).
pub(super) fn campaign(
    text: &str,
    file: &str,
    sweep_allowed: bool,
) -> Result<CampaignFile, CampaignError> {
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
        &[
            ("exp1", ExperimentKind::Exp1),
            ("exp2", ExperimentKind::Exp2),
        ],
    )?;
    let name = parse_name(&ctx, raw.name.as_ref(), experiment)?;
    let seed = ctx.int(&raw.seed, "seed", (0, i64::MAX), 1)? as u64;
    let contacts = match &raw.contacts {
        Some(c) => ctx.choice(
            c,
            "contacts",
            &[("rivet", Contacts::Rivet), ("pivot", Contacts::Pivot)],
        )?,
        None => Contacts::Rivet,
    };
    let rig = rig::parse(&ctx, raw.rig.as_ref())?;
    let supply = supply::parse(&ctx, raw.supply.as_ref(), experiment)?;
    let empty = RawSequence::default();
    let seq = SequenceTable::of(raw.sequence.as_ref(), &empty);
    let (sequence, plan) = sequence::parse(&ctx, &seq, experiment)?;
    check_sweep_fits(&ctx, raw.rig.as_ref(), rig.stop_mm().len(), sequence.cycles)?;
    let total_ops = plan.total_operations(sequence.cycles);
    let op_range = (1, total_ops.min(u32::MAX as u64) as i64);
    let trace_ops = parse_trace_ops(&ctx, raw.output.as_ref(), total_ops, op_range)?;
    let faults = faults::parse(&ctx, &raw.fault, op_range)?;
    let limits = limits::parse(
        &ctx,
        raw.limits.as_ref(),
        experiment == ExperimentKind::Exp2,
    )?;
    let campaign = CampaignFile {
        name,
        seed,
        contacts,
        rig,
        supply,
        sequence,
        plan,
        trace_ops,
        faults,
        limits,
    };
    check_plan(&campaign, &ctx, seq.load_on_span())?;
    if let Some(why) = super::duration::beyond_the_clock(&campaign) {
        return Err(ctx.err(seq.span.clone(), "sequence", why));
    }
    Ok(campaign)
}

/// The checks of a campaign changed from a validated one (a sweep's grid point, whose cycle mode
/// changes its operations), in the order a campaign file gets them: `output.trace_ops` and each
/// fault's `at_op` among its operations, the firmware's plan, the simulated clock. Errors carry
/// no position: the values are the point's, not the file's.
pub(super) fn check_derived(campaign: &CampaignFile, ctx: &Ctx<'_>) -> Result<(), CampaignError> {
    let total = campaign.total_operations();
    let outside = |op: u32| op == 0 || u64::from(op) > total;
    let range = |op: u32| {
        format!("value {op} is out of range (allowed 1 to {total}, the campaign's operations)")
    };
    if let Some(&op) = campaign.trace_ops.iter().find(|&&op| outside(op)) {
        return Err(ctx.err(None, "output.trace_ops", range(op)));
    }
    if let Some((i, f)) = campaign
        .faults
        .iter()
        .enumerate()
        .find(|(_, f)| outside(f.at_op))
    {
        return Err(ctx.err(None, &format!("fault[{i}].at_op"), range(f.at_op)));
    }
    check_plan(campaign, ctx, None)?;
    match super::duration::beyond_the_clock(campaign) {
        Some(why) => Err(ctx.err(None, "sequence", why)),
        None => Ok(()),
    }
}

/// The campaign's name (the experiment's when left out): it names the default output directory
/// out/<name>, so it is one plain path component.
fn parse_name(
    ctx: &Ctx<'_>,
    raw: Option<&Spanned<Val>>,
    experiment: ExperimentKind,
) -> Result<String, CampaignError> {
    let Some(n) = raw else {
        return Ok(match experiment {
            ExperimentKind::Exp1 => "exp1".to_string(),
            ExperimentKind::Exp2 => "exp2".to_string(),
        });
    };
    use super::name::RULE;
    let s = ctx.string(n, "name", RULE)?.trim();
    let ok = super::name::is_plain(s);
    if !ok {
        return Err(ctx.err(
            Some(n.span()),
            "name",
            format!("value \"{}\" is not a valid name ({RULE})", value::short(s)),
        ));
    }
    Ok(s.to_string())
}

/// A sweep splits the cycles (exp2: operations) between its values: each needs one at least.
fn check_sweep_fits(
    ctx: &Ctx<'_>,
    rig: Option<&Spanned<Tab<RawRig>>>,
    stops: usize,
    cycles: u32,
) -> Result<(), CampaignError> {
    let Some(rig) = rig else { return Ok(()) };
    if stops as u64 <= cycles as u64 {
        return Ok(());
    }
    let span = rig.get_ref().0.stop_mm.as_ref().map(|s| s.span());
    Err(ctx.err(
        span,
        "rig.stop_mm",
        format!(
            "a sweep of {stops} stop settings needs at least as many cycles, not {cycles} \
             (sequence.cycles): the last values would never run"
        ),
    ))
}

/// `output.trace_ops`: operation numbers of the campaign.
fn parse_trace_ops(
    ctx: &Ctx<'_>,
    output: Option<&Spanned<Tab<RawOutput>>>,
    total_ops: u64,
    op_range: (i64, i64),
) -> Result<Vec<u32>, CampaignError> {
    let Some(t) = output.and_then(|o| o.get_ref().0.trace_ops.as_ref()) else {
        return Ok(Vec::new());
    };
    let key = "output.trace_ops";
    let why = ", the campaign's operations";
    let Val::Array(ops) = t.get_ref() else {
        return Err(ctx.wrong_type(
            t,
            key,
            &format!("a list of integers (allowed 1 to {total_ops}{why})"),
        ));
    };
    ops.iter()
        .map(|op| ctx.int_in(op, key, op_range, why).map(|v| v as u32))
        .collect()
}

/// Refuses settings the firmware cannot set the station up for (docs/campaigns.md, "What the
/// firmware chooses"): the same plan of the campaign's description the run uses.
pub(super) fn check_plan(
    campaign: &CampaignFile,
    ctx: &Ctx<'_>,
    load_on_span: Option<Range<usize>>,
) -> Result<(), CampaignError> {
    use station_core::setup::PlanError;
    match campaign.description().plan() {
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
