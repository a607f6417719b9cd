//! Options shared by many verbs: the config layers (`--config`, `--set`) and a pose on the
//! main loop.

use crate::config::{Config, Overrides};
use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;

/// Options every run-like command takes.
#[derive(Args, Debug, Clone)]
pub(super) struct ConfigArgs {
    /// Config file (TOML); the built-in defaults (configs/default.toml) otherwise.
    #[arg(long, global = true)]
    pub(super) config: Option<PathBuf>,
    /// Override one config value, e.g. --set sim.control_period=0.05 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", global = true)]
    pub(super) set: Vec<String>,
}

/// A pose relative to the main loop.
#[derive(Args, Debug, Clone)]
pub(super) struct PoseArgs {
    /// Arc length along the main loop, m.
    #[arg(long, default_value_t = 0.0)]
    pub(super) at: f64,
    /// Lateral offset from the line (> 0 left), m.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub(super) offset: f64,
    /// Heading error from the line tangent (> 0 left), degrees.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub(super) heading: f64,
}

impl ConfigArgs {
    /// The user's layers, for a model's own config (`eval --model` and the like).
    pub(super) fn overrides(&self) -> Overrides {
        Overrides {
            file: self.config.clone(),
            set: self.set.clone(),
        }
    }
}

/// The built-in defaults with `--config` and `--set` applied.
pub(super) fn load_config(a: &ConfigArgs) -> Result<Config> {
    Config::load(a.config.as_deref(), &a.set).context("loading the configuration")
}

/// `--path P` or, without it, the paper's shipped paths.
pub(super) fn path_list(path: Option<String>) -> String {
    path.unwrap_or_else(|| "paper".into())
}
