//! Tests of the kit itself: each safety rule fires on a sequence that breaks it, with the event
//! log around the violation in its message, and keeps quiet on the firmware's own sequences.

use super::std::string::ToString;
use super::std::vec::Vec;
use super::*;
use crate::config::Exp1Config;
use crate::exp1::{Exp1, Exp1Setup};
use crate::record::Record;

fn at(ms: u64) -> Instant {
    Instant::from_millis(ms)
}

fn log(entries: &[(u64, Ev)]) -> EventLog {
    entries.iter().map(|(t, e)| (at(*t), *e)).collect()
}

/// The kit's own pins, driven by hand past the guard: the log of a deliberately wrong sequence.
fn hand_driven(steps: &[(u64, Line, bool)]) -> EventLog {
    use embedded_hal::digital::OutputPin;
    let (_, w) = io(Inject::default());
    for (t, line, high) in steps {
        w.borrow_mut().now = at(*t);
        let mut pin = Pin {
            line: *line,
            w: w.clone(),
        };
        pin.set_state((*high).into()).unwrap();
    }
    let log = w.borrow().log.clone();
    log
}

/// One good Experiment 1 cycle on the kit: two mechanical and one electrical recorded make, each
/// after an unrecorded one.
fn good_cycle() -> EventLog {
    let config = Exp1Config {
        cycles: 1,
        mechanical_per_cycle: 2,
        electrical_per_cycle: 1,
        additional_ops: 1,
        load_on: Duration::from_millis(130),
        cooldown: Duration::from_secs(90),
    };
    let setup = Exp1Setup::new(config, mech_settings(), elec_settings());
    let mut e = Exp1::new(setup, Instant::ZERO).unwrap();
    let (mut io, w) = io(Inject::default());
    assert_eq!(run(&mut e, &mut io, &w, 10_000, None), Ok(Wake::Finished));
    let log = w.borrow().log.clone();
    log
}

#[test]
fn the_firmware_keeps_every_rule() {
    let log = good_cycle();
    log.assert_all(&Rule::station(&crate::timing::Timing::default()));
    log.assert(Rule::LoadOnAtMost {
        max: Duration::from_millis(400),
    });
}

#[test]
#[should_panic(expected = "no relay changes over while the load is on")]
fn a_relay_moved_under_load_fails() {
    let log = hand_driven(&[(0, Line::Load, true), (10, Line::ChangeOver, true)]);
    log.assert(Rule::NoRelayMovesUnderLoad);
}

#[test]
fn a_load_closed_before_the_change_over_settled_fails_with_the_log() {
    let rule = Rule::LoadAfterRelaysSettle {
        settle: Duration::from_millis(20),
    };
    let early = hand_driven(&[(0, Line::ChangeOver, true), (5, Line::Load, true)]);
    let v = rule.check(&early).unwrap_err();
    assert_eq!((v.index, v.at), (1, at(5)));
    let text = v.to_string();
    assert!(
        text.contains("closes only after the change-over has settled"),
        "{text}"
    );
    assert!(
        text.contains("closed 5.000 ms after the change-over relay moved"),
        "{text}"
    );
    assert!(
        text.contains(">>") && text.contains("change-over relay on"),
        "{text}"
    );
    let settled = hand_driven(&[(0, Line::ChangeOver, true), (20, Line::Load, true)]);
    assert_eq!(rule.check(&settled), Ok(()));
}

#[test]
#[should_panic(expected = "the solenoid is never energised while the probe relay is closed")]
fn the_solenoid_with_the_probe_closed_fails() {
    let log = hand_driven(&[(0, Line::Probe, true), (1, Line::Solenoid, true)]);
    log.assert(Rule::SolenoidNeverWithProbe);
}

#[test]
fn a_make_without_its_record_or_with_two_fails() {
    let good = good_cycle();
    assert_eq!(good.check(Rule::EveryMakeRecordedOnce), Ok(()));
    let is_op = |e: &Ev| matches!(e, Ev::Record(Record::Operation(_)));
    // The first operation record lost.
    let first = good.iter().position(|(_, e)| is_op(e)).unwrap();
    let lost: EventLog = good
        .iter()
        .enumerate()
        .filter(|(k, _)| *k != first)
        .map(|(_, x)| *x)
        .collect();
    let v = lost.check(Rule::EveryMakeRecordedOnce).unwrap_err();
    assert!(v.what.contains("has no operation record"), "{v}");
    assert!(
        v.to_string()
            .contains("every make is recorded exactly once"),
        "{v}"
    );
    // The first operation record written twice.
    let mut twice: Vec<(Instant, Ev)> = good.to_vec();
    twice.insert(first + 1, good[first]);
    let twice: EventLog = twice.into_iter().collect();
    let v = twice.check(Rule::EveryMakeRecordedOnce).unwrap_err();
    // The first recorded make is operation 2 (operation 1 is its unrecorded additional one).
    assert!(v.what.contains("operation 2 recorded again"), "{v}");
    assert_eq!(v.index, first + 1);
}

