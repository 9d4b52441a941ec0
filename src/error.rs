//! Errors a user can cause: a bad scene or argument. Each says where (file, key)
//! and what is allowed, on one line; the CLI exits with status 2 on any of them,
//! and with status 3 on a valid scene whose run cannot go on faithfully (a gas with
//! no steady state, whose energy runs away).

use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub struct InputError {
    /// The file (or `--set`) the bad input came from.
    pub source: String,
    /// Dotted key, or a line number for syntax errors; empty when it is the whole file.
    pub key: String,
    pub message: String,
    /// The CLI's exit status: 2 for bad input, 3 for a run that cannot continue.
    pub status: u8,
}

impl InputError {
    pub fn new(source: impl Into<String>, key: impl Into<String>, message: impl Into<String>) -> Self {
        InputError { source: source.into(), key: key.into(), message: message.into(), status: 2 }
    }

    /// A valid scene whose run had to stop (exit status 3).
    pub fn stopped(source: impl Into<String>, message: impl Into<String>) -> Self {
        InputError { status: 3, ..InputError::new(source, "", message) }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Keep it on one line whatever the underlying parser said.
        let message = self.message.split_whitespace().collect::<Vec<_>>().join(" ");
        if self.key.is_empty() {
            write!(f, "{}: {}", self.source, message)
        } else {
            write!(f, "{}: {}: {}", self.source, self.key, message)
        }
    }
}

impl std::error::Error for InputError {}
