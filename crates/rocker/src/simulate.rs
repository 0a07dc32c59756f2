//! One run of the snap phase: from the start state to main-contact impact or a failure, with events
//! located on the dense output.
//!
//! ```
//! use rocker::{run, Drive, NoTrace, Outcome, Settings, Start, Switch};
//! let sw = Switch::standard();
//! let drive = Drive::hand(30.0);
//! let r = run(&sw, &drive, Start::Rest, &Settings::default(), &mut NoTrace).unwrap();
//! assert_eq!(r.outcome, Outcome::Impact);
//! let t = r.time_to_make_s().unwrap();
//! assert!(t > 1e-3 && t < 5e-3);
//! // Eq 4.19
//! let ke = 0.5 * sw.blade_inertia_kg_m2 * r.end.beta_dot_rad_s.powi(2);
//! assert!((r.ke_impact_j().unwrap() - ke).abs() < 1e-15);
//! ```
//!
//! # Contract
//! - [`run`] validates the switch and the drive ([`RunError`] otherwise) and then always returns a
//!   [`RunResult`] whose [`Outcome`] says how the run ended; it never panics and never allocates.
//! - The observer sees the start state, a state every `Settings::output_dt_s` (every accepted step when
//!   that is 0) and the end state, in time order.
//! - Events are checked in this order when two fall in the same step: whichever comes first in time wins.

use crate::dopri::{Dopri5, Tolerance};
use crate::dynamics::{Actuator, Eval, EvalError, Model};
use crate::geometry::{self, GeometryError};
use crate::params::{ParamError, Switch};
use core::fmt;

/// How the actuator is driven, and how fast it is moving at `alpha = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// Actuator angular velocity at the start, rad/s (the hand speed).
    pub alpha_dot_rad_s: f64,
    /// Hand (raised inertia), free (real inertia) or prescribed speed.
    pub actuator: Actuator,
}

impl Drive {
    /// The thesis' hand drive (inertias times 1e5) at a given hand speed.
    pub const fn hand(alpha_dot_rad_s: f64) -> Self {
        Drive {
            alpha_dot_rad_s,
            actuator: Actuator::THESIS_HAND,
        }
    }

    /// The free actuator with its real inertia, launched at a given speed.
    pub const fn free(alpha_dot_rad_s: f64) -> Self {
        Drive {
            alpha_dot_rad_s,
            actuator: Actuator::Free,
        }
    }
}

/// Where a run starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// The listing's "condition 1": `alpha = 0`, `beta = beta_0`, `beta_dot = 0`, the spring extension and
    /// its rate from the constraint, `alpha_dot` from the drive.
    Rest,
    /// Any state on the constraint: `alpha_dot` from the drive, `x` and `x_dot` from the geometry.
    At {
        /// Actuator angle, rad.
        alpha_rad: f64,
        /// Blade angle, rad.
        beta_rad: f64,
        /// Blade angular velocity, rad/s.
        beta_dot_rad_s: f64,
    },
}

/// Solver settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Relative tolerance of the Runge-Kutta pair.
    pub rtol: f64,
    /// Give up (outcome [`Outcome::Timeout`]) after this simulated time, s.
    pub t_max_s: f64,
    /// Trajectory output interval, s (0: every accepted step).
    pub output_dt_s: f64,
    /// Give up (outcome [`Outcome::SolverFailure`]) after this many steps.
    pub max_steps: u32,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            rtol: 1e-8,
            t_max_s: 20e-3,
            output_dt_s: 0.0,
            max_steps: 20_000,
        }
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Outcome {
    /// The blade reached `B_MAX`: main-contact impact (the make).
    Impact,
    /// `s` fell to zero: the blade turned faster than the plunger could follow and the contact point came
    /// back to the pivot line (the listing's "DIF has gone negative").
    PlungerOvertaken,
    /// The plunger-blade normal force fell to zero: the plunger lifted off the blade.
    PlungerLifted,
    /// The actuator's angular velocity reached zero: it stopped and would run back (fig 4.16, real inertia).
    ActuatorReversed,
    /// No event within `Settings::t_max_s`.
    Timeout,
    /// The integrator could not continue (step-size underflow, step limit or non-finite state).
    SolverFailure,
}

