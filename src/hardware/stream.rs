//! What a real station gives a run, whether its firmware runs here against a Prologix adapter
//! ([`super::runner`]) or on a board of its own ([`crate::board_run`]): one stop height, set by
//! hand, and the firmware's records as the run's events, without the rig's truth.

use station_core::record::Record;
use station_core::spec::CampaignSpec;
use station_sim::runner::SimEvent;

/// The campaign's one stop height; an error naming `rig.stop_mm` when it lists several. The real
/// rig's stop is a micrometer set by hand before the run: a schedule of stop heights cannot be
/// followed (and the rows could not say which one a make had).
pub fn single_stop(spec: &CampaignSpec) -> Result<f64, String> {
    let first = spec.stops.first();
    if spec.stops.as_slice().iter().any(|&s| s != first) {
        return Err(
            "rig.stop_mm: a list of stop heights (a stop sweep) runs only on the simulated \
             rig; the real rig's stop is set by hand: run one campaign per stop height"
                .into(),
        );
    }
    Ok(first)
}

/// The run's event for a record of the firmware at stop height `stop_mm` (`None` for the
/// campaign's end record, which the run writes from its own end).
pub fn event_of(record: Record, stop_mm: f64) -> Option<SimEvent> {
    Some(match record {
        Record::Operation(record) => SimEvent::Operation {
            record,
            truth: None,
            stop_mm,
            trace: None,
        },
        Record::Cycle(c) => SimEvent::Cycle(c),
        Record::Resistance(record) => SimEvent::Resistance {
            record,
            truth: None,
        },
        Record::Range(r) => SimEvent::Range(r),
        Record::Fault(f) => SimEvent::Fault(f),
        Record::Timebase(t) => SimEvent::Timebase(t),
        Record::Retry(r) => SimEvent::Retry(r),
        Record::Verdict(v) => SimEvent::Verdict(v),
        Record::CampaignEnd(_) => return None,
    })
}
