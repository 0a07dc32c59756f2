//! The CMSDK APB UART0 of the MPS2 boards (0x4000_4000), polled, as `embedded_io::Read + Write`.
//! QEMU's model holds one received byte at a time and stops taking bytes from the host until it
//! is read, so nothing is lost however slowly the firmware reads. The receiver waits with `wfi`
//! for the receive interrupt instead of spinning on the status register: an emulator then gets to
//! deliver the next byte at once (a spinning vCPU starves QEMU's I/O thread, about 1 ms a byte).

use core::convert::Infallible;

const BASE: usize = 0x4000_4000;
const DATA: usize = BASE;
const STATE: usize = BASE + 0x04;
const CTRL: usize = BASE + 0x08;
const INTCLEAR: usize = BASE + 0x0C;
const BAUDDIV: usize = BASE + 0x10;
const RX_INT_EN: u32 = 1 << 3;
/// UART0's receive interrupt on the MPS2 AN385/AN386 images.
pub const RX_IRQ: u16 = 0;
const TX_FULL: u32 = 1 << 0;
const RX_FULL: u32 = 1 << 1;

fn read(reg: usize) -> u32 {
    // SAFETY: a register of the UART, which this driver alone uses.
    #[allow(unsafe_code)]
    unsafe {
        core::ptr::read_volatile(reg as *const u32)
    }
}

fn write(reg: usize, v: u32) {
    // SAFETY: as in `read`.
    #[allow(unsafe_code)]
    unsafe {
        core::ptr::write_volatile(reg as *mut u32, v)
    }
}

/// UART0, transmitter and receiver enabled.
pub struct Uart0(());

impl Uart0 {
    /// Enables UART0 (the baud divider matters only on the FPGA board: 25 MHz / 217 = 115 200).
    pub fn init() -> Self {
        write(BAUDDIV, 217);
        write(CTRL, 0b11 | RX_INT_EN);
        // SAFETY: unmasking an interrupt whose handler (`DefaultHandler`) only clears it.
        #[allow(unsafe_code)]
        unsafe {
            cortex_m::peripheral::NVIC::unmask(Irq(RX_IRQ));
        }
        Uart0(())
    }

    /// Clears the receive interrupt (from its handler).
    pub fn clear_rx_interrupt() {
        write(INTCLEAR, 1 << 1);
    }
}

impl embedded_io::ErrorType for Uart0 {
    type Error = Infallible;
}

impl embedded_io::Read for Uart0 {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Infallible> {
        if buf.is_empty() {
            return Ok(0);
        }
        while read(STATE) & RX_FULL == 0 {
            // A byte arriving between the check and the `wfi` pends the interrupt, which ends it.
            cortex_m::asm::wfi();
        }
        let mut n = 0;
        while n < buf.len() && read(STATE) & RX_FULL != 0 {
            buf[n] = read(DATA) as u8;
            n += 1;
        }
        Ok(n)
    }
}

impl embedded_io::Write for Uart0 {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Infallible> {
        for &b in buf {
            while read(STATE) & TX_FULL != 0 {}
            write(DATA, b as u32);
        }
        Ok(buf.len())
    }
    fn flush(&mut self) -> Result<(), Infallible> {
        Ok(())
    }
}

/// An interrupt number for the NVIC.
#[derive(Clone, Copy)]
struct Irq(u16);

// SAFETY: the number is one of the MPS2 image's interrupts.
#[allow(unsafe_code)]
unsafe impl cortex_m::interrupt::InterruptNumber for Irq {
    fn number(self) -> u16 {
        self.0
    }
}
