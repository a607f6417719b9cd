//! `sacpid train`: SAC-PID training on one or several paths. The loop is
//! [`crate::train`]; this command loads the paths, creates (or reopens) the run folder,
//! writes metrics.csv and the progress bar per episode, handles Ctrl-C and `--resume`, and
//! saves the final model in `models/<name>/`.

use crate::config::Config;
use crate::error::InputError;
use crate::report::Progress;
use crate::report::training::{METRICS_HEADER, plots};
use crate::sac::training::checkpoint::{self, BestEval};
use crate::track::{Track, load_many};
use crate::train::{EpisodeStats, RunEnd, Trainer};
use anyhow::{Context, Result};
use std::collections::VecDeque;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// Options of `sacpid train`.
#[derive(Debug, Clone)]
pub struct TrainArgs {
    /// `--path` (see [`crate::track::load_many`]).
    pub path: String,
    pub name: Option<String>,
    pub out: Option<PathBuf>,
    /// Continue this run folder.
    pub resume: Option<PathBuf>,
    /// Override of `train.episodes` (also when resuming, to extend a run).
    pub episodes: Option<usize>,
    /// Where models are saved (default `models`).
    pub models_dir: PathBuf,
    /// Allow training on held-out suite paths.
    pub allow_heldout: bool,
    /// `--device`: where the updates run (overrides `sac.device`, also when resuming; a
    /// resumed run repeats the uninterrupted one exactly only on the same device).
    pub device: Option<crate::config::SacDevice>,
}

/// One metrics.csv row (columns of [`METRICS_HEADER`]).
fn metrics_row(t: &Trainer, e: &EpisodeStats, eval: Option<f64>) -> String {
    let st = &t.st;
    let l = &e.losses;
    let mut row = String::new();
    let _ = write!(
        row,
        "{},{},{},{},{:?},{},{:.4},{:.4},{:.4},{:.5},{:.5},{:.5},{:.5},{:.5},{:.4}",
        st.episode,
        st.env_steps,
        st.updates,
        e.success as u8,
        e.status,
        e.steps,
        e.ret,
        e.distance,
        e.velocity,
        e.x4_abs_mean,
        l.value,
        l.critic,
        l.actor,
        l.alpha,
        l.log_prob,
    );
    for g in e.gains {
        let _ = write!(row, ",{g:.5}");
    }
    let path = format!("{}{}", e.path, if e.reversed { "~rev" } else { "" });
    let _ = write!(
        row,
        ",{},{},{:.1}",
        eval.map_or(String::new(), |e| format!("{e:.3}")),
        path,
        st.wall_s
    );
    row
}

fn write_metrics(dir: &Path, rows: &[String]) -> Result<()> {
    let mut csv = String::from(METRICS_HEADER);
    csv.push('\n');
    for r in rows {
        csv.push_str(r);
        csv.push('\n');
    }
    crate::atomic::write(&dir.join("metrics.csv"), csv.as_bytes())
}

/// The run's config and folder: its own when resuming, else the command line's in a new one.
fn open_run(cli_cfg: &Config, args: &TrainArgs) -> Result<(Config, PathBuf)> {
    match &args.resume {
        Some(run) => {
            let c = run.join("config.toml");
            if !c.is_file() {
                return Err(InputError(format!(
                    "cannot resume {}: no config.toml in it",
                    run.display()
                ))
                .into());
            }
            let cfg = Config::load(Some(&c), &[])
                .with_context(|| format!("resuming {}", run.display()))?;
            Ok((cfg, run.clone()))
        }
        None => {
            let label = args.path.replace(['/', ','], "+");
            let dir =
                crate::rundir::create(args.out.as_deref(), &format!("train-{label}"), cli_cfg)?;
            Ok((cli_cfg.clone(), dir))
        }
    }
}

pub fn run(cli_cfg: &Config, args: &TrainArgs) -> Result<()> {
    // Bad input first: an unknown or broken path file leaves no run folder behind.
    let tracks = load_many(&args.path)?;
    crate::track::refuse_heldout(&tracks, args.allow_heldout, "train")?;
    let names: Vec<String> = tracks.iter().map(|t| t.name.clone()).collect();
    let tracks: Vec<Arc<Track>> = tracks.into_iter().map(Arc::new).collect();
    let mut cli_cfg = cli_cfg.clone();
    if let Some(d) = args.device {
        cli_cfg.sac.device = d;
    }
    // An unavailable device is bad input too: checked before the run folder exists.
    crate::sac::backend::training_device(cli_cfg.sac.device)?;
    let (mut cfg, dir) = open_run(&cli_cfg, args)?;
    if let Some(n) = args.episodes {
        cfg.train.episodes = n;
    }
    if let Some(d) = args.device {
        cfg.sac.device = d;
    }
    let device = crate::sac::backend::describe(cfg.sac.device);
    eprintln!("training on {device}");
    crate::atomic::write(&dir.join("config.toml"), cfg.to_toml().as_bytes())?;
    let default_name = if names.len() == 1 {
        format!("model-{}", names[0])
    } else {
        "model-multi".to_string()
    };
    let name = args.name.clone().unwrap_or(default_name);
    let ckpt_dir = dir.join("checkpoint");
    let resume = args.resume.is_some() && ckpt_dir.is_dir();
    let mut trainer = Trainer::new(&cfg, &tracks, &ckpt_dir, resume)?;
    let mut rows = kept_metrics(&dir, resume, trainer.st.episode);
    crate::interrupt::install();
    if let RunEnd::Interrupted = train_with_progress(&mut trainer, &names, &dir, &mut rows)? {
        plots(&dir, &rows, &name)?;
        return Err(crate::error::Interrupted(format!(
            "the partial episode {} was dropped; checkpoint after episode {} saved in {}; \
             continue with `sacpid train --path {} --resume {}`",
            trainer.st.episode + 1,
            trainer.st.episode,
            ckpt_dir.display(),
            args.path,
            dir.display()
        ))
        .into());
    }
    plots(&dir, &rows, &name)?;
    ship(&mut trainer, args, &cfg, &names, &dir, &name, &device)
}

