//! A complete firmware image for measuring the control crate's flash and RAM needs on a Cortex-M
//! target: both experiment state machines, the DL1080 driver, the analysis, the record framing and
//! the power-loss-safe campaign position in NOR flash (`station_core::position`), instantiated over stand-in peripherals whose every result goes through `core::hint::black_box`
//! (so nothing is optimised away as if the hardware were known).
//!
//! ```text
//! cd ports/size-probe && cargo build --release --target thumbv7em-none-eabihf
//! llvm-size -A target/thumbv7em-none-eabihf/release/size-probe
//! ```
//!
//! On the host the same code runs a few polls and prints the state-machine sizes
//! (`cargo run` in `ports/size-probe`). See `docs/porting.md` for the numbers.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

use core::hint::black_box;
use station_core::board::Io;
use station_core::capture::{Channel, ChannelSettings, Settings, Slope};
use station_core::config::{Exp1Config, Exp2Config};
use station_core::dl1080::Dl1080;
use station_core::exp1::{Exp1, Exp1Setup};
use station_core::exp2::{Exp2, Exp2Setup};
use station_core::hal::{self, ForceSensor, RecordSink};
use station_core::position::PositionStore;
use station_core::safety::Outputs;
use station_core::time::{Duration, Instant};

/// An output line.
struct Pin;
impl embedded_hal::digital::ErrorType for Pin {
    type Error = embedded_hal::digital::ErrorKind;
}
impl embedded_hal::digital::OutputPin for Pin {
    fn set_low(&mut self) -> Result<(), Self::Error> {
        black_box(false);
        Ok(())
    }
    fn set_high(&mut self) -> Result<(), Self::Error> {
        black_box(true);
        Ok(())
    }
}

/// The contact-status input.
struct Contact;
impl embedded_hal::digital::ErrorType for Contact {
    type Error = embedded_hal::digital::ErrorKind;
}
impl embedded_hal::digital::InputPin for Contact {
    fn is_high(&mut self) -> Result<bool, Self::Error> {
        Ok(black_box(false))
    }
    fn is_low(&mut self) -> Result<bool, Self::Error> {
        Ok(black_box(true))
    }
}

/// A GP-IB controller whose completions come from nowhere the compiler can see.
struct Bus;
impl gpib::ErrorType for Bus {
    type Error = gpib::ErrorKind;
}
impl gpib::Controller for Bus {
    fn poll_op(
        &mut self,
        now: Instant,
        op: &mut gpib::Operation<'_>,
    ) -> nb::Result<gpib::Completion, gpib::ErrorKind> {
        black_box(now);
        match op {
            gpib::Operation::Read { buf, .. } => {
                let n = black_box(buf.len());
                for b in buf.iter_mut() {
                    *b = black_box(128);
                }
                Ok(gpib::Completion::Read(gpib::ReadDone {
                    len: n,
                    end: gpib::ReadEnd::Eoi,
                }))
            }
            gpib::Operation::SerialPoll { .. } => Ok(gpib::Completion::Status(black_box(1))),
            gpib::Operation::SrqState => Ok(gpib::Completion::Srq(black_box(false))),
            _ => {
                if black_box(false) {
                    Err(nb::Error::WouldBlock)
                } else {
                    Ok(gpib::Completion::Done)
                }
            }
        }
    }
}

struct Force;
impl hal::ErrorType for Force {
    type Error = hal::ErrorKind;
}
impl ForceSensor for Force {
    fn read_force(&mut self, now: Instant) -> nb::Result<f32, hal::ErrorKind> {
        Ok(black_box(now.as_nanos() as f32 * 1e-12 + 1.4))
    }
}

struct Sink;
impl hal::ErrorType for Sink {
    type Error = hal::ErrorKind;
}
impl RecordSink for Sink {
    fn write_record(&mut self, frame: &[u8]) -> nb::Result<(), hal::ErrorKind> {
        black_box(frame);
        Ok(())
    }
}

/// A NOR flash (8-byte words, 2 KiB pages, as STM32G4/L4) whose contents come from nowhere the
/// compiler can see.
struct Flash;

impl embedded_storage::nor_flash::ErrorType for Flash {
    type Error = embedded_storage::nor_flash::NorFlashErrorKind;
}

impl embedded_storage::nor_flash::ReadNorFlash for Flash {
    const READ_SIZE: usize = 1;
    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), Self::Error> {
        black_box(offset);
        for b in bytes.iter_mut() {
            *b = black_box(0xFF);
        }
        Ok(())
    }
    fn capacity(&self) -> usize {
        black_box(8192)
    }
}

