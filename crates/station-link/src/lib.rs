//! The remote HAL link of the contact test station: the firmware runs on a board (an emulated
//! Cortex-M under QEMU, or a real MCU on a USB serial port) while the host serves the board's
//! peripherals (pins, contact input, GP-IB bus with the DL1080, force sensor, record sink) and its
//! clock from the simulation, in virtual time.
//!
//! - [`frame`]: the frame codec, `COBS(version ++ seq ++ postcard(body) ++ crc32c) ++ 0`.
//! - [`msg`]: the requests of the board and the responses of the host; the host's first answer
//!   is the campaign's description (`station_core::spec::CampaignSpec`), from which the board
//!   builds its machine (`station_core::machine`) as the native runner does.
//! - [`board`]: the board side, `no_std` and heap-free: a client over `embedded_io`, the
//!   peripherals as calls over it, and the main loop.
//! - [`wire`]: wire forms of the firmware's fault and GP-IB error types.
//!
//! The host side is `station_sim::remote`. The protocol is documented in `docs/link.md`.
//!
//! # Contract
//! Nothing here panics on any bytes received, allocates, or blocks except in the transport's
//! `read`; every length on the wire is bounded ([`frame::MAX_FRAME`], [`msg::CHUNK`]).
#![cfg_attr(not(test), no_std)]
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod board;
pub mod frame;
pub mod msg;
pub mod wire;
