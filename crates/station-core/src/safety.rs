//! Output interlocks: the four output lines of the rig behind one guard.
//!
//! [`Outputs`] owns the solenoid, load-relay, supply change-over relay and probe relay pins
//! (embedded-hal `OutputPin`s, high = energised) and is the only way the firmware moves them. The
//! interlocks of the station are enforced here, in code:
//!
//! - **No relay changes over while the load is on.** [`Outputs::select`] refuses to move the
//!   change-over or the probe relay while the load relays are energised
//!   ([`SafetyError::RelayUnderLoad`]); nothing is written in that case.
//! - **Load on-time is bounded.** [`Outputs::load_on`] takes the longest time the load may stay on
//!   (at most [`MAX_LOAD_ON_TOTAL`]) and records the deadline; [`Outputs::check`] switches the load off
//!   and reports [`SafetyError::LoadOnTimeExceeded`] once the deadline has passed. The experiments call
//!   `check` first thing in every poll and include [`Outputs::load_deadline`] in their `poll_at`.
//! - **Safe state, load off first.** [`Outputs::safe_state`] writes every line low — load relays first,
//!   then probe, change-over and solenoid — whatever the cached state says, and keeps going when one
//!   line fails so the others still reach the safe state; only when the load cannot be switched off
//!   (after one retry) are the change-over and probe relays left alone (no relay moves under load).
//!
//! Apart from `safe_state`, a line is only written when its level changes, so the pin traffic is exactly
//! the sequence of changes (what the sequencing tests check).
//!
//! ```
//! use embedded_hal_mock::eh1::digital::{Mock, State, Transaction as T};
//! use station_core::safety::{CircuitSelection, Outputs, SafetyError};
//! use station_core::time::{Duration, Instant};
//!
//! let low = || T::set(State::Low);
//! let mut solenoid = Mock::new(&[low()]);
//! let mut load = Mock::new(&[low(), T::set(State::High), low()]);
//! let mut change_over = Mock::new(&[low(), T::set(State::High)]);
//! let mut probe = Mock::new(&[low()]);
//! let mut out = Outputs::new(solenoid.clone(), load.clone(), change_over.clone(), probe.clone())?;
//! out.select(CircuitSelection::Load)?;
//! out.load_on(Instant::ZERO, Duration::from_millis(500))?;
//! // The change-over relay cannot move while the load is on:
//! assert_eq!(out.select(CircuitSelection::Signal), Err(SafetyError::RelayUnderLoad));
//! // Past the bound, `check` switches the load off itself:
//! assert_eq!(out.check(Instant::from_millis(600)), Err(SafetyError::LoadOnTimeExceeded));
//! assert!(!out.state().load);
//! for m in [&mut solenoid, &mut load, &mut change_over, &mut probe] { m.done(); }
//! # Ok::<(), SafetyError>(())
//! ```
//!
//! # Contract
//! - After [`Outputs::new`] returns `Ok`, all four lines are low and [`Outputs::state`] says so.
//! - `state()` is what was last written successfully; after a pin error the line's level is unknown and
//!   the caller must go to the safe state (the experiments stop the campaign).
//! - No method blocks or panics.

use crate::time::{Duration, Instant};
use core::fmt;
use embedded_hal::digital::OutputPin;

/// The hard upper bound of any single load on-time the guard accepts (make operation or resistance
/// pulse, including the fall of the arm before the impact): the longest planned on-time
/// ([`crate::config::MAX_LOAD_ON`], 2 s) plus 1 s for the fall and [`crate::timing::Timing::load_margin`].
pub const MAX_LOAD_ON_TOTAL: Duration =
    Duration::from_millis(crate::config::MAX_LOAD_ON.as_millis() + 1_000);

/// One of the digital lines of the rig.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Line {
    /// The solenoid that lifts the arm.
    Solenoid,
    /// The two load-power relays in parallel.
    Load,
    /// The supply change-over relay (low = signal supply, high = load supply).
    ChangeOver,
    /// The probe relay (high = four-wire contact-voltage probe, resistance circuit).
    Probe,
    /// The contact-status input (high = contact closed).
    ContactStatus,
}

