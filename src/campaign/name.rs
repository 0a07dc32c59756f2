//! Names that become directory names: a campaign's `name` (`out/<name>`) and a switch file's
//! (`out/rocker-<name>`).
//!
//! ```
//! use contact_station::campaign::name::is_plain;
//! assert!(is_plain("exp1 rivets-12A"));
//! assert!(!is_plain("x/../../escaped") && !is_plain("..") && !is_plain(""));
//! ```

/// The rule [`is_plain`] checks, as error messages state it.
pub const RULE: &str = "1 to 80 characters: letters, digits, space, - _ .; not . or ..";

/// Whether `s` is one plain path component of at most 80 letters, digits, spaces and `-_.`.
pub fn is_plain(s: &str) -> bool {
    let one_component = matches!(
        std::path::Path::new(s).components().collect::<Vec<_>>()[..],
        [std::path::Component::Normal(_)]
    );
    !s.is_empty()
        && s.len() <= 80
        && one_component
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_. ".contains(c))
}
