//! The board glue of the contact test station: `station_core`'s firmware on a microcontroller's
//! own peripherals, written against embedded-hal 1.0 and embedded-storage so that one code runs
//! on any board and, in host tests, on the simulated rig.
//!
//! | part | module | on the board |
//! |---|---|---|
//! | solenoid, load, change-over and probe outputs | [`outputs`] | GPIOs through MOSFET and relay driver stages, de-energised at reset |
//! | contact-status input | [`contact`] | a GPIO, its EXTI interrupt timestamped by the clock |
//! | the clock | [`clock`] | a 32-bit timer and its half-period interrupt: a 64-bit monotonic `Instant` |
//! | the static load cell | [`force`] | an HX711 through the `hx711` crate |
//! | GP-IB | `gpib_uart` (feature `prologix`), `gpib_pins` (feature `bitbang`) | a UART to a Prologix or AR488 adapter, or 16 GPIOs through SN75160B/SN75161B |
//! | the campaign position | [`position`] | two sectors of the MCU's flash (`NorFlash`) |
//! | the host link | [`link`] | the campaign's start, its records and the operator's stop over the ST-LINK's virtual COM port |
//! | the main loop | [`station`], [`session`] | polls the machine, sleeps until its wake or a contact edge, saves the position |
//!
//! `host` (feature `std`) is the host's end of the link; `sim` (feature `sim`) the simulated
//! board the host tests run this glue on, byte for byte the native run.
//!
//! # Contract
//! - `no_std`, no heap, no `unsafe`; nothing here reads a clock but through [`clock::Clock`].
//! - Every fault, operator stop and lost link ends with every output de-energised (the
//!   firmware's `Outputs` drive them, load first, in the poll that sees it).
#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod clock;
pub mod contact;
pub mod force;
#[cfg(feature = "bitbang")]
pub mod gpib_pins;
#[cfg(feature = "prologix")]
pub mod gpib_uart;
#[cfg(feature = "std")]
pub mod host;
pub mod link;
pub mod outputs;
pub mod position;
pub mod session;
#[cfg(feature = "sim")]
pub mod sim;
pub mod station;
