//! Tests of the acquisition engine.

use super::*;
use crate::panel::Period;
use std::cell::Cell;

/// Low until `step`, then high; counts the calls.
struct Step {
    step: Instant,
    samples: Cell<u64>,
}
impl AnalogSource for Step {
    fn sample(&self, t: Instant) -> [f32; 2] {
        self.samples.set(self.samples.get() + 1);
        if t >= self.step {
            [5.0, -2.0]
        } else {
            [0.0, 0.0]
        }
    }
    fn quiet_until(&self, t: Instant) -> Instant {
        if t < self.step {
            self.step
        } else {
            Instant::MAX
        }
    }
}

fn panel() -> Panel {
    Panel {
        range: [9, 9],
        period: Period::from_nanos(1000).unwrap(),
        level: 140,
        pretrigger: 100,
        ..Panel::default()
    }
}

#[test]
fn quiet_spans_are_skipped_and_the_record_is_exact() {
    let src = Step {
        step: Instant::from_millis(90_000) + station_time::Duration::from_nanos(1500),
        samples: Cell::new(0),
    };
    let p = panel();
    let mut a = Acquisition::new(&p, Instant::ZERO);
    a.run_to(&src, Instant::from_millis(45_000));
    assert!(a.waiting());
    let pred = a.predict_completion(&src).unwrap();
    a.run_to(&src, Instant::from_millis(100_000));
    assert!(a.done());
    // Trigger at the first sample at or after the step: t = 90 s + 2 us.
    let trig = Instant::from_millis(90_000) + station_time::Duration::from_micros(2);
    assert_eq!(a.trigger_time(), Some(trig));
    assert!(
        pred <= trig + station_time::Duration::from_micros(3995),
        "{pred}"
    );
    assert!(
        src.samples.get() < 100,
        "sampled {} times",
        src.samples.get()
    );
    let store = a.into_store().unwrap();
    let q = Quantizer::new(&p);
    let lo = q.codes([0.0, 0.0]).0;
    let hi = q.codes([5.0, -2.0]).0;
    for (i, (&a, &b)) in store[0].iter().zip(store[1].iter()).enumerate() {
        let want = if i < 100 { lo } else { hi };
        assert_eq!([a, b], want, "sample {i}");
    }
}

#[test]
fn trigger_waits_for_a_full_pretrigger_ring() {
    // The step comes 10 samples after arming but the ring needs 100: no trigger (the signal
    // never crosses again).
    let src = Step {
        step: Instant::from_micros(10),
        samples: Cell::new(0),
    };
    let mut a = Acquisition::new(&panel(), Instant::ZERO);
    a.run_to(&src, Instant::from_millis(10));
    assert!(a.waiting());
    a.force_trigger(Instant::from_millis(10));
    a.run_to(&src, Instant::from_millis(20));
    assert!(a.done());
    assert_eq!(a.trigger_time(), Some(Instant::from_micros(10_001)));
}

#[test]
fn quantizer_clips_and_rounds() {
    let q = Quantizer::new(&panel()); // +-10 V, 78.125 mV per LSB
    assert_eq!(q.codes([0.0, 10.0]).0, [128, 255]);
    assert_eq!(q.codes([-10.0, 0.078125]).0, [0, 129]);
    assert_eq!(q.codes([25.0, 0.0]), ([255, 128], true));
    assert_eq!(q.codes([f32::NAN, 0.0]), ([128, 128], true));
}

/// `round_code` is round-half-away-from-zero at every half and whole code and the floats
/// next to them, and on a dense grid over the whole range.
#[test]
fn code_rounding_is_exact() {
    let check = |c: f32| {
        if (0.0..=255.0).contains(&c) {
            assert_eq!(round_code(c), (c as f64).round() as u32, "{c:e}");
        }
    };
    for k in 0..=510 {
        let mut c = k as f32 * 0.5;
        let mut d = c;
        for _ in 0..8 {
            check(c);
            check(d);
            c = c.next_up();
            d = d.next_down();
        }
    }
    for k in 0..2_000_000 {
        check(k as f32 * (255.0 / 2_000_000.0));
    }
}

/// A slow sine that crosses the trigger level now and then, busy everywhere; with or
/// without a revision (so with or without the kept look-ahead).
struct Wave {
    revision: Option<u64>,
    samples: Cell<u64>,
}
impl AnalogSource for Wave {
    fn sample(&self, t: Instant) -> [f32; 2] {
        self.samples.set(self.samples.get() + 1);
        let x = t.as_nanos() as f64 * 1e-9;
        [(9.0 * (x * 2100.0).sin()) as f32, 0.0]
    }
    fn quiet_until(&self, t: Instant) -> Instant {
        t
    }
    fn revision(&self) -> Option<u64> {
        self.revision
    }
}

