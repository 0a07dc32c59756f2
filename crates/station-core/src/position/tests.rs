//! The record encoding, the campaign identity, and resuming Experiment 1 and 2 from a checkpoint.
use super::*;
use crate::exp1::Exp1Setup;
use crate::exp2::Exp2Setup;

fn tb(us: u64) -> Timebase {
    Timebase {
        sample_period: Duration::from_micros(us),
        pretrigger_samples: 100,
    }
}

fn largest() -> CampaignPosition {
    CampaignPosition {
        campaign: CampaignId(u32::MAX),
        ops_done: u64::MAX,
        recorded: u32::MAX,
        experiment: ExperimentPosition::Exp1 {
            position: CyclePosition {
                cycle: u32::MAX,
                slot: u16::MAX,
                extra_done: u16::MAX,
            },
            cycle_stats: CycleStats::saturated(),
            mechanical: Timebase {
                sample_period: Duration::from_nanos(u64::MAX),
                pretrigger_samples: u16::MAX,
            },
            electrical: Timebase {
                sample_period: Duration::from_nanos(u64::MAX),
                pretrigger_samples: u16::MAX,
            },
        },
        judge: crate::limits::JudgeState::saturated(),
    }
}

#[test]
fn largest_position_fits_and_round_trips() {
    let mut buf = [0u8; MAX_ENCODED];
    let p = largest();
    let bytes = p.encode(&mut buf).unwrap();
    assert_eq!(bytes.len(), MAX_ENCODED);
    assert_eq!(decode(bytes), Ok(p));
    assert_eq!(p.encode(&mut [0u8; MAX_ENCODED - 1]), Err(BufferTooSmall));
}

#[test]
fn every_bit_flip_and_truncation_is_refused() {
    let p = CampaignPosition {
        campaign: CampaignId(7),
        ops_done: 12,
        recorded: 2,
        experiment: ExperimentPosition::Exp2 {
            resistance_done: 1,
            rng_state: 0xDEAD_BEEF,
            make: tb(2),
            resistance: tb(20),
            resistance_range: 1,
        },
        judge: Default::default(),
    };
    let mut buf = [0u8; MAX_ENCODED];
    let bytes = p.encode(&mut buf).unwrap().to_vec();
    for i in 0..bytes.len() * 8 {
        let mut b = bytes.clone();
        b[i / 8] ^= 1 << (i % 8);
        assert_eq!(decode(&b), Err(DecodeError::Corrupt), "bit {i}");
    }
    for n in 0..bytes.len() {
        assert_eq!(decode(&bytes[..n]), Err(DecodeError::Corrupt), "length {n}");
    }
    // Another version with a correct CRC is named as such.
    let mut b = bytes.clone();
    b[0] = POSITION_VERSION + 1;
    let n = b.len() - 4;
    let crc = CRC32.checksum(&b[..n]).to_le_bytes();
    b[n..].copy_from_slice(&crc);
    assert_eq!(decode(&b), Err(DecodeError::Version(POSITION_VERSION + 1)));
}

#[test]
fn campaign_id_follows_the_settings() {
    use crate::config::{Exp1Config, Exp2Config};
    let c = Exp1Config {
        cycles: 20,
        mechanical_per_cycle: 5,
        electrical_per_cycle: 5,
        additional_ops: 0,
        load_on: Duration::from_millis(130),
        cooldown: Duration::from_secs(90),
    };
    let m = crate::testkit::mech_settings();
    let e = crate::testkit::elec_settings();
    let a = Exp1Setup::new(c, m, e).campaign_id();
    assert_eq!(a, Exp1Setup::new(c, m, e).campaign_id());
    let mut c2 = c;
    c2.cycles = 21;
    assert_ne!(a, Exp1Setup::new(c2, m, e).campaign_id());
    let mut m2 = m;
    m2.trigger_level_v += 0.5;
    assert_ne!(a, Exp1Setup::new(c, m2, e).campaign_id());
    let c = Exp2Config {
        cycles: 10,
        record_every: 2,
        resistance_every: 5,
        load_on: Duration::from_millis(130),
        cooldown: Duration::from_secs(2),
        max_random_delay: Duration::from_millis(20),
    };
    let r = crate::testkit::resistance_settings();
    let b = Exp2Setup::new(c, e, r, 1).campaign_id();
    assert_ne!(b, Exp2Setup::new(c, e, r, 2).campaign_id());
    assert_ne!(a, b);
}

mod resume {
    extern crate std;
    use crate::campaign::Firmware;
    use crate::campaign::Wake;
    use crate::config::{Exp1Config, Exp2Config};
    use crate::exp1::{Exp1, Exp1Setup};
    use crate::exp2::{Exp2, Exp2Setup};
    use crate::position::{CampaignPosition, ExperimentPosition};
    use crate::record::Record;
    use crate::testkit::{self, Inject, TestIo};
    use crate::time::{Duration, Instant};
    use std::vec::Vec;

