//! `sacpid train`: SAC-PID training on one path (paper Algorithm 1), with a run folder
//! (resolved config, metrics.csv, checkpoint, plots), periodic deterministic evaluation,
//! Ctrl-C checkpointing, `--resume`, and the final model in `models/<name>/`.
//!
//! Every random draw comes from `rng_for(seed, stream, counter)` (episodes, warm-up actions,
//! exploration, minibatches, reparameterisation), so a resumed run repeats the uninterrupted
//! one exactly (given the replay buffer in the checkpoint, `train.save_buffer = true`).

use super::InputError;
use crate::config::Config;
use crate::control::DualPid;
use crate::env::Env;
use crate::episode;
use crate::report::training::{METRICS_HEADER, plots};
use crate::sac::agent::{Agent, Losses, rng_for};
use crate::sac::checkpoint::{self, TrainState};
use crate::sac::controller::{SacPid, gains_from_action};
use crate::sac::replay::{ACT, Batch, OBS, Replay};
use crate::track::Track;
use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use rand::Rng;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Options of `sacpid train`.
#[derive(Debug, Clone)]
pub struct TrainArgs {
    pub path: String,
    pub name: Option<String>,
    pub out: Option<PathBuf>,
    /// Continue this run folder.
    pub resume: Option<PathBuf>,
    /// Override of `train.episodes` (also when resuming, to extend a run).
    pub episodes: Option<usize>,
    /// Where models are saved (default `models`).
    pub models_dir: PathBuf,
}

static STOP: AtomicBool = AtomicBool::new(false);

/// Deterministic evaluation of the current policy (separate env, no learning).
/// Episodes start with the seeded start jitter on, as in `sacpid eval`.
fn evaluate(cfg: &Config, track: &Arc<Track>, agent: &Agent, episodes: usize, seed: u64) -> f64 {
    let mut cfg = cfg.clone();
    cfg.sim.start_jitter.enabled = true;
    let cfg = &cfg;
    let mut ctrl = SacPid::new(
        "eval".into(),
        &agent.policy,
        &cfg.sac.gain_ranges,
        &cfg.control,
    );
    let mut env = Env::new(cfg, track.clone());
    let ok = (0..episodes)
        .filter(|&i| {
            episode::run(
                &mut env,
                &mut ctrl,
                seed.wrapping_add(1_000_003 * (i as u64 + 1)),
                None,
            )
            .success
        })
        .count();
    ok as f64 / episodes.max(1) as f64
}

