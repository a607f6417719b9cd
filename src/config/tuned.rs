//! The shipped tuned fixed-PID configs (`configs/tuned/*.toml`, written by `sacpid tune`),
//! compiled in: the strongest non-learning baseline for each shipped model's training paths.
//! `compare` uses the one whose paths match the model's (and, of several, the one tuned with
//! the model's vision settings); nothing here is tuned on a held-out path.

use crate::config::{Config, VisionConfig};
use crate::track::group_names;

/// The training suite before hairpin_tight joined it: what the older suite tunes ran on.
const SUITE_TRAIN_9: &str = "chicane_oval,figure_eight,fork_curve_in,fork_curve_out,\
hairpin_oval,long_straight_tight,serpentine,shallow_crossings,wide_tape_fork";

/// (file, the training paths it was tuned on: a group, a name or a comma-separated list,
/// TOML text).
const TUNED: &[(&str, &str, &str)] = &[
    (
        "configs/tuned/suite-train-v3.toml",
        "suite/train",
        include_str!("../../configs/tuned/suite-train-v3.toml"),
    ),
    (
        "configs/tuned/suite-train.toml",
        SUITE_TRAIN_9,
        include_str!("../../configs/tuned/suite-train.toml"),
    ),
    (
        "configs/tuned/suite-train-v2.toml",
        SUITE_TRAIN_9,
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
            let names = names_of(on);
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

/// The path names of a `TUNED` entry's `on`: a shipped group's, else the comma-separated list.
fn names_of(on: &'static str) -> Vec<&'static str> {
    match group_names(on).as_slice() {
        [] => on.split(',').collect(),
        g => g.to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    fn owned(names: &[&str]) -> Vec<String> {
        names.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn every_shipped_tuned_config_parses_and_matches_its_paths() {
        for (file, on, text) in TUNED {
            Config::from_toml_str(text, file).unwrap_or_else(|e| panic!("{file}: {e}"));
            let paths = owned(&names_of(on));
            let vision = Config::from_toml_str(text, file).unwrap().vision;
            assert_eq!(for_paths(&paths, &vision).map(|f| f.0), Some(*file));
        }
        let default = VisionConfig::default();
        assert!(for_paths(&["hairpin_s".into()], &default).is_none());
        let general = VisionConfig {
            curvature_fit: crate::config::CurvatureFit::Circle,
            heading_weight: 0.5,
            ..VisionConfig::default()
        };
        // Today's suite/train has one tune, with general's vision (the fallback for any).
        let suite = owned(&group_names("suite/train"));
        assert!(suite.contains(&"hairpin_tight".to_string()));
        for vision in [&general, &default] {
            assert_eq!(
                for_paths(&suite, vision).map(|f| f.0),
                Some("configs/tuned/suite-train-v3.toml")
            );
        }
        // The nine-path suite before it has two: the default vision's and general's.
        let nine = owned(&names_of(SUITE_TRAIN_9));
        assert_eq!(nine.len(), 9);
        assert_eq!(
            for_paths(&nine, &default).map(|f| f.0),
            Some("configs/tuned/suite-train.toml")
        );
        assert_eq!(
            for_paths(&nine, &general).map(|f| f.0),
            Some("configs/tuned/suite-train-v2.toml")
        );
    }
}
