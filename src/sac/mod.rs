//! SAC-PID: the upper controller of the paper. A soft actor-critic agent on burn ([`agent`],
//! [`nets`]) picks the six PID gains from the 13-dim state; [`replay`] stores transitions;
//! [`checkpoint`] saves models and resumable checkpoints; [`controller`] wraps a trained
//! policy as a [`crate::control::Controller`]. [`trainer`] is the training loop.

pub mod adam;
pub mod agent;
pub mod backend;
pub mod checkpoint;
pub mod controller;
pub mod nets;
pub mod obs;
pub mod replay;
pub mod sampling;
pub mod steps;
pub mod trainer;

use anyhow::Result;

/// A trained model on disk: its folder, its name and the config it was trained with.
#[derive(Debug, Clone)]
pub struct Model {
    pub dir: std::path::PathBuf,
    /// The folder's name (`model4`), for tables.
    pub name: String,
    /// The model's training config (its `config.toml`).
    pub config: crate::config::Config,
    /// The paths it was trained on (from its `summary.json`; empty when that is missing).
    pub train_paths: Vec<String>,
}

impl Model {
    /// Open a model (a name under models/ or a folder): reads its config, not yet its weights.
    pub fn open(name_or_dir: &str) -> Result<Self> {
        let (config, dir) = checkpoint::read_model_config(name_or_dir)?;
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| name_or_dir.to_string());
        let summary: serde_json::Value = std::fs::read_to_string(dir.join("summary.json"))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or_default();
        let train_paths = match (&summary["paths"], &summary["path"]) {
            (serde_json::Value::Array(a), _) => a
                .iter()
                .filter_map(|v| v.as_str().map(str::to_string))
                .collect(),
            (_, serde_json::Value::String(p)) => vec![p.clone()],
            _ => Vec::new(),
        };
        Ok(Self {
            dir,
            name,
            config,
            train_paths,
        })
    }

    /// The deterministic SAC-PID controller of this model, built from `cfg` (the model's
    /// config with the user's overrides): network shape and gain ranges from `cfg.sac`, the
    /// lower PID from `cfg.control`.
    pub fn controller(&self, cfg: &crate::config::Config) -> Result<controller::SacPid> {
        let agent = checkpoint::load_policy(&self.dir, cfg)?;
        Ok(controller::SacPid::new(
            self.name.clone(),
            &agent.policy,
            &cfg.sac,
            &cfg.control,
        ))
    }
}

#[cfg(test)]
mod tests;
