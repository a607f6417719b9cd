//! Evaluation as a library, shared by `eval`, `compare`, `table1` and `replay`: which
//! controller ([`ControllerChoice`]) in which config ([`prepare`]: a model's own training
//! config with the user's overrides), seeded episodes on a track ([`eval_track`]), Table 1
//! rows ([`summarise`]), recordings, and the results files and plots ([`results`],
//! [`plots`]).

pub mod paired;
pub mod plots;
pub mod realism;
pub mod realism_regions;
pub mod replay;
pub mod results;
pub mod vision;

use crate::config::{Change, Config, Overrides, changes_policy_meaning, diff};
use crate::control::{Controller, FixedPid, FuzzyPid};
use crate::episode::{self, EpisodeMetrics, TraceRow};
use crate::error::InputError;
use crate::report::Progress;
use crate::track::Track;
use anyhow::Result;
use std::path::Path;
use std::sync::Arc;

pub use plots::{overlay_plots, plot_path};
pub use results::{Row, episodes_csv, print_table, rows_csv, write_results};

/// Which controller to evaluate.
#[derive(Debug, Clone)]
pub enum ControllerChoice {
    Pid,
    Fuzzy,
    /// A trained SAC-PID model (name under models/ or a folder).
    Model(String),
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
    progress: Option<&Progress>,
    obs: Option<&mut dyn episode::Observer>,
) -> (Vec<EpisodeMetrics>, Vec<Vec<TraceRow>>) {
    episode::run_seeded(
        cfg,
        track,
        ctrl,
        episodes,
        seed,
        keep_traces,
        &mut |m| {
            if let Some(p) = progress {
                p.item_done(Some(m.success));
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

/// After a run with recordings: Ctrl-C is an error (exit 130) once everything is saved.
pub fn check_interrupted(dir: &Path) -> Result<()> {
    if crate::interrupt::requested() {
        return Err(crate::error::Interrupted(format!(
            "the complete episodes are saved in {} (the cut episode is marked `interrupted` in \
             the recording)",
            dir.display()
        ))
        .into());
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
        success_ci_low: crate::stats::wilson(successes, m.len()).0,
        success_ci_high: crate::stats::wilson(successes, m.len()).1,
        velocity_mean: vm,
        velocity_std: vs,
        x4_abs_mean: mean_std(&m.iter().map(|e| e.x4_abs_mean).collect::<Vec<_>>()).0,
        iteration_us: mean_std(&m.iter().map(|e| e.iteration_us).collect::<Vec<_>>()).0,
        fork_capture_rate: {
            let frames: usize = m.iter().map(|e| e.fork_frames).sum();
            let captured: usize = m.iter().map(|e| e.fork_captured).sum();
            if frames == 0 {
                0.0
            } else {
                captured as f64 / frames as f64
            }
        },
    }
}