pub fn run(cli_cfg: &Config, args: &TrainArgs) -> Result<()> {
    // Bad input first: an unknown or broken path file leaves no run folder behind.
    let track = Arc::new(Track::load(&args.path)?);
    // Config: the run's own when resuming, else the CLI's.
    let (mut cfg, dir) = match &args.resume {
        Some(run) => {
            let c = run.join("config.toml");
            if !c.is_file() {
                return Err(InputError(format!(
                    "cannot resume {}: no config.toml in it",
                    run.display()
                ))
                .into());
            }
            (
                Config::load(Some(&c), &[])
                    .with_context(|| format!("resuming {}", run.display()))?,
                run.clone(),
            )
        }
        None => {
            let dir = crate::rundir::create(
                args.out.as_deref(),
                &format!("train-{}", args.path),
                cli_cfg,
            )?;
            (cli_cfg.clone(), dir)
        }
    };
    if let Some(n) = args.episodes {
        cfg.train.episodes = n;
    }
    crate::atomic::write(&dir.join("config.toml"), cfg.to_toml().as_bytes())?;
    let name = args
        .name
        .clone()
        .unwrap_or_else(|| format!("model-{}", track.name));
    let seed = cfg.seed;
    let ckpt_dir = dir.join("checkpoint");

    let (mut agent, mut replay, mut st, mut rows) = if args.resume.is_some() && ckpt_dir.is_dir() {
        let (a, r, s) = checkpoint::load_checkpoint(&ckpt_dir, &cfg)?;
        let r = r.ok_or_else(|| InputError(format!(
            "checkpoint {} has no replay buffer (train.save_buffer = false): it cannot resume exactly",
            ckpt_dir.display()
        )))?;
        let text = std::fs::read_to_string(dir.join("metrics.csv")).unwrap_or_default();
        let rows: Vec<String> = text
            .lines()
            .skip(1)
            .take(s.episode as usize)
            .map(str::to_string)
            .collect();
        (a, r, s, rows)
    } else {
        (
            Agent::new(&cfg.sac, seed),
            Replay::new(cfg.sac.buffer_size),
            TrainState::default(),
            Vec::new(),
        )
    };

    STOP.store(false, Ordering::SeqCst);
    let _ = ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst));

    let mut env = Env::new(&cfg, track.clone());
    let mut pid = DualPid::new(&cfg.control);
    let mut batch = Batch::default();
    let total = cfg.train.episodes as u64;
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} train {prefix} [{bar:25}] {pos}/{len} ep ({elapsed}) {msg}",
        )
        .expect("static template")
        .progress_chars("=> "),
    );
    bar.set_prefix(track.name.clone());
    bar.set_position(st.episode);
    let started = Instant::now();
    let wall0 = st.wall_s;
    let save = |agent: &Agent, replay: &Replay, st: &TrainState| -> Result<()> {
        let r = cfg.train.save_buffer.then_some(replay);
        checkpoint::save_checkpoint(&ckpt_dir, agent, r, st, &cfg)
    };
    let mut recent: std::collections::VecDeque<bool> = Default::default();

    while st.episode < total {
        let ep = st.episode;
        let ep_seed = rng_for(seed, 2, ep).random::<u64>();
        let t_ep = Instant::now();
        let (steps0, upd0) = (st.env_steps, st.updates);
        pid.reset();
        let mut state = env.reset(ep_seed);
        let mut last_obs: Option<[f32; OBS]> = state.map(|s| s.0);
        let (mut ret, mut steps, mut sum_x4) = (0.0, 0usize, 0.0);
        let mut loss_sum = Losses::default();
        let mut n_loss = 0usize;
        let mut gain_sum = [0.0; 6];
        let mut act_rng = rng_for(seed, 3, ep);
        let status = loop {
            let (obs, action) = match state {
                Some(s) => {
                    let obs = s.0;
                    let a: [f32; ACT] = if st.env_steps < cfg.sac.warmup_steps as u64 {
                        std::array::from_fn(|_| act_rng.random_range(-1.0..=1.0))
                    } else {
                        agent.act(&obs, false, &mut act_rng)
                    };
                    (Some(obs), a)
                }
                None => (None, [0.0; ACT]),
            };
            let gains = gains_from_action(&action, &cfg.sac.gain_ranges);
            let out = match state {
                Some(s) => pid.step(s.x4(), s.ec(), &gains),
                None => pid.hold(&gains),
            };
            let step = env.step(out.v, out.w);
            st.env_steps += 1;
            steps += 1;
            ret += step.reward;
            if let Some(s) = &step.state {
                sum_x4 += s.x4().abs();
            }
            for (g, v) in gain_sum.iter_mut().zip(gains) {
                *g += v;
            }
            // Store (s, a, r, s', done): s' falls back to the last seen state when the line is
            // lost on a terminal step (its value is masked by done).
            if let Some(o) = obs {
                let next = step
                    .state
                    .map(|s| s.0)
                    .or(if step.done { last_obs } else { None });
                if let Some(n) = next {
                    replay.push(&o, &action, step.reward as f32, &n, step.done);
                }
            }
            if step.state.is_some() {
                last_obs = step.state.map(|s| s.0);
            }
            if st.env_steps >= cfg.sac.warmup_steps as u64 && replay.len() >= cfg.sac.batch_size {
                for _ in 0..cfg.sac.gradient_steps {
                    let mut r = rng_for(seed, 4, st.updates);
                    replay.sample(cfg.sac.batch_size, &mut r, &mut batch);
                    let l = agent.update(&batch);
                    st.updates += 1;
                    if !(l.value.is_finite() && l.critic.is_finite() && l.actor.is_finite()) {
                        let last = if ckpt_dir.join("state.json").is_file() {
                            format!("the last good checkpoint is in {}", ckpt_dir.display())
                        } else {
                            "no checkpoint was written before it".to_string()
                        };
                        bail!(
                            "training diverged: non-finite loss at episode {ep}, update {} (value {}, critic {}, actor {}); \
                             {last}; try a smaller sac.lr",
                            st.updates,
                            l.value,
                            l.critic,
                            l.actor,
                        );
                    }
                    loss_sum.value += l.value;
                    loss_sum.critic += l.critic;
                    loss_sum.actor += l.actor;
                    loss_sum.log_prob += l.log_prob;
                    n_loss += 1;
                }
            }
            state = step.state;
            if step.done || step.truncated {
                break step.info;
            }
        };
        st.episode += 1;
        st.log_alpha = agent.log_alpha;
        st.alpha_adam = agent.alpha_adam();
        st.wall_s = wall0 + started.elapsed().as_secs_f64();
        let success = status.status == crate::sim::Status::Goal;
        recent.push_back(success);
        if recent.len() > 20 {
            recent.pop_front();
        }
        let eval = (cfg.train.eval_every > 0 && st.episode % cfg.train.eval_every as u64 == 0)
            .then(|| {
                evaluate(
                    &cfg,
                    &track,
                    &agent,
                    cfg.train.eval_episodes,
                    seed ^ st.episode,
                )
            });
        let nl = n_loss.max(1) as f64;
        let t = &status.truth;
        let mut row = String::new();
        let _ = write!(
            row,
            "{},{},{},{},{:?},{},{:.4},{:.4},{:.4},{:.5},{:.5},{:.5},{:.5},{:.5},{:.4}",
            st.episode,
            st.env_steps,
            st.updates,
            success as u8,
            status.status,
            steps,
            ret,
            t.distance,
            if t.time > 0.0 {
                t.distance / t.time
            } else {
                0.0
            },
            sum_x4 / steps as f64,
            loss_sum.value / nl,
            loss_sum.critic / nl,
            loss_sum.actor / nl,
            agent.alpha(),
            loss_sum.log_prob / nl,
        );
        for g in gain_sum {
            let _ = write!(row, ",{:.5}", g / steps as f64);
        }
        let _ = write!(
            row,
            ",{},{:.1}",
            eval.map_or(String::new(), |e| format!("{e:.3}")),
            st.wall_s
        );
        rows.push(row);
        let mut csv = String::from(METRICS_HEADER);
        csv.push('\n');
        for r in &rows {
            csv.push_str(r);
            csv.push('\n');
        }
        crate::atomic::write(&dir.join("metrics.csv"), csv.as_bytes())?;
        let dt = t_ep.elapsed().as_secs_f64().max(1e-9);
        bar.set_position(st.episode);
        bar.set_message(format!(
            "success {:.0}% | return {:.1} | {:.0} env steps/s | {:.0} updates/s{}",
            100.0 * recent.iter().filter(|&&s| s).count() as f64 / recent.len() as f64,
            ret,
            (st.env_steps - steps0) as f64 / dt,
            (st.updates - upd0) as f64 / dt,
            eval.map_or(String::new(), |e| format!(" | eval {:.0}%", 100.0 * e))
        ));
        let interrupted = STOP.load(Ordering::SeqCst);
        if interrupted
            || (cfg.train.checkpoint_every > 0
                && st.episode % cfg.train.checkpoint_every as u64 == 0)
        {
            save(&agent, &replay, &st)?;
        }
        if interrupted {
            bar.abandon();
            plots(&dir, &rows, &name)?;
            bail!(
                "interrupted at episode {}: checkpoint saved in {}; continue with `sacpid train --path {} --resume {}`",
                st.episode,
                ckpt_dir.display(),
                args.path,
                dir.display()
            );
        }
    }
    bar.finish_and_clear();
    save(&agent, &replay, &st)?;
    plots(&dir, &rows, &name)?;
    let final_eval = evaluate(
        &cfg,
        &track,
        &agent,
        cfg.train.eval_episodes.max(5),
        seed ^ 0xE7A1,
    );
    let summary = serde_json::json!({
        "name": name,
        "path": track.name,
        "episodes": st.episode,
        "env_steps": st.env_steps,
        "updates": st.updates,
        "wall_s": st.wall_s,
        "final_eval_success": final_eval,
        "algo": cfg.sac.algo,
        "run_dir": dir,
    });
    crate::atomic::write(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let model_dir = args.models_dir.join(&name);
    checkpoint::save_model(&model_dir, &agent, &cfg, &summary)?;
    eprintln!(
        "trained {} episodes on {} in {:.0} s: final deterministic eval success {:.0}%; model in {}, run in {}",
        st.episode,
        track.name,
        st.wall_s,
        100.0 * final_eval,
        model_dir.display(),
        dir.display()
    );
    println!("{summary}");
    Ok(())
}
