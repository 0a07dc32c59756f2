//! The host side of the contact test station: campaign files, running simulated campaigns and writing
//! their results. The `station` binary (src/main.rs) is a thin command line over this library.
//!
//! - [`campaign`]: the campaign file format, parsed and validated with errors that name file, line and key.
//! - [`plots`]: SVG plots of the results.
//! - [`output`]: the result files (CSV, JSON), written as the campaign runs.
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod campaign;
pub mod output;
pub mod plots;
