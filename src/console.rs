//! The terminal side of the CLI: lines on standard output and standard error that never panic.
//!
//! `println!` and `eprintln!` panic when the stream is gone (`station run --table | head -2`, or
//! `station check FILE > /dev/full`). The CLI writes through [`outln!`](crate::outln) and
//! [`errln!`](crate::errln) (or the [`Stdout`] writer) instead.
//!
//! ```
//! contact_station::outln!("{} operations", 20);
//! assert!(contact_station::console::stdout_failure().is_none());
//! ```
//!
//! # Contract
//! - A write to standard output that fails drops that line and every later one; the program goes on
//!   (a campaign still writes all its result files).
//! - A broken pipe (the reader went away, as `head` does) is the reader's choice, not an error: it is
//!   dropped silently. Any other failure is kept and [`stdout_failure`] returns it, for the CLI to
//!   report once at the end (exit code 1).
//! - Standard error is best effort: when it fails there is nowhere left to report, so it is ignored.
//! - Control characters (but newline and tab) in what is written to either stream are escaped
//!   ([`crate::show::escape`]): a file name or value quoted in a message cannot clear the terminal.

use std::fmt;
use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

static STDOUT_GONE: AtomicBool = AtomicBool::new(false);
static STDOUT_FAILURE: Mutex<Option<io::Error>> = Mutex::new(None);

/// Writes formatted text to standard output, following the module's contract. Prefer [`outln!`](crate::outln).
pub fn out(args: fmt::Arguments<'_>) {
    if STDOUT_GONE.load(Ordering::Relaxed) {
        return;
    }
    let text = args.to_string();
    let mut lock = io::stdout().lock();
    let written = lock
        .write_all(crate::show::escape(&text).as_bytes())
        .and_then(|()| lock.flush());
    if let Err(e) = written {
        STDOUT_GONE.store(true, Ordering::Relaxed);
        if e.kind() != io::ErrorKind::BrokenPipe {
            if let Ok(mut f) = STDOUT_FAILURE.lock() {
                f.get_or_insert(e);
            }
        }
    }
}

/// Writes formatted text to standard error, ignoring failure. Prefer [`errln!`](crate::errln).
pub fn err(args: fmt::Arguments<'_>) {
    let text = args.to_string();
    let _ = io::stderr()
        .lock()
        .write_all(crate::show::escape(&text).as_bytes());
}

/// Flushes standard output and takes the first failure that was not a broken pipe, if any.
pub fn stdout_failure() -> Option<io::Error> {
    if !STDOUT_GONE.load(Ordering::Relaxed) {
        out(format_args!(""));
    }
    STDOUT_FAILURE.lock().ok().and_then(|mut f| f.take())
}

/// An [`io::Write`] onto standard output that follows the module's contract (it never fails).
#[derive(Clone, Copy, Debug, Default)]
pub struct Stdout;

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        out(format_args!("{}", String::from_utf8_lossy(buf)));
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Like `println!`, onto standard output, without panicking (see [`console`](crate::console)).
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::console::out(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// Like `eprintln!`, onto standard error, without panicking (see [`console`](crate::console)).
#[macro_export]
macro_rules! errln {
    ($($arg:tt)*) => {
        $crate::console::err(format_args!("{}\n", format_args!($($arg)*)))
    };
}
