//! The 16 bus lines as the bit-banged controller sees them: [`BusLines`], and [`PinLines`], its
//! implementation over 16 embedded-hal open-drain pins.
//!
//! All GP-IB lines are active low and open collector: "asserted" means driven low, "released"
//! means let float high (pulled up by the bus terminations). An open-drain GPIO does exactly that:
//! `set_low` asserts, `set_high` releases, and reading the pin gives the bus level whoever drives it.
//!
//! # Contract
//! - [`BusLines::is_asserted`] and [`BusLines::data`] report the *bus* level (the wired OR of every
//!   driver), not what this side drives.
//! - Data lines are inverted on the bus: a 1 bit is an asserted (low) DIO line.

use embedded_hal::digital::{InputPin, OutputPin};

/// A control line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Line {
    /// End Or Identify (connector pin 5).
    Eoi,
    /// Data Valid (pin 6).
    Dav,
    /// Not Ready For Data (pin 7, wired-OR).
    Nrfd,
    /// Not Data Accepted (pin 8, wired-OR).
    Ndac,
    /// Interface Clear (pin 9).
    Ifc,
    /// Service Request (pin 10, wired-OR).
    Srq,
    /// Attention (pin 11).
    Atn,
    /// Remote Enable (pin 17).
    Ren,
}

impl Line {
    /// All control lines.
    pub const ALL: [Line; 8] = [
        Line::Eoi,
        Line::Dav,
        Line::Nrfd,
        Line::Ndac,
        Line::Ifc,
        Line::Srq,
        Line::Atn,
        Line::Ren,
    ];

    /// Bit of this line in a 16-bit line mask (DIO1-8 are bits 0-7).
    pub const fn mask(self) -> u16 {
        1 << (8 + self as u16)
    }
}

/// Access to the 16 lines.
pub trait BusLines {
    /// Error of a line access.
    type Error: core::fmt::Debug;
    /// Asserts (`true`, drive low) or releases a control line.
    fn set(&mut self, line: Line, asserted: bool) -> Result<(), Self::Error>;
    /// Whether a control line is asserted on the bus.
    fn is_asserted(&mut self, line: Line) -> Result<bool, Self::Error>;
    /// Drives DIO1-8 with `byte` (1 bits asserted), or releases all of them with `None`.
    fn set_data(&mut self, byte: Option<u8>) -> Result<(), Self::Error>;
    /// The byte on DIO1-8 (asserted lines read as 1 bits).
    fn data(&mut self) -> Result<u8, Self::Error>;
}

impl<T: BusLines + ?Sized> BusLines for &mut T {
    type Error = T::Error;
    fn set(&mut self, line: Line, asserted: bool) -> Result<(), Self::Error> {
        T::set(self, line, asserted)
    }
    fn is_asserted(&mut self, line: Line) -> Result<bool, Self::Error> {
        T::is_asserted(self, line)
    }
    fn set_data(&mut self, byte: Option<u8>) -> Result<(), Self::Error> {
        T::set_data(self, byte)
    }
    fn data(&mut self) -> Result<u8, Self::Error> {
        T::data(self)
    }
}

/// The 16 lines as 16 open-drain GPIO pins of one type `P` (use your HAL's type-erased pin).
///
/// ```
/// use embedded_hal_mock::eh1::digital::{Mock, State, Transaction as T};
/// use gpib::bitbang::{BusLines, Line, PinLines};
/// // Only ATN is touched: the other 15 mocks expect nothing.
/// let idle = || Mock::new(&[]);
/// let atn = Mock::new(&[T::set(State::Low), T::get(State::Low)]);
/// let mut lines = PinLines {
///     dio: [idle(), idle(), idle(), idle(), idle(), idle(), idle(), idle()],
///     eoi: idle(), dav: idle(), nrfd: idle(), ndac: idle(), ifc: idle(), srq: idle(), atn, ren: idle(),
/// };
/// lines.set(Line::Atn, true).unwrap();
/// assert!(lines.is_asserted(Line::Atn).unwrap());
/// lines.dio.iter_mut().for_each(|p| p.done());
/// for p in [&mut lines.eoi, &mut lines.dav, &mut lines.nrfd, &mut lines.ndac, &mut lines.ifc,
///           &mut lines.srq, &mut lines.atn, &mut lines.ren] { p.done(); }
/// ```
#[derive(Debug)]
pub struct PinLines<P> {
    /// DIO1 to DIO8 (index 0 = DIO1 = bit 0).
    pub dio: [P; 8],
    /// EOI.
    pub eoi: P,
    /// DAV.
    pub dav: P,
    /// NRFD.
    pub nrfd: P,
    /// NDAC.
    pub ndac: P,
    /// IFC.
    pub ifc: P,
    /// SRQ.
    pub srq: P,
    /// ATN.
    pub atn: P,
    /// REN.
    pub ren: P,
}

impl<P> PinLines<P> {
    fn pin(&mut self, line: Line) -> &mut P {
        match line {
            Line::Eoi => &mut self.eoi,
            Line::Dav => &mut self.dav,
            Line::Nrfd => &mut self.nrfd,
            Line::Ndac => &mut self.ndac,
            Line::Ifc => &mut self.ifc,
            Line::Srq => &mut self.srq,
            Line::Atn => &mut self.atn,
            Line::Ren => &mut self.ren,
        }
    }
}

impl<P: OutputPin + InputPin> BusLines for PinLines<P> {
    type Error = P::Error;
    fn set(&mut self, line: Line, asserted: bool) -> Result<(), Self::Error> {
        let p = self.pin(line);
        if asserted {
            p.set_low()
        } else {
            p.set_high()
        }
    }
    fn is_asserted(&mut self, line: Line) -> Result<bool, Self::Error> {
        self.pin(line).is_low()
    }
    fn set_data(&mut self, byte: Option<u8>) -> Result<(), Self::Error> {
        for (i, p) in self.dio.iter_mut().enumerate() {
            match byte {
                Some(b) if b & (1 << i) != 0 => p.set_low()?,
                _ => p.set_high()?,
            }
        }
        Ok(())
    }
    fn data(&mut self) -> Result<u8, Self::Error> {
        let mut b = 0u8;
        for (i, p) in self.dio.iter_mut().enumerate() {
            if p.is_low()? {
                b |= 1 << i;
            }
        }
        Ok(b)
    }
}
