//! Layers of a configuration: a `--config` file or camera calibration merged onto a base,
//! `--set key=value` overrides, and the key-by-key difference of two configs (what
//! `eval --model` prints and refuses).

use super::run::{Config, ConfigError};
use super::sections::CameraConfig;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One TOML document merged onto a config: a `--config` file or a camera calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// Where it came from (a file path), for error messages.
    pub origin: String,
    pub table: toml::Table,
}

impl Layer {
    /// Read a config file: it must parse as a config on its own (so errors name its line).
    pub fn config_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let origin = path.display().to_string();
        toml::from_str::<Config>(&text).map_err(|e| ConfigError::Parse {
            origin: origin.clone(),
            message: e.to_string(),
        })?;
        let table = toml::from_str(&text).expect("parsed above");
        Ok(Self { origin, table })
    }

    /// Read a camera calibration: a bare `[camera]`-section table (CameraConfig keys), or a
    /// file whose only table is `[camera]`. It becomes the config's `camera` section.
    pub fn camera_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let origin = format!("camera calibration {}", path.display());
        let parse_err = |message: String| ConfigError::Parse {
            origin: origin.clone(),
            message,
        };
        let mut table: toml::Table = toml::from_str(&text).map_err(|e| parse_err(e.to_string()))?;
        let camera = match table.remove("camera") {
            Some(toml::Value::Table(t)) if table.is_empty() => t,
            Some(_) => return Err(parse_err("expected only a [camera] table".into())),
            None => table,
        };
        toml::Value::Table(camera.clone())
            .try_into::<CameraConfig>()
            .map_err(|e| parse_err(e.to_string()))?;
        let mut table = toml::Table::new();
        table.insert("camera".into(), toml::Value::Table(camera));
        Ok(Self { origin, table })
    }
}

/// The user's changes to a base config, applied key by key: the `--config` file, then each
/// `--set key=value` in order. `eval --model` applies them onto the model's own config,
/// everything else onto the built-in defaults.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    pub file: Option<PathBuf>,
    pub set: Vec<String>,
}

impl Overrides {
    /// No `--config` and no `--set`.
    pub fn is_empty(&self) -> bool {
        self.file.is_none() && self.set.is_empty()
    }

    /// `base` with these overrides; `origin` names the base in errors.
    pub fn apply(&self, base: &Config, origin: &str) -> Result<Config, ConfigError> {
        let layers = match &self.file {
            Some(f) => vec![Layer::config_file(f)?],
            None => Vec::new(),
        };
        Config::resolve(base, origin, &layers, &self.set)
    }
}

/// One key whose value differs between two configs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Change {
    /// Dotted key, e.g. `robot.command_delay`.
    pub key: String,
    /// The value in the first config (TOML), or `-` where absent.
    pub from: String,
    /// The value in the second config (TOML).
    pub to: String,
}

impl std::fmt::Display for Change {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {} -> {}", self.key, self.from, self.to)
    }
}

/// The keys (leaves, dotted) where `b` differs from `a`, in key order.
pub fn diff(a: &Config, b: &Config) -> Vec<Change> {
    fn flat(prefix: &str, t: &toml::Table, out: &mut std::collections::BTreeMap<String, String>) {
        for (k, v) in t {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(t) => flat(&key, t, out),
                v => {
                    out.insert(key, v.to_string());
                }
            }
        }
    }
    let table = |c: &Config| -> toml::Table { toml::from_str(&c.to_toml()).expect("serialises") };
    let (mut fa, mut fb) = (Default::default(), Default::default());
    flat("", &table(a), &mut fa);
    flat("", &table(b), &mut fb);
    fb.into_iter()
        .filter(|(k, v)| fa.get(k) != Some(v))
        .map(|(key, to)| Change {
            from: fa.get(&key).cloned().unwrap_or_else(|| "-".into()),
            key,
            to,
        })
        .collect()
}

/// Keys that change what a trained policy's inputs or outputs mean: the SAC section (network
/// shape, gain ranges), the e_c scaling and curvature fit, and the camera image size.
/// `eval --model` refuses to override them without `--force`.
pub fn changes_policy_meaning(key: &str) -> bool {
    key.starts_with("sac.")
        || matches!(
            key,
            "vision.ec_scale" | "vision.curvature_fit" | "camera.width" | "camera.height"
        )
}

/// Deep-merge `src` into `dst` (tables merge, other values replace).
pub(super) fn merge(dst: &mut toml::Table, src: toml::Table) {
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
pub(super) fn apply_override(table: &mut toml::Table, item: &str) -> Result<(), ConfigError> {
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
