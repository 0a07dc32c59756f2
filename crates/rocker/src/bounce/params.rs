//! Parameters of the post-impact model, each with the statement of the thesis it is fitted to.
//!
//! Only what the thesis says about the standard switch's motion after main-contact impact is used
//! (fig 3.8 / app. 1 fig 3, fig 4.1, 4.2.5 and app. 1 §4.1); the fit itself is reproduced by
//! `tests/post_impact.rs` (docs/rocker.md, "After impact").

/// The operation the figures of fig 3.8 and app. 1 fig 3 are taken as: the standard switch in normal
/// hand operation, 50 rad/s (the thesis' `alpha_dot_n` of 20 normal operations with the 1.3 N/mm spring,
/// 4.7.3.2). The trace is "a typical switching operation" of the switch the chapter studies; the text
/// gives no speed for it.
pub const CALIBRATION_HAND_SPEED: f64 = 50.0;

/// The contacts, the blade's mass and the plunger's load path after main-contact impact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BounceParams {
    /// Stiffness of the pivot's support under the blade, N/m: the blade leaves the pivot only when
    /// the support has given back the deflection the plunger's load put into it. Fitted to the pivot
    /// separating 148 µs after main impact (app. 1 fig 3) in the calibration operation,
    /// [`CALIBRATION_HAND_SPEED`].
    pub pivot_stiffness_n_per_m: f64,
    /// Hunt-Crossley dissipation of the pivot contact, s/m: the contact force is
    /// `k p (1 + lambda p_dot)` at penetration `p`, which gives a restitution of about
    /// `1 - 2 lambda w / 3` at approach speed `w` while `lambda w` is small. 2.25 s/m: that form gives
    /// `e = 0.7` at `u = 0.2 m/s`, the pivot bounce figures of app. 1 §4.1 (the law's exact
    /// restitution there is 0.77).
    pub pivot_damping_s_per_m: f64,
    /// Stiffness of the main (fixed) contact and its terminal, N/m. The pivot's figures hardly
    /// depend on it.
    pub main_stiffness_n_per_m: f64,
    /// Hunt-Crossley dissipation of the main contact, s/m (see `pivot_damping_s_per_m`). 10 s/m: a
    /// nearly plastic main impact (restitution 0.05 at the calibration operation's 1.9 m/s), which
    /// keeps fig 3.8's smaller pivot bounce after the first. Fig 4.1's two main-contact bounces
    /// (0.06 and 0.1 mm) need about 1.8 s/m and then lose it (docs/rocker.md, "After impact").
    pub main_damping_s_per_m: f64,
    /// Share of the plunger's normal force that holds the blade down while it bounces. Under the whole
    /// force the rigid blade leaves the pivot for at most about 0.5 ms; fig 3.8's 1.13 ms needs less
    /// than half of it. Fitted to the 1.13 ms with the pivot support stiffness; the least physical
    /// parameter of the model.
    pub return_force_factor: f64,
    /// Blade mass with its contacts, kg: 0.82 g (appendix-5 listing, Table 4.5, X2 = 1).
    pub blade_mass_kg: f64,
    /// How long after impact the motion is followed, s. 10 ms: every bounce of the figures ends within
    /// 3 ms (fig 3.8's trace ends at E, app. 1: first bounce typically under 3 ms).
    pub window_s: f64,
    /// Relative tolerance of the integrator.
    pub rtol: f64,
}

impl BounceParams {
    /// The calibrated set.
    pub const fn standard() -> Self {
        BounceParams {
            pivot_stiffness_n_per_m: 1.55e4,
            pivot_damping_s_per_m: 2.25,
            main_stiffness_n_per_m: 1.0e6,
            main_damping_s_per_m: 10.0,
            return_force_factor: 0.42,
            blade_mass_kg: 0.82e-3,
            window_s: 10e-3,
            rtol: 1e-7,
        }
    }

    /// Checks that every value is finite and positive (the factor in `(0, 1]`, the window at most
    /// 100 ms); the name of the first bad field otherwise.
    pub fn check(&self) -> Result<(), &'static str> {
        let positive = [
            (self.pivot_stiffness_n_per_m, "pivot_stiffness_n_per_m"),
            (self.main_stiffness_n_per_m, "main_stiffness_n_per_m"),
            (self.blade_mass_kg, "blade_mass_kg"),
            (self.window_s, "window_s"),
            (self.rtol, "rtol"),
        ];
        for (v, name) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(name);
            }
        }
        let non_negative = [
            (self.pivot_damping_s_per_m, "pivot_damping_s_per_m"),
            (self.main_damping_s_per_m, "main_damping_s_per_m"),
        ];
        for (v, name) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(name);
            }
        }
        if !(self.return_force_factor > 0.0 && self.return_force_factor <= 1.0) {
            return Err("return_force_factor");
        }
        if self.window_s > 0.1 || self.rtol > 1e-3 {
            return Err("window_s");
        }
        Ok(())
    }
}

impl Default for BounceParams {
    fn default() -> Self {
        Self::standard()
    }
}