impl Outcome {
    /// All outcomes.
    pub const ALL: [Outcome; 6] = [
        Outcome::Impact,
        Outcome::PlungerOvertaken,
        Outcome::PlungerLifted,
        Outcome::ActuatorReversed,
        Outcome::Timeout,
        Outcome::SolverFailure,
    ];

    /// Stable snake_case name, used in result files.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Impact => "impact",
            Outcome::PlungerOvertaken => "plunger_overtaken",
            Outcome::PlungerLifted => "plunger_lifted",
            Outcome::ActuatorReversed => "actuator_reversed",
            Outcome::Timeout => "timeout",
            Outcome::SolverFailure => "solver_failure",
        }
    }
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One trajectory point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Time from the start, s.
    pub t_s: f64,
    /// Actuator angle, rad.
    pub alpha_rad: f64,
    /// Blade angle, rad.
    pub beta_rad: f64,
    /// Spring extension, m.
    pub x_m: f64,
    /// Actuator angular velocity, rad/s.
    pub alpha_dot_rad_s: f64,
    /// Blade angular velocity, rad/s.
    pub beta_dot_rad_s: f64,
    /// Spring extension rate, m/s.
    pub x_dot_m_s: f64,
    /// Contact position along the blade, m.
    pub s_m: f64,
    /// Plunger-blade normal force, N.
    pub contact_force_n: f64,
    /// Spring force, N.
    pub spring_force_n: f64,
    /// Blade kinetic energy `IB beta_dot^2 / 2` (Eq 4.19), J.
    pub ke_j: f64,
}

/// Receives the trajectory.
pub trait Observer {
    /// Called for every output point, in time order.
    fn sample(&mut self, s: &Sample);
}

impl<F: FnMut(&Sample)> Observer for F {
    fn sample(&mut self, s: &Sample) {
        self(s)
    }
}

/// Discards the trajectory.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoTrace;

impl Observer for NoTrace {
    fn sample(&mut self, _s: &Sample) {}
}

/// Writes the trajectory into a caller-provided buffer; points past its end are counted, not stored.
#[derive(Debug)]
pub struct SliceTrace<'a> {
    buf: &'a mut [Sample],
    len: usize,
    dropped: usize,
}

impl<'a> SliceTrace<'a> {
    /// An empty trace over `buf`.
    pub fn new(buf: &'a mut [Sample]) -> Self {
        SliceTrace {
            buf,
            len: 0,
            dropped: 0,
        }
    }

    /// The stored points.
    pub fn samples(&self) -> &[Sample] {
        &self.buf[..self.len]
    }

    /// How many points did not fit.
    pub fn dropped(&self) -> usize {
        self.dropped
    }
}

impl Observer for SliceTrace<'_> {
    fn sample(&mut self, s: &Sample) {
        match self.buf.get_mut(self.len) {
            Some(slot) => {
                *slot = *s;
                self.len += 1;
            }
            None => self.dropped += 1,
        }
    }
}

#[cfg(feature = "std")]
impl Observer for std::vec::Vec<Sample> {
    fn sample(&mut self, s: &Sample) {
        self.push(*s);
    }
}

/// Why a run could not start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RunError {
    /// The switch failed [`Switch::validate`].
    Params(ParamError),
    /// The drive speed is negative, too high (over 500 rad/s) or not finite, or a hand inertia factor is
    /// below 1.
    Drive,
    /// The start state is not on the constraint or not past the toggle (`s > 0`).
    Start(GeometryError),
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Params(p) => write!(f, "{p}"),
            RunError::Drive => write!(
                f,
                "alpha_dot must be in [0, 500] rad/s and a hand inertia factor at least 1"
            ),
            RunError::Start(g) => write!(f, "start state: {g}"),
        }
    }
}