/// A resumed run's metrics.csv rows up to its checkpoint (later rows belong to episodes the
/// checkpoint does not hold, and are run again).
fn kept_metrics(dir: &Path, resume: bool, episodes: u64) -> Vec<String> {
    if !resume {
        return Vec::new();
    }
    let text = std::fs::read_to_string(dir.join("metrics.csv")).unwrap_or_default();
    text.lines()
        .skip(1)
        .take(episodes as usize)
        .map(str::to_string)
        .collect()
}

/// Run the trainer to `train.episodes`, writing metrics.csv and progress after each episode.
fn train_with_progress(
    trainer: &mut Trainer,
    names: &[String],
    dir: &Path,
    rows: &mut Vec<String>,
) -> Result<RunEnd> {
    let total = trainer.cfg.train.episodes as u64;
    let prefix = if names.len() == 1 {
        names[0].clone()
    } else {
        format!("{} paths", names.len())
    };
    let bar = Progress::stderr(&format!("train {prefix}"), "episodes", total);
    bar.set_position(trainer.st.episode);
    let mut t_ep = Instant::now();
    let mut recent: VecDeque<bool> = VecDeque::new();
    let end = crate::sac::backend::in_pool(|| {
        trainer.run(total, crate::interrupt::flag(), |t, e, eval| {
            let dt = t_ep.elapsed().as_secs_f64().max(1e-9);
            t_ep = Instant::now();
            recent.push_back(e.success);
            if recent.len() > 20 {
                recent.pop_front();
            }
            rows.push(metrics_row(t, e, eval.as_ref().map(|b| b.success)));
            write_metrics(dir, rows)?;
            bar.set_message(format!(
                "last 20: {:.0}% | {} | return {:.1} | {:.0} env steps/s | {:.0} updates/s{}",
                100.0 * recent.iter().filter(|&&s| s).count() as f64 / recent.len() as f64,
                e.path,
                e.ret,
                e.env_steps as f64 / dt,
                e.updates as f64 / dt,
                eval.as_ref().map_or(String::new(), eval_message)
            ));
            bar.item_done_with_line(Some(e.success));
            Ok(())
        })
    })?;
    match end {
        RunEnd::Interrupted => bar.abandon(),
        RunEnd::Done => bar.finish(),
    }
    Ok(end)
}

/// The progress line's periodic evaluation: success, and the weakest rung's with
/// `train.eval_rungs`.
fn eval_message(e: &BestEval) -> String {
    let rungs: Vec<String> = e
        .rungs
        .iter()
        .map(|r| format!("{:.1}", 100.0 * r))
        .collect();
    let worst = e.worst_rung().map_or(String::new(), |w| {
        format!(
            ", weakest rung {:.1}% (rungs {} %)",
            100.0 * w,
            rungs.join(" / ")
        )
    });
    format!(" | eval {:.1}%{worst}", 100.0 * e.success)
}

/// The finished run: evaluate the shipped policy, write summary.json, save the model.
fn ship(
    trainer: &mut Trainer,
    args: &TrainArgs,
    cfg: &Config,
    names: &[String],
    dir: &Path,
    name: &str,
    device: &str,
) -> Result<()> {
    let shipped = trainer.shipped_policy().clone();
    let final_eval = trainer
        .evaluate_policy(&shipped, cfg.train.eval_episodes.max(5), cfg.seed ^ 0xE7A1)?
        .success;
    let st = &trainer.st;
    let selected = st.best.clone(); // set only with train.keep_best
    let summary = serde_json::json!({
        "name": name,
        "path": args.path,
        "paths": names,
        "episodes": st.episode,
        "env_steps": st.env_steps,
        "updates": st.updates,
        "wall_s": st.wall_s,
        "final_eval_success": final_eval,
        "selected": selected.as_ref().map(|b| serde_json::json!({
            "episode": b.episode,
            "eval_success": b.success,
            "eval_x4_abs_mean": b.x4_abs_mean,
            "eval_worst_rung": b.worst_rung(),
            "eval_rungs": b.rungs,
        })),
        "algo": cfg.sac.algo,
        "device": device,
        "run_dir": dir,
    });
    crate::atomic::write(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let model_dir = args.models_dir.join(name);
    let mut agent = trainer.agent.clone();
    agent.policy = shipped;
    checkpoint::save_model(&model_dir, &agent, cfg, &summary)?;
    if let Some(b) = selected {
        eprintln!(
            "train.keep_best: shipping the policy after episode {} (its evaluation on the training paths: {:.1}% success, mean |x4| {:.4})",
            b.episode,
            100.0 * b.success,
            b.x4_abs_mean
        );
    }
    eprintln!(
        "trained {} episodes on {} in {:.0} s: final deterministic eval success {:.0}%; model in {}, run in {}",
        st.episode,
        names.join(", "),
        st.wall_s,
        100.0 * final_eval,
        model_dir.display(),
        dir.display()
    );
    println!("{summary}");
    Ok(())
}