    /// Records without their times (a resumed campaign runs at other times).
    fn timeless(recs: Vec<Record>) -> Vec<Record> {
        recs.into_iter()
            .map(|r| match r {
                Record::Operation(mut o) => {
                    o.time = Instant::ZERO;
                    Record::Operation(o)
                }
                Record::Cycle(mut c) => {
                    c.time = Instant::ZERO;
                    Record::Cycle(c)
                }
                Record::Resistance(mut c) => {
                    c.time = Instant::ZERO;
                    Record::Resistance(c)
                }
                Record::CampaignEnd(mut c) => {
                    c.time = Instant::ZERO;
                    Record::CampaignEnd(c)
                }
                r => r,
            })
            .collect()
    }

    /// Polls `m` until its checkpoint has `ops` operations done; the checkpoint and the records so far.
    fn run_to<M: Firmware<TestIo>>(
        m: &mut M,
        checkpoint: impl Fn(&M) -> Option<CampaignPosition>,
        ops: u64,
    ) -> (CampaignPosition, Vec<Record>) {
        let (mut io, w) = testkit::io(Inject::default());
        for _ in 0..1_000_000 {
            if let Some(p) = checkpoint(m).filter(|p| p.ops_done == ops) {
                return (p, w.borrow().records());
            }
            let now = m
                .status()
                .poll_at
                .expect("ended before the checkpoint")
                .max(w.borrow().now);
            w.borrow_mut().now = now;
            m.poll(now, &mut io).expect("fault before the checkpoint");
        }
        panic!("no checkpoint at {ops} operations");
    }

    fn exp1_setup() -> Exp1Setup {
        let c = Exp1Config {
            cycles: 3,
            mechanical_per_cycle: 2,
            electrical_per_cycle: 2,
            additional_ops: 1,
            load_on: Duration::from_millis(130),
            cooldown: Duration::from_secs(90),
        };
        Exp1Setup::new(c, testkit::mech_settings(), testkit::elec_settings())
    }

    #[test]
    fn exp1_resumed_at_any_boundary_writes_the_rest_of_the_campaign() {
        let setup = exp1_setup();
        let (mut io, w) = testkit::io(Inject::default());
        let mut full = Exp1::new(setup, Instant::ZERO).unwrap();
        assert_eq!(
            testkit::run(&mut full, &mut io, &w, 1_000_000, None),
            Ok(Wake::Finished)
        );
        let all = timeless(w.borrow().records());
        assert_eq!(full.progress().1, 24);
        // Every operation boundary, the finished campaign included.
        for k in 0..=24u64 {
            let mut a = Exp1::new(setup, Instant::ZERO).unwrap();
            let (pos, before) = run_to(&mut a, Exp1::checkpoint, k);
            assert_eq!(pos.campaign, a.campaign_id());
            let start = Instant::ZERO + Duration::from_secs(7);
            let mut b = Exp1::resume(setup, start, &pos).unwrap();
            assert_eq!(b.poll_at(), Some(start));
            assert_eq!(b.progress(), (k, 24));
            let (mut io, w) = testkit::io(Inject::default());
            w.borrow_mut().now = start;
            assert_eq!(
                testkit::run(&mut b, &mut io, &w, 1_000_000, None),
                Ok(Wake::Finished),
                "k {k}"
            );
            let mut joined = timeless(before);
            joined.extend(timeless(w.borrow().records()));
            if k == 24 {
                // Resumed when finished: the verdict and campaign-end records come once more,
                // nothing else.
                let end = joined.pop();
                let verdict = joined.pop();
                assert_eq!(end.as_ref(), all.last());
                assert_eq!(verdict.as_ref(), all.get(all.len() - 2));
            }
            assert_eq!(joined, all, "resumed after {k} operations");
            assert_eq!(b.checkpoint().map(|p| p.ops_done), Some(24));
        }
    }

    #[test]
    fn exp1_refuses_positions_that_do_not_fit() {
        let setup = exp1_setup();
        let mut a = Exp1::new(setup, Instant::ZERO).unwrap();
        let (pos, _) = run_to(&mut a, Exp1::checkpoint, 6);
        let field =
            |p: &CampaignPosition| Exp1::resume(setup, Instant::ZERO, p).unwrap_err().0.field;
        let mut p = pos;
        p.campaign.0 ^= 1;
        assert_eq!(field(&p), "position.campaign");
        let mut p = pos;
        p.ops_done += 1;
        assert_eq!(field(&p), "position.ops_done");
        let mut p = pos;
        p.recorded += 1;
        assert_eq!(field(&p), "position.ops_done");
        let mut p = pos;
        if let ExperimentPosition::Exp1 { position, .. } = &mut p.experiment {
            position.slot = 4;
        }
        assert_eq!(field(&p), "position.position");
        let mut p = pos;
        if let ExperimentPosition::Exp1 { mechanical, .. } = &mut p.experiment {
            mechanical.sample_period = Duration::from_nanos(1);
        }
        assert_eq!(field(&p), "position.mechanical");
        // Another campaign's setup refuses it too.
        let mut other = setup;
        other.config.cycles = 4;
        assert_eq!(
            Exp1::resume(other, Instant::ZERO, &pos)
                .unwrap_err()
                .0
                .field,
            "position.campaign"
        );
        assert!(Exp1::resume(setup, Instant::ZERO, &pos).is_ok());
    }

