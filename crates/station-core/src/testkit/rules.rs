//! The station's safety rules as checks of an event log: [`Rule`] says one rule,
//! [`Rule::check`] finds its first violation in a log, and [`Violation`] says what broke, where,
//! and shows the event log around it.
//!
//! ```
//! use station_core::safety::Line;
//! use station_core::testkit::{Ev, EventLog, Rule};
//! use station_core::time::{Duration, Instant};
//! // A hand-written sequence that closes the load 5 ms after the change-over moved.
//! let log: EventLog = [
//!     (Instant::from_millis(0), Ev::Set(Line::ChangeOver, true)),
//!     (Instant::from_millis(5), Ev::Set(Line::Load, true)),
//! ]
//! .into_iter()
//! .collect();
//! let rule = Rule::LoadAfterRelaysSettle { settle: Duration::from_millis(20) };
//! let broken = rule.check(&log).unwrap_err();
//! assert_eq!(broken.index, 1);
//! assert!(broken.to_string().contains(">>"));
//! assert!(Rule::NoRelayMovesUnderLoad.check(&log).is_ok());
//! ```
//!
//! # Contract
//! - A check reads only the log: the output levels are the levels of the `Set` entries (all lines
//!   low before the first), the polls are the `Poll` entries a driver such as [`super::run`] logs.
//! - `check` returns the first violation in log order; `Ok` means the log keeps the rule.
//! - [`EventLog::assert`] panics with the violation's text: the rule in words, what broke, and
//!   the log around the entry.

use super::log::{Ev, EventLog};
use super::std::format;
use super::std::string::String;
use crate::record::Record;
use crate::safety::{Line, OutputState};
use crate::time::{Duration, Instant};
use crate::timing::Timing;
use core::fmt;

/// One safety rule of the station, as a check of an event log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    /// "No relay changes over while the load is on": the change-over and probe relays never move
    /// while the load relays are closed.
    NoRelayMovesUnderLoad,
    /// "The load relay closes only after the change-over has settled": the load relays close at
    /// least `settle` after the last move of the change-over or the probe relay.
    LoadAfterRelaysSettle {
        /// The relays' settling time (the firmware's [`Timing::relay_settle`]).
        settle: Duration,
    },
    /// "The solenoid is never energised while the probe relay is closed".
    SolenoidNeverWithProbe,
    /// "Every make is recorded exactly once": each recorded make (the recorder armed before the
    /// release, the contact closed after it, both stores read out) has one operation record, in
    /// order, and no operation is recorded twice.
    EveryMakeRecordedOnce,
    /// "After any fault all outputs are safe within one poll": at the end of every poll that
    /// reports a fault every output is low; the first poll after a stop request reports one or,
    /// when the campaign had completed and only its last records were going out, ends with every
    /// output low; no output is energised after a fault or such a stop.
    SafeWithinOnePollOfFault,
    /// "The load is never on longer than `max`".
    LoadOnAtMost {
        /// The longest one load on-time may last.
        max: Duration,
    },
}

impl Rule {
    /// The interlocks that hold whatever a test injects (what [`super::run`] checks after every
    /// run).
    pub const INTERLOCKS: [Rule; 3] = [
        Rule::NoRelayMovesUnderLoad,
        Rule::SolenoidNeverWithProbe,
        Rule::SafeWithinOnePollOfFault,
    ];

    /// The interlocks, the relay settling of `timing` and the record rule: what a campaign that
    /// runs without a sink failure keeps.
    pub fn station(timing: &Timing) -> [Rule; 5] {
        [
            Rule::NoRelayMovesUnderLoad,
            Rule::LoadAfterRelaysSettle {
                settle: timing.relay_settle,
            },
            Rule::SolenoidNeverWithProbe,
            Rule::EveryMakeRecordedOnce,
            Rule::SafeWithinOnePollOfFault,
        ]
    }

    /// The rule in words.
    pub fn says(&self) -> String {
        match self {
            Rule::NoRelayMovesUnderLoad => "no relay changes over while the load is on".into(),
            Rule::LoadAfterRelaysSettle { settle } => {
                format!("the load relay closes only after the change-over has settled ({settle})")
            }
            Rule::SolenoidNeverWithProbe => {
                "the solenoid is never energised while the probe relay is closed".into()
            }
            Rule::EveryMakeRecordedOnce => "every make is recorded exactly once".into(),
            Rule::SafeWithinOnePollOfFault => {
                "after any fault all outputs are safe within one poll".into()
            }
            Rule::LoadOnAtMost { max } => format!("the load is never on longer than {max}"),
        }
    }

