//! Typing campaign values: the checks, not serde, decide what type a key takes, so every type error
//! names the file, line and column, the key, the expected type and the allowed range.
//!
//! The raw campaign tables hold each key as a [`Val`] (any TOML value, with its span); [`Ctx`] turns
//! one into the type the key needs, or into a [`CampaignError`] such as
//!
//! ```text
//! c.toml:3:10: key `sequence.cycles`: expected an integer (allowed 1 to 1000000), found float 2.5
//! ```
//!
//! # Contract
//! - Deserialising a [`Val`] never fails on its type; a sub-table given as something else fails
//!   with a message that names the table ([`Tab`], [`FaultList`]).
//! - Values quoted in messages are cut to [`SHOW_CHARS`] characters with an ellipsis ([`short`]);
//!   numbers to 12 significant digits ([`crate::show::num`]), a float written so it reads as one
//!   (`float 2.0`).
//! - Positions are 1-based lines and columns (in characters); a span outside the text or inside a
//!   character is clamped, never a panic.

use super::CampaignError;
use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use std::fmt;
use std::marker::PhantomData;
use std::ops::Range;
use toml::Spanned;

/// The most characters of a value a message quotes.
pub const SHOW_CHARS: usize = 40;

/// `s`, cut to [`SHOW_CHARS`] characters with an ellipsis when longer.
pub fn short(s: &str) -> String {
    match s.char_indices().nth(SHOW_CHARS) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

/// Any TOML value, as written.
#[derive(Clone, Debug, PartialEq)]
pub enum Val {
    /// An integer.
    Int(i64),
    /// A float.
    Float(f64),
    /// A string.
    Str(String),
    /// A boolean.
    Bool(bool),
    /// An array, each element with its span.
    Array(Vec<Spanned<Val>>),
    /// A table (inline or not); its contents are not kept.
    Table,
    /// A date and/or time.
    Datetime,
}

impl fmt::Display for Val {
    /// What a message says was found: `integer 3`, `string "abc…"`, `array of 2 values`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Val::Int(x) => write!(f, "integer {x}"),
            Val::Float(x) => write!(f, "float {}", crate::show::float(*x)),
            Val::Str(s) => write!(f, "string \"{}\"", short(s)),
            Val::Bool(b) => write!(f, "boolean {b}"),
            Val::Array(v) if v.len() == 1 => write!(f, "array of 1 value"),
            Val::Array(v) => write!(f, "array of {} values", v.len()),
            Val::Table => write!(f, "table"),
            Val::Datetime => write!(f, "date-time"),
        }
    }
}

/// The key toml uses for a date-time, seen as a map.
const TOML_DATETIME: &str = "$__toml_private_datetime";