impl core::error::Error for RunError {}

impl From<ParamError> for RunError {
    fn from(e: ParamError) -> Self {
        RunError::Params(e)
    }
}

/// The result of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunResult {
    /// How it ended.
    pub outcome: Outcome,
    /// The state at the end (at the located event).
    pub end: Sample,
    /// Accepted steps.
    pub steps: u32,
    /// Rejected steps.
    pub rejected: u32,
    /// Smallest plunger-blade force seen at the step ends, N.
    pub min_contact_force_n: f64,
}

impl RunResult {
    /// Time to make (`alpha = 0` to `beta = B_MAX`), taken as the BM time; `None` unless it impacted.
    pub fn time_to_make_s(&self) -> Option<f64> {
        (self.outcome == Outcome::Impact).then_some(self.end.t_s)
    }

    /// Blade angular velocity at impact, rad/s.
    pub fn beta_dot_impact_rad_s(&self) -> Option<f64> {
        (self.outcome == Outcome::Impact).then_some(self.end.beta_dot_rad_s)
    }

    /// Kinetic energy at impact `KE_i = IB beta_dot_i^2 / 2` (Eq 4.19), J.
    pub fn ke_impact_j(&self) -> Option<f64> {
        (self.outcome == Outcome::Impact).then_some(self.end.ke_j)
    }
}

/// Smallest contact position treated as "still past the toggle", m.
const S_FLOOR_M: f64 = 1.0e-7;

#[derive(Clone, Copy)]
struct Events {
    impact: f64,
    overtaken: f64,
    lifted: f64,
    reversed: f64,
}

impl Events {
    fn at(model: &Model, y: &[f64; 4]) -> Events {
        match model.eval(y) {
            Ok(e) => Events {
                impact: e.pose.beta - model.switch().bmax_rad,
                overtaken: e.pose.s - S_FLOOR_M,
                lifted: e.contact_force_n,
                reversed: y[2],
            },
            Err(_) => Events {
                impact: -1.0,
                overtaken: -1.0,
                lifted: 1.0,
                reversed: y[2],
            },
        }
    }

    /// The first event whose function changed sign (rising for impact, falling for the others).
    fn fired(&self, reversal: bool) -> Option<Outcome> {
        if self.impact >= 0.0 {
            Some(Outcome::Impact)
        } else if self.overtaken <= 0.0 {
            Some(Outcome::PlungerOvertaken)
        } else if self.lifted <= 0.0 {
            Some(Outcome::PlungerLifted)
        } else if reversal && self.reversed <= 0.0 {
            Some(Outcome::ActuatorReversed)
        } else {
            None
        }
    }
}

fn sample(model: &Model, t: f64, y: &[f64; 4], ev: Option<&Eval>) -> Sample {
    let ib = model.switch().blade_inertia_kg_m2;
    let mut out = Sample {
        t_s: t,
        alpha_rad: y[0],
        x_m: y[1],
        alpha_dot_rad_s: y[2],
        x_dot_m_s: y[3],
        spring_force_n: model.switch().spring_force_n(y[1]),
        ..Sample::default()
    };
    let local;
    let ev = match ev {
        Some(e) => Some(e),
        None => {
            local = model.eval(y).ok();
            local.as_ref()
        }
    };
    if let Some(e) = ev {
        out.beta_rad = e.pose.beta;
        out.beta_dot_rad_s = e.beta_dot;
        out.s_m = e.pose.s;
        out.contact_force_n = e.contact_force_n;
        out.ke_j = 0.5 * ib * e.beta_dot * e.beta_dot;
    } else if let Ok(p) = geometry::pose(model.switch(), y[0], y[1]) {
        out.beta_rad = p.beta;
        out.s_m = p.s;
    }
    out
}

