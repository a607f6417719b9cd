//! The SAC-PID training loop (paper Algorithm 1) as named steps: [`Trainer::collect_episode`]
//! (act, step the environment, store, [`Trainer::update`] after every step),
//! [`Trainer::evaluate_policy`] (deterministic episodes on every training path) and
//! [`Trainer::checkpoint`]. [`Trainer::run`] strings them together and hands each finished
//! episode to the caller (the command writes metrics and progress).
//!
//! Several paths: each episode draws its path, and (by default with several paths) a random
//! start point on the loop and a random driving direction; optionally the robot's dynamics
//! (`train.randomize`). Every random draw comes from `rng_for(seed, stream, counter)`, so a
//! resumed run repeats the uninterrupted one exactly (given the replay buffer in the
//! checkpoint, `train.save_buffer = true`).
//!
//! Ctrl-C is checked every control period. A partial episode is dropped: the agent, the replay
//! buffer and the counters roll back to the episode's start (a cheap clone and an undo log),
//! and the checkpoint holds that state, so `--resume` replays the dropped episode exactly.

mod evaluation;

use super::sampling::{failure_weights, pick_weighted};
pub use super::stats::EpisodeStats;
use super::stats::{EpisodeAcc, Exploring};
use crate::config::{Config, Exploration, PathSampling};
use crate::control::Controller;
use crate::env::{Env, Step};
use crate::sac::nets::Mlp;
use crate::sac::policy::{policy_out, squash};
use crate::sac::training::agent::{Agent, Losses};
use crate::sac::training::checkpoint::{self, BestEval, TrainState};
use crate::sac::training::replay::{Batch, Replay};
use crate::sac::{ACT, Decision, SacPid};
use crate::seed::rng_for;
use crate::sim::Status;
use crate::sim::dynamics::draw_robot;
use crate::track::Track;
use anyhow::{Result, bail};
use rand::Rng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// How [`Trainer::run`] ended.
pub enum RunEnd {
    Done,
    /// Ctrl-C: the checkpoint holds the state after the last finished episode.
    Interrupted,
}

/// One training environment: a track in one direction.
struct Lane {
    env: Env,
    name: String,
    reversed: bool,
}

/// Agent, replay buffer, environments and counters of one run.
pub struct Trainer {
    pub cfg: Config,
    pub agent: Agent,
    pub replay: Replay,
    pub st: TrainState,
    /// `train.keep_best`: the policy of `st.best`.
    pub best_policy: Option<Mlp>,
    lanes: Vec<Lane>,
    tracks: Vec<Arc<Track>>,
    random_start: bool,
    ckpt_dir: PathBuf,
    /// The acting controller: the same SAC-PID chain as evaluation, fed exploration actions.
    ctrl: SacPid,
    batch: Batch,
    /// Wall time of earlier sessions of this run (resumed), s, and this session's start.
    wall0: f64,
    started: std::time::Instant,
}

impl Trainer {
    /// A fresh run on `tracks` (or, with `resume`, the state of the checkpoint in `ckpt_dir`).
    pub fn new(cfg: &Config, tracks: &[Arc<Track>], ckpt_dir: &Path, resume: bool) -> Result<Self> {
        let many = tracks.len() > 1;
        let both = cfg.train.both_directions.resolve(many);
        let mut lanes = Vec::new();
        for t in tracks {
            lanes.push(Lane {
                env: Env::new(cfg, t.clone()),
                name: t.name.clone(),
                reversed: false,
            });
            if both {
                lanes.push(Lane {
                    env: Env::new(cfg, Arc::new(t.reversed())),
                    name: t.name.clone(),
                    reversed: true,
                });
            }
        }
        let mut best_policy = None;
        let (agent, replay, mut st) = if resume {
            let (a, r, s) = checkpoint::load_checkpoint(ckpt_dir, cfg)?;
            let r = r.ok_or_else(|| {
                crate::error::InputError(format!(
                    "checkpoint {} has no replay buffer (train.save_buffer = false): it cannot resume exactly",
                    ckpt_dir.display()
                ))
            })?;
            if s.best.is_some() {
                best_policy = Some(checkpoint::load_best_policy(ckpt_dir, cfg)?);
            }
            (a, r, s)
        } else {
            (
                Agent::new(&cfg.sac, cfg.seed),
                Replay::new(cfg.sac.buffer_size, cfg.sac.obs_dim()),
                TrainState::default(),
            )
        };
        let agent = agent.to_device(&crate::sac::backend::training_device(cfg.sac.device)?);
        // One (episodes, failures) count per lane; a checkpoint from before the counts has none.
        st.lane_stats.resize(lanes.len(), (0, 0));
        let wall0 = st.wall_s;
        let ctrl = SacPid::new("train".into(), &agent.policy, &cfg.sac, &cfg.control);
        Ok(Self {
            agent,
            replay,
            st,
            best_policy,
            lanes,
            tracks: tracks.to_vec(),
            random_start: cfg.train.random_start.resolve(many),
            ckpt_dir: ckpt_dir.to_path_buf(),
            ctrl,
            batch: Batch::default(),
            cfg: cfg.clone(),
            wall0,
            started: std::time::Instant::now(),
        })
    }

