//! The per-operation sequencer shared by both experiments: one make operation, or one
//! contact-resistance measurement, as a non-blocking state machine.
//!
//! A make operation runs in the order of the original controller (thesis appendix 4, the "wait for
//! trace" routine), with the checks this station adds:
//!
//! 1. read the static contact force (arm resting; optional) and check its range;
//! 2. load the recorder settings profile (recorded operations, when the profile changed);
//! 3. lift the arm (solenoid on), wait `lift_settle`, then wait for the contact to open
//!    (give up after `open_timeout`: [`Fault::ContactDidNotOpen`], a weld);
//! 4. select the supply (change-over relay; load still off), wait `relay_settle`;
//! 5. power on (load relays), wait `power_settle`;
//! 6. arm the recorder (recorded operations) and wait until its pre-trigger part has filled (a
//!    recorder takes a trigger only after that, so an earlier make would be missed);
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
//! use station_core::safety::Circuit;
//! use station_core::time::{Duration, Instant};
//! let seq = Sequencer::new(Plan::Make {
//!     circuit: Circuit::Signal,
//!     settings: None,
//!     load_on: Duration::from_millis(130),
//!     check_force: true,
//! }, Instant::ZERO);
//! assert_eq!(seq.wake_at(), Instant::ZERO);
//! ```
//!
//! # Contract
//! - [`Sequencer::poll`] never blocks, does a bounded number of steps (at most [`MAX_STEPS`] phase
//!   transitions) and returns when it must wait; polling early is harmless.
//! - On `Err(fault)` the sequencer has *not* driven the outputs safe: the caller (the experiment) does
//!   that in the same poll, load first, before anything else.
//! - The output changes go through [`crate::safety::Outputs`], so the interlocks hold whatever the
//!   sequence.

use crate::hal::{self, ErrorType, ForceSensor};
use crate::recorder::{Channel, Recorder, RecorderError, Settings, SAMPLES};
use crate::safety::{Circuit, Line, MAX_LOAD_ON_TOTAL};
use crate::station::{Board, Fault, Timing};
use crate::time::{Duration, Instant};
use embedded_hal::digital::InputPin;

/// Most phase transitions one poll makes.
pub const MAX_STEPS: usize = 16;

