//! Run configuration: plain serde structs whose `Default`s hold the paper's values.
//!
//! Every field carries its unit and, where the value comes from the paper, the section.
//! `configs/default.toml` is these defaults written out; a user file only needs the keys it
//! changes (`#[serde(default)]`), and an unknown key is an error (`deny_unknown_fields`).
//! This module does not know about clap: `--set key=value` overrides arrive as strings.

mod sections;

pub use sections::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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

impl Config {
    /// Parse a TOML document; `origin` names it in errors (a file path or "--set").
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let table: toml::Table = toml::from_str(text).map_err(|e| ConfigError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        Self::from_table(table, origin)
    }

    fn from_table(table: toml::Table, origin: &str) -> Result<Self, ConfigError> {
        let cfg: Config = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| ConfigError::Parse {
                origin: origin.to_string(),
                message: e.to_string(),
            })?;
        cfg.validate().map_err(|message| ConfigError::Invalid {
            origin: origin.to_string(),
            message,
        })?;
        Ok(cfg)
    }

    /// Load `file` (or the built-in defaults) and apply `--set key=value` overrides in order.
    ///
    /// Values merge key by key onto the built-in defaults, so a file or `--set` that gives one
    /// key of a table (`control.fixed_main.kp`) keeps the table's other default values.
    pub fn load(file: Option<&Path>, overrides: &[String]) -> Result<Self, ConfigError> {
        let mut table: toml::Table =
            toml::from_str(&Config::default().to_toml()).expect("defaults serialise to TOML");
        let mut origin = "built-in defaults".to_string();
        if let Some(path) = file {
            let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
                path: path.to_path_buf(),
                source,
            })?;
            origin = path.display().to_string();
            // Deserialise the file on its own first: errors then name the file's line.
            toml::from_str::<Config>(&text).map_err(|e| ConfigError::Parse {
                origin: origin.clone(),
                message: e.to_string(),
            })?;
            let user: toml::Table = toml::from_str(&text).expect("parsed above");
            merge(&mut table, user);
        }
        for item in overrides {
            apply_override(&mut table, item)?;
        }
        if !overrides.is_empty() {
            origin = format!("{origin} with --set {}", overrides.join(" "));
        }
        Self::from_table(table, &origin)
    }

    /// The resolved config as TOML (saved next to every run, model and recording).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("config serialises")
    }

    /// Sanity checks that serde cannot express.
    pub fn validate(&self) -> Result<(), String> {
        let mut errs = Vec::new();
        let mut pos = |name: &str, v: f64| {
            if !(v.is_finite() && v > 0.0) {
                errs.push(format!("{name} must be > 0 (got {v})"));
            }
        };
        pos("sim.control_period", self.sim.control_period);
        pos("sim.timeout", self.sim.timeout);
        pos("sim.off_line_distance", self.sim.off_line_distance);
        pos("robot.track", self.robot.track);
        pos("robot.max_wheel_speed", self.robot.max_wheel_speed);
        pos("robot.max_linear_accel", self.robot.max_linear_accel);
        pos("robot.max_angular_accel", self.robot.max_angular_accel);
        pos("camera.hfov_deg", self.camera.hfov_deg);
        pos("camera.mount_height", self.camera.mount_height);
        pos("camera.pitch_deg", self.camera.pitch_deg);
        pos("vision.ec_scale", self.vision.ec_scale);
        pos("sac.lr", self.sac.lr);
        if self.sim.substeps == 0 {
            errs.push("sim.substeps must be >= 1".into());
        }
        if self.camera.width < 16 || self.camera.height < 16 {
            errs.push("camera.width and camera.height must be >= 16 px".into());
        }
        if self.camera.supersample == 0 || self.camera.supersample > 8 {
            errs.push("camera.supersample must be in 1..=8".into());
        }
        if self.vision.tau1 > self.vision.tau2 {
            errs.push(format!(
                "vision.tau1 ({}) must not exceed vision.tau2 ({})",
                self.vision.tau1, self.vision.tau2
            ));
        }
        if self.vision.topview_near >= self.vision.topview_far {
            errs.push("vision.topview_near must be < vision.topview_far".into());
        }
        if self.sac.batch_size == 0 || self.sac.hidden_units == 0 || self.sac.hidden_layers == 0 {
            errs.push("sac.batch_size, sac.hidden_units, sac.hidden_layers must be >= 1".into());
        }
        if self.sac.buffer_size < self.sac.batch_size {
            errs.push("sac.buffer_size must be >= sac.batch_size".into());
        }
        for (i, r) in self.sac.gain_ranges.iter().enumerate() {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] < r[1]) {
                errs.push(format!(
                    "sac.gain_ranges[{i}] must be [min, max] with min < max"
                ));
            }
        }
        if errs.is_empty() {
            Ok(())
        } else {
            Err(errs.join("; "))
        }
    }
}

