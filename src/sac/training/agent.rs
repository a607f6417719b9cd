//! The SAC agent (paper section 3.1, Algorithm 1, Appendix A) as small named update steps.
//!
//! sac-v1 (the paper): value net V with an EMA target, twin soft Q (their minimum feeds the
//! value target and the policy loss), tanh-squashed Gaussian policy, fixed alpha.
//! sac-v2: no V, target twin Q, learned temperature on log alpha (target entropy -|A|).
//! Each step returns its loss; [`Agent::update`] runs value, critics, actor, target in the
//! paper's order, with all losses of one update computed on the same parameters (the critic
//! and actor steps do not see each other's change within the update).
//!
//! All randomness (exploration and reparameterisation noise) is drawn on the host from RNGs
//! seeded by (seed, counter), so a resumed run redraws exactly what an uninterrupted one would.

use super::adam::Adam;
use super::replay::Batch;
use super::sides::{ActorSide, CriticSide, Hyper, join};
use crate::config::{SacAlgo, SacConfig};
use crate::sac::action::ACT;
use crate::sac::backend;
use crate::sac::nets::{Mlp, init_lock};
use crate::sac::policy::{policy_net, policy_out, squash, tensor2};
use crate::seed::rng_for;
use burn::module::Module;
use burn::tensor::{Device, Tensor};
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

/// Hidden width from which [`Agent::update`] runs its steps as parallel tasks. Measured on the
/// 2-core Xeon (`sacpid bench train`, interleaved against `RAYON_NUM_THREADS=1`): 2x512 at
/// batch 512 26-31 ms parallel against 46 ms one after the other; 2x64 at batch 128 1.06-1.11
/// ms against 0.95 ms (the tasks are too small to pay for the hand-off between threads).
pub const PARALLEL_MIN_HIDDEN: usize = 256;

/// Losses and statistics of one gradient update.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Losses {
    pub value: f64,
    pub critic: f64,
    pub actor: f64,
    pub alpha: f64,
    /// Mean log pi of the sampled actions.
    pub log_prob: f64,
}

/// Every network and optimiser of the agent. Cloning is cheap (tensors are shared until
/// written), which the trainer uses to roll back a partial episode on Ctrl-C.
#[derive(Clone)]
pub struct Agent {
    pub cfg: SacConfig,
    pub device: Device,
    pub policy: Mlp,
    pub q1: Mlp,
    pub q2: Mlp,
    /// sac-v1: V and its EMA target; sac-v2: unused (None).
    pub v: Option<Mlp>,
    pub v_target: Option<Mlp>,
    /// sac-v2: target twin Q.
    pub q1_target: Option<Mlp>,
    pub q2_target: Option<Mlp>,
    /// log alpha (learned in sac-v2, fixed in sac-v1).
    pub log_alpha: f64,
    alpha_adam: (f64, f64, u64),
    pub opt_policy: Adam,
    pub opt_q1: Adam,
    pub opt_q2: Adam,
    pub opt_v: Option<Adam>,
    /// Gradient updates done so far.
    pub updates: u64,
    seed: u64,
}

/// A fresh optimiser: [`Adam`] (burn's Adam arithmetic, fused; PyTorch's epsilon, so it
/// matches the reference implementations).
fn adam() -> Adam {
    Adam::default()
}

/// A host minibatch as tensors: s and a on the autodiff device (the losses differentiate
/// through them), r, s' and 1 - done on the plain device (they only feed targets).
pub struct BatchTensors {
    pub obs: Tensor<2>,
    pub act: Tensor<2>,
    pub rew: Tensor<2>,
    pub next: Tensor<2>,
    pub not_done: Tensor<2>,
}

impl BatchTensors {
    /// # Shapes
    /// - obs, next: `[len, obs]` (obs = 13, or 26 with `sac.obs_history`); act: `[len, ACT]`;
    ///   rew, not_done: `[len, 1]`
    pub fn upload(b: &Batch, dev: &Device) -> Self {
        let n = b.len;
        let obs = b.obs.len() / n.max(1);
        let plain = dev.clone().inner();
        Self {
            obs: tensor2(&b.obs, n, obs, dev),
            act: tensor2(&b.act, n, ACT, dev),
            rew: tensor2(&b.rew, n, 1, &plain),
            next: tensor2(&b.next, n, obs, &plain),
            not_done: tensor2(
                &b.done.iter().map(|d| 1.0 - d).collect::<Vec<_>>(),
                n,
                1,
                &plain,
            ),
        }
    }
}

