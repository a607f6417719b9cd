//! `sacpid eval --table1`: the paper's Table 1 with the shipped models. Model k on path k,
//! then model3 on path1, path2, path4 and test (the generalisation rows); then the fixed PID
//! tuned on each path (`configs/tuned/pathk.toml`; on `test`, the one tuned on path3, like
//! model3) and the fuzzy PID on the same paths. Same seeded, jittered episodes for every row.

use crate::config::{Config, Overrides};
use crate::evaluate::{
    ControllerChoice, Row, eval_track, prepare, print_changes, print_table, summarise,
    write_results,
};
use crate::track::Track;
use anyhow::Result;
use std::path::PathBuf;
use std::sync::Arc;

/// Options of `sacpid eval --table1`.
#[derive(Debug, Clone)]
pub struct Table1Args {
    pub episodes: usize,
    pub seed: u64,
    pub json: bool,
    pub out: Option<PathBuf>,
    pub overrides: Overrides,
    pub force: bool,
}

/// (controller choice, label, path, config source for a tuned PID).
fn plan() -> Vec<(ControllerChoice, &'static str, &'static str)> {
    let mut p = Vec::new();
    for (m, path) in [
        ("model1", "path1"),
        ("model2", "path2"),
        ("model3", "path3"),
        ("model4", "path4"),
    ] {
        p.push((ControllerChoice::Model(m.into()), "sac-pid", path));
    }
    for path in ["path1", "path2", "path4", "test"] {
        p.push((ControllerChoice::Model("model3".into()), "sac-pid", path));
    }
    for path in ["path1", "path2", "path3", "path4", "test"] {
        p.push((ControllerChoice::Pid, "pid-tuned", path));
    }
    for path in ["path1", "path2", "path3", "path4", "test"] {
        p.push((ControllerChoice::Fuzzy, "fuzzy", path));
    }
    p
}

pub fn run(cli_cfg: &Config, args: &Table1Args) -> Result<()> {
    let plan = plan();
    // Resolve every row first: a missing model fails before any episode runs.
    let mut prepared = Vec::new();
    let mut printed = std::collections::BTreeSet::new();
    for (choice, label, path) in &plan {
        let base = match choice {
            ControllerChoice::Pid => {
                let on = if *path == "test" { "path3" } else { path };
                let (file, text) =
                    crate::config::tuned::for_paths(&[on.to_string()], &cli_cfg.vision)
                        .expect("a tuned config is shipped for every paper path");
                Overrides {
                    file: None,
                    set: args.overrides.set.clone(),
                }
                .apply(&Config::from_toml_str(text, &file)?, &file)?
            }
            _ => cli_cfg.clone(),
        };
        let p = prepare(&base, &args.overrides, choice, args.force)?;
        if let Some(m) = &p.model
            && printed.insert(m.clone())
        {
            print_changes(m, &p.changes);
        }
        prepared.push((*label, *path, p));
    }
    let dir = crate::rundir::create(args.out.as_deref(), "table1", cli_cfg)?;
    // Each model's resolved config (and each tuned PID's) next to the table.
    for (label, path, p) in &prepared {
        let name = match &p.model {
            Some(m) => format!("config_{m}.toml"),
            None if *label == "pid-tuned" => format!("config_pid-tuned_{path}.toml"),
            None => continue,
        };
        crate::atomic::write(&dir.join(name), p.cfg.to_toml().as_bytes())?;
    }
    let bar = crate::report::Progress::stderr(
        "table1",
        "episodes",
        (prepared.len() * args.episodes) as u64,
    );
    let mut rows: Vec<Row> = Vec::new();
    let mut all = Vec::new();
    for (label, path, p) in prepared.iter_mut() {
        let track = Arc::new(Track::load(path)?);
        bar.set_message(format!("{label} {path}"));
        let mut cfg = p.cfg.clone();
        cfg.sim.start_jitter.enabled = true;
        let (m, _) = eval_track(
            &cfg,
            track,
            p.ctrl.as_mut(),
            args.episodes,
            args.seed,
            0,
            Some(&bar),
            None,
        );
        rows.push(summarise(path, label, p.model.clone(), &m));
        let name = p.model.clone().unwrap_or_else(|| label.to_string());
        all.extend(m.into_iter().map(|e| (path.to_string(), name.clone(), e)));
    }
    bar.finish();
    let json = write_results(&dir, &rows, &all, serde_json::json!([]))?;
    print_table(&rows, args.json);
    if args.json {
        println!("{json}");
    }
    eprintln!("run folder: {}", dir.display());
    Ok(())
}
