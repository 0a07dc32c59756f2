//! Fault injection for simulated campaigns: what goes wrong, and at which operation.
//!
//! A campaign lists [`Injection`]s; the runner arms each one when the firmware starts operation
//! `at_op` (1-based, unrecorded operations counted):
//!
//! | fault | injected as | what the firmware sees |
//! |---|---|---|
//! | `StuckRelay { relay, at_op, position }` | the relay's contacts go to `position` (released by default: a coil or drive that failed; or energised: welded shut) and stay there ([`crate::faults::StuckRelay`]) | the pre-make supply check of the next recorded make: no supply (load relays) or the wrong supply (change-over relay); campaign stops |
//! | `Weld { at_op }` | the contacts do not part on the lift ([`hal_sim::Rig::inject_weld`]) | contact did not open, the load cell reads tension: campaign stops (weld) |
//! | `RecorderSilent { at_op }` | the DL1080 stops answering on the bus ([`crate::faults::SilenceableDevice`]) | recorder silent: campaign stops |
//! | `SolenoidFailure { at_op }` | the solenoid does not lift the arm | contact did not open, the load cell still reads the static force: campaign stops (solenoid failure) |
//! | `BusErrors { at_op, count }` | the next `count` bus transfers fail ([`crate::faults::FaultyBus`]) | each failed call is retried (budget [`station_core::timing::Timing::bus_retries`] per operation, a retry record each); past the budget: bus error, campaign stops |
//! | `OperatorStop { at_op }` | `stop()` while that operation's load is on | operator stop: outputs safe at once |
//!
//! In a campaign file (TOML, internally tagged by `kind`):
//!
//! ```
//! use station_sim::injection::{Injection, Relay, StuckPosition};
//! let f: Vec<Injection> = serde_json::from_str(
//!     r#"[{"kind": "weld", "at_op": 12}, {"kind": "stuck_relay", "relay": "change_over", "at_op": 3},
//!         {"kind": "bus_errors", "at_op": 5, "count": 2}]"#).unwrap();
//! assert_eq!(f[0], Injection::Weld { at_op: 12 });
//! assert_eq!(f[1], Injection::StuckRelay { relay: Relay::ChangeOver, at_op: 3, position: StuckPosition::Released });
//! assert_eq!(f[2].at_op(), 5);
//! ```
//!
//! # Contract
//! Each fault is applied once, as soon as operation `at_op` is the next or the running operation
//! (operations `1..at_op` have completed), so it is in place before that operation's first step: a
//! weld or solenoid failure at `at_op` makes that operation's own lift fail. The operator stop
//! strikes at the first poll of that operation with the load on, or when the operation ends without
//! it.
//! Faults are deterministic: same campaign, same outcome.

use serde::{Deserialize, Serialize};

use hal_sim::pins::Line;

/// A relay that can stick.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Relay {
    /// The load-power relays.
    Load,
    /// The supply change-over relay.
    ChangeOver,
    /// The probe relay.
    Probe,
}

impl Relay {
    /// The port line of this relay.
    pub fn line(self) -> Line {
        match self {
            Relay::Load => Line::Load,
            Relay::ChangeOver => Line::ChangeOver,
            Relay::Probe => Line::Probe,
        }
    }
}

/// Where a stuck relay's contacts stay.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StuckPosition {
    /// De-energised (the coil or its drive failed; the spring holds the contacts).
    #[default]
    Released,
    /// Energised (the contacts welded shut).
    Energised,
}

