//! Rocker-switch dynamics after J.W. McBride (1986), chapter 4 and appendix 5: a snap-action see-saw
//! switch whose spring-loaded plunger drives a blade from one main contact to the other.
//!
//! The crate computes, for a switch design and a hand speed, the **time to make** (the BM time), the blade
//! speed and **kinetic energy at main-contact impact** (`KE_i = IB beta_dot_i^2 / 2`, Eq 4.19) and the
//! trajectory, and the **static contact forces** of the rest position (Eqs 4.1-4.3). The thesis' design
//! criterion is the lowest `KE_i` that keeps the static forces of good electrical contact.
//!
//! ```
//! use rocker::{run, statics, Drive, NoTrace, Outcome, Settings, Start, Switch};
//! let sw = Switch::standard(); // the appendix-5 switch
//! let r = run(&sw, &Drive::hand(35.76), Start::Rest, &Settings::default(), &mut NoTrace).unwrap();
//! assert_eq!(r.outcome, Outcome::Impact);
//! println!("BM {:.3} ms, KE_i {:.3e} J", r.time_to_make_s().unwrap() * 1e3, r.ke_impact_j().unwrap());
//! let f = statics::forces(&sw).unwrap();
//! assert!(f.f1_pivot_n > f.f2_main_n);
//! ```
//!
//! Modules, one concept each: [`params`] (the switch, its documented ranges), [`geometry`] (the contact
//! constraint, Eqs 4.10/4.11), [`dynamics`] (the four-state equations of motion), [`dopri`] (the
//! Dormand-Prince integrator), [`simulate`] (one run with event location and named outcomes),
//! [`statics`] (Table 4.4), [`blade`] (Eq 4.20, Table 4.5), [`bounce`] (after impact: the blade
//! leaving the pivot and bouncing on both contacts, the pivot bounce `T_m(P)`), [`report`] (the impact values as the thesis'
//! programme ENERGY reported them, on its 25-µs output grid, for comparisons with its tables), and the
//! private `validate` ([`Switch::validate`]: the ranges and the start geometry together).
//!
//! # Contract
//! - `no_std` without the `std` feature; no heap anywhere; libm for the maths.
//! - No panics on validated inputs; every failure is an error enum or a named [`Outcome`].
//! - The trajectory goes to an [`Observer`]: a closure, a caller's buffer ([`SliceTrace`]) or, with
//!   `std`, a `Vec<Sample>`.
#![cfg_attr(not(feature = "std"), no_std)]
#![deny(unsafe_code)]
#![warn(missing_docs)]
// `!(x > 0.0)` is deliberate throughout: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod blade;
pub mod bounce;
pub mod dopri;
pub mod dynamics;
pub mod geometry;
pub mod params;
pub mod report;
pub mod simulate;
pub mod statics;
mod validate;

pub use dynamics::Actuator;
pub use params::{Param, ParamError, SpringSeat, Switch, TipArm, RANGES};
pub use simulate::{
    run, Drive, NoTrace, Observer, Outcome, RunError, RunResult, Sample, Settings, SliceTrace,
    Start,
};
pub use statics::StaticForces;
