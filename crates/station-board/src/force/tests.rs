use super::*;
use std::cell::RefCell;
use std::rc::Rc;

/// A simulated HX711: a conversion of `counts` is ready while `ready`; the driver clocks it out
/// on PD_SCK, MSB first, and the extra pulses select the next conversion's gain.
#[derive(Default)]
struct Chip {
    counts: i32,
    ready: bool,
    sck: bool,
    pulses: u32,
    shifted: u32,
    powered_down: bool,
}

#[derive(Clone, Default)]
struct Shared(Rc<RefCell<Chip>>);

struct Dout(Shared);
struct Sck(Shared);
struct NoDelay;

impl embedded_hal::delay::DelayNs for NoDelay {
    fn delay_ns(&mut self, _ns: u32) {}
}
impl embedded_hal::digital::ErrorType for Dout {
    type Error = core::convert::Infallible;
}
impl embedded_hal::digital::InputPin for Dout {
    fn is_high(&mut self) -> Result<bool, Self::Error> {
        let c = self.0 .0.borrow();
        if c.pulses == 0 {
            return Ok(!c.ready);
        }
        // After the n-th rising edge DOUT shows bit 24 - n.
        let bit = 24u32.saturating_sub(c.pulses);
        Ok(c.pulses <= 24 && (c.counts as u32 >> bit) & 1 == 1)
    }
    fn is_low(&mut self) -> Result<bool, Self::Error> {
        self.is_high().map(|h| !h)
    }
}
impl embedded_hal::digital::ErrorType for Sck {
    type Error = core::convert::Infallible;
}
impl embedded_hal::digital::OutputPin for Sck {
    fn set_high(&mut self) -> Result<(), Self::Error> {
        let mut c = self.0 .0.borrow_mut();
        if c.pulses == 0 && !c.ready {
            // PD_SCK held high with no read going on: power-down.
            c.powered_down = true;
        } else if !c.sck {
            c.pulses += 1;
        }
        c.sck = true;
        Ok(())
    }
    fn set_low(&mut self) -> Result<(), Self::Error> {
        let mut c = self.0 .0.borrow_mut();
        c.sck = false;
        if c.powered_down {
            // Power-up starts a conversion (of an empty cell).
            c.powered_down = false;
            c.ready = true;
            c.counts = 0;
        } else if c.pulses >= 25 {
            // The conversion has been read (and the gain set): the next is not ready yet.
            c.shifted += 1;
            c.pulses = 0;
            c.ready = false;
        }
        Ok(())
    }
}

fn cell(chip: &Shared, cal: Calibration) -> LoadCell<hx711::Hx711<NoDelay, Dout, Sck>> {
    let adc = hx711::Hx711::new(NoDelay, Dout(chip.clone()), Sck(chip.clone())).unwrap();
    LoadCell::new(adc, cal, Duration::from_millis(250))
}

fn convert(chip: &Shared, counts: i32) {
    let mut c = chip.0.borrow_mut();
    c.counts = counts & 0x00ff_ffff;
    c.ready = true;
}

#[test]
fn a_ready_conversion_is_read_through_the_hx711_driver_and_scaled() {
    let chip = Shared::default();
    let cal = Calibration {
        zero: -12_000,
        newtons_per_count: 2.5e-5,
    };
    let mut cell = cell(&chip, cal);
    assert_eq!(cell.read_force(Instant::ZERO), Err(nb::Error::WouldBlock));
    // 2.7 N on the cell: 108 000 counts above the zero.
    convert(&chip, 96_000);
    let n = cell.read_force(Instant::from_millis(12)).unwrap();
    assert!((n - 2.7).abs() < 1e-5, "{n}");
    // The driver read one conversion when it set the chip up, this is the second.
    assert_eq!(chip.0.borrow().shifted, 2);
    // The next one is not ready until the chip says so; a negative reading keeps its sign.
    assert_eq!(
        cell.read_force(Instant::from_millis(13)),
        Err(nb::Error::WouldBlock)
    );
    convert(&chip, -40_000);
    let n = cell.read_force(Instant::from_millis(113)).unwrap();
    assert!((n - (-0.7)).abs() < 1e-5, "{n}");
}

#[test]
fn a_silent_hx711_is_no_response_after_the_timeout_from_the_first_ask() {
    let chip = Shared::default();
    let cal = Calibration {
        zero: 0,
        newtons_per_count: 1e-5,
    };
    let mut cell = cell(&chip, cal);
    let t0 = Instant::from_millis(5_000);
    assert_eq!(cell.read_force(t0), Err(nb::Error::WouldBlock));
    assert_eq!(
        cell.read_force(t0 + Duration::from_millis(250)),
        Err(nb::Error::WouldBlock)
    );
    assert_eq!(
        cell.read_force(t0 + Duration::from_millis(251)),
        Err(nb::Error::Other(ErrorKind::NoResponse))
    );
    // A new reading starts its own timeout.
    assert_eq!(
        cell.read_force(t0 + Duration::from_millis(300)),
        Err(nb::Error::WouldBlock)
    );
    convert(&chip, 270_000);
    let n = cell.read_force(t0 + Duration::from_millis(400)).unwrap();
    assert!((n - 2.7).abs() < 1e-5);
}

#[test]
fn calibration_covers_the_whole_24_bit_range() {
    let cal = Calibration {
        zero: -8_388_608,
        newtons_per_count: 1.0,
    };
    assert_eq!(cal.newtons(8_388_607), 16_777_215.0);
}
