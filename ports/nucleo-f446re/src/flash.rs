//! The MCU's flash as the position store's `NorFlash`, locked but while a save writes or erases.

use embedded_storage::nor_flash::{ErrorType, NorFlash, ReadNorFlash};
use stm32f4xx_hal::flash::{Error, FlashExt, LockedFlash};

/// The position region: sectors 6 and 7, offsets from the start of the flash.
pub const REGION: core::ops::Range<u32> = 0x4_0000..0x8_0000;

/// The flash, unlocked for each write and erase only.
pub struct Flash(pub LockedFlash);

impl ErrorType for Flash {
    type Error = Error;
}

impl ReadNorFlash for Flash {
    const READ_SIZE: usize = 1;
    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), Error> {
        ReadNorFlash::read(&mut self.0, offset, bytes)
    }
    fn capacity(&self) -> usize {
        ReadNorFlash::capacity(&self.0)
    }
}

impl NorFlash for Flash {
    const WRITE_SIZE: usize = 1;
    const ERASE_SIZE: usize = 128 * 1024;
    fn erase(&mut self, from: u32, to: u32) -> Result<(), Error> {
        crate::sleep::feed_watchdog();
        let r = NorFlash::erase(&mut self.0.unlocked(), from, to);
        crate::sleep::feed_watchdog();
        r
    }
    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), Error> {
        NorFlash::write(&mut self.0.unlocked(), offset, bytes)
    }
}
