//! `sacpid compare`: the paper's Table 2. SAC-PID (a model), the fuzzy PID (`--fuzzy`) and the
//! fixed PID tuned on the model's own training paths (`--pid`, on by default) drive the same
//! seeded, jittered episodes; the table, per-episode CSV, an x4-over-time overlay of one
//! episode (paper Fig. 10) and a trajectory overlay on the path (Fig. 9a) go to the run folder.
//!
//! Each row runs in its own resolved config: the model's (its training config, then the
//! user's `--config`/`--set`), the command line's for the fuzzy PID, and the tuned config
//! (then the user's `--set`) for the fixed PID. Their environments (sim, robot, camera,
//! vision) must agree; differences are printed before the table.

use crate::config::{Config, Overrides, diff};
use crate::episode::TraceRow;
use crate::error::InputError;
use crate::evaluate::{self, ControllerChoice, Prepared, Row, eval_track, print_table, summarise};
use crate::track::{Track, load_many};
use anyhow::Result;
use std::path::PathBuf;
use std::sync::Arc;

/// Options of `sacpid compare`.
#[derive(Debug, Clone)]
pub struct CompareArgs {
    pub model: String,
    pub fuzzy: bool,
    pub pid: bool,
    /// Config of the fixed-PID row; default: the shipped tuned config of the model's training
    /// paths (`configs/tuned/`).
    pub pid_config: Option<PathBuf>,
    pub paths: String,
    pub episodes: usize,
    pub seed: u64,
    pub json: bool,
    pub out: Option<PathBuf>,
    pub overrides: Overrides,
    pub force: bool,
    /// Record each row to `<stem>-<row>.mcap` next to this path.
    pub record: Option<PathBuf>,
}

/// `rec.mcap` -> `rec-<label>.mcap`.
pub fn row_recording(path: &std::path::Path, label: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "recording".into());
    path.with_file_name(format!("{stem}-{label}.mcap"))
}

/// The environment sections of a config (what must agree between rows of one table).
fn env_changes(a: &Config, b: &Config) -> Vec<String> {
    diff(a, b)
        .into_iter()
        .filter(|c| {
            ["sim.", "robot.", "camera.", "vision."]
                .iter()
                .any(|p| c.key.starts_with(p))
        })
        .map(|c| c.to_string())
        .collect()
}

/// The fixed-PID row's config: `--pid-config`, or the shipped tuned config of `train_paths`.
fn pid_config(
    args: &CompareArgs,
    train_paths: &[String],
    vision: &crate::config::VisionConfig,
) -> Result<(Config, String)> {
    let o = Overrides {
        file: args.pid_config.clone(),
        set: args.overrides.set.clone(),
    };
    if let Some(file) = &args.pid_config {
        let cfg = o.apply(&Config::default(), "built-in defaults")?;
        return Ok((cfg, file.display().to_string()));
    }
    let Some((name, text)) = crate::config::tuned::for_paths(train_paths, vision) else {
        return Err(InputError(format!(
            "no shipped tuned fixed-PID config for the model's training paths ({}): run \
             `sacpid tune --path {} -o tuned.toml` and pass --pid-config tuned.toml (or --no-pid)",
            train_paths.join(", "),
            train_paths.join(",")
        ))
        .into());
    };
    let base = Config::from_toml_str(text, &name)?;
    Ok((o.apply(&base, &name)?, name))
}

/// The rows to compare, each prepared in its own config: SAC-PID, then the fuzzy PID and the
/// tuned fixed PID where asked; warns where a row's environment differs from the model's.
fn prepare_rows(
    cli_cfg: &Config,
    args: &CompareArgs,
    model: &crate::sac::Model,
) -> Result<Vec<(String, Prepared)>> {
    let mut rows_in: Vec<(String, Prepared)> = Vec::new();
    let sac = evaluate::prepare(
        cli_cfg,
        &args.overrides,
        &ControllerChoice::Model(args.model.clone()),
        args.force,
    )?;
    evaluate::print_changes(&model.name, &sac.changes);
    rows_in.push(("sac-pid".into(), sac));
    if args.fuzzy {
        let p = evaluate::prepare(cli_cfg, &args.overrides, &ControllerChoice::Fuzzy, false)?;
        rows_in.push(("fuzzy".into(), p));
    }
    if args.pid {
        let (cfg, source) = pid_config(args, &model.train_paths, &rows_in[0].1.cfg.vision)?;
        eprintln!("tuned fixed PID: {source}");
        let p = evaluate::prepare(&cfg, &Overrides::default(), &ControllerChoice::Pid, false)?;
        rows_in.push(("pid-tuned".into(), p));
    }
    let reference = rows_in[0].1.cfg.clone();
    for (label, p) in &rows_in[1..] {
        let d = env_changes(&reference, &p.cfg);
        if !d.is_empty() {
            eprintln!(
                "warning: the {label} row runs in another environment than {}: {}",
                model.name,
                d.join(", ")
            );
        }
    }
    Ok(rows_in)
}

