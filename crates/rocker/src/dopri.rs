//! Dormand-Prince 5(4): an explicit adaptive Runge-Kutta pair with a 4th-order continuous extension.
//!
//! Why this method: the snap phase is smooth and not stiff (the fastest time scale is the blade's, about
//! 0.1 ms, against a 1-4 ms run), so an explicit high-order pair takes few steps; the embedded 4th-order
//! solution gives the error estimate for free, the last stage is the first of the next step (FSAL: six
//! evaluations per step), and the free dense output lets events (impact at `B_MAX`, loss of contact,
//! actuator reversal) be located between steps to the precision of the solution instead of the step
//! size. The thesis used NAG D02BBF (Runge-Kutta-Merson, TOL 1e-4, output every 25 or 100 us); an
//! adaptive pair with dense output replaces both the method and the output grid.
//!
//! Fixed-size arrays, no heap. Coefficients: Dormand & Prince (1980); dense output: Hairer, Norsett &
//! Wanner, *Solving ODEs I*, II.6.
//!
//! ```
//! use rocker::dopri::{Dopri5, Tolerance};
//! // y' = -y from y(0) = 1 to t = 1
//! let f = |_t: f64, y: &[f64; 1]| -> Result<[f64; 1], ()> { Ok([-y[0]]) };
//! let tol = Tolerance { rtol: 1e-10, atol: [1e-12] };
//! let mut s = Dopri5::new(0.0, [1.0], 0.1, &f).unwrap();
//! while s.t() < 1.0 {
//!     let h = (1.0 - s.t()).min(s.next_h());
//!     s.step(h, &tol, &f).unwrap();
//! }
//! assert!((s.y()[0] - (-1.0f64).exp()).abs() < 1e-9);
//! ```
//!
//! # Contract
//! - [`Dopri5::step`] either accepts a step (returns `Ok(true)`, state advanced, dense output valid on
//!   the step) or rejects it (`Ok(false)`, state unchanged, smaller `next_h`); a failing right-hand side
//!   also rejects the step and shrinks `next_h` (`Err` only when the step size fell below `H_MIN`).
//! - Never panics; no allocation.

/// Smallest step tried before the integrator gives up, seconds (problem time units).
pub const H_MIN: f64 = 1.0e-13;

/// Mixed error tolerance: component `i` is scaled by `atol[i] + rtol * |y_i|`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance<const N: usize> {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance per component.
    pub atol: [f64; N],
}

/// The step size fell below [`H_MIN`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepTooSmall {
    /// Time at which the integrator stalled.
    pub t: f64,
}

impl core::fmt::Display for StepTooSmall {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "step size underflow at t = {:e}", self.t)
    }
}

impl core::error::Error for StepTooSmall {}

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Integrator state: time, solution, the derivative there (FSAL) and the dense output of the last step.
#[derive(Clone, Copy, Debug)]
pub struct Dopri5<const N: usize> {
    t: f64,
    y: [f64; N],
    k1: [f64; N],
    h: f64,
    t_prev: f64,
    h_prev: f64,
    rcont: [[f64; N]; 5],
}

fn lin<const N: usize>(y: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let mut out = *y;
    for (i, o) in out.iter_mut().enumerate() {
        let mut acc = 0.0;
        for (c, k) in terms {
            acc += c * k[i];
        }
        *o += h * acc;
    }
    out
}

impl<const N: usize> Dopri5<N> {
    /// Starts at `(t, y)` with a first trial step `h`.
    pub fn new<E, F>(t: f64, y: [f64; N], h: f64, f: &F) -> Result<Self, E>
    where
        F: Fn(f64, &[f64; N]) -> Result<[f64; N], E>,
    {
        let k1 = f(t, &y)?;
        Ok(Dopri5 {
            t,
            y,
            k1,
            h,
            t_prev: t,
            h_prev: 0.0,
            rcont: [y; 5],
        })
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current solution.
    pub fn y(&self) -> &[f64; N] {
        &self.y
    }

    /// Suggested size of the next step.
    pub fn next_h(&self) -> f64 {
        self.h
    }

    /// Start of the last accepted step.
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }

    /// Tries one step of size `h`.
    pub fn step<E, F>(&mut self, h: f64, tol: &Tolerance<N>, f: &F) -> Result<bool, StepTooSmall>
    where
        F: Fn(f64, &[f64; N]) -> Result<[f64; N], E>,
    {
        if !(h >= H_MIN) {
            return Err(StepTooSmall { t: self.t });
        }
        match self.try_step(h, tol, f) {
            Some(Some((y1, k7, err))) if err <= 1.0 => {
                self.accept(h, y1, k7);
                let fac = if err > 0.0 {
                    0.9 * libm::pow(err, -0.2)
                } else {
                    5.0
                };
                self.h = h * fac.clamp(0.2, 5.0);
                Ok(true)
            }
            Some(Some((_, _, err))) => {
                let fac = if err.is_finite() {
                    (0.9 * libm::pow(err, -0.2)).clamp(0.1, 0.9)
                } else {
                    0.25
                };
                self.h = h * fac;
                Ok(false)
            }
            _ => {
                // The right-hand side failed at a trial stage: shrink and retry.
                self.h = h * 0.25;
                Ok(false)
            }
        }
    }

