//! A short campaign of each experiment through the board glue (outputs through driver stages, the
//! contact input with its EXTI edges, the 64-bit clock on a 32-bit timer, the main loop, the
//! position in flash) on the simulated rig gives the native run's records byte for byte, and the
//! rig sees the same operations (the same truths).

use hal_sim::flash::SimFlash;
use hal_sim::ContactKind;
use station_board::position::NvPosition;
use station_board::sim::{run_campaign, QuietHost, SimFrames};
use station_core::campaign::Wake;
use station_core::config::{Exp1Config, Exp2Config};
use station_core::record::{FrameDecoder, Record, MAX_RECORD_FRAME};
use station_core::spec::{CampaignSpec, Experiment, Stops, Supply};
use station_sim::runner::{SimEvent, SimSpec, Simulation};
use station_time::Duration;

/// ci-short: two cycles of five mechanical and five electrical makes, 12 A d.c. on rivets.
fn exp1() -> SimSpec {
    let campaign = CampaignSpec {
        experiment: Experiment::Exp1(Exp1Config {
            cycles: 2,
            mechanical_per_cycle: 5,
            electrical_per_cycle: 5,
            additional_ops: 0,
            load_on: Duration::from_millis(130),
            cooldown: Duration::from_secs(90),
        }),
        stops: Stops::one(0.75),
        force_n: 2.7,
        supply: Supply::dc(120.0, 12.0),
        seed: 7,
        limits: Default::default(),
    };
    SimSpec::new("ci-short", campaign, ContactKind::Rivet)
}

/// ci-short-exp2: twenty a.c. makes at 16 A, every tenth recorded and followed by a resistance
/// measurement.
fn exp2() -> SimSpec {
    let campaign = CampaignSpec {
        experiment: Experiment::Exp2(Exp2Config {
            cycles: 20,
            record_every: 10,
            resistance_every: 10,
            load_on: Duration::from_millis(130),
            cooldown: Duration::from_secs(90),
            max_random_delay: Duration::from_millis(20),
        }),
        stops: Stops::one(0.75),
        force_n: 2.7,
        supply: Supply::ac(200.0, 16.0, 50.0),
        seed: 11,
        limits: Default::default(),
    };
    SimSpec::new("ci-short-exp2", campaign, ContactKind::Rivet)
}

/// The native run's record frames (every record but the campaign's end, which the runner does
/// not hand out) and its truths' impact velocities.
fn native(spec: &SimSpec) -> (Vec<Vec<u8>>, Vec<(u64, f64)>) {
    let mut sim = Simulation::new(spec.clone()).unwrap();
    let mut frames = Vec::new();
    let mut truths = Vec::new();
    while let Some(ev) = sim.next_event() {
        let rec = match ev {
            SimEvent::Operation { record, truth, .. } => {
                truths.extend(truth.map(|t| (t.op, t.impact_velocity_m_s)));
                Record::Operation(record)
            }
            SimEvent::Cycle(c) => Record::Cycle(c),
            SimEvent::Resistance { record, .. } => Record::Resistance(record),
            SimEvent::Range(r) => Record::Range(r),
            SimEvent::Fault(f) => Record::Fault(f),
            SimEvent::Timebase(t) => Record::Timebase(t),
            SimEvent::Retry(r) => Record::Retry(r),
            SimEvent::Verdict(v) => Record::Verdict(v),
            _ => continue,
        };
        let mut buf = [0u8; MAX_RECORD_FRAME];
        frames.push(
            station_core::record::encode(&rec, &mut buf)
                .unwrap()
                .to_vec(),
        );
    }
    (frames, truths)
}

fn same_as_native(spec: SimSpec) {
    let (want, want_truths) = native(&spec);
    let sink = SimFrames::default();
    let mut host = QuietHost::default();
    let mut nv = NvPosition::new(SimFlash::<1, 131_072>::new(2), 0..262_144, 5);
    let run = run_campaign(&spec, sink.clone(), Some(&mut nv), &mut host).unwrap();
    assert_eq!(run.end.result, Ok(Wake::Finished), "{}", spec.name);
    assert_eq!(run.clock_errors, 0);
    assert!(!run.end.link_lost);
    let got: Vec<Vec<u8>> = sink
        .0
        .borrow()
        .iter()
        .filter(|f| {
            let mut rest = &f[..];
            let r = FrameDecoder::new().next_record(&mut rest);
            !matches!(r, Some(Ok(Record::CampaignEnd(_))))
        })
        .cloned()
        .collect();
    assert_eq!(got.len(), want.len(), "{}: record count", spec.name);
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(g, w, "{}: record {i} differs", spec.name);
    }
    // The rig's truths of the recorded operations (the native runner pairs only those).
    let truths: Vec<(u64, f64)> = run
        .truths
        .iter()
        .filter(|t| want_truths.iter().any(|w| w.0 == t.op))
        .map(|t| (t.op, t.impact_velocity_m_s))
        .collect();
    assert_eq!(truths, want_truths, "{}: the rig's truths", spec.name);
    // The clock crossed thousands of half periods of the 32-bit timer; the contact's interrupt
    // saw the bounces; the position was saved as it went.
    assert!(run.now.as_nanos() > 500 * (1u64 << 31));
    assert!(run.end.beat.edges >= want_truths.len() as u32);
    assert!(run.end.beat.saves >= 2);
    assert_eq!(run.end.beat.save_errors, 0);
    assert!(host.beats.len() as u64 >= run.now.as_nanos() / 1_000_000_000 - 1);
}

#[test]
fn experiment_1_through_the_glue_is_the_native_run() {
    same_as_native(exp1());
}

#[test]
fn experiment_2_through_the_glue_is_the_native_run() {
    same_as_native(exp2());
}
