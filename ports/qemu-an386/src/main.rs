//! The station firmware on QEMU's `mps2-an386` (Cortex-M4F): station-core's Experiment 1 / 2 state
//! machines, unchanged, polled by `station_link::board::run`, with every peripheral (pins, contact
//! input, GP-IB, load cell, record sink) and the clock served by the host over UART0.
//!
//! ```text
//! cd ports/qemu-an386 && cargo build --release
//! station run campaigns/ci-short.toml --firmware qemu   # starts QEMU with this image
//! ```
//!
//! What the board port itself provides is small: the UART as `embedded_io::Read + Write`, a tick
//! counter for the measurements (SysTick, extended to 64 bits), the painted-stack peak, and the exit
//! (semihosting, so QEMU ends with the firmware's status). See docs/porting.md.
#![no_std]
#![no_main]

use core::cell::RefCell;
use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::debug;
use static_cell::ConstStaticCell;
use station_core::capture::{Stores, SAMPLES};
use station_link::board::{self, Client, Link, Probe};
use station_core::machine::Machine;

mod uart;

/// The core clock of the MPS2 FPGA images (and of QEMU's model of them).
const CORE_HZ: u32 = 25_000_000;

static WRAPS: AtomicU32 = AtomicU32::new(0);

/// The two channel stores of the machine (8 KiB), taken once by `main`.
static STORES: ConstStaticCell<Stores> = ConstStaticCell::new([[0; SAMPLES]; 2]);

#[exception]
unsafe fn DefaultHandler(_irq: i16) {
    // The only interrupt enabled: UART0 received a byte (the main loop reads it).
    uart::Uart0::clear_rx_interrupt();
}

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

/// SysTick as a 64-bit up-counter, the painted stack and the static RAM.
struct An386Probe;

impl Probe for An386Probe {
    fn tick_hz(&self) -> u32 {
        CORE_HZ
    }
    fn ticks(&mut self) -> u64 {
        loop {
            let w0 = WRAPS.load(Ordering::Relaxed);
            let cvr = cortex_m::peripheral::SYST::get_current();
            let w1 = WRAPS.load(Ordering::Relaxed);
            // A wrap between the reads: read again (the exception has run by now).
            if w0 == w1 {
                return ((w0 as u64) << 24) | (0x00FF_FFFF - cvr as u64);
            }
        }
    }
    fn stack_peak(&mut self) -> u32 {
        stack::peak()
    }
    fn static_ram(&self) -> u32 {
        stack::static_ram()
    }
    fn restart_stack_peak(&mut self) {
        stack::repaint();
    }
}

mod stack {
    //! The painted stack (cortex-m-rt's `paint-stack`: 0xCCCC_CCCC from `_stack_end` up to
    //! `_stack_start` before `main`).
    extern "C" {
        static _stack_start: u32;
        static _stack_end: u32;
        static __sdata: u32;
    }

    /// Bytes of stack used at most so far.
    pub fn peak() -> u32 {
        // SAFETY: the symbols are the linker's bounds of the stack region, word aligned; reading
        // the words between them (volatile, the stack is live above the lowest touched word) is
        // reading RAM we own.
        #[allow(unsafe_code)]
        unsafe {
            let top = core::ptr::addr_of!(_stack_start) as usize;
            let mut p = core::ptr::addr_of!(_stack_end) as usize;
            while p < top && core::ptr::read_volatile(p as *const u32) == 0xCCCC_CCCC {
                p += 4;
            }
            (top - p) as u32
        }
    }

    /// Paints the stack below the live part again (64 bytes of margin under the stack pointer).
    pub fn repaint() {
        let sp = cortex_m::register::msp::read() as usize - 64;
        // SAFETY: the words from `_stack_end` up to below the stack pointer are unused stack; an
        // interrupt taken meanwhile uses and frees its own frame before painting goes on.
        #[allow(unsafe_code)]
        unsafe {
            let mut p = core::ptr::addr_of!(_stack_end) as usize;
            while p < sp {
                core::ptr::write_volatile(p as *mut u32, 0xCCCC_CCCC);
                p += 4;
            }
        }
    }

    /// `.data` + `.bss` (everything below the stack region).
    pub fn static_ram() -> u32 {
        (core::ptr::addr_of!(_stack_end) as usize - core::ptr::addr_of!(__sdata) as usize) as u32
    }
}

#[entry]
fn main() -> ! {
    let Some(mut cp) = cortex_m::Peripherals::take() else {
        exit(false)
    };
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(0x00FF_FFFF);
    cp.SYST.clear_current();
    cp.SYST.enable_interrupt();
    cp.SYST.enable_counter();
    let Some(link) = link() else { exit(false) };
    // The machine and its channel stores live in .bss, not on the stack. The stores are a
    // constant-initialised static (zeros, in .bss), so they are never built on the stack.
    let Some(slot) = cortex_m::singleton!(: Option<Machine<&'static mut Stores>> = None) else {
        exit(false)
    };
    let Some(stores) = STORES.try_take() else {
        exit(false)
    };
    let ok = board::run_with_stores(link, "qemu mps2-an386 (Cortex-M4F)", slot, stores).is_ok();
    exit(ok)
}

/// The link client, in `.bss` (once). Not inlined: the temporaries of its construction (a frame
/// buffer's worth) are in this frame, gone before the firmware runs, not in `main`'s.
#[inline(never)]
fn link() -> Option<&'static mut Link<uart::Uart0, An386Probe>> {
    cortex_m::singleton!(: Link<uart::Uart0, An386Probe> =
        RefCell::new(Client::new(uart::Uart0::init(), An386Probe)))
}

fn exit(ok: bool) -> ! {
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // Nothing in the firmware panics on its own; should something, QEMU ends with status 1.
    exit(false)
}