/// Input 1 a 9 V sine throughout, input 2 zero until `rise_ns`, then a fast sine; says how
/// long input 2 stays zero when `steady` (the truth as it stands: a later rise can be set,
/// in the future, which takes a new revision), nothing otherwise.
struct Burst {
    rise_ns: Cell<u64>,
    steady: bool,
    samples: Cell<u64>,
}
impl AnalogSource for Burst {
    fn sample(&self, t: Instant) -> [f32; 2] {
        self.samples.set(self.samples.get() + 1);
        let x = t.as_nanos() as f64 * 1e-9;
        let b = if t.as_nanos() < self.rise_ns.get() {
            0.0
        } else {
            1.5 * (x * 9000.0).sin()
        };
        [(9.0 * (x * 2100.0).sin()) as f32, b as f32]
    }
    fn quiet_until(&self, t: Instant) -> Instant {
        t
    }
    fn steady_until(&self, t: Instant, ch: usize) -> Instant {
        if self.steady && ch == 1 && t.as_nanos() < self.rise_ns.get() {
            Instant::from_nanos(self.rise_ns.get())
        } else {
            t
        }
    }
    fn revision(&self) -> Option<u64> {
        Some(self.rise_ns.get())
    }
}

proptest::proptest! {
    /// Predictions that continue a kept look-ahead are the predictions made afresh, at every
    /// point of a capture, the kept look-ahead synthesises fewer samples, and the capture
    /// that takes the look-ahead's codes records what one that makes them all records.
    #[test]
    fn kept_lookahead_predicts_as_a_fresh_one(
        steps in proptest::collection::vec((1u64..400, 1usize..4), 1..40),
    ) {
        let p = panel();
        let kept = Wave { revision: Some(7), samples: Cell::new(0) };
        let fresh = Wave { revision: None, samples: Cell::new(0) };
        let (mut a, mut b) = (Acquisition::new(&p, Instant::ZERO), Acquisition::new(&p, Instant::ZERO));
        let mut now = Instant::ZERO;
        for (us, predictions) in steps {
            now += station_time::Duration::from_micros(us);
            a.run_to(&kept, now);
            b.run_to(&fresh, now);
            for _ in 0..predictions {
                proptest::prop_assert_eq!(a.predict_completion(&kept), b.predict_completion(&fresh));
            }
        }
        proptest::prop_assert!(kept.samples.get() <= fresh.samples.get());
        // and the record the capture takes partly from the look-ahead's codes is the record
        // of a capture that made every sample itself
        let plain = Wave { revision: None, samples: Cell::new(0) };
        let mut c = Acquisition::new(&p, Instant::ZERO);
        c.run_to(&plain, now);
        let end = now + station_time::Duration::from_millis(50);
        a.run_to(&kept, end);
        c.run_to(&plain, end);
        proptest::prop_assert_eq!(a.trigger_time(), c.trigger_time());
        proptest::prop_assert_eq!(a.overload(), c.overload());
        proptest::prop_assert_eq!(a.into_store(), c.into_store());
    }

    /// A capture that skips the spans in which its trigger input is steady records what one
    /// that takes every sample records, for any rise time, pre-trigger length, level and run
    /// and prediction pattern.
    #[test]
    fn steady_spans_give_the_same_record(
        rise_us in 0u64..30_000, pre in 0u16..3000, level in 129u8..150,
        steps in proptest::collection::vec((1u64..3000, 0usize..3), 1..30),
        switch in 0usize..30,
    ) {
        let p = Panel {
            trigger_source: TriggerSource::B,
            rising: true,
            level,
            pretrigger: pre,
            range: [9, 7],
            ..panel()
        };
        // input 2 steady for ever until step `switch`, which sets the rise `rise_us` ahead
        let steady = Burst { rise_ns: Cell::new(u64::MAX), steady: true, samples: Cell::new(0) };
        let every = Burst { rise_ns: Cell::new(u64::MAX), steady: false, samples: Cell::new(0) };
        let (mut a, mut b) = (Acquisition::new(&p, Instant::ZERO), Acquisition::new(&p, Instant::ZERO));
        let mut now = Instant::ZERO;
        for (j, (us, predictions)) in steps.into_iter().enumerate() {
            if j == switch {
                let rise = now.as_nanos() + rise_us * 1000;
                steady.rise_ns.set(rise);
                every.rise_ns.set(rise);
            }
            now += station_time::Duration::from_micros(us);
            for _ in 0..predictions {
                proptest::prop_assert_eq!(a.predict_completion(&steady), b.predict_completion(&every));
            }
            a.run_to(&steady, now);
            b.run_to(&every, now);
        }
        if steady.rise_ns.get() == u64::MAX {
            let rise = now.as_nanos() + rise_us * 1000;
            steady.rise_ns.set(rise);
            every.rise_ns.set(rise);
        }
        let end = now + station_time::Duration::from_millis(60);
        a.run_to(&steady, end);
        b.run_to(&every, end);
        proptest::prop_assert!(a.done() && b.done());
        proptest::prop_assert_eq!(a.trigger_time(), b.trigger_time());
        proptest::prop_assert_eq!(a.overload(), b.overload());
        proptest::prop_assert_eq!(a.into_store(), b.into_store());
    }

    /// The pre-trigger ring holds what a plain bounded queue holds after the same runs of
    /// repeated codes and slices, for every capacity (0 included).
    #[test]
    fn pre_ring_is_a_bounded_queue(
        cap in 0usize..40,
        ops in proptest::collection::vec((proptest::bool::ANY, 0u64..90, 0u8..255), 0..30),
    ) {
        let mut ring = PreRing::new(cap);
        let mut model = std::collections::VecDeque::new();
        for (k, (slice, n, code)) in ops.into_iter().enumerate() {
            let run: Vec<[u8; 2]> = (0..n).map(|j| [code.wrapping_add(j as u8), k as u8]).collect();
            if slice {
                ring.push_slice(&run);
            } else {
                ring.push_repeat([code, k as u8], n);
            }
            let pushed: Vec<[u8; 2]> = if slice { run } else { vec![[code, k as u8]; n as usize] };
            for c in pushed {
                model.push_back(c);
                if model.len() > cap {
                    model.pop_front();
                }
            }
            let channel = |ch| {
                let mut held = vec![1, 2];
                ring.append_to(ch, &mut held);
                held.split_off(2)
            };
            let (a, b) = (channel(0), channel(1));
            let held: Vec<[u8; 2]> = a.iter().zip(&b).map(|(&x, &y)| [x, y]).collect();
            proptest::prop_assert_eq!(a.len(), b.len());
            proptest::prop_assert_eq!(&held, &model.iter().copied().collect::<Vec<_>>());
        }
    }

    /// The block quantizer gives, sample by sample, what the per-sample one gives (codes and
    /// protection-limit flags), over the whole input range and beyond it, NaN included.
    #[test]
    fn block_codes_match_per_sample(
        v in proptest::collection::vec(
            (proptest::prop_oneof![-30.0f32..30.0, proptest::strategy::Just(f32::NAN)],
             -30.0f32..30.0),
            0..300,
        )
    ) {
        let q = Quantizer::new(&panel());
        let (a, b): (Vec<f32>, Vec<f32>) = v.into_iter().unzip();
        let mut codes = vec![[0u8; 2]; a.len()];
        let mut over = vec![true; a.len()];
        q.codes_each([&a, &b], &mut codes, &mut over);
        let mut store = [vec![7u8], vec![9u8]];
        let any_over = q.codes_block([&a, &b], &mut store);
        for j in 0..a.len() {
            let want = q.codes([a[j], b[j]]);
            proptest::prop_assert_eq!((codes[j], over[j]), want, "sample {}", j);
            proptest::prop_assert_eq!([store[0][j + 1], store[1][j + 1]], want.0, "sample {}", j);
        }
        proptest::prop_assert_eq!(any_over, over.iter().any(|&o| o));
        proptest::prop_assert_eq!((store[0][0], store[1][0]), (7, 9), "appended");
    }
}

