//! The station firmware on an STM32 Nucleo-F446RE, driving a real rig with the board's own
//! peripherals (pin map and wiring: docs/boards/nucleo-f446re.md). The host sends the campaign
//! over the ST-LINK's virtual COM port (`station run FILE --firmware serial:/dev/ttyACM0
//! --board-peripherals`); records and beats go back, the operator's stop comes in.
//!
//! At reset every output pin is an input (high impedance) and the driver stages' pull-downs hold
//! the solenoid and relays off; the first thing `main` does is write each output low and only
//! then make it an output. When a campaign ends (finished, stopped, faulted or the link lost)
//! every output is off; the board then resets itself and waits for the host again: a campaign
//! interrupted by a lost link or a power cut resumes from its position in flash.
#![no_std]
#![no_main]
#![deny(unsafe_code)]

mod bus;
mod flash;
mod inputs;
mod sleep;
mod timer;
mod vcp;

use core::cell::RefCell;
use defmt_rtt as _;
use panic_probe as _;
use static_cell::StaticCell;
use station_board::contact::ContactInput;
use station_board::force::{Calibration, LoadCell};
use station_board::link::{BoardLink, LinkSink, READ_TIMEOUT_MS};
use station_board::outputs::Stage;
use station_board::position::NvPosition;
use station_board::session;
use station_core::board::Io;
use station_core::machine::Machine;
use station_core::safety::Outputs;
use station_time::Duration;
use stm32f4xx_hal::flash::LockedFlash;
use stm32f4xx_hal::gpio::{Output, PinState, PA6, PA8, PB10, PB5};
use stm32f4xx_hal::pac;
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::rcc::Config;
use stm32f4xx_hal::watchdog::IndependentWatchdog;

/// The GP-IB address of the DL1080.
const RECORDER_ADDRESS: u8 = 5;
/// Positions saved every this many operations.
const SAVE_EVERY: u32 = 10;
/// The load cell's calibration (tare and span of the HX711 at gain 128: set for each cell).
const LOAD_CELL: Calibration = Calibration {
    zero: 0,
    newtons_per_count: 1.0e-5,
};

/// A bus line: the pin in open drain, released (high).
#[cfg(feature = "gpib-bitbang")]
macro_rules! od {
    ($p:expr) => {
        $p.into_open_drain_output_in_state(PinState::High).erase()
    };
}

/// The bit-bang option's 16 lines (open drain, released) and TE (low: listening), from the
/// split GPIOB and GPIOC.
#[cfg(feature = "gpib-bitbang")]
macro_rules! bitbang_bus {
    ($b:ident, $c:ident) => {{
        bus::bitbang(
            bus::Lines {
                dio: [
                    od!($c.pc0),
                    od!($c.pc1),
                    od!($c.pc2),
                    od!($c.pc3),
                    od!($c.pc4),
                    od!($c.pc5),
                    od!($c.pc6),
                    od!($c.pc7),
                ],
                eoi: od!($b.pb12),
                dav: od!($b.pb13),
                nrfd: od!($b.pb14),
                ndac: od!($b.pb15),
                ifc: od!($b.pb1),
                srq: od!($b.pb2),
                atn: od!($c.pc8),
                ren: od!($c.pc9),
            },
            $c.pc10.into_push_pull_output_in_state(PinState::Low),
        )
    }};
}

