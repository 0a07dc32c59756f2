//! The per-operation sequencer shared by both experiments: one make operation, or one
//! contact-resistance measurement, as a non-blocking state machine.
//!
//! A make operation runs in the order of the original controller (thesis appendix 4, the "wait for
//! trace" routine), with the checks this station adds:
//!
//! 1. read the static contact force (arm resting; optional) and check its range;
//! 2. load the recorder settings profile (recorded operations, when the profile changed);
//! 3. lift the arm (solenoid on), wait `lift_settle`, then wait for the contact to open; after
//!    `open_timeout` read the load cell: still the static force, the arm did not move
//!    ([`Fault::SolenoidFailure`]); relieved, the arm pulls but the contacts hold
//!    ([`Fault::ContactDidNotOpen`], a weld);
//! 4. select the supply (change-over relay; load still off), wait `relay_settle`;
//! 5. power on (load relays), wait `power_settle`;
//! 6. arm the recorder (recorded operations), check the supply across the open contacts
//!    ([`check`]: [`Fault::NoSupply`], [`Fault::WrongSupply`] when a relay is stuck) and wait until
//!    the recorder's pre-trigger part has filled (a recorder takes a trigger only after that, so an
//!    earlier make would be missed);
//! 7. release the arm (solenoid off) and wait for the make on the contact-status input
//!    ([`Fault::NoMake`] after `make_timeout`);
//! 8. keep the load on for the load on-time after the impact, then power off;
//! 9. wait for the recorder's capture, read channel 1 then channel 2 (recorded operations).
//!
//! A resistance measurement (thesis appendix 4, routine 6000): load the resistance profile, select
//! the resistance circuit (probe relay) with the load off, arm, pulse the load for `resistance_pulse`,
//! power off, select the circuit the experiment continues with, read both channels.
//!
//! ```
//! use station_core::operation::{Plan, Sequencer};
//! use station_core::safety::CircuitSelection;
//! use station_core::time::{Duration, Instant};
//! let seq = Sequencer::new(Plan::Make {
//!     circuit: CircuitSelection::Signal,
//!     settings: None,
//!     load_on: Duration::from_millis(130),
//!     check_force: true,
//!     supply_check: None,
//! }, Instant::ZERO);
//! assert_eq!(seq.wake_at(), Instant::ZERO);
//! ```
//!
//! A transient GP-IB error on a recorder call ([`RecorderErrorKind::Bus`]) is retried after
//! [`Timing::retry_delay`], at most [`Timing::bus_retries`] times per operation; each retry is
//! reported ([`Sequencer::take_retry`]) and the operation goes on. Past the budget it is a fault.
//!
//! # Contract
//! - [`Sequencer::poll`] never blocks, does a bounded number of steps (at most [`MAX_STEPS`] phase
//!   transitions) and returns when it must wait; polling early is harmless.
//! - On `Err(fault)` the sequencer has *not* driven the outputs safe: the caller (the experiment) does
//!   that in the same poll, load first, before anything else.
//! - The output changes go through [`crate::safety::Outputs`], so the interlocks hold whatever the
//!   sequence.

use crate::hal::{self, ErrorType, ForceSensor};
pub mod check;

pub use check::SupplyCheck;

use crate::board::Board;
use crate::capture::{Channel, Recorder, RecorderError, RecorderErrorKind, Settings, SAMPLES};
use crate::fault::Fault;
use crate::safety::{CircuitSelection, Line, MAX_LOAD_ON_TOTAL};
use crate::time::{Duration, Instant};
use crate::timing::Timing;
use embedded_hal::digital::InputPin;

/// Most phase transitions one poll makes.
pub const MAX_STEPS: usize = 16;

/// What to do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Plan {
    /// One make operation.
    Make {
        /// Signal or load circuit.
        circuit: CircuitSelection,
        /// `Some` for a recorded operation: the recorder profile and whether it must be loaded first.
        settings: Option<(Settings, bool)>,
        /// Load on-time after the impact.
        load_on: Duration,
        /// Read and check the static force before the lift.
        check_force: bool,
        /// Check the supply across the open contacts before the release (recorded operations).
        supply_check: Option<SupplyCheck>,
    },
    /// One contact-resistance measurement (arm resting, contact closed).
    Resistance {
        /// The recorder profile and whether it must be loaded first.
        settings: (Settings, bool),
        /// The circuit to select after the pulse (the experiment's next operations' circuit).
        after: CircuitSelection,
    },
}

