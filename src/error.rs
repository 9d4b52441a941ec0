//! Errors a user can cause: a bad scene or argument. Each says where (file, key)
//! and what is allowed, on one line; the CLI exits with status 2 on any of them.

use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub struct InputError {
    /// The file (or `--set`) the bad input came from.
    pub source: String,
    /// Dotted key, or a line number for syntax errors; empty when it is the whole file.
    pub key: String,
    pub message: String,
}

impl InputError {
    pub fn new(source: impl Into<String>, key: impl Into<String>, message: impl Into<String>) -> Self {
        InputError { source: source.into(), key: key.into(), message: message.into() }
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