/// After a long steady span the capture makes only the samples it records (and the first of
/// the span), not the 20,000 before the rise.
#[test]
fn a_steady_span_is_not_made() {
    let p = Panel {
        trigger_source: TriggerSource::B,
        rising: true,
        level: 140,
        pretrigger: 500,
        range: [9, 7],
        ..panel()
    };
    let src = Burst {
        rise_ns: Cell::new(20_000_000),
        steady: true,
        samples: Cell::new(0),
    };
    let mut a = Acquisition::new(&p, Instant::ZERO);
    a.predict_completion(&src);
    a.run_to(&src, Instant::from_millis(40));
    assert!(a.done());
    assert!(
        src.samples.get() < 6_000,
        "{} samples made",
        src.samples.get()
    );
}

/// Inputs constant between the changes (time in ns, both voltages), which say how long they
/// stay quiet; a change added in the future takes a new revision.
struct Plateaus {
    changes: std::cell::RefCell<Vec<(u64, [f32; 2])>>,
    revision: Cell<u64>,
}
impl AnalogSource for Plateaus {
    fn sample(&self, t: Instant) -> [f32; 2] {
        let changes = self.changes.borrow();
        let at = changes.partition_point(|c| c.0 <= t.as_nanos());
        at.checked_sub(1).map_or([0.0, 0.0], |j| changes[j].1)
    }
    fn quiet_until(&self, t: Instant) -> Instant {
        let changes = self.changes.borrow();
        let at = changes.partition_point(|c| c.0 <= t.as_nanos());
        changes
            .get(at)
            .map_or(Instant::MAX, |c| Instant::from_nanos(c.0))
    }
    fn revision(&self) -> Option<u64> {
        Some(self.revision.get())
    }
}

