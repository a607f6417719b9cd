//! The environment seam: world + camera + vision + reward, one control period per `step`.
//!
//! `reset(seed)` puts the robot at the start (with seeded jitter when enabled) and returns the
//! first state; `step(v, w)` applies a command and returns [`Step`] { state, reward, done,
//! info }. Controllers and the agent see only [`State`]s and rewards, never rapier types or
//! ground truth (the truth in `info` is for logs and metrics). The lower PID lives in the
//! controller, not here, so baselines and SAC-PID drive the same environment.

use crate::config::Config;
use crate::sim::{Renderer, Status, Truth, World, truth};
use crate::track::Track;
use crate::vision::{Pipeline, State};
use image::RgbImage;
use rand::{Rng, SeedableRng, rngs::StdRng};
use std::sync::Arc;
use std::time::Instant;

/// What one step returns besides the state.
#[derive(Debug, Clone, Copy)]
pub struct Info {
    pub truth: Truth,
    /// Episode outcome so far (OffLine also when vision lost the line too long).
    pub status: Status,
    /// Frames in a row without a line.
    pub lost_frames: u32,
    /// Wall time of the vision pipeline this step, microseconds.
    pub vision_us: f64,
}

/// Result of one control period.
#[derive(Debug, Clone, Copy)]
pub struct Step {
    /// None when the line is lost this frame.
    pub state: Option<State>,
    pub reward: f64,
    /// Goal or off the line: a real end (no bootstrapping through it).
    pub done: bool,
    /// Time limit: the episode is cut, the state is not terminal.
    pub truncated: bool,
    pub info: Info,
}

/// One robot on one track.
pub struct Env {
    cfg: Config,
    track: Arc<Track>,
    world: World,
    renderer: Renderer,
    pipe: Pipeline,
    frame: RgbImage,
    rng: StdRng,
    x4_hist: [f64; 3],
    lost: u32,
    /// This episode's frames with a junction 0.35-1.4 m ahead and a line seen, and those
    /// of them where x4 was more than 0.2 from the main loop's (the branch followed).
    forks: (usize, usize),
    /// Whether to count `forks` (evaluation; training and benchmarks skip the ground-truth
    /// projection it costs).
    count_forks: bool,
}

/// A frame is at a fork when a junction of the main loop lies this far ahead (m), as in
/// `vision-eval`'s fork capture.
const FORK_AHEAD: (f64, f64) = (0.35, 1.4);
/// x4 further than this from the main loop's, at a fork: the branch is being read.
const CAPTURED_X4: f64 = 0.2;

impl Env {
    pub fn new(cfg: &Config, track: Arc<Track>) -> Self {
        let renderer = Renderer::new(&track, &cfg.camera);
        let pipe =
            Pipeline::new(renderer.calib, &cfg.vision).with_frame_period(cfg.sim.control_period);
        Self {
            world: World::new(&track, &cfg.sim, &cfg.robot),
            frame: renderer.blank(),
            renderer,
            pipe,
            cfg: cfg.clone(),
            track,
            rng: StdRng::seed_from_u64(cfg.seed),
            x4_hist: [0.0; 3],
            lost: 0,
            forks: (0, 0),
            count_forks: false,
        }
    }

    pub fn track(&self) -> &Track {
        &self.track
    }

    pub fn track_arc(&self) -> Arc<Track> {
        self.track.clone()
    }

    /// Ground truth now (for logs: what the last frame was rendered at).
    pub fn truth(&self) -> &Truth {
        self.world.truth()
    }

    /// The last rendered frame.
    pub fn frame(&self) -> &RgbImage {
        &self.frame
    }

    /// The vision pipeline (for debug output of the last frame).
    pub fn pipeline(&self) -> &Pipeline {
        &self.pipe
    }

    /// Start an episode at the track's start; returns the first state (None if the line is
    /// not in view).
    pub fn reset(&mut self, seed: u64) -> Option<State> {
        self.reset_from(seed, self.track.start_s())
    }

    /// Replace the robot's dynamics (per-episode randomisation while training); takes effect
    /// at once, so call it before [`Env::reset`].
    pub fn set_robot(&mut self, robot: &crate::config::RobotConfig) {
        self.cfg.robot = robot.clone();
        self.world = World::new(&self.track, &self.cfg.sim, robot);
    }

    /// Start an episode at arc length `s0` of the main loop (the goal is one lap from there).
    pub fn reset_from(&mut self, seed: u64, s0: f64) -> Option<State> {
        self.rng = StdRng::seed_from_u64(seed);
        let j = &self.cfg.sim.start_jitter;
        let (off, hd) = if j.enabled {
            (
                self.rng.random_range(-j.lateral..=j.lateral),
                self.rng
                    .random_range(-j.heading_deg..=j.heading_deg)
                    .to_radians(),
            )
        } else {
            (0.0, 0.0)
        };
        let pose = self.track.pose_at(s0, off, hd);
        self.world.reset(&self.track, pose);
        self.pipe.reset();
        self.lost = 0;
        self.x4_hist = [0.0; 3];
        self.forks = (0, 0);
        self.observe().0
    }

