//! SAC-PID as a [`Controller`]: the policy maps the 13-dim state (with `sac.obs_history` also
//! the previous frame's) to squashed actions, the actions map into the gain box
//! `sac.gain_ranges` (anchored or linear, `sac.action_map`), the dual PID does the rest.

use super::agent::policy_action;
use super::nets::Mlp;
use super::obs::ObsHistory;
use super::replay::ACT;
use crate::config::{ActionMap, ControlConfig, SacConfig};
use crate::control::{Controller, DualPid, Gains, Output};
use crate::vision::State;
use burn::module::Module;
use rand::SeedableRng;
use rand::rngs::StdRng;

/// Map squashed actions in [-1, 1] into the gain box of `sac` (see `SacConfig::action_map`).
pub fn gains_from_action(a: &[f32; ACT], sac: &SacConfig) -> Gains {
    let mut g = [0.0; 6];
    for i in 0..ACT {
        let (lo, hi) = (sac.gain_ranges[i][0], sac.gain_ranges[i][1]);
        let a = (a[i] as f64).clamp(-1.0, 1.0);
        g[i] = match sac.action_map {
            ActionMap::Linear => lo + (a + 1.0) * 0.5 * (hi - lo),
            ActionMap::Anchored => {
                let c = sac.gain_anchor[i];
                if a >= 0.0 {
                    c + a * (hi - c)
                } else {
                    c + a * (c - lo)
                }
            }
        };
    }
    g
}

/// Deterministic SAC-PID (mean action, no exploration) for evaluation and deployment. It
/// keeps one inference copy of the policy (no autodiff), made once, not per step.
pub struct SacPid {
    pub name: String,
    policy: Mlp,
    sac: SacConfig,
    pid: DualPid,
    last: Gains,
    hist: ObsHistory,
    rng: StdRng,
}

impl SacPid {
    pub fn new(name: String, policy: &Mlp, sac: &SacConfig, control: &ControlConfig) -> Self {
        Self {
            name,
            policy: policy.valid(),
            sac: sac.clone(),
            pid: DualPid::new(control),
            last: [0.0; 6],
            hist: ObsHistory::new(sac.obs_history),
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
        self.hist.reset();
    }
    fn step(&mut self, state: Option<&State>) -> Output {
        let Some(s) = state else {
            return self.pid.hold(&self.last);
        };
        let o = self.hist.obs(s);
        self.hist.push(s);
        let a = policy_action(&self.policy, &o, true, &mut self.rng);
        self.last = gains_from_action(&a, &self.sac);
        self.pid.step(s.x4(), s.ec(), &self.last)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn anchored_map_puts_zero_at_the_anchor_and_reaches_both_bounds() {
        let sac = SacConfig::default();
        assert_eq!(gains_from_action(&[0.0; ACT], &sac), sac.gain_anchor);
        let lo = gains_from_action(&[-1.0; ACT], &sac);
        let hi = gains_from_action(&[1.0; ACT], &sac);
        for i in 0..ACT {
            assert_eq!(lo[i], sac.gain_ranges[i][0]);
            assert_eq!(hi[i], sac.gain_ranges[i][1]);
        }
        // Monotone on both sides of the anchor.
        let half = gains_from_action(&[0.5; ACT], &sac);
        assert!((0..ACT).all(|i| sac.gain_anchor[i] < half[i] && half[i] < hi[i]));
    }

    #[test]
    fn an_anchor_on_a_bound_is_accepted_and_makes_that_side_flat() {
        let mut cfg = crate::config::Config::default();
        cfg.sac.gain_anchor[4] = cfg.sac.gain_ranges[4][0]; // k_ci = 0, as tuned fixed gains have
        assert!(cfg.validate().is_ok());
        let g = |a: f32| gains_from_action(&[a; ACT], &cfg.sac)[4];
        assert_eq!((g(-1.0), g(-0.3), g(0.0)), (0.0, 0.0, 0.0));
        assert_eq!(g(1.0), cfg.sac.gain_ranges[4][1]);
        cfg.sac.gain_anchor[4] = -0.01;
        let err = cfg.validate().unwrap_err();
        assert!(err.contains("sac.gain_anchor[4]"), "{err}");
    }

    #[test]
    fn linear_map_puts_zero_at_the_box_centre() {
        let sac = SacConfig {
            action_map: ActionMap::Linear,
            ..SacConfig::default()
        };
        let g = gains_from_action(&[0.0; ACT], &sac);
        for (gi, r) in g.iter().zip(&sac.gain_ranges) {
            assert!((gi - 0.5 * (r[0] + r[1])).abs() < 1e-12);
        }
    }
}
