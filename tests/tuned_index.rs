//! The tuned-config index (`configs/tuned/index.toml`) against the shipped paths: every
//! entry is shipped, parses, names known training paths (never a held-out one), and
//! `compare`'s choice of baseline follows the paths and the vision settings.

use sacpid::config::tuned::{INDEX, Index, TUNED_FILES, embedded, for_paths};
use sacpid::config::{Config, CurvatureFit, VisionConfig};
use sacpid::track::{Track, group_names, is_heldout};

fn owned(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| s.to_string()).collect()
}

/// The vision settings of a shipped config's text.
fn vision_of(text: &str, file: &str) -> VisionConfig {
    Config::from_toml_str(text, file).unwrap().vision
}

/// `paths` without the names in `drop` (an earlier edition of the suite).
fn without(paths: &[String], drop: &[&str]) -> Vec<String> {
    paths
        .iter()
        .filter(|n| !drop.contains(&n.as_str()))
        .cloned()
        .collect()
}

#[test]
fn every_indexed_config_is_shipped_parses_and_was_tuned_on_known_non_heldout_paths() {
    let index = Index::shipped();
    assert!(index.tuned.len() >= 7);
    for e in &index.tuned {
        let text = embedded(&e.file).unwrap_or_else(|| panic!("{} not shipped", e.file));
        Config::from_toml_str(text, &e.file).unwrap_or_else(|err| panic!("{}: {err}", e.file));
        for p in &e.paths {
            assert!(Track::load(p).is_ok(), "{}: unknown path {p}", e.file);
            assert!(!is_heldout(p), "{} was tuned on held-out {p}", e.file);
        }
    }
    for (name, _) in TUNED_FILES.iter().filter(|(n, _)| *n != INDEX) {
        assert!(
            index.tuned.iter().any(|e| e.file == *name),
            "{name} not indexed"
        );
    }
}

#[test]
fn the_baseline_is_the_one_tuned_on_the_same_paths_with_the_same_vision() {
    let default = VisionConfig::default();
    assert!(for_paths(&["hairpin_s".into()], &default).is_none());
    let general = VisionConfig {
        curvature_fit: CurvatureFit::Circle,
        heading_weight: 0.5,
        ..VisionConfig::default()
    };
    let file = |paths: &[String], v: &VisionConfig| for_paths(paths, v).map(|f| f.0);
    let robot = vision_of(
        include_str!("../models/robot/config.toml"),
        "models/robot/config.toml",
    );
    assert!(robot.track_weight > 0.0);
    // Today's suite/train: fifteen paths, one tune on all of them (with the line memory),
    // the baseline for any vision on them, robot's included.
    let all = owned(&group_names("suite/train"));
    assert_eq!(all.len(), 15);
    for vision in [&general, &default, &robot] {
        assert_eq!(
            file(&all, vision).as_deref(),
            Some("configs/tuned/suite-train-v6-memory.toml")
        );
    }
    // The fourteen paths the earlier models/robot was trained on (before
    // wide_tape_shallow_forks joined).
    let suite = without(&all, &["wide_tape_shallow_forks"]);
    for vision in [&general, &default, &robot] {
        assert_eq!(
            file(&suite, vision).as_deref(),
            Some("configs/tuned/suite-train-v5-memory.toml")
        );
    }
    // The twelve paths the earlier models/robot runs were trained on (before the crossing
    // and tight-bend paths joined) have two tunes: with general's vision (the fallback for
    // any) and with the line memory on.
    // Those runs' vision is the line memory with the presence values of the time (the
    // current models/robot records today's, so it falls back to the first).
    let twelve = without(&suite, &["eight_crossings", "fork_tight_bends"]);
    let memory_then = vision_of(
        include_str!("../configs/tuned/suite-train-v4-memory.toml"),
        "configs/tuned/suite-train-v4-memory.toml",
    );
    assert!(memory_then.track_weight > 0.0);
    for (vision, tune) in [
        (&general, "suite-train-v4.toml"),
        (&default, "suite-train-v4.toml"),
        (&robot, "suite-train-v4.toml"),
        (&memory_then, "suite-train-v4-memory.toml"),
    ] {
        assert_eq!(file(&twelve, vision), Some(format!("configs/tuned/{tune}")));
    }
    // The ten-path suite general was trained on (before the two fork paths joined).
    let ten = without(&twelve, &["fork_curve_out_shallow", "fork_straights_tight"]);
    assert_eq!(
        file(&ten, &general).as_deref(),
        Some("configs/tuned/suite-train-v3.toml")
    );
    // The nine-path suite before hairpin_tight joined it: the default vision's and general's.
    let nine = without(&ten, &["hairpin_tight"]);
    assert_eq!(nine.len(), 9);
    assert_eq!(
        file(&nine, &default).as_deref(),
        Some("configs/tuned/suite-train.toml")
    );
    assert_eq!(
        file(&nine, &general).as_deref(),
        Some("configs/tuned/suite-train-v2.toml")
    );
    assert_eq!(
        file(&owned(&["path3"]), &default).as_deref(),
        Some("configs/tuned/path3.toml")
    );
}