/// The times of a completed step sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Outcome {
    /// When the arm was released (make operations).
    pub released_at: Option<Instant>,
    /// When the contact-status input first read closed after the release.
    pub impact_at: Option<Instant>,
    /// When the load went off.
    pub power_off_at: Option<Instant>,
    /// Both channel stores were read into the buffers.
    pub captured: bool,
    /// The static force read before the lift, millinewtons.
    pub force_mn: Option<i32>,
}

/// What a poll ended with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// Waiting: poll again at this instant.
    Wait(Instant),
    /// The operation is complete.
    Done(Outcome),
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    Start,
    Force {
        give_up: Instant,
    },
    LoadSettings,
    Lift {
        check_at: Instant,
        give_up: Instant,
    },
    /// The contact did not open: does the load cell still read the static force?
    LiftDiagnose {
        give_up: Instant,
    },
    Select,
    RelaySettle {
        until: Instant,
    },
    PowerSettle {
        until: Instant,
    },
    Arm {
        give_up: Instant,
    },
    SupplyCheck {
        reading: u8,
        next: Instant,
        peak_v: f32,
        off_scale: bool,
        fill_end: Instant,
    },
    PreFill {
        until: Instant,
    },
    Release,
    WaitMake {
        give_up: Instant,
    },
    LoadOn {
        off_at: Instant,
    },
    PowerOff,
    AfterSelect,
    WaitCapture {
        give_up: Instant,
        next_query: Instant,
    },
    Read(Channel),
    Done,
}

/// A wait in which polls change nothing but the next wake ([`Sequencer::idle`],
/// [`crate::campaign::Campaign::idle`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Idle {
    /// Nothing is read before this instant: a poll before it changes nothing, whatever the inputs.
    Until(Instant),
    /// Only the contact-status input is read until this instant: a poll before it, with that
    /// input reading as at the last poll, changes nothing but the next wake.
    ContactUntil(Instant),
}

impl Idle {
    /// The same wait, ending no later than `t`.
    pub fn min(self, t: Instant) -> Idle {
        match self {
            Idle::Until(u) => Idle::Until(u.min(t)),
            Idle::ContactUntil(u) => Idle::ContactUntil(u.min(t)),
        }
    }
}

/// The per-operation state machine.
#[derive(Clone, Debug)]
pub struct Sequencer {
    plan: Plan,
    phase: Phase,
    wake: Instant,
    outcome: Outcome,
    /// Give-up time of the recorder operation in progress.
    rec_deadline: Option<Instant>,
    /// Bus-error retries so far.
    retries: u8,
    /// A retry not yet taken by [`Sequencer::take_retry`].
    retry: Option<Retry>,
}

/// One retried recorder call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Retry {
    /// When the call failed.
    pub at: Instant,
    /// Which retry of the operation (1-based).
    pub attempt: u8,
    /// The operation's budget ([`Timing::bus_retries`]).
    pub budget: u8,
}

impl Sequencer {
    /// A recorder operation is pending: wait for the hint, or give up (recorder silent) once it has
    /// taken `recorder_timeout`.
    fn recorder_busy(
        &mut self,
        now: Instant,
        hint: Option<Instant>,
        t: &Timing,
    ) -> Result<Option<Instant>, Fault> {
        let deadline = *self.rec_deadline.get_or_insert(now + t.recorder_timeout);
        if now >= deadline {
            return Err(Fault::RecorderSilent);
        }
        Ok(Some(nb_wait(now, hint, t).min(deadline)))
    }