/// Deep-merge `src` into `dst` (tables merge, other values replace).
fn merge(dst: &mut toml::Table, src: toml::Table) {
    for (k, v) in src {
        match (dst.get_mut(&k), v) {
            (Some(toml::Value::Table(d)), toml::Value::Table(s)) => merge(d, s),
            (_, v) => {
                dst.insert(k, v);
            }
        }
    }
}

/// Apply one `a.b.c=value` override to a TOML table. The value is parsed as TOML
/// (numbers, booleans, arrays, quoted strings) and falls back to a bare string.
fn apply_override(table: &mut toml::Table, item: &str) -> Result<(), ConfigError> {
    let (key, raw) = item
        .split_once('=')
        .ok_or_else(|| ConfigError::BadOverride(item.to_string()))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(ConfigError::BadOverride(item.to_string()));
    }
    let value = match toml::from_str::<toml::Table>(&format!("v = {}", raw.trim())) {
        Ok(mut t) => t.remove("v").expect("key v"),
        Err(_) => toml::Value::String(raw.trim().to_string()),
    };
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur = table;
    for part in &parts[..parts.len() - 1] {
        let entry = cur
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        cur = entry
            .as_table_mut()
            .ok_or_else(|| ConfigError::BadOverride(format!("{item}: '{part}' is not a table")))?;
    }
    cur.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_default_toml_equals_builtin_defaults() {
        let text = include_str!("../../configs/default.toml");
        let cfg = Config::from_toml_str(text, "configs/default.toml").unwrap();
        assert_eq!(cfg, Config::default());
    }

    #[test]
    fn fast_toml_parses_and_shrinks_networks() {
        let text = include_str!("../../configs/fast.toml");
        let cfg = Config::from_toml_str(text, "configs/fast.toml").unwrap();
        assert!(cfg.sac.hidden_units < Config::default().sac.hidden_units);
    }

    #[test]
    fn unknown_key_is_rejected_with_its_name() {
        let err = Config::from_toml_str("[sim]\ncontrol_perid = 0.1\n", "x.toml").unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("control_perid"), "{msg}");
        assert!(msg.contains("x.toml"), "{msg}");
    }

    #[test]
    fn set_override_changes_nested_value() {
        let cfg = Config::load(None, &["sim.control_period=0.05".into(), "seed=7".into()]).unwrap();
        assert_eq!(cfg.sim.control_period, 0.05);
        assert_eq!(cfg.seed, 7);
        let err = Config::load(None, &["sim.nope=1".into()]).unwrap_err();
        assert!(err.to_string().contains("nope"));
    }

    #[test]
    fn one_key_of_a_nested_table_keeps_the_other_defaults() {
        let cfg = Config::load(None, &["control.fixed_main.kp=5".into()]).unwrap();
        assert_eq!(cfg.control.fixed_main.kp, 5.0);
        assert_eq!(
            cfg.control.fixed_main.ki,
            Config::default().control.fixed_main.ki
        );
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("c.toml");
        std::fs::write(&f, "[control.fixed_main]\nkd = 0.5\n").unwrap();
        let cfg = Config::load(Some(&f), &[]).unwrap();
        assert_eq!(cfg.control.fixed_main.kd, 0.5);
        assert_eq!(
            cfg.control.fixed_main.kp,
            Config::default().control.fixed_main.kp
        );
    }

    #[test]
    fn unknown_key_in_a_file_names_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("c.toml");
        std::fs::write(&f, "seed = 2\n[camera]\npitch = 30\n").unwrap();
        let msg = Config::load(Some(&f), &[]).unwrap_err().to_string();
        assert!(msg.contains("line 3") && msg.contains("pitch"), "{msg}");
    }

    #[test]
    fn tau1_above_tau2_is_invalid() {
        let err = Config::from_toml_str("[vision]\ntau1 = 90\ntau2 = 80\n", "t").unwrap_err();
        assert!(err.to_string().contains("tau1"));
    }

    #[test]
    fn resolved_config_round_trips_through_toml() {
        let cfg = Config::default();
        let back = Config::from_toml_str(&cfg.to_toml(), "roundtrip").unwrap();
        assert_eq!(cfg, back);
    }
}