    #[allow(clippy::type_complexity)]
    fn try_step<E, F>(
        &mut self,
        h: f64,
        tol: &Tolerance<N>,
        f: &F,
    ) -> Option<Option<([f64; N], [f64; N], f64)>>
    where
        F: Fn(f64, &[f64; N]) -> Result<[f64; N], E>,
    {
        let (t, y, k1) = (self.t, &self.y, &self.k1);
        let k2 = f(t + C2 * h, &lin(y, h, &[(A21, k1)])).ok()?;
        let k3 = f(t + C3 * h, &lin(y, h, &[(A31, k1), (A32, &k2)])).ok()?;
        let k4 = f(t + C4 * h, &lin(y, h, &[(A41, k1), (A42, &k2), (A43, &k3)])).ok()?;
        let y5 = lin(y, h, &[(A51, k1), (A52, &k2), (A53, &k3), (A54, &k4)]);
        let k5 = f(t + C5 * h, &y5).ok()?;
        let y6 = lin(
            y,
            h,
            &[(A61, k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
        );
        let k6 = f(t + h, &y6).ok()?;
        let y1 = lin(
            y,
            h,
            &[(A71, k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)],
        );
        let k7 = f(t + h, &y1).ok()?;
        let zero = [0.0; N];
        let errv = lin(
            &zero,
            h,
            &[
                (E1, k1),
                (E3, &k3),
                (E4, &k4),
                (E5, &k5),
                (E6, &k6),
                (E7, &k7),
            ],
        );
        let mut sum = 0.0;
        for i in 0..N {
            let sc = tol.atol[i] + tol.rtol * y[i].abs().max(y1[i].abs());
            let r = errv[i] / sc;
            sum += r * r;
        }
        let err = libm::sqrt(sum / N as f64);
        let dense = lin(
            &zero,
            h,
            &[
                (D1, k1),
                (D3, &k3),
                (D4, &k4),
                (D5, &k5),
                (D6, &k6),
                (D7, &k7),
            ],
        );
        self.rcont[4] = dense;
        Some(Some((
            y1,
            k7,
            if err.is_finite() { err } else { f64::INFINITY },
        )))
    }

    fn accept(&mut self, h: f64, y1: [f64; N], k7: [f64; N]) {
        let y0 = self.y;
        for i in 0..N {
            let dy = y1[i] - y0[i];
            let bspl = h * self.k1[i] - dy;
            self.rcont[0][i] = y0[i];
            self.rcont[1][i] = dy;
            self.rcont[2][i] = bspl;
            self.rcont[3][i] = dy - h * k7[i] - bspl;
        }
        self.t_prev = self.t;
        self.h_prev = h;
        self.t += h;
        self.y = y1;
        self.k1 = k7;
    }

    /// The dense-output solution at `t` inside the last accepted step.
    pub fn dense(&self, t: f64) -> [f64; N] {
        if self.h_prev <= 0.0 {
            return self.y;
        }
        let th = ((t - self.t_prev) / self.h_prev).clamp(0.0, 1.0);
        let th1 = 1.0 - th;
        let r = &self.rcont;
        let mut out = [0.0; N];
        for (i, o) in out.iter_mut().enumerate() {
            *o = r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harmonic_oscillator_and_dense_output() {
        let f = |_t: f64, y: &[f64; 2]| -> Result<[f64; 2], ()> { Ok([y[1], -y[0]]) };
        let tol = Tolerance {
            rtol: 1e-10,
            atol: [1e-12; 2],
        };
        let mut s = Dopri5::new(0.0, [0.0, 1.0], 0.01, &f).unwrap();
        let mut worst: f64 = 0.0;
        while s.t() < 10.0 {
            let h = (10.0 - s.t()).min(s.next_h());
            if s.step(h, &tol, &f).unwrap() {
                let tm = 0.5 * (s.t_prev() + s.t());
                worst = worst.max((s.dense(tm)[0] - tm.sin()).abs());
            }
        }
        assert!((s.y()[0] - 10f64.sin()).abs() < 1e-8);
        assert!(worst < 1e-8, "dense output error {worst}");
    }

    #[test]
    fn failing_rhs_shrinks_then_gives_up() {
        let f = |t: f64, _y: &[f64; 1]| -> Result<[f64; 1], ()> {
            if t > 0.5 {
                Err(())
            } else {
                Ok([1.0])
            }
        };
        let tol = Tolerance {
            rtol: 1e-8,
            atol: [1e-8],
        };
        let mut s = Dopri5::new(0.0, [0.0], 1.0, &f).unwrap();
        let mut n = 0;
        let r = loop {
            n += 1;
            match s.step(s.next_h(), &tol, &f) {
                Ok(_) if n < 10_000 => continue,
                other => break other,
            }
        };
        assert!(r.is_err());
        assert!(s.t() <= 0.5);
    }
}
