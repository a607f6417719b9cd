//! `sacpid bench train`: SAC gradient updates, policy inference, the control step and the
//! raw GEMMs behind them, at the paper's and the fast config's sizes. `--repeat N` runs every
//! measurement N times, interleaved (all rows once, then again), and reports the median of
//! the per-round medians, so a noisy shared machine still gives a stable figure; `--json`
//! prints one object with every row.

use super::bench::{cpu_name, median, median_us};
use crate::config::{Config, SacAlgo, SacConfig, SacDevice};
use crate::control::{Controller, DualPid};
use crate::env::Env;
use crate::sac::training::agent::{Agent, BatchTensors};
use crate::sac::training::replay::{Batch, OBS, Replay};
use crate::seed::rng_for;
use crate::sim::Renderer;
use crate::track::Track;
use crate::vision::Pipeline;
use anyhow::Result;
use burn::tensor::{Device, Tensor};
use rand::Rng;
use serde::Serialize;
use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

/// One network / batch / algorithm row.
#[derive(Debug, Clone, Serialize)]
pub struct UpdateRow {
    pub label: String,
    pub hidden_layers: usize,
    pub hidden_units: usize,
    pub batch: usize,
    pub algo: String,
    /// Median wall time of one gradient update (V, twin Q, policy, targets), ms.
    pub update_ms: f64,
    pub updates_per_s: f64,
    /// Median single-state stochastic policy forward, us.
    pub policy_act_us: f64,
    /// Closed-loop env steps/s with the policy choosing the gains (path4).
    pub env_steps_per_s: f64,
    /// Env step + one update, per second.
    pub train_steps_per_s: f64,
}

/// Everything `bench train` measures (medians over the rounds).
#[derive(Debug, Clone, Serialize)]
pub struct TrainBench {
    pub cpu: String,
    pub backend: String,
    pub threads: usize,
    pub repeat: usize,
    /// Raw 512^3 GEMM per layout: (layout, ms, GFLOP/s).
    pub gemm: Vec<(String, f64, f64)>,
    /// Vision frame -> state + 2x512 policy + dual PID, us.
    pub control_step_us: f64,
    /// Vision frame -> state alone, us (the same frames).
    pub vision_us: f64,
    /// Paper nets at batch 8: the part of an update that does not scale with the batch, ms.
    pub update_batch8_ms: f64,
    /// Replay sample + tensor upload at batch 512, us.
    pub replay_upload_us: f64,
    pub rows: Vec<UpdateRow>,
}