    /// The first violation of the rule in `log`.
    pub fn check(&self, log: &EventLog) -> Result<(), Violation> {
        let found = match *self {
            Rule::NoRelayMovesUnderLoad => relay_under_load(log),
            Rule::LoadAfterRelaysSettle { settle } => load_before_settled(log, settle),
            Rule::SolenoidNeverWithProbe => solenoid_with_probe(log),
            Rule::EveryMakeRecordedOnce => makes_without_one_record(log),
            Rule::SafeWithinOnePollOfFault => unsafe_after_fault(log),
            Rule::LoadOnAtMost { max } => load_on_too_long(log, max),
        };
        match found {
            None => Ok(()),
            Some((index, what)) => Err(Violation {
                rule: *self,
                index,
                at: log.get(index).map_or(Instant::ZERO, |(t, _)| *t),
                what,
                excerpt: log.excerpt(index, 12, 4),
            }),
        }
    }
}

/// A broken rule: which, at which entry of the log, what happened, and the log around it.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// The rule.
    pub rule: Rule,
    /// The index of the offending entry in the log.
    pub index: usize,
    /// Its instant.
    pub at: Instant,
    /// What happened, in words.
    pub what: String,
    /// The event log around the entry ([`EventLog::excerpt`]).
    pub excerpt: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "safety rule broken: {}", self.rule.says())?;
        writeln!(f, "  {} (entry {}, {})", self.what, self.index, self.at)?;
        writeln!(f, "  event log around it:")?;
        f.write_str(&self.excerpt)
    }
}

impl core::error::Error for Violation {}

impl EventLog {
    /// Checks `rule` on the log ([`Rule::check`]).
    pub fn check(&self, rule: Rule) -> Result<(), Violation> {
        rule.check(self)
    }

    /// Asserts that the log keeps `rule`; panics with the violation's text if not.
    #[track_caller]
    pub fn assert(&self, rule: Rule) {
        if let Err(v) = rule.check(self) {
            panic!("{v}");
        }
    }

    /// Asserts that the log keeps every rule of `rules`.
    #[track_caller]
    pub fn assert_all(&self, rules: &[Rule]) {
        for rule in rules {
            self.assert(*rule);
        }
    }
}

/// Walks the log with the output levels before each entry; the first entry `f` objects to.
fn walk(
    log: &EventLog,
    mut f: impl FnMut(Instant, &OutputState, &Ev) -> Option<String>,
) -> Option<(usize, String)> {
    let mut out = OutputState::SAFE;
    for (k, (t, e)) in log.iter().enumerate() {
        if let Some(what) = f(*t, &out, e) {
            return Some((k, what));
        }
        if let Ev::Set(line, high) = *e {
            set(&mut out, line, high);
        }
    }
    None
}

fn set(out: &mut OutputState, line: Line, high: bool) {
    match line {
        Line::Solenoid => out.solenoid = high,
        Line::Load => out.load = high,
        Line::ChangeOver => out.change_over = high,
        Line::Probe => out.probe = high,
        Line::ContactStatus => {}
    }
}

/// The level of a relay line in `out` (`None`: not a relay).
fn relay(out: &OutputState, line: Line) -> Option<bool> {
    match line {
        Line::ChangeOver => Some(out.change_over),
        Line::Probe => Some(out.probe),
        _ => None,
    }
}

fn relay_under_load(log: &EventLog) -> Option<(usize, String)> {
    walk(log, |_, out, e| match *e {
        Ev::Set(line, high) if out.load && relay(out, line).is_some_and(|l| l != high) => {
            Some(format!("the {line} moved while the load was on"))
        }
        _ => None,
    })
}

fn load_before_settled(log: &EventLog, settle: Duration) -> Option<(usize, String)> {
    let mut moved: Option<(Instant, Line)> = None;
    walk(log, |t, out, e| match *e {
        Ev::Set(line, high) if relay(out, line).is_some_and(|l| l != high) => {
            moved = Some((t, line));
            None
        }
        Ev::Set(Line::Load, true) if !out.load => match moved {
            Some((at, line)) if t - at < settle => Some(format!(
                "the load relays closed {} after the {line} moved",
                t - at
            )),
            _ => None,
        },
        _ => None,
    })
}

