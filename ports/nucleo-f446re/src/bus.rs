//! The GP-IB controller of the build's feature: a Prologix or AR488 adapter on USART1
//! (`gpib-prologix`: PA9 TX on D8, PA10 RX on D2) or the bus bit-banged through SN75160B/SN75161B
//! (`gpib-bitbang`: 16 open-drain lines on the morpho headers and TE on PC10).

#[cfg(all(feature = "gpib-prologix", feature = "gpib-bitbang"))]
compile_error!("choose one GP-IB feature: gpib-prologix or gpib-bitbang");
#[cfg(not(any(feature = "gpib-prologix", feature = "gpib-bitbang")))]
compile_error!("choose a GP-IB feature: gpib-prologix or gpib-bitbang");

#[cfg(feature = "gpib-prologix")]
mod uart {
    use gpib::prologix::controller::Prologix;
    use station_board::gpib_uart::{recorder_bus, Uart};
    use stm32f4xx_hal::gpio::{PA10, PA9};
    use stm32f4xx_hal::pac::USART1;
    use stm32f4xx_hal::prelude::*;
    use stm32f4xx_hal::rcc::Rcc;
    use stm32f4xx_hal::serial::{Rx, Tx};

    /// The controller through the adapter on USART1, 115 200 baud 8N1.
    pub fn prologix(
        usart: USART1,
        tx: PA9,
        rx: PA10,
        rcc: &mut Rcc,
    ) -> Prologix<Uart<Rx<USART1>, Tx<USART1>>> {
        let (tx, rx) = usart.serial((tx, rx), 115_200.bps(), rcc).unwrap().split();
        recorder_bus(Uart::new(rx, tx))
    }
}
#[cfg(feature = "gpib-prologix")]
pub use uart::prologix;

#[cfg(feature = "gpib-bitbang")]
mod pins {
    use gpib::bitbang::{BitBang, BitBangConfig, PinLines};
    use station_board::gpib_pins::Transceivers;
    use stm32f4xx_hal::gpio::{AnyPin, OpenDrain, Output, PC10};

    /// One bus line: an open-drain GPIO (released high).
    pub type Line = AnyPin<Output<OpenDrain>>;
    /// The 16 lines.
    pub type Lines = PinLines<Line>;

    /// The bit-banged controller on `lines` behind the transceivers, TE on `te`.
    pub fn bitbang(lines: Lines, te: PC10<Output>) -> BitBang<Transceivers<Lines, PC10<Output>>> {
        let Ok(t) = Transceivers::new(lines, te);
        BitBang::new(t, BitBangConfig::default())
    }
}
#[cfg(feature = "gpib-bitbang")]
pub use pins::{bitbang, Lines};
