//! Running a sweep's tasks: one task trains its point (fresh, or resumed from the run's
//! checkpoint) and evaluates the model; a complete task is skipped. Every task runs the
//! same `sacpid train` / `sacpid eval` commands a user would, as child processes of
//! `sacpid sweep PLAN --task I`, locally (N at a time) or as a Slurm array task.

use super::plan::{Plan, Point};
use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// What a task has left to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Model and evaluation are there.
    Done,
    /// Trained; the evaluation is missing.
    EvalOnly,
    /// A checkpoint of an interrupted training run: resume it.
    Resume,
    /// Nothing yet.
    Fresh,
}

/// The folders of one point: `out/<name>/` with `train/` (the run), `model/`, `eval/`.
pub struct Folders {
    pub dir: PathBuf,
    pub train: PathBuf,
    pub model: PathBuf,
    pub eval: PathBuf,
}

pub fn folders(plan: &Plan, p: &Point) -> Folders {
    let dir = plan.out.join(&p.name);
    Folders {
        train: dir.join("train"),
        model: dir.join("model"),
        eval: dir.join("eval"),
        dir,
    }
}

/// Where task `p` stands, from its folders.
pub fn status(plan: &Plan, p: &Point) -> Status {
    let f = folders(plan, p);
    let trained = p.baseline.is_some() || f.model.join("summary.json").is_file();
    if trained && f.eval.join("results.json").is_file() {
        Status::Done
    } else if trained {
        Status::EvalOnly
    } else if f.train.join("checkpoint").is_dir() {
        Status::Resume
    } else {
        Status::Fresh
    }
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// The `sacpid train` arguments of `p` in state `st` (resume-safe: a run with a checkpoint
/// continues exactly where it stopped).
pub fn train_args(plan: &Plan, p: &Point, st: Status) -> Vec<String> {
    let f = folders(plan, p);
    let mut a = vec!["train".into(), "--path".into(), plan.paths.clone()];
    a.extend([
        "--models-dir".into(),
        s(&f.dir),
        "--name".into(),
        "model".into(),
    ]);
    if st == Status::Resume {
        a.extend(["--resume".into(), s(&f.train)]);
        return a;
    }
    if let Some(c) = &plan.config {
        a.extend(["--config".into(), s(c)]);
    }
    for o in &p.overrides {
        a.extend(["--set".into(), o.clone()]);
    }
    if let Some(seed) = p.seed {
        a.extend(["--seed".into(), seed.to_string()]);
    }
    if let Some(e) = plan.episodes {
        a.extend(["--episodes".into(), e.to_string()]);
    }
    a.extend(["--out".into(), s(&f.train)]);
    a
}

/// The `sacpid eval` arguments of `p`: the trained model, or the baseline's fixed PID, on
/// the plan's evaluation paths and seed.
pub fn eval_args(plan: &Plan, p: &Point) -> Vec<String> {
    let f = folders(plan, p);
    let mut a = vec!["eval".into()];
    match &p.baseline {
        Some(c) => a.extend(["--controller".into(), "pid".into(), "--config".into(), s(c)]),
        None => a.extend(["--model".into(), s(&f.model)]),
    }
    a.extend([
        "--path".into(),
        plan.eval.paths.clone(),
        "--episodes".into(),
        plan.eval.episodes.to_string(),
        "--seed".into(),
        plan.eval.seed.to_string(),
        "--out".into(),
        s(&f.eval),
    ]);
    a
}

/// Run `exe args`, its output appended to `log`; an error names the command and the log.
fn run_logged(exe: &Path, args: &[String], log: &Path) -> Result<()> {
    let out = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(log)
        .with_context(|| format!("opening {}", log.display()))?;
    let status = Command::new(exe)
        .args(args)
        .stdout(out.try_clone()?)
        .stderr(out)
        .status()
        .with_context(|| format!("starting {}", exe.display()))?;
    if !status.success() {
        bail!(
            "sacpid {} exited with {status} (log: {})",
            args.join(" "),
            log.display()
        );
    }
    Ok(())
}

/// Run task `index`: write its `point.toml`, train (or resume), evaluate; skip what is done.
pub fn run_task(plan: &Plan, index: usize, exe: &Path) -> Result<Status> {
    let p = plan
        .points
        .get(index)
        .with_context(|| format!("task {index}: the plan has {} tasks", plan.points.len()))?;
    let f = folders(plan, p);
    std::fs::create_dir_all(&f.dir).with_context(|| format!("creating {}", f.dir.display()))?;
    crate::atomic::write(&f.dir.join("point.toml"), point_toml(p).as_bytes())?;
    let st = status(plan, p);
    if st == Status::Fresh && f.train.exists() {
        // Stopped before its first checkpoint: nothing to resume.
        std::fs::remove_dir_all(&f.train)?;
    }
    if matches!(st, Status::Fresh | Status::Resume) {
        run_logged(exe, &train_args(plan, p, st), &f.dir.join("train.log"))?;
    }
    if st != Status::Done {
        if f.eval.exists() {
            std::fs::remove_dir_all(&f.eval)?;
        }
        run_logged(exe, &eval_args(plan, p), &f.dir.join("eval.log"))?;
    }
    Ok(st)
}

/// `point.toml`: what the report groups by.
fn point_toml(p: &Point) -> String {
    let mut t = toml::Table::new();
    t.insert("name".into(), p.name.clone().into());
    t.insert("label".into(), p.label.clone().into());
    let sets: Vec<toml::Value> = p.overrides.iter().map(|o| o.clone().into()).collect();
    t.insert("overrides".into(), sets.into());
    if let Some(seed) = p.seed {
        t.insert("seed".into(), (seed as i64).into());
    }
    if let Some(b) = &p.baseline {
        t.insert("baseline".into(), b.display().to_string().into());
    }
    toml::to_string(&t).expect("a table serialises")
}

/// Run every unfinished task, `jobs` at a time, each as `exe sweep PLAN --task I` (its
/// output in the point's `task.log`); after Ctrl-C ([`crate::interrupt`]) none starts. Returns the failed tasks' indices; `progress` gets
/// each finished task.
pub fn run_local(
    plan: &Plan,
    jobs: usize,
    exe: &Path,
    mut progress: impl FnMut(usize, &Point, bool),
) -> Result<Vec<usize>> {
    let todo: Vec<usize> = (0..plan.points.len())
        .filter(|&i| status(plan, &plan.points[i]) != Status::Done)
        .collect();
    let mut queue = todo.into_iter();
    let mut running: Vec<(usize, Child)> = Vec::new();
    let mut failed = Vec::new();
    loop {
        // After Ctrl-C no new task starts; the running ones save their checkpoints and stop.
        while running.len() < jobs.max(1) && !crate::interrupt::requested() {
            let Some(i) = queue.next() else { break };
            running.push((i, spawn_task(plan, i, exe)?));
        }
        if running.is_empty() {
            return Ok(failed);
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
        let mut k = 0;
        while k < running.len() {
            if let Some(st) = running[k].1.try_wait()? {
                let (i, _) = running.swap_remove(k);
                if !st.success() {
                    failed.push(i);
                }
                progress(i, &plan.points[i], st.success());
            } else {
                k += 1;
            }
        }
    }
}

fn spawn_task(plan: &Plan, i: usize, exe: &Path) -> Result<Child> {
    let f = folders(plan, &plan.points[i]);
    std::fs::create_dir_all(&f.dir)?;
    let log = std::fs::File::create(f.dir.join("task.log"))?;
    Command::new(exe)
        .args([
            "sweep".into(),
            s(&plan.file),
            "--out".into(),
            s(&plan.out),
            "--task".into(),
            i.to_string(),
        ])
        .stdin(Stdio::null())
        .stdout(log.try_clone()?)
        .stderr(log)
        .spawn()
        .with_context(|| format!("starting task {i}"))
}
