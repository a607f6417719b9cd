//! The learning sections of the config: SAC hyper-parameters (paper Appendix A), the action
//! map into the gain box, exploration, and the training loop (paths, randomisation).

use super::sections::GainRange;
use serde::{Deserialize, Serialize};

/// Which SAC variant trains the gains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SacAlgo {
    /// The paper's SAC (Haarnoja 2018a): value net V with EMA target, twin Q, fixed alpha.
    SacV1,
    /// SAC v2: no V net, target twin Q, learned temperature.
    SacV2,
}

/// Where the SAC update runs (`train --device`, `[sac] device`). Inference (the control
/// step in eval, replay and drive) always runs on the CPU: one 13-input forward per 0.1 s is
/// faster there than a GPU round trip.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SacDevice {
    /// burn's CPU backend (flex; ndarray with `--features ndarray`).
    #[default]
    Cpu,
    /// burn's wgpu backend (Vulkan, Metal, DX12): a build with `--features wgpu`.
    Wgpu,
    /// burn's CUDA backend: a build with `--features cuda`.
    Cuda,
}

impl SacDevice {
    /// The lower-case name used in configs, on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            SacDevice::Cpu => "cpu",
            SacDevice::Wgpu => "wgpu",
            SacDevice::Cuda => "cuda",
        }
    }

    /// Parse a command-line or config name.
    pub fn parse(s: &str) -> Option<Self> {
        [SacDevice::Cpu, SacDevice::Wgpu, SacDevice::Cuda]
            .into_iter()
            .find(|d| d.name() == s)
    }

    /// Whether this build has the cargo feature the device needs.
    pub fn built_in(self) -> bool {
        match self {
            SacDevice::Cpu => true,
            SacDevice::Wgpu => cfg!(feature = "wgpu"),
            SacDevice::Cuda => cfg!(feature = "cuda"),
        }
    }
}

/// SAC hyper-parameters (paper Appendix A).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SacConfig {
    pub algo: SacAlgo,
    /// Temperature alpha (Appendix A: 0.05); the initial value for sac-v2.
    pub alpha: f64,
    /// Learning rate of V, Q and pi (Appendix A: 3e-4).
    pub lr: f64,
    /// Discount gamma (Appendix A: 0.99).
    pub gamma: f64,
    /// Replay buffer capacity, transitions (Appendix A: 2e6).
    pub buffer_size: usize,
    /// Hidden layers of every network (Appendix A: 2).
    pub hidden_layers: usize,
    /// Units per hidden layer (Appendix A: 512).
    pub hidden_units: usize,
    /// Minibatch size b (Appendix A: 512).
    pub batch_size: usize,
    /// Target smoothing coefficient chi (Appendix A: 0.005).
    pub tau: f64,
    /// Target update interval, gradient steps (Appendix A: 1).
    pub target_interval: usize,
    /// Gradient steps per environment step (Appendix A: 1).
    pub gradient_steps: usize,
    /// Environment steps with uniformly random gains before learning starts.
    pub warmup_steps: usize,
    /// Gain box [kmp, kmi, kmd, kcp, kci, kcd]: the gains SAC-PID chooses from (and the box
    /// `sacpid tune` searches), each from 0. It was set at twice a first tuning run on the
    /// training suite (3.42, 0.15, 0.72, 1.26, 0.03, 0.39) or more; the shipped tuned config
    /// (configs/tuned/suite-train.toml: 4.14, 0.19, 1.49, 1.23, 0.023, 0.66) lies inside it,
    /// though k_md and k_cd at less than twice (1.35x, 1.5x), and so does the ten-path tune
    /// (configs/tuned/suite-train-v3.toml: 2.47, 0.27, 0.31, 1.72, 0.052, 0.48), k_cp at
    /// 1.74x. Much of the box is unstable:
    /// k_mi above ~0.45 or k_mp above ~5 leaves path4 with the other gains at their defaults.
    pub gain_ranges: [GainRange; 6],
    /// How the squashed action a in [-1, 1] maps into the box: `anchored` (a = 0 is
    /// `gain_anchor`, a = -1 the box's lower and a = +1 its upper bound, linear on each side,
    /// so an untrained policy starts at a sane controller and can still reach the whole box)
    /// or `linear` (a = 0 is the box centre).
    pub action_map: ActionMap,
    /// The gains at a = 0 for `action_map = "anchored"` (inside the box, bounds included: an
    /// anchor on a bound makes that side of the map flat): a generic default inside the box,
    /// not a per-path tune (the defaults are `sacpid tune --path suite/train` rounded; the
    /// held-out paths take no part).
    pub gain_anchor: [f64; 6],
    /// Exploration noise while training: `smooth` (the policy's Gaussian noise, correlated
    /// over time as an AR(1) process with `noise_correlation` per control period, so the
    /// gains wander instead of jumping every 0.1 s; SAC is off-policy, so the critic learns
    /// from whatever was tried) or `white` (an independent sample every step, as in the paper).
    pub exploration: Exploration,
    /// AR(1) correlation of `smooth` exploration noise per control period (0.9 at 10 Hz: about
    /// 1 s correlation time).
    pub noise_correlation: f64,
    /// Weight of the anchor penalty on the actor loss, `anchor_weight * mean |a|^2` over the
    /// six squashed actions (a = 0 is the anchor with `action_map = "anchored"`): the policy
    /// leaves the generic gains only where the critic shows a clear gain in return (a
    /// prior-anchored policy, as in residual RL and TD3+BC). 0 turns it off (the paper's loss).
    pub anchor_weight: f64,
    /// Initial log standard deviation of the policy (pre-squash), set by the bias of its
    /// output layer, whose weights start at 1 % of their usual scale so that an untrained
    /// policy outputs about a = 0 (the anchor) with this spread.
    pub log_std_init: f64,
    /// The policy's and the critics' input: the 13-dim state s_t (false, the paper), or s_t
    /// followed by the previous frame's state s_{t-1} (true, 26 inputs; s_t again on an
    /// episode's first frame), so that jumps of e_c and x4 between frames (a fork bending
    /// the fitted centreline, an oscillating yaw rate) are visible to the policy.
    pub obs_history: bool,
    /// Where the gradient updates run: `cpu` (default), `wgpu` or `cuda` (a GPU backend
    /// built in with the cargo feature of the same name). Not in the paper (it trained on
    /// CUDA); the CPU backend gives the shipped models' numbers.
    pub device: SacDevice,
}

