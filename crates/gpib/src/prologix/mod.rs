//! Prologix-compatible GP-IB adapters: the host-link protocol of the Prologix GPIB-ETHERNET and
//! GPIB-USB controllers and of the open AR488 adapter.
//!
//! - [`mod@line`]: the byte stream as lines (unescaped CR/LF end a line, ESC quotes the next byte, a line
//!   starting with `++` is an adapter command) and the escaping of data.
//! - [`command`]: the `++` commands, parsed and formatted.
//! - [`controller`]: a [`crate::Controller`] over such an adapter, on an embedded-io link.
//! - `link` (feature `std`): a std stream (TCP, a serial device file) as that link.
//!
//! Both sides use these: the `station gateway` server (an adapter in front of a simulated bus) parses
//! what clients send; the controller drives a real adapter by formatting the same commands.
//!
//! # Contract
//! - No heap, no panics on any input; fixed capacities are const generics.
pub mod command;
pub mod controller;
pub mod line;
#[cfg(feature = "std")]
pub mod link;
