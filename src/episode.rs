//! Episode runner: one controller, one lap attempt, with its metrics (and optionally the
//! per-step trace for plots and logs).

use crate::control::{Controller, Output};
use crate::env::{Env, Step};
use crate::sim::Status;
use crate::vision::State;
use serde::Serialize;
use std::time::Instant;

/// One row of the per-step trace.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct TraceRow {
    /// s
    pub t: f64,
    /// Robot position, m.
    pub x: f64,
    pub y: f64,
    /// Vision x4 (None when lost).
    pub x4: Option<f64>,
    /// Ground-truth lateral offset from the main loop, m.
    pub offset: f64,
    /// Command, m/s and rad/s.
    pub v: f64,
    pub w: f64,
    pub gains: [f64; 6],
    pub reward: f64,
}

/// Metrics of one episode.
#[derive(Debug, Clone, Serialize)]
pub struct EpisodeMetrics {
    pub seed: u64,
    pub status: Status,
    pub success: bool,
    pub steps: usize,
    /// Simulated time, s (the lap time on success).
    pub time: f64,
    /// Distance driven, m.
    pub distance: f64,
    /// Average velocity, m/s.
    pub velocity: f64,
    pub x4_abs_mean: f64,
    pub x4_abs_max: f64,
    /// Sum of rewards.
    pub ret: f64,
    /// Mean wall time of vision + controller per step, microseconds.
    pub iteration_us: f64,
    /// Frames at a fork (a junction 0.35-1.4 m ahead, the line seen), and those of them
    /// where x4 read the branch (more than 0.2 from the main loop's x4).
    pub fork_frames: usize,
    pub fork_captured: usize,
}

/// Watches episodes step by step (recordings). With an observer attached, Ctrl-C (when the
/// command installed [`crate::interrupt`]) cuts the episode at the next step.
pub trait Observer {
    /// An episode starts: `env.frame()` is its first frame.
    fn start(&mut self, env: &Env, seed: u64);
    /// A control period begins: `env.frame()` is the frame the controller is about to answer
    /// (`sim-robot` sends it to the robot process here).
    fn frame(&mut self, _env: &Env) {}
    /// The controller answered `out` to `state`, computed from `env.frame()`.
    fn act(&mut self, env: &Env, state: Option<&State>, out: &Output);
    /// The environment's answer to that command.
    fn outcome(&mut self, step: &Step);
    /// The episode ended (None: cut by Ctrl-C).
    fn end(&mut self, metrics: Option<&EpisodeMetrics>);
}

/// `episodes` seeded episodes of `ctrl` on `track` (seeds `seed`, `seed + 1`, ...: the same for
/// every controller, so rows of one table drive the same start poses); the traces of the
/// first `keep_traces` episodes are kept. `on_episode` runs after each (progress bars);
/// `obs` watches every step (recordings). Stops early, returning the complete episodes, when
/// Ctrl-C was pressed (with [`crate::interrupt`] installed).
#[allow(clippy::too_many_arguments)]
pub fn run_seeded<'o>(
    cfg: &crate::config::Config,
    track: std::sync::Arc<crate::track::Track>,
    ctrl: &mut dyn Controller,
    episodes: usize,
    seed: u64,
    keep_traces: usize,
    on_episode: &mut dyn FnMut(&EpisodeMetrics),
    mut obs: Option<&mut (dyn Observer + 'o)>,
) -> (Vec<EpisodeMetrics>, Vec<Vec<TraceRow>>) {
    let mut env = Env::new(cfg, track);
    env.count_forks(true);
    let mut metrics = Vec::with_capacity(episodes);
    let mut traces = Vec::new();
    for i in 0..episodes {
        let mut tr = Vec::new();
        let keep = i < keep_traces;
        let m = run(
            &mut env,
            ctrl,
            seed.wrapping_add(i as u64),
            keep.then_some(&mut tr),
            obs.as_deref_mut(),
        );
        // With an observer, Ctrl-C cut this episode short (dropped); without one it ran to
        // its end (kept) and the run stops after it.
        let interrupted = crate::interrupt::requested();
        if interrupted && obs.is_some() {
            break;
        }
        if keep {
            traces.push(tr);
        }
        on_episode(&m);
        metrics.push(m);
        if interrupted {
            break;
        }
    }
    (metrics, traces)
}

/// Run one episode of `ctrl` in `env`, seeded; `trace` collects the per-step rows if given.
pub fn run<'o>(
    env: &mut Env,
    ctrl: &mut dyn Controller,
    seed: u64,
    mut trace: Option<&mut Vec<TraceRow>>,
    mut obs: Option<&mut (dyn Observer + 'o)>,
) -> EpisodeMetrics {
    ctrl.reset();
    let mut state = env.reset(seed);
    if let Some(o) = obs.as_deref_mut() {
        o.start(env, seed);
    }
    let (mut steps, mut ret, mut sum_x4, mut max_x4, mut iter_us) = (0usize, 0.0, 0.0, 0.0f64, 0.0);
    loop {
        if let Some(o) = obs.as_deref_mut() {
            o.frame(env);
        }
        let t0 = Instant::now();
        let out = ctrl.step(state.as_ref());
        let ctrl_us = t0.elapsed().as_secs_f64() * 1e6;
        if let Some(o) = obs.as_deref_mut() {
            o.act(env, state.as_ref(), &out);
        }
        let st = env.step(out.v, out.w);
        if let Some(o) = obs.as_deref_mut() {
            o.outcome(&st);
        }
        steps += 1;
        ret += st.reward;
        iter_us += ctrl_us + st.info.vision_us;
        if let Some(s) = &st.state {
            sum_x4 += s.x4().abs();
            max_x4 = max_x4.max(s.x4().abs());
        }
        if let Some(tr) = trace.as_deref_mut() {
            let t = &st.info.truth;
            tr.push(TraceRow {
                t: t.time,
                x: t.pose.x,
                y: t.pose.y,
                x4: st.state.map(|s| s.x4()),
                offset: t.offset,
                v: out.v,
                w: out.w,
                gains: out.gains,
                reward: st.reward,
            });
        }
        state = st.state;
        let cut = obs.is_some() && crate::interrupt::requested();
        if st.done || st.truncated || cut {
            let t = st.info.truth;
            let m = EpisodeMetrics {
                seed,
                status: st.info.status,
                success: st.info.status == Status::Goal,
                steps,
                time: t.time,
                distance: t.distance,
                velocity: t.average_velocity(),
                x4_abs_mean: sum_x4 / steps as f64,
                x4_abs_max: max_x4,
                ret,
                iteration_us: iter_us / steps as f64,
                fork_frames: env.fork_capture().0,
                fork_captured: env.fork_capture().1,
            };
            if let Some(o) = obs.as_deref_mut() {
                o.end((!cut).then_some(&m));
            }
            return m;
        }
    }
}
