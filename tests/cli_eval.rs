//! End-to-end tests of `sacpid eval` with the baselines, in a temp dir.

mod common;

use common::{fixture, sacpid, stderr};

#[test]
fn eval_json_has_the_table_shape_and_an_easy_loop_is_always_completed() {
    let dir = tempfile::tempdir().unwrap();
    for controller in ["pid", "fuzzy"] {
        let straight = fixture("straight.toml");
        let o = sacpid(
            dir.path(),
            &[
                "eval",
                "--controller",
                controller,
                "--path",
                &straight,
                "--episodes",
                "6",
                "--seed",
                "5",
                "--json",
                "--out",
                controller,
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let rows = v["rows"].as_array().unwrap();
        assert_eq!(rows.len(), 1);
        let r = &rows[0];
        for key in [
            "path",
            "controller",
            "model",
            "episodes",
            "successes",
            "success_rate",
            "velocity_mean",
            "velocity_std",
            "x4_abs_mean",
            "iteration_us",
        ] {
            assert!(r.get(key).is_some(), "missing {key} in {r}");
        }
        assert_eq!(r["controller"], controller);
        assert_eq!(r["episodes"], 6);
        assert_eq!(r["successes"], 6, "{r}");
        let v_mean = r["velocity_mean"].as_f64().unwrap();
        assert!((0.1..=0.35).contains(&v_mean), "{v_mean}");
        // The run folder holds the config, per-episode CSV and the plots.
        let run = dir.path().join(controller);
        for f in [
            "config.toml",
            "episodes.csv",
            "results.json",
            "trajectory_straight.png",
            "x4_straight.png",
            "gains_main_straight.png",
            "gains_aux_straight.png",
        ] {
            assert!(run.join(f).is_file(), "missing {f}");
        }
        let csv = std::fs::read_to_string(run.join("episodes.csv")).unwrap();
        assert_eq!(csv.lines().count(), 7);
    }
}

#[test]
fn test_is_an_alias_of_eval() {
    let dir = tempfile::tempdir().unwrap();
    let o = sacpid(
        dir.path(),
        &[
            "test",
            "--controller",
            "pid",
            "--path",
            "path1",
            "--episodes",
            "1",
            "--out",
            "r",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("path1"));
}

/// The heading rule at junctions (`vision.heading_weight`) on the training-suite paths where
/// the paper's rule loses the line: a fork leaving a bend outward, crossings at 15-30 degrees
/// and a fork on a straight of 50 mm tape. The same fixed gains and episodes with the rule
/// off and on: at most one lap fewer on a path (20 episodes cannot resolve one lap: the
/// 50-episode blocks in the README can), more in all.
#[test]
fn the_heading_rule_completes_more_laps_where_forks_and_crossings_mislead_the_paper_rule() {
    let dir = tempfile::tempdir().unwrap();
    let successes = |weight: &str| -> Vec<u64> {
        let set = format!("vision.heading_weight={weight}");
        let paths = "fork_curve_out,shallow_crossings,wide_tape_fork";
        let out = format!("w{weight}");
        pid_successes(
            dir.path(),
            "suite-train-circle.toml",
            paths,
            20,
            &[&set],
            &out,
        )
    };
    let (paper, heading) = (successes("0"), successes("0.5"));
    for (p, h) in paper.iter().zip(&heading) {
        assert!(
            h + 1 >= *p,
            "paper rule {paper:?}, heading rule {heading:?}"
        );
    }
    let (p, h): (u64, u64) = (paper.iter().sum(), heading.iter().sum());
    assert!(h > p, "paper rule {paper:?}, heading rule {heading:?}");
}

/// The fixed PID with the line memory (suite-train-v5-memory) past the shallow forks of
/// wide_tape_shallow_forks (48 mm tape, 20 and 22 degrees on straights): every lap on the
/// main line. Before the line below a split was measured without the merging branch's pull
/// (vision/below.rs), 7 of these 10 seeds completed (15 of 20 at seeds 1-20).
#[test]
fn the_line_memory_holds_the_main_line_past_shallow_forks_on_wide_tape() {
    let dir = tempfile::tempdir().unwrap();
    let tuned = "suite-train-v5-memory.toml";
    let n = pid_successes(dir.path(), tuned, "wide_tape_shallow_forks", 10, &[], "run");
    assert_eq!(n, [10]);
}

/// Successes per path of the fixed PID in `configs/tuned/{tuned}` on `paths`, `episodes`
/// jittered episodes from seed 1 with the `set` overrides, run in `dir` into folder `out`.
fn pid_successes(
    dir: &std::path::Path,
    tuned: &str,
    paths: &str,
    episodes: u32,
    set: &[&str],
    out: &str,
) -> Vec<u64> {
    let gains = format!("{}/configs/tuned/{tuned}", env!("CARGO_MANIFEST_DIR"));
    let episodes = episodes.to_string();
    let mut args = vec![
        "eval",
        "--controller",
        "pid",
        "--config",
        &gains,
        "--path",
        paths,
    ];
    args.extend([
        "--episodes",
        &episodes,
        "--seed",
        "1",
        "--json",
        "--out",
        out,
    ]);
    for kv in set {
        args.extend(["--set", kv]);
    }
    let o = sacpid(dir, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["successes"].as_u64().unwrap())
        .collect()
}