impl fmt::Display for Line {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Line::Solenoid => "solenoid",
            Line::Load => "load relays",
            Line::ChangeOver => "change-over relay",
            Line::Probe => "probe relay",
            Line::ContactStatus => "contact-status input",
        })
    }
}

/// Which circuit the relays select (see the circuit table in `docs/architecture.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CircuitSelection {
    /// Signal ("mechanical") supply: change-over low, probe low.
    Signal,
    /// Load ("electrical") supply: change-over high, probe low.
    Load,
    /// Resistance circuit: probe high (and change-over high, as the original's port value 13).
    Resistance,
}

impl CircuitSelection {
    /// The (change-over, probe) levels of this circuit.
    pub const fn relays(self) -> (bool, bool) {
        match self {
            CircuitSelection::Signal => (false, false),
            CircuitSelection::Load => (true, false),
            CircuitSelection::Resistance => (true, true),
        }
    }
}

impl fmt::Display for CircuitSelection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            CircuitSelection::Signal => "signal",
            CircuitSelection::Load => "load",
            CircuitSelection::Resistance => "resistance",
        })
    }
}

/// What [`Outputs`] keeps besides its pins ([`Outputs::saved`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SavedOutputs {
    /// The line levels.
    pub state: OutputState,
    /// When the load must be off at the latest.
    pub load_deadline: Option<Instant>,
    /// Refused relay changes.
    pub refused: u32,
}

/// The last written level of each output line.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
pub struct OutputState {
    /// Solenoid energised (arm lifted).
    pub solenoid: bool,
    /// Load relays energised.
    pub load: bool,
    /// Change-over relay energised (load supply).
    pub change_over: bool,
    /// Probe relay energised.
    pub probe: bool,
}

impl OutputState {
    /// All lines low: the safe state.
    pub const SAFE: OutputState = OutputState {
        solenoid: false,
        load: false,
        change_over: false,
        probe: false,
    };

    /// True when every line is low.
    pub const fn is_safe(&self) -> bool {
        !self.solenoid && !self.load && !self.change_over && !self.probe
    }
}

/// What the guard refused or what failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SafetyError {
    /// A pin reported an error (its level is now unknown).
    Pin(Line),
    /// A relay change was asked for while the load is on; nothing was written.
    RelayUnderLoad,
    /// The load stayed on past its bound; the guard has switched it off.
    LoadOnTimeExceeded,
    /// `load_on` was asked for a bound above [`MAX_LOAD_ON_TOTAL`]; the load stays off.
    LoadBoundTooLong,
}

impl fmt::Display for SafetyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SafetyError::Pin(line) => write!(f, "the {line} line reported an error"),
            SafetyError::RelayUnderLoad => {
                f.write_str("refused to change a relay over while the load is on")
            }
            SafetyError::LoadOnTimeExceeded => {
                f.write_str("load stayed on past its bound and was switched off")
            }
            SafetyError::LoadBoundTooLong => {
                f.write_str("requested load on-time exceeds the hard bound")
            }
        }
    }
}

impl core::error::Error for SafetyError {}

/// The four output lines behind the interlocks.
#[derive(Debug)]
pub struct Outputs<S, L, C, P> {
    solenoid: S,
    load: L,
    change_over: C,
    probe: P,
    state: OutputState,
    load_deadline: Option<Instant>,
    refused: u32,
}

fn set<O: OutputPin>(pin: &mut O, high: bool, line: Line) -> Result<(), SafetyError> {
    let r = if high { pin.set_high() } else { pin.set_low() };
    r.map_err(|_| SafetyError::Pin(line))
}

