//! The gradient steps of one SAC update (paper Appendix A), each over one network and its
//! optimiser, returning its loss: [`update_value`] (sac-v1's V), [`update_critic`] (one of
//! the twin Q) and [`update_actor`]. [`super::agent::Agent::update`] builds their targets
//! and runs them (as parallel tasks for large nets); Polyak averaging is
//! [`super::nets::Mlp::soft_update`].

use super::adam::Adam;
use crate::sac::nets::Mlp;
use burn::tensor::Tensor;

/// Step 1 (sac-v1): one Adam step of V towards `target` (detached); returns the loss.
///
pub fn update_value(
    v: &mut Option<Mlp>,
    opt: &mut Adam,
    lr: f64,
    obs: &Tensor<2>,
    target: Tensor<2>,
) -> f64 {
    let net = v.take().expect("sac-v1 has a value net");
    let loss = net
        .forward(obs.clone())
        .sub(target)
        .powi_scalar(2)
        .mean()
        .mul_scalar(0.5);
    let value = loss.clone().into_scalar::<f64>();
    let mut grads = loss.backward();
    let mut net = net;
    opt.step(lr, &mut net, &mut grads);
    *v = Some(net);
    value
}

/// Step 2, one of the twin Q: one Adam step on half its squared error to `target`
/// (= r + gamma (1 - done) V'(s'), detached); returns that half loss.
pub fn update_critic(q: &mut Mlp, opt: &mut Adam, lr: f64, x: Tensor<2>, target: Tensor<2>) -> f32 {
    let loss = q
        .forward(x)
        .sub(target)
        .powi_scalar(2)
        .mean()
        .mul_scalar(0.5);
    let value = loss.clone().into_scalar::<f32>();
    opt.step(lr, q, &mut loss.backward());
    value
}

/// Step 3: one Adam step of the policy on mean(alpha log pi - min Q(s, a~pi)) (+ the anchor
/// penalty); Q enters as constants, so only the policy steps. Returns the loss.
pub fn update_actor(policy: &mut Mlp, opt: &mut Adam, lr: f64, loss: Tensor<2>) -> f64 {
    let value = loss.clone().into_scalar::<f64>();
    opt.step(lr, policy, &mut loss.backward());
    value
}