/// One injected fault.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Injection {
    /// The relay's contacts go to `position` and stay there from operation `at_op` on.
    StuckRelay {
        /// Which relay.
        relay: Relay,
        /// From this operation.
        at_op: u32,
        /// Where they stay.
        #[serde(default)]
        position: StuckPosition,
    },
    /// The contacts weld: they do not part when the arm is next lifted.
    Weld {
        /// From this operation.
        at_op: u32,
    },
    /// The transient recorder stops answering.
    RecorderSilent {
        /// From this operation.
        at_op: u32,
    },
    /// The solenoid stops lifting the arm.
    SolenoidFailure {
        /// From this operation.
        at_op: u32,
    },
    /// The next `count` GP-IB transfers fail with a bus error.
    BusErrors {
        /// From this operation.
        at_op: u32,
        /// How many transfers fail.
        count: u32,
    },
    /// The operator presses stop during operation `at_op`.
    OperatorStop {
        /// During this operation.
        at_op: u32,
    },
}

impl Injection {
    /// What the fault does at a poll during operation `op` (`load_on`: the load relays are
    /// closed), if it strikes there: from its operation on (never at operation 0); an operator
    /// stop at its own operation only once the load is on.
    fn action_at(&self, op: u32, load_on: bool) -> Option<Action> {
        if op < self.at_op() || op == 0 {
            return None;
        }
        Some(match *self {
            Injection::StuckRelay {
                relay, position, ..
            } => Action::Stick(relay.line(), position == StuckPosition::Energised),
            Injection::Weld { .. } => Action::Weld,
            Injection::RecorderSilent { .. } => Action::SilenceRecorder,
            Injection::SolenoidFailure { .. } => Action::FailSolenoid,
            Injection::BusErrors { count, .. } => Action::BusErrors(count),
            Injection::OperatorStop { at_op } => {
                if op == at_op && !load_on {
                    return None;
                }
                Action::Stop
            }
        })
    }

    /// The operation at which the fault strikes.
    pub fn at_op(&self) -> u32 {
        match *self {
            Injection::StuckRelay { at_op, .. }
            | Injection::Weld { at_op }
            | Injection::RecorderSilent { at_op }
            | Injection::SolenoidFailure { at_op }
            | Injection::BusErrors { at_op, .. }
            | Injection::OperatorStop { at_op } => at_op,
        }
    }

    /// A short snake-case name.
    pub fn name(&self) -> &'static str {
        match self {
            Injection::StuckRelay { .. } => "stuck_relay",
            Injection::Weld { .. } => "weld",
            Injection::RecorderSilent { .. } => "recorder_silent",
            Injection::SolenoidFailure { .. } => "solenoid_failure",
            Injection::BusErrors { .. } => "bus_errors",
            Injection::OperatorStop { .. } => "operator_stop",
        }
    }
}

/// The faults of a campaign and which have struck.
#[derive(Clone, Debug, Default)]
pub struct InjectionPlan {
    faults: Vec<(Injection, bool)>,
    /// The lowest `at_op` of the faults not yet struck (`u32::MAX` when all have): before that
    /// operation [`InjectionPlan::due`] has nothing to look at.
    next_at: u32,
}

/// What a fault does when it strikes (the runner carries it out).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Stick a line at a level (`true`: energised).
    Stick(Line, bool),
    /// Weld the contacts.
    Weld,
    /// Silence the recorder.
    SilenceRecorder,
    /// Fail the solenoid.
    FailSolenoid,
    /// Fail the next bus transfers.
    BusErrors(u32),
    /// Press stop.
    Stop,
}

impl InjectionPlan {
    /// The plan of `faults`.
    pub fn new(faults: &[Injection]) -> Self {
        let mut plan = InjectionPlan {
            faults: faults.iter().map(|f| (*f, false)).collect(),
            next_at: 0,
        };
        plan.refresh_next_at();
        plan
    }

    fn refresh_next_at(&mut self) {
        self.next_at = self
            .faults
            .iter()
            .filter(|(_, done)| !*done)
            .map(|(f, _)| f.at_op())
            .min()
            .unwrap_or(u32::MAX);
    }

    /// Whether some fault can strike during operation `op` (a cheap test: false means
    /// [`InjectionPlan::due`] would return nothing).
    pub fn may_strike(&self, op: u32) -> bool {
        op != 0 && op >= self.next_at
    }