impl embedded_storage::nor_flash::NorFlash for Flash {
    const WRITE_SIZE: usize = 8;
    const ERASE_SIZE: usize = 2048;
    fn erase(&mut self, from: u32, to: u32) -> Result<(), Self::Error> {
        black_box((from, to));
        Ok(())
    }
    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), Self::Error> {
        black_box((offset, bytes));
        Ok(())
    }
}

type Board = Io<Pin, Pin, Pin, Pin, Contact, Dl1080<Bus>, Force, Sink>;

fn board() -> Option<Board> {
    Some(Io {
        outputs: Outputs::new(Pin, Pin, Pin, Pin).ok()?,
        contact: Contact,
        recorder: Dl1080::new(Bus, gpib::Address::new(5)?),
        force: Force,
        sink: Sink,
    })
}

fn profile(range_v: f32) -> Settings {
    Settings {
        channels: [
            ChannelSettings {
                range_v,
                offset_v: 0.0,
            },
            ChannelSettings {
                range_v: 5.0,
                offset_v: 0.0,
            },
        ],
        sample_period: Duration::from_micros(2),
        trigger_source: Channel::One,
        trigger_slope: Slope::Falling,
        trigger_level_v: range_v / 2.0,
        pretrigger_samples: 410,
    }
}

/// Sizes of the state machines on this target, kept in the image (`llvm-nm -S` shows them).
#[no_mangle]
#[used]
pub static STATION_SIZES: [usize; 4] = [
    core::mem::size_of::<Exp1>(),
    core::mem::size_of::<Exp2>(),
    core::mem::size_of::<Board>(),
    core::mem::size_of::<PositionStore>(),
];

/// The main loop of a board: poll both experiments at the times they ask for (`polls` = 0: forever).
fn main_loop(polls: u32) -> Option<u32> {
    let mut io = board()?;
    let mut io2 = board()?;
    let c1 = Exp1Config {
        cycles: black_box(10),
        mechanical_per_cycle: 5,
        electrical_per_cycle: 5,
        additional_ops: 0,
        load_on: Duration::from_millis(130),
        cooldown: Duration::from_secs(90),
    };
    let c2 = Exp2Config {
        cycles: black_box(10_000),
        record_every: 50,
        resistance_every: 50,
        load_on: Duration::from_millis(130),
        cooldown: Duration::from_secs(1),
        max_random_delay: Duration::from_millis(20),
    };
    let s1 = Exp1Setup::new(c1, profile(0.5), profile(20.0));
    let s2 = Exp2Setup::new(c2, profile(20.0), profile(0.02), black_box(7));
    let mut e1 = Exp1::new(s1, Instant::ZERO).ok()?;
    let mut e2 = Exp2::new(s2, Instant::ZERO).ok()?;
    // The campaign positions, each in two pages of flash, saved every 10 operations; a stored one
    // is resumed.
    let mut flash = Flash;
    let mut p1 = PositionStore::new(0..4096, e1.campaign_id(), 10);
    let mut p2 = PositionStore::new(4096..8192, e2.campaign_id(), 10);
    if let Ok(Some(p)) = p1.load(&mut flash) {
        e1 = Exp1::resume(s1, Instant::ZERO, &p).ok()?;
    }
    if let Ok(Some(p)) = p2.load(&mut flash) {
        e2 = Exp2::resume(s2, Instant::ZERO, &p).ok()?;
    }
    let mut n = 0u32;
    loop {
        let t = match (e1.poll_at(), e2.poll_at()) {
            (Some(a), Some(b)) => a.min(b),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => return Some(n),
        };
        let now = black_box(t);
        let _ = black_box(e1.poll(now, &mut io));
        let _ = black_box(e2.poll(now, &mut io2));
        if let Some(p) = e1.checkpoint() {
            let _ = black_box(p1.save_due(&mut flash, &p));
        }
        if let Some(p) = e2.checkpoint() {
            let _ = black_box(p2.save_due(&mut flash, &p));
        }
        n += 1;
        if polls != 0 && n >= polls {
            return Some(n);
        }
    }
}

#[cfg(target_os = "none")]
#[no_mangle]
pub extern "C" fn _start() -> ! {
    let _ = black_box(main_loop(0));
    loop {
        core::hint::spin_loop();
    }
}

#[cfg(target_os = "none")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    let n = main_loop(1_000).unwrap_or(0);
    println!(
        "{n} polls; size_of Exp1 = {} B, Exp2 = {} B, Io = {} B, PositionStore = {} B (host, {}-bit)",
        STATION_SIZES[0],
        STATION_SIZES[1],
        STATION_SIZES[2],
        STATION_SIZES[3],
        usize::BITS
    );
}
