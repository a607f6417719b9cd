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

/// `sacpid eval --model model --path path1 --episodes n --json --out out` in `d`: its row.
fn eval_row(d: &Path, model: &str, episodes: usize, out: &str) -> serde_json::Value {
    let n = episodes.to_string();
    let args = [
        "eval",
        "--model",
        model,
        "--path",
        "path1",
        "--episodes",
        &n,
        "--json",
        "--out",
        out,
    ];
    let o = sacpid(d, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v["rows"][0].clone()
}

/// `sacpid train --path path1 --resume run --episodes n --models-dir models` in `d`.
fn resume_tiny(d: &Path, run: &str, episodes: u32, models: &str) -> std::process::Output {
    let n = episodes.to_string();
    let args = [
        "train",
        "--path",
        "path1",
        "--resume",
        run,
        "--episodes",
        &n,
        "--models-dir",
        models,
    ];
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
    let eval = |model: &str, out: &str| eval_row(d, model, 2, out);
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
    let b = resume_tiny(d, "part", 4, "m");
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
    assert_eq!(metrics(&d.join("full")), metrics(&d.join("part")));
}

#[test]
fn ctrl_c_mid_episode_drops_it_and_the_resumed_run_equals_the_uninterrupted_one() {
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
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "Ctrl-C exits 130: {err}");
    assert!(
        err.contains("interrupted") && err.contains("dropped") && err.contains("--resume"),
        "{err}"
    );
    // stderr is a pipe here, not a terminal: plain progress lines, one per finished episode.
    assert!(
        err.lines()
            .any(|l| l.starts_with("train path1 ") && l.contains("episodes | success ")),
        "{err}"
    );
    let state: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(d.join("run/checkpoint/state.json")).unwrap(),
    )
    .unwrap();
    let done = state["episode"].as_u64().unwrap() as usize;
    assert_eq!(
        metrics(&d.join("run")).len(),
        done + 1,
        "one row per kept episode"
    );
    // No temporary folders are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(d.join("run"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // The dropped episode is replayed exactly: resumed to 4 episodes, the run equals an
    // uninterrupted 4-episode run (only when the interrupt came before episode 4 ended).
    if done < 4 {
        let b = sacpid(
            d,
            &[
                "train",
                "--path",
                "path1",
                "--resume",
                "run",
                "--episodes",
                "4",
                "--models-dir",
                "m",
            ],
        );
        assert!(b.status.success(), "{}", stderr(&b));
        let full = train_tiny(d, &["--out", "full", "--models-dir", "m"]);
        assert!(full.status.success(), "{}", stderr(&full));
        assert_eq!(metrics(&d.join("full")), metrics(&d.join("run")));
    }
}

