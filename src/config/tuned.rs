//! The shipped tuned fixed-PID configs (`configs/tuned/*.toml`, written by `sacpid tune`),
//! compiled in: the strongest non-learning baseline for each shipped model's training paths.
//! `compare` uses the one whose paths match the model's (and, of several, the one tuned with
//! the model's vision settings); nothing here is tuned on a held-out path.

use crate::config::{Config, VisionConfig};
use crate::track::group_names;

/// (file, the training paths it was tuned on, TOML text).
const TUNED: &[(&str, &str, &str)] = &[
    (
        "configs/tuned/suite-train.toml",
        "suite/train",
        include_str!("../../configs/tuned/suite-train.toml"),
    ),
    (
        "configs/tuned/suite-train-v2.toml",
        "suite/train",
        include_str!("../../configs/tuned/suite-train-v2.toml"),
    ),
    (
        "configs/tuned/path1.toml",
        "path1",
        include_str!("../../configs/tuned/path1.toml"),
    ),
    (
        "configs/tuned/path2.toml",
        "path2",
        include_str!("../../configs/tuned/path2.toml"),
    ),
    (
        "configs/tuned/path3.toml",
        "path3",
        include_str!("../../configs/tuned/path3.toml"),
    ),
    (
        "configs/tuned/path4.toml",
        "path4",
        include_str!("../../configs/tuned/path4.toml"),
    ),
];

/// The shipped tuned config for exactly these training paths: (file name, TOML text). Of
/// several, the one tuned with `vision` (a model's vision settings: gains tuned under another
/// vision are not its strongest baseline), else the first.
pub fn for_paths(paths: &[String], vision: &VisionConfig) -> Option<(&'static str, &'static str)> {
    let matching: Vec<(&'static str, &'static str)> = TUNED
        .iter()
        .filter(|(_, on, _)| {
            let names = match group_names(on).as_slice() {
                [] => vec![*on],
                g => g.to_vec(),
            };
            names.len() == paths.len() && names.iter().zip(paths).all(|(a, b)| *a == b)
        })
        .map(|(file, _, text)| (*file, *text))
        .collect();
    let same_vision = matching
        .iter()
        .copied()
        .find(|(file, text)| Config::from_toml_str(text, file).is_ok_and(|c| c.vision == *vision));
    same_vision.or_else(|| matching.first().copied())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    #[test]
    fn every_shipped_tuned_config_parses_and_matches_its_paths() {
        for (file, on, text) in TUNED {
            Config::from_toml_str(text, file).unwrap_or_else(|e| panic!("{file}: {e}"));
            let paths: Vec<String> = match group_names(on).as_slice() {
                [] => vec![on.to_string()],
                g => g.iter().map(|s| s.to_string()).collect(),
            };
            let vision = Config::from_toml_str(text, file).unwrap().vision;
            assert_eq!(for_paths(&paths, &vision).map(|f| f.0), Some(*file));
        }
        let default = VisionConfig::default();
        assert!(for_paths(&["hairpin_s".into()], &default).is_none());
        // Several for suite/train: the default vision gets the first, general's its own.
        let suite: Vec<String> = group_names("suite/train")
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(
            for_paths(&suite, &default).map(|f| f.0),
            Some("configs/tuned/suite-train.toml")
        );
        let general = VisionConfig {
            curvature_fit: crate::config::CurvatureFit::Circle,
            heading_weight: 0.5,
            ..VisionConfig::default()
        };
        assert_eq!(
            for_paths(&suite, &general).map(|f| f.0),
            Some("configs/tuned/suite-train-v2.toml")
        );
    }
}
