//! Behaviour tests of the SAC pieces: the squashed-Gaussian log-density, Polyak averaging,
//! checkpoint round trips, and learning on a trivial task.

use super::agent::Agent;
use super::checkpoint;
use super::replay::{Batch, OBS, Replay};
use super::sides::squashed_sample;
use crate::config::{Config, SacAlgo, SacConfig};
use crate::sac::ACT;
use crate::sac::nets::flat_params;
use crate::sac::policy::tensor2;
use crate::seed::rng_for;
use burn::module::Module;
use rand::Rng;

fn small(algo: SacAlgo) -> SacConfig {
    SacConfig {
        algo,
        hidden_units: 32,
        batch_size: 64,
        buffer_size: 2000,
        lr: 1e-3,
        ..SacConfig::default()
    }
}

#[test]
fn tanh_gaussian_log_prob_matches_the_closed_form() {
    let dev = crate::sac::backend::device();
    let mean = [0.3f32, -1.2, 0.0, 2.0, -0.5, 0.9];
    let log_std = [-0.5f32, 0.2, -1.0, 0.0, 0.5, -2.0];
    let eps = [0.1f32, -0.7, 1.3, 0.0, -2.0, 0.4];
    let mut out = mean.to_vec();
    out.extend_from_slice(&log_std);
    let (a, logp) = squashed_sample(tensor2(&out, 1, 2 * ACT, &dev), tensor2(&eps, 1, ACT, &dev));
    let a = a.into_data().try_to_vec::<f32>().unwrap();
    let logp = logp.into_data().try_to_vec::<f32>().unwrap()[0] as f64;
    let mut expect = 0.0;
    for i in 0..ACT {
        let (m, ls, e) = (mean[i] as f64, log_std[i] as f64, eps[i] as f64);
        let s = ls.exp();
        let u = m + s * e;
        let gauss = -0.5 * ((u - m) / s).powi(2) - ls - 0.5 * (2.0 * std::f64::consts::PI).ln();
        expect += gauss - (1.0 - u.tanh().powi(2)).ln();
        assert!((a[i] as f64 - u.tanh()).abs() < 1e-6);
    }
    assert!((logp - expect).abs() < 1e-3, "{logp} vs {expect}");
}

#[test]
fn soft_update_moves_target_weights_by_exactly_chi() {
    let agent = Agent::new(&small(SacAlgo::SacV1), 3);
    let online = agent.v.as_ref().unwrap();
    // A target that differs from the online net: a second, independently initialised agent.
    let other = Agent::new(&small(SacAlgo::SacV1), 4);
    let target = other.v.unwrap().valid();
    let (t0, o) = (flat_params(&target), flat_params(online));
    let tau = 0.005;
    let t1 = flat_params(&target.soft_update(online, tau));
    for ((a, b), c) in t0.iter().zip(&o).zip(&t1) {
        let expect = (1.0 - tau) * *a as f64 + tau * *b as f64;
        assert!((*c as f64 - expect).abs() < 1e-6, "{c} vs {expect}");
    }
}

#[test]
fn checkpoint_round_trip_is_bit_exact_and_resumes_identically() {
    for algo in [SacAlgo::SacV1, SacAlgo::SacV2] {
        let cfg = Config {
            sac: small(algo),
            ..Config::default()
        };
        let replay = Replay::random(2000, &mut rng_for(1, 9, 0));
        let mut a = Agent::new(&cfg.sac, cfg.seed);
        let mut batch = Batch::default();
        for k in 0..5 {
            replay.sample(64, &mut rng_for(1, 4, k), &mut batch);
            a.update(&batch);
        }
        let dir = tempfile::tempdir().unwrap();
        let state = checkpoint::TrainState {
            updates: a.updates,
            log_alpha: a.log_alpha,
            alpha_adam: a.alpha_adam(),
            ..Default::default()
        };
        checkpoint::save_checkpoint(
            &dir.path().join("ck"),
            &a,
            Some(&replay),
            None,
            &state,
            &cfg,
        )
        .unwrap();
        let (mut b, rb, sb) = checkpoint::load_checkpoint(&dir.path().join("ck"), &cfg).unwrap();
        assert_eq!(sb, state);
        assert_eq!(flat_params(&a.policy), flat_params(&b.policy));
        assert_eq!(flat_params(&a.q1), flat_params(&b.q1));
        assert_eq!(flat_params(&a.q2), flat_params(&b.q2));
        // The next update (optimiser moments included) is identical.
        let rb = rb.unwrap();
        replay.sample(64, &mut rng_for(1, 4, 99), &mut batch);
        let mut batch_b = Batch::default();
        rb.sample(64, &mut rng_for(1, 4, 99), &mut batch_b);
        assert_eq!(batch.obs, batch_b.obs);
        let (la, lb) = (a.update(&batch), b.update(&batch_b));
        assert_eq!(la.critic.to_bits(), lb.critic.to_bits(), "{algo:?}");
        assert_eq!(la.actor.to_bits(), lb.actor.to_bits(), "{algo:?}");
        assert_eq!(flat_params(&a.policy), flat_params(&b.policy), "{algo:?}");
    }
}