    /// The actions due at a poll during operation `op` (`load_on`: the load relays are closed,
    /// `op_over`: the firmware has moved past `op`'s make); each fault strikes once.
    pub fn due(&mut self, op: u32, load_on: bool) -> Vec<Action> {
        let mut out = Vec::new();
        // Nothing can strike before the earliest unstruck fault's operation.
        if !self.may_strike(op) {
            return out;
        }
        for (f, done) in self.faults.iter_mut() {
            if *done {
                continue;
            }
            let Some(action) = f.action_at(op, load_on) else {
                continue;
            };
            *done = true;
            out.push(action);
        }
        if !out.is_empty() {
            self.refresh_next_at();
        }
        out
    }

    /// Which faults have struck, in the campaign's order (for a checkpoint).
    pub fn struck(&self) -> Vec<bool> {
        self.faults.iter().map(|(_, d)| *d).collect()
    }

    /// Marks the faults that have struck (a [`InjectionPlan::struck`] of the same plan); refuses a
    /// list of another length.
    pub fn restore_struck(&mut self, struck: &[bool]) -> Result<(), &'static str> {
        if struck.len() != self.faults.len() {
            return Err("fault plan length");
        }
        for ((_, d), s) in self.faults.iter_mut().zip(struck) {
            *d = *s;
        }
        self.refresh_next_at();
        Ok(())
    }

    /// True when every fault has struck.
    pub fn all_struck(&self) -> bool {
        self.faults.iter().all(|(_, d)| *d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// [`InjectionPlan::due`] as it was before the early-out: a scan of every fault each poll.
    fn due_by_scan(faults: &mut [(Injection, bool)], op: u32, load_on: bool) -> Vec<Action> {
        let mut out = Vec::new();
        for (f, done) in faults.iter_mut() {
            if *done {
                continue;
            }
            let Some(action) = f.action_at(op, load_on) else {
                continue;
            };
            *done = true;
            out.push(action);
        }
        out
    }

    fn injection() -> impl Strategy<Value = Injection> {
        (0u8..6, 0u32..12, 0u32..4).prop_map(|(kind, at_op, n)| match kind {
            0 => Injection::StuckRelay {
                relay: [Relay::Load, Relay::ChangeOver, Relay::Probe][n as usize % 3],
                at_op,
                position: if n % 2 == 0 {
                    StuckPosition::Released
                } else {
                    StuckPosition::Energised
                },
            },
            1 => Injection::Weld { at_op },
            2 => Injection::RecorderSilent { at_op },
            3 => Injection::SolenoidFailure { at_op },
            4 => Injection::BusErrors { at_op, count: n },
            _ => Injection::OperatorStop { at_op },
        })
    }

    proptest! {
        /// The plan with its cached earliest operation strikes what the full scan strikes, at the
        /// same polls, and says so through `may_strike`; also after a restore.
        #[test]
        fn due_matches_the_full_scan(
            faults in proptest::collection::vec(injection(), 0..6),
            polls in proptest::collection::vec((0u32..3, any::<bool>()), 1..60),
            restore_at in 0usize..60,
        ) {
            let mut plan = InjectionPlan::new(&faults);
            let mut reference: Vec<(Injection, bool)> = faults.iter().map(|f| (*f, false)).collect();
            let mut op = 0;
            for (i, (step, load_on)) in polls.into_iter().enumerate() {
                op += step;
                if i == restore_at {
                    let struck = plan.struck();
                    plan = InjectionPlan::new(&faults);
                    plan.restore_struck(&struck).unwrap();
                }
                let want = due_by_scan(&mut reference, op, load_on);
                if !plan.may_strike(op) {
                    prop_assert!(want.is_empty());
                }
                prop_assert_eq!(plan.due(op, load_on), want);
                let struck: Vec<bool> = reference.iter().map(|(_, d)| *d).collect();
                prop_assert_eq!(plan.struck(), struck);
            }
        }
    }
}
