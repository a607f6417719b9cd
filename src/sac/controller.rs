//! SAC-PID as a [`Controller`]: the policy maps the 13-dim state to squashed actions, the
//! actions map linearly to the 6 gains through `sac.gain_ranges`, the dual PID does the rest.

use super::agent::Agent;
use super::replay::{ACT, OBS};
use crate::config::{ControlConfig, GainRange};
use crate::control::{Controller, DualPid, Gains, Output};
use crate::vision::State;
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

/// Deterministic SAC-PID (mean action, no exploration) for evaluation and deployment.
pub struct SacPid {
    pub name: String,
    agent: Agent,
    pid: DualPid,
    last: Gains,
    rng: StdRng,
}

impl SacPid {
    pub fn new(name: String, agent: Agent, control: &ControlConfig) -> Self {
        Self {
            name,
            agent,
            pid: DualPid::new(control),
            last: [0.0; 6],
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
        let obs: [f32; OBS] = s.0;
        let a = self.agent.act(&obs, true, &mut self.rng);
        self.last = gains_from_action(&a, &self.agent.cfg.gain_ranges);
        self.pid.step(s.x4(), s.ec(), &self.last)
    }
}
