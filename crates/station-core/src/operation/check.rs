//! The pre-make supply check: is the circuit across the open contacts the one the firmware selected?
//!
//! A relay that sticks (a change-over relay that does not pull in or does not drop out, load relays
//! that do not close) puts another circuit across the contacts than the one the firmware selected:
//! the make would be recorded on the wrong supply, or not at all. Before every recorded make, with
//! the load on and the arm still lifted (contacts open), the sequencer reads channel 1 - the
//! open-circuit voltage across the contacts through the divider - a few times (the recorder's `LV?`
//! query, [`crate::capture::Recorder::levels`]) and compares the peak with what the selected
//! circuit gives ([`SupplyCheck`], chosen by [`crate::setup::plan`]):
//!
//! - below [`SupplyCheck::none_below_v`] (a recorder step and five times the noise): no supply
//!   reaches the contacts, [`Fault::NoSupply`];
//! - below half or above 1.5 x the expected level (off scale: the channel's full scale, a lower
//!   bound): another supply is across them, [`Fault::WrongSupply`] (the change-over relay is stuck);
//! - otherwise the circuit is the selected one and the make goes ahead.
//!
//! An a.c. supply is read at several points spread over more than half a mains period, so the peak
//! is within 2 % of the crest whatever the phase.
//!
//! ```
//! use station_core::operation::SupplyCheck;
//! use station_core::safety::CircuitSelection;
//! use station_core::time::Duration;
//! let check = SupplyCheck { open_v: 120.0, divider: 0.125, none_below_v: 1.4, readings: 1, spacing: Duration::ZERO };
//! assert_eq!(check.judge(CircuitSelection::Load, 118.0, false), Ok(()));
//! assert!(check.judge(CircuitSelection::Load, 2.0, false).is_err()); // the 2 V signal supply
//! assert!(check.judge(CircuitSelection::Load, 0.0, false).is_err()); // nothing
//! ```

use crate::fault::Fault;
use crate::safety::CircuitSelection;
use crate::time::Duration;

/// What the selected circuit must show across the open contacts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupplyCheck {
    /// Peak open-circuit voltage across the contacts as channel 1 can show it (the supply's peak,
    /// or the input clamp's level referred to the contacts when that is lower), V.
    pub open_v: f32,
    /// Channel 1's gain: recorder input volts per contact volt.
    pub divider: f32,
    /// Peak readings below this (contact volts) mean no supply at all.
    pub none_below_v: f32,
    /// How many readings (at least 1).
    pub readings: u8,
    /// Time between readings (an a.c. supply: spread over more than half a period).
    pub spacing: Duration,
}

impl SupplyCheck {
    /// The verdict on the `peak_v` read across the open contacts (contact volts; `off_scale`: a
    /// reading at the end of the channel's range, so the voltage is at least `peak_v`) with
    /// `selected` chosen.
    pub fn judge(
        &self,
        selected: CircuitSelection,
        peak_v: f32,
        off_scale: bool,
    ) -> Result<(), Fault> {
        if !off_scale && peak_v < self.none_below_v {
            return Err(Fault::NoSupply { selected });
        }
        let low = peak_v < 0.5 * self.open_v;
        // Off scale, the voltage is at least the full scale `peak_v`: too high when that is.
        let high = peak_v > 1.5 * self.open_v;
        if low || high {
            return Err(Fault::WrongSupply {
                selected,
                seen_mv: millivolts(peak_v),
                expected_mv: millivolts(self.open_v),
            });
        }
        Ok(())
    }
}

fn millivolts(v: f32) -> i32 {
    let mv = v * 1000.0;
    if mv.is_nan() {
        0
    } else {
        mv.clamp(i32::MIN as f32, i32::MAX as f32) as i32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dc(open_v: f32) -> SupplyCheck {
        SupplyCheck {
            open_v,
            divider: 0.125,
            none_below_v: 1.4,
            readings: 1,
            spacing: Duration::ZERO,
        }
    }

    #[test]
    fn verdicts() {
        let c = dc(120.0);
        assert_eq!(c.judge(CircuitSelection::Load, 100.0, false), Ok(()));
        assert_eq!(c.judge(CircuitSelection::Load, 175.0, false), Ok(()));
        assert_eq!(
            c.judge(CircuitSelection::Load, 1.0, false),
            Err(Fault::NoSupply {
                selected: CircuitSelection::Load
            })
        );
        assert_eq!(
            c.judge(CircuitSelection::Load, 2.5, false),
            Err(Fault::WrongSupply {
                selected: CircuitSelection::Load,
                seen_mv: 2500,
                expected_mv: 120_000
            })
        );
        // The signal circuit with the load supply across it: channel 1 off scale.
        let s = dc(2.0);
        assert!(matches!(
            s.judge(CircuitSelection::Signal, 4.0, true),
            Err(Fault::WrongSupply { .. })
        ));
        // An expected level that itself reaches full scale is fine off scale.
        let clipped = dc(160.0);
        assert_eq!(clipped.judge(CircuitSelection::Load, 160.0, true), Ok(()));
        assert_eq!(millivolts(f32::NAN), 0);
    }
}