impl<S: OutputPin, L: OutputPin, C: OutputPin, P: OutputPin> Outputs<S, L, C, P> {
    /// Takes the four pins and drives them all low (load first).
    pub fn new(solenoid: S, load: L, change_over: C, probe: P) -> Result<Self, SafetyError> {
        let mut out = Outputs {
            solenoid,
            load,
            change_over,
            probe,
            state: OutputState {
                solenoid: true,
                load: true,
                change_over: true,
                probe: true,
            },
            load_deadline: None,
            refused: 0,
        };
        out.safe_state()?;
        Ok(out)
    }

    /// The last written levels.
    pub fn state(&self) -> OutputState {
        self.state
    }

    /// When the load must be off at the latest (`None` while it is off).
    pub fn load_deadline(&self) -> Option<Instant> {
        if self.state.load {
            self.load_deadline
        } else {
            None
        }
    }

    /// Everything the guard keeps, for a checkpoint of a simulation ([`Outputs::restore`]).
    pub fn saved(&self) -> SavedOutputs {
        SavedOutputs {
            state: self.state,
            load_deadline: self.load_deadline,
            refused: self.refused,
        }
    }

    /// Drives every line to `saved`'s level (load last on, as a sequence would have) and takes its
    /// deadline and counter: the guard as it was when [`Outputs::saved`] was taken.
    pub fn restore(&mut self, saved: &SavedOutputs) -> Result<(), SafetyError> {
        self.safe_state()?;
        let s = saved.state;
        set(&mut self.solenoid, s.solenoid, Line::Solenoid)?;
        set(&mut self.change_over, s.change_over, Line::ChangeOver)?;
        set(&mut self.probe, s.probe, Line::Probe)?;
        set(&mut self.load, s.load, Line::Load)?;
        self.state = s;
        self.load_deadline = saved.load_deadline;
        self.refused = saved.refused;
        Ok(())
    }

    /// How many relay changes the guard has refused (an interlock that had to act; zero in a
    /// correct sequence).
    pub fn refused_changes(&self) -> u32 {
        self.refused
    }

    /// Energises (lifts the arm) or releases the solenoid.
    pub fn set_solenoid(&mut self, on: bool) -> Result<(), SafetyError> {
        if self.state.solenoid != on {
            set(&mut self.solenoid, on, Line::Solenoid)?;
            self.state.solenoid = on;
        }
        Ok(())
    }

    /// Sets the change-over and probe relays for `circuit`; refused while the load is on unless the
    /// relays already are in that position.
    pub fn select(&mut self, circuit: CircuitSelection) -> Result<(), SafetyError> {
        let (co, probe) = circuit.relays();
        if self.state.change_over == co && self.state.probe == probe {
            return Ok(());
        }
        if self.state.load {
            self.refused = self.refused.saturating_add(1);
            return Err(SafetyError::RelayUnderLoad);
        }
        // Probe off before the change-over moves, probe on after it: the probe never sees the other
        // supply's transient.
        if !probe && self.state.probe {
            set(&mut self.probe, false, Line::Probe)?;
            self.state.probe = false;
        }
        if self.state.change_over != co {
            set(&mut self.change_over, co, Line::ChangeOver)?;
            self.state.change_over = co;
        }
        if probe && !self.state.probe {
            set(&mut self.probe, true, Line::Probe)?;
            self.state.probe = true;
        }
        Ok(())
    }

    /// Switches the load on at `now`; it must be off again within `max_on`.
    pub fn load_on(&mut self, now: Instant, max_on: Duration) -> Result<(), SafetyError> {
        if max_on > MAX_LOAD_ON_TOTAL || max_on == Duration::ZERO {
            return Err(SafetyError::LoadBoundTooLong);
        }
        if !self.state.load {
            // Record the bound before the write: if the write fails half-way the deadline still holds.
            self.load_deadline = Some(now + max_on);
            set(&mut self.load, true, Line::Load)?;
            self.state.load = true;
        }
        Ok(())
    }

