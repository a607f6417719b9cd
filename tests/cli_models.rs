//! The shipped models (`models/`) and the paper's experiment commands: a regression guard for
//! vision, control and model loading, and clear errors for bad arguments.

mod common;

use common::{sacpid, stderr};
use std::path::Path;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `eval --model M --path P --episodes 1` cut to `secs` of simulated time: every episode must
/// still be on the line when the cut comes (status timeout, not off_line) and have driven far.
fn drives_a_segment(model: &str, path: &str, secs: f64, min_distance: f64) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ev");
    let out_s = out.to_string_lossy().into_owned();
    let timeout = format!("sim.timeout={secs}");
    let o = sacpid(
        repo(),
        &[
            "eval",
            "--model",
            model,
            "--path",
            path,
            "--episodes",
            "2",
            "--seed",
            "1",
            "--set",
            &timeout,
            "--out",
            &out_s,
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let mut rd = csv::Reader::from_path(out.join("episodes.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    let h = rd.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    assert_eq!(rows.len(), 2);
    for r in &rows {
        let status = &r[col("status")];
        let dist: f64 = r[col("distance_m")].parse().unwrap();
        assert!(
            status == "timeout" || status == "goal",
            "{model} on {path}: {status}"
        );
        assert!(dist >= min_distance, "{model} on {path}: drove {dist} m");
    }
}

#[test]
fn the_shipped_general_model_drives_a_hairpin_segment_of_a_held_out_path() {
    // 40 s of hairpin_s: the 4 m straight, its R = 0.45 m hairpin (the suite's tightest
    // held-out turn, where the tuned fixed gains of the nine-path suite failed 215 of 250
    // times), the 1.5 m leg and the R = 0.55 m hairpin of the opposite sense.
    drives_a_segment("general", "hairpin_s", 40.0, 11.0);
}

#[test]
fn the_shipped_model4_drives_a_segment_of_path4_with_forks_and_crossings() {
    drives_a_segment("model4", "path4", 40.0, 11.0);
}

#[test]
fn experiment_commands_reject_bad_models_paths_and_episode_counts() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (args, expect) in [
        (vec!["compare", "--fuzzy", "--model", "nope"], "nope"),
        (
            vec!["compare", "--fuzzy", "--model", "x", "--episodes", "0"],
            "--episodes",
        ),
        (vec!["eval", "--table1", "--episodes", "0"], "--episodes"),
        (vec!["compare", "--fuzzy", "--path", "path9"], "path9"),
    ] {
        let o = sacpid(d, &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{args:?}: {}", stderr(&o));
    }
    // From a folder without models/, table1 names the missing model.
    let o = sacpid(d, &["eval", "--table1", "--episodes", "1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("model1"), "{}", stderr(&o));
}
