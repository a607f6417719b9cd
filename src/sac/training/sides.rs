//! The two sides of one SAC update ([`super::agent::Agent::update`]), which read the same
//! parameters and touch disjoint networks, so they can run as parallel tasks: the actor side
//! (the policy sample at s, the actor step and sac-v1's V step) and the critic side (the soft
//! target, then the twin Q steps); and the squashed-Gaussian sample they use.

use super::adam::Adam;
use super::steps::{update_actor, update_critic, update_value};
use crate::sac::action::ACT;
use crate::sac::nets::Mlp;
use crate::sac::policy::{LOG_STD_MAX, LOG_STD_MIN};
use burn::tensor::Tensor;

/// `rayon::join` when `par`, else the two closures in order (the same results either way).
pub fn join<RA: Send, RB: Send>(
    par: bool,
    a: impl FnOnce() -> RA + Send,
    b: impl FnOnce() -> RB + Send,
) -> (RA, RB) {
    if par {
        rayon::join(a, b)
    } else {
        let ra = a();
        (ra, b())
    }
}

/// log(1 - tanh(u)^2), computed stably as 2 (log 2 - u - softplus(-2u)).
fn log1m_tanh2(u: Tensor<2>) -> Tensor<2> {
    let sp = burn::tensor::activation::softplus(u.clone().mul_scalar(-2.0), 1.0);
    u.neg()
        .sub(sp)
        .add_scalar(std::f64::consts::LN_2)
        .mul_scalar(2.0)
}

/// Sample a squashed action and its log-probability from policy outputs.
///
/// # Shapes
/// - `out`: `[batch, 2 * ACT]` (mean, log std); `eps`: `[batch, ACT]`
/// - returns `([batch, ACT] in (-1, 1), [batch, 1])`
pub fn squashed_sample(out: Tensor<2>, eps: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
    let b = out.dims()[0];
    let mean = out.clone().slice([0..b, 0..ACT]);
    let log_std = out
        .slice([0..b, ACT..2 * ACT])
        .clamp(LOG_STD_MIN, LOG_STD_MAX);
    let u = mean.add(log_std.clone().exp().mul(eps.clone()));
    // Gaussian log density of u: -eps^2/2 - log std - log(2 pi)/2, summed over dims.
    let gauss = eps
        .powi_scalar(2)
        .mul_scalar(-0.5)
        .sub(log_std)
        .sub_scalar(0.5 * (2.0 * std::f64::consts::PI).ln());
    let logp = gauss.sub(log1m_tanh2(u.clone())).sum_dim(1);
    (u.tanh(), logp)
}

/// The Q nets' input: state and action side by side.
pub(super) fn q_in(obs: Tensor<2>, act: Tensor<2>) -> Tensor<2> {
    Tensor::cat(vec![obs, act], 1)
}

/// The scalars one update uses.
pub(super) struct Hyper {
    pub(super) alpha: f64,
    /// Run the steps as parallel tasks ([`PARALLEL_MIN_HIDDEN`]).
    pub(super) par: bool,
    pub(super) gamma: f64,
    pub(super) lr: f64,
    pub(super) anchor_weight: f64,
}

/// The actor side of an update: samples the policy at s, steps the actor and (sac-v1) V.
pub(super) struct ActorSide<'a> {
    pub(super) policy: &'a mut Mlp,
    pub(super) opt_policy: &'a mut Adam,
    pub(super) v: &'a mut Option<Mlp>,
    pub(super) opt_v: Option<&'a mut Adam>,
    /// Constant copies of the twin Q (no weight gradients).
    pub(super) fq: (&'a Mlp, &'a Mlp),
}

