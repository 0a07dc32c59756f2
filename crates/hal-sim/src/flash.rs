//! A simulated NOR flash that can lose power part-way through a write or an erase, for testing
//! the firmware's power-loss safety ([`station_core::position`]).
//!
//! [`SimFlash<WORD, PAGE>`] implements `embedded_storage::nor_flash::NorFlash` with the rules of
//! real NOR flash: an erase sets a whole page (`PAGE` bytes) to 0xFF, a write programs whole words
//! (`WORD` bytes, aligned) and can only clear bits, and a word is written once between erases: by
//! default a second write to a word that is not erased is refused with
//! [`SimFlashError::NotErased`], as flash with per-word ECC does, so a driver that rewrites is
//! caught; [`Rewrite::Clears`] models plain NOR, where it clears bits. Reads are byte-granular.
//!
//! Every write and erase is split into **steps**: programming one word, or erasing one word of a
//! page (a page erase is `PAGE / WORD` steps, lowest address first). [`SimFlash::cut_power_after`]
//! arms a power cut: `n` further steps complete, the next one is interrupted, and from then on
//! every call fails with [`SimFlashError::PowerLost`] until [`SimFlash::power_up`]. The interrupted
//! step is partly done, as set by its `damage` byte (repeated over the word): a write clears only
//! those of its bits to clear that are set in `damage`, an erase sets only the bits set in `damage`
//! (0x00: nothing happened, 0xFF: the step completed, 0x55: half of it). So an interrupted write
//! leaves a prefix of its words written and one word half-programmed; an interrupted erase leaves
//! a page whose first part is erased, one word half-erased and the rest as it was.
//!
//! ```
//! use embedded_storage::nor_flash::{NorFlash, ReadNorFlash};
//! use hal_sim::flash::{SimFlash, SimFlashError};
//! let mut f = SimFlash::<4, 256>::new(4);
//! f.cut_power_after(1, 0x00);
//! assert_eq!(f.write(0, &[0; 8]), Err(SimFlashError::PowerLost)); // first word done, second not
//! f.power_up();
//! let mut b = [0u8; 8];
//! f.read(0, &mut b).unwrap();
//! assert_eq!(b, [0, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF]);
//! assert_eq!(f.write(0, &[0; 4]), Err(SimFlashError::NotErased));
//! ```

use embedded_storage::nor_flash::{
    check_erase, check_read, check_write, ErrorType, NorFlash, NorFlashError, NorFlashErrorKind,
    ReadNorFlash,
};

/// Why a [`SimFlash`] call failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimFlashError {
    /// The power is off (cut during this call or an earlier one).
    PowerLost,
    /// Offset or length not aligned to the word (write) or page (erase).
    NotAligned,
    /// Outside the flash.
    OutOfBounds,
    /// A write to a word that is not erased.
    NotErased,
}

impl NorFlashError for SimFlashError {
    fn kind(&self) -> NorFlashErrorKind {
        match self {
            SimFlashError::NotAligned => NorFlashErrorKind::NotAligned,
            SimFlashError::OutOfBounds => NorFlashErrorKind::OutOfBounds,
            SimFlashError::PowerLost | SimFlashError::NotErased => NorFlashErrorKind::Other,
        }
    }
}

impl From<NorFlashErrorKind> for SimFlashError {
    fn from(k: NorFlashErrorKind) -> Self {
        match k {
            NorFlashErrorKind::NotAligned => SimFlashError::NotAligned,
            _ => SimFlashError::OutOfBounds,
        }
    }
}

/// What a write to a word that is not erased does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rewrite {
    /// Refused with [`SimFlashError::NotErased`] (flash with ECC per word: STM32L4/G4/H7 and
    /// others refuse to program a word twice; the `NorFlash` contract forbids it).
    Refused,
    /// Programs anyway: bits only clear (plain NOR without ECC, e.g. STM32F4's byte writes).
    Clears,
}

/// A simulated NOR flash of `pages` pages of `PAGE` bytes, written in words of `WORD` bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SimFlash<const WORD: usize, const PAGE: usize> {
    rewrite: Rewrite,
    mem: Vec<u8>,
    erases: Vec<u32>,
    steps: u64,
    cut: Option<(u64, u8)>,
    powered: bool,
}

impl<const WORD: usize, const PAGE: usize> SimFlash<WORD, PAGE> {
    /// An erased flash of `pages` pages that refuses to write a word twice ([`Rewrite::Refused`]).
    pub fn new(pages: usize) -> Self {
        Self::with_rewrite(pages, Rewrite::Refused)
    }

    /// An erased flash of `pages` pages with the given rule for writes to words not erased.
    pub fn with_rewrite(pages: usize, rewrite: Rewrite) -> Self {
        SimFlash {
            rewrite,
            mem: vec![0xFF; pages * PAGE],
            erases: vec![0; pages],
            steps: 0,
            cut: None,
            powered: true,
        }
    }

    /// Arms a power cut: `steps` more steps complete, the next one is done only as far as `damage`
    /// says (see the module docs), then the power is off.
    pub fn cut_power_after(&mut self, steps: u64, damage: u8) {
        self.cut = Some((self.steps + steps, damage));
    }

    /// Powers the flash up again (after a cut) and disarms any cut still pending.
    pub fn power_up(&mut self) {
        self.powered = true;
        self.cut = None;
    }

    /// True until a cut happens.
    pub fn is_powered(&self) -> bool {
        self.powered
    }

    /// Steps done so far (words programmed plus words erased), the interrupted one included.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The contents.
    pub fn bytes(&self) -> &[u8] {
        &self.mem
    }

