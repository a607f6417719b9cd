//! End-to-end tests of configuration resolution: a model evaluates with its own training
//! config plus the user's overrides, keys that change a policy's meaning are refused, and no
//! command accepts a `--set` it then ignores.

mod common;

use common::{fixture, sacpid, stderr};
use std::path::Path;

/// `eval --model m --path straight --episodes 1 --json --out OUT extra...`: the JSON object.
fn eval_model(d: &Path, out: &str, extra: &[&str]) -> serde_json::Value {
    let straight = fixture("straight.toml");
    let mut args = vec![
        "eval",
        "--model",
        "m",
        "--path",
        &straight,
        "--episodes",
        "1",
        "--json",
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    let o = sacpid(d, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn config_of(run: &Path) -> toml::Table {
    toml::from_str(&std::fs::read_to_string(run.join("config.toml")).unwrap()).unwrap()
}

#[test]
fn a_model_evaluates_in_its_training_setting_and_honours_overrides() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let tiny = fixture("tiny.toml");
    let o = sacpid(
        d,
        &[
            "train",
            "--path",
            "path1",
            "--config",
            &tiny,
            "--episodes",
            "1",
            "--set",
            "sim.control_period=0.05",
            "--set",
            "robot.command_delay=2",
            "--name",
            "m",
            "--out",
            "run",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));

    // No flags: the training period and delay, and nothing listed as changed.
    let plain = eval_model(d, "e1", &[]);
    assert_eq!(
        plain["config_changes"].as_array().unwrap().len(),
        0,
        "{plain}"
    );
    let c = config_of(&d.join("e1"));
    assert_eq!(c["sim"]["control_period"].as_float(), Some(0.05));
    assert_eq!(c["robot"]["command_delay"].as_integer(), Some(2));

    // A control override reaches the controller (faster) and is listed.
    let fast = eval_model(d, "e2", &["--set", "control.b_x=0.5"]);
    let changes = fast["config_changes"].as_array().unwrap();
    assert_eq!(changes.len(), 1, "{fast}");
    assert_eq!(changes[0]["key"], "control.b_x");
    assert_eq!(changes[0]["from"], "0.35");
    assert_eq!(changes[0]["to"], "0.5");
    let v = |j: &serde_json::Value| j["rows"][0]["velocity_mean"].as_f64().unwrap();
    assert!(v(&fast) > v(&plain) + 0.05, "{} vs {}", v(&fast), v(&plain));
    assert_eq!(
        config_of(&d.join("e2"))["control"]["b_x"].as_float(),
        Some(0.5)
    );

    // A key that changes what the policy means is refused, naming it...
    let straight = fixture("straight.toml");
    let refused = [
        "eval",
        "--model",
        "m",
        "--path",
        &straight,
        "--episodes",
        "1",
        "--set",
        "sac.hidden_units=8",
    ];
    let o = sacpid(d, &refused);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("sac.hidden_units: 16 -> 8") && e.contains("--force"),
        "{e}"
    );
    // ...and with --force it takes effect: the weights no longer fit that network.
    let mut forced = refused.to_vec();
    forced.push("--force");
    let o = sacpid(d, &forced);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("policy.bpk"), "{}", stderr(&o));

    // Resuming takes the run's own config: overrides are refused, not dropped.
    let o = sacpid(
        d,
        &[
            "train",
            "--path",
            "path1",
            "--resume",
            "run",
            "--set",
            "control.b_x=0.5",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
}

#[test]
fn every_run_like_command_rejects_an_unknown_set_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let png = fixture("straight.png");
    let commands: &[&[&str]] = &[
        &["render", "--path", "path1"],
        &["vision", "--path", "path1"],
        &["vision", "--image", &png],
        &["vision-eval", "--path", "path1", "--samples", "1"],
        &["eval", "--controller", "pid", "--path", "path1"],
        &["train", "--path", "path1"],
        &["bench", "loop"],
        &["config"],
    ];
    for cmd in commands {
        let mut args = cmd.to_vec();
        args.extend_from_slice(&["--set", "control.nope_key=1"]);
        let o = sacpid(d, &args);
        assert_eq!(o.status.code(), Some(2), "{cmd:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("nope_key"), "{cmd:?}: {}", stderr(&o));
    }
    assert!(
        !d.join("runs").exists(),
        "a rejected command left a run folder"
    );
}

#[test]
fn a_camera_override_after_a_calibration_file_takes_effect() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("cam.toml"), "[camera]\npitch_deg = 35.0\n").unwrap();
    let png = fixture("curve_left.png");
    let run = |extra: &[&str]| {
        let mut args = vec!["vision", "--image", &png, "--camera", "cam.toml", "--json"];
        args.extend_from_slice(extra);
        let o = sacpid(d, &args);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["c_line"].clone()
    };
    assert_ne!(run(&[]), run(&["--set", "camera.pitch_deg=20"]));
}

#[test]
fn eval_with_zero_episodes_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let o = sacpid(
        dir.path(),
        &[
            "eval",
            "--controller",
            "pid",
            "--path",
            "path1",
            "--episodes",
            "0",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--episodes"), "{}", stderr(&o));
}