/// Median ms of one gradient update over `n` updates (after 3 warm-up ones).
pub fn update_ms(
    agent: &mut Agent,
    replay: &Replay,
    batch_size: usize,
    n: usize,
    seed: u64,
) -> f64 {
    let mut rng = rng_for(seed, 7, agent.updates);
    let mut batch = Batch::default();
    for _ in 0..3 {
        replay.sample(batch_size, &mut rng, &mut batch);
        agent.update(&batch);
    }
    let t: Vec<f64> = (0..n)
        .map(|_| {
            replay.sample(batch_size, &mut rng, &mut batch);
            let t0 = Instant::now();
            black_box(agent.update(&batch));
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    median(&t)
}

/// Environment steps per second with `agent`'s stochastic policy choosing the gains, without
/// and with one gradient update per step (a training step), on path4.
fn env_rates(cfg: &Config, track: &Arc<Track>, agent: &mut Agent, replay: &Replay) -> (f64, f64) {
    use crate::sac::gains_from_action;
    let mut env = Env::new(cfg, track.clone());
    let mut pid = DualPid::new(&cfg.control);
    let mut rng = rng_for(cfg.seed, 8, 0);
    let mut batch = Batch::default();
    let mut state = env.reset(cfg.seed);
    let mut run = |steps: usize, learn: bool, agent: &mut Agent| {
        let t0 = Instant::now();
        for _ in 0..steps {
            let out = match state {
                Some(s) => {
                    let a = agent.act(&s.0, false, &mut rng);
                    pid.step(s.x4(), s.ec(), &gains_from_action(&a, &agent.cfg))
                }
                None => pid.hold(&gains_from_action(&[0.0; 6], &agent.cfg)),
            };
            let st = env.step(out.v, out.w);
            state = st.state;
            if st.done || st.truncated {
                pid.reset();
                state = env.reset(cfg.seed);
            }
            if learn {
                replay.sample(agent.cfg.batch_size, &mut rng, &mut batch);
                black_box(agent.update(&batch));
            }
        }
        steps as f64 / t0.elapsed().as_secs_f64()
    };
    let acting = run(500, false, agent);
    let training = run(
        if agent.cfg.hidden_units > 128 {
            20
        } else {
            300
        },
        true,
        agent,
    );
    (acting, training)
}

fn configs(device: SacDevice) -> Vec<(String, SacConfig)> {
    let paper = SacConfig {
        device,
        ..SacConfig::default()
    };
    let fast = Config::load(Some(std::path::Path::new("configs/fast.toml")), &[])
        .map(|c| c.sac)
        .unwrap_or_else(|_| SacConfig {
            hidden_units: 64,
            batch_size: 128,
            ..paper.clone()
        });
    let fast = SacConfig { device, ..fast };
    let mut out = Vec::new();
    for (name, sc) in [("paper", paper), ("fast", fast)] {
        for algo in [SacAlgo::SacV1, SacAlgo::SacV2] {
            let label = format!(
                "{name} {}x{} / {} {algo:?}",
                sc.hidden_layers, sc.hidden_units, sc.batch_size
            );
            out.push((label, SacConfig { algo, ..sc.clone() }));
        }
    }
    out
}

/// The 512x512 GEMM in its three layouts: (layout, ms, GFLOP/s).
fn gemm_rows(dev: &Device) -> Vec<(String, f64, f64)> {
    let dev = dev.clone().inner();
    // Seeded random operands (constant ones let a lazy GPU backend skip the work).
    let mut rng = rng_for(1, 9, 1);
    let mut operand = || {
        let v: Vec<f32> = (0..512 * 512)
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        Tensor::<2>::from_data(burn::tensor::TensorData::new(v, [512, 512]), &dev)
    };
    let (a, b) = (operand(), operand());
    // Forward passes multiply A B; backward passes A^T B (weight gradients) and A B^T (input
    // gradients), which the GEMM reads through strided views.
    type Gemm = fn(&Tensor<2>, &Tensor<2>) -> Tensor<2>;
    let layouts: [(&str, Gemm); 3] = [
        ("A B", |a, b| a.clone().matmul(b.clone())),
        ("A^T B", |a, b| a.clone().transpose().matmul(b.clone())),
        ("A B^T", |a, b| a.clone().matmul(b.clone().transpose())),
    ];
    layouts
        .iter()
        .map(|(label, f)| {
            // A new left operand each time (an added scalar, negligible next to the GEMM), so
            // that no backend can hand back a result it computed before.
            let us = median_us(50, |i| {
                let ai = a.clone().add_scalar(i as f32 * 1e-3);
                let c = f(&ai, &b).into_data();
                let _ = dev.sync();
                black_box(c.as_slice::<f32>().map(|v| v[0]).unwrap_or(0.0));
            });
            (
                label.to_string(),
                us / 1e3,
                2.0 * 512f64.powi(3) / (us * 1e3),
            )
        })
        .collect()
}

/// One control step of SAC-PID with `agent`'s policy (vision + policy + dual PID) and
/// vision alone, median us, on 32 frames along `track`.
fn control_step(cfg: &Config, agent: &Agent, track: &Arc<Track>) -> (f64, f64) {
    let r = Renderer::new(track, &cfg.camera);
    let frames: Vec<_> = (0..32)
        .map(|i| r.render(&track.pose_at(i as f64 * track.main.length / 32.0, 0.02, 0.03)))
        .collect();
    let mut pipe = Pipeline::new(r.calib, &cfg.vision);
    let paper_agent = agent;
    let mut ctrl = crate::sac::SacPid::new(
        "bench".into(),
        &paper_agent.policy,
        &paper_agent.cfg,
        &cfg.control,
    );
    let control_step_us = median_us(2000, |i| {
        let p = pipe.process(&frames[i % 32], 0.3, 0.1);
        black_box(ctrl.step(p.state.as_ref()));
    });
    let vision_us = median_us(2000, |i| {
        black_box(pipe.process(&frames[i % 32], 0.3, 0.1));
    });
    (control_step_us, vision_us)
}

/// One round of every measurement.
fn round(
    cfg: &Config,
    agents: &mut [(String, SacConfig, Agent)],
    replay: &Replay,
) -> Result<TrainBench> {
    let dev = agents[0].2.device.clone();
    let gemm = gemm_rows(&dev);
    let track = Arc::new(Track::load("path4")?);
    let (control_step_us, vision_us) = control_step(cfg, &agents[0].2, &track);
    // The part of an update that does not scale with the batch: the same 2x512 nets at
    // batch 8 leave Adam on ~0.8 M parameters, per-op dispatch and autodiff bookkeeping.
    let update_batch8_ms = update_ms(&mut agents[0].2, replay, 8, 20, cfg.seed);
    let mut rng = rng_for(cfg.seed, 9, 0);
    let mut batch = Batch::default();
    let bdev = dev;
    let replay_upload_us = median_us(200, |_| {
        replay.sample(512, &mut rng, &mut batch);
        black_box(BatchTensors::upload(&batch, &bdev));
    });
    let mut rows = Vec::new();
    for (label, sc, agent) in agents.iter_mut() {
        let ms = update_ms(agent, replay, sc.batch_size, 20, cfg.seed);
        let mut rng = rng_for(cfg.seed, 7, 1);
        let obs = [0.1f32; OBS];
        let act = median_us(500, |_| {
            black_box(agent.act(&obs, true, &mut rng));
        });
        let (env_sps, train_sps) = env_rates(cfg, &track, agent, replay);
        rows.push(UpdateRow {
            label: label.clone(),
            hidden_layers: sc.hidden_layers,
            hidden_units: sc.hidden_units,
            batch: sc.batch_size,
            algo: format!("{:?}", sc.algo),
            update_ms: ms,
            updates_per_s: 1e3 / ms,
            policy_act_us: act,
            env_steps_per_s: env_sps,
            train_steps_per_s: train_sps,
        });
    }
    Ok(TrainBench {
        cpu: cpu_name(),
        backend: crate::sac::backend::describe(cfg.sac.device),
        threads: rayon::current_num_threads(),
        repeat: 1,
        gemm,
        control_step_us,
        vision_us,
        update_batch8_ms,
        replay_upload_us,
        rows,
    })
}

/// The medians of `rounds`, field by field.
fn combine(rounds: Vec<TrainBench>) -> TrainBench {
    let m = |f: &dyn Fn(&TrainBench) -> f64| median(&rounds.iter().map(f).collect::<Vec<_>>());
    let mut out = rounds[0].clone();
    out.repeat = rounds.len();
    for (k, g) in out.gemm.iter_mut().enumerate() {
        g.1 = m(&|r| r.gemm[k].1);
        g.2 = m(&|r| r.gemm[k].2);
    }
    out.control_step_us = m(&|r| r.control_step_us);
    out.vision_us = m(&|r| r.vision_us);
    out.update_batch8_ms = m(&|r| r.update_batch8_ms);
    out.replay_upload_us = m(&|r| r.replay_upload_us);
    for (k, row) in out.rows.iter_mut().enumerate() {
        row.update_ms = m(&|r| r.rows[k].update_ms);
        row.updates_per_s = 1e3 / row.update_ms;
        row.policy_act_us = m(&|r| r.rows[k].policy_act_us);
        row.env_steps_per_s = m(&|r| r.rows[k].env_steps_per_s);
        row.train_steps_per_s = m(&|r| r.rows[k].train_steps_per_s);
    }
    out
}

/// Measure `repeat` interleaved rounds.
pub fn measure(cfg: &Config, repeat: usize) -> Result<TrainBench> {
    let mut rng = rng_for(cfg.seed, 7, 0);
    let replay = Replay::random(20_000, &mut rng);
    let dev = crate::sac::backend::training_device(cfg.sac.device)?;
    let mut agents: Vec<(String, SacConfig, Agent)> = configs(cfg.sac.device)
        .into_iter()
        .map(|(l, sc)| {
            let a = Agent::new(&sc, cfg.seed).to_device(&dev);
            (l, sc, a)
        })
        .collect();
    let rounds = crate::sac::backend::in_pool(|| {
        (0..repeat.max(1))
            .map(|_| round(cfg, &mut agents, &replay))
            .collect::<Result<Vec<_>>>()
    })?;
    Ok(combine(rounds))
}

pub fn print(b: &TrainBench) {
    println!(
        "sacpid bench train ({}; updates on {}, {} CPU threads; medians of {} interleaved round(s))",
        b.cpu, b.backend, b.threads, b.repeat
    );
    for (label, ms, gf) in &b.gemm {
        println!("raw GEMM 512x512x512 {label:<6}: {ms:.2} ms = {gf:.0} GFLOP/s");
    }
    println!("vision frame -> state: {:.1} us", b.vision_us);
    println!(
        "control step, vision + 2x512 policy + dual PID: {:.1} us",
        b.control_step_us
    );
    println!(
        "paper 2x512 SacV1 update at batch 8 (Adam, per-op and autodiff overhead): {:.2} ms",
        b.update_batch8_ms
    );
    println!(
        "replay sample + upload, batch 512: {:.0} us",
        b.replay_upload_us
    );
    println!(
        "{:<30} {:>10} {:>10} {:>14} {:>14} {:>14}",
        "network / batch",
        "update ms",
        "updates/s",
        "policy act us",
        "env steps/s",
        "train steps/s"
    );
    for r in &b.rows {
        println!(
            "{:<30} {:>10.2} {:>10.1} {:>14.1} {:>14.0} {:>14.0}",
            r.label,
            r.update_ms,
            r.updates_per_s,
            r.policy_act_us,
            r.env_steps_per_s,
            r.train_steps_per_s
        );
    }
}

/// Median ms of a paper-size (2x512, batch 512) SAC-v1 update over `n` updates, on a fresh
/// agent (for `bench compare-torch`).
pub fn paper_update_ms(seed: u64, n: usize) -> f64 {
    let sc = SacConfig::default();
    let mut agent = Agent::new(&sc, seed);
    let mut rng = rng_for(seed, 7, 0);
    let replay = Replay::random(20_000, &mut rng);
    crate::sac::backend::in_pool(|| update_ms(&mut agent, &replay, sc.batch_size, n, seed))
}