    /// Step 0: the episode's lane, start point and robot, drawn from (seed, episode).
    fn setup_episode(&mut self, ep: u64) -> (usize, f64) {
        let mut rng = rng_for(self.cfg.seed, 5, ep);
        let lane = match self.cfg.train.path_sampling {
            PathSampling::Uniform => rng.random_range(0..self.lanes.len()),
            PathSampling::Failures => {
                let w = failure_weights(&self.st.lane_stats, self.lanes.len());
                pick_weighted(&w, rng.random::<f64>())
            }
        };
        let len = self.lanes[lane].env.track().main.length;
        let start_s = if self.random_start {
            rng.random_range(0.0..len)
        } else {
            self.lanes[lane].env.track().start_s()
        };
        let rz = &self.cfg.train.randomize;
        if rz.enabled {
            let (robot, b_x) = draw_robot(rz, &self.cfg.robot, &mut rng);
            self.lanes[lane].env.set_robot(&robot);
            if let Some(b_x) = b_x {
                self.ctrl.set_cruise_speed(b_x);
            }
        }
        (lane, start_s)
    }

    /// Step 1: the action for `obs` from the acting `policy`: uniform during warm-up, else
    /// the policy's sample with the exploration noise `eps` (advanced here for `smooth`).
    fn explore(
        cfg: &Config,
        env_steps: u64,
        policy: &Mlp,
        obs: &[f32],
        eps: &mut [f64; ACT],
        rng: &mut StdRng,
    ) -> [f32; ACT] {
        if env_steps < cfg.sac.warmup_steps as u64 {
            return std::array::from_fn(|_| rng.random_range(-1.0..=1.0));
        }
        let fresh: [f64; ACT] = std::array::from_fn(|_| StandardNormal.sample(rng));
        match cfg.sac.exploration {
            Exploration::White => *eps = fresh,
            Exploration::Smooth => {
                let rho = cfg.sac.noise_correlation;
                let k = (1.0 - rho * rho).sqrt();
                for i in 0..ACT {
                    eps[i] = rho * eps[i] + k * fresh[i];
                }
            }
        }
        let (mean, log_std) = policy_out(policy, obs);
        squash(&mean, &log_std, eps)
    }

    /// Step 2: one gradient update on a seeded minibatch; a non-finite loss stops the run.
    pub fn update(&mut self) -> Result<Losses> {
        let mut r = rng_for(self.cfg.seed, 4, self.st.updates);
        self.replay
            .sample(self.cfg.sac.batch_size, &mut r, &mut self.batch);
        let l = self.agent.update(&self.batch);
        self.st.updates += 1;
        if !(l.value.is_finite() && l.critic.is_finite() && l.actor.is_finite()) {
            let last = if self.ckpt_dir.join("state.json").is_file() {
                format!("the last good checkpoint is in {}", self.ckpt_dir.display())
            } else {
                "no checkpoint was written before it".to_string()
            };
            bail!(
                "training diverged: non-finite loss at episode {}, update {} (value {}, critic {}, actor {}); \
                 {last}; try a smaller sac.lr",
                self.st.episode,
                self.st.updates,
                l.value,
                l.critic,
                l.actor,
            );
        }
        Ok(l)
    }

    /// One training episode: act, step, store, update. Returns None when `stop` was raised
    /// mid-episode; then everything is rolled back to the episode's start.
    pub fn collect_episode(&mut self, stop: &AtomicBool) -> Result<Option<EpisodeStats>> {
        let ep = self.st.episode;
        let snapshot = (self.agent.clone(), self.st.clone());
        self.replay.begin_undo();
        let (lane, start_s) = self.setup_episode(ep);
        let ep_seed = rng_for(self.cfg.seed, 2, ep).random::<u64>();
        let mut ex = Exploring::new(rng_for(self.cfg.seed, 3, ep));
        let mut acc = EpisodeAcc::new(self.st.env_steps, self.st.updates);
        self.ctrl.reset();
        self.ctrl.set_policy(&self.agent.policy);
        let mut state = self.lanes[lane].env.reset_from(ep_seed, start_s);
        ex.last_obs = state.map(|s| self.ctrl.observation(&s));
        let info = loop {
            if stop.load(Ordering::SeqCst) {
                self.agent = snapshot.0;
                self.st = snapshot.1;
                self.replay.undo();
                return Ok(None);
            }
            let (decision, step) = self.act_and_step(lane, state.as_ref(), &mut ex);
            acc.add(&step, &decision);
            self.store(&decision, &step, &mut ex);
            if self.st.env_steps >= self.cfg.sac.warmup_steps as u64
                && self.replay.len() >= self.cfg.sac.batch_size
            {
                for _ in 0..self.cfg.sac.gradient_steps {
                    acc.add_losses(&self.update()?);
                }
                self.ctrl.set_policy(&self.agent.policy);
            }
            state = step.state;
            if step.done || step.truncated {
                break step.info;
            }
        };
        Ok(Some(self.finish_episode(lane, &info, acc)))
    }