#[test]
fn training_on_several_paths_saves_a_model_that_evaluates() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let straight = fixture("straight.toml");
    let paths = format!("path1,{straight}");
    let o = sacpid(
        d,
        &[
            "train",
            "--path",
            &paths,
            "--config",
            &tiny(),
            "--episodes",
            "3",
            "--name",
            "mm",
            "--out",
            "run",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = metrics(&d.join("run"));
    let header: Vec<&str> = rows[0].split(',').collect();
    let col = header.iter().position(|c| *c == "path").unwrap();
    for r in &rows[1..] {
        let p = r.split(',').nth(col).unwrap();
        let base = p.trim_end_matches("~rev");
        assert!(base == "path1" || base == "straight", "{p}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("models/mm/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["paths"], serde_json::json!(["path1", "straight"]));
    let o = sacpid(
        d,
        &[
            "eval",
            "--model",
            "mm",
            "--path",
            &straight,
            "--episodes",
            "1",
            "--json",
            "--out",
            "ev",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["rows"][0]["model"], "mm");
}

#[test]
fn held_out_paths_are_refused_for_training_and_tuning() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for args in [
        vec!["train", "--path", "suite/heldout"],
        vec!["train", "--path", "path1,hairpin_s"],
        vec!["tune", "--path", "wide_hairpins"],
    ] {
        let o = sacpid(d, &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("held-out"), "{}", stderr(&o));
    }
    assert!(!d.join("runs").exists());
}

#[test]
fn tune_finds_gains_that_complete_a_tiny_path_and_writes_a_config_eval_uses() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let straight = fixture("straight.toml");
    let o = sacpid(
        d,
        &[
            "tune",
            "--path",
            &straight,
            "--budget",
            "6",
            "--episodes",
            "2",
            "--seed",
            "3",
            "--json",
            "--out",
            "t",
            "-o",
            "tuned.toml",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["success_rate"], 1.0, "{v}");
    assert_eq!(v["gains"].as_array().unwrap().len(), 6);
    assert!(d.join("t/tuned.toml").is_file() && d.join("t/candidates.txt").is_file());
    // The table lists every candidate it tried.
    assert!(stderr(&o).contains("6 candidates"), "{}", stderr(&o));
    let o = sacpid(
        d,
        &[
            "eval",
            "--controller",
            "pid",
            "--config",
            "tuned.toml",
            "--path",
            &straight,
            "--episodes",
            "2",
            "--seed",
            "3",
            "--json",
            "--out",
            "ev",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["rows"][0]["successes"], 2);
    let cfg: toml::Table =
        toml::from_str(&std::fs::read_to_string(d.join("ev/config.toml")).unwrap()).unwrap();
    assert_eq!(
        cfg["control"]["fixed_main"]["kp"].as_float().unwrap(),
        v["gains"][0].as_f64().unwrap()
    );
}

#[test]
fn tune_on_randomized_robots_repeats_with_its_seed_and_is_indexed_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let straight = fixture("straight.toml");
    let tune = |jobs: &str, robots: &str, out: &str, extra: &[&str]| {
        let mut args = vec![
            "tune",
            "--path",
            &straight,
            "--budget",
            "4",
            "--episodes",
            "3",
            "--seed",
            "3",
            "--json",
            "--jobs",
            jobs,
            "--robots",
            robots,
            "--out",
            out,
        ];
        args.extend_from_slice(extra);
        sacpid(d, &args)
    };
    let rz = [
        "--set",
        "train.randomize.enabled=true",
        "--set",
        "train.randomize.command_delay_max=3",
    ];
    // Refused without train.randomize: exit 2, the option named, no run folder.
    let o = tune("1", "randomized", "no", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("train.randomize.enabled"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("no").exists());
    // An index beside the output: the entry records the robots.
    std::fs::create_dir(d.join("tuned")).unwrap();
    std::fs::write(d.join("tuned/index.toml"), "# index\n").unwrap();
    let mut with_out = rz.to_vec();
    with_out.extend_from_slice(&["-o", "tuned/r.toml"]);
    let a = tune("1", "randomized", "a", &with_out);
    assert!(a.status.success(), "{}", stderr(&a));
    let b = tune("2", "randomized", "b", &rz);
    assert!(b.status.success(), "{}", stderr(&b));
    let n = tune("1", "nominal", "n", &rz);
    assert!(n.status.success(), "{}", stderr(&n));
    let json = |o: &std::process::Output| -> serde_json::Value {
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let (va, vb, vn) = (json(&a), json(&b), json(&n));
    assert_eq!(va["robots"], "randomized");
    assert_eq!(vn["robots"], "nominal");
    // The same seed gives the same search, whatever the thread count.
    for k in ["gains", "success_rate", "x4_abs_mean"] {
        assert_eq!(va[k], vb[k], "{k}");
    }
    // The drawn robots (delays up to 3 periods, other lags) track differently from the
    // configured one.
    assert_ne!(va["x4_abs_mean"], vn["x4_abs_mean"]);
    let header = std::fs::read_to_string(d.join("tuned/r.toml")).unwrap();
    assert!(
        header.contains("every episode on its own robot from train.randomize: command delay 0-3"),
        "{header}"
    );
    let index = std::fs::read_to_string(d.join("tuned/index.toml")).unwrap();
    assert!(
        index.contains("file = \"r.toml\"") && index.contains("robots = \"randomized\""),
        "{index}"
    );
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

#[test]
fn keep_best_ships_the_best_evaluated_policy_and_resumes_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let kb = ["--set", "train.keep_best=true"];
    let full = train_tiny(
        d,
        &[&kb[..], &["--out", "full", "--models-dir", "mf"]].concat(),
    );
    assert!(full.status.success(), "{}", stderr(&full));
    let summary = |p: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join(p)).unwrap()).unwrap()
    };
    let s = summary("mf/model-path1/summary.json");
    let sel = &s["selected"];
    let (ep, best) = (
        sel["episode"].as_u64().unwrap(),
        sel["eval_success"].as_f64().unwrap(),
    );
    assert!(ep <= 4 && ep % 2 == 0, "selected after episode {ep}");
    // The selected evaluation is at least as good as every periodic evaluation of the run.
    let rows = metrics(&d.join("full"));
    let evals: Vec<f64> = rows[1..]
        .iter()
        .filter_map(|r| r.split(',').nth(21).unwrap().parse().ok())
        .collect();
    assert_eq!(evals.len(), 2, "{rows:?}");
    assert!(evals.iter().all(|e| *e <= best), "{evals:?} vs {best}");
    if ep > 0 {
        let at = rows[ep as usize]
            .split(',')
            .nth(21)
            .unwrap()
            .parse::<f64>()
            .unwrap();
        assert_eq!(at, best, "the metrics row of the selected episode");
    }
    // Stopped after 2 episodes and resumed: same metrics, same selection, same shipped policy.
    let a = train_tiny(
        d,
        &[
            &kb[..],
            &["--episodes", "2", "--out", "part", "--models-dir", "mp"],
        ]
        .concat(),
    );
    assert!(a.status.success(), "{}", stderr(&a));
    let b = resume_tiny(d, "part", 4, "mp");
    assert!(b.status.success(), "{}", stderr(&b));
    assert_eq!(metrics(&d.join("full")), metrics(&d.join("part")));
    assert_eq!(summary("mp/model-path1/summary.json")["selected"], *sel);
    let x4 = |model: &str, out: &str| eval_row(d, model, 1, out)["x4_abs_mean"].clone();
    assert_eq!(x4("mf/model-path1", "e1"), x4("mp/model-path1", "e2"));
    // Selection needs periodic evaluations.
    let o = train_tiny(
        d,
        &[&kb[..], &["--set", "train.eval_every=0", "--out", "bad"]].concat(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("train.keep_best"), "{}", stderr(&o));
}

#[test]
fn failure_weighted_path_sampling_counts_every_lane_and_resumes_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let paths = format!("path1,{}", fixture("straight.toml"));
    let run = |out: &str, episodes: &str, resume: bool| {
        let mut args = vec!["train", "--path", &paths, "--episodes", episodes];
        let tiny = tiny();
        if resume {
            args.extend_from_slice(&["--resume", out]);
        } else {
            args.extend_from_slice(&["--config", &tiny, "--out", out]);
            args.extend_from_slice(&["--set", "train.path_sampling=failures"]);
        }
        args.extend_from_slice(&["--models-dir", "m"]);
        let o = sacpid(d, &args);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    run("full", "6", false);
    run("part", "3", false);
    run("part", "6", true);
    assert_eq!(metrics(&d.join("full")), metrics(&d.join("part")));
    // (episodes, failures) per lane (two paths, both directions): every episode counted once,
    // and as many failures as metrics.csv shows.
    let state: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(d.join("full/checkpoint/state.json")).unwrap(),
    )
    .unwrap();
    let lanes = state["lane_stats"].as_array().unwrap();
    let count = |k: usize| -> u64 { lanes.iter().map(|l| l[k].as_u64().unwrap()).sum() };
    assert_eq!(count(0), 6);
    let rows = metrics(&d.join("full"));
    let header: Vec<&str> = rows[0].split(',').collect();
    let status = header.iter().position(|c| *c == "status").unwrap();
    let failed = rows[1..]
        .iter()
        .filter(|r| r.split(',').nth(status) == Some("OffLine"))
        .count() as u64;
    assert_eq!(count(1), failed);
}

#[test]
fn observation_history_trains_resumes_exactly_and_saves_a_model_that_evaluates() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let hist = ["--set", "sac.obs_history=true"];
    let full = train_tiny(d, &[&hist[..], &["--out", "full", "--name", "h"]].concat());
    assert!(full.status.success(), "{}", stderr(&full));
    let part = train_tiny(
        d,
        &[
            &hist[..],
            &["--episodes", "2", "--out", "part", "--models-dir", "m"],
        ]
        .concat(),
    );
    assert!(part.status.success(), "{}", stderr(&part));
    let resumed = resume_tiny(d, "part", 4, "m");
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    // The replay buffer of 26-value observations survives the checkpoint bit for bit.
    assert_eq!(metrics(&d.join("full")), metrics(&d.join("part")));
    let cfg = std::fs::read_to_string(d.join("models/h/config.toml")).unwrap();
    assert!(cfg.contains("obs_history = true"), "{cfg}");
    let row = eval_row(d, "h", 2, "ev");
    assert_eq!(row["controller"], "sac-pid");
    assert_eq!(row["episodes"], 2);
    // The 13-input paper model differs: the same seed gives another policy, so the stored
    // flag is what eval used (a 26-input policy cannot run on 13 values).
    let paper = train_tiny(d, &["--out", "paper", "--name", "p"]);
    assert!(paper.status.success(), "{}", stderr(&paper));
    assert_ne!(metrics(&d.join("paper")), metrics(&d.join("full")));
}