    /// Switches the load off.
    pub fn load_off(&mut self) -> Result<(), SafetyError> {
        if self.state.load {
            set(&mut self.load, false, Line::Load)?;
            self.state.load = false;
            self.load_deadline = None;
        }
        Ok(())
    }

    /// Enforces the load bound at `now`: past the deadline the load is switched off and
    /// `LoadOnTimeExceeded` returned.
    pub fn check(&mut self, now: Instant) -> Result<(), SafetyError> {
        match self.load_deadline() {
            Some(deadline) if now >= deadline => {
                self.load_off()?;
                Err(SafetyError::LoadOnTimeExceeded)
            }
            _ => Ok(()),
        }
    }

    /// Drives every line low, load first, writing each line whatever the cached state; a failing line
    /// does not stop the others, with one exception: when the load cannot be switched off (one retry),
    /// the change-over and probe relays are left where they are, since moving them under load is
    /// what the interlock forbids. Returns the first pin error.
    pub fn safe_state(&mut self) -> Result<(), SafetyError> {
        let mut first = Ok(());
        let mut note = |r: Result<(), SafetyError>| {
            if first.is_ok() {
                first = r;
            }
        };
        let mut r = set(&mut self.load, false, Line::Load);
        if r.is_err() {
            // A line that failed once is reported even if the retry succeeds.
            note(r);
            r = set(&mut self.load, false, Line::Load);
        }
        let load_off = r.is_ok();
        if load_off {
            self.state.load = false;
            self.load_deadline = None;
        }
        note(r);
        if load_off || !self.state.load {
            let r = set(&mut self.probe, false, Line::Probe);
            if r.is_ok() {
                self.state.probe = false;
            }
            note(r);
            let r = set(&mut self.change_over, false, Line::ChangeOver);
            if r.is_ok() {
                self.state.change_over = false;
            }
            note(r);
        }
        let r = set(&mut self.solenoid, false, Line::Solenoid);
        if r.is_ok() {
            self.state.solenoid = false;
        }
        note(r);
        first
    }