impl<'de> Deserialize<'de> for Val {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Val;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("any TOML value")
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> Result<Val, E> {
                Ok(Val::Bool(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Val, E> {
                Ok(Val::Int(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Val, E> {
                // TOML integers are i64; toml hands a larger literal over as u64 or i128.
                i64::try_from(v)
                    .map(Val::Int)
                    .map_err(|_| E::custom("number too large"))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Val, E> {
                Ok(Val::Float(v))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Val, E> {
                Ok(Val::Str(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Val, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element::<Spanned<Val>>()? {
                    v.push(x);
                }
                Ok(Val::Array(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Val, A::Error> {
                let mut datetime = false;
                while let Some(k) = map.next_key::<String>()? {
                    datetime |= k == TOML_DATETIME;
                    map.next_value::<de::IgnoredAny>()?;
                }
                Ok(if datetime { Val::Datetime } else { Val::Table })
            }
        }
        d.deserialize_any(V)
    }
}

/// A campaign table (`[rig]`, `[[fault]]`, ...): its key and its keys, for messages.
pub trait Section {
    /// The key of the table (`rig`).
    const KEY: &'static str;
    /// How it is written (`[rig]`, `[[fault]]`).
    const HEADER: &'static str;
    /// Its keys, for the message (`stop_mm, force_n`).
    const KEYS: &'static str;
}

/// The message of a table given as another type; `key `K`: ` first, which [`split_key`] takes apart.
fn not_a_table<S: Section>(found: &dyn fmt::Display) -> String {
    format!(
        "key `{}`: expected a table {} (keys {}), found {found}",
        S::KEY,
        S::HEADER,
        S::KEYS
    )
}

/// A campaign sub-table whose wrong type is reported with the table's name (serde would say
/// "expected struct RawRig").
pub struct Tab<T>(pub T);

impl<'de, T: Deserialize<'de> + Section> Deserialize<'de> for Tab<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de> + Section> Visitor<'de> for V<T> {
            type Value = Tab<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "the table {}", T::HEADER)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Tab<T>, A::Error> {
                T::deserialize(de::value::MapAccessDeserializer::new(map)).map(Tab)
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> Result<Tab<T>, E> {
                Err(E::custom(not_a_table::<T>(&Val::Bool(v))))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Tab<T>, E> {
                Err(E::custom(not_a_table::<T>(&Val::Int(v))))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Tab<T>, E> {
                Err(E::custom(not_a_table::<T>(&format!("integer {v}"))))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Tab<T>, E> {
                Err(E::custom(not_a_table::<T>(&Val::Float(v))))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Tab<T>, E> {
                Err(E::custom(not_a_table::<T>(&format!(
                    "string \"{}\"",
                    short(v)
                ))))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<Tab<T>, A::Error> {
                Err(de::Error::custom(not_a_table::<T>(&"an array")))
            }
        }
        d.deserialize_any(V(PhantomData))
    }
}

/// The `[[fault]]` array of tables; another type is reported with its name.
pub struct FaultList<T>(pub Vec<Spanned<Tab<T>>>);

impl<T> Default for FaultList<T> {
    fn default() -> Self {
        FaultList(Vec::new())
    }
}

impl<'de, T: Deserialize<'de> + Section> Deserialize<'de> for FaultList<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        fn wrong<S: Section, E: de::Error>(found: &dyn fmt::Display) -> E {
            E::custom(format!(
                "key `{}`: expected an array of tables {} (keys {}), found {found}",
                S::KEY,
                S::HEADER,
                S::KEYS
            ))
        }
        impl<'de, T: Deserialize<'de> + Section> Visitor<'de> for V<T> {
            type Value = FaultList<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "an array of tables {}", T::HEADER)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<FaultList<T>, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element::<Spanned<Tab<T>>>()? {
                    v.push(x);
                }
                Ok(FaultList(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<FaultList<T>, A::Error> {
                Err(wrong::<T, _>(
                    &"a single table (write [[fault]], not [fault])",
                ))
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> Result<FaultList<T>, E> {
                Err(wrong::<T, _>(&Val::Bool(v)))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<FaultList<T>, E> {
                Err(wrong::<T, _>(&Val::Int(v)))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<FaultList<T>, E> {
                Err(wrong::<T, _>(&format!("integer {v}")))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<FaultList<T>, E> {
                Err(wrong::<T, _>(&Val::Float(v)))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<FaultList<T>, E> {
                Err(wrong::<T, _>(&format!("string \"{}\"", short(v))))
            }
        }
        d.deserialize_any(V(PhantomData))
    }
}

/// Splits the `key `K`: ` prefix that [`Tab`] and [`FaultList`] messages carry.
pub fn split_key(message: &str) -> (Option<String>, String) {
    if let Some(rest) = message.strip_prefix("key `") {
        if let Some((key, msg)) = rest.split_once("`: ") {
            return (Some(key.to_string()), msg.to_string());
        }
    }
    (None, message.to_string())
}

/// The dotted key (`seed`, `sequence.cycles`) of the `key = value` on 1-based `line`, for the
/// messages of syntax errors, which do not name it; `None` on any other kind of line.
pub fn key_on_line(text: &str, line: usize) -> Option<String> {
    let mut table = String::new();
    for (i, l) in text.split('\n').enumerate() {
        let t = l.trim();
        if i + 1 == line {
            let k = t.split_once('=')?.0.trim();
            let bare = |c: char| c.is_ascii_alphanumeric() || "_-.".contains(c);
            if k.is_empty() || !k.chars().all(bare) {
                return None;
            }
            return Some(if table.is_empty() {
                k.to_string()
            } else {
                format!("{table}.{k}")
            });
        }
        if t.starts_with('[') {
            let h = t.trim_start_matches('[').split(']').next().unwrap_or("");
            table = h.trim().to_string();
        }
    }
    None
}

/// `message` with every part between backticks or double quotes cut by [`short`] (serde and toml
/// quote keys and values whole).
pub fn shorten_quoted(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(400));
    let mut rest = message;
    while let Some(i) = rest.find(['`', '"']) {
        let q = rest[i..].chars().next().unwrap_or('"');
        out.push_str(&rest[..=i]);
        let after = &rest[i + 1..];
        match after.find(q) {
            Some(j) => {
                out.push_str(&short(&after[..j]));
                out.push(q);
                rest = &after[j + 1..];
            }
            None => {
                out.push_str(&short(after));
                return out;
            }
        }
    }
    out.push_str(rest);
    out
}

/// Whether `literal` is a TOML integer (decimal with or without a sign, or unsigned `0x`/`0o`/`0b`;
/// `_` separators)
/// outside the i64 range TOML allows.
fn integer_beyond_i64(literal: &str) -> bool {
    let digits: String = literal.trim().chars().filter(|&c| c != '_').collect();
    let (sign, unsigned) = match digits.strip_prefix('-') {
        Some(rest) => ("-", rest),
        None => ("", digits.strip_prefix('+').unwrap_or(&digits)),
    };
    let (radix, body) = match unsigned.get(..2) {
        Some("0x") if sign.is_empty() => (16, &unsigned[2..]),
        Some("0o") if sign.is_empty() => (8, &unsigned[2..]),
        Some("0b") if sign.is_empty() => (2, &unsigned[2..]),
        _ => (10, unsigned),
    };
    !body.is_empty()
        && body.chars().all(|c| c.is_digit(radix))
        && i64::from_str_radix(&format!("{sign}{body}"), radix).is_err()
}

/// The header path of a table line (`[rig]` -> `rig`, `[[fault]]` -> `fault`), spaces removed.
fn header_of(line: &str) -> Option<String> {
    let t = line.trim();
    let inner = t.strip_prefix('[')?;
    let inner = inner.split(']').next()?.trim_start_matches('[');
    Some(inner.chars().filter(|c| !c.is_whitespace()).collect())
}

/// A key or table that toml found given twice ("duplicate key"), found again in the text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Duplicate {
    /// The dotted key, or the table's path.
    pub key: String,
    /// Whether it is a table header (`[rig]` twice).
    pub table: bool,
    /// The line it was first given on, when the text shows it.
    pub first_line: Option<usize>,
    /// The line toml refused.
    pub line: usize,
}

impl Duplicate {
    /// The duplicate at 1-based `line`, where toml's span holds the repeated `name`.
    pub fn find(text: &str, line: usize, name: &str) -> Duplicate {
        let lines: Vec<&str> = text.split('\n').collect();
        let here = lines.get(line.saturating_sub(1)).copied().unwrap_or("");
        if let Some(table) = header_of(here) {
            let first = (1..line).find(|&l| header_of(lines[l - 1]).as_deref() == Some(&*table));
            return Duplicate {
                key: table,
                table: true,
                first_line: first,
                line,
            };
        }
        let full =
            key_on_line(text, line).unwrap_or_else(|| short(name.trim().trim_matches(['"', '\''])));
        let first = (1..line).find(|&l| key_on_line(text, l).as_deref() == Some(&*full));
        Duplicate {
            key: full,
            table: false,
            first_line: first,
            line,
        }
    }

    /// Where it was given: "on lines 2 and 4" (or "above" when the first place is not known).
    pub fn lines(&self) -> String {
        match self.first_line {
            Some(l) => format!("on lines {l} and {}", self.line),
            None => format!(
                "on line {} and above (by a header or a dotted key)",
                self.line
            ),
        }
    }
}

impl fmt::Display for Duplicate {
    /// The message after the key: "the table [rig] is defined twice, on lines 2 and 4".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.table {
            write!(
                f,
                "the table [{}] is defined twice, {}",
                self.key,
                self.lines()
            )
        } else {
            write!(f, "the key is given twice, {}", self.lines())
        }
    }
}

/// The file being checked, for positions and errors.
pub struct Ctx<'a> {
    /// The file's name, for messages.
    pub file: &'a str,
    /// Its text.
    pub text: &'a str,
}

impl Ctx<'_> {
    /// 1-based line and column (in characters) of a byte offset, clamped into the text.
    pub fn position(&self, span: &Range<usize>) -> (usize, usize) {
        let mut at = span.start.min(self.text.len());
        while !self.text.is_char_boundary(at) {
            at -= 1;
        }
        let upto = &self.text[..at];
        let line = upto.matches('\n').count() + 1;
        let col = upto[upto.rfind('\n').map_or(0, |i| i + 1)..]
            .chars()
            .count()
            + 1;
        (line, col)
    }

    /// A TOML syntax error, or one of serde's (unknown or missing field, a table of the wrong type),
    /// on one line, with quoted parts cut and the key named where the message does not.
    pub fn toml_error(&self, e: &toml::de::Error) -> CampaignError {
        let one_line = e.message().trim().replace('\n', "; ");
        let (key, mut message) = split_key(&shorten_quoted(&one_line));
        let position = e.span().map(|s| self.position(&s));
        // Syntax errors do not name the key: take it from the line ("unknown field" and "missing
        // field" messages name theirs).
        let names_its_key =
            message.starts_with("unknown field") || message.starts_with("missing field");
        let key = key.or_else(|| match position {
            Some((line, _)) if !names_its_key => key_on_line(self.text, line),
            _ => None,
        });
        // toml words an integer beyond i64 in several ways ("... as i128, expected ...", "u64 value
        // was too large", "integer number overflowed"): say it once, from the literal itself.
        let literal = e.span().and_then(|s| self.text.get(s));
        if literal.is_some_and(integer_beyond_i64) {
            message = "number too large (TOML integers are -2^63 to 2^63-1)".to_string();
        }
        let mut key = key;
        if let (true, Some((line, _)), Some(name)) =
            (message.starts_with("duplicate key"), position, literal)
        {
            let d = Duplicate::find(self.text, line, name);
            (key, message) = (Some(d.key.clone()), d.to_string());
        }
        CampaignError {
            file: self.file.to_string(),
            position,
            key,
            message,
        }
    }

    /// An error at `span` on `key`.
    pub fn err(&self, span: Option<Range<usize>>, key: &str, message: String) -> CampaignError {
        CampaignError {
            file: self.file.to_string(),
            position: span.map(|s| self.position(&s)),
            key: Some(key.to_string()),
            message,
        }
    }

    /// A value of the wrong type.
    pub fn wrong_type(&self, v: &Spanned<Val>, key: &str, expected: &str) -> CampaignError {
        self.err(
            Some(v.span()),
            key,
            format!("expected {expected}, found {}", v.get_ref()),
        )
    }

    /// A number (integer or float) in `range`, or `default` when absent.
    pub fn float(
        &self,
        v: &Option<Spanned<Val>>,
        key: &str,
        range: (f64, f64),
        default: f64,
        unit: &str,
    ) -> Result<f64, CampaignError> {
        match v {
            None => Ok(default),
            Some(s) => self.number_in(s, key, range, unit),
        }
    }

    /// One number in `range`.
    pub fn number_in(
        &self,
        s: &Spanned<Val>,
        key: &str,
        range: (f64, f64),
        unit: &str,
    ) -> Result<f64, CampaignError> {
        let show = crate::show::num;
        let allowed = format!("allowed {} to {} {unit}", show(range.0), show(range.1));
        let x = match s.get_ref() {
            Val::Int(x) => *x as f64,
            Val::Float(x) => *x,
            _ => return Err(self.wrong_type(s, key, &format!("a number ({allowed})"))),
        };
        if x.is_finite() && x >= range.0 && x <= range.1 {
            Ok(x)
        } else {
            Err(self.err(
                Some(s.span()),
                key,
                format!("value {} is out of range ({allowed})", show(x)),
            ))
        }
    }

    /// An integer in `range`, or `default` when absent.
    pub fn int(
        &self,
        v: &Option<Spanned<Val>>,
        key: &str,
        range: (i64, i64),
        default: i64,
    ) -> Result<i64, CampaignError> {
        match v {
            None => Ok(default),
            Some(s) => self.int_in(s, key, range, ""),
        }
    }

    /// One integer in `range`; `why` follows the range in messages (" (the campaign's cycles)").
    pub fn int_in(
        &self,
        s: &Spanned<Val>,
        key: &str,
        range: (i64, i64),
        why: &str,
    ) -> Result<i64, CampaignError> {
        let allowed = format!("allowed {} to {}{why}", range.0, range.1);
        match s.get_ref() {
            Val::Int(x) if *x >= range.0 && *x <= range.1 => Ok(*x),
            Val::Int(x) => Err(self.err(
                Some(s.span()),
                key,
                format!("value {x} is out of range ({allowed})"),
            )),
            _ => Err(self.wrong_type(s, key, &format!("an integer ({allowed})"))),
        }
    }

    /// A string, described as `what` in a type error.
    pub fn string<'v>(
        &self,
        s: &'v Spanned<Val>,
        key: &str,
        what: &str,
    ) -> Result<&'v str, CampaignError> {
        match s.get_ref() {
            Val::Str(v) => Ok(v),
            _ => Err(self.wrong_type(s, key, &format!("a string ({what})"))),
        }
    }

    /// One of the named options.
    pub fn choice<T: Copy>(
        &self,
        v: &Spanned<Val>,
        key: &str,
        options: &[(&str, T)],
    ) -> Result<T, CampaignError> {
        let allowed: Vec<String> = options.iter().map(|(n, _)| format!("\"{n}\"")).collect();
        let allowed = allowed.join(", ");
        let s = self.string(v, key, &format!("one of {allowed}"))?;
        options
            .iter()
            .find(|(n, _)| *n == s)
            .map(|(_, t)| *t)
            .ok_or_else(|| {
                self.err(
                    Some(v.span()),
                    key,
                    format!("value \"{}\" is not one of {allowed}", short(s)),
                )
            })
    }

    /// A key that the chosen experiment does not use.
    pub fn not_for<T>(
        &self,
        v: &Option<Spanned<T>>,
        key: &str,
        why: &str,
    ) -> Result<(), CampaignError> {
        match v {
            Some(s) => Err(self.err(Some(s.span()), key, format!("this key {why}; remove it"))),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_values_are_cut_with_an_ellipsis() {
        assert_eq!(short("abc"), "abc");
        let long = "é".repeat(100);
        assert_eq!(short(&long).chars().count(), SHOW_CHARS + 1);
        assert!(short(&long).ends_with('…'));
        let m = shorten_quoted(&format!(
            "unknown field `{}`, expected `a`",
            "k".repeat(1000)
        ));
        assert!(m.len() < 100 && m.ends_with("expected `a`"), "{m}");
        assert_eq!(shorten_quoted("unterminated `abc"), "unterminated `abc");
    }

    #[test]
    fn integers_beyond_i64_are_told_from_their_literal() {
        for big in [
            "9223372036854775808",
            "-9223372036854775809",
            "99_999_999_999_999_999_999",
            "0x1_0000_0000_0000_0000",
            "999999999999999999999999999999999999999999",
        ] {
            assert!(integer_beyond_i64(big), "{big}");
        }
        for fits in [
            "9223372036854775807",
            "-9223372036854775808",
            "0x7f",
            "+12",
            "1.5e30",
            "\"9e99\"",
            "-",
        ] {
            assert!(!integer_beyond_i64(fits), "{fits}");
        }
    }

    #[test]
    fn positions_are_clamped_and_count_characters() {
        let ctx = Ctx {
            file: "f",
            text: "a = 1\nb = \"é\" x\n",
        };
        assert_eq!(ctx.position(&(0..1)), (1, 1));
        assert_eq!(ctx.position(&(6..7)), (2, 1));
        // After the two-byte "é": column counts it once.
        assert_eq!(ctx.position(&(13..14)), (2, 7));
        // Inside the "é", and past the end: no panic.
        assert_eq!(ctx.position(&(11..12)), (2, 6));
        assert_eq!(ctx.position(&(999..1000)), (3, 1));
    }

    #[test]
    fn the_key_of_a_line_is_found_under_its_table() {
        let text = "seed = 99999999999999999999\n[sequence]\ncycles = 1e999x\n[rig\n";
        assert_eq!(key_on_line(text, 1).as_deref(), Some("seed"));
        assert_eq!(key_on_line(text, 3).as_deref(), Some("sequence.cycles"));
        assert_eq!(key_on_line(text, 4), None);
        assert_eq!(key_on_line(text, 99), None);
    }

    #[test]
    fn key_prefixes_split_off() {
        assert_eq!(
            split_key("key `rig`: expected a table"),
            (Some("rig".to_string()), "expected a table".to_string())
        );
        assert_eq!(split_key("invalid type"), (None, "invalid type".into()));
    }
}
