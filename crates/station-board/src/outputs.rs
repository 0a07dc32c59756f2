//! The four outputs (solenoid, load relays, change-over relay, probe relay), each a GPIO through
//! a driver stage: a MOSFET with a flyback diode for the solenoid, relay drivers for the relays.
//!
//! The firmware's outputs (`station_core::safety::Outputs`) mean high = energised. A stage that
//! inverts (a P-channel high-side switch, an active-low relay module) is wrapped in
//! [`Stage::active_low`], so that the firmware's "low" is always the de-energised, safe state.
//! The board configures every output pin *de-energised* before it is an output (the pin's output
//! register written first, then its mode), and the driver stages have pull-downs (pull-ups for
//! an active-low stage) that hold them off while the MCU is in reset or its pins float.
//!
//! ```
//! use station_board::outputs::Stage;
//! use embedded_hal::digital::OutputPin;
//! # struct Pin(bool);
//! # impl embedded_hal::digital::ErrorType for Pin { type Error = core::convert::Infallible; }
//! # impl OutputPin for Pin {
//! #     fn set_low(&mut self) -> Result<(), Self::Error> { self.0 = false; Ok(()) }
//! #     fn set_high(&mut self) -> Result<(), Self::Error> { self.0 = true; Ok(()) }
//! # }
//! let mut relay = Stage::active_low(Pin(true)); // an active-low relay module, idle high
//! relay.set_low().unwrap();                      // the firmware's "off"
//! assert!(relay.pin().0);                        // the pin stays high: the relay is off
//! relay.set_high().unwrap();
//! assert!(!relay.pin().0);
//! ```
//!
//! # Contract
//! - `set_low` de-energises, `set_high` energises, whatever the stage's polarity.

use embedded_hal::digital::{ErrorType, OutputPin};

/// One output through its driver stage.
#[derive(Debug)]
pub struct Stage<P> {
    pin: P,
    active_low: bool,
}

impl<P: OutputPin> Stage<P> {
    /// A stage that energises when the pin is high (an N-channel MOSFET, a ULN2003 channel).
    pub fn active_high(pin: P) -> Self {
        Stage {
            pin,
            active_low: false,
        }
    }

    /// A stage that energises when the pin is low.
    pub fn active_low(pin: P) -> Self {
        Stage {
            pin,
            active_low: true,
        }
    }

    /// Energises (`true`) or de-energises the load behind the stage.
    pub fn energise(&mut self, on: bool) -> Result<(), P::Error> {
        if on != self.active_low {
            self.pin.set_high()
        } else {
            self.pin.set_low()
        }
    }

    /// The pin.
    pub fn pin(&self) -> &P {
        &self.pin
    }
}

impl<P: OutputPin> ErrorType for Stage<P> {
    type Error = P::Error;
}

impl<P: OutputPin> OutputPin for Stage<P> {
    fn set_low(&mut self) -> Result<(), P::Error> {
        self.energise(false)
    }
    fn set_high(&mut self) -> Result<(), P::Error> {
        self.energise(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;
    use std::rc::Rc;

    /// A pin that logs its levels.
    struct Logged(&'static str, Rc<RefCell<Vec<(&'static str, bool)>>>);
    impl ErrorType for Logged {
        type Error = core::convert::Infallible;
    }
    impl OutputPin for Logged {
        fn set_low(&mut self) -> Result<(), Self::Error> {
            self.1.borrow_mut().push((self.0, false));
            Ok(())
        }
        fn set_high(&mut self) -> Result<(), Self::Error> {
            self.1.borrow_mut().push((self.0, true));
            Ok(())
        }
    }

    #[test]
    fn the_firmware_drives_every_stage_off_first_load_first_whatever_its_polarity() {
        let log = Rc::new(RefCell::new(Vec::new()));
        let pin = |n| Logged(n, log.clone());
        let outputs = station_core::safety::Outputs::new(
            Stage::active_high(pin("solenoid")),
            Stage::active_low(pin("load")),
            Stage::active_high(pin("change-over")),
            Stage::active_low(pin("probe")),
        );
        assert!(outputs.is_ok());
        let log = log.borrow();
        // De-energised: low on the active-high stages, high on the active-low ones.
        for (name, level) in log.iter() {
            let off = matches!(*name, "load" | "probe");
            assert_eq!(*level, off, "{name}");
        }
        assert_eq!(log.first().map(|e| e.0), Some("load"));
        assert_eq!(log.len(), 4);
    }
}
