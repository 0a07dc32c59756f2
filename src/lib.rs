//! The host side of the contact test station: campaign files, running simulated campaigns and writing
//! their results. The `station` binary (src/main.rs) is a thin command line over this library.
//!
//! - [`campaign`]: the campaign file format, parsed and validated with errors that name file, line and key.
//! - [`run`]: runs a campaign on the simulated station (`station_sim::runner`) and writes the results.
//! - [`rows`]: firmware records and rig truth to result-file rows.
//! - [`output`]: the result files (CSV, JSON), written as the campaign runs.
//! - [`plots`]: SVG plots of the results.
//! - [`model_report`]: `station model-report`, every thesis figure of docs/model.md over independent seeds.
//! - [`rocker`]: `station rocker`, the rocker-switch dynamics model (chapter 4) on switch files.
//! - [`outdir`]: the output directory: one run at a time (a lock), no stale results (`--replace`),
//!   never a file the station did not write removed or overwritten.
//! - [`marker`]: the output directory's marker, the files a command wrote there.
//! - [`path_error`]: I/O errors that name their path.
//! - [`console`]: terminal output that survives a closed standard output (`| head`).
//! - [`exit`]: the exit codes.
//! - [`stop`]: SIGINT and SIGTERM as the operator stop of a run.
//! - [`show`]: numbers and user text in messages (cut to a readable length, control characters escaped).
//! - [`firmware_target`]: `station run --firmware`, where the firmware runs (in process, QEMU, a real MCU
//!   over the remote HAL link): the choice, the connection to the board and the board's own measurements.
//! - [`hardware`]: `station run --hardware`, the firmware in real time through a Prologix adapter.
//! - [`gateway`]: `station gateway`, a Prologix-compatible GP-IB gateway in front of the simulated bench.
//! - [`input`]: reading input files safely (regular file, size cap, no hang on a FIFO; UTF-8).
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod aggregate;
pub mod board_run;
pub mod campaign;
pub mod checkpoint;
pub mod console;
pub mod exit;
pub mod firmware_target;
pub mod gateway;
pub mod hardware;
pub mod input;
pub mod life;
pub mod live;
pub mod marker;
pub mod model_report;
pub mod outdir;
pub mod output;
pub mod path_error;
pub mod plots;
pub mod resume;
pub mod rocker;
pub mod rows;
pub mod run;
pub mod show;
pub mod stop;
pub mod summary;
pub mod sweep;
pub mod tally;
