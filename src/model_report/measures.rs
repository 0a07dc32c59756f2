//! How each figure is read from what its conditions gave (one seed): the firmware's records of
//! its campaigns, or the rig's values. Every function names what it found missing.

use super::conditions::{CampaignRun, Op, RELATION};
use super::Outcome;
use station_core::analysis::SideMeans;
use station_core::record::{CycleRecord, OpKind};

type Measured = Result<f64, String>;

/// The campaigns' records of `o`.
fn runs(o: &Outcome) -> Result<&[CampaignRun], String> {
    match o {
        Outcome::Campaigns(r) => Ok(r),
        Outcome::Rig(_) => Err("a campaign figure on rig values".into()),
    }
}

/// Campaign `k` of `o`.
fn run(o: &Outcome, k: usize) -> Result<&CampaignRun, String> {
    runs(o)?
        .get(k)
        .ok_or_else(|| format!("no campaign {k} in the outcome"))
}

/// The rig's value `i`.
pub fn rig_value(o: &Outcome, i: usize) -> Measured {
    match o {
        Outcome::Rig(v) => v.get(i).copied().ok_or_else(|| format!("no rig value {i}")),
        Outcome::Campaigns(_) => Err("a rig figure on campaign records".into()),
    }
}

/// Mean of `x`; an error naming `what` when empty.
fn mean(x: &[f64], what: &str) -> Measured {
    if x.is_empty() {
        return Err(format!("no {what} to average"));
    }
    Ok(x.iter().sum::<f64>() / x.len() as f64)
}

/// Coefficient of variation of `x` (sample standard deviation over the mean).
fn cv(x: &[f64], what: &str) -> Measured {
    let m = mean(x, what)?;
    if x.len() < 2 || m == 0.0 {
        return Err(format!("too few {what} for a spread"));
    }
    let ss: f64 = x.iter().map(|v| (v - m).powi(2)).sum();
    Ok((ss / (x.len() - 1) as f64).sqrt() / m)
}

/// The complete electrical makes at position `nth` (0-based) of their cycle, from cycle `from` on.
fn nth_electrical(r: &CampaignRun, nth: usize, from: u32) -> Vec<&Op> {
    let mut out = Vec::new();
    let mut cycle = 0;
    let mut pos = 0;
    for op in r.ops.iter().filter(|o| o.kind == OpKind::Electrical) {
        if op.cycle != cycle {
            (cycle, pos) = (op.cycle, 0);
        }
        if pos == nth && op.cycle >= from && op.ok {
            out.push(op);
        }
        pos += 1;
    }
    out
}

/// The Table 5.1 film of condition campaign 0: electrical make `nth` of each cycle from cycle
/// `from` on (`None`: mechanical makes 41 to 60).
fn film(o: &Outcome, nth: Option<usize>, from: u32) -> Result<Vec<&Op>, String> {
    let r = run(o, 0)?;
    Ok(match nth {
        Some(n) => nth_electrical(r, n, from),
        None => r.ops.iter().skip(40).take(20).filter(|o| o.ok).collect(),
    })
}

/// Mean impact velocity of a film's makes (truth), m/s.
pub fn film_u(o: &Outcome, nth: Option<usize>, from: u32) -> Measured {
    let u: Vec<f64> = film(o, nth, from)?
        .iter()
        .filter_map(|op| op.impact_velocity_m_s)
        .collect();
    mean(&u, "impact velocities")
}

/// Mean first bounce B1 of a film's makes (records), ms.
pub fn film_t1(o: &Outcome, nth: Option<usize>, from: u32) -> Measured {
    let b: Vec<f64> = film(o, nth, from)?.iter().map(|op| op.b1_ms).collect();
    mean(&b, "first bounces")
}

/// Mean first impact I1 of film 2 over that of film 3 (records).
pub fn film2_over_film3_i1(o: &Outcome) -> Measured {
    let i1 = |nth| -> Measured {
        let v: Vec<f64> = film(o, Some(nth), 4)?.iter().map(|op| op.i1_ms).collect();
        mean(&v, "first impacts")
    };
    Ok(i1(5)? / i1(0)?)
}

/// Which cycle mean of a side.
#[derive(Clone, Copy)]
pub enum Mean {
    Total,
    First,
    Subsequent,
}

fn side_ms(s: &SideMeans, which: Mean) -> f64 {
    match which {
        Mean::Total => s.total_bounce,
        Mean::First => s.first_bounce,
        Mean::Subsequent => s.subsequent_bounce,
    }
    .as_millis_f64()
}

