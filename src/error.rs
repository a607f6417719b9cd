//! The error type for bad user input found outside the parsers (a missing or corrupt model
//! file, an unreadable image, a bad argument value). `main` maps it, like the parsers' own
//! errors, to exit code 2.

/// A user-input problem, with a message naming the file or argument and what is wrong.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);
