//! GP-IB bit-banged on 16 GPIOs through an SN75160B (the 8 DIO lines) and an SN75161B (the 8
//! control lines): `gpib::bitbang::BitBang` over [`Transceivers`], which turns the pair's talk
//! enable as the controller talks or listens.
//!
//! The MCU side of each transceiver line is a GPIO in open-drain mode with a pull-up: `set_low`
//! asserts, `set_high` releases, and the pin reads the level the transceiver passes through,
//! as `gpib::bitbang::PinLines` expects. The transceivers' direction pins:
//! - **TE** (talk enable, both chips, one GPIO): high while this controller drives DIO, DAV and
//!   EOI (commands with ATN, data it writes); low while it listens (it drives NRFD and NDAC).
//!   [`Transceivers`] raises TE before it drives DIO, DAV or EOI and lowers it before it drives
//!   NRFD or NDAC, so a line is never driven from both sides. Between transfers TE stays as the
//!   last one left it (high after the commands that end a read: the lines released, high).
//! - **PE** (SN75160B pull-up enable) is wired to TE: totem-pole data while talking, open
//!   collector otherwise.
//! - **DC** (SN75161B direction control) is tied to the level that makes the board the system
//!   controller (ATN, IFC and REN sent, SRQ received): see docs/boards/nucleo-f446re.md.
//!
//! ```
//! use gpib::bitbang::{BitBang, BitBangConfig};
//! use station_board::gpib_pins::Transceivers;
//! # fn lines() -> gpib::bitbang::PinLines<gpib::sim::lines::SimPin> {
//! #     gpib::sim::lines::LineBus::new(gpib::Address::new(0).unwrap()).pins()
//! # }
//! # struct Te;
//! # impl embedded_hal::digital::ErrorType for Te { type Error = core::convert::Infallible; }
//! # impl embedded_hal::digital::OutputPin for Te {
//! #     fn set_low(&mut self) -> Result<(), Self::Error> { Ok(()) }
//! #     fn set_high(&mut self) -> Result<(), Self::Error> { Ok(()) }
//! # }
//! let bus = BitBang::new(Transceivers::new(lines(), Te).unwrap(), BitBangConfig::default());
//! ```
//!
//! # Contract
//! - TE is low (listening, nothing driven towards the bus) from [`Transceivers::new`] on until
//!   the controller first talks.

use embedded_hal::digital::OutputPin;
use gpib::bitbang::{BusLines, Line};

/// The 16 lines behind the transceiver pair, with its talk-enable pin.
#[derive(Debug)]
pub struct Transceivers<L, T> {
    lines: L,
    te: T,
    talking: bool,
}

/// A line or talk-enable error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TransceiverError<E, P> {
    /// The lines' error.
    Lines(E),
    /// The TE pin's error.
    TalkEnable(P),
}

impl<L: BusLines, T: OutputPin> Transceivers<L, T> {
    /// The lines behind the pair, TE driven low (listening).
    pub fn new(lines: L, mut te: T) -> Result<Self, T::Error> {
        te.set_low()?;
        Ok(Transceivers {
            lines,
            te,
            talking: false,
        })
    }

    /// Whether TE is high.
    pub fn talking(&self) -> bool {
        self.talking
    }

    /// The lines.
    pub fn lines_mut(&mut self) -> &mut L {
        &mut self.lines
    }

    fn talk(&mut self, on: bool) -> Result<(), TransceiverError<L::Error, T::Error>> {
        if self.talking == on {
            return Ok(());
        }
        if on {
            self.te.set_high()
        } else {
            self.te.set_low()
        }
        .map_err(TransceiverError::TalkEnable)?;
        self.talking = on;
        Ok(())
    }
}

impl<L: BusLines, T: OutputPin> BusLines for Transceivers<L, T> {
    type Error = TransceiverError<L::Error, T::Error>;
    fn set(&mut self, line: Line, asserted: bool) -> Result<(), Self::Error> {
        if asserted {
            match line {
                Line::Dav | Line::Eoi => self.talk(true)?,
                Line::Nrfd | Line::Ndac => self.talk(false)?,
                _ => {}
            }
        }
        self.lines
            .set(line, asserted)
            .map_err(TransceiverError::Lines)
    }
    fn is_asserted(&mut self, line: Line) -> Result<bool, Self::Error> {
        self.lines
            .is_asserted(line)
            .map_err(TransceiverError::Lines)
    }
    fn set_data(&mut self, byte: Option<u8>) -> Result<(), Self::Error> {
        if byte.is_some() {
            self.talk(true)?;
        }
        self.lines.set_data(byte).map_err(TransceiverError::Lines)
    }
    fn data(&mut self) -> Result<u8, Self::Error> {
        self.lines.data().map_err(TransceiverError::Lines)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;
    use std::rc::Rc;

    #[derive(Clone, Default)]
    struct Log(Rc<RefCell<Vec<String>>>);
    struct Lines(Log);
    struct Te(Log);
    impl BusLines for Lines {
        type Error = ();
        fn set(&mut self, line: Line, asserted: bool) -> Result<(), ()> {
            self.0 .0.borrow_mut().push(format!("{line:?}={asserted}"));
            Ok(())
        }
        fn is_asserted(&mut self, _: Line) -> Result<bool, ()> {
            Ok(false)
        }
        fn set_data(&mut self, byte: Option<u8>) -> Result<(), ()> {
            self.0 .0.borrow_mut().push(format!("data={byte:?}"));
            Ok(())
        }
        fn data(&mut self) -> Result<u8, ()> {
            Ok(0)
        }
    }
    impl embedded_hal::digital::ErrorType for Te {
        type Error = core::convert::Infallible;
    }
    impl OutputPin for Te {
        fn set_low(&mut self) -> Result<(), Self::Error> {
            self.0 .0.borrow_mut().push("TE=low".into());
            Ok(())
        }
        fn set_high(&mut self) -> Result<(), Self::Error> {
            self.0 .0.borrow_mut().push("TE=high".into());
            Ok(())
        }
    }

    #[test]
    fn te_rises_before_the_controller_drives_and_falls_before_it_handshakes_as_listener() {
        let log = Log::default();
        let mut t = Transceivers::new(Lines(log.clone()), Te(log.clone())).unwrap();
        t.set(Line::Atn, true).unwrap();
        t.set_data(Some(0x25)).unwrap();
        t.set(Line::Dav, true).unwrap();
        t.set(Line::Dav, false).unwrap();
        t.set_data(None).unwrap();
        t.set(Line::Atn, false).unwrap();
        t.set(Line::Nrfd, true).unwrap();
        t.set(Line::Ndac, true).unwrap();
        let got = log.0.borrow().join(" ");
        assert_eq!(
            got,
            "TE=low Atn=true TE=high data=Some(37) Dav=true Dav=false data=None Atn=false \
             TE=low Nrfd=true Ndac=true"
        );
        assert!(!t.talking());
    }
}