/// The initial state `[alpha, x, alpha_dot, x_dot]`.
pub fn start_state(sw: &Switch, drive: &Drive, start: Start) -> Result<[f64; 4], GeometryError> {
    let (a, b, bd) = match start {
        Start::Rest => (0.0, sw.beta0_rad, 0.0),
        Start::At {
            alpha_rad,
            beta_rad,
            beta_dot_rad_s,
        } => (alpha_rad, beta_rad, beta_dot_rad_s),
    };
    let x = geometry::extension_at(sw, a, b)?;
    let p = geometry::pose(sw, a, x)?;
    if (p.beta - b).abs() > 1e-9 || p.s <= S_FLOOR_M {
        return Err(GeometryError::TipOffBlade);
    }
    let ad = drive.alpha_dot_rad_s;
    Ok([a, x, ad, geometry::x_dot_for(sw, a, b, ad, bd)])
}

/// Runs the snap phase once. See the module docs.
pub fn run<O: Observer + ?Sized>(
    sw: &Switch,
    drive: &Drive,
    start: Start,
    settings: &Settings,
    observer: &mut O,
) -> Result<RunResult, RunError> {
    sw.validate()?;
    check_drive(drive)?;
    let y0 = start_state(sw, drive, start).map_err(RunError::Start)?;
    let model = Model::new(sw, drive.actuator);
    let reversal = drive.actuator != Actuator::Prescribed && drive.alpha_dot_rad_s > 0.0;
    let f =
        |_t: f64, y: &[f64; 4]| -> Result<[f64; 4], EvalError> { model.eval(y).map(|e| e.deriv) };
    let mut integ = match Dopri5::new(0.0, y0, 1e-6, &f) {
        Ok(i) => i,
        Err(_) => return Err(RunError::Start(GeometryError::Degenerate)),
    };
    let tol = tolerance(sw, settings, drive.alpha_dot_rad_s);
    let first = sample(&model, 0.0, &y0, None);
    observer.sample(&first);
    let mut res = RunResult {
        outcome: Outcome::Timeout,
        end: first,
        steps: 0,
        rejected: 0,
        min_contact_force_n: first.contact_force_n,
    };
    let mut next_out = settings.output_dt_s;
    let mut last = first;
    loop {
        if let Some(outcome) = limit_reached(&integ, &res, settings) {
            res.outcome = outcome;
            break;
        }
        let h = integ.next_h().min(settings.t_max_s - integ.t()).max(1e-13);
        match integ.step(h, &tol, &f) {
            Err(_) => {
                res.outcome = underflow_outcome(&model, integ.y());
                break;
            }
            Ok(false) => {
                res.rejected += 1;
                continue;
            }
            Ok(true) => res.steps += 1,
        }
        let y1 = *integ.y();
        if !y1.iter().all(|v| v.is_finite()) {
            res.outcome = Outcome::SolverFailure;
            break;
        }
        if let Some(kind) = Events::at(&model, &y1).fired(reversal) {
            let snap = Snap {
                model: &model,
                integ: &integ,
                settings,
                reversal,
            };
            (last, res.outcome) = snap.end_at_event(kind, &mut next_out, observer);
            break;
        }
        emit_grid(&model, &integ, settings, &mut next_out, integ.t(), observer);
        if let Ok(e) = model.eval(&y1) {
            res.min_contact_force_n = res.min_contact_force_n.min(e.contact_force_n);
            last = sample(&model, integ.t(), &y1, Some(&e));
            if settings.output_dt_s <= 0.0 {
                observer.sample(&last);
            }
        }
    }
    if res.outcome == Outcome::Timeout || res.outcome == Outcome::SolverFailure {
        last = sample(&model, integ.t(), integ.y(), None);
        observer.sample(&last);
    }
    res.end = last;
    Ok(res)
}

