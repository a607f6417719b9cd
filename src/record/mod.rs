//! Recordings: MCAP files of episodes that open in Foxglove, and their reader.
//!
//! Topics (JSON messages with jsonschema schemas, zstd chunks; log time = simulated time,
//! with each episode of a file starting 1 s after the previous one ended):
//! - `/camera/image` `foxglove.CompressedImage` (PNG, frame `camera`): the frame the state was
//!   computed from;
//! - `/vision/top_view` `foxglove.CompressedImage` (PNG, grey): the inverse-perspective top view
//!   as vision binarised it (tape white);
//! - `/tf` `foxglove.FrameTransform` (world -> robot) and `/robot/pose` `foxglove.PoseInFrame`;
//! - `/sacpid/step` `sacpid.Step`: state, measured velocities, gains K_t, PID terms, command,
//!   reward, status, ground-truth pose and offset ([`msg::StepMsg`]);
//! - `/sacpid/episode` `sacpid.Episode`: start and end (with the episode's metrics);
//! - `/track` `foxglove.SceneUpdate`: the path's tape as line primitives, once per path;
//! - metadata record `sacpid`: `config` (the resolved TOML), `controller`, `model`, `version`.
//!
//! A frames-only recording (e.g. from a real robot) needs `/camera/image` and, optionally,
//! `/robot/velocity` (`sacpid.Velocity`, m/s and rad/s); `sacpid replay` runs a controller on it.

pub mod items;
pub mod msg;
pub mod reader;
pub mod ros2;
pub mod schema;
pub mod stream;
pub mod writer;

use crate::control::Output;
use crate::env::{Env, Step};
use crate::episode::{EpisodeMetrics, Observer};
use crate::vision::State;
use anyhow::Result;
use msg::{EpisodeMsg, Pose2, StepMsg, Velocity};
use std::collections::BTreeMap;
use std::path::Path;
pub use writer::{Recorder, StepJob};

/// The metadata of a recording made by `eval`/`compare`/`train`.
pub fn metadata(
    cfg: &crate::config::Config,
    controller: &str,
    model: Option<&str>,
) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("config".into(), cfg.to_toml());
    m.insert("controller".into(), controller.into());
    m.insert("model".into(), model.unwrap_or("").into());
    m.insert("version".into(), env!("CARGO_PKG_VERSION").into());
    m
}

/// Records the episodes it observes (an [`Observer`] for [`crate::episode::run`]).
pub struct EpisodeRecorder {
    rec: Recorder,
    /// Controller label written with each episode.
    controller: String,
    episode: u32,
    step: u32,
    seed: u64,
    path: String,
    /// Log-time offset of the current episode, s.
    offset: f64,
    /// Log time of the last message, s.
    last: f64,
    pending: Option<StepJob>,
    scene_of: Option<String>,
    /// First error of the writer (reported by [`EpisodeRecorder::finish`]).
    error: Option<anyhow::Error>,
}

impl EpisodeRecorder {
    pub fn create(path: &Path, meta: BTreeMap<String, String>, controller: &str) -> Result<Self> {
        Ok(Self {
            rec: Recorder::create(path, meta)?,
            controller: controller.into(),
            episode: 0,
            step: 0,
            seed: 0,
            path: String::new(),
            offset: 0.0,
            last: 0.0,
            pending: None,
            scene_of: None,
            error: None,
        })
    }

    pub fn path(&self) -> &Path {
        self.rec.path()
    }

    fn keep(&mut self, r: Result<()>) {
        if let Err(e) = r {
            self.error.get_or_insert(e);
        }
    }

    /// Close the file (summary written, `.part` renamed); returns its size, bytes.
    pub fn finish(self) -> Result<u64> {
        if let Some(e) = self.error {
            return Err(e);
        }
        self.rec.finish()
    }

    fn event(&mut self, event: &str, metrics: Option<serde_json::Value>) {
        let msg = EpisodeMsg {
            episode: self.episode,
            event: event.into(),
            path: self.path.clone(),
            controller: self.controller.clone(),
            seed: self.seed,
            metrics,
        };
        let t = self.last;
        let r = self.rec.episode(t, msg);
        self.keep(r);
    }
}

impl Observer for EpisodeRecorder {
    fn start(&mut self, env: &Env, seed: u64) {
        self.episode += 1;
        self.step = 0;
        self.seed = seed;
        self.path = env.track().name.clone();
        self.offset = if self.episode == 1 {
            0.0
        } else {
            self.last + 1.0
        };
        self.last = self.offset + env.truth().time;
        if self.scene_of.as_deref() != Some(self.path.as_str()) {
            self.scene_of = Some(self.path.clone());
            let track = env.track_arc();
            let r = self.rec.scene(self.last, track);
            self.keep(r);
        }
        self.event("start", None);
    }

    fn act(&mut self, env: &Env, state: Option<&State>, out: &Output) {
        let truth = env.truth();
        // The top view as vision binarised it (tape white): what the curvature fit saw, and
        // a tenth of the grey view's size in the file.
        let mask = env.pipeline().top_mask();
        let n = mask.width;
        let top: Vec<u8> = mask.data.iter().map(|&b| b * 255).collect();
        self.step += 1;
        self.last = self.offset + truth.time;
        self.pending = Some(StepJob {
            frame: Some(env.frame().clone()),
            top: (top.len() == n * n && n > 0).then_some((top, n as u32)),
            log_t: self.last,
            msg: StepMsg {
                pose: Some(Pose2 {
                    x: truth.pose.x,
                    y: truth.pose.y,
                    theta: truth.pose.theta,
                }),
                offset: Some(truth.offset),
                ..StepMsg::from_output(
                    self.episode,
                    self.step,
                    truth.time,
                    Velocity {
                        v_x: truth.twist.vx,
                        v_w: truth.twist.w,
                    },
                    state,
                    out,
                )
            },
        });
    }

    fn outcome(&mut self, step: &Step) {
        if let Some(mut job) = self.pending.take() {
            job.msg.reward = Some(step.reward);
            job.msg.status = serde_json::to_value(step.info.status)
                .ok()
                .and_then(|v| v.as_str().map(String::from));
            let r = self.rec.step(job);
            self.keep(r);
        }
    }

    fn end(&mut self, m: Option<&EpisodeMetrics>) {
        match m {
            Some(m) => {
                // Without the wall-time field, so that a recording is a pure function of
                // seed, config and code (re-recording unchanged behaviour gives the same bytes).
                let mut v = serde_json::to_value(m).ok();
                if let Some(o) = v.as_mut().and_then(|v| v.as_object_mut()) {
                    o.remove("iteration_us");
                }
                self.event("end", v);
            }
            None => self.event("interrupted", None),
        }
    }
}
