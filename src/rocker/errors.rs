//! Switch-file errors: where (file:line:col), which key, and what is wrong with its value.

use super::file::MAX_RUNS;
use rocker::ParamError;
use std::fmt;

/// A switch-file error.
#[derive(Debug)]
pub struct FileError {
    /// The file as named by the caller.
    pub file: String,
    /// 1-based line and column, when known.
    pub position: Option<(usize, usize)>,
    /// `section.key` (or the section, or empty for syntax errors).
    pub key: String,
    /// What is wrong.
    pub kind: FileErrorKind,
}

/// What is wrong in a switch file.
#[derive(Debug)]
pub enum FileErrorKind {
    /// The file could not be read: missing, not a regular file, too large (the reason).
    Read(String),
    /// The file is not UTF-8 text.
    NotText,
    /// A `name` that is not one plain path component (it names the output directory).
    BadName(String),
    /// Not valid TOML.
    Syntax(Box<toml::de::Error>),
    /// A section or key the format does not have.
    UnknownKey,
    /// A value of the wrong type.
    WrongType {
        /// What was expected.
        expected: &'static str,
    },
    /// A number outside its range.
    OutOfRange {
        /// The value.
        value: f64,
        /// Smallest accepted.
        min: f64,
        /// Largest accepted.
        max: f64,
    },
    /// A string that is not one of the choices.
    BadChoice {
        /// The value.
        value: String,
        /// The choices.
        allowed: &'static str,
    },
    /// The values are each in range but together not a valid switch (first failing sweep point).
    Invalid(ParamError),
    /// An `[optimise]` bound that is not `[min, max]` with min < max inside the key's range.
    BadBounds,
    /// A key given with another that is its alternative (`spring.e_mm` and `spring.stack_mm`).
    Alternatives {
        /// The other key, given first.
        first: &'static str,
        /// Its line.
        line: usize,
    },
    /// A key or table given twice (the message names both lines).
    Duplicate(Box<crate::campaign::value::Duplicate>),
    /// The sweep has more than [`MAX_RUNS`] points (`None`: more than `usize` counts).
    TooManyRuns(Option<usize>),
    /// A key the `[load]` table needs is missing.
    Missing,
    /// A `[load]` value that does not fit the load's kind (why).
    LoadMismatch(&'static str),
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some((l, c)) = self.position {
            write!(f, ":{l}:{c}")?;
        }
        write!(f, ": ")?;
        if !self.key.is_empty() {
            write!(f, "{} ", self.key)?;
        }
        match &self.kind {
            FileErrorKind::Read(e) => write!(f, "{e}"),
            FileErrorKind::NotText => write!(f, "the file is not UTF-8 text"),
            FileErrorKind::BadName(v) => write!(
                f,
                "value {:?} is not a valid name ({})",
                crate::campaign::value::short(v),
                crate::campaign::name::RULE
            ),
            FileErrorKind::Syntax(e) if e.message().starts_with("unknown field") => {
                write!(
                    f,
                    "unknown section or top-level key: {}",
                    e.message().replace("field", "name")
                )
            }
            FileErrorKind::Syntax(e) => write!(f, "is not valid TOML: {}", e.message()),
            FileErrorKind::Alternatives { first, line } => write!(
                f,
                "and {first} (line {line}) are alternatives (spring.e_mm fixes e, spring.stack_mm \
                 makes it follow h: e = h - b - stack); give one"
            ),
            FileErrorKind::Duplicate(d) if d.table => {
                write!(f, "is defined twice as a table, {}", d.lines())
            }
            FileErrorKind::Duplicate(d) => write!(f, "is given twice, {}", d.lines()),
            FileErrorKind::UnknownKey => write!(f, "is not a known key (see docs/rocker.md)"),
            FileErrorKind::WrongType { expected } => write!(f, "must be {expected}"),
            FileErrorKind::OutOfRange { value, min, max } => {
                let show = crate::show::num;
                write!(
                    f,
                    "= {} is outside the allowed range [{}, {}]",
                    show(*value),
                    show(*min),
                    show(*max)
                )
            }
            FileErrorKind::BadChoice { value, allowed } => {
                write!(f, "= \"{value}\" is not one of {allowed}")
            }
            FileErrorKind::Invalid(p) => write!(f, "gives an invalid switch: {p}"),
            FileErrorKind::BadBounds => write!(
                f,
                "must be [min, max] with min < max, both inside the key's allowed range"
            ),
            FileErrorKind::TooManyRuns(Some(n)) => {
                write!(f, "the sweep has {n} runs; at most {MAX_RUNS} are allowed")
            }
            FileErrorKind::Missing => write!(
                f,
                "is missing: a [load] table needs kind, voltage_v and current_a"
            ),
            FileErrorKind::LoadMismatch(why) => write!(f, "{why}"),
            FileErrorKind::TooManyRuns(None) => write!(
                f,
                "the sweep has more than {:.1e} runs; at most {MAX_RUNS} are allowed",
                usize::MAX as f64
            ),
        }
    }
}

impl std::error::Error for FileError {}