    /// A recorder call failed: retry a transient bus error within the budget (the phase stays, so
    /// the call is made again after `retry_delay`); anything else, or past the budget, is a fault.
    fn recorder_error(
        &mut self,
        now: Instant,
        kind: RecorderErrorKind,
        t: &Timing,
    ) -> Result<Option<Instant>, Fault> {
        if kind == RecorderErrorKind::Bus && self.retries < t.bus_retries {
            self.retries += 1;
            self.rec_deadline = None;
            self.retry = Some(Retry {
                at: now,
                attempt: self.retries,
                budget: t.bus_retries,
            });
            return Ok(Some(now + t.retry_delay));
        }
        Err(Fault::from_recorder(kind))
    }
}

fn nb_wait(now: Instant, hint: Option<Instant>, t: &Timing) -> Instant {
    match hint {
        Some(h) if h > now => h,
        _ => now + t.poll_interval,
    }
}

impl Sequencer {
    /// A sequencer that starts `plan` at `start`.
    pub fn new(plan: Plan, start: Instant) -> Self {
        Sequencer {
            plan,
            phase: Phase::Start,
            wake: start,
            outcome: Outcome::default(),
            rec_deadline: None,
            retries: 0,
            retry: None,
        }
    }

    /// The bus-error retry made since the last call, if any (at most one per poll).
    pub fn take_retry(&mut self) -> Option<Retry> {
        self.retry.take()
    }

    /// The plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// True for a recorded make operation (its plan loads a recorder profile).
    pub fn is_recorded_make(&self) -> bool {
        matches!(
            self.plan,
            Plan::Make {
                settings: Some(_),
                ..
            }
        )
    }

    /// When the sequencer next needs a poll.
    pub fn wake_at(&self) -> Instant {
        self.wake
    }

    /// What the operation waits for until its next step, where its polls change nothing: a
    /// timed wait (the lift's settling and re-checks, the recorder's pre-trigger fill, the load's
    /// on-time) or the wait for the contact to close (up to the make timeout). `None` in every
    /// other phase.
    pub fn idle(&self) -> Option<Idle> {
        match self.phase {
            Phase::Lift { check_at: at, .. }
            | Phase::PreFill { until: at }
            | Phase::LoadOn { off_at: at } => Some(Idle::Until(at)),
            Phase::WaitMake { give_up } => Some(Idle::ContactUntil(give_up)),
            _ => None,
        }
    }

    /// True once the operation has completed.
    pub fn is_done(&self) -> bool {
        self.phase == Phase::Done
    }

    fn settings(&self) -> Option<(Settings, bool)> {
        match self.plan {
            Plan::Make { settings, .. } => settings,
            Plan::Resistance { settings, .. } => Some(settings),
        }
    }

    fn is_resistance(&self) -> bool {
        matches!(self.plan, Plan::Resistance { .. })
    }

    /// Makes progress at `now`. `bufs[0]`/`bufs[1]` receive channel 1/2 of a recorded operation.
    pub fn poll<B: Board>(
        &mut self,
        now: Instant,
        io: &mut B,
        timing: &Timing,
        bufs: &mut [[u8; SAMPLES]; 2],
    ) -> Result<Step, Fault> {
        let io = io.io();
        for _ in 0..MAX_STEPS {
            match self.step(now, io, timing, bufs)? {
                Some(wait) => {
                    self.wake = wait;
                    return Ok(Step::Wait(wait));
                }
                None => {
                    if self.phase == Phase::Done {
                        self.wake = now;
                        return Ok(Step::Done(self.outcome));
                    }
                }
            }
        }
        self.wake = now;
        Ok(Step::Wait(now))
    }

