//! Helpers shared by the end-to-end tests of the `station` binary (`tests/cli*.rs`,
//! `tests/rocker_cli.rs`): each test file uses some of them.
#![allow(dead_code)]

pub mod truth;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `station` binary under test.
pub fn station() -> Command {
    Command::new(env!("CARGO_BIN_EXE_station"))
}

/// Runs `station` with `args` to its end.
pub fn output(args: &[&str]) -> Output {
    station().args(args).output().expect("station binary runs")
}

/// A fresh, empty scratch directory `station-<suite>-<pid>-<name>` under the system's temp dir.
pub fn scratch(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("station-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The project's top directory.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A shipped campaign file, by name.
pub fn campaign(name: &str) -> String {
    root().join("campaigns").join(name).display().to_string()
}

/// Standard error of a finished run, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
