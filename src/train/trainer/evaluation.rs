//! The trainer's periodic evaluation (`train.eval_every`) and model selection
//! (`train.keep_best`): deterministic episodes on every training path, on the configured
//! robot, on robots drawn from `train.randomize`, or on each rung of `train.eval_rungs`.

use super::Trainer;
use crate::config::{Config, EvalRobot, EvalRung, RobotConfig};
use crate::env::Env;
use crate::episode;
use crate::sac::SacPid;
use crate::sac::nets::Mlp;
use crate::sac::training::checkpoint::BestEval;
use crate::sim::dynamics::compared_robot;
use anyhow::Result;

impl Trainer {
    /// Deterministic evaluation of `policy`: `episodes` jittered episodes from the start of
    /// every training path, forward (no learning): success rate and mean |x4|. The robot is
    /// the configured one, or with `train.eval_robot = "randomized"` one drawn from
    /// `train.randomize` per episode, the same draws at every evaluation (stream 7, counted
    /// over paths and episodes), so that evaluations compare like with like. With
    /// `train.eval_rungs` every rung drives the same episodes, and each rung's success is
    /// kept beside the total.
    pub fn evaluate_policy(&self, policy: &Mlp, episodes: usize, seed: u64) -> Result<BestEval> {
        let mut cfg = self.cfg.clone();
        cfg.sim.start_jitter.enabled = true;
        let mut ctrl = SacPid::new("eval".into(), policy, &cfg.sac, &cfg.control);
        let mut rec = self.eval_recorder(&cfg)?;
        let rungs: Vec<Option<&EvalRung>> = if cfg.train.eval_rungs.is_empty() {
            vec![None]
        } else {
            cfg.train.eval_rungs.iter().map(Some).collect()
        };
        let (mut total, mut per_rung) = (Tally::default(), Vec::new());
        for rung in rungs {
            let mut tally = Tally::default();
            for (ti, t) in self.tracks.iter().enumerate() {
                let mut env = Env::new(&cfg, t.clone());
                if let Some(r) = rung {
                    // A rung's robot is the same in every episode: set once per path.
                    let (robot, b_x) = rung_robot(&cfg, r);
                    env.set_robot(&robot);
                    ctrl.set_cruise_speed(b_x);
                }
                for i in 0..episodes {
                    if let Some((robot, b_x)) = drawn_robot(&cfg, rung, (ti * episodes + i) as u64)
                    {
                        env.set_robot(&robot);
                        ctrl.set_cruise_speed(b_x);
                    }
                    let m = episode::run(
                        &mut env,
                        &mut ctrl,
                        seed.wrapping_add(1_000_003 * (i as u64 + 1)),
                        None,
                        rec.as_mut().map(|r| r as &mut dyn episode::Observer),
                    );
                    tally.add(m.success, m.x4_abs_mean, m.steps);
                }
            }
            per_rung.push(tally.success());
            total.merge(&tally);
        }
        if let Some(r) = rec {
            r.finish()?;
        }
        Ok(BestEval {
            episode: self.st.episode,
            success: total.success(),
            x4_abs_mean: total.x4_sum / total.steps.max(1) as f64,
            rungs: if cfg.train.eval_rungs.is_empty() {
                Vec::new()
            } else {
                per_rung
            },
        })
    }

    /// With `train.record_eval`: the recorder of this evaluation's episodes.
    fn eval_recorder(&self, cfg: &Config) -> Result<Option<crate::record::EpisodeRecorder>> {
        let (true, Some(run)) = (cfg.train.record_eval, self.ckpt_dir.parent()) else {
            return Ok(None);
        };
        let path = run
            .join("recordings")
            .join(format!("eval_{:06}.mcap", self.st.episode));
        let mut meta = crate::record::metadata(cfg, "sac-pid", None);
        meta.insert("checkpoint_episode".into(), self.st.episode.to_string());
        Ok(Some(crate::record::EpisodeRecorder::create(
            &path, meta, "sac-pid",
        )?))
    }

    /// `train.keep_best`: evaluate the current policy and keep it if it beats the best so far.
    /// Returns the evaluation.
    pub(super) fn evaluate_and_select(&mut self) -> Result<BestEval> {
        let seed = self.cfg.seed ^ self.st.episode;
        let e = self.evaluate_policy(&self.agent.policy, self.cfg.train.eval_episodes, seed)?;
        if self.cfg.train.keep_best && self.st.best.as_ref().is_none_or(|b| e.beats(b)) {
            self.st.best = Some(e.clone());
            self.best_policy = Some(self.agent.policy.inference_copy());
        }
        Ok(e)
    }
}