/// One recording per row for `--record` (`<stem>-<row>.mcap`).
fn open_recordings(
    args: &CompareArgs,
    rows_in: &[(String, Prepared)],
) -> Result<Vec<Option<crate::record::EpisodeRecorder>>> {
    let mut recs = Vec::new();
    for (label, p) in rows_in {
        let Some(path) = &args.record else {
            recs.push(None);
            continue;
        };
        let mut cfg = p.cfg.clone();
        cfg.sim.start_jitter.enabled = true;
        let model = (label == "sac-pid").then_some(args.model.as_str());
        let ctrl = if model.is_some() {
            "sac-pid".into()
        } else {
            p.ctrl.label()
        };
        recs.push(Some(evaluate::start_recording(
            &row_recording(path, label),
            &cfg,
            &ctrl,
            model,
        )?));
    }
    Ok(recs)
}

/// The first row (SAC-PID) against each other row, per path, on the same seeds.
fn paired_rows(
    tracks: &[Arc<Track>],
    all: &[(String, String, crate::episode::EpisodeMetrics)],
) -> Vec<evaluate::paired::Paired> {
    let mut out = Vec::new();
    for t in tracks {
        let mut by_row: Vec<(&str, Vec<crate::episode::EpisodeMetrics>)> = Vec::new();
        for (_, name, m) in all.iter().filter(|(p, _, _)| *p == t.name) {
            match by_row.iter_mut().find(|(n, _)| n == name) {
                Some((_, v)) => v.push(m.clone()),
                None => by_row.push((name, vec![m.clone()])),
            }
        }
        if let Some(((na, a), rest)) = by_row.split_first() {
            for (nb, b) in rest {
                out.push(evaluate::paired::pair(&t.name, (na, a), (nb, b)));
            }
        }
    }
    out
}

pub fn run(cli_cfg: &Config, args: &CompareArgs) -> Result<()> {
    let tracks: Vec<Arc<Track>> = load_many(&args.paths)?.into_iter().map(Arc::new).collect();
    let model = crate::sac::Model::open(&args.model)?;
    let mut rows_in = prepare_rows(cli_cfg, args, &model)?;
    let dir = crate::rundir::create(args.out.as_deref(), "compare", cli_cfg)?;
    for (label, p) in &rows_in {
        crate::atomic::write(
            &dir.join(format!("config_{label}.toml")),
            p.cfg.to_toml().as_bytes(),
        )?;
    }
    let bar = crate::report::Progress::stderr(
        "compare",
        "episodes",
        (tracks.len() * rows_in.len() * args.episodes) as u64,
    );
    let mut recs = open_recordings(args, &rows_in)?;
    let mut rows: Vec<Row> = Vec::new();
    let mut all = Vec::new();
    'tracks: for track in &tracks {
        let mut firsts: Vec<(String, Vec<TraceRow>)> = Vec::new();
        for ((label, p), rec) in rows_in.iter_mut().zip(recs.iter_mut()) {
            if crate::interrupt::requested() {
                break 'tracks;
            }
            bar.set_message(format!("{} {label}", track.name));
            let mut cfg = p.cfg.clone();
            cfg.sim.start_jitter.enabled = true;
            let (m, mut traces) = eval_track(
                &cfg,
                track.clone(),
                p.ctrl.as_mut(),
                args.episodes,
                args.seed,
                1,
                Some(&bar),
                rec.as_mut().map(|r| r as &mut dyn crate::episode::Observer),
            );
            if m.is_empty() {
                break 'tracks;
            }
            rows.push(summarise(&track.name, label, p.model.clone(), &m));
            let name = p.model.clone().unwrap_or_else(|| label.clone());
            firsts.push((name.clone(), traces.pop().unwrap_or_default()));
            all.extend(m.into_iter().map(|e| (track.name.clone(), name.clone(), e)));
        }
        let refs: Vec<&[TraceRow]> = firsts.iter().map(|(_, t)| t.as_slice()).collect();
        let labels: Vec<String> = firsts.iter().map(|(l, _)| l.clone()).collect();
        let title = format!(
            "{}: error x4 over time, episode 1 (seed {})",
            track.name, args.seed
        );
        let stem = format!("compare_{}", track.name);
        evaluate::overlay_plots(&dir, track, &refs, &labels, &title, &stem)?;
    }
    bar.finish();
    for r in recs.into_iter().flatten() {
        evaluate::finish_recording(r)?;
    }
    evaluate::write_results(&dir, &rows, &all, serde_json::json!([]))?;
    print_table(&rows, args.json);
    let paired = paired_rows(&tracks, &all);
    let text = evaluate::paired::table(&paired);
    if args.json {
        eprint!("\n{text}");
    } else {
        print!("\n{text}");
    }
    crate::atomic::write(
        &dir.join("paired.json"),
        serde_json::to_string_pretty(&paired)?.as_bytes(),
    )?;
    if args.json {
        let json = serde_json::json!({ "rows": rows, "paired": paired, "run_dir": dir });
        println!("{json}");
    }
    eprintln!("run folder: {}", dir.display());
    evaluate::check_interrupted(&dir)
}