    fn observe(&mut self) -> (Option<State>, f64) {
        let truth = *self.world.truth();
        self.renderer
            .render_random(&truth.pose, &mut self.frame, &mut self.rng);
        let t0 = Instant::now();
        let p = self
            .pipe
            .process(&self.frame, truth.twist.vx, truth.twist.w);
        let us = t0.elapsed().as_secs_f64() * 1e6;
        if self.count_forks {
            self.count_fork(&truth, &p);
        }
        (p.state, us)
    }

    /// Fork capture, from the ground truth: at a fork frame, whether x4 reads the main loop.
    fn count_fork(&mut self, now: &Truth, p: &crate::vision::Perception) {
        let Some(state) = p.state else { return };
        let at_fork = truth::junction_ahead(&self.track, now.s, FORK_AHEAD.1)
            .is_some_and(|d| d >= FORK_AHEAD.0);
        if !at_fork {
            return;
        }
        let calib = &self.renderer.calib;
        if let Some(x4) = truth::x_at_row(&self.track, &now.pose, now.s, calib, p.rows[3]) {
            self.forks.0 += 1;
            self.forks.1 += usize::from((state.x4() - x4).abs() > CAPTURED_X4);
        }
    }

    /// Count fork capture from now on ([`Env::fork_capture`]).
    pub fn count_forks(&mut self, on: bool) {
        self.count_forks = on;
    }

    /// This episode's fork frames and how many of them read the branch (0, 0 unless
    /// [`Env::count_forks`] is on).
    pub fn fork_capture(&self) -> (usize, usize) {
        self.forks
    }

    /// One control period with command v (m/s), w (rad/s).
    pub fn step(&mut self, v: f64, w: f64) -> Step {
        let before = self.world.truth().distance;
        let truth = self.world.step(&self.track, v, w);
        let (state, vision_us) = self.observe();
        match state {
            Some(s) => {
                self.lost = 0;
                self.x4_hist = [s.x4().abs(), self.x4_hist[0], self.x4_hist[1]];
            }
            None => {
                self.lost += 1;
                self.x4_hist = [1.0, self.x4_hist[0], self.x4_hist[1]];
            }
        }
        let mut status = truth.status;
        if status == Status::Running && self.lost > self.cfg.control.lost_frames {
            status = Status::OffLine;
        }
        let reward = self.reward(status, &truth, truth.distance - before);
        Step {
            state,
            reward,
            done: matches!(status, Status::Goal | Status::OffLine),
            truncated: status == Status::Timeout,
            info: Info {
                truth,
                status,
                lost_frames: self.lost,
                vision_us,
            },
        }
    }

    /// The paper's r(t) (section 3.1): terminal bonus/penalty with the episode's distance and
    /// average velocity, otherwise the stability term on |x4| at t, t-1, t-2.
    fn reward(&self, status: Status, truth: &Truth, step_distance: f64) -> f64 {
        let r = &self.cfg.reward;
        let episode = r.zeta_s * truth.distance + r.zeta_v * truth.average_velocity();
        match status {
            Status::Goal => episode + r.g,
            Status::OffLine => episode - r.g,
            Status::Running | Status::Timeout => {
                let e = &self.x4_hist;
                let stab =
                    r.zeta_r / (1.0 + r.beta[0] * e[0] + r.beta[1] * e[1] + r.beta[2] * e[2]);
                if r.per_metre {
                    let nominal = self.cfg.control.b_x * self.cfg.sim.control_period;
                    stab * step_distance / nominal.max(1e-9)
                } else {
                    stab
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{Controller, FixedPid};

    #[test]
    fn reward_has_the_papers_three_cases() {
        let cfg = Config::default();
        let track = Arc::new(Track::load("path1").unwrap());
        let mut env = Env::new(&cfg, track);
        let mut ctrl = FixedPid::new(&cfg.control);
        let mut state = env.reset(1);
        loop {
            let out = ctrl.step(state.as_ref());
            let st = env.step(out.v, out.w);
            let t = st.info.truth;
            if st.done {
                // Goal: zeta_s s(w) + zeta_v v(w) + g.
                assert_eq!(st.info.status, Status::Goal);
                let expect = 0.3 * t.distance + 0.2 * t.distance / t.time + 20.0;
                assert!(
                    (st.reward - expect).abs() < 1e-9,
                    "{} vs {expect}",
                    st.reward
                );
                break;
            }
            // Otherwise: zeta_r / (1 + 0.7 e_t + 0.2 e_t-1 + 0.1 e_t-2), in (0.25, 0.5].
            assert!(st.reward > 0.25 && st.reward <= 0.5, "{}", st.reward);
            state = st.state;
        }
        // Driven off the line: the penalty case.
        env.reset(2);
        let st = loop {
            let st = env.step(0.3, 1.5);
            if st.done {
                break st;
            }
        };
        assert_eq!(st.info.status, Status::OffLine);
        let t = st.info.truth;
        let expect = 0.3 * t.distance + 0.2 * t.distance / t.time - 20.0;
        assert!((st.reward - expect).abs() < 1e-9);
    }

    #[test]
    fn per_metre_reward_pays_nothing_for_standing_still() {
        let mut cfg = Config::default();
        cfg.reward.per_metre = true;
        let mut env = Env::new(&cfg, Arc::new(Track::load("path1").unwrap()));
        env.reset(1);
        assert_eq!(env.step(0.0, 0.0).reward, 0.0);
    }
}
