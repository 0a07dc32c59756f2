//! Reading a campaign file: at most [`crate::input::MAX_BYTES`] of UTF-8 text, or a
//! [`CampaignError`] naming the file (and the line and column of the first byte that is not
//! UTF-8).

use super::CampaignError;
use crate::input::{read_bounded, MAX_BYTES};
use std::path::Path;

/// The text of the campaign file at `path`, or why it cannot be one.
pub fn read_campaign_file(path: &Path) -> Result<String, CampaignError> {
    let bytes = read_bounded(path, "a campaign file", MAX_BYTES).map_err(|e| CampaignError {
        file: path.display().to_string(),
        position: None,
        key: None,
        message: e.reason(),
    })?;
    text_of(bytes, &path.display().to_string())
}

/// `bytes` as UTF-8 text, or an error at the first byte that is not.
pub fn text_of(bytes: Vec<u8>, file: &str) -> Result<String, CampaignError> {
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        // `good` is valid UTF-8 by definition.
        let good = std::str::from_utf8(good).unwrap_or_default();
        let line = good.matches('\n').count() + 1;
        let col = good[good.rfind('\n').map_or(0, |i| i + 1)..]
            .chars()
            .count()
            + 1;
        CampaignError {
            file: file.to_string(),
            position: Some((line, col)),
            key: None,
            message: "the file is not UTF-8 text".to_string(),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_utf8_is_refused_at_the_bad_byte() {
        let e = text_of(b"a = 1\nb = \"\xff\"\n".to_vec(), "f.toml").unwrap_err();
        assert_eq!(e.position, Some((2, 6)));
        assert_eq!(e.to_string(), "f.toml:2:6: the file is not UTF-8 text");
        assert_eq!(text_of(b"x".to_vec(), "f").unwrap(), "x");
    }
}