    /// One phase: `Ok(Some(t))` to wait until `t`, `Ok(None)` when the phase moved on.
    ///
    /// Out of line: inlined into [`Sequencer::poll`]'s loop, the compiler computed every phase's
    /// deadlines (`now` plus each timing field, saturating) up front on every poll, whichever
    /// phase was due.
    #[inline(never)]
    fn step<B: Board>(
        &mut self,
        now: Instant,
        io: &mut B,
        t: &Timing,
        bufs: &mut [[u8; SAMPLES]; 2],
    ) -> Result<Option<Instant>, Fault> {
        let io = io.io();
        match self.phase {
            Phase::Start => {
                self.phase = match self.plan {
                    Plan::Make {
                        check_force: true, ..
                    } => Phase::Force {
                        give_up: now + t.force_timeout,
                    },
                    _ => Phase::LoadSettings,
                };
                Ok(None)
            }
            Phase::Force { give_up } => match io.force.read_force(now) {
                Ok(n) => {
                    let mn = if n.is_nan() {
                        i32::MIN
                    } else {
                        (n * 1000.0) as i32
                    };
                    self.outcome.force_mn = Some(mn);
                    if n.is_nan() || n < t.force_min_n || n > t.force_max_n {
                        return Err(Fault::ForceOutOfRange { millinewtons: mn });
                    }
                    self.phase = Phase::LoadSettings;
                    Ok(None)
                }
                Err(nb::Error::WouldBlock) => {
                    if now >= give_up {
                        return Err(Fault::ForceSensor(hal::ErrorKind::NoResponse));
                    }
                    Ok(Some((now + t.poll_interval).min(give_up)))
                }
                Err(nb::Error::Other(e)) => Err(Fault::ForceSensor(
                    <<B::F as ErrorType>::Error as hal::Error>::kind(&e),
                )),
            },
            Phase::LoadSettings => {
                if let Some((settings, true)) = self.settings() {
                    match io.recorder.load_settings(now, &settings) {
                        Ok(()) => self.rec_deadline = None,
                        Err(nb::Error::WouldBlock) => {
                            return self.recorder_busy(now, io.recorder.ready_at(), t)
                        }
                        Err(nb::Error::Other(e)) => return self.recorder_error(now, e.kind(), t),
                    }
                }
                self.phase = if self.is_resistance() {
                    Phase::Select
                } else {
                    io.outputs.set_solenoid(true)?;
                    Phase::Lift {
                        check_at: now + t.lift_settle,
                        give_up: now + t.open_timeout,
                    }
                };
                Ok(None)
            }
            Phase::Lift { check_at, give_up } => {
                if now < check_at {
                    return Ok(Some(check_at));
                }
                let closed = io
                    .contact
                    .is_high()
                    .map_err(|_| Fault::Pin(Line::ContactStatus))?;
                if !closed {
                    self.phase = Phase::Select;
                    return Ok(None);
                }
                if now >= give_up {
                    self.phase = Phase::LiftDiagnose {
                        give_up: now + t.force_timeout,
                    };
                    return Ok(None);
                }
                let next = (now + t.poll_interval).min(give_up);
                self.phase = Phase::Lift {
                    check_at: next,
                    give_up,
                };
                Ok(Some(next))
            }
            Phase::LiftDiagnose { give_up } => self.diagnose_lift(now, io, t, give_up),
            Phase::Select => {
                let circuit = match self.plan {
                    Plan::Make { circuit, .. } => circuit,
                    Plan::Resistance { .. } => CircuitSelection::Resistance,
                };
                let before = io.outputs.state();
                io.outputs.select(circuit)?;
                if io.outputs.state() != before {
                    let until = now + t.relay_settle;
                    self.phase = Phase::RelaySettle { until };
                    Ok(Some(until))
                } else {
                    self.phase = Phase::RelaySettle { until: now };
                    Ok(None)
                }
            }
            Phase::RelaySettle { until } => {
                if now < until {
                    return Ok(Some(until));
                }
                match self.plan {
                    Plan::Make { load_on, .. } => {
                        let bound = t.power_settle + t.make_timeout + load_on + t.load_margin;
                        io.outputs.load_on(now, bound.min(MAX_LOAD_ON_TOTAL))?;
                        let until = now + t.power_settle;
                        self.phase = Phase::PowerSettle { until };
                        Ok(Some(until))
                    }
                    Plan::Resistance { .. } => {
                        self.phase = Phase::Arm {
                            give_up: now + t.arm_timeout,
                        };
                        Ok(None)
                    }
                }
            }
            Phase::PowerSettle { until } => {
                if now < until {
                    return Ok(Some(until));
                }
                self.phase = if self.settings().is_some() {
                    Phase::Arm {
                        give_up: now + t.arm_timeout,
                    }
                } else {
                    Phase::Release
                };
                Ok(None)
            }
            Phase::Arm { give_up } => match io.recorder.arm(now) {
                Ok(()) => {
                    if self.is_resistance() {
                        let off_at = now + t.resistance_pulse;
                        io.outputs.load_on(
                            now,
                            (t.resistance_pulse + t.load_margin).min(MAX_LOAD_ON_TOTAL),
                        )?;
                        self.phase = Phase::LoadOn { off_at };
                        Ok(Some(off_at))
                    } else {
                        // The recorder accepts a trigger only once its pre-trigger part is full:
                        // release when it is, so the make cannot come before the recorder sees it.
                        let fill = self.settings().map_or(Duration::ZERO, |(s, _)| {
                            s.sample_period
                                .saturating_mul(s.pretrigger_samples as u64 + 1)
                        });
                        let fill_end = now + fill;
                        self.phase = if self.supply_check().is_some() {
                            Phase::SupplyCheck {
                                reading: 0,
                                next: now,
                                peak_v: 0.0,
                                off_scale: false,
                                fill_end,
                            }
                        } else {
                            Phase::PreFill { until: fill_end }
                        };
                        Ok(None)
                    }
                }
                Err(nb::Error::WouldBlock) => {
                    if now >= give_up {
                        return Err(Fault::RecorderSilent);
                    }
                    Ok(Some(nb_wait(now, io.recorder.ready_at(), t).min(give_up)))
                }
                Err(nb::Error::Other(e)) => self.recorder_error(now, e.kind(), t),
            },
            Phase::SupplyCheck { .. } => self.check_supply(now, io, t),
            Phase::PreFill { until } => {
                if now < until {
                    return Ok(Some(until));
                }
                self.phase = Phase::Release;
                Ok(None)
            }
            Phase::Release => {
                io.outputs.set_solenoid(false)?;
                self.outcome.released_at = Some(now);
                let give_up = now + t.make_timeout;
                self.phase = Phase::WaitMake { give_up };
                Ok(Some((now + t.poll_interval).min(give_up)))
            }
            Phase::WaitMake { give_up } => {
                let closed = io
                    .contact
                    .is_high()
                    .map_err(|_| Fault::Pin(Line::ContactStatus))?;
                if closed {
                    self.outcome.impact_at = Some(now);
                    let load_on = match self.plan {
                        Plan::Make { load_on, .. } => load_on,
                        Plan::Resistance { .. } => Duration::ZERO,
                    };
                    let off_at = now + load_on;
                    self.phase = Phase::LoadOn { off_at };
                    return Ok(Some(off_at));
                }
                if now >= give_up {
                    return Err(Fault::NoMake);
                }
                Ok(Some((now + t.poll_interval).min(give_up)))
            }
            Phase::LoadOn { off_at } => {
                if now < off_at {
                    return Ok(Some(off_at));
                }
                self.phase = Phase::PowerOff;
                Ok(None)
            }
            Phase::PowerOff => {
                io.outputs.load_off()?;
                self.outcome.power_off_at = Some(now);
                self.phase = Phase::AfterSelect;
                Ok(None)
            }
            Phase::AfterSelect => {
                if let Plan::Resistance { after, .. } = self.plan {
                    io.outputs.select(after)?;
                }
                self.phase = if self.settings().is_some() {
                    Phase::WaitCapture {
                        give_up: now + t.capture_timeout,
                        next_query: now,
                    }
                } else {
                    Phase::Done
                };
                Ok(None)
            }
            Phase::WaitCapture {
                give_up,
                next_query,
            } => {
                if now < next_query {
                    return Ok(Some(next_query));
                }
                self.wait_capture(now, io, t, give_up)
            }
            Phase::Read(ch) => match io.recorder.read_channel(now, ch, &mut bufs[ch.index()]) {
                Ok(()) => {
                    self.rec_deadline = None;
                    self.phase = match ch {
                        Channel::One => Phase::Read(Channel::Two),
                        Channel::Two => {
                            self.outcome.captured = true;
                            Phase::Done
                        }
                    };
                    Ok(None)
                }
                Err(nb::Error::WouldBlock) => self.recorder_busy(now, io.recorder.ready_at(), t),
                Err(nb::Error::Other(e)) => self.recorder_error(now, e.kind(), t),
            },
            Phase::Done => Ok(None),
        }
    }

