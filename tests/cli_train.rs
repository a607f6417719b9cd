//! End-to-end tests of `sacpid train` / `eval --model`: a tiny run, exact resume, Ctrl-C,
//! and clear errors for missing or corrupt models.

mod common;

use common::{fixture, sacpid, stderr};
use std::path::Path;
use std::process::Command;

fn tiny() -> String {
    fixture("tiny.toml")
}

/// `sacpid train --path path1 --config tests/data/tiny.toml extra...` in `d`.
fn train_tiny(d: &Path, extra: &[&str]) -> std::process::Output {
    let tiny = tiny();
    let mut args = vec!["train", "--path", "path1", "--config", &tiny];
    args.extend_from_slice(extra);
    sacpid(d, &args)
}

/// metrics.csv without the wall-time column.
fn metrics(run: &Path) -> Vec<String> {
    std::fs::read_to_string(run.join("metrics.csv"))
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect()
}

#[test]
fn train_writes_a_run_folder_and_a_model_that_eval_loads() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = train_tiny(d, &["--name", "m1", "--out", "run"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "config.toml",
        "metrics.csv",
        "summary.json",
        "success.png",
        "return.png",
        "error.png",
        "checkpoint/state.json",
    ] {
        assert!(d.join("run").join(f).is_file(), "missing {f}");
    }
    for f in ["policy.bpk", "config.toml", "summary.json"] {
        assert!(
            d.join("models/m1").join(f).is_file(),
            "missing model file {f}"
        );
    }
    let rows = metrics(&d.join("run"));
    assert_eq!(rows.len(), 5, "header + 4 episodes");
    assert!(rows[0].starts_with("episode,env_steps,updates,success"));
    // Periodic deterministic evaluation every 2 episodes (eval_success column filled).
    let eval_col = |r: &str| r.split(',').nth(21).unwrap().to_string();
    assert!(
        eval_col(&rows[1]).is_empty() && !eval_col(&rows[2]).is_empty(),
        "{rows:?}"
    );
    // Two deterministic episodes of a model; its JSON row.
    let eval = |model: &str, out: &str| {
        let o = sacpid(
            d,
            &[
                "eval",
                "--model",
                model,
                "--path",
                "path1",
                "--episodes",
                "2",
                "--json",
                "--out",
                out,
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["rows"][0].clone()
    };
    let row = eval("m1", "ev");
    assert_eq!(row["model"], "m1");
    assert_eq!(row["controller"], "sac-pid");
    assert_eq!(row["episodes"], 2);
    // A run's checkpoint folder is a model too (to evaluate a run in progress), and at the
    // end of training it holds the same policy as the saved model: the same deterministic
    // episodes give the same tracking error.
    assert_eq!(
        eval("run/checkpoint", "ev2")["x4_abs_mean"],
        row["x4_abs_mean"]
    );
}

#[test]
fn resumed_run_equals_the_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let full = train_tiny(d, &["--out", "full", "--models-dir", "m"]);
    assert!(
        full.status.success(),
        "{}",
        String::from_utf8_lossy(&full.stderr)
    );
    let a = train_tiny(
        d,
        &["--episodes", "2", "--out", "part", "--models-dir", "m"],
    );
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let b = sacpid(
        d,
        &[
            "train",
            "--path",
            "path1",
            "--resume",
            "part",
            "--episodes",
            "4",
            "--models-dir",
            "m",
        ],
    );
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
    assert_eq!(metrics(&d.join("full")), metrics(&d.join("part")));
}

#[test]
fn ctrl_c_saves_a_checkpoint_and_exits_nonzero() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let child = Command::new(env!("CARGO_BIN_EXE_sacpid"))
        .current_dir(d)
        .args([
            "train",
            "--path",
            "path1",
            "--config",
            &tiny(),
            "--episodes",
            "500",
            "--out",
            "run",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let csv = d.join("run/metrics.csv");
    let t0 = std::time::Instant::now();
    while !csv.exists() && t0.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(csv.exists(), "no episode finished");
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("interrupted") && err.contains("--resume"),
        "{err}"
    );
    assert!(d.join("run/checkpoint/state.json").is_file());
    // No temporary folders are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(d.join("run"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn missing_or_corrupt_model_gives_a_clear_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = sacpid(d, &["eval", "--model", "nope", "--path", "path1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("models/nope"));
    let o = train_tiny(d, &["--episodes", "1", "--name", "m", "--out", "r"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(d.join("models/m/policy.bpk"), b"garbage").unwrap();
    let o = sacpid(
        d,
        &["eval", "--model", "m", "--path", "path1", "--episodes", "1"],
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("policy.bpk") && e.contains("corrupt"), "{e}");
}

#[test]
fn train_on_an_unknown_path_exits_2_and_leaves_no_run_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = sacpid(d, &["train", "--path", "path9", "--out", "r"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("path9"), "{}", stderr(&o));
    assert!(!d.join("r").exists(), "a run folder was left behind");
    assert!(!d.join("runs").exists(), "a run folder was left behind");
}

#[test]
fn a_diverging_run_stops_with_a_clear_error_and_saves_no_model() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = train_tiny(d, &["--set", "sac.lr=1e30", "--name", "m", "--out", "r"]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("training diverged: non-finite loss"), "{e}");
    assert!(e.contains("no checkpoint was written"), "{e}");
    assert!(!d.join("models/m").exists(), "a diverged run saved a model");
}