#[cortex_m_rt::entry]
fn main() -> ! {
    let dp = pac::Peripherals::take().unwrap();
    let mut rcc = dp.RCC.freeze(
        Config::hse(8.MHz())
            .bypass_hse_oscillator()
            .sysclk(180.MHz()),
    );
    let gpioa = dp.GPIOA.split(&mut rcc);
    let gpiob = dp.GPIOB.split(&mut rcc);
    let gpioc = dp.GPIOC.split(&mut rcc);
    // The outputs first, each written off before it becomes an output (the safe state).
    let outputs = outputs(gpioa.pa8, gpiob.pb10, gpioa.pa6, gpiob.pb5);
    let mut watchdog = IndependentWatchdog::new(dp.IWDG);
    watchdog.start(4_000.millis());
    sleep::keep_watchdog(watchdog);
    timer::start(dp.TIM2, &mut rcc);
    let mut syscfg = dp.SYSCFG.constrain(&mut rcc);
    let mut exti = dp.EXTI;
    inputs::start(
        inputs::Pins {
            contact: gpiob.pb6.into_pull_down_input(),
            button: gpioc.pc13.into_floating_input(),
            estop: gpioa.pa4.into_pull_up_input(),
        },
        &mut syscfg,
        &mut exti,
    );
    defmt::info!("nucleo-f446re: outputs off, clock running");
    let (tx, rx) = dp
        .USART2
        .serial((gpioa.pa2, gpioa.pa3), 115_200.bps(), &mut rcc)
        .unwrap()
        .split();
    let timeout = Duration::from_millis(READ_TIMEOUT_MS as u64);
    let link = RefCell::new(BoardLink::new(vcp::Vcp::new(rx, tx, timeout)));
    let mut delay = dp.TIM5.delay_us(&mut rcc);
    let force = inputs::load_cell(
        gpioa.pa0.into_pull_up_input(),
        gpioa.pa1.into_push_pull_output(),
        &mut delay,
    );
    let force = LoadCell::new(force, LOAD_CELL, Duration::from_millis(250));
    #[cfg(feature = "gpib-prologix")]
    let bus = bus::prologix(dp.USART1, gpioa.pa9, gpioa.pa10, &mut rcc);
    #[cfg(feature = "gpib-bitbang")]
    let bus = bitbang_bus!(gpiob, gpioc);
    let address = gpib::Address::new(RECORDER_ADDRESS).unwrap();
    let mut io = Io {
        outputs,
        contact: ContactInput::new(inputs::SharedContact),
        recorder: station_core::dl1080::Dl1080::new(bus, address),
        force,
        sink: LinkSink::new(&link),
    };
    let mut nv = NvPosition::new(
        flash::Flash(LockedFlash::new(dp.FLASH)),
        flash::REGION,
        SAVE_EVERY,
    );
    session(&link, &mut io, &mut nv);
    defmt::info!("campaign over, outputs off: reset");
    cortex_m::peripheral::SCB::sys_reset()
}

/// The solenoid, load, change-over and probe outputs, each through its driver stage.
type BoardOutputs =
    Outputs<Stage<PA8<Output>>, Stage<PB10<Output>>, Stage<PA6<Output>>, Stage<PB5<Output>>>;

/// The four outputs through their driver stages, each pin written low before it becomes an
/// output, then driven off by the firmware's guard (load first).
fn outputs(solenoid: PA8, load: PB10, change_over: PA6, probe: PB5) -> BoardOutputs {
    let off = PinState::Low;
    Outputs::new(
        Stage::active_high(solenoid.into_push_pull_output_in_state(off)),
        Stage::active_high(load.into_push_pull_output_in_state(off)),
        Stage::active_high(change_over.into_push_pull_output_in_state(off)),
        Stage::active_high(probe.into_push_pull_output_in_state(off)),
    )
    .unwrap()
}

/// One campaign through the glue's session: `Hello` until a host answers, the machine built (or
/// resumed from `nv`) into a `static`, the loop, the end reported.
fn session<B: station_core::board::Board, T: embedded_io::Read + embedded_io::Write>(
    link: &RefCell<BoardLink<T>>,
    io: &mut B,
    nv: &mut NvPosition<flash::Flash>,
) {
    // The machine (about 10 KiB with its channel stores) in `.bss`.
    static SLOT: StaticCell<Option<Machine>> = StaticCell::new();
    let slot = SLOT.init(None);
    let parts = session::Parts {
        clock: &timer::CLOCK,
        edges: &sleep::EDGES,
        sleep: sleep::BoardSleep,
        host: inputs::PortHost { link },
        nv: Some(nv),
    };
    match session::run(link, "nucleo-f446re", slot, io, parts) {
        Ok(Some(end)) => defmt::info!(
            "campaign ended: {} operations, link lost: {}",
            end.beat.report.ops_done,
            end.link_lost
        ),
        Ok(None) => defmt::warn!("the board refused the campaign"),
        Err(_) => defmt::warn!("the link was lost"),
    }
}
