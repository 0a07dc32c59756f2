//! The Prologix line layer: splitting the byte stream from a client into lines, and escaping data.
//!
//! A Prologix-compatible adapter reads its host link as lines. A line ends at an unescaped CR or LF;
//! ESC (27) makes the next byte literal (so data can hold CR, LF, ESC and `+`). A line whose first two
//! bytes are an unescaped `++` is an adapter command; any other non-empty line is data for the
//! addressed instrument. Empty lines (the LF of a CR LF pair) are skipped.
//!
//! ```
//! use gpib::prologix::line::{escape, Line, LineSplitter};
//! let mut split = LineSplitter::<64>::new();
//! let mut lines = Vec::new();
//! for b in b"++addr 5\r\nAR\x1b\n\n".iter().copied().chain(escape(b"+1")).chain([b'\n']) {
//!     if let Some(line) = split.push(b) {
//!         lines.push(format!("{line:?}"));
//!     }
//! }
//! assert_eq!(lines, ["Command(\"addr 5\")", "Data(\"AR\\n\")", "Data(\"+1\")"]);
//! ```
//!
//! # Contract
//! - [`LineSplitter::push`] takes any byte sequence and never panics; memory is the fixed `N` bytes.
//! - A line longer than `N` bytes (after unescaping) is dropped whole and reported once as
//!   [`Line::TooLong`] when its end arrives; the next line is read normally.
//! - An ESC as the very last byte before a connection closes is simply pending (no line).
//! - [`escape`] of any non-empty bytes followed by LF, fed to a splitter, gives back exactly those
//!   bytes as one [`Line::Data`] (property-tested): the escaped form never starts with an unescaped
//!   `++` and holds no unescaped line end.

use core::fmt;

/// The escape byte (ASCII ESC).
pub const ESC: u8 = 27;

/// One complete line from the client.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Line<'a> {
    /// An adapter command: the text after the leading `++`, as sent (not unescaped).
    Command(&'a [u8]),
    /// Data for the addressed instrument, unescaped, without its line end.
    Data(&'a [u8]),
    /// A line longer than the splitter's capacity (dropped).
    TooLong,
}

impl fmt::Debug for Line<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let text = |f: &mut fmt::Formatter<'_>, name: &str, b: &[u8]| {
            write!(f, "{name}(\"")?;
            for c in b.iter().flat_map(|c| core::ascii::escape_default(*c)) {
                write!(f, "{}", c as char)?;
            }
            write!(f, "\")")
        };
        match self {
            Line::Command(b) => text(f, "Command", b),
            Line::Data(b) => text(f, "Data", b),
            Line::TooLong => f.write_str("TooLong"),
        }
    }
}

/// Splits the client's byte stream into [`Line`]s, with a fixed capacity of `N` bytes per line.
#[derive(Clone, Debug)]
pub struct LineSplitter<const N: usize> {
    buf: [u8; N],
    len: usize,
    escape: bool,
    overflow: bool,
    /// Leading bytes that were unescaped `+` (0, 1 or 2 = a command).
    plus: u8,
    /// Any byte of this line so far (escaped bytes count: an escaped CR is data).
    started: bool,
    /// The previous push returned a line: start afresh.
    done: bool,
}

impl<const N: usize> Default for LineSplitter<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> LineSplitter<N> {
    /// An empty splitter.
    pub const fn new() -> Self {
        LineSplitter {
            buf: [0; N],
            len: 0,
            escape: false,
            overflow: false,
            plus: 0,
            started: false,
            done: false,
        }
    }

    /// Bytes of the line in progress (0 right after a line ended).
    pub fn pending(&self) -> usize {
        if self.done {
            0
        } else {
            self.len
        }
    }

    /// Forgets the line in progress.
    pub fn reset(&mut self) {
        *self = Self::new();
    }

