//! The shipped tuned fixed-PID configs (`configs/tuned/*.toml`, written by `sacpid tune`),
//! compiled in: the strongest non-learning baseline for each shipped model's training paths.
//! `compare` uses the one whose paths match the model's; nothing here is tuned on a held-out
//! path.

use crate::track::group_names;

/// (file, the training paths it was tuned on, TOML text).
const TUNED: &[(&str, &str, &str)] = &[
    (
        "configs/tuned/suite-train.toml",
        "suite/train",
        include_str!("../../configs/tuned/suite-train.toml"),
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

/// The shipped tuned config for exactly these training paths: (file name, TOML text).
pub fn for_paths(paths: &[String]) -> Option<(&'static str, &'static str)> {
    TUNED.iter().find_map(|(file, on, text)| {
        let names = match group_names(on).as_slice() {
            [] => vec![*on],
            g => g.to_vec(),
        };
        (names.len() == paths.len() && names.iter().zip(paths).all(|(a, b)| *a == b))
            .then_some((*file, *text))
    })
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
            assert_eq!(for_paths(&paths).map(|f| f.0), Some(*file));
        }
        assert!(for_paths(&["hairpin_s".into()]).is_none());
    }
}