impl SacConfig {
    /// Inputs of the policy and V (Q adds the 6 actions).
    pub fn obs_dim(&self) -> usize {
        if self.obs_history { 26 } else { 13 }
    }
}

/// Squashed action -> gains (see [`SacConfig::action_map`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ActionMap {
    Linear,
    Anchored,
}

/// Exploration noise while training (see [`SacConfig::exploration`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Exploration {
    White,
    Smooth,
}

impl Default for SacConfig {
    fn default() -> Self {
        Self {
            algo: SacAlgo::SacV1,
            alpha: 0.05,
            lr: 3e-4,
            gamma: 0.99,
            buffer_size: 2_000_000,
            hidden_layers: 2,
            hidden_units: 512,
            batch_size: 512,
            tau: 0.005,
            target_interval: 1,
            gradient_steps: 1,
            warmup_steps: 2000,
            gain_ranges: [
                [0.0, 8.0],
                [0.0, 0.8],
                [0.0, 2.0],
                [0.0, 3.0],
                [0.0, 0.5],
                [0.0, 1.0],
            ],
            action_map: ActionMap::Anchored,
            gain_anchor: [3.4, 0.15, 0.7, 1.25, 0.03, 0.4],
            exploration: Exploration::Smooth,
            noise_correlation: 0.9,
            anchor_weight: 10.0,
            log_std_init: -1.5,
            obs_history: false,
            device: SacDevice::Cpu,
        }
    }
}