impl ActorSide<'_> {
    /// Returns (mean log pi, actor loss, value loss).
    pub(super) fn step(self, obs: &Tensor<2>, eps: Tensor<2>, hp: &Hyper) -> (f64, f64, f64) {
        let ActorSide {
            policy,
            opt_policy,
            v,
            opt_v,
            fq: (fq1, fq2),
        } = self;
        // The policy sample at s, with its graph (for the actor loss).
        let (a_new, logp) = squashed_sample(policy.forward(obs.clone()), eps);
        let anchor = (hp.anchor_weight > 0.0).then(|| {
            a_new
                .clone()
                .powi_scalar(2)
                .mean()
                .mul_scalar(hp.anchor_weight)
        });
        let x_new = q_in(obs.clone(), a_new);
        // The two Q copies in parallel as well: this side is the longer one.
        let (qa, qb) = join(
            hp.par,
            || fq1.forward(x_new.clone()),
            || fq2.forward(x_new.clone()),
        );
        let q_new = qa.min_pair(qb);
        let mean_logp = logp.clone().inner().mean().into_scalar::<f64>();
        // sac-v1: V(s) towards min Q(s, a~pi) - alpha log pi (both detached).
        let v_goal = v.is_some().then(|| {
            q_new
                .clone()
                .inner()
                .sub(logp.clone().inner().mul_scalar(hp.alpha))
                .autodiff()
        });
        let mut actor_loss = logp.mul_scalar(hp.alpha).sub(q_new).mean();
        if let Some(p) = anchor {
            actor_loss = actor_loss.add(p);
        }
        let actor_loss = actor_loss.reshape([1, 1]);
        let (actor, value) = join(
            hp.par,
            || update_actor(policy, opt_policy, hp.lr, actor_loss),
            || match (opt_v, v_goal) {
                (Some(opt), Some(goal)) => update_value(v, opt, hp.lr, obs, goal),
                _ => 0.0,
            },
        );
        (mean_logp, actor, value)
    }
}

/// The critic side of an update: the soft target, then one step of each of the twin Q.
pub(super) struct CriticSide<'a> {
    pub(super) q1: &'a mut Mlp,
    pub(super) q2: &'a mut Mlp,
    pub(super) opt_q1: &'a mut Adam,
    pub(super) opt_q2: &'a mut Adam,
    /// sac-v1: V's EMA target.
    pub(super) v_target: Option<&'a Mlp>,
    /// sac-v2: the target twin Q and the policy without autodiff.
    pub(super) q_targets: Option<(&'a Mlp, &'a Mlp)>,
    pub(super) policy_plain: Option<Mlp>,
}

impl CriticSide<'_> {
    /// Returns the mean of the twin Q half losses' sum (= (l1 + l2) in f32, exactly).
    pub(super) fn step(
        self,
        obs: &Tensor<2>,
        act: Tensor<2>,
        rew: Tensor<2>,
        not_done: Tensor<2>,
        (next, eps2): (Tensor<2>, Option<Tensor<2>>),
        hp: &Hyper,
    ) -> f64 {
        // Step 2 target (no graph): r + gamma (1 - done) V'(s') in sac-v1,
        // r + gamma (1 - done) (min Q'(s', a'~pi) - alpha log pi(a'|s')) in sac-v2.
        let soft_next = match (self.v_target, self.policy_plain, eps2) {
            (Some(vt), _, _) => vt.forward(next),
            (None, Some(p), Some(eps2)) => {
                let (a2, logp2) = squashed_sample(p.forward(next.clone()), eps2);
                let x2 = q_in(next, a2);
                let (t1, t2) = self.q_targets.expect("v2 target");
                t1.forward(x2.clone())
                    .min_pair(t2.forward(x2))
                    .sub(logp2.mul_scalar(hp.alpha))
            }
            _ => unreachable!("sac-v1 has V', sac-v2 has the policy noise"),
        };
        let target = rew
            .add(not_done.mul(soft_next).mul_scalar(hp.gamma))
            .autodiff();
        let x = q_in(obs.clone(), act);
        let (q1, q2, o1, o2) = (self.q1, self.q2, self.opt_q1, self.opt_q2);
        let (l1, l2) = join(
            hp.par,
            || update_critic(q1, o1, hp.lr, x.clone(), target.clone()),
            || update_critic(q2, o2, hp.lr, x.clone(), target.clone()),
        );
        // = ((l1 + l2) / 2) in f32, exactly (halving is exact).
        (l1 + l2) as f64
    }
}