fn normal(n: usize, rng: &mut StdRng) -> Vec<f32> {
    (0..n).map(|_| StandardNormal.sample(rng)).collect()
}

impl Agent {
    pub fn new(cfg: &SacConfig, seed: u64) -> Self {
        let device = backend::device();
        let obs = cfg.obs_dim();
        let init = init_lock();
        device.seed(seed);
        let net = |input, output| crate::sac::nets::MlpConfig {
            input,
            hidden: cfg.hidden_units,
            layers: cfg.hidden_layers,
            output,
        };
        // Output layer at 1 % scale: an untrained policy outputs about a = 0 (the gain anchor)
        // with log std = log_std_init, instead of random gains anywhere in a wide box.
        let bias: Vec<f32> = (0..2 * ACT)
            .map(|i| {
                if i < ACT {
                    0.0
                } else {
                    cfg.log_std_init as f32
                }
            })
            .collect();
        let policy = policy_net(cfg).init(&device).with_output_init(0.01, &bias);
        let q1 = net(obs + ACT, 1).init(&device);
        let q2 = net(obs + ACT, 1).init(&device);
        let (v, v_target, q1_target, q2_target, opt_v) = match cfg.algo {
            // Target nets live off the autodiff graph (`valid()`): they are only read and
            // Polyak-averaged, and ops on tracked tensors that never see a backward would pile
            // up as orphaned graph entries.
            SacAlgo::SacV1 => {
                let v = net(obs, 1).init(&device);
                let t = v.valid();
                (Some(v), Some(t), None, None, Some(adam()))
            }
            SacAlgo::SacV2 => (None, None, Some(q1.valid()), Some(q2.valid()), None),
        };
        // First accesses in the order the sequential update made them (policy hidden layers,
        // then Q1, Q2; sac-v2's targets already touched Q), so seeded runs keep their numbers,
        // and no lazy initialisation is left to race inside the parallel update.
        policy.touch_params();
        q1.touch_params();
        q2.touch_params();
        drop(init);
        Self {
            cfg: cfg.clone(),
            device,
            policy,
            q1,
            q2,
            v,
            v_target,
            q1_target,
            q2_target,
            log_alpha: cfg.alpha.ln(),
            alpha_adam: (0.0, 0.0, 0),
            opt_policy: adam(),
            opt_q1: adam(),
            opt_q2: adam(),
            opt_v,
            updates: 0,
            seed,
        }
    }

    /// The same agent with its networks on `dev` (a [`backend::training_device`]). The
    /// weights are always made on the CPU backend from the seed, so a seed gives the same
    /// initial weights on every device; only the updates' float order differs there.
    pub fn to_device(mut self, dev: &Device) -> Self {
        if *dev == self.device {
            return self;
        }
        let plain = dev.clone().inner();
        // fork: a fresh leaf on `dev` that keeps requiring gradients.
        let train = |m: Mlp| m.fork(dev);
        let target = |m: Mlp| m.to_device(&plain);
        self.policy = train(self.policy);
        self.q1 = train(self.q1);
        self.q2 = train(self.q2);
        self.v = self.v.map(train);
        self.v_target = self.v_target.map(target);
        self.q1_target = self.q1_target.map(target);
        self.q2_target = self.q2_target.map(target);
        self.device = dev.clone();
        self
    }

    pub fn alpha(&self) -> f64 {
        self.log_alpha.exp()
    }

    /// The temperature optimiser's (m, v, t) (sac-v2), for checkpoints.
    pub fn alpha_adam(&self) -> (f64, f64, u64) {
        self.alpha_adam
    }
    pub fn set_alpha_adam(&mut self, s: (f64, f64, u64)) {
        self.alpha_adam = s;
    }

    /// Action for one state from the current policy: the mean (deterministic) or a sample,
    /// squashed to (-1, 1)^6 (tests and benches; the trainer acts through
    /// [`crate::sac::SacPid::step_with`]).
    pub fn act(&self, obs: &[f32], deterministic: bool, rng: &mut StdRng) -> [f32; ACT] {
        let (mean, log_std) = policy_out(&self.policy.inference_copy(), obs);
        let eps: [f64; ACT] = if deterministic {
            [0.0; ACT]
        } else {
            std::array::from_fn(|_| StandardNormal.sample(rng))
        };
        squash(&mean, &log_std, &eps)
    }