    /// Gives the pins back (after driving them safe, best effort).
    pub fn release(mut self) -> (S, L, C, P) {
        let _ = self.safe_state();
        (self.solenoid, self.load, self.change_over, self.probe)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use embedded_hal_mock::eh1::digital::{Mock, State, Transaction as T};
    use embedded_hal_mock::eh1::MockError;

    fn lo() -> T {
        T::set(State::Low)
    }
    fn hi() -> T {
        T::set(State::High)
    }

    #[test]
    fn relays_refused_under_load_and_nothing_written() {
        let mut s = Mock::new(&[lo()]);
        let mut l = Mock::new(&[lo(), hi(), lo()]);
        let mut c = Mock::new(&[lo()]);
        let mut p = Mock::new(&[lo()]);
        let mut out = Outputs::new(s.clone(), l.clone(), c.clone(), p.clone()).unwrap();
        out.load_on(Instant::ZERO, Duration::from_millis(100))
            .unwrap();
        assert_eq!(
            out.select(CircuitSelection::Load),
            Err(SafetyError::RelayUnderLoad)
        );
        assert_eq!(
            out.select(CircuitSelection::Resistance),
            Err(SafetyError::RelayUnderLoad)
        );
        // Same circuit: no change, allowed.
        out.select(CircuitSelection::Signal).unwrap();
        assert_eq!(out.refused_changes(), 2);
        out.load_off().unwrap();
        for m in [&mut s, &mut l, &mut c, &mut p] {
            m.done();
        }
    }

    #[test]
    fn resistance_circuit_moves_probe_after_change_over_and_back_before() {
        let mut s = Mock::new(&[lo()]);
        let mut l = Mock::new(&[lo()]);
        let mut c = Mock::new(&[lo(), hi(), lo()]);
        let mut p = Mock::new(&[lo(), hi(), lo()]);
        let mut out = Outputs::new(s.clone(), l.clone(), c.clone(), p.clone()).unwrap();
        out.select(CircuitSelection::Resistance).unwrap();
        assert_eq!(
            out.state(),
            OutputState {
                solenoid: false,
                load: false,
                change_over: true,
                probe: true
            }
        );
        out.select(CircuitSelection::Signal).unwrap();
        assert!(out.state().is_safe());
        for m in [&mut s, &mut l, &mut c, &mut p] {
            m.done();
        }
    }

    #[test]
    fn load_bound_enforced() {
        let mut s = Mock::new(&[lo()]);
        let mut l = Mock::new(&[lo(), hi(), lo()]);
        let mut c = Mock::new(&[lo()]);
        let mut p = Mock::new(&[lo()]);
        let mut out = Outputs::new(s.clone(), l.clone(), c.clone(), p.clone()).unwrap();
        assert_eq!(
            out.load_on(Instant::ZERO, MAX_LOAD_ON_TOTAL + Duration::from_nanos(1)),
            Err(SafetyError::LoadBoundTooLong)
        );
        out.load_on(Instant::from_millis(10), Duration::from_millis(100))
            .unwrap();
        assert_eq!(out.load_deadline(), Some(Instant::from_millis(110)));
        assert_eq!(out.check(Instant::from_millis(109)), Ok(()));
        assert_eq!(
            out.check(Instant::from_millis(110)),
            Err(SafetyError::LoadOnTimeExceeded)
        );
        assert_eq!(out.load_deadline(), None);
        assert_eq!(out.check(Instant::from_millis(200)), Ok(()));
        for m in [&mut s, &mut l, &mut c, &mut p] {
            m.done();
        }
    }

    #[test]
    fn safe_state_writes_all_lines_even_when_one_fails() {
        let err = MockError::Io(std::io::ErrorKind::NotConnected);
        let mut s = Mock::new(&[lo(), hi(), lo()]);
        // The load write fails once; the retry switches it off, then the rest follow.
        let mut l = Mock::new(&[lo(), hi(), lo().with_error(err), lo()]);
        let mut c = Mock::new(&[
            lo(),
            hi(),
            lo().with_error(MockError::Io(std::io::ErrorKind::NotConnected)),
        ]);
        let mut p = Mock::new(&[lo(), lo()]);
        let mut out = Outputs::new(s.clone(), l.clone(), c.clone(), p.clone()).unwrap();
        out.select(CircuitSelection::Load).unwrap();
        out.set_solenoid(true).unwrap();
        out.load_on(Instant::ZERO, Duration::from_millis(100))
            .unwrap();
        assert_eq!(out.safe_state(), Err(SafetyError::Pin(Line::Load)));
        let st = out.state();
        assert!(
            !st.load && !st.solenoid && !st.probe && st.change_over,
            "{st:?}"
        );
        for m in [&mut s, &mut l, &mut c, &mut p] {
            m.done();
        }
    }

    #[test]
    fn relays_stay_put_when_the_load_cannot_be_switched_off() {
        let e = || MockError::Io(std::io::ErrorKind::NotConnected);
        let mut s = Mock::new(&[lo(), hi(), lo()]);
        let mut l = Mock::new(&[lo(), hi(), lo().with_error(e()), lo().with_error(e())]);
        let mut c = Mock::new(&[lo(), hi()]);
        let mut p = Mock::new(&[lo()]);
        let mut out = Outputs::new(s.clone(), l.clone(), c.clone(), p.clone()).unwrap();
        out.select(CircuitSelection::Load).unwrap();
        out.set_solenoid(true).unwrap();
        out.load_on(Instant::ZERO, Duration::from_millis(100))
            .unwrap();
        assert_eq!(out.safe_state(), Err(SafetyError::Pin(Line::Load)));
        // No change-over or probe write was attempted; the solenoid was released.
        let st = out.state();
        assert!(st.load && st.change_over && !st.solenoid, "{st:?}");
        for m in [&mut s, &mut l, &mut c, &mut p] {
            m.done();
        }
    }
}