#[test]
fn outputs_left_on_after_a_fault_fail() {
    let fault = Some(Fault::NoMake);
    let rule = Rule::SafeWithinOnePollOfFault;
    let on = log(&[(0, Ev::Set(Line::Load, true)), (1, Ev::Poll(fault))]);
    let v = on.check(rule).unwrap_err();
    assert!(v.what.contains("the load relays still energised"), "{v}");
    let safe = log(&[
        (0, Ev::Set(Line::Load, true)),
        (1, Ev::Set(Line::Load, false)),
        (1, Ev::Poll(fault)),
    ]);
    assert_eq!(safe.check(rule), Ok(()));
    let relit = log(&[(1, Ev::Poll(fault)), (2, Ev::Set(Line::Solenoid, true))]);
    assert!(relit
        .check(rule)
        .unwrap_err()
        .what
        .contains("after the fault"));
    // A stop the firmware does not act on: the next poll leaves an output on ...
    let ignored = log(&[
        (0, Ev::Set(Line::ChangeOver, true)),
        (1, Ev::StopRequested),
        (2, Ev::Poll(None)),
    ]);
    let v = ignored.check(rule).unwrap_err();
    assert!(v.what.contains("went on with the change-over relay"), "{v}");
    // ... or leaves none on but goes on to the next operation.
    let carried_on = log(&[
        (1, Ev::StopRequested),
        (2, Ev::Poll(None)),
        (3, Ev::Set(Line::Solenoid, true)),
    ]);
    let v = carried_on.check(rule).unwrap_err();
    assert!(v.what.contains("energised after the stop request"), "{v}");
    // A stop while a completed campaign sends its last records: every output low at once, the
    // campaign ends completed.
    let completed = log(&[
        (0, Ev::Set(Line::ChangeOver, true)),
        (1, Ev::StopRequested),
        (1, Ev::Set(Line::ChangeOver, false)),
        (2, Ev::Poll(None)),
        (3, Ev::Poll(None)),
    ]);
    assert_eq!(completed.check(rule), Ok(()));
}

#[test]
#[should_panic(expected = "the load went off after 300.000 ms")]
fn a_load_on_too_long_fails() {
    let log = hand_driven(&[(0, Line::Load, true), (300, Line::Load, false)]);
    log.assert(Rule::LoadOnAtMost {
        max: Duration::from_millis(200),
    });
}

#[test]
fn the_excerpt_marks_the_entry_and_folds_the_polls() {
    let mut entries = Vec::new();
    entries.push((0, Ev::Set(Line::Solenoid, true)));
    entries.extend((1..40).map(|t| (t, Ev::Poll(None))));
    entries.push((40, Ev::Contact(false)));
    let l = log(&entries);
    let text = l.excerpt(40, 3, 0);
    assert_eq!(text.lines().count(), 3, "{text}");
    assert!(text.contains("... 39 polls"), "{text}");
    assert!(text.lines().last().unwrap().starts_with("  >>"), "{text}");
}

#[test]
fn given_stores_are_what_the_recorder_returns() {
    let mut stores = [[0u8; crate::capture::SAMPLES]; 2];
    stores[0] = trace(&mech_settings(), Channel::One);
    stores[1][0] = 7;
    let (mut io, w) = io(Inject {
        stores: std::vec![stores].leak(),
        ..Inject::default()
    });
    let setup = Exp1Setup::new(
        Exp1Config {
            cycles: 1,
            mechanical_per_cycle: 1,
            electrical_per_cycle: 0,
            additional_ops: 0,
            load_on: Duration::from_millis(130),
            cooldown: Duration::from_secs(1),
        },
        mech_settings(),
        elec_settings(),
    );
    let mut e = Exp1::new(setup, Instant::ZERO).unwrap();
    assert_eq!(run(&mut e, &mut io, &w, 10_000, None), Ok(Wake::Finished));
    assert_eq!(e.stores()[1][0], 7);
    assert_eq!(w.borrow().make_readouts, 1);
}
