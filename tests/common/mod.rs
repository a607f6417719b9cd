//! Helpers shared by the CLI tests: run the built binary in a folder.

#![allow(dead_code)] // each test crate uses a subset

use std::path::Path;
use std::process::{Command, Output};

/// Run `sacpid args...` with `dir` as the working directory.
pub fn sacpid(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sacpid"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run sacpid")
}

/// The captured standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fixture under tests/data.
pub fn fixture(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}