    fn supply_check(&self) -> Option<SupplyCheck> {
        match self.plan {
            Plan::Make {
                settings: Some(_),
                supply_check,
                ..
            } => supply_check,
            _ => None,
        }
    }

    /// One reading of the pre-make supply check; the verdict after the last.
    fn check_supply<B: Board>(
        &mut self,
        now: Instant,
        io: &mut B,
        t: &Timing,
    ) -> Result<Option<Instant>, Fault> {
        let Phase::SupplyCheck {
            reading,
            next,
            peak_v,
            off_scale,
            fill_end,
        } = self.phase
        else {
            return Ok(None);
        };
        let (Some(check), Some((settings, _)), Plan::Make { circuit, .. }) =
            (self.supply_check(), self.settings(), self.plan)
        else {
            self.phase = Phase::PreFill { until: fill_end };
            return Ok(None);
        };
        if now < next {
            return Ok(Some(next));
        }
        let io = io.io();
        let code = match io.recorder.levels(now) {
            Ok(codes) => codes[0],
            Err(nb::Error::WouldBlock) => {
                return self.recorder_busy(now, io.recorder.ready_at(), t)
            }
            Err(nb::Error::Other(e)) => return self.recorder_error(now, e.kind(), t),
        };
        self.rec_deadline = None;
        let v = libm::fabsf(settings.volts(Channel::One, code)) / check.divider.max(1e-6);
        let peak_v = peak_v.max(v);
        let off_scale = off_scale || code == 0 || code == u8::MAX;
        let reading = reading + 1;
        if reading < check.readings.max(1) {
            let next = now + check.spacing;
            self.phase = Phase::SupplyCheck {
                reading,
                next,
                peak_v,
                off_scale,
                fill_end,
            };
            return Ok(Some(next));
        }
        check.judge(circuit, peak_v, off_scale)?;
        self.phase = Phase::PreFill { until: fill_end };
        Ok(None)
    }

