//! Reading a campaign file safely: a regular file, at most [`MAX_BYTES`], UTF-8 text.
//!
//! ```
//! let e = contact_station::input::read_campaign_file("/dev/zero".as_ref()).unwrap_err();
//! # #[cfg(unix)]
//! assert!(e.message.contains("not a regular file"), "{e}");
//! ```
//!
//! # Contract
//! - The file's metadata is checked before it is opened: a directory, device (`/dev/zero`), FIFO or
//!   socket is refused at once (no read that never ends, no hang), and so is a file over
//!   [`MAX_BYTES`]. The read itself stops after [`MAX_BYTES`] + 1 bytes, should the file grow.
//! - Text that is not UTF-8 is refused with the line and column of the first bad byte.
//! - Every error is a [`CampaignError`] naming the file (exit code 2 in the CLI).

use crate::campaign::CampaignError;
use std::io::Read;
use std::path::Path;

/// The largest campaign file read: 1 MiB (a campaign is a few hundred bytes).
pub const MAX_BYTES: u64 = 1024 * 1024;

fn error(path: &Path, position: Option<(usize, usize)>, message: String) -> CampaignError {
    CampaignError {
        file: path.display().to_string(),
        position,
        key: None,
        message,
    }
}

/// The text of the campaign file at `path`, or why it cannot be one.
pub fn read_campaign_file(path: &Path) -> Result<String, CampaignError> {
    let meta = std::fs::metadata(path)
        .map_err(|e| error(path, None, format!("cannot read the file: {e}")))?;
    if !meta.is_file() {
        let what = if meta.is_dir() {
            "a directory"
        } else {
            "a device, pipe or socket"
        };
        return Err(error(
            path,
            None,
            format!("not a regular file ({what}): a campaign file must be a regular file"),
        ));
    }
    let too_big = |n: u64| {
        error(
            path,
            None,
            format!("the file is {n} bytes or more: a campaign file is at most {MAX_BYTES} bytes (1 MiB)"),
        )
    };
    if meta.len() > MAX_BYTES {
        return Err(too_big(meta.len()));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| error(path, None, format!("cannot read the file: {e}")))?;
    if bytes.len() as u64 > MAX_BYTES {
        return Err(too_big(bytes.len() as u64));
    }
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

    #[test]
    fn directories_and_oversized_files_are_refused_before_reading() {
        let dir = std::env::temp_dir().join(format!("input-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = read_campaign_file(&dir).unwrap_err();
        assert!(e.message.contains("a directory"), "{e}");
        let big = dir.join("big.toml");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(MAX_BYTES + 1).unwrap(); // sparse: nothing is written
        let e = read_campaign_file(&big).unwrap_err();
        assert!(e.message.contains("at most 1048576 bytes"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
