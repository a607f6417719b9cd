//! `sacpid sweep`: a tiny plan (two configurations x two seeds of tests/data/tiny.toml on
//! path1, and a fixed-PID baseline) run locally two at a time, its report, a rerun that
//! skips every finished task, a resumed interrupted run, the Slurm script, and bad plans.

mod common;

use common::{fixture, sacpid, stderr};
use std::path::Path;

fn write_plan(d: &Path) -> String {
    let plan = format!(
        r#"name = "tiny"
out = "sw"
config = "{}"
paths = "path1"
seeds = [1, 2]
episodes = 2
[grid]
"sac.anchor_weight" = [10.0, 30.0]
[eval]
paths = "path1"
episodes = 2
seed = 1
[[baseline]]
name = "pid"
config = "{}"
"#,
        fixture("tiny.toml"),
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("configs/tuned/path1.toml")
            .display()
    );
    std::fs::write(d.join("plan.toml"), plan).unwrap();
    "plan.toml".into()
}

fn report(d: &Path) -> serde_json::Value {
    let o = sacpid(d, &["sweep", "report", "sw", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn a_local_sweep_runs_every_task_reports_with_intervals_and_skips_what_is_done() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let plan = write_plan(d);
    let o = sacpid(d, &["sweep", &plan, "--jobs", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for p in ["anchor_weight-10.0_seed-1", "anchor_weight-30.0_seed-2"] {
        assert!(
            d.join("sw").join(p).join("model/summary.json").is_file(),
            "{p}"
        );
        assert!(
            d.join("sw").join(p).join("eval/results.json").is_file(),
            "{p}"
        );
    }
    let v = report(d);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(
        rows.len(),
        3,
        "two configurations and the baseline on path1"
    );
    let runs: Vec<u64> = rows.iter().map(|r| r["runs"].as_u64().unwrap()).collect();
    assert_eq!(runs.iter().sum::<u64>(), 5);
    for r in rows {
        let (lo, hi) = (
            r["success_ci"][0].as_f64().unwrap(),
            r["success_ci"][1].as_f64().unwrap(),
        );
        let rate = r["success_rate"].as_f64().unwrap();
        assert!(lo <= rate && rate <= hi && hi <= 1.0, "{r}");
        assert_eq!(
            r["episodes"].as_u64().unwrap(),
            2 * r["runs"].as_u64().unwrap()
        );
    }
    assert!(d.join("sw/report.png").is_file());
    // A rerun finds every task done and runs nothing.
    let again = sacpid(d, &["sweep", &plan, "--jobs", "2"]);
    assert!(
        stderr(&again).contains("5 tasks, 5 already done"),
        "{}",
        stderr(&again)
    );
    let dry = sacpid(d, &["sweep", &plan, "--dry-run"]);
    assert!(String::from_utf8_lossy(&dry.stdout).contains("5 tasks, 5 done"));
    // An interrupted training (model and evaluation gone, the checkpoint kept) resumes and
    // ends where it did.
    let p = d.join("sw/anchor_weight-10.0_seed-1");
    let before = std::fs::read_to_string(p.join("train/metrics.csv")).unwrap();
    std::fs::remove_dir_all(p.join("model")).unwrap();
    std::fs::remove_dir_all(p.join("eval")).unwrap();
    let dry = sacpid(d, &["sweep", &plan, "--dry-run"]);
    assert!(String::from_utf8_lossy(&dry.stdout).contains("Resume"));
    let o = sacpid(d, &["sweep", &plan, "--task", "0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(p.join("train/metrics.csv")).unwrap(),
        before
    );
    assert_eq!(report(d)["rows"], v["rows"]);
}

#[test]
fn the_slurm_script_has_one_array_task_per_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let plan = write_plan(d);
    let o = sacpid(d, &["sweep", &plan, "--emit", "slurm", "-o", "job.sh"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = std::fs::read_to_string(d.join("job.sh")).unwrap();
    assert!(s.starts_with("#!/bin/bash\n#SBATCH --job-name=sacpid-tiny\n#SBATCH --array=0-4\n"));
    assert!(s.contains("--task \"$SLURM_ARRAY_TASK_ID\""));
    assert!(
        std::fs::read_to_string(d.join("job-collect.sh"))
            .unwrap()
            .contains("sweep report")
    );
}

#[test]
fn a_bad_plan_exits_2_naming_the_file_and_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("bad.toml"),
        "name = \"x\"\npaths = \"path1\"\nseeds = [1]\n[grid]\n\"sac.no_such_key\" = [1]\n",
    )
    .unwrap();
    let o = sacpid(d, &["sweep", "bad.toml", "--dry-run"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("bad.toml") && stderr(&o).contains("no_such_key"),
        "{}",
        stderr(&o)
    );
    let o = sacpid(d, &["sweep", "report", "nowhere"]);
    assert_eq!(o.status.code(), Some(2));
}
