//! Command-line interface (clap). The only module that knows clap: [`parse`] turns the
//! arguments ([`args`], [`common`], [`deploy`]) into a typed [`Command`] with its resolved
//! [`crate::config::Config`] (the conversion, one function per verb, is `command.rs`).

mod args;
mod command;
mod common;
mod deploy;
mod sweep;
mod vision;

use crate::commands::Command;
use anyhow::Result;
use clap::Parser;

/// Parse `std::env::args` into a typed command (exits with clap's message on bad syntax).
pub fn parse() -> Result<Command> {
    command::from_cli(args::Cli::parse())
}
