//! Saving: model folders (`models/<name>/`: policy weights, the resolved config, a summary;
//! [`crate::sac::model`] reads them) and training checkpoints (every network and optimiser, the replay buffer,
//! counters). Folders are written under a temporary name and renamed into place, so a crash or
//! Ctrl-C mid-write leaves the previous version intact. Bad files give errors naming the file.

use super::adam::Adam;
use super::agent::Agent;
use super::replay::Replay;
use crate::config::{Config, SacAlgo};
use crate::error::InputError;
use crate::sac::model::{load_net, load_policy_file};
use crate::sac::nets::Mlp;
use anyhow::{Context, Result};
use burn::module::Module;
use std::path::Path;

/// Counters and bookkeeping that a resumed run continues from.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct TrainState {
    /// Episodes finished.
    pub episode: u64,
    /// Environment steps taken.
    pub env_steps: u64,
    /// Gradient updates done.
    pub updates: u64,
    pub log_alpha: f64,
    pub alpha_adam: (f64, f64, u64),
    /// Wall time spent training so far, s.
    pub wall_s: f64,
    /// `train.keep_best`: the best periodic evaluation so far (its policy is
    /// `best_policy.bpk` in the checkpoint).
    #[serde(default)]
    pub best: Option<BestEval>,
    /// (episodes, failures) per training lane (path and direction) so far, for
    /// `train.path_sampling = "failures"`.
    #[serde(default)]
    pub lane_stats: Vec<(u64, u64)>,
}

/// A periodic evaluation that `train.keep_best` may ship.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct BestEval {
    /// Episodes trained when it was evaluated (0 = the untrained policy).
    pub episode: u64,
    /// Success rate over the evaluation episodes, 0..1.
    pub success: f64,
    /// Mean |x4| over the evaluation episodes.
    pub x4_abs_mean: f64,
    /// With `train.eval_rungs`: each rung's success rate, 0..1, in their order (empty
    /// otherwise).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rungs: Vec<f64>,
}

impl BestEval {
    /// With `train.eval_rungs`: the lowest success rate of a rung, 0..1.
    pub fn worst_rung(&self) -> Option<f64> {
        self.rungs.iter().copied().reduce(f64::min)
    }

    /// The weakest rung's success wins first (with `train.eval_rungs`), then the success
    /// over all episodes, then the lower mean |x4|.
    pub fn beats(&self, other: &BestEval) -> bool {
        let key = |e: &BestEval| (e.worst_rung().unwrap_or(e.success), e.success);
        let (a, b) = (key(self), key(other));
        a > b || (a == b && self.x4_abs_mean < other.x4_abs_mean)
    }
}