/// Rejects a drive outside its documented range: a hand speed in `0..=500` rad/s and a hand inertia
/// factor of at least 1.
fn check_drive(drive: &Drive) -> Result<(), RunError> {
    let ad0 = drive.alpha_dot_rad_s;
    let factor_ok = match drive.actuator {
        Actuator::Hand { inertia_factor } => inertia_factor.is_finite() && inertia_factor >= 1.0,
        _ => true,
    };
    if !(ad0.is_finite() && (0.0..=500.0).contains(&ad0) && factor_ok) {
        return Err(RunError::Drive);
    }
    Ok(())
}

/// The integrator's tolerance: `rtol` of the settings, absolute tolerances scaled to each state's size.
fn tolerance(sw: &Switch, settings: &Settings, ad0: f64) -> Tolerance<4> {
    let scale_a = 0.3;
    let scale_x = sw.tip_offset_m();
    let scale_ad = ad0.max(10.0);
    Tolerance {
        rtol: settings.rtol,
        atol: [
            settings.rtol * scale_a,
            settings.rtol * scale_x,
            settings.rtol * scale_ad,
            settings.rtol * scale_x * scale_ad,
        ],
    }
}

/// The outcome when the run hits its time or step budget before any event.
fn limit_reached(integ: &Dopri5<4>, res: &RunResult, settings: &Settings) -> Option<Outcome> {
    if integ.t() >= settings.t_max_s {
        Some(Outcome::Timeout)
    } else if res.steps + res.rejected >= settings.max_steps {
        Some(Outcome::SolverFailure)
    } else {
        None
    }
}

/// The outcome of a step-size underflow: almost always the approach to `s = 0`, the plunger overtaken.
fn underflow_outcome(model: &Model, y: &[f64; 4]) -> Outcome {
    let ev = Events::at(model, y);
    if ev.overtaken < 1e-6 * model.switch().tip_offset_m() {
        Outcome::PlungerOvertaken
    } else {
        Outcome::SolverFailure
    }
}

/// The state of a run at the step in which an event fired.
struct Snap<'a> {
    model: &'a Model,
    integ: &'a Dopri5<4>,
    settings: &'a Settings,
    reversal: bool,
}

impl Snap<'_> {
    /// Locates the event inside the last step, emits the grid up to it and the event state; returns that
    /// state and the outcome.
    fn end_at_event<O: Observer + ?Sized>(
        &self,
        kind: Outcome,
        next_out: &mut f64,
        observer: &mut O,
    ) -> (Sample, Outcome) {
        let (t_ev, y_ev, kind) = locate(self.model, self.integ, self.reversal, kind);
        emit_grid(
            self.model,
            self.integ,
            self.settings,
            next_out,
            t_ev,
            observer,
        );
        let last = sample(self.model, t_ev, &y_ev, None);
        observer.sample(&last);
        (last, kind)
    }
}

/// Emits the grid points of the last step up to (excluding) `t_stop`.
fn emit_grid<O: Observer + ?Sized>(
    model: &Model,
    integ: &Dopri5<4>,
    settings: &Settings,
    next_out: &mut f64,
    t_stop: f64,
    observer: &mut O,
) {
    if settings.output_dt_s <= 0.0 {
        return;
    }
    while *next_out < t_stop {
        let y = integ.dense(*next_out);
        observer.sample(&sample(model, *next_out, &y, None));
        *next_out += settings.output_dt_s;
    }
}

/// Finds the earliest event inside the last step by bisection on the dense output.
fn locate(
    model: &Model,
    integ: &Dopri5<4>,
    reversal: bool,
    fallback: Outcome,
) -> (f64, [f64; 4], Outcome) {
    let (mut lo, mut hi) = (integ.t_prev(), integ.t());
    let mut kind = fallback;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let y = integ.dense(mid);
        match Events::at(model, &y).fired(reversal) {
            Some(k) => {
                kind = k;
                hi = mid;
            }
            None => lo = mid,
        }
        if hi - lo <= 1e-15 * hi.max(1e-9) {
            break;
        }
    }
    let y = integ.dense(hi);
    if let Some(k) = Events::at(model, &y).fired(reversal) {
        kind = k;
    }
    (hi, y, kind)
}
