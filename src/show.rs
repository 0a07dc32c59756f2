//! How messages show what the user gave: numbers cut to a readable length, and text with its
//! control characters escaped, so a message never prints 309 digits or clears the terminal.
//!
//! ```
//! use contact_station::show::{escape, num};
//! assert_eq!(num(1e308), "1e308");
//! assert_eq!(num(0.1 + 0.2), "0.3");
//! assert_eq!(num(2.5), "2.5");
//! assert_eq!(escape("a\u{1b}[2Jb"), "a\\u{1b}[2Jb");
//! assert_eq!(escape("two\nlines"), "two\nlines");
//! ```
//!
//! # Contract
//! - [`num`] gives at most [`SIGNIFICANT`] significant digits; numbers from 1e-4 up to 1e15 are
//!   written plainly (`12.5`, `0.001`), others in exponent form (`1e308`, `2.5e-9`); `NaN` and
//!   `inf` as Rust writes them.
//! - [`escape`] writes every control character but the newline and the tab, and the Unicode
//!   direction overrides, as `\u{..}`; other text is unchanged.

use std::borrow::Cow;

/// The most significant digits [`num`] gives.
pub const SIGNIFICANT: usize = 12;

/// `x` with at most [`SIGNIFICANT`] significant digits, plain or in exponent form.
pub fn num(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let rounded: f64 = format!("{x:.prec$e}", prec = SIGNIFICANT - 1)
        .parse()
        .unwrap_or(x);
    let magnitude = rounded.abs();
    if (1e-4..1e15).contains(&magnitude) {
        format!("{rounded}")
    } else {
        format!("{rounded:e}")
    }
}

/// `x` as [`num`] writes it, with `.0` added when it reads as an integer (`2.0`, not `2`): how a
/// TOML float is shown.
pub fn float(x: f64) -> String {
    let s = num(x);
    if s.contains(['.', 'e', 'N', 'i']) {
        s
    } else {
        format!("{s}.0")
    }
}

/// Whether a character is escaped by [`escape`].
fn unsafe_char(c: char) -> bool {
    (c.is_control() && c != '\n' && c != '\t')
        || matches!(c, '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// `s` with its control characters (but newline and tab) and direction overrides as `\u{..}`.
pub fn escape(s: &str) -> Cow<'_, str> {
    if !s.chars().any(unsafe_char) {
        return Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        if unsafe_char(c) {
            out.push_str(&format!("\\u{{{:x}}}", c as u32));
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_cut_to_twelve_significant_digits() {
        for (x, s) in [
            (1e308, "1e308"),
            (-1e308, "-1e308"),
            (1e-300, "1e-300"),
            (5e-9, "5e-9"),
            (0.1, "0.1"),
            (0.0001, "0.0001"),
            (12.0, "12"),
            (1.0 / 3.0, "0.333333333333"),
            (123456789012.0, "123456789012"),
            (1234567890123456.0, "1.23456789012e15"),
            (5.729577951308233, "5.72957795131"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (0.0, "0"),
        ] {
            assert_eq!(num(x), s, "{x:e}");
        }
        assert_eq!(float(2.0), "2.0");
        assert_eq!(float(2.5), "2.5");
        assert_eq!(float(1e300), "1e300");
        assert_eq!(float(f64::NAN), "NaN");
        assert_eq!(float(-0.0), "-0.0");
    }

    #[test]
    fn control_characters_and_overrides_are_escaped() {
        assert_eq!(escape("plain é"), "plain é");
        assert!(matches!(escape("plain"), Cow::Borrowed(_)));
        assert_eq!(escape("\u{7}\r\u{0}\u{9b}"), "\\u{7}\\u{d}\\u{0}\\u{9b}");
        assert_eq!(escape("a\u{202e}b"), "a\\u{202e}b");
        assert_eq!(escape("tab\tnew\n"), "tab\tnew\n");
    }
}