    /// Erases started per page (interrupted ones included): the wear.
    pub fn erase_counts(&self) -> &[u32] {
        &self.erases
    }

    /// Counts one step; `Some(damage)` when it is the interrupted one.
    fn step(&mut self) -> Option<u8> {
        let n = self.steps;
        self.steps += 1;
        match self.cut {
            Some((at, damage)) if n == at => {
                self.powered = false;
                self.cut = None;
                Some(damage)
            }
            _ => None,
        }
    }

    fn powered(&self) -> Result<(), SimFlashError> {
        if self.powered {
            Ok(())
        } else {
            Err(SimFlashError::PowerLost)
        }
    }
}

impl<const WORD: usize, const PAGE: usize> ErrorType for SimFlash<WORD, PAGE> {
    type Error = SimFlashError;
}

impl<const WORD: usize, const PAGE: usize> ReadNorFlash for SimFlash<WORD, PAGE> {
    const READ_SIZE: usize = 1;

    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), Self::Error> {
        self.powered()?;
        check_read(self, offset, bytes.len())?;
        let o = offset as usize;
        bytes.copy_from_slice(&self.mem[o..o + bytes.len()]);
        Ok(())
    }

    fn capacity(&self) -> usize {
        self.mem.len()
    }
}

impl<const WORD: usize, const PAGE: usize> NorFlash for SimFlash<WORD, PAGE> {
    const WRITE_SIZE: usize = WORD;
    const ERASE_SIZE: usize = PAGE;

    fn erase(&mut self, from: u32, to: u32) -> Result<(), Self::Error> {
        self.powered()?;
        check_erase(self, from, to)?;
        for page in (from as usize / PAGE)..(to as usize / PAGE) {
            self.erases[page] += 1;
            for w in (page * PAGE..(page + 1) * PAGE).step_by(WORD) {
                let damage = self.step();
                let word = &mut self.mem[w..w + WORD];
                match damage {
                    None => word.fill(0xFF),
                    Some(damage) => {
                        word.iter_mut().for_each(|b| *b |= damage);
                        return Err(SimFlashError::PowerLost);
                    }
                }
            }
        }
        Ok(())
    }

    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), Self::Error> {
        self.powered()?;
        check_write(self, offset, bytes.len())?;
        let o = offset as usize;
        if self.rewrite == Rewrite::Refused
            && self.mem[o..o + bytes.len()].iter().any(|b| *b != 0xFF)
        {
            return Err(SimFlashError::NotErased);
        }
        for (i, chunk) in bytes.chunks(WORD).enumerate() {
            let damage = self.step();
            let word = &mut self.mem[o + i * WORD..o + (i + 1) * WORD];
            match damage {
                None => word.iter_mut().zip(chunk).for_each(|(m, b)| *m &= *b),
                Some(damage) => {
                    // Only the bits to clear that `damage` names are cleared.
                    word.iter_mut()
                        .zip(chunk)
                        .for_each(|(m, b)| *m &= !(!*b & damage));
                    return Err(SimFlashError::PowerLost);
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erase_and_write_rules() {
        let mut f = SimFlash::<4, 64>::new(2);
        assert_eq!(f.write(2, &[0; 4]), Err(SimFlashError::NotAligned));
        assert_eq!(f.write(0, &[0; 3]), Err(SimFlashError::NotAligned));
        assert_eq!(f.write(128, &[0; 4]), Err(SimFlashError::OutOfBounds));
        assert_eq!(f.erase(0, 32), Err(SimFlashError::NotAligned));
        f.write(0, &[0x0F, 0xF0, 0x00, 0xFF]).unwrap();
        assert_eq!(&f.bytes()[..4], &[0x0F, 0xF0, 0x00, 0xFF]);
        // Writing again is refused, even bits that would only clear.
        assert_eq!(f.write(0, &[0; 4]), Err(SimFlashError::NotErased));
        f.erase(0, 64).unwrap();
        assert!(f.bytes()[..64].iter().all(|b| *b == 0xFF));
        assert_eq!(f.erase_counts(), &[1, 0]);
        assert_eq!(f.steps(), 1 + 16);
    }

    #[test]
    fn interrupted_erase_leaves_a_partly_erased_page() {
        let mut f = SimFlash::<4, 64>::new(1);
        for w in (0..64).step_by(4) {
            f.write(w, &[0; 4]).unwrap();
        }
        f.cut_power_after(3, 0x55);
        assert_eq!(f.erase(0, 64), Err(SimFlashError::PowerLost));
        assert!(!f.is_powered());
        let mut b = [0u8; 1];
        assert_eq!(f.read(0, &mut b), Err(SimFlashError::PowerLost));
        f.power_up();
        assert!(f.bytes()[..12].iter().all(|b| *b == 0xFF));
        assert_eq!(&f.bytes()[12..16], &[0x55; 4]);
        assert!(f.bytes()[16..].iter().all(|b| *b == 0));
    }

    #[test]
    fn interrupted_write_half_programs_one_word() {
        let mut f = SimFlash::<4, 64>::new(1);
        f.cut_power_after(2, 0x0F);
        assert_eq!(f.write(0, &[0; 16]), Err(SimFlashError::PowerLost));
        assert_eq!(&f.bytes()[..8], &[0; 8]);
        assert_eq!(&f.bytes()[8..12], &[0xF0; 4]);
        assert_eq!(&f.bytes()[12..16], &[0xFF; 4]);
        // A cut armed and not reached is disarmed by a power-up.
        f.power_up();
        f.cut_power_after(100, 0);
        f.power_up();
        f.write(16, &[0; 48]).unwrap();
        assert!(f.is_powered());
    }
}
