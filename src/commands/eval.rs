//! `sacpid eval` (alias `test`): seeded episodes of one controller on one or all paths, the
//! paper's Table 1 layout, JSON on stdout, a run folder with per-episode CSV and plots.

use crate::config::{Config, Overrides};
use crate::episode;
use crate::evaluate::{
    ControllerChoice, Prepared, check_interrupted, eval_track, finish_recording, plot_path,
    prepare, print_changes, print_table, start_recording, summarise, write_results,
};
use crate::report::Progress;
use crate::track::Track;
use anyhow::Result;
use std::path::PathBuf;
use std::sync::Arc;

/// Options of `sacpid eval`.
#[derive(Debug, Clone)]
pub struct EvalArgs {
    pub controller: ControllerChoice,
    /// `--path` (see [`crate::track::load_many`]).
    pub paths: String,
    pub episodes: usize,
    pub seed: u64,
    pub json: bool,
    pub out: Option<PathBuf>,
    /// Seeded start jitter (lateral offset and heading) for each episode.
    pub jitter: bool,
    /// Camera appearance randomisation.
    pub randomize: bool,
    /// The user's `--config`/`--set`: applied onto a model's own config (the command line's
    /// config, defaults + these, is what baselines use).
    pub overrides: Overrides,
    /// Allow overrides that change what a model's policy inputs or outputs mean.
    pub force: bool,
    /// Record every episode to this MCAP file.
    pub record: Option<PathBuf>,
}

pub fn run(cli_cfg: &Config, args: &EvalArgs) -> Result<()> {
    let tracks: Vec<Arc<Track>> = crate::track::load_many(&args.paths)?
        .into_iter()
        .map(Arc::new)
        .collect();
    let Prepared {
        mut ctrl,
        model,
        mut cfg,
        changes,
    } = prepare(cli_cfg, &args.overrides, &args.controller, args.force)?;
    if let Some(m) = &model {
        print_changes(m, &changes);
    }
    cfg.sim.start_jitter.enabled |= args.jitter;
    cfg.camera.randomize.enabled |= args.randomize;
    let cfg = &cfg;
    let label = model.clone().unwrap_or_else(|| ctrl.label());
    let dir = crate::rundir::create(args.out.as_deref(), &format!("eval-{label}"), cfg)?;
    let bar = Progress::stderr("eval", "episodes", (tracks.len() * args.episodes) as u64);
    let model_arg = match &args.controller {
        ControllerChoice::Model(m) => Some(m.as_str()),
        _ => None,
    };
    let mut rec = match &args.record {
        Some(p) => Some(start_recording(p, cfg, &label, model_arg)?),
        None => None,
    };
    let mut rows = Vec::new();
    let mut all = Vec::new();
    for track in &tracks {
        if crate::interrupt::requested() {
            break;
        }
        bar.set_message(track.name.clone());
        let (m, traces) = eval_track(
            cfg,
            track.clone(),
            ctrl.as_mut(),
            args.episodes,
            args.seed,
            3,
            Some(&bar),
            rec.as_mut().map(|r| r as &mut dyn episode::Observer),
        );
        if m.is_empty() {
            break;
        }
        plot_path(&dir, track, &label, &traces)?;
        let controller = if model.is_some() {
            "sac-pid".to_string()
        } else {
            ctrl.label()
        };
        rows.push(summarise(&track.name, &controller, model.clone(), &m));
        all.extend(
            m.into_iter()
                .map(|e| (track.name.clone(), label.clone(), e)),
        );
    }
    bar.finish();
    if let Some(r) = rec {
        finish_recording(r)?;
    }
    let json = write_results(&dir, &rows, &all, serde_json::to_value(&changes)?)?;
    print_table(&rows, args.json);
    if args.json {
        println!("{json}");
    }
    eprintln!("run folder: {}", dir.display());
    check_interrupted(&dir)
}