#[test]
fn selection_on_randomized_robots_repeats_with_its_seed_and_differs_from_the_nominal_robot() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let randomized = [
        "--set",
        "train.keep_best=true",
        "--set",
        "train.eval_episodes=2",
        "--set",
        "train.randomize.enabled=true",
        "--set",
        "train.randomize.command_delay_max=3",
        "--set",
        "train.randomize.b_x=[0.3, 0.7]",
    ];
    let selected = |extra: &[&str], out: &str| -> serde_json::Value {
        let models = format!("m-{out}");
        let args = [
            &randomized[..],
            extra,
            &["--out", out, "--models-dir", &models],
        ]
        .concat();
        let o = train_tiny(d, &args);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(d.join(&models).join("model-path1/summary.json"));
        let s: serde_json::Value = serde_json::from_str(&text.unwrap()).unwrap();
        s["selected"].clone()
    };
    let r = ["--set", "train.eval_robot=randomized"];
    let a = selected(&r, "a");
    assert_eq!(
        a,
        selected(&r, "b"),
        "the same seed draws the same evaluation robots"
    );
    assert_eq!(metrics(&d.join("a")), metrics(&d.join("b")));
    // Training is the same in both (the same per-episode robots); only the evaluations'
    // robots differ, and with them what the selection measured.
    let nominal = selected(&[], "n");
    assert!(a["eval_x4_abs_mean"].as_f64().unwrap() > 0.0);
    assert_ne!(
        a, nominal,
        "randomized and nominal evaluations measured the same"
    );
    // Without the randomisation to draw from, it is refused.
    let o = train_tiny(d, &[&r[..], &["--out", "bad"]].concat());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("train.eval_robot"), "{}", stderr(&o));
}

