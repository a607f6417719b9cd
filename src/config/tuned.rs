//! The shipped tuned fixed-PID configs (`configs/tuned/*.toml`, written by `sacpid tune`):
//! the strongest non-learning baseline for each shipped model's training paths. What each was
//! tuned on is data, `configs/tuned/index.toml`, read at run time; the files themselves are
//! embedded by `build.rs`, so the binary carries them wherever it runs. `compare` and
//! `eval --table1` use the entry whose paths match the model's (and, of several, the one tuned
//! with the model's vision settings). No entry is tuned on a held-out path (a test checks).

use crate::config::{Config, VisionConfig};
use serde::Deserialize;

include!(concat!(env!("OUT_DIR"), "/tuned_files.rs"));

/// The index's file name in `configs/tuned/`.
pub const INDEX: &str = "index.toml";

/// One `[[tuned]]` entry of the index.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Entry {
    /// File name in `configs/tuned/`.
    pub file: String,
    /// The path names it was tuned on, in the order `sacpid tune` loaded them.
    pub paths: Vec<String>,
    /// The robots it was tuned on (`sacpid tune --robots`; absent: nominal). `compare` and
    /// `eval --table1` drive the configured robot, so they take nominal entries only.
    #[serde(default, skip_serializing_if = "is_nominal")]
    pub robots: crate::config::EvalRobot,
}

fn is_nominal(r: &crate::config::EvalRobot) -> bool {
    *r == crate::config::EvalRobot::Nominal
}

/// `configs/tuned/index.toml`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Index {
    #[serde(default)]
    pub tuned: Vec<Entry>,
}

impl Index {
    /// Parse an index's text (`origin` names it in errors).
    pub fn parse(text: &str, origin: &str) -> Result<Self, crate::config::ConfigError> {
        toml::from_str(text).map_err(|e| crate::config::ConfigError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })
    }

    /// The shipped index (embedded).
    pub fn shipped() -> Self {
        let text = embedded(INDEX).expect("configs/tuned/index.toml is embedded");
        Self::parse(text, "configs/tuned/index.toml").expect("the shipped index parses (tested)")
    }

    /// Add `entry`, replacing one for the same file.
    pub fn upsert(&mut self, entry: Entry) {
        match self.tuned.iter_mut().find(|e| e.file == entry.file) {
            Some(e) => *e = entry,
            None => self.tuned.push(entry),
        }
    }
}

/// The embedded text of `configs/tuned/<file>`.
pub fn embedded(file: &str) -> Option<&'static str> {
    TUNED_FILES
        .iter()
        .find(|(n, _)| *n == file)
        .map(|(_, t)| *t)
}

/// The shipped tuned config for exactly these training paths, tuned on the nominal robot:
/// (file, TOML text). Of several,
/// the one tuned with `vision` (a model's vision settings: gains tuned under another vision
/// are not its strongest baseline), else the first in the index.
pub fn for_paths(paths: &[String], vision: &VisionConfig) -> Option<(String, &'static str)> {
    let matching: Vec<(String, &'static str)> = Index::shipped()
        .tuned
        .into_iter()
        .filter(|e| e.paths == paths && is_nominal(&e.robots))
        .filter_map(|e| embedded(&e.file).map(|text| (format!("configs/tuned/{}", e.file), text)))
        .collect();
    let same_vision = matching
        .iter()
        .find(|(file, text)| Config::from_toml_str(text, file).is_ok_and(|c| c.vision == *vision))
        .cloned();
    same_vision.or_else(|| matching.first().cloned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upsert_replaces_an_entry_for_the_same_file() {
        let mut i = Index::default();
        let e = |p: &str| Entry {
            file: "a.toml".into(),
            paths: vec![p.into()],
            robots: crate::config::EvalRobot::Nominal,
        };
        i.upsert(e("path1"));
        i.upsert(e("path2"));
        assert_eq!(i.tuned, vec![e("path2")]);
        let back = Index::parse(&toml::to_string(&i).unwrap(), "x").unwrap();
        assert_eq!(back, i);
        assert!(Index::parse("[[tuned]]\nfile = 1\n", "bad.toml").is_err());
        // A tune on randomised robots says so; a nominal one writes no `robots` key.
        i.upsert(Entry {
            file: "r.toml".into(),
            paths: vec!["path1".into()],
            robots: crate::config::EvalRobot::Randomized,
        });
        let text = toml::to_string(&i).unwrap();
        assert_eq!(text.matches("robots = \"randomized\"").count(), 1, "{text}");
        assert_eq!(Index::parse(&text, "x").unwrap(), i);
    }
}
