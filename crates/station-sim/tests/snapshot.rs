//! A snapshot taken at any operation boundary, through postcard and back, continues the
//! simulation event for event and bit for bit (`station_sim::runner::SimSnapshot`).

mod fw_common;

use fw_common::{exp1, exp2, spec};
use station_core::spec::Experiment;
use station_sim::injection::Injection;
use station_sim::runner::{Polled, SimEvent, SimSnapshot, SimSpec, Simulation};

/// Snapshot bytes, each with the number of events handed out before it.
type Snapshots = Vec<(usize, Vec<u8>)>;

/// The reference run's events and, at each boundary, the events handed out so far and the
/// snapshot's bytes.
fn reference(spec: &SimSpec) -> (Vec<SimEvent>, Snapshots, u64) {
    let mut sim = Simulation::new(spec.clone()).unwrap();
    let (mut events, mut snaps) = (Vec::new(), Vec::new());
    while let Some(p) = sim.poll_event() {
        match p {
            Polled::Event(e) => events.push(e),
            Polled::Boundary => {
                let snap = sim.snapshot().expect("a snapshot at every boundary");
                snaps.push((events.len(), postcard::to_allocvec(&snap).unwrap()));
            }
        }
    }
    (events, snaps, sim.now().as_nanos())
}

fn check_every_boundary(spec: SimSpec, min_boundaries: usize) {
    let (events, snaps, end) = reference(&spec);
    assert!(snaps.len() >= min_boundaries, "{} boundaries", snaps.len());
    for (k, (at, bytes)) in snaps.iter().enumerate() {
        let snap: SimSnapshot = postcard::from_bytes(bytes).unwrap();
        let mut sim = Simulation::restore(spec.clone(), &snap).unwrap();
        let rest: Vec<SimEvent> = std::iter::from_fn(|| sim.next_event()).collect();
        assert_eq!(rest, events[*at..], "boundary {k}");
        assert_eq!(sim.now().as_nanos(), end, "boundary {k}: end time");
    }
}

#[test]
fn exp1_continues_exactly_from_every_boundary() {
    let mut s = spec(11, Experiment::Exp1(exp1(3, 2, 2, 1)));
    s.campaign.stops = station_core::spec::Stops::from_slice(&[0.5, 1.0, 1.5]).unwrap();
    s.trace_ops = vec![3, 9];
    check_every_boundary(s, 20);
}

#[test]
fn exp2_continues_exactly_from_every_boundary() {
    let s = spec(5, Experiment::Exp2(exp2(24, 4, 6)));
    check_every_boundary(s, 24);
}

#[test]
fn a_faulty_campaign_continues_exactly() {
    let mut s = spec(7, Experiment::Exp1(exp1(3, 1, 2, 0)));
    s.faults = vec![
        Injection::BusErrors { at_op: 2, count: 1 },
        Injection::Weld { at_op: 8 },
    ];
    check_every_boundary(s, 5);
}

#[test]
fn a_snapshot_of_another_campaign_is_refused() {
    let a = spec(1, Experiment::Exp2(exp2(6, 2, 3)));
    let (_, snaps, _) = reference(&a);
    let snap: SimSnapshot = postcard::from_bytes(&snaps[2].1).unwrap();
    let mut b = a.clone();
    b.campaign.seed = 2;
    assert!(Simulation::restore(b, &snap).is_err());
    let c = spec(1, Experiment::Exp1(exp1(2, 1, 1, 0)));
    assert!(Simulation::restore(c, &snap).is_err());
}
