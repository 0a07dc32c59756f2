//! The recorder's device error codes: what `ERR?` reports and status bit 3 flags, for a command
//! it cannot parse ([`crate::command`]) or a settings line it cannot take ([`crate::panel`]).

use std::fmt;

/// Device error codes, reported by `ERR?` and flagged by status bit 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum ErrorCode {
    /// 1: the command is not known.
    UnknownCommand,
    /// 2: a known command with a missing or malformed parameter.
    BadParameter,
    /// 3: a settings line that does not have the fixed format.
    BadSettingsLine,
    /// 4: a settings field outside its range.
    SettingOutOfRange,
    /// 5: a program message longer than the input buffer.
    InputOverflow,
    /// 6: the command is not allowed in this state (`TR` when not armed).
    WrongState,
    /// Any other code (from a newer firmware).
    Unknown(u8),
}

impl ErrorCode {
    /// The numeric code.
    pub fn code(self) -> u8 {
        match self {
            ErrorCode::UnknownCommand => 1,
            ErrorCode::BadParameter => 2,
            ErrorCode::BadSettingsLine => 3,
            ErrorCode::SettingOutOfRange => 4,
            ErrorCode::InputOverflow => 5,
            ErrorCode::WrongState => 6,
            ErrorCode::Unknown(c) => c,
        }
    }
    /// The error for a numeric code (`None` for 0, no error).
    pub fn from_code(c: u8) -> Option<ErrorCode> {
        Some(match c {
            0 => return None,
            1 => ErrorCode::UnknownCommand,
            2 => ErrorCode::BadParameter,
            3 => ErrorCode::BadSettingsLine,
            4 => ErrorCode::SettingOutOfRange,
            5 => ErrorCode::InputOverflow,
            6 => ErrorCode::WrongState,
            c => ErrorCode::Unknown(c),
        })
    }
}

impl fmt::Display for ErrorCode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ErrorCode::UnknownCommand => f.write_str("unknown command"),
            ErrorCode::BadParameter => f.write_str("bad parameter"),
            ErrorCode::BadSettingsLine => f.write_str("malformed settings line"),
            ErrorCode::SettingOutOfRange => f.write_str("setting out of range"),
            ErrorCode::InputOverflow => f.write_str("program message too long"),
            ErrorCode::WrongState => f.write_str("command not allowed now"),
            ErrorCode::Unknown(c) => write!(f, "error {c}"),
        }
    }
}

impl std::error::Error for ErrorCode {}
