//! The whole configuration of a run, and the errors of reading one.

use super::learning::{SacConfig, TrainConfig};
use super::sections::{CameraConfig, ControlConfig, RewardConfig, RobotConfig, SimConfig};
use super::vision::VisionConfig;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Errors while reading a config file or applying `--set` overrides.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// TOML syntax error, unknown key or wrong type (the message names the line).
    #[error("invalid config {origin}: {message}")]
    Parse { origin: String, message: String },
    /// A `--set` argument that is not `key=value`.
    #[error("invalid --set '{0}': expected key=value, e.g. sim.control_period=0.05")]
    BadOverride(String),
    /// A value that parses but makes no sense (negative period, tau1 > tau2, ...).
    #[error("invalid config {origin}: {message}")]
    Invalid { origin: String, message: String },
}

/// The whole configuration of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Master seed; every random source derives its seed from it.
    pub seed: u64,
    pub sim: SimConfig,
    pub robot: RobotConfig,
    pub camera: CameraConfig,
    pub vision: VisionConfig,
    pub control: ControlConfig,
    pub reward: RewardConfig,
    pub sac: SacConfig,
    pub train: TrainConfig,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            seed: 1,
            sim: SimConfig::default(),
            robot: RobotConfig::default(),
            camera: CameraConfig::default(),
            vision: VisionConfig::default(),
            control: ControlConfig::default(),
            reward: RewardConfig::default(),
            sac: SacConfig::default(),
            train: TrainConfig::default(),
        }
    }
}
