//! The campaign position in the MCU's own flash: `station_core::position`'s power-loss-safe
//! record log on two erase sectors of the board's `NorFlash`.
//!
//! At the start of a campaign [`NvPosition::begin`] reads the region: nothing stored (or a
//! position of another campaign, which it erases) starts the campaign afresh, a position of this
//! campaign resumes it there. While the campaign runs, [`NvPosition::save_due`] appends the
//! position at operation boundaries, every `every` operations, and once it has completed.
//!
//! On the STM32F446RE the region is sectors 6 and 7 (128 KiB each, offsets `0x4_0000..0x8_0000`
//! of the flash, addresses `0x0804_0000..0x0808_0000`): equal sectors above the image, so an
//! erase never touches code. A save writes about 64 bytes; a sector erase (1 to 2 s on the F4)
//! comes once in about 2 000 saves, in a cool-down, with every output off.
//!
//! ```
//! use hal_sim::flash::SimFlash;
//! use station_board::position::{Begin, NvPosition};
//! use station_core::position::CampaignId;
//! let mut nv = NvPosition::new(SimFlash::<4, 4096>::new(2), 0..8192, 10);
//! let (_store, begin) = nv.begin(CampaignId(7)).unwrap();
//! assert_eq!(begin, Begin::Fresh);
//! ```
//!
//! # Contract
//! - Power may fail at any instant of a save: the next [`NvPosition::begin`] finds the old or
//!   the new position, never a corrupt one (`crates/station-board/tests/power_cut.rs`).
//! - A corrupt region or one of another record version is an error: the board reports it and
//!   does not run (erase the region to start over).

use core::ops::Range;
use embedded_storage::nor_flash::NorFlash;
use station_core::position::{CampaignId, CampaignPosition, PositionError, PositionStore};

/// How a campaign starts.
// Built once per campaign, on the stack of the start; boxing it would need a heap.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Begin {
    /// From its first operation.
    Fresh,
    /// From this stored position.
    Resume(CampaignPosition),
}

/// The position region of the board's flash.
#[derive(Debug)]
pub struct NvPosition<F> {
    flash: F,
    region: Range<u32>,
    every: u32,
}

impl<F: NorFlash> NvPosition<F> {
    /// The region `region` (two or more whole erase sectors) of `flash`, saving every `every`
    /// operations.
    pub fn new(flash: F, region: Range<u32>, every: u32) -> Self {
        NvPosition {
            flash,
            region,
            every,
        }
    }

    /// The store of campaign `id` and where it starts.
    pub fn begin(
        &mut self,
        id: CampaignId,
    ) -> Result<(PositionStore, Begin), PositionError<F::Error>> {
        let mut store = PositionStore::new(self.region.clone(), id, self.every);
        match store.load(&mut self.flash) {
            Ok(Some(pos)) => Ok((store, Begin::Resume(pos))),
            Ok(None) => Ok((store, Begin::Fresh)),
            Err(PositionError::OtherCampaign(_)) => {
                store.clear(&mut self.flash)?;
                Ok((store, Begin::Fresh))
            }
            Err(e) => Err(e),
        }
    }

    /// Saves `pos` in `store` when due (`Ok(true)`: saved).
    pub fn save_due(
        &mut self,
        store: &mut PositionStore,
        pos: &CampaignPosition,
    ) -> Result<bool, PositionError<F::Error>> {
        store.save_due(&mut self.flash, pos)
    }

    /// The flash.
    pub fn flash_mut(&mut self) -> &mut F {
        &mut self.flash
    }
}