    /// Takes one byte; returns the line it completes, if any.
    pub fn push(&mut self, b: u8) -> Option<Line<'_>> {
        if self.done {
            self.done = false;
            self.len = 0;
            self.overflow = false;
            self.plus = 0;
            self.started = false;
        }
        if self.escape {
            self.escape = false;
            self.store(b);
            return None;
        }
        match b {
            ESC => {
                self.escape = true;
                self.started = true;
                None
            }
            b'\r' | b'\n' => self.end(),
            _ => {
                if b == b'+' && self.len == usize::from(self.plus) && self.plus < 2 {
                    self.plus += 1;
                }
                self.store(b);
                None
            }
        }
    }

    fn store(&mut self, b: u8) {
        self.started = true;
        if self.len < N {
            self.buf[self.len] = b;
            self.len += 1;
        } else {
            self.overflow = true;
        }
    }

    fn end(&mut self) -> Option<Line<'_>> {
        if !self.started {
            return None;
        }
        self.done = true;
        if self.overflow {
            return Some(Line::TooLong);
        }
        let text = &self.buf[..self.len];
        if self.plus == 2 {
            Some(Line::Command(&text[2..]))
        } else {
            Some(Line::Data(text))
        }
    }
}

/// True for the bytes that need an ESC before them in data sent to an adapter.
pub const fn needs_escape(b: u8) -> bool {
    matches!(b, b'\r' | b'\n' | ESC | b'+')
}

/// The bytes of `data` with an ESC before every CR, LF, ESC and `+` (without a line end).
pub fn escape(data: &[u8]) -> Escape<'_> {
    Escape {
        data,
        pos: 0,
        pending: None,
    }
}

/// How many bytes [`escape`] gives for `data`.
pub fn escaped_len(data: &[u8]) -> usize {
    data.len() + data.iter().filter(|b| needs_escape(**b)).count()
}

/// The iterator of [`escape`].
#[derive(Clone, Debug)]
pub struct Escape<'a> {
    data: &'a [u8],
    pos: usize,
    pending: Option<u8>,
}

impl Iterator for Escape<'_> {
    type Item = u8;
    fn next(&mut self) -> Option<u8> {
        if let Some(b) = self.pending.take() {
            return Some(b);
        }
        let b = *self.data.get(self.pos)?;
        self.pos += 1;
        if needs_escape(b) {
            self.pending = Some(b);
            Some(ESC)
        } else {
            Some(b)
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::{format, string::String, vec, vec::Vec};

    fn lines(input: &[u8]) -> Vec<String> {
        let mut s = LineSplitter::<16>::new();
        input
            .iter()
            .filter_map(|b| s.push(*b).map(|l| format!("{l:?}")))
            .collect()
    }

    #[test]
    fn commands_data_and_blank_lines() {
        assert_eq!(
            lines(b"++ver\r\n\r\n*IDN?\n+x\n"),
            ["Command(\"ver\")", "Data(\"*IDN?\")", "Data(\"+x\")"]
        );
    }

    #[test]
    fn escaped_plus_is_data_and_escaped_newline_is_kept() {
        assert_eq!(lines(b"\x1b++ver\n"), ["Data(\"++ver\")"]);
        assert_eq!(lines(b"+\x1b+ver\n"), ["Data(\"++ver\")"]);
        assert_eq!(lines(b"\x1b\n\n"), ["Data(\"\\n\")"]);
        assert_eq!(lines(b"\x1b\x1b\n"), ["Data(\"\\x1b\")"]);
    }

    #[test]
    fn an_overlong_line_is_dropped_and_the_next_one_read() {
        let mut input = vec![b'A'; 40];
        input.extend_from_slice(b"\n++ver\n");
        assert_eq!(lines(&input), ["TooLong", "Command(\"ver\")"]);
        // exactly the capacity fits
        let mut input = vec![b'B'; 16];
        input.push(b'\n');
        assert_eq!(lines(&input).len(), 1);
        assert_ne!(lines(&input)[0], "TooLong");
    }

    #[test]
    fn escape_marks_the_four_special_bytes() {
        let e: Vec<u8> = escape(b"a+\r\n\x1bz").collect();
        assert_eq!(e, b"a\x1b+\x1b\r\x1b\n\x1b\x1bz");
        assert_eq!(escaped_len(b"a+\r\n\x1bz"), e.len());
    }
}
