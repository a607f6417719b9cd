//! Error types that choose the exit code: [`InputError`] for bad user input found outside the
//! parsers (a missing or corrupt model file, an unreadable image, a bad argument value; exit 2,
//! like the parsers' own errors), [`Interrupted`] for a run stopped by Ctrl-C after saving
//! what it had (exit 130), [`CheckFailed`] for a check that ran and failed (exit 1).

/// A user-input problem, with a message naming the file or argument and what is wrong.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

/// Ctrl-C (SIGINT) stopped the run after it saved what it had; the message says what and
/// where. Exit code 130 (128 + SIGINT), as a shell reports a process killed by Ctrl-C.
#[derive(Debug, thiserror::Error)]
#[error("interrupted: {0}")]
pub struct Interrupted(pub String);

/// A check that ran and failed (replay beyond its tolerance and the like): exit code 1.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct CheckFailed(pub String);

/// Process exit codes (documented in the README; tested in `tests/cli_foundation.rs`).
pub mod exit {
    /// Success.
    pub const OK: i32 = 0;
    /// A failed check, or an error that is not the input's fault.
    pub const FAILED: i32 = 1;
    /// Bad input: a config, path file, model, image or argument.
    pub const BAD_INPUT: i32 = 2;
    /// Interrupted by Ctrl-C, with what was done saved.
    pub const INTERRUPTED: i32 = 130;
}