fn solenoid_with_probe(log: &EventLog) -> Option<(usize, String)> {
    walk(log, |_, out, e| {
        let mut after = *out;
        if let Ev::Set(line, high) = *e {
            set(&mut after, line, high);
        }
        let new = after.solenoid && after.probe && !(out.solenoid && out.probe);
        new.then(|| format!("{e}: solenoid energised with the probe relay closed"))
    })
}

fn unsafe_after_fault(log: &EventLog) -> Option<(usize, String)> {
    let mut faulted = false;
    let mut stop_asked = false;
    let mut stopped = false;
    walk(log, |_, out, e| match *e {
        Ev::Poll(Some(fault)) if !out.is_safe() => Some(format!(
            "the poll reporting \"{fault}\" ended with {}",
            energised(out)
        )),
        Ev::Poll(Some(_)) => {
            (faulted, stop_asked) = (true, false);
            None
        }
        Ev::Poll(None) if stop_asked && !out.is_safe() => Some(format!(
            "the first poll after the stop request went on with {}",
            energised(out)
        )),
        Ev::Poll(None) if stop_asked => {
            // The campaign had completed and was sending its last records: it ends completed.
            (stopped, stop_asked) = (true, false);
            None
        }
        Ev::StopRequested => {
            stop_asked = true;
            None
        }
        Ev::Set(line, true) if faulted => Some(format!("the {line} was energised after the fault")),
        Ev::Set(line, true) if stopped => {
            Some(format!("the {line} was energised after the stop request"))
        }
        _ => None,
    })
}

fn energised(out: &OutputState) -> String {
    let lines = [
        (out.solenoid, Line::Solenoid),
        (out.load, Line::Load),
        (out.change_over, Line::ChangeOver),
        (out.probe, Line::Probe),
    ];
    let on: super::std::vec::Vec<String> = lines
        .iter()
        .filter(|(on, _)| *on)
        .map(|(_, l)| format!("the {l}"))
        .collect();
    format!("{} still energised", on.join(", "))
}

fn load_on_too_long(log: &EventLog, max: Duration) -> Option<(usize, String)> {
    let mut on_at = None;
    let found = walk(log, |t, out, e| match *e {
        Ev::Set(Line::Load, true) if !out.load => {
            on_at = Some(t);
            None
        }
        Ev::Set(Line::Load, false) if out.load => {
            let on = t - on_at.take().unwrap_or(t);
            (on > max).then(|| format!("the load went off after {on}"))
        }
        _ => None,
    });
    found.or_else(|| {
        let (t, _) = log.last()?;
        let on = *t - on_at?;
        (on > max).then(|| (log.len() - 1, format!("the load is still on after {on}")))
    })
}

/// The recorded makes (where their channel 2 was read out) paired in order with the operation
/// records.
fn makes_without_one_record(log: &EventLog) -> Option<(usize, String)> {
    let mut makes = super::std::vec::Vec::new();
    let mut records = super::std::vec::Vec::new();
    let (mut armed, mut released_armed, mut made, mut read) = (false, false, false, None);
    let mut seen = super::std::collections::BTreeMap::new();
    for (k, (_, e)) in log.iter().enumerate() {
        match *e {
            Ev::Set(Line::Solenoid, true) => {
                makes.extend(read.take());
                (armed, released_armed, made) = (false, false, false);
            }
            Ev::Arm => armed = true,
            Ev::Set(Line::Solenoid, false) => released_armed = armed,
            Ev::Contact(true) => made |= released_armed,
            Ev::Read(2) if made && read.is_none() => read = Some(k),
            Ev::Record(Record::Operation(o)) => {
                if let Some(first) = seen.insert(o.op, k) {
                    return Some((
                        k,
                        format!("operation {} recorded again (first at entry {first})", o.op),
                    ));
                }
                records.push((k, o.op));
            }
            _ => {}
        }
    }
    makes.extend(read);
    for (n, make) in makes.iter().enumerate() {
        match records.get(n) {
            None => {
                return Some((
                    *make,
                    format!(
                        "this make (recorded make {}) has no operation record",
                        n + 1
                    ),
                ))
            }
            Some((r, op)) if r < make => {
                return Some((
                    *r,
                    format!("operation {op} recorded before its make was read out"),
                ));
            }
            Some(_) => {}
        }
    }
    records.get(makes.len()).map(|(r, op)| {
        (
            *r,
            format!(
                "operation {op} recorded, but the log has only {} recorded makes",
                makes.len()
            ),
        )
    })
}