/// Write a folder atomically: `fill` writes into a temp sibling, which then replaces `dir`.
pub fn write_dir_atomic(dir: &Path, fill: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
    let tmp = parent.join(format!(".{name}.tmp{}", std::process::id()));
    let old = parent.join(format!(".{name}.old{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp)?;
    fill(&tmp).inspect_err(|_| {
        let _ = std::fs::remove_dir_all(&tmp);
    })?;
    if dir.exists() {
        std::fs::rename(dir, &old).with_context(|| format!("replacing {}", dir.display()))?;
    }
    std::fs::rename(&tmp, dir).with_context(|| format!("writing {}", dir.display()))?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

fn save_net(m: &Mlp, path: &Path) -> Result<()> {
    m.clone()
        .save_file(path)
        .map_err(|e| anyhow::anyhow!("saving {}: {e}", path.display()))
}

/// Save a deployable model: policy weights, the resolved config and a summary.
pub fn save_model(
    dir: &Path,
    agent: &Agent,
    cfg: &Config,
    summary: &serde_json::Value,
) -> Result<()> {
    write_dir_atomic(dir, |tmp| {
        save_net(&agent.policy, &tmp.join("policy.bpk"))?;
        std::fs::write(tmp.join("config.toml"), cfg.to_toml())?;
        std::fs::write(
            tmp.join("summary.json"),
            serde_json::to_string_pretty(summary)?,
        )?;
        Ok(())
    })
}

/// Save a full training checkpoint into `dir` (atomically).
pub fn save_checkpoint(
    dir: &Path,
    agent: &Agent,
    replay: Option<&Replay>,
    best_policy: Option<&Mlp>,
    state: &TrainState,
    cfg: &Config,
) -> Result<()> {
    write_dir_atomic(dir, |tmp| {
        save_net(&agent.policy, &tmp.join("policy.bpk"))?;
        if let Some(b) = best_policy {
            save_net(b, &tmp.join("best_policy.bpk"))?;
        }
        save_net(&agent.q1, &tmp.join("q1.bpk"))?;
        save_net(&agent.q2, &tmp.join("q2.bpk"))?;
        let opt = |o: &Adam, name: &str| {
            o.save(&tmp.join(name))
                .with_context(|| format!("saving optimiser {name}"))
        };
        opt(&agent.opt_policy, "adam_policy.bin")?;
        opt(&agent.opt_q1, "adam_q1.bin")?;
        opt(&agent.opt_q2, "adam_q2.bin")?;
        if let (Some(v), Some(t), Some(o)) = (&agent.v, &agent.v_target, &agent.opt_v) {
            save_net(v, &tmp.join("v.bpk"))?;
            save_net(t, &tmp.join("v_target.bpk"))?;
            opt(o, "adam_v.bin")?;
        }
        if let (Some(t1), Some(t2)) = (&agent.q1_target, &agent.q2_target) {
            save_net(t1, &tmp.join("q1_target.bpk"))?;
            save_net(t2, &tmp.join("q2_target.bpk"))?;
        }
        if let Some(r) = replay {
            let mut f = std::io::BufWriter::new(std::fs::File::create(tmp.join("replay.bin"))?);
            r.write_to(&mut f)?;
            use std::io::Write;
            f.flush()?;
        }
        std::fs::write(tmp.join("config.toml"), cfg.to_toml())?;
        std::fs::write(tmp.join("state.json"), serde_json::to_string_pretty(state)?)?;
        Ok(())
    })
}

/// The best policy of a checkpoint with `state.best` (`train.keep_best`), shaped by `cfg`.
pub fn load_best_policy(dir: &Path, cfg: &Config) -> Result<Mlp> {
    load_policy_file(&dir.join("best_policy.bpk"), cfg)
}

/// Load a checkpoint written by [`save_checkpoint`] into a fresh agent built from `cfg`.
pub fn load_checkpoint(dir: &Path, cfg: &Config) -> Result<(Agent, Option<Replay>, TrainState)> {
    let state_path = dir.join("state.json");
    let text = std::fs::read_to_string(&state_path).map_err(|e| {
        InputError(format!(
            "cannot read checkpoint {}: {e}",
            state_path.display()
        ))
    })?;
    let state: TrainState = serde_json::from_str(&text)
        .map_err(|e| InputError(format!("corrupt checkpoint {}: {e}", state_path.display())))?;
    let mut a = Agent::new(&cfg.sac, cfg.seed);
    a.policy = load_net(a.policy, &dir.join("policy.bpk"))?;
    a.q1 = load_net(a.q1, &dir.join("q1.bpk"))?;
    a.q2 = load_net(a.q2, &dir.join("q2.bpk"))?;
    if !dir.join("adam_policy.bin").is_file() && dir.join("opt_policy.bpk").is_file() {
        return Err(InputError(format!(
            "checkpoint {} was written by an older sacpid (burn optimiser records): its optimiser \
             state cannot be read, so it cannot resume exactly; start a new run",
            dir.display()
        ))
        .into());
    }
    let opt = |name: &str| Adam::load(&dir.join(name));
    a.opt_policy = opt("adam_policy.bin")?;
    a.opt_q1 = opt("adam_q1.bin")?;
    a.opt_q2 = opt("adam_q2.bin")?;
    match cfg.sac.algo {
        SacAlgo::SacV1 => {
            a.v = Some(load_net(a.v.take().expect("v1"), &dir.join("v.bpk"))?);
            a.v_target = Some(load_net(
                a.v_target.take().expect("v1"),
                &dir.join("v_target.bpk"),
            )?);
            a.opt_v = Some(opt("adam_v.bin")?);
        }
        SacAlgo::SacV2 => {
            a.q1_target = Some(load_net(
                a.q1_target.take().expect("v2"),
                &dir.join("q1_target.bpk"),
            )?);
            a.q2_target = Some(load_net(
                a.q2_target.take().expect("v2"),
                &dir.join("q2_target.bpk"),
            )?);
        }
    }
    a.updates = state.updates;
    a.log_alpha = state.log_alpha;
    a.set_alpha_adam(state.alpha_adam);
    let rp = dir.join("replay.bin");
    let replay = if rp.is_file() {
        let mut f = std::io::BufReader::new(std::fs::File::open(&rp)?);
        Some(
            Replay::read_from(&mut f, cfg.sac.buffer_size, cfg.sac.obs_dim())
                .map_err(|e| InputError(format!("corrupt replay buffer {}: {e}", rp.display())))?,
        )
    } else {
        None
    };
    Ok((a, replay, state))
}