    /// The contact did not open after the lift: the load cell tells a solenoid that did not lift
    /// the arm (it still reads the static force) from contacts that hold against the pull.
    fn diagnose_lift<B: Board>(
        &mut self,
        now: Instant,
        io: &mut B,
        t: &Timing,
        give_up: Instant,
    ) -> Result<Option<Instant>, Fault> {
        match io.io().force.read_force(now) {
            Ok(n) if n >= t.force_min_n => Err(Fault::SolenoidFailure),
            Ok(_) | Err(nb::Error::Other(_)) => Err(Fault::ContactDidNotOpen),
            Err(nb::Error::WouldBlock) if now >= give_up => Err(Fault::ContactDidNotOpen),
            Err(nb::Error::WouldBlock) => Ok(Some((now + t.poll_interval).min(give_up))),
        }
    }

    fn wait_capture<B: Board>(
        &mut self,
        now: Instant,
        io: &mut B,
        t: &Timing,
        give_up: Instant,
    ) -> Result<Option<Instant>, Fault> {
        let io = io.io();
        match io.recorder.capture_complete(now) {
            Ok(true) => {
                self.rec_deadline = None;
                self.phase = Phase::Read(Channel::One);
                Ok(None)
            }
            Ok(false) => {
                self.rec_deadline = None;
                if now >= give_up {
                    // An answering recorder that saw no resistance pulse: the measurement is done
                    // with nothing captured, and the experiment tells a contact of ohms from a
                    // pulse that never came.
                    if self.is_resistance() {
                        self.phase = Phase::Done;
                        return Ok(None);
                    }
                    return Err(Fault::RecorderNotTriggered);
                }
                let next_query = (now + t.poll_interval).min(give_up);
                self.phase = Phase::WaitCapture {
                    give_up,
                    next_query,
                };
                Ok(Some(next_query))
            }
            Err(nb::Error::WouldBlock) => self.recorder_busy(now, io.recorder.ready_at(), t),
            Err(nb::Error::Other(e)) => self.recorder_error(now, e.kind(), t),
        }
    }
}

#[cfg(test)]
mod tests;
