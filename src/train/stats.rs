//! What a training episode did: the statistics handed to the caller ([`EpisodeStats`]),
//! and the running sums and exploration noise of the episode in progress.

use crate::env::Step;
use crate::sac::training::agent::Losses;
use crate::sac::{ACT, Decision};
use crate::sim::Status;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

/// What one finished training episode did.
#[derive(Debug, Clone)]
pub struct EpisodeStats {
    pub path: String,
    pub reversed: bool,
    pub status: Status,
    pub success: bool,
    pub steps: usize,
    pub ret: f64,
    /// m
    pub distance: f64,
    /// m/s
    pub velocity: f64,
    pub x4_abs_mean: f64,
    /// Mean losses over the episode's updates.
    pub losses: Losses,
    /// Mean gains chosen.
    pub gains: [f64; 6],
    /// Environment steps and updates in this episode.
    pub env_steps: u64,
    pub updates: u64,
}

/// Exploration state of one episode: the noise, its RNG and the last observation seen.
pub(super) struct Exploring {
    pub(super) eps: [f64; ACT],
    pub(super) rng: StdRng,
    pub(super) last_obs: Option<Vec<f32>>,
}

impl Exploring {
    pub(super) fn new(mut rng: StdRng) -> Self {
        let eps: [f64; ACT] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
        Self {
            eps,
            rng,
            last_obs: None,
        }
    }
}

/// Running sums of one episode, for [`EpisodeStats`].
pub(super) struct EpisodeAcc {
    pub(super) steps0: u64,
    pub(super) upd0: u64,
    pub(super) steps: usize,
    pub(super) ret: f64,
    pub(super) sum_x4: f64,
    pub(super) loss_sum: Losses,
    pub(super) n_loss: usize,
    pub(super) gain_sum: [f64; 6],
}

impl EpisodeAcc {
    pub(super) fn new(steps0: u64, upd0: u64) -> Self {
        Self {
            steps0,
            upd0,
            steps: 0,
            ret: 0.0,
            sum_x4: 0.0,
            loss_sum: Losses::default(),
            n_loss: 0,
            gain_sum: [0.0; 6],
        }
    }

    pub(super) fn add(&mut self, step: &Step, d: &Decision) {
        self.steps += 1;
        self.ret += step.reward;
        if let Some(s) = &step.state {
            self.sum_x4 += s.x4().abs();
        }
        for (g, v) in self.gain_sum.iter_mut().zip(d.out.gains) {
            *g += v;
        }
    }

    pub(super) fn add_losses(&mut self, l: &Losses) {
        self.loss_sum.value += l.value;
        self.loss_sum.critic += l.critic;
        self.loss_sum.actor += l.actor;
        self.loss_sum.log_prob += l.log_prob;
        self.n_loss += 1;
    }
}
