//! The error type of all trasse libraries: every parse error names where it happened
//! (file, line or byte offset) and what was expected.

use std::fmt;
use std::path::PathBuf;

/// Where in an input a problem was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The file, when the input came from one.
    pub path: Option<PathBuf>,
    /// 1-based line number for text inputs.
    pub line: Option<u64>,
    /// 0-based byte offset for binary inputs (or the start of the line).
    pub byte_offset: Option<u64>,
}

impl Location {
    /// A whole file, no position inside it.
    pub fn file(path: impl Into<PathBuf>) -> Self {
        Location { path: Some(path.into()), line: None, byte_offset: None }
    }
    /// A line of a text file.
    pub fn line(path: impl Into<PathBuf>, line: u64) -> Self {
        Location { path: Some(path.into()), line: Some(line), byte_offset: None }
    }
    /// A byte offset of a binary file.
    pub fn byte(path: impl Into<PathBuf>, byte_offset: u64) -> Self {
        Location { path: Some(path.into()), line: None, byte_offset: Some(byte_offset) }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.path {
            Some(p) => write!(f, "{}", p.display())?,
            None => write!(f, "<input>")?,
        }
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if let Some(b) = self.byte_offset {
            write!(f, " (byte {b})")?;
        }
        Ok(())
    }
}

/// Errors of the trasse libraries.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An input could not be parsed: `location` says where, `expected` what should have been there.
    #[error("{location}: expected {expected}{}", found.as_ref().map(|f| format!(", found {f}")).unwrap_or_default())]
    Parse {
        /// Where the problem is.
        location: Location,
        /// What the parser expected at that place.
        expected: String,
        /// What it found instead, shortened, when that helps.
        found: Option<String>,
    },
    /// An I/O error on a named file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file being read or written.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A value that parses but makes no sense (negative length, NaN radius, …).
    #[error("invalid {what}: {why}")]
    Invalid {
        /// The thing that is invalid.
        what: String,
        /// Why.
        why: String,
    },
    /// A coordinate reference system problem.
    #[error("CRS {crs}: {why}")]
    Crs {
        /// The CRS as the user gave it.
        crs: String,
        /// What went wrong.
        why: String,
    },
}

impl Error {
    /// Shorthand for a parse error.
    pub fn parse(location: Location, expected: impl Into<String>, found: Option<String>) -> Self {
        Error::Parse { location, expected: expected.into(), found }
    }
    /// Shorthand for an I/O error on a path.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }
    /// Shorthand for an invalid value.
    pub fn invalid(what: impl Into<String>, why: impl Into<String>) -> Self {
        Error::Invalid { what: what.into(), why: why.into() }
    }
}

/// Result with the trasse [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_error_names_file_line_and_expectation() {
        let e = Error::parse(Location::line("AUTO1.DAT", 17), "7 columns", Some("5".into()));
        assert_eq!(e.to_string(), "AUTO1.DAT:17: expected 7 columns, found 5");
        let e = Error::parse(Location::byte("SBET1.OUT", 272), "a whole 136-byte record", None);
        assert_eq!(e.to_string(), "SBET1.OUT (byte 272): expected a whole 136-byte record");
    }
}