/// Training loop bookkeeping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Training episodes.
    pub episodes: usize,
    /// Deterministic evaluation every N episodes (0 = never).
    pub eval_every: usize,
    /// Episodes per periodic evaluation.
    pub eval_episodes: usize,
    /// Checkpoint every N episodes (0 = only at the end and on Ctrl-C).
    pub checkpoint_every: usize,
    /// Save the replay buffer with checkpoints.
    pub save_buffer: bool,
    /// Start each episode at a random point of the main loop (`auto`: on when training on
    /// more than one path; the goal is then one lap from there).
    pub random_start: Switch,
    /// Drive each episode in a random direction of the loop (`auto`: on with several paths).
    pub both_directions: Switch,
    /// Per-episode dynamics randomisation (off by default).
    pub randomize: DynamicsRandomize,
    /// Record the periodic evaluation episodes as MCAP files in the run folder
    /// (`recordings/eval_<episode>.mcap`; see `sacpid replay`).
    pub record_eval: bool,
    /// Model selection: ship the policy of the best periodic evaluation (on the training
    /// paths only: highest success, then lowest mean |x4|; the untrained policy, evaluated
    /// before episode 1, is a candidate) instead of the last one. Needs `eval_every` > 0.
    pub keep_best: bool,
    /// How each episode draws its path (and direction) with several: `uniform`, or
    /// `failures` (half the draws uniform, half in proportion to each one's failure rate in
    /// training so far, Laplace-smoothed: the rare places where episodes fail come up more
    /// often, and no path drops below half its uniform share).
    pub path_sampling: PathSampling,
    /// The robot of the periodic evaluations: `nominal` (the configured robot and
    /// `control.b_x`) or `randomized` (each evaluation episode draws its robot and cruise
    /// speed from `train.randomize`, the same draws at every evaluation): a model meant for
    /// robots that differ from the simulator is then chosen on those robots, not on one.
    pub eval_robot: EvalRobot,
    /// Model selection on a ladder of robots (empty: `eval_robot` alone). Each evaluation
    /// drives `eval_episodes` jittered episodes per training path on every rung, a rung being
    /// the configured robot with its command delay or cruise speed changed, and ranks a
    /// policy by its weakest rung's success, then by the success over all rungs, then by
    /// mean |x4|: a model for robots with more lag or speed than the simulator's is chosen
    /// where it is weakest. Needs `eval_robot = "nominal"`.
    pub eval_rungs: Vec<EvalRung>,
}

/// One rung of [`TrainConfig::eval_rungs`]: the configured robot with what is set changed.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvalRung {
    /// Command delay, control periods of `sim.control_period` (unset: `robot.command_delay`).
    pub command_delay: Option<u32>,
    /// Cruise speed b_x, m/s (paper eq. for v_x; unset: `control.b_x`).
    pub b_x: Option<f64>,
}

/// See [`TrainConfig::eval_robot`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EvalRobot {
    #[default]
    Nominal,
    Randomized,
}

/// See [`TrainConfig::path_sampling`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PathSampling {
    Uniform,
    Failures,
}

/// `auto`, `on` or `off`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Switch {
    Auto,
    On,
    Off,
}

impl Switch {
    /// On, off, or `auto_value` for `auto`.
    pub fn resolve(self, auto_value: bool) -> bool {
        match self {
            Switch::Auto => auto_value,
            Switch::On => true,
            Switch::Off => false,
        }
    }
}

/// Per-episode randomisation of the robot's dynamics while training (domain randomisation):
/// each episode draws its own command delay, lag time constants, skid-steer ICR factor and,
/// with `mecanum_prob`, the mecanum model instead of the configured one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DynamicsRandomize {
    pub enabled: bool,
    /// Command delay, control periods: uniform integer in [0, max].
    pub command_delay_max: u32,
    /// Multiplier of robot.lag_linear and robot.lag_angular: uniform in [min, max].
    pub lag_scale: [f64; 2],
    /// Skid-steer ICR factor: uniform in [min, max].
    pub icr_factor: [f64; 2],
    /// Probability of the mecanum model in an episode.
    pub mecanum_prob: f64,
    /// Cruise speed b_x, m/s (paper eq. for v_x): uniform in [min, max] per episode; unset:
    /// `control.b_x` throughout. A robot driven at another speed than it was trained at
    /// meets every bend with other lag.
    pub b_x: Option<[f64; 2]>,
}

impl Default for DynamicsRandomize {
    fn default() -> Self {
        Self {
            enabled: false,
            command_delay_max: 2,
            lag_scale: [0.5, 2.0],
            icr_factor: [1.2, 1.8],
            mecanum_prob: 0.0,
            b_x: None,
        }
    }
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            episodes: 500,
            eval_every: 25,
            eval_episodes: 5,
            checkpoint_every: 25,
            save_buffer: true,
            random_start: Switch::Auto,
            both_directions: Switch::Auto,
            randomize: DynamicsRandomize::default(),
            record_eval: false,
            keep_best: false,
            path_sampling: PathSampling::Uniform,
            eval_robot: EvalRobot::Nominal,
            eval_rungs: Vec::new(),
        }
    }
}
