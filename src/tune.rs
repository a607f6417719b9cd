//! Tuning the fixed-gain baseline: the best six fixed gains for a set of paths, searched in
//! the same box (`sac.gain_ranges`) that SAC-PID chooses its gains from, so that the strongest
//! non-learning baseline and the learned controller have the same action space.
//!
//! The search is seeded and runs in generations: generation 0 (a third of the budget) is the
//! config's own fixed gains, the SAC gain anchor (`sac.gain_anchor`, itself a generic default
//! from an earlier search on the training suite) and uniform random candidates in the box;
//! later generations perturb the best candidate so far with Gaussian steps that shrink from
//! 15 % to 3 % of each range. Every candidate drives the same
//! seeded, jittered episodes on every path (common random numbers), and is scored by
//! `success_rate - x4_abs_mean`: success first, a 1 % success difference weighs as much as
//! 0.01 of mean |x4|. Candidates of one generation run on all cores (or `--jobs`); the result
//! does not depend on the thread count.
//!
//! With [`TuneRobots::Randomized`] each episode drives its own robot drawn from
//! `train.randomize` (command delay, lags, ICR factor, mecanum, cruise speed; the draw of
//! [`crate::sim::dynamics::compared_robot`], counted over paths and episodes, the same for
//! every candidate): the fixed PID tuned for robots that differ from the simulator, the
//! baseline a model trained with `train.randomize` is measured against on a latency ladder.

use crate::config::{Config, GainRange};
use crate::control::{FixedPid, Gains};
use crate::env::Env;
use crate::episode;
use crate::seed::rng_for;
use crate::sim::dynamics::compared_robot;
use crate::track::Track;
use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::Serialize;
use std::sync::Arc;

/// How to search.
#[derive(Debug, Clone)]
pub struct TuneSpec {
    /// Candidates to evaluate in all (the config's own gains included).
    pub budget: usize,
    /// Episodes per path per candidate.
    pub episodes: usize,
    pub seed: u64,
    /// Candidates per generation (evaluated in parallel).
    pub generation: usize,
    /// Worker threads (0 = one per core). The result does not depend on it.
    pub threads: usize,
    /// The robots every candidate drives.
    pub robots: TuneRobots,
}

/// Which robots the candidates are scored on.
pub use crate::config::EvalRobot as TuneRobots;

/// One evaluated candidate.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    /// Order of evaluation (0 = the config's fixed gains).
    pub index: usize,
    pub gains: Gains,
    /// Mean over paths of the success rate.
    pub success_rate: f64,
    /// Lowest per-path success rate.
    pub worst_path_success: f64,
    /// Mean |x4| over all episodes.
    pub x4_abs_mean: f64,
    /// success_rate - x4_abs_mean.
    pub score: f64,
}

/// The config's fixed gains as one vector.
pub fn fixed_gains(cfg: &Config) -> Gains {
    let (m, a) = (cfg.control.fixed_main, cfg.control.fixed_aux);
    [m.kp, m.ki, m.kd, a.kp, a.ki, a.kd]
}

/// `cfg` with its fixed-gain baseline set to `g`.
pub fn with_fixed_gains(cfg: &Config, g: &Gains) -> Config {
    let mut c = cfg.clone();
    (
        c.control.fixed_main.kp,
        c.control.fixed_main.ki,
        c.control.fixed_main.kd,
    ) = (g[0], g[1], g[2]);
    (
        c.control.fixed_aux.kp,
        c.control.fixed_aux.ki,
        c.control.fixed_aux.kd,
    ) = (g[3], g[4], g[5]);
    c
}

