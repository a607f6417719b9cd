//! SAC-PID as a [`Controller`], the one control chain every caller steps (the trainer,
//! `eval`, `replay`, `drive`): state -> observation (with `sac.obs_history` also the previous
//! frame's state) -> action -> gains in the box `sac.gain_ranges` -> dual PID -> command.
//! Deployment takes the policy's mean ([`Controller::step`]); the trainer passes its
//! exploration sample in ([`SacPid::step_with`]).

use super::action::{ACT, gains_from_action};
use super::nets::Mlp;
use super::obs::ObsHistory;
use super::policy::mean_action;
use crate::config::{ControlConfig, SacConfig};
use crate::control::{Controller, DualPid, Gains, Output};
use crate::vision::State;

/// What one period decided: the observation acted on (none when the line is lost), the
/// action and the command.
#[derive(Debug, Clone)]
pub struct Decision {
    pub obs: Option<Vec<f32>>,
    /// Squashed action in [-1, 1]^6 (zeros when the line is lost: the gains are held).
    pub action: [f32; ACT],
    pub out: Output,
}

/// SAC-PID. It keeps one inference copy of the policy (no autodiff), made once (or, while
/// training, refreshed with [`SacPid::set_policy`] after the updates), not per step.
pub struct SacPid {
    pub name: String,
    policy: Mlp,
    sac: SacConfig,
    pid: DualPid,
    last: Gains,
    hist: ObsHistory,
}

impl SacPid {
    pub fn new(name: String, policy: &Mlp, sac: &SacConfig, control: &ControlConfig) -> Self {
        Self {
            name,
            policy: policy.inference_copy(),
            sac: sac.clone(),
            pid: DualPid::new(control),
            last: gains_from_action(&[0.0; ACT], sac),
            hist: ObsHistory::new(sac.obs_history),
        }
    }

    /// Drive at cruise speed `b_x` (m/s) from now on (training's `train.randomize.b_x`).
    pub fn set_cruise_speed(&mut self, b_x: f64) {
        self.pid.set_cruise_speed(b_x);
    }

    /// Act with these weights from now on (training: the policy after its latest update).
    pub fn set_policy(&mut self, policy: &Mlp) {
        self.policy = policy.inference_copy();
    }

    /// The observation the next step would act on for state `s` (training: the s' stored
    /// with a transition).
    pub fn observation(&self, s: &State) -> Vec<f32> {
        self.hist.obs(s)
    }

    /// One control period with the action `choose` picks from (inference policy,
    /// observation). A lost line (`None`) holds the last gains and w at the slowest speed.
    pub fn step_with(
        &mut self,
        state: Option<&State>,
        choose: impl FnOnce(&Mlp, &[f32]) -> [f32; ACT],
    ) -> Decision {
        let Some(s) = state else {
            return Decision {
                obs: None,
                action: [0.0; ACT],
                out: self.pid.hold(&self.last),
            };
        };
        let obs = self.hist.obs(s);
        self.hist.push(s);
        let action = choose(&self.policy, &obs);
        self.last = gains_from_action(&action, &self.sac);
        Decision {
            obs: Some(obs),
            action,
            out: self.pid.step(s.x4(), s.ec(), &self.last),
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
        self.last = gains_from_action(&[0.0; ACT], &self.sac);
    }
    fn step(&mut self, state: Option<&State>) -> Output {
        self.step_with(state, mean_action).out
    }
}
