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
use stm32f4xx_hal::gpio::PinState;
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
    let solenoid = gpioa.pa8.into_push_pull_output_in_state(PinState::Low);
    let load = gpiob.pb10.into_push_pull_output_in_state(PinState::Low);
    let change_over = gpiob.pb4.into_push_pull_output_in_state(PinState::Low);
    let probe = gpiob.pb5.into_push_pull_output_in_state(PinState::Low);
    let mut watchdog = IndependentWatchdog::new(dp.IWDG);
    watchdog.start(4_000.millis());
    sleep::keep_watchdog(watchdog);
    timer::start(dp.TIM2, &mut rcc);
    let mut syscfg = dp.SYSCFG.constrain(&mut rcc);
    let mut exti = dp.EXTI;
    inputs::start(
        inputs::Pins {
            contact: gpiob.pb3.into_pull_down_input(),
            button: gpioc.pc13.into_floating_input(),
            estop: gpioa.pa4.into_pull_up_input(),
        },
        &mut syscfg,
        &mut exti,
    );
    defmt::info!("nucleo-f446re: outputs off, clock running");
    let serial = dp
        .USART2
        .serial((gpioa.pa2, gpioa.pa3), 115_200.bps(), &mut rcc)
        .unwrap();
    let (tx, rx) = serial.split();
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
    let bus = bus::bitbang(
        bus::Lines {
            dio: [
                gpioc
                    .pc0
                    .into_open_drain_output_in_state(PinState::High)
                    .erase(),
                gpioc
                    .pc1
                    .into_open_drain_output_in_state(PinState::High)
                    .erase(),
                gpioc
                    .pc2
                    .into_open_drain_output_in_state(PinState::High)
                    .erase(),
                gpioc
                    .pc3
                    .into_open_drain_output_in_state(PinState::High)
                    .erase(),
                gpioc
                    .pc4
                    .into_open_drain_output_in_state(PinState::High)
                    .erase(),
                gpioc
                    .pc5
                    .into_open_drain_output_in_state(PinState::High)
                    .erase(),
                gpioc
                    .pc6
                    .into_open_drain_output_in_state(PinState::High)
                    .erase(),
                gpioc
                    .pc7
                    .into_open_drain_output_in_state(PinState::High)
                    .erase(),
            ],
            eoi: gpiob
                .pb12
                .into_open_drain_output_in_state(PinState::High)
                .erase(),
            dav: gpiob
                .pb13
                .into_open_drain_output_in_state(PinState::High)
                .erase(),
            nrfd: gpiob
                .pb14
                .into_open_drain_output_in_state(PinState::High)
                .erase(),
            ndac: gpiob
                .pb15
                .into_open_drain_output_in_state(PinState::High)
                .erase(),
            ifc: gpiob
                .pb1
                .into_open_drain_output_in_state(PinState::High)
                .erase(),
            srq: gpiob
                .pb2
                .into_open_drain_output_in_state(PinState::High)
                .erase(),
            atn: gpioc
                .pc8
                .into_open_drain_output_in_state(PinState::High)
                .erase(),
            ren: gpioc
                .pc9
                .into_open_drain_output_in_state(PinState::High)
                .erase(),
        },
        gpioc.pc10.into_push_pull_output_in_state(PinState::Low),
    );
    let outputs = Outputs::new(
        Stage::active_high(solenoid),
        Stage::active_high(load),
        Stage::active_high(change_over),
        Stage::active_high(probe),
    )
    .unwrap();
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