/// Mean over the cycle records from cycle `from` on of one side's cycle mean, ms.
fn cycle_mean(cycles: &[CycleRecord], from: u32, electrical: bool, which: Mean) -> Measured {
    let v: Vec<f64> = cycles
        .iter()
        .filter(|c| c.cycle >= from)
        .filter_map(|c| {
            if electrical {
                c.electrical
            } else {
                c.mechanical
            }
        })
        .map(|s| side_ms(&s, which))
        .collect();
    mean(&v, "cycle means")
}

/// Table 5.3: a side's mean over cycles 5 to 25 (cycle records), ms.
pub fn table53(o: &Outcome, electrical: bool, which: Mean) -> Measured {
    cycle_mean(&run(o, 0)?.cycles, 5, electrical, which)
}

/// The T'_e relation of [`RELATION`] entry `k`: the largest |T'_e - max(0, T'_m - 0.3 ms)| over
/// its settings with mean T'_m up to 1.6 ms (cycle records; mode 2 from cycle 5, mode 1 from
/// cycle 21), ms.
pub fn relation(o: &Outcome, k: usize) -> Measured {
    let from = if RELATION[k].1 == 1 { 21 } else { 5 };
    let mut worst: Option<f64> = None;
    for r in runs(o)? {
        let tpm = cycle_mean(&r.cycles, from, false, Mean::Subsequent)?;
        let tpe = cycle_mean(&r.cycles, from, true, Mean::Subsequent)?;
        if tpm <= 1.6 {
            let d = (tpe - (tpm - 0.3).max(0.0)).abs();
            worst = Some(worst.map_or(d, |w| w.max(d)));
        }
    }
    worst.ok_or_else(|| "no setting with T'_m up to 1.6 ms".into())
}

/// Mean K1 of campaign `k` of the K1 condition from cycle `from` on (cycle records), ms.
fn k1(o: &Outcome, k: usize, from: u32) -> Measured {
    let v: Vec<f64> = run(o, k)?
        .cycles
        .iter()
        .filter(|c| c.cycle >= from)
        .filter_map(|c| c.k1_ns)
        .map(|ns| ns as f64 * 1e-6)
        .collect();
    mean(&v, "K1 values")
}

/// Cycle mode 1 K1, pivots (`k` 0) or rivets (1), ms.
pub fn k1_mode1(o: &Outcome, k: usize) -> Measured {
    k1(o, k, 21)
}

/// Rivets' cycle mode 1 K1 less their cycle mode 2 K1, ms.
pub fn k1_mode1_less_mode2(o: &Outcome) -> Measured {
    Ok(k1(o, 1, 21)? - k1(o, 2, 5)?)
}

/// Which statistic of the 1000 mechanical makes on new pivots.
#[derive(Clone, Copy)]
pub enum PivotStat {
    B1Cv,
    I1Cv,
    TotalCvOverB1Cv,
    SubsequentCv,
    B1Rise,
}

/// A statistic of the 1000 mechanical makes on new pivots (records).
pub fn pivot_mechanical(o: &Outcome, which: PivotStat) -> Measured {
    let ops = &run(o, 0)?.ops;
    let col = |f: fn(&Op) -> f64, range: std::ops::Range<usize>| -> Vec<f64> {
        ops.iter()
            .take(range.end)
            .skip(range.start)
            .filter(|o| o.ok)
            .map(f)
            .collect()
    };
    let all = 0..ops.len();
    match which {
        PivotStat::B1Cv => cv(&col(|o| o.b1_ms, all), "first bounces"),
        PivotStat::I1Cv => cv(&col(|o| o.i1_ms, all), "first impacts"),
        PivotStat::TotalCvOverB1Cv => Ok(cv(&col(|o| o.total_ms, all.clone()), "bounces")?
            / cv(&col(|o| o.b1_ms, all), "first bounces")?),
        PivotStat::SubsequentCv => cv(&col(|o| o.subsequent_ms, all), "subsequent bounces"),
        PivotStat::B1Rise => Ok(mean(&col(|o| o.b1_ms, 30..60), "first bounces")?
            / mean(&col(|o| o.b1_ms, 0..5), "first bounces")?
            - 1.0),
    }
}

