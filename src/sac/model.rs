//! Trained models on disk (`models/<name>/`: `policy.bpk`, the resolved `config.toml`,
//! `summary.json`): finding one, reading its config, loading its policy for inference.

use super::backend;
use super::controller::SacPid;
use super::nets::Mlp;
use super::policy::policy_net;
use crate::config::Config;
use crate::error::InputError;
use anyhow::{Context, Result};
use burn::module::Module;
use std::path::{Path, PathBuf};

/// A trained model on disk: its folder, its name and the config it was trained with.
#[derive(Debug, Clone)]
pub struct Model {
    pub dir: PathBuf,
    /// The folder's name (`model4`), for tables.
    pub name: String,
    /// The model's training config (its `config.toml`).
    pub config: Config,
    /// The paths it was trained on (from its `summary.json`; empty when that is missing).
    pub train_paths: Vec<String>,
}

impl Model {
    /// Open a model (a name under models/ or a folder): reads its config, not yet its weights.
    pub fn open(name_or_dir: &str) -> Result<Self> {
        let (config, dir) = read_model_config(name_or_dir)?;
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
    pub fn controller(&self, cfg: &Config) -> Result<SacPid> {
        let policy = load_policy(&self.dir, cfg)?;
        Ok(SacPid::new(
            self.name.clone(),
            &policy,
            &cfg.sac,
            &cfg.control,
        ))
    }
}

/// `--model` semantics: a folder path, or a name under `models/`.
pub fn resolve_model(name_or_dir: &str) -> Result<PathBuf> {
    let p = PathBuf::from(name_or_dir);
    let dir = if p.is_dir() {
        p
    } else {
        PathBuf::from("models").join(name_or_dir)
    };
    if !dir.is_dir() {
        return Err(InputError(format!(
            "model '{name_or_dir}' not found: no folder {} (give a model name under models/ or a model folder)",
            dir.display()
        ))
        .into());
    }
    Ok(dir)
}

/// Read a model folder's training config (its own config.toml); returns it with the folder.
pub fn read_model_config(name_or_dir: &str) -> Result<(Config, PathBuf)> {
    let dir = resolve_model(name_or_dir)?;
    let cfg_path = dir.join("config.toml");
    if !cfg_path.is_file() {
        return Err(InputError(format!("missing model file {}", cfg_path.display())).into());
    }
    let cfg =
        Config::load(Some(&cfg_path), &[]).with_context(|| format!("model {}", dir.display()))?;
    Ok((cfg, dir))
}

/// Load `m`'s weights from `path` (a burnpack file); a missing or corrupt file is bad input.
pub fn load_net(m: Mlp, path: &Path) -> Result<Mlp> {
    if !path.is_file() {
        return Err(InputError(format!("missing model file {}", path.display())).into());
    }
    m.try_load_file(path).map_err(|e| {
        InputError(format!(
            "corrupt or incompatible model file {}: {e}",
            path.display()
        ))
        .into()
    })
}

/// The policy net shaped by `cfg.sac` with the weights of model folder `dir`.
pub fn load_policy(dir: &Path, cfg: &Config) -> Result<Mlp> {
    load_policy_file(&dir.join("policy.bpk"), cfg)
}

/// The policy net shaped by `cfg.sac` with the weights of the file `path`.
pub fn load_policy_file(path: &Path, cfg: &Config) -> Result<Mlp> {
    // burn may draw a fresh net's initial values from its process-wide RNG: hold the lock so
    // that a load never interleaves with a seeded initialisation on another thread.
    let _init = super::nets::init_lock();
    let net = policy_net(&cfg.sac).init(&backend::device());
    net.touch_params();
    load_net(net, path)
}