#[test]
fn selection_on_rungs_ranks_by_the_weakest_rung_and_a_nominal_rung_measures_the_nominal_robot() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let selected = |rungs: Option<&str>, out: &str| -> serde_json::Value {
        let models = format!("m-{out}");
        let set = rungs.map(|r| format!("train.eval_rungs={r}"));
        let mut args = vec![
            "--set",
            "train.keep_best=true",
            "--set",
            "train.eval_episodes=2",
        ];
        if let Some(s) = &set {
            args.extend(["--set", s.as_str()]);
        }
        args.extend(["--out", out, "--models-dir", &models]);
        let o = train_tiny(d, &args);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(d.join(&models).join("model-path1/summary.json"));
        let s: serde_json::Value = serde_json::from_str(&text.unwrap()).unwrap();
        s["selected"].clone()
    };
    let nominal = selected(None, "n");
    assert!(nominal["eval_worst_rung"].is_null(), "{nominal}");
    // Two nominal rungs drive the nominal evaluation's episodes twice: the same figures.
    let twice = selected(Some("[{}, {}]"), "t");
    for k in ["episode", "eval_success", "eval_x4_abs_mean"] {
        assert_eq!(twice[k], nominal[k], "{k}: {twice} vs {nominal}");
    }
    assert_eq!(twice["eval_worst_rung"], nominal["eval_success"]);
    // A rung at 0.3 s delay measures another robot; the weakest rung bounds the total.
    let lag = selected(Some("[{}, { command_delay = 3, b_x = 0.6 }]"), "l");
    let (worst, all) = (
        lag["eval_worst_rung"].as_f64().unwrap(),
        lag["eval_success"].as_f64().unwrap(),
    );
    assert!(worst <= all, "{lag}");
    let rungs: Vec<f64> = lag["eval_rungs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_f64().unwrap())
        .collect();
    assert_eq!(rungs.len(), 2, "{lag}");
    assert_eq!(worst, rungs[0].min(rungs[1]), "{lag}");
    assert!((all - (rungs[0] + rungs[1]) / 2.0).abs() < 1e-12, "{lag}");
    assert_ne!(
        lag["eval_x4_abs_mean"], nominal["eval_x4_abs_mean"],
        "{lag}"
    );
    // Rungs change the configured robot: with randomised evaluation robots they are refused.
    let bad = [
        "--set",
        "train.eval_rungs=[{ b_x = 0.5 }]",
        "--set",
        "train.randomize.enabled=true",
        "--set",
        "train.eval_robot=randomized",
        "--out",
        "bad",
    ];
    let o = train_tiny(d, &bad);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("train.eval_rungs"), "{}", stderr(&o));
    assert!(!d.join("bad").exists(), "a refused run left a folder");
}