#[test]
fn missing_or_corrupt_checkpoint_files_are_named_in_the_error() {
    let cfg = Config {
        sac: small(SacAlgo::SacV1),
        ..Config::default()
    };
    let a = Agent::new(&cfg.sac, 5);
    let dir = tempfile::tempdir().unwrap();
    let ck = dir.path().join("ck");
    // A fresh checkpoint, damaged by `damage`: the load error's text.
    let load_error = |damage: &dyn Fn(&std::path::Path)| -> String {
        let state = checkpoint::TrainState::default();
        checkpoint::save_checkpoint(&ck, &a, None, None, &state, &cfg).unwrap();
        damage(&ck);
        format!(
            "{:#}",
            checkpoint::load_checkpoint(&ck, &cfg).err().unwrap()
        )
    };
    let msg = load_error(&|ck| std::fs::write(ck.join("q1.bpk"), b"not a burnpack file").unwrap());
    assert!(msg.contains("q1.bpk"), "{msg}");
    let msg = load_error(&|ck| std::fs::remove_file(ck.join("v.bpk")).unwrap());
    assert!(msg.contains("missing") && msg.contains("v.bpk"), "{msg}");
    // Optimiser state: a truncated file, and a checkpoint of an older sacpid (burn records).
    let msg = load_error(&|ck| std::fs::write(ck.join("adam_q2.bin"), b"SPADAM01\x01").unwrap());
    assert!(
        msg.contains("adam_q2.bin") && msg.contains("corrupt"),
        "{msg}"
    );
    let msg = load_error(&|ck| {
        std::fs::remove_file(ck.join("adam_policy.bin")).unwrap();
        std::fs::write(ck.join("opt_policy.bpk"), b"old").unwrap();
    });
    assert!(
        msg.contains("older sacpid") && msg.contains("cannot resume"),
        "{msg}"
    );
}

/// One-step task: reward = -mean((a - target)^2); every transition is terminal.
fn bandit_return(agent: &Agent, target: &[f32; ACT], n: usize) -> f64 {
    let mut rng = rng_for(77, 5, 0);
    let mut total = 0.0;
    for _ in 0..n {
        let o: [f32; OBS] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let a = agent.act(&o, true, &mut rng);
        total -= a
            .iter()
            .zip(target)
            .map(|(x, t)| ((x - t) * (x - t)) as f64)
            .sum::<f64>()
            / ACT as f64;
    }
    total / n as f64
}

#[test]
fn short_training_on_a_trivial_task_improves_the_return() {
    let target = [0.6f32, -0.4, 0.2, 0.8, -0.7, 0.0];
    // The paper's actor loss (no anchor penalty, which would pull towards a = 0).
    let cfg = SacConfig {
        alpha: 0.01,
        anchor_weight: 0.0,
        ..small(SacAlgo::SacV1)
    };
    let mut agent = Agent::new(&cfg, 11);
    let before = bandit_return(&agent, &target, 200);
    let mut replay = Replay::new(20_000, OBS);
    let mut rng = rng_for(11, 6, 0);
    let mut batch = Batch::default();
    for step in 0..1500u64 {
        let o: [f32; OBS] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let a = if step < 300 {
            std::array::from_fn(|_| rng.random_range(-1.0..1.0))
        } else {
            agent.act(&o, false, &mut rng)
        };
        let r = -a
            .iter()
            .zip(&target)
            .map(|(x, t)| (x - t) * (x - t))
            .sum::<f32>()
            / ACT as f32;
        replay.push(&o, &a, r, &o, true);
        if step >= 300 {
            replay.sample(cfg.batch_size, &mut rng_for(11, 4, step), &mut batch);
            agent.update(&batch);
        }
    }
    let after = bandit_return(&agent, &target, 200);
    assert!(
        after > before + 0.05 && after > -0.05,
        "return {before:.3} -> {after:.3}"
    );
}

#[test]
fn parallel_update_is_bit_identical_to_a_one_thread_update() {
    // The update runs its steps as parallel tasks; on a one-thread pool they run one after
    // the other. Every parameter and loss must agree bit for bit, for both algorithms.
    for algo in [SacAlgo::SacV1, SacAlgo::SacV2] {
        let cfg = SacConfig {
            hidden_units: super::agent::PARALLEL_MIN_HIDDEN,
            ..small(algo)
        };
        let replay = Replay::random(2000, &mut rng_for(1, 9, 0));
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut a = Agent::new(&cfg, 7);
                let mut batch = Batch::default();
                let mut losses = Vec::new();
                for k in 0..4 {
                    replay.sample(64, &mut rng_for(1, 4, k), &mut batch);
                    let l = a.update(&batch);
                    losses.push([l.value, l.critic, l.actor, l.log_prob].map(f64::to_bits));
                }
                let mut p = flat_params(&a.policy);
                p.extend(flat_params(&a.q1));
                p.extend(flat_params(&a.q2));
                if let Some(v) = &a.v {
                    p.extend(flat_params(v));
                }
                (
                    losses,
                    p.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    a.log_alpha,
                )
            })
        };
        let (one, two) = (run(1), run(2));
        assert_eq!(one.0, two.0, "{algo:?} losses");
        assert!(one.1 == two.1, "{algo:?} parameters differ");
        assert_eq!(one.2.to_bits(), two.2.to_bits(), "{algo:?} log alpha");
    }
}
