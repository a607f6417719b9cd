//! `sacpid eval` (alias `test`): seeded episodes of one controller on one or all paths, the
//! paper's Table 1 layout, JSON on stdout, a run folder with per-episode CSV and plots.

use crate::config::{Change, Config, Overrides, changes_policy_meaning, diff};
use crate::control::{Controller, FixedPid, FuzzyPid};
use crate::episode::{self, EpisodeMetrics, TraceRow};
use crate::error::InputError;
use crate::report::plot::{self, Trace};
use crate::track::Track;
use anyhow::Result;
use indicatif::ProgressBar;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Which controller to evaluate.
#[derive(Debug, Clone)]
pub enum ControllerChoice {
    Pid,
    Fuzzy,
    /// A trained SAC-PID model (name under models/ or a folder).
    Model(String),
}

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

/// One row of Table 1.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub path: String,
    pub controller: String,
    pub model: Option<String>,
    pub episodes: usize,
    pub successes: usize,
    pub success_rate: f64,
    pub velocity_mean: f64,
    pub velocity_std: f64,
    pub x4_abs_mean: f64,
    pub iteration_us: f64,
}

/// A controller ready to run, with the one config that its environment and it share.
pub struct Prepared {
    pub ctrl: Box<dyn Controller>,
    /// The model's name, for a SAC-PID model.
    pub model: Option<String>,
    /// For a model: its training config, then the user's `--config`, then `--set`. For a
    /// baseline: the command line's config (defaults, `--config`, `--set`).
    pub cfg: Config,
    /// Keys where `cfg` differs from the model's training config (empty for baselines).
    pub changes: Vec<Change>,
}

/// Build the controller for a choice and resolve its config. A model's overrides that
/// change what its policy's inputs or outputs mean are refused unless `force`.
pub fn prepare(
    cli_cfg: &Config,
    overrides: &Overrides,
    choice: &ControllerChoice,
    force: bool,
) -> Result<Prepared> {
    let baseline = |ctrl: Box<dyn Controller>| Prepared {
        ctrl,
        model: None,
        cfg: cli_cfg.clone(),
        changes: Vec::new(),
    };
    Ok(match choice {
        ControllerChoice::Pid => baseline(Box::new(FixedPid::new(&cli_cfg.control))),
        ControllerChoice::Fuzzy => baseline(Box::new(FuzzyPid::new(&cli_cfg.control))),
        ControllerChoice::Model(m) => {
            let model = crate::sac::Model::open(m)?;
            let origin = format!("model config {}", model.dir.join("config.toml").display());
            let cfg = overrides.apply(&model.config, &origin)?;
            let changes = diff(&model.config, &cfg);
            let refused: Vec<String> = changes
                .iter()
                .filter(|c| changes_policy_meaning(&c.key))
                .map(|c| c.to_string())
                .collect();
            if !refused.is_empty() && !force {
                return Err(InputError(format!(
                    "refusing to override {} of model {}: it changes what the trained policy's \
                     inputs or outputs mean; pass --force to evaluate it anyway",
                    refused.join(", "),
                    model.dir.display()
                ))
                .into());
            }
            Prepared {
                ctrl: Box::new(model.controller(&cfg)?),
                model: Some(model.name),
                cfg,
                changes,
            }
        }
    })
}

/// Print the keys where a model's evaluation config differs from its training config.
pub fn print_changes(model: &str, changes: &[Change]) {
    if changes.is_empty() {
        eprintln!("{model}: evaluated with its training config");
    } else {
        eprintln!("{model}: evaluated with its training config, except:");
        for c in changes {
            eprintln!("  {c}");
        }
    }
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (0.0, 0.0);
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64;
    (m, var.sqrt())
}

/// Evaluate `ctrl` on one track; returns the row and each episode's metrics. Traces of the
/// first `keep_traces` episodes are collected for plots.
pub fn eval_track(
    cfg: &Config,
    track: Arc<Track>,
    ctrl: &mut dyn Controller,
    episodes: usize,
    seed: u64,
    keep_traces: usize,
    progress: Option<&ProgressBar>,
    obs: Option<&mut dyn episode::Observer>,
) -> (Vec<EpisodeMetrics>, Vec<Vec<TraceRow>>) {
    episode::run_seeded(
        cfg,
        track,
        ctrl,
        episodes,
        seed,
        keep_traces,
        &mut |_| {
            if let Some(p) = progress {
                p.inc(1);
            }
        },
        obs,
    )
}

/// Open a recording for `--record` (Ctrl-C then closes it cleanly instead of killing the run).
pub fn start_recording(
    path: &Path,
    cfg: &Config,
    controller: &str,
    model: Option<&str>,
) -> Result<crate::record::EpisodeRecorder> {
    crate::interrupt::install();
    crate::record::EpisodeRecorder::create(
        path,
        crate::record::metadata(cfg, controller, model),
        controller,
    )
}

