//! SAC-PID: the upper controller of the paper. A soft actor-critic agent on burn ([`agent`],
//! [`nets`]) picks the six PID gains from the 13-dim state; [`replay`] stores transitions;
//! [`checkpoint`] saves models and resumable checkpoints; [`controller`] wraps a trained
//! policy as a [`crate::control::Controller`]. Training itself is `commands/train.rs`.

pub mod agent;
pub mod backend;
pub mod checkpoint;
pub mod controller;
pub mod nets;
pub mod replay;

use anyhow::Result;

/// Load a model (name under models/ or a folder) as a deterministic SAC-PID controller; the
/// lower PID uses the model's own saved control config.
pub fn load_controller(name_or_dir: &str) -> Result<(controller::SacPid, String)> {
    let (agent, model_cfg, dir) = checkpoint::load_model(name_or_dir)?;
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| name_or_dir.to_string());
    Ok((
        controller::SacPid::new(
            name.clone(),
            &agent.policy,
            &model_cfg.sac.gain_ranges,
            &model_cfg.control,
        ),
        name,
    ))
}

#[cfg(test)]
mod tests;
