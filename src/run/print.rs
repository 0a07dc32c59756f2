//! What a run prints: the table of recorded operations (`--table`), notes on stderr, the human
//! summary at the end. Terminal output goes through [`crate::console`].

use crate::rows;
use crate::summary::{Summary, TimebaseSummary};
use station_core::record::OperationRecord;
use station_core::record::RangeReason;
use std::io::Write;
use std::path::Path;

/// Prints the header of the operation table.
pub(super) fn table_header() {
    crate::outln!(
        "{:>6} {:>5} {:<10} {:>3} {:>8} {:>8} {:>8} {:>9} {:>6}  status",
        "op",
        "cycle",
        "kind",
        "n",
        "B1 ms",
        "T ms",
        "T' ms",
        "E J",
        "Vmin"
    );
}

/// Prints the table line of a recorded operation.
pub(super) fn table_line(record: &OperationRecord) {
    crate::outln!(
        "{:>6} {:>5} {:<10} {:>3} {:>8.3} {:>8.3} {:>8.3} {:>9.4} {:>6}  {}",
        record.op,
        record.cycle,
        rows::kind_name(record.kind),
        record.bounces,
        rows::first_bounce_ms(record),
        record.total_bounce.as_millis_f64(),
        record.subsequent_bounce.as_millis_f64(),
        record.arc_energy_j,
        record.vmin_v.map_or("-".to_string(), |v| format!("{v:.2}")),
        rows::status_name(record.status)
    );
}

/// The note a timebase change prints.
pub(super) fn timebase_note(change: &TimebaseSummary) -> String {
    format!(
        "note: operation {} ({}) ended {} in its record: {} operations now sampled at {} us (was {} us)",
        change.op, change.kind, change.status, change.kind, change.to_us, change.from_us
    )
}

/// The note a range change of the resistance measurement prints.
pub(super) fn range_note(change: &station_core::record::RangeRecord) -> String {
    let why = match change.reason {
        RangeReason::Clipped => "the volt drop clipped",
        RangeReason::NearTop => "the volt drop neared the top of its range",
        RangeReason::Small => "the volt drop was small for its range",
        RangeReason::NoTrigger => "the pulse current was too small to trigger on",
        RangeReason::Unknown(_) => "an unknown reason",
    };
    format!(
        "note: resistance after operation {}: {why}; measured on +-{} mV from now on (was +-{} mV)",
        change.op, change.to_mv, change.from_mv
    )
}

/// Seconds as `h:mm:ss`.
pub fn hms(s: f64) -> String {
    let s = s.max(0.0) as u64;
    format!("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}

/// Prints the human summary of a run.
pub fn print_summary(s: &Summary, out: &Path, w: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        w,
        "campaign   {} ({:?}, seed {})",
        s.campaign.name,
        s.campaign.experiment(),
        s.campaign.seed
    )?;
    writeln!(w, "status     {}", s.status)?;
    if let Some(v) = &s.verdict {
        writeln!(w, "verdict    {}: {}", v.verdict, v.reason)?;
    }
    writeln!(
        w,
        "operations {} of {} ({} cycles)",
        s.operations, s.operations_planned, s.cycles
    )?;
    let rec: Vec<String> = s.recorded.iter().map(|(k, v)| format!("{v} {k}")).collect();
    writeln!(
        w,
        "recorded   {}",
        if rec.is_empty() {
            "none".into()
        } else {
            rec.join(", ")
        }
    )?;
    let st: Vec<String> = s
        .by_status
        .iter()
        .map(|(k, v)| format!("{v} {k}"))
        .collect();
    if !st.is_empty() {
        writeln!(w, "statuses   {}", st.join(", "))?;
    }
    let f = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3}"));
    for (name, side) in [("mechanical", &s.mechanical), ("electrical", &s.electrical)] {
        if side.total_bounce_ms.n > 0 {
            writeln!(
                w,
                "{name:<10} mean T {} ms, B1 {} ms, T' {} ms, arc energy {} J",
                f(side.total_bounce_ms.mean),
                f(side.first_bounce_ms.mean),
                f(side.subsequent_bounce_ms.mean),
                f(side.arc_energy_j.mean)
            )?;
        }
    }
    if s.k_ms.n > 0 {
        writeln!(
            w,
            "cycles     mean K {} ms, K1 {} ms, K' {} ms",
            f(s.k_ms.mean),
            f(s.k1_ms.mean),
            f(s.k_subsequent_ms.mean)
        )?;
    }
    if s.resistance_mohm.n > 0 {
        writeln!(
            w,
            "resistance mean {} mOhm (min {}, max {}, {} measurements)",
            f(s.resistance_mohm.mean),
            f(s.resistance_mohm.min),
            f(s.resistance_mohm.max),
            s.resistance_mohm.n
        )?;
    }
    writeln!(
        w,
        "time       simulated {} in {:.2} s wall ({:.0}x real time)",
        hms(s.simulated_time_s),
        s.wall_time_s,
        s.speedup
    )?;
    writeln!(w, "results    {}", out.display())?;
    Ok(())
}
