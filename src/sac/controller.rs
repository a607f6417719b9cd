//! SAC-PID as a [`Controller`]: the policy maps the 13-dim state to squashed actions, the
//! actions map linearly to the 6 gains through `sac.gain_ranges`, the dual PID does the rest.

use super::agent::policy_action;
use super::nets::Mlp;
use super::replay::ACT;
use crate::config::{ControlConfig, GainRange};
use crate::control::{Controller, DualPid, Gains, Output};
use crate::vision::State;
use burn::module::Module;
use rand::SeedableRng;
use rand::rngs::StdRng;

/// Map squashed actions in [-1, 1] onto the gain ranges.
pub fn gains_from_action(a: &[f32; ACT], ranges: &[GainRange; 6]) -> Gains {
    let mut g = [0.0; 6];
    for i in 0..ACT {
        let (lo, hi) = (ranges[i][0], ranges[i][1]);
        g[i] = lo + (a[i] as f64 + 1.0) * 0.5 * (hi - lo);
    }
    g
}

/// Deterministic SAC-PID (mean action, no exploration) for evaluation and deployment. It
/// keeps one inference copy of the policy (no autodiff), made once, not per step.
pub struct SacPid {
    pub name: String,
    policy: Mlp,
    ranges: [GainRange; 6],
    pid: DualPid,
    last: Gains,
    rng: StdRng,
}

impl SacPid {
    pub fn new(
        name: String,
        policy: &Mlp,
        ranges: &[GainRange; 6],
        control: &ControlConfig,
    ) -> Self {
        Self {
            name,
            policy: policy.valid(),
            ranges: *ranges,
            pid: DualPid::new(control),
            last: [0.0; 6],
            // Unused by the deterministic action; policy_action takes an RNG for sampling.
            rng: StdRng::seed_from_u64(0),
        }
    }
}

impl Controller for SacPid {
    fn label(&self) -> String {
        self.name.clone()
    }
    fn reset(&mut self) {
        self.pid.reset();
    }
    fn step(&mut self, state: Option<&State>) -> Output {
        let Some(s) = state else {
            return self.pid.hold(&self.last);
        };
        let a = policy_action(&self.policy, &s.0, true, &mut self.rng);
        self.last = gains_from_action(&a, &self.ranges);
        self.pid.step(s.x4(), s.ec(), &self.last)
    }
}
