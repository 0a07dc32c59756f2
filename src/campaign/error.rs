//! What is wrong with a campaign file, and where.

use std::fmt;

/// What is wrong with a campaign file, and where.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CampaignError {
    /// The file.
    pub file: String,
    /// 1-based line and column, when known.
    pub position: Option<(usize, usize)>,
    /// The key (dotted path), when known.
    pub key: Option<String>,
    /// What is wrong, with the value and the allowed range.
    pub message: String,
}

impl fmt::Display for CampaignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some((line, col)) = self.position {
            write!(f, ":{line}:{col}")?;
        }
        write!(f, ": ")?;
        if let Some(key) = &self.key {
            write!(f, "key `{key}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for CampaignError {}