    /// One control period: the exploring action through the SAC-PID chain, then the
    /// environment's step.
    fn act_and_step(
        &mut self,
        lane: usize,
        state: Option<&crate::vision::State>,
        ex: &mut Exploring,
    ) -> (Decision, Step) {
        let (cfg, env_steps) = (&self.cfg, self.st.env_steps);
        let (eps, rng) = (&mut ex.eps, &mut ex.rng);
        let decision = self.ctrl.step_with(state, |policy, obs| {
            Self::explore(cfg, env_steps, policy, obs, eps, rng)
        });
        let step = self.lanes[lane].env.step(decision.out.v, decision.out.w);
        self.st.env_steps += 1;
        (decision, step)
    }

    /// Store (s, a, r, s', done). s' falls back to the last seen state when the line is lost
    /// on a terminal step (its value is masked by done). With history, s' is built after s
    /// was pushed, so it is the observation the next step acts on.
    fn store(&mut self, d: &Decision, step: &Step, ex: &mut Exploring) {
        let next_obs = step.state.map(|s| self.ctrl.observation(&s));
        if let Some(o) = &d.obs {
            let next = next_obs.as_ref().or(if step.done {
                ex.last_obs.as_ref()
            } else {
                None
            });
            if let Some(n) = next {
                self.replay
                    .push(o, &d.action, step.reward as f32, n, step.done);
            }
        }
        if next_obs.is_some() {
            ex.last_obs = next_obs;
        }
    }

    /// Episode bookkeeping: counters, the lane's failure count, the episode's statistics.
    fn finish_episode(
        &mut self,
        lane: usize,
        info: &crate::env::Info,
        acc: EpisodeAcc,
    ) -> EpisodeStats {
        self.st.episode += 1;
        let ls = &mut self.st.lane_stats[lane];
        ls.0 += 1;
        ls.1 += u64::from(info.status == Status::OffLine);
        self.st.wall_s = self.wall0 + self.started.elapsed().as_secs_f64();
        self.st.log_alpha = self.agent.log_alpha;
        self.st.alpha_adam = self.agent.alpha_adam();
        let nl = acc.n_loss.max(1) as f64;
        let t = &info.truth;
        let steps = acc.steps;
        EpisodeStats {
            path: self.lanes[lane].name.clone(),
            reversed: self.lanes[lane].reversed,
            status: info.status,
            success: info.status == Status::Goal,
            steps,
            ret: acc.ret,
            distance: t.distance,
            velocity: t.average_velocity(),
            x4_abs_mean: acc.sum_x4 / steps as f64,
            losses: Losses {
                value: acc.loss_sum.value / nl,
                critic: acc.loss_sum.critic / nl,
                actor: acc.loss_sum.actor / nl,
                alpha: self.agent.alpha(),
                log_prob: acc.loss_sum.log_prob / nl,
            },
            gains: acc.gain_sum.map(|g| g / steps as f64),
            env_steps: self.st.env_steps - acc.steps0,
            updates: self.st.updates - acc.upd0,
        }
    }

    /// The policy to ship: the selected one with `train.keep_best` (the only case with a
    /// best policy), else the current one.
    pub fn shipped_policy(&self) -> &Mlp {
        self.best_policy.as_ref().unwrap_or(&self.agent.policy)
    }

    /// Step 3: write every network, optimiser, the replay buffer and the counters.
    pub fn checkpoint(&self) -> Result<()> {
        let r = self.cfg.train.save_buffer.then_some(&self.replay);
        checkpoint::save_checkpoint(
            &self.ckpt_dir,
            &self.agent,
            r,
            self.best_policy.as_ref(),
            &self.st,
            &self.cfg,
        )
    }

    /// Train until `total` episodes: collect, evaluate when due, report, checkpoint when due.
    /// `report` gets each finished episode and its periodic evaluation (if one ran).
    pub fn run(
        &mut self,
        total: u64,
        stop: &AtomicBool,
        mut report: impl FnMut(&Trainer, &EpisodeStats, Option<BestEval>) -> Result<()>,
    ) -> Result<RunEnd> {
        if self.cfg.train.keep_best && self.st.best.is_none() {
            // The untrained policy is a candidate (before episode 1; a resumed run has it).
            self.evaluate_and_select()?;
        }
        while self.st.episode < total {
            let Some(stats) = self.collect_episode(stop)? else {
                self.checkpoint()?;
                return Ok(RunEnd::Interrupted);
            };
            let every = self.cfg.train.eval_every as u64;
            let eval = if every > 0 && self.st.episode % every == 0 {
                Some(self.evaluate_and_select()?)
            } else {
                None
            };
            report(self, &stats, eval)?;
            let interrupted = stop.load(Ordering::SeqCst);
            let every = self.cfg.train.checkpoint_every as u64;
            if interrupted || (every > 0 && self.st.episode % every == 0) {
                self.checkpoint()?;
            }
            if interrupted {
                return Ok(RunEnd::Interrupted);
            }
        }
        self.checkpoint()?;
        Ok(RunEnd::Done)
    }
}
