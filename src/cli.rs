//! Command-line interface (clap). The only module that knows clap: [`parse`] turns the
//! arguments into a typed [`Command`] with its resolved [`Config`].

use crate::config::Config;
use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(name = "sacpid", version, about = "Self-adaptive SAC-PID line following: train, evaluate, deploy")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

/// Options every run-like command takes.
#[derive(Args, Debug, Clone)]
struct ConfigArgs {
    /// Config file (TOML); the built-in defaults (configs/default.toml) otherwise.
    #[arg(long, global = true)]
    config: Option<PathBuf>,
    /// Override one config value, e.g. --set sim.control_period=0.05 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", global = true)]
    set: Vec<String>,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// List the shipped paths with length, minimum turn radius and branch count.
    Paths,
    /// Draw the top view of a path (loop, branches, start arrow) to a PNG.
    Show {
        /// Shipped path name (path1..path4, test) or a path to a TOML file.
        #[arg(long)]
        path: String,
        /// Output PNG.
        #[arg(short, long, default_value = "path.png")]
        output: PathBuf,
    },
    /// Render the camera frame the robot sees at a point of the main loop.
    Render {
        #[arg(long)]
        path: String,
        /// Arc length along the main loop, m.
        #[arg(long)]
        at: f64,
        /// Lateral offset from the line (> 0 left), m.
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        offset: f64,
        /// Heading error from the line tangent (> 0 left), degrees.
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        heading: f64,
        /// Apply the appearance randomisation of camera.randomize (seeded).
        #[arg(long)]
        randomize: bool,
        /// Seed of the randomisation (default: the config seed).
        #[arg(long)]
        seed: Option<u64>,
        #[arg(short, long, default_value = "frame.png")]
        output: PathBuf,
        #[command(flatten)]
        cfg: ConfigArgs,
    },
    /// Print the resolved configuration (defaults, --config file, --set overrides) as TOML.
    Config {
        #[command(flatten)]
        cfg: ConfigArgs,
    },
}

/// A parsed, typed command.
#[derive(Debug, Clone)]
pub enum Command {
    Paths,
    Show {
        path: String,
        output: PathBuf,
    },
    Render {
        config: Config,
        path: String,
        at: f64,
        offset: f64,
        heading_deg: f64,
        randomize: bool,
        seed: u64,
        output: PathBuf,
    },
    Config {
        config: Config,
    },
}

fn load_config(a: &ConfigArgs) -> Result<Config> {
    Config::load(a.config.as_deref(), &a.set).context("loading the configuration")
}

/// Parse `std::env::args` into a typed command (exits with clap's message on bad syntax).
pub fn parse() -> Result<Command> {
    from_cli(Cli::parse())
}

fn from_cli(cli: Cli) -> Result<Command> {
    Ok(match cli.cmd {
        Cmd::Paths => Command::Paths,
        Cmd::Show { path, output } => Command::Show { path, output },
        Cmd::Render {
            path,
            at,
            offset,
            heading,
            randomize,
            seed,
            output,
            cfg,
        } => {
            let config = load_config(&cfg)?;
            Command::Render {
                seed: seed.unwrap_or(config.seed),
                config,
                path,
                at,
                offset,
                heading_deg: heading,
                randomize,
                output,
            }
        }
        Cmd::Config { cfg } => Command::Config {
            config: load_config(&cfg)?,
        },
    })
}