    /// Step 4: Polyak averaging of the target net(s) by tau.
    pub fn soft_update(&mut self) {
        let tau = self.cfg.tau;
        if let (Some(t), Some(v)) = (self.v_target.take(), &self.v) {
            self.v_target = Some(t.soft_update(v, tau));
        }
        if let Some(t) = self.q1_target.take() {
            self.q1_target = Some(t.soft_update(&self.q1, tau));
        }
        if let Some(t) = self.q2_target.take() {
            self.q2_target = Some(t.soft_update(&self.q2, tau));
        }
    }

    /// sac-v2 temperature: one host-side Adam step on log alpha for the entropy target -|A|.
    fn update_alpha(&mut self, mean_logp: f64) -> f64 {
        let target_entropy = -(ACT as f64);
        // d/d(log alpha) of -log_alpha * (logp + target) is -(logp + target).
        let g = -(mean_logp + target_entropy);
        let (m, v, t) = &mut self.alpha_adam;
        *t += 1;
        *m = 0.9 * *m + 0.1 * g;
        *v = 0.999 * *v + 0.001 * g * g;
        let mh = *m / (1.0 - 0.9f64.powi(*t as i32));
        let vh = *v / (1.0 - 0.999f64.powi(*t as i32));
        self.log_alpha -= self.cfg.lr * mh / (vh.sqrt() + 1e-8);
        -self.log_alpha * (mean_logp + target_entropy)
    }

    /// One full gradient update from a host minibatch.
    ///
    /// Only the losses that are back-propagated are built on the autodiff device; every
    /// target and statistic is computed on plain tensors (`inner`), so no graph node is left
    /// without a backward.
    ///
    /// The steps read the same (pre-update) parameters and touch disjoint networks, so (from
    /// [`PARALLEL_MIN_HIDDEN`] units) they run as parallel tasks on the current rayon pool:
    /// one side samples the policy and then steps the actor and V (the two Q copies of the
    /// actor loss run as two more tasks), the other computes the critic target and steps Q1
    /// and Q2.
    /// Each network's ops and their order are those of a sequential update, and burn's
    /// autodiff keeps one graph (with its own lock) per network, so the result is
    /// bit-identical to running the steps one after the other; only the wall time changes.
    pub fn update(&mut self, b: &Batch) -> Losses {
        let n = b.len;
        let dev = self.device.clone();
        let plain = dev.clone().inner();
        let BatchTensors {
            obs,
            act,
            rew,
            next,
            not_done,
        } = BatchTensors::upload(b, &dev);
        let mut rng = rng_for(self.seed, 1, self.updates);
        let eps = tensor2(&normal(n * ACT, &mut rng), n, ACT, &dev);
        // sac-v2 draws its next-state noise right after (same stream, same order as before).
        let eps2 = (self.cfg.algo == SacAlgo::SacV2)
            .then(|| tensor2(&normal(n * ACT, &mut rng), n, ACT, &plain));
        let hp = Hyper {
            alpha: self.alpha(),
            par: self.cfg.hidden_units >= PARALLEL_MIN_HIDDEN,
            gamma: self.cfg.gamma,
            lr: self.cfg.lr,
            anchor_weight: self.cfg.anchor_weight,
        };
        // Constant copies: the actor loss differentiates through Q into the action but needs no
        // Q weight gradients (two wasted weight-gradient GEMMs per layer otherwise).
        let (fq1, fq2) = (self.q1.constant_copy(), self.q2.constant_copy());
        let policy_plain = eps2.is_some().then(|| self.policy.valid());
        let Agent {
            policy,
            q1,
            q2,
            v,
            v_target,
            q1_target,
            q2_target,
            opt_policy,
            opt_q1,
            opt_q2,
            opt_v,
            ..
        } = self;
        let actor = ActorSide {
            policy,
            opt_policy,
            v,
            opt_v: opt_v.as_mut(),
            fq: (&fq1, &fq2),
        };
        let critic = CriticSide {
            q1,
            q2,
            opt_q1,
            opt_q2,
            v_target: v_target.as_ref(),
            q_targets: q1_target.as_ref().zip(q2_target.as_ref()),
            policy_plain,
        };
        let soft_next_in = (next, eps2);
        let ((mean_logp, actor, value), critic) = join(
            hp.par,
            || actor.step(&obs, eps, &hp),
            || critic.step(&obs, act, rew, not_done, soft_next_in, &hp),
        );
        let losses = Losses {
            value,
            critic,
            actor,
            alpha: hp.alpha,
            log_prob: mean_logp,
        };
        if self.cfg.algo == SacAlgo::SacV2 {
            self.update_alpha(mean_logp);
        }
        self.updates += 1;
        if self.updates % self.cfg.target_interval.max(1) as u64 == 0 {
            self.soft_update();
        }
        losses
    }
}