/// What to do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Plan {
    /// One make operation.
    Make {
        /// Signal or load circuit.
        circuit: Circuit,
        /// `Some` for a recorded operation: the recorder profile and whether it must be loaded first.
        settings: Option<(Settings, bool)>,
        /// Load on-time after the impact.
        load_on: Duration,
        /// Read and check the static force before the lift.
        check_force: bool,
    },
    /// One contact-resistance measurement (arm resting, contact closed).
    Resistance {
        /// The recorder profile and whether it must be loaded first.
        settings: (Settings, bool),
        /// The circuit to select after the pulse (the experiment's next operations' circuit).
        after: Circuit,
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

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

/// The per-operation state machine.
#[derive(Clone, Debug)]
pub struct Sequencer {
    plan: Plan,
    phase: Phase,
    wake: Instant,
    outcome: Outcome,
    /// Give-up time of the recorder operation in progress.
    rec_deadline: Option<Instant>,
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
        }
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
                        Err(nb::Error::Other(e)) => return Err(Fault::from_recorder(e.kind())),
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
                    return Err(Fault::ContactDidNotOpen);
                }
                let next = (now + t.poll_interval).min(give_up);
                self.phase = Phase::Lift {
                    check_at: next,
                    give_up,
                };
                Ok(Some(next))
            }
            Phase::Select => {
                let circuit = match self.plan {
                    Plan::Make { circuit, .. } => circuit,
                    Plan::Resistance { .. } => Circuit::Resistance,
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
                        if fill > Duration::ZERO {
                            let until = now + fill;
                            self.phase = Phase::PreFill { until };
                            return Ok(Some(until));
                        }
                        self.phase = Phase::Release;
                        Ok(None)
                    }
                }
                Err(nb::Error::WouldBlock) => {
                    if now >= give_up {
                        return Err(Fault::RecorderSilent);
                    }
                    Ok(Some(nb_wait(now, io.recorder.ready_at(), t).min(give_up)))
                }
                Err(nb::Error::Other(e)) => Err(Fault::from_recorder(e.kind())),
            },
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
                Err(nb::Error::Other(e)) => Err(Fault::from_recorder(e.kind())),
            },
            Phase::Done => Ok(None),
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
            Err(nb::Error::Other(e)) => Err(Fault::from_recorder(e.kind())),
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::safety::Outputs;
    use crate::station::Io;
    use crate::testkit::{self, Inject};
    use embedded_hal_mock::eh1::digital::{Mock, State, Transaction as T};

    type MockIo = Io<Mock, Mock, Mock, Mock, Mock, testkit::Rec, testkit::Force, testkit::Sink>;

    /// The five mocked lines of a test (solenoid, load, change-over, probe, contact status) with
    /// their expected transactions; [`Pins::done`] checks that each happened.
    struct Pins([Mock; 5]);

    impl Pins {
        fn new(solenoid: &[T], load: &[T], change_over: &[T], probe: &[T], contact: &[T]) -> Self {
            Pins([solenoid, load, change_over, probe, contact].map(Mock::new))
        }

        /// An I/O bundle over clones of the mocks (they share the expectations), with the test
        /// kit's recorder, force sensor and sink.
        fn io(&self) -> (MockIo, testkit::Shared) {
            let [s, l, c, p, k] = self.0.clone();
            let (tio, w) = testkit::io(Inject::default());
            let io = Io {
                outputs: Outputs::new(s, l, c, p).unwrap(),
                contact: k,
                recorder: tio.recorder,
                force: tio.force,
                sink: tio.sink,
            };
            (io, w)
        }

        fn done(mut self) {
            for m in &mut self.0 {
                m.done();
            }
        }
    }

    /// An unrecorded signal-circuit make without the force check.
    fn unrecorded_signal_make() -> Plan {
        Plan::Make {
            circuit: Circuit::Signal,
            settings: None,
            load_on: Duration::from_millis(50),
            check_force: false,
        }
    }

    fn drive(seq: &mut Sequencer, io: &mut MockIo, w: &testkit::Shared) -> (Outcome, usize) {
        let t = Timing::default();
        let mut bufs = [[0u8; SAMPLES]; 2];
        for polls in 0..10_000 {
            let now = seq.wake_at();
            w.borrow_mut().now = now;
            match seq.poll(now, io, &t, &mut bufs).unwrap() {
                Step::Done(o) => return (o, polls),
                Step::Wait(next) => assert!(next > now, "wake must move on"),
            }
        }
        panic!("operation did not complete");
    }

    #[test]
    fn recorded_electrical_make_pin_sequence() {
        let (lo, hi) = (T::set(State::Low), T::set(State::High));
        let pins = Pins::new(
            &[lo.clone(), hi.clone(), lo.clone()],
            &[lo.clone(), hi.clone(), lo.clone()],
            &[lo.clone(), hi.clone()],
            &[T::set(State::Low)],
            // Lift check: open. After the release: open, open, closed (the make).
            &[
                T::get(State::Low),
                T::get(State::Low),
                T::get(State::Low),
                T::get(State::High),
            ],
        );
        let (mut io, w) = pins.io();
        let plan = Plan::Make {
            circuit: Circuit::Load,
            settings: Some((testkit::elec_settings(), true)),
            load_on: Duration::from_millis(130),
            check_force: true,
        };
        let mut seq = Sequencer::new(plan, Instant::from_millis(1_000));
        let (o, _) = drive(&mut seq, &mut io, &w);
        assert!(o.captured);
        let released = o.released_at.unwrap();
        let impact = o.impact_at.unwrap();
        assert_eq!(impact - released, Duration::from_millis(3));
        assert_eq!(o.power_off_at.unwrap() - impact, Duration::from_millis(130));
        assert_eq!(o.force_mn, Some(1400));
        pins.done();
    }

    #[test]
    fn unrecorded_signal_make_touches_no_recorder_and_no_relay() {
        let (lo, hi) = (T::set(State::Low), T::set(State::High));
        let pins = Pins::new(
            &[lo.clone(), hi.clone(), lo.clone()],
            &[lo.clone(), hi.clone(), lo.clone()],
            &[T::set(State::Low)],
            &[T::set(State::Low)],
            // Still closed at the first check (the arm is slow), open at the second; make at once.
            &[T::get(State::High), T::get(State::Low), T::get(State::High)],
        );
        let (mut io, w) = pins.io();
        let mut seq = Sequencer::new(unrecorded_signal_make(), Instant::ZERO);
        let (o, _) = drive(&mut seq, &mut io, &w);
        assert!(!o.captured);
        assert_eq!(w.borrow().recorder_calls, 0);
        assert_eq!(o.force_mn, None);
        pins.done();
    }

    #[test]
    fn welded_contact_gives_up_after_open_timeout() {
        let (lo, hi) = (T::set(State::Low), T::set(State::High));
        let t = Timing::default();
        let checks =
            1 + ((t.open_timeout - t.lift_settle).as_nanos() / t.poll_interval.as_nanos()) as usize;
        let reads: std::vec::Vec<T> = (0..checks).map(|_| T::get(State::High)).collect();
        let pins = Pins::new(
            &[lo.clone(), hi.clone()],
            &[T::set(State::Low)],
            &[T::set(State::Low)],
            &[T::set(State::Low)],
            &reads,
        );
        let (mut io, _w) = pins.io();
        let mut seq = Sequencer::new(unrecorded_signal_make(), Instant::ZERO);
        let mut bufs = [[0u8; SAMPLES]; 2];
        let r = loop {
            match seq.poll(seq.wake_at(), &mut io, &t, &mut bufs) {
                Ok(Step::Wait(_)) => continue,
                other => break other,
            }
        };
        assert_eq!(r, Err(Fault::ContactDidNotOpen));
        assert_eq!(seq.wake_at(), Instant::ZERO + t.open_timeout);
        pins.done();
    }
}