/// A source's inputs without its revision: nothing worked out from them may be kept.
struct Forgetful<'a, S>(&'a S);
impl<S: AnalogSource> AnalogSource for Forgetful<'_, S> {
    fn sample(&self, t: Instant) -> [f32; 2] {
        self.0.sample(t)
    }
    fn quiet_until(&self, t: Instant) -> Instant {
        self.0.quiet_until(t)
    }
}

proptest::proptest! {
    /// A prediction kept from the start of a quiet span is, at every later point of the capture,
    /// the prediction worked out afresh, and working it out afresh leaves the look-ahead and its
    /// codes as they are: two captures, one of which forgets the kept prediction before each,
    /// predict alike, keep alike and record alike, with changes added on the way and manual
    /// triggers; and the record is that of a capture of the same inputs without a revision
    /// (which keeps no quiet span's codes).
    #[test]
    fn a_kept_quiet_prediction_is_the_fresh_one(
        changes in proptest::collection::vec((0u64..20_000, 0usize..4, 0usize..4), 0..12),
        steps in proptest::collection::vec((0u64..600, 0usize..4, 0u8..12), 1..40),
        pre in 0u16..400,
    ) {
        let p = Panel { pretrigger: pre, ..panel() };
        let volts = [0.0, 2.0, -1.0, 5.0];
        let mut changes: Vec<(u64, [f32; 2])> =
            changes.into_iter().map(|(us, a, b)| (us * 1000, [volts[a], volts[b]])).collect();
        changes.sort_by_key(|c| c.0);
        let src = Plateaus { changes: std::cell::RefCell::new(changes), revision: Cell::new(1) };
        let (mut a, mut b) = (Acquisition::new(&p, Instant::ZERO), Acquisition::new(&p, Instant::ZERO));
        let mut c = Acquisition::new(&p, Instant::ZERO);
        let mut now = Instant::ZERO;
        for (us, predictions, action) in steps {
            now += station_time::Duration::from_micros(us);
            match action {
                0 => {
                    // a change 0.5 ms ahead: new inputs, a new revision
                    let at = now.as_nanos() + 500_000;
                    let mut changes = src.changes.borrow_mut();
                    let j = changes.partition_point(|c| c.0 <= at);
                    changes.insert(j, (at, [volts[predictions], 0.0]));
                    src.revision.set(src.revision.get() + 1);
                }
                1 => {
                    a.force_trigger(now);
                    b.force_trigger(now);
                    c.force_trigger(now);
                }
                _ => {}
            }
            a.run_to(&src, now);
            b.run_to(&src, now);
            c.run_to(&Forgetful(&src), now);
            for _ in 0..predictions {
                b.quiet.set(None);
                proptest::prop_assert_eq!(a.predict_completion(&src), b.predict_completion(&src));
                proptest::prop_assert_eq!(
                    format!("{:?}", (a.lookahead.get(), &*a.scanned.borrow())),
                    format!("{:?}", (b.lookahead.get(), &*b.scanned.borrow()))
                );
            }
        }
        a.force_trigger(now);
        b.force_trigger(now);
        c.force_trigger(now);
        let end = now + station_time::Duration::from_millis(10);
        a.run_to(&src, end);
        b.run_to(&src, end);
        c.run_to(&Forgetful(&src), end);
        proptest::prop_assert!(a.done() && b.done() && c.done());
        proptest::prop_assert_eq!(a.trigger_time(), b.trigger_time());
        proptest::prop_assert_eq!(a.trigger_time(), c.trigger_time());
        proptest::prop_assert_eq!(a.overload(), c.overload());
        let store = a.into_store();
        proptest::prop_assert_eq!(&store, &b.into_store());
        proptest::prop_assert_eq!(store, c.into_store());
    }
}
