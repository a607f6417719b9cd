//! Policy inference: the tanh-Gaussian policy's shape ([`policy_net`]), its mean and clamped
//! log std for one observation ([`policy_out`]), and the squash to an action ([`squash`]).
//! Deployment needs only this; training adds the batched, differentiable sample.

use super::action::ACT;
use super::backend;
use super::nets::{Mlp, MlpConfig};
use crate::config::SacConfig;
use burn::tensor::{Device, Tensor, TensorData};

/// Bounds of the policy's log std (SAC's usual clamp).
pub const LOG_STD_MIN: f64 = -20.0;
pub const LOG_STD_MAX: f64 = 2.0;

/// Shape of the policy net of `cfg`: observation in, (mean, log std) of the ACT actions out.
pub fn policy_net(cfg: &SacConfig) -> MlpConfig {
    MlpConfig {
        input: cfg.obs_dim(),
        hidden: cfg.hidden_units,
        layers: cfg.hidden_layers,
        output: 2 * ACT,
    }
}

/// Upload a row-major host buffer as a [rows, cols] tensor.
pub fn tensor2(data: &[f32], rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(data.to_vec(), [rows, cols]), device)
}

/// Mean and clamped log std (pre-squash) of a policy net without autodiff (`policy.valid()`)
/// for one observation.
///
/// # Shapes
/// - obs: `[obs_dim]` (13, or 26 with `sac.obs_history`); the net maps `[1, obs_dim]` to
///   `[1, 2 * ACT]`
pub fn policy_out(policy: &Mlp, obs: &[f32]) -> ([f64; ACT], [f64; ACT]) {
    let x = tensor2(obs, 1, obs.len(), &backend::device().inner());
    let out = policy
        .forward(x)
        .into_data()
        .try_to_vec::<f32>()
        .expect("f32 output");
    (
        std::array::from_fn(|i| out[i] as f64),
        std::array::from_fn(|i| (out[ACT + i] as f64).clamp(LOG_STD_MIN, LOG_STD_MAX)),
    )
}

/// tanh(mean + exp(log_std) * eps): a squashed action for given standard-normal noise.
pub fn squash(mean: &[f64; ACT], log_std: &[f64; ACT], eps: &[f64; ACT]) -> [f32; ACT] {
    std::array::from_fn(|i| (mean[i] + log_std[i].exp() * eps[i]).tanh() as f32)
}

/// The deterministic action (the squashed mean) for one observation.
pub fn mean_action(policy: &Mlp, obs: &[f32]) -> [f32; ACT] {
    let (mean, log_std) = policy_out(policy, obs);
    squash(&mean, &log_std, &[0.0; ACT])
}