    #[test]
    fn exp2_resumed_continues_the_random_delays_and_the_measurements() {
        let c = Exp2Config {
            cycles: 12,
            record_every: 3,
            resistance_every: 4,
            load_on: Duration::from_millis(130),
            cooldown: Duration::from_secs(2),
            max_random_delay: Duration::from_millis(20),
        };
        let setup = Exp2Setup::new(
            c,
            testkit::elec_settings(),
            testkit::resistance_settings(),
            5,
        );
        let lifts = |w: &testkit::Shared| -> Vec<Instant> {
            w.borrow()
                .log
                .iter()
                .filter(|(_, e)| *e == testkit::Ev::Set(crate::safety::Line::Solenoid, true))
                .map(|(t, _)| *t)
                .collect()
        };
        let (mut io, w) = testkit::io(Inject::default());
        let mut full = Exp2::new(setup, Instant::ZERO).unwrap();
        assert_eq!(
            testkit::run(&mut full, &mut io, &w, 1_000_000, None),
            Ok(Wake::Finished)
        );
        let all = timeless(w.borrow().records());
        let full_lifts = lifts(&w);
        for k in [0u64, 1, 4, 5, 11, 12] {
            let mut a = Exp2::new(setup, Instant::ZERO).unwrap();
            let (pos, before) = run_to(&mut a, Exp2::checkpoint, k);
            let mut b = Exp2::resume(setup, Instant::ZERO, &pos).unwrap();
            let (mut io, w) = testkit::io(Inject::default());
            assert_eq!(
                testkit::run(&mut b, &mut io, &w, 1_000_000, None),
                Ok(Wake::Finished)
            );
            let mut joined = timeless(before);
            joined.extend(timeless(w.borrow().records()));
            if k == 12 {
                // Resumed when finished: the verdict and campaign-end records come once more,
                // nothing else.
                let end = joined.pop();
                let verdict = joined.pop();
                assert_eq!(end.as_ref(), all.last());
                assert_eq!(verdict.as_ref(), all.get(all.len() - 2));
            }
            assert_eq!(joined, all, "resumed after {k} operations");
            assert_eq!(b.experiment().resistance_measurements(), 3);
            // The pauses between the resumed operations (cool-down + random delay) are the ones the
            // uninterrupted campaign had: the generator went on where it was. (The first resumed
            // operation starts with the relays at rest, so it takes one relay settle longer.)
            let gaps = |l: &[Instant]| l.windows(2).map(|p| p[1] - p[0]).collect::<Vec<_>>();
            let resumed = gaps(&lifts(&w));
            let tail = gaps(&full_lifts[k as usize..]);
            assert_eq!(resumed.len(), tail.len());
            if let (Some(a), Some(b)) = (resumed.first(), tail.first()) {
                assert!(
                    *a == *b || *a == *b + Duration::from_millis(20),
                    "k {k}: {a} {b}"
                );
            }
            assert_eq!(resumed.get(1..), tail.get(1..), "k {k}");
            if resumed.len() > 2 {
                assert!(resumed.iter().skip(1).any(|g| Some(g) != resumed.get(1)));
            }
            if k == 4 {
                // With another generator state the pauses differ: they come from the state.
                let mut p = pos;
                if let ExperimentPosition::Exp2 { rng_state, .. } = &mut p.experiment {
                    *rng_state ^= 1;
                }
                let mut c = Exp2::resume(setup, Instant::ZERO, &p).unwrap();
                let (mut io, w) = testkit::io(Inject::default());
                assert_eq!(
                    testkit::run(&mut c, &mut io, &w, 1_000_000, None),
                    Ok(Wake::Finished)
                );
                assert_ne!(gaps(&lifts(&w)).get(1..), tail.get(1..));
            }
        }
        // A position of Experiment 1 is not one of Experiment 2.
        let mut a = Exp1::new(exp1_setup(), Instant::ZERO).unwrap();
        let (mut p1, _) = run_to(&mut a, Exp1::checkpoint, 0);
        p1.campaign = Exp2::new(setup, Instant::ZERO).unwrap().campaign_id();
        assert_eq!(
            Exp2::resume(setup, Instant::ZERO, &p1).unwrap_err().0.field,
            "position.experiment"
        );
    }
}
