//! Errors that point into a file the user wrote: `file:line:column: what is
//! wrong, what was expected`. Plan files and map files (TOML) report every
//! problem this way, from syntax errors to a non-simple polygon, so the
//! message alone is enough to fix the file.

use std::fmt;
use std::ops::Range;

/// A line and column, both from 1 (columns count characters).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Location {
    pub line: usize,
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` in `text` (clamped to its end).
    pub fn of(text: &str, offset: usize) -> Location {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = text[line_start..offset].chars().count() + 1;
        Location { line, column }
    }
}

/// A problem in a source file, located.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SourceError {
    pub file: String,
    pub location: Location,
    pub message: String,
}

impl SourceError {
    /// An error at the start of `span` in `text`.
    pub fn at(file: &str, text: &str, span: Range<usize>, message: impl Into<String>) -> Self {
        SourceError {
            file: file.to_string(),
            location: Location::of(text, span.start),
            message: message.into(),
        }
    }

    /// A TOML syntax or type error (the parser's message names what it
    /// expected; its span gives the place).
    pub fn from_toml(file: &str, text: &str, err: &toml::de::Error) -> Self {
        let start = err.span().map_or(0, |s| s.start);
        SourceError::at(file, text, start..start, err.message().trim_end())
    }
}

impl fmt::Display for SourceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file, self.location.line, self.location.column, self.message
        )
    }
}

impl std::error::Error for SourceError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locations_count_lines_and_characters_from_one() {
        let text = "a = 1\nbé = [\n  3,\n";
        assert_eq!(Location::of(text, 0), Location { line: 1, column: 1 });
        let at_3 = text.find('3').unwrap();
        assert_eq!(Location::of(text, at_3), Location { line: 3, column: 3 });
        let after_e = text.find('=').unwrap() + 6; // on line 2, after "bé = "
        assert_eq!(Location::of(text, after_e).line, 2);
        assert_eq!(Location::of(text, 10_000).line, 4);
    }

    #[test]
    fn toml_errors_point_at_the_bad_token() {
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct T {
            n: u32,
        }
        let text = "# header\nn = \"x\"\n";
        let err = toml::from_str::<T>(text).unwrap_err();
        let e = SourceError::from_toml("t.toml", text, &err);
        assert_eq!(e.location.line, 2);
        assert!(e.to_string().starts_with("t.toml:2:"), "{e}");
    }
}
