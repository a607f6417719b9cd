//! The robot's binary: the aarch64 build (`scripts/build-aarch64.sh`) run under
//! `qemu-aarch64`: `vision --image` gives the x86 state to the third digit, `drive` answers
//! every frame and ends with a stop, and an `eval` lap ends as on x86. Skipped, with a
//! message, where the ARM binary or qemu is missing (`.ci/run` builds and installs both).
//! Emulated timings are not timings: nothing here measures speed.

use std::path::Path;
use std::process::Command;

fn arm_binary() -> Option<std::path::PathBuf> {
    let bin =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("target/aarch64-unknown-linux-gnu/robot/sacpid");
    let qemu = Command::new("qemu-aarch64")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    match (bin.is_file(), qemu) {
        (true, true) => Some(bin),
        (false, _) => {
            eprintln!(
                "skipped: no {} (run scripts/build-aarch64.sh)",
                bin.display()
            );
            None
        }
        (_, false) => {
            eprintln!("skipped: qemu-aarch64 not found (apt-get install qemu-user)");
            None
        }
    }
}

fn run(native: bool, args: &[&str]) -> std::process::Output {
    let mut c = if native {
        Command::new(env!("CARGO_BIN_EXE_sacpid"))
    } else {
        let mut c = Command::new("qemu-aarch64");
        c.args(["-L", "/usr/aarch64-linux-gnu"])
            .arg(arm_binary().unwrap());
        c
    };
    c.current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .unwrap()
}

fn json(o: &std::process::Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn the_arm_binary_sees_drives_and_evaluates_as_the_native_one() {
    if arm_binary().is_none() {
        return;
    }
    for frame in [
        "tests/data/straight.png",
        "tests/data/branch.png",
        "tests/data/line_lost.png",
    ] {
        let args = ["vision", "--image", frame, "--json"];
        let (arm, x86) = (json(&run(false, &args)), json(&run(true, &args)));
        assert_eq!(arm["line_lost"], x86["line_lost"], "{frame}");
        let (a, b) = (arm["state"].as_array(), x86["state"].as_array());
        if let (Some(a), Some(b)) = (a, b) {
            for (p, q) in a.iter().zip(b) {
                let (p, q) = (p.as_f64().unwrap(), q.as_f64().unwrap());
                assert!((p - q).abs() < 1e-3, "{frame}: {p} on aarch64, {q} on x86");
            }
        }
    }
    let o = run(
        false,
        &[
            "drive",
            "--controller",
            "pid",
            "--camera",
            "dir:tests/data",
            "--robot",
            "stdout",
            "--frames",
            "20",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let lines: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_string)
        .collect();
    assert!(lines.len() >= 7, "{lines:?}");
    assert!(lines.last().unwrap().contains("\"stop\":true"), "{lines:?}");
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("eval").to_string_lossy().into_owned();
    let args = [
        "eval",
        "--controller",
        "pid",
        "--path",
        "path1",
        "--episodes",
        "1",
        "--seed",
        "1",
        "--json",
        "--out",
        &out,
    ];
    let (arm, x86) = (json(&run(false, &args)), json(&run(true, &args)));
    let (a, b) = (&arm["rows"][0], &x86["rows"][0]);
    assert_eq!(a["successes"], b["successes"]);
    let (xa, xb) = (
        a["x4_abs_mean"].as_f64().unwrap(),
        b["x4_abs_mean"].as_f64().unwrap(),
    );
    assert!(
        (xa - xb).abs() < 0.01,
        "mean |x4| {xa} on aarch64, {xb} on x86"
    );
    eprintln!("aarch64 / x86: mean |x4| {xa} / {xb}");
}