/// Fig 5.10: mean T_m of the 3 mechanical makes after each pair of 20 A makes over that of the
/// 20 mechanical makes before it (records).
pub fn after_load_makes(o: &Outcome) -> Measured {
    let r = run(o, 0)?;
    let mech = |cycle: u32, range: std::ops::Range<usize>| -> Vec<f64> {
        r.ops
            .iter()
            .filter(|op| op.cycle == cycle && op.kind == OpKind::Mechanical)
            .take(range.end)
            .skip(range.start)
            .filter(|op| op.ok)
            .map(|op| op.total_ms)
            .collect()
    };
    let last = r.ops.last().map_or(0, |op| op.cycle);
    let before: Vec<f64> = (1..last).flat_map(|c| mech(c, 20..40)).collect();
    let after: Vec<f64> = (2..=last).flat_map(|c| mech(c, 0..3)).collect();
    Ok(mean(&after, "makes after")? / mean(&before, "makes before")?)
}

/// The energy check's campaigns: minimum arc voltage V_m (thesis 5.2.3) and current.
const ENERGY_CASES: [(f64, f64); 3] = [(15.0, 12.0), (14.0, 12.0), (14.0, 30.0)];

/// The records' arc energy over eq. 2.26, `E = V_m I (1 - V_m / 120 V) sum(T_e)`, minus one, for
/// energy campaign `k`.
pub fn energy(o: &Outcome, k: usize) -> Measured {
    let (vm, i) = ENERGY_CASES[k];
    let ops: Vec<&Op> = run(o, k)?.ops.iter().filter(|op| op.ok).collect();
    if ops.is_empty() {
        return Err("no complete electrical makes".into());
    }
    let measured: f64 = ops.iter().map(|op| op.arc_energy_j).sum();
    let sum_te_s: f64 = ops.iter().map(|op| op.total_ms * 1e-3).sum();
    Ok(measured / (vm * i * (1.0 - vm / 120.0) * sum_te_s) - 1.0)
}

/// Mean total bounce of a.c. endurance campaign `k` (rivets 0, pivots 1; records), ms.
pub fn ac_bounce(o: &Outcome, k: usize) -> Measured {
    let t: Vec<f64> = run(o, k)?
        .ops
        .iter()
        .filter(|op| op.ok)
        .map(|op| op.total_ms)
        .collect();
    mean(&t, "complete makes")
}

/// Rivets' mean a.c. bounce over the pivots'.
pub fn ac_ratio(o: &Outcome) -> Measured {
    Ok(ac_bounce(o, 0)? / ac_bounce(o, 1)?)
}

/// Which statistic of an endurance campaign's resistance records.
#[derive(Clone, Copy)]
pub enum Resistance {
    Min,
    Max,
    Drift,
}

/// A statistic of a.c. endurance campaign `k`'s resistance records: mOhm, or for the drift the
/// mean of the last 20 measurements over that of the first 20, minus one.
pub fn resistance(o: &Outcome, k: usize, which: Resistance) -> Measured {
    let r = &run(o, k)?.resistance_mohm;
    if r.len() < 40 {
        return Err(format!("{} resistance measurements, 40 needed", r.len()));
    }
    Ok(match which {
        Resistance::Min => r.iter().copied().fold(f64::INFINITY, f64::min),
        Resistance::Max => r.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        Resistance::Drift => {
            mean(&r[r.len() - 20..], "measurements")? / mean(&r[..20], "measurements")? - 1.0
        }
    })
}

/// Fig 5.25: of the steps between the forces, how many lower the resistance (each campaign's
/// last measurement, records).
pub fn resistance_falls(o: &Outcome) -> Measured {
    let last: Vec<f64> = runs(o)?
        .iter()
        .map(|r| r.resistance_mohm.last().copied())
        .collect::<Option<_>>()
        .ok_or("a force without a resistance measurement")?;
    Ok(last.windows(2).filter(|w| w[1] < w[0]).count() as f64)
}

/// The share of a.c. makes in which an arc went out during a bounce (truth).
pub fn extinction_share(o: &Outcome) -> Measured {
    share(o, |op| op.arc_extinctions.map(|n| n > 0))
}

/// The share of a.c. makes with a pre-strike arc (truth).
pub fn prestrike_share(o: &Outcome) -> Measured {
    share(o, |op| op.prestrike_us.map(|us| us > 0.0))
}

fn share(o: &Outcome, f: fn(&Op) -> Option<bool>) -> Measured {
    let v: Vec<bool> = run(o, 0)?.ops.iter().filter_map(f).collect();
    let n = v.iter().filter(|b| **b).count() as f64;
    if v.is_empty() {
        return Err("no makes with the rig's truth".into());
    }
    Ok(n / v.len() as f64)
}

/// The longest pre-strike arc of the a.c. makes (truth), us.
pub fn prestrike_longest(o: &Outcome) -> Measured {
    Ok(run(o, 0)?
        .ops
        .iter()
        .filter_map(|op| op.prestrike_us)
        .fold(0.0, f64::max))
}