/// Evaluate fixed gains `g` on every track: `episodes` jittered episodes each, seeds
/// `seed, seed + 1, ...` (the same for every candidate), on the configured robot or, with
/// `robots` randomized, on robots drawn from `train.randomize` (the same draws for every
/// candidate). Returns the per-track success rates and the mean |x4| over all episodes.
pub fn evaluate(
    cfg: &Config,
    tracks: &[Arc<Track>],
    g: &Gains,
    episodes: usize,
    seed: u64,
    robots: TuneRobots,
) -> (Vec<f64>, f64) {
    let mut c = with_fixed_gains(cfg, g);
    c.sim.start_jitter.enabled = true;
    let mut ctrl = FixedPid::new(&c.control);
    let (mut x4, mut n) = (0.0, 0usize);
    let success = tracks
        .iter()
        .enumerate()
        .map(|(ti, t)| {
            // One environment per track, seeds `seed + i`: `episode::run_seeded`'s loop, with
            // the robot drawn before each episode when randomised.
            let mut env = Env::new(&c, t.clone());
            env.count_forks(true);
            let mut ok = 0usize;
            for i in 0..episodes {
                if robots == TuneRobots::Randomized {
                    let draw = (ti * episodes + i) as u64;
                    let (robot, b_x) = compared_robot(&c.train.randomize, &c.robot, seed, draw);
                    env.set_robot(&robot);
                    ctrl.set_cruise_speed(b_x.unwrap_or(c.control.b_x));
                }
                let m = episode::run(&mut env, &mut ctrl, seed.wrapping_add(i as u64), None, None);
                x4 += m.x4_abs_mean;
                n += 1;
                ok += m.success as usize;
            }
            ok as f64 / episodes.max(1) as f64
        })
        .collect();
    (success, x4 / n.max(1) as f64)
}

fn clip(g: &mut Gains, box_: &[GainRange; 6]) {
    for (v, r) in g.iter_mut().zip(box_) {
        *v = v.clamp(r[0], r[1]);
    }
}

/// Draw the candidates of generation `generation` (`best` is the best so far, None in generation 0).
pub fn propose(
    spec: &TuneSpec,
    cfg: &Config,
    generation_no: usize,
    best: Option<&Gains>,
    n: usize,
    done: usize,
) -> Vec<Gains> {
    let box_ = &cfg.sac.gain_ranges;
    let mut rng = rng_for(spec.seed, 11, generation_no as u64);
    let mut out = Vec::with_capacity(n);
    match best {
        None => {
            let mut own = fixed_gains(cfg);
            clip(&mut own, box_);
            out.push(own);
            let mut anchor = cfg.sac.gain_anchor;
            clip(&mut anchor, box_);
            if n > 1 && anchor != own {
                out.push(anchor);
            }
            while out.len() < n {
                out.push(std::array::from_fn(|k| {
                    rng.random_range(box_[k][0]..=box_[k][1])
                }));
            }
        }
        Some(b) => {
            // Step size shrinks linearly with the share of the budget spent.
            let frac = done as f64 / spec.budget.max(1) as f64;
            let sigma = 0.15 - 0.12 * frac.clamp(0.0, 1.0);
            for _ in 0..n {
                let mut g = *b;
                for k in 0..6 {
                    let w = box_[k][1] - box_[k][0];
                    let step: f64 = Normal::new(0.0, sigma * w)
                        .expect("sigma > 0")
                        .sample(&mut rng);
                    g[k] += step;
                }
                clip(&mut g, box_);
                out.push(g);
            }
        }
    }
    out
}