/// A rung's robot and cruise speed (m/s): its changes to the configured robot.
fn rung_robot(cfg: &Config, r: &EvalRung) -> (RobotConfig, f64) {
    let mut robot = cfg.robot.clone();
    robot.command_delay = r.command_delay.unwrap_or(robot.command_delay);
    (robot, r.b_x.unwrap_or(cfg.control.b_x))
}

/// With `train.eval_robot = "randomized"` and no rung: evaluation episode `n`'s robot and
/// cruise speed (m/s), drawn from `train.randomize`; None otherwise (the configured robot, or
/// the rung's, set once per path).
fn drawn_robot(cfg: &Config, rung: Option<&EvalRung>, n: u64) -> Option<(RobotConfig, f64)> {
    (rung.is_none() && cfg.train.eval_robot == EvalRobot::Randomized).then(|| {
        let (robot, b_x) = compared_robot(&cfg.train.randomize, &cfg.robot, cfg.seed, n);
        (robot, b_x.unwrap_or(cfg.control.b_x))
    })
}

/// Successes and |x4| of a set of evaluation episodes.
#[derive(Default)]
struct Tally {
    ok: usize,
    n: usize,
    x4_sum: f64,
    steps: usize,
}

impl Tally {
    fn add(&mut self, success: bool, x4_abs_mean: f64, steps: usize) {
        self.ok += success as usize;
        self.n += 1;
        self.x4_sum += x4_abs_mean * steps as f64;
        self.steps += steps;
    }

    fn merge(&mut self, o: &Tally) {
        self.ok += o.ok;
        self.n += o.n;
        self.x4_sum += o.x4_sum;
        self.steps += o.steps;
    }

    fn success(&self) -> f64 {
        self.ok as f64 / self.n.max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An evaluation whose rungs are the weakest and `success` (or none).
    fn eval(success: f64, worst_rung: Option<f64>, x4_abs_mean: f64) -> BestEval {
        BestEval {
            episode: 0,
            success,
            x4_abs_mean,
            rungs: worst_rung.map_or(Vec::new(), |w| vec![success, w]),
        }
    }

    #[test]
    fn the_weakest_rung_ranks_first_then_the_total_then_x4() {
        // A policy that is better overall but weaker on its worst rung loses.
        assert!(eval(0.9, Some(0.85), 0.1).beats(&eval(0.95, Some(0.8), 0.05)));
        assert!(!eval(0.95, Some(0.8), 0.05).beats(&eval(0.9, Some(0.85), 0.1)));
        // At the same weakest rung, the total; then the lower mean |x4|.
        assert!(eval(0.95, Some(0.85), 0.1).beats(&eval(0.9, Some(0.85), 0.05)));
        assert!(eval(0.9, Some(0.85), 0.04).beats(&eval(0.9, Some(0.85), 0.05)));
        // Without rungs the total decides, as before rungs existed.
        assert!(eval(0.95, None, 0.1).beats(&eval(0.9, None, 0.05)));
        assert!(!eval(0.9, None, 0.05).beats(&eval(0.9, None, 0.05)));
    }

    #[test]
    fn a_rung_changes_only_what_it_sets() {
        let mut cfg = Config::default();
        cfg.robot.command_delay = 1;
        cfg.control.b_x = 0.35;
        assert!(
            drawn_robot(&cfg, None, 0).is_none(),
            "nominal: the robot as configured"
        );
        let delay = EvalRung {
            command_delay: Some(3),
            b_x: None,
        };
        assert!(
            drawn_robot(&cfg, Some(&delay), 0).is_none(),
            "a rung draws nothing"
        );
        let (r, b) = rung_robot(&cfg, &delay);
        assert_eq!((r.command_delay, b), (3, 0.35));
        assert_eq!(
            RobotConfig {
                command_delay: 1,
                ..r
            },
            cfg.robot
        );
        let fast = EvalRung {
            command_delay: None,
            b_x: Some(0.65),
        };
        let (r, b) = rung_robot(&cfg, &fast);
        assert_eq!((r, b), (cfg.robot.clone(), 0.65));
    }
}