/// Close a recording and say where it is; an error if Ctrl-C cut the run.
pub fn finish_recording(rec: crate::record::EpisodeRecorder) -> Result<()> {
    let path = rec.path().to_path_buf();
    let bytes = rec.finish()?;
    eprintln!(
        "recording: {} ({:.1} MB)",
        path.display(),
        bytes as f64 / 1e6
    );
    Ok(())
}

/// After a run with recordings: Ctrl-C is an error (exit 1) once everything is saved.
pub fn check_interrupted(dir: &Path) -> Result<()> {
    if crate::interrupt::requested() {
        anyhow::bail!(
            "interrupted: the complete episodes are saved in {} (the cut episode is marked \
             `interrupted` in the recording)",
            dir.display()
        );
    }
    Ok(())
}

/// Summarise episodes into a Table 1 row.
pub fn summarise(path: &str, controller: &str, model: Option<String>, m: &[EpisodeMetrics]) -> Row {
    let successes = m.iter().filter(|e| e.success).count();
    let v: Vec<f64> = m.iter().filter(|e| e.success).map(|e| e.velocity).collect();
    let v = if v.is_empty() {
        m.iter().map(|e| e.velocity).collect()
    } else {
        v
    };
    let (vm, vs) = mean_std(&v);
    Row {
        path: path.to_string(),
        controller: controller.to_string(),
        model,
        episodes: m.len(),
        successes,
        success_rate: successes as f64 / m.len().max(1) as f64,
        velocity_mean: vm,
        velocity_std: vs,
        x4_abs_mean: mean_std(&m.iter().map(|e| e.x4_abs_mean).collect::<Vec<_>>()).0,
        iteration_us: mean_std(&m.iter().map(|e| e.iteration_us).collect::<Vec<_>>()).0,
    }
}

/// Labelled traces over the path and their x4 over time: `trajectory_<stem>.png` and
/// `x4_<stem>.png` in `dir`.
pub fn overlay_plots(
    dir: &Path,
    track: &Track,
    traces: &[&[TraceRow]],
    labels: &[String],
    title: &str,
    stem: &str,
) -> Result<()> {
    let xy: Vec<Vec<[f64; 2]>> = traces
        .iter()
        .map(|t| t.iter().map(|r| [r.x, r.y]).collect())
        .collect();
    let tr: Vec<Trace<'_>> = xy
        .iter()
        .zip(labels)
        .map(|(p, l)| Trace {
            label: l,
            points: p,
        })
        .collect();
    plot::track_png(track, &tr, &dir.join(format!("trajectory_{stem}.png")))?;
    let x4: Vec<Vec<(f64, f64)>> = traces
        .iter()
        .map(|t| t.iter().filter_map(|r| r.x4.map(|x| (r.t, x))).collect())
        .collect();
    plot::series_png(
        title,
        "time [s]",
        "x4 [-1, 1]",
        &plot::labelled(&x4, labels),
        &dir.join(format!("x4_{stem}.png")),
    )
}

/// Write the trajectory, x4, gains and gain-map plots of one path.
pub fn plot_path(dir: &Path, track: &Track, label: &str, traces: &[Vec<TraceRow>]) -> Result<()> {
    let labels: Vec<String> = (0..traces.len())
        .map(|i| format!("{label} episode {}", i + 1))
        .collect();
    let refs: Vec<&[TraceRow]> = traces.iter().map(Vec::as_slice).collect();
    overlay_plots(
        dir,
        track,
        &refs,
        &labels,
        &format!("{} - {label}: error x4 over time", track.name),
        &track.name,
    )?;
    // The gains the controller chose over the first episode (flat for fixed gains), main and
    // auxiliary PID apart: their scales differ by two orders of magnitude.
    let Some(first) = traces.first() else {
        return Ok(());
    };
    let xy0: Vec<[f64; 2]> = first.iter().map(|r| [r.x, r.y]).collect();
    let g0: Vec<[f64; 6]> = first.iter().map(|r| r.gains).collect();
    plot::gain_map_png(
        track,
        &xy0,
        &g0,
        &format!("{} - {label}: gains along episode 1", track.name),
        &dir.join(format!("gain_map_{}.png", track.name)),
    )?;
    for (file, title, names, offset) in [
        ("gains_main", "main PID gains", ["k_mp", "k_mi", "k_md"], 0),
        (
            "gains_aux",
            "auxiliary PID gains",
            ["k_cp", "k_ci", "k_cd"],
            3,
        ),
    ] {
        let pts: Vec<Vec<(f64, f64)>> = (0..3)
            .map(|k| first.iter().map(|r| (r.t, r.gains[offset + k])).collect())
            .collect();
        plot::series_png(
            &format!("{} - {label}: {title}, episode 1", track.name),
            "time [s]",
            "gain",
            &plot::labelled(&pts, &names),
            &dir.join(format!("{file}_{}.png", track.name)),
        )?;
    }
    Ok(())
}

pub use super::results::{episodes_csv, print_table, rows_csv, write_results};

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
    let bar = crate::report::episode_bar("eval", (tracks.len() * args.episodes) as u64);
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
    bar.finish_and_clear();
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
