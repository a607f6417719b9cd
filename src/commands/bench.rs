//! `sacpid bench`: a table of per-stage timings and the closed-loop throughput
//! (render + vision + controller + sim) on one core, measured on path4.

use crate::config::Config;
use crate::control::{Controller, DualPid, FixedPid, FuzzyPid};
use crate::env::Env;
use crate::sim::{Renderer, World};
use crate::track::Track;
use crate::vision::Pipeline;
use anyhow::Result;
use burn::tensor::Tensor;
use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

/// Median of per-call wall times (microseconds) of `f` over `n` calls after a warm-up.
fn median_us(n: usize, mut f: impl FnMut(usize)) -> f64 {
    for i in 0..n / 10 {
        f(i);
    }
    let mut t: Vec<f64> = (0..n)
        .map(|i| {
            let t0 = Instant::now();
            f(i);
            t0.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    t.sort_by(|a, b| a.partial_cmp(b).unwrap());
    t[n / 2]
}

/// Closed-loop steps per second of `ctrl` over `steps` control periods.
fn closed_loop(cfg: &Config, track: Arc<Track>, ctrl: &mut dyn Controller, steps: usize) -> f64 {
    let mut env = Env::new(cfg, track);
    let mut seed = 0;
    let mut state = env.reset(seed);
    ctrl.reset();
    let t0 = Instant::now();
    for _ in 0..steps {
        let out = ctrl.step(state.as_ref());
        let st = env.step(out.v, out.w);
        state = st.state;
        if st.done || st.truncated {
            seed += 1;
            ctrl.reset();
            state = env.reset(seed);
        }
    }
    steps as f64 / t0.elapsed().as_secs_f64()
}

pub fn closed_loop_table(cfg: &Config) -> Result<()> {
    let track = Arc::new(Track::load("path4")?);
    let r = Renderer::new(&track, &cfg.camera);
    let poses: Vec<_> = (0..64)
        .map(|i| track.pose_at(i as f64 * track.main.length / 64.0, 0.02, 0.03))
        .collect();
    let frames: Vec<_> = poses.iter().map(|p| r.render(p)).collect();
    let mut img = r.blank();
    let render = median_us(3000, |i| r.render_into(black_box(&poses[i % 64]), &mut img));
    let mut pipe = Pipeline::new(r.calib, &cfg.vision);
    let vision = median_us(3000, |i| {
        black_box(pipe.process(&frames[i % 64], 0.3, 0.1));
    });
    let mut world = World::new(&track, &cfg.sim, &cfg.robot);
    let sim = median_us(3000, |i| {
        if i % 500 == 0 {
            world.reset(&track, track.start);
        }
        black_box(world.step(&track, 0.3, 0.05));
    });
    let states: Vec<_> = frames
        .iter()
        .filter_map(|f| pipe.process(f, 0.3, 0.1).state)
        .collect();
    let mut fz = FuzzyPid::new(&cfg.control);
    let fuzzy = median_us(20000, |i| {
        black_box(fz.step(Some(&states[i % states.len()])));
    });
    let mut dual = DualPid::new(&cfg.control);
    let k = [2.5, 0.35, 0.3, 0.05, 0.02, 0.0];
    let t0 = Instant::now();
    let n = 1_000_000;
    for i in 0..n {
        black_box(dual.step(black_box(0.001 * (i % 100) as f64), 0.01, &k));
    }
    let dual_us = t0.elapsed().as_secs_f64() * 1e6 / n as f64;
    let pid_sps = closed_loop(cfg, track.clone(), &mut FixedPid::new(&cfg.control), 5000);
    let fuzzy_sps = closed_loop(cfg, track.clone(), &mut FuzzyPid::new(&cfg.control), 5000);
    println!("sacpid bench (path4, one thread; medians)");
    println!("{:<40} {:>12}", "stage", "time");
    println!(
        "{:<40} {:>9.1} us",
        format!(
            "render 128x72, {}x{} supersampling",
            cfg.camera.supersample, cfg.camera.supersample
        ),
        render
    );
    println!(
        "{:<40} {:>9.1} us",
        "vision frame -> state (both views)", vision
    );
    println!(
        "{:<40} {:>9.1} us",
        "sim control period (physics + truth)", sim
    );
    println!(
        "{:<40} {:>9.2} us",
        "fuzzy PID step (2 Mamdani + dual PID)", fuzzy
    );
    println!("{:<40} {:>9.3} us", "dual PID step (mean)", dual_us);
    println!("{:<40} {:>9.0} steps/s", "closed loop, fixed PID", pid_sps);
    println!(
        "{:<40} {:>9.0} steps/s",
        "closed loop, fuzzy PID", fuzzy_sps
    );
    Ok(())
}

/// Mean milliseconds of one gradient update for `cfg`'s network and batch (20 updates after
/// 3 warm-up ones), with the agent and the random replay it used.
fn update_ms(
    cfg: &crate::config::SacConfig,
    seed: u64,
) -> (f64, (crate::sac::agent::Agent, crate::sac::replay::Replay)) {
    use crate::sac::agent::{Agent, rng_for};
    use crate::sac::replay::{Batch, Replay};
    let mut agent = Agent::new(cfg, seed);
    let mut rng = rng_for(seed, 7, 0);
    let replay = Replay::random(20_000, &mut rng);
    let mut batch = Batch::default();
    for _ in 0..3 {
        replay.sample(cfg.batch_size, &mut rng, &mut batch);
        agent.update(&batch);
    }
    let n = 20;
    let t0 = Instant::now();
    for _ in 0..n {
        replay.sample(cfg.batch_size, &mut rng, &mut batch);
        black_box(agent.update(&batch));
    }
    (t0.elapsed().as_secs_f64() * 1e3 / n as f64, (agent, replay))
}

/// One row of the table for `cfg`'s network and batch: update ms, single-state policy
/// inference us, env steps/s with the policy acting, training steps/s (env step + update).
fn update_rate(
    cfg: &crate::config::SacConfig,
    seed: u64,
    run_cfg: &Config,
    track: &Arc<Track>,
) -> (f64, f64, f64, f64) {
    use crate::sac::agent::rng_for;
    use crate::sac::replay::OBS;
    let (ms, (mut agent, replay)) = update_ms(cfg, seed);
    let mut rng = rng_for(seed, 7, 1);
    let obs = [0.1f32; OBS];
    let infer = median_us(500, |_| {
        black_box(agent.act(&obs, true, &mut rng));
    });
    let (acting, training) = env_rates(run_cfg, track, &mut agent, &replay);
    (ms, infer, acting, training)
}

/// Environment steps per second with `agent`'s stochastic policy choosing the gains, without
/// and with one gradient update per step (a training step), on path4.
fn env_rates(
    cfg: &Config,
    track: &Arc<Track>,
    agent: &mut crate::sac::agent::Agent,
    replay: &crate::sac::replay::Replay,
) -> (f64, f64) {
    use crate::sac::agent::rng_for;
    use crate::sac::controller::gains_from_action;
    use crate::sac::replay::Batch;
    let mut env = Env::new(cfg, track.clone());
    let mut pid = DualPid::new(&cfg.control);
    let mut rng = rng_for(cfg.seed, 8, 0);
    let mut batch = Batch::default();
    let mut state = env.reset(cfg.seed);
    let mut run = |steps: usize, learn: bool, agent: &mut crate::sac::agent::Agent| {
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

pub fn train_table(cfg: &Config) -> Result<()> {
    let paper = crate::config::SacConfig::default();
    let fast = crate::config::Config::load(Some(std::path::Path::new("configs/fast.toml")), &[])
        .map(|c| c.sac)
        .unwrap_or_else(|_| crate::config::SacConfig {
            hidden_units: 64,
            batch_size: 128,
            ..paper.clone()
        });
    // Where the time goes: one raw 512 x 512 x 512 GEMM on the same backend.
    let dev = crate::sac::backend::device().inner();
    let a = Tensor::<2>::ones([512, 512], &dev);
    let b = Tensor::<2>::ones([512, 512], &dev);
    // Forward passes multiply A B; backward passes A^T B (weight gradients) and A B^T (input
    // gradients), which the GEMM reads through strided views.
    type Gemm = fn(&Tensor<2>, &Tensor<2>) -> Tensor<2>;
    let layouts: [(&str, Gemm); 3] = [
        ("A B", |a, b| a.clone().matmul(b.clone())),
        ("A^T B", |a, b| a.clone().transpose().matmul(b.clone())),
        ("A B^T", |a, b| a.clone().matmul(b.clone().transpose())),
    ];
    for (label, f) in layouts {
        let gemm = median_us(50, |_| {
            black_box(f(&a, &b).into_data());
        });
        println!(
            "raw GEMM 512x512x512 {label:<6} ({}): {:.2} ms = {:.0} GFLOP/s",
            crate::sac::backend::NAME,
            gemm / 1e3,
            2.0 * 512f64.powi(3) / (gemm * 1e3)
        );
    }
    // One control step of SAC-PID with the paper's policy: vision + 2x512 policy + dual PID.
    {
        use crate::control::Controller;
        let track = Track::load("path4")?;
        let r = Renderer::new(&track, &cfg.camera);
        let frames: Vec<_> = (0..32)
            .map(|i| r.render(&track.pose_at(i as f64 * track.main.length / 32.0, 0.02, 0.03)))
            .collect();
        let mut pipe = Pipeline::new(r.calib, &cfg.vision);
        let agent = crate::sac::agent::Agent::new(&crate::config::SacConfig::default(), cfg.seed);
        let mut ctrl = crate::sac::controller::SacPid::new(
            "bench".into(),
            &agent.policy,
            &agent.cfg,
            &cfg.control,
        );
        let step = median_us(2000, |i| {
            let p = pipe.process(&frames[i % 32], 0.3, 0.1);
            black_box(ctrl.step(p.state.as_ref()));
        });
        println!("control step, vision + 2x512 policy + dual PID: {step:.1} us (median)");
    }
    // The part of an update that does not scale with the batch: the same 2x512 nets at
    // batch 8 (GEMMs ~1/64 of the work) leave Adam on ~0.8 M parameters, per-op dispatch and
    // autodiff bookkeeping.
    {
        let small = crate::config::SacConfig {
            batch_size: 8,
            ..paper.clone()
        };
        let (ms, _) = update_ms(&small, cfg.seed);
        println!(
            "paper 2x512 SacV1 update at batch 8 (Adam, per-op and autodiff overhead): {ms:.2} ms"
        );
    }
    // The project's own share of an update: sampling a minibatch of 512 from the replay
    // buffer and uploading its five arrays as tensors.
    {
        use crate::sac::agent::{BatchTensors, rng_for};
        use crate::sac::replay::{Batch, Replay};
        let mut rng = rng_for(cfg.seed, 9, 0);
        let replay = Replay::random(200_000, &mut rng);
        let mut batch = Batch::default();
        let dev = crate::sac::backend::device();
        let us = median_us(200, |_| {
            replay.sample(paper.batch_size, &mut rng, &mut batch);
            black_box(BatchTensors::upload(&batch, &dev));
        });
        println!(
            "replay sample + upload, batch 512 (the project's share of an update): {us:.0} us"
        );
    }
    println!(
        "sacpid bench train (burn {} CPU backend, one process; env steps on path4 with the \
         stochastic policy choosing gains, train steps = env step + one update)",
        crate::sac::backend::NAME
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
    let track = Arc::new(Track::load("path4")?);
    for (label, sc) in [
        (
            format!(
                "paper {}x{} / {}",
                sc_layers(&paper),
                paper.hidden_units,
                paper.batch_size
            ),
            paper.clone(),
        ),
        (
            format!(
                "fast {}x{} / {}",
                sc_layers(&fast),
                fast.hidden_units,
                fast.batch_size
            ),
            fast.clone(),
        ),
    ] {
        for algo in [crate::config::SacAlgo::SacV1, crate::config::SacAlgo::SacV2] {
            let sc = crate::config::SacConfig { algo, ..sc.clone() };
            let (ms, infer, acting, training) = update_rate(&sc, cfg.seed, cfg, &track);
            println!(
                "{:<30} {:>10.2} {:>10.1} {:>14.1} {:>14.0} {:>14.0}",
                format!("{label} {algo:?}"),
                ms,
                1e3 / ms,
                infer,
                acting,
                training
            );
        }
    }
    Ok(())
}

fn sc_layers(c: &crate::config::SacConfig) -> usize {
    c.hidden_layers
}