/// Evaluate `gains` in parallel on all cores; results keep the input order.
fn evaluate_all(
    cfg: &Config,
    tracks: &[Arc<Track>],
    gains: &[Gains],
    spec: &TuneSpec,
    first: usize,
) -> Vec<Candidate> {
    let threads = match spec.threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    }
    .min(gains.len().max(1));
    let mut out: Vec<Option<Candidate>> = vec![None; gains.len()];
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                s.spawn(move || {
                    (t..gains.len())
                        .step_by(threads)
                        .map(|i| {
                            let (succ, x4) = evaluate(
                                cfg,
                                tracks,
                                &gains[i],
                                spec.episodes,
                                spec.seed,
                                spec.robots,
                            );
                            let mean = succ.iter().sum::<f64>() / succ.len().max(1) as f64;
                            let worst = succ.iter().cloned().fold(1.0, f64::min);
                            (
                                i,
                                Candidate {
                                    index: first + i,
                                    gains: gains[i],
                                    success_rate: mean,
                                    worst_path_success: worst,
                                    x4_abs_mean: x4,
                                    score: mean - x4,
                                },
                            )
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for h in handles {
            for (i, c) in h.join().expect("tuning worker panicked") {
                out[i] = Some(c);
            }
        }
    });
    out.into_iter()
        .map(|c| c.expect("every candidate evaluated"))
        .collect()
}

/// Run the search; `progress` is called with the number of candidates done after each
/// generation. Returns every candidate in evaluation order.
pub fn search(
    cfg: &Config,
    tracks: &[Arc<Track>],
    spec: &TuneSpec,
    mut progress: impl FnMut(usize, &Candidate),
) -> Vec<Candidate> {
    let mut all: Vec<Candidate> = Vec::with_capacity(spec.budget);
    // A third of the budget explores the box, the rest refines the best.
    let explore = (spec.budget / 3).max(1);
    let mut generation_no = 0;
    while all.len() < spec.budget {
        let n = if all.is_empty() {
            explore.min(spec.budget)
        } else {
            spec.generation.min(spec.budget - all.len())
        };
        let best_gains = best(&all).map(|c| c.gains);
        let gains = propose(spec, cfg, generation_no, best_gains.as_ref(), n, all.len());
        let first = all.len();
        all.extend(evaluate_all(cfg, tracks, &gains, spec, first));
        generation_no += 1;
        progress(all.len(), best(&all).expect("at least one candidate"));
    }
    all
}

/// The best candidate: highest score, the earliest on ties.
pub fn best(all: &[Candidate]) -> Option<&Candidate> {
    all.iter().fold(None, |b: Option<&Candidate>, c| match b {
        Some(b) if b.score >= c.score => Some(b),
        _ => Some(c),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_gains_round_trip_through_the_config() {
        let cfg = Config::default();
        let g = [1.0, 0.1, 0.2, 0.3, 0.04, 0.05];
        assert_eq!(fixed_gains(&with_fixed_gains(&cfg, &g)), g);
    }

    #[test]
    fn proposals_stay_in_the_box_and_start_with_the_configs_gains() {
        let cfg = Config::default();
        let spec = TuneSpec {
            budget: 20,
            episodes: 1,
            seed: 3,
            generation: 4,
            threads: 1,
            robots: TuneRobots::Nominal,
        };
        let g0 = propose(&spec, &cfg, 0, None, 10, 0);
        let mut own = fixed_gains(&cfg);
        clip(&mut own, &cfg.sac.gain_ranges);
        assert_eq!(g0[0], own);
        assert_eq!(g0[1], cfg.sac.gain_anchor, "the anchor is tried too");
        let g1 = propose(&spec, &cfg, 1, Some(&g0[3]), 4, 10);
        for g in g0.iter().chain(&g1) {
            for (v, r) in g.iter().zip(&cfg.sac.gain_ranges) {
                assert!((r[0]..=r[1]).contains(v), "{v} outside {r:?}");
            }
        }
        // Seeded: the same generation draws the same candidates.
        assert_eq!(g1, propose(&spec, &cfg, 1, Some(&g0[3]), 4, 10));
    }

    #[test]
    fn best_prefers_the_higher_score_then_the_earlier() {
        let c = |index, score| Candidate {
            index,
            gains: [0.0; 6],
            success_rate: score,
            worst_path_success: score,
            x4_abs_mean: 0.0,
            score,
        };
        let all = [c(0, 0.5), c(1, 0.9), c(2, 0.9), c(3, 0.1)];
        assert_eq!(best(&all).unwrap().index, 1);
    }
}
