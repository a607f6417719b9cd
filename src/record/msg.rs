//! The messages of a recording, as serde types shared by the writer and the reader.

use serde::{Deserialize, Serialize};

/// Topic names (documented in the README; a frames-only recording from a robot needs
/// [`CAMERA`] and, optionally, [`VELOCITY`]).
pub const CAMERA: &str = "/camera/image";
pub const TOP_VIEW: &str = "/vision/top_view";
pub const TF: &str = "/tf";
pub const POSE: &str = "/robot/pose";
pub const STEP: &str = "/sacpid/step";
pub const EPISODE: &str = "/sacpid/episode";
pub const TRACK: &str = "/track";
pub const VELOCITY: &str = "/robot/velocity";
/// Name of the metadata record with the resolved config and the controller.
pub const METADATA: &str = "sacpid";

/// Foxglove time.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Time {
    pub sec: u32,
    pub nsec: u32,
}

impl Time {
    /// From seconds (non-negative).
    pub fn from_secs(t: f64) -> Self {
        Self::from_nanos(nanos(t))
    }
    pub fn from_nanos(ns: u64) -> Self {
        Self {
            sec: (ns / 1_000_000_000) as u32,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// Simulated seconds to MCAP log time, ns.
pub fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

/// Forward speed and yaw rate.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Default)]
pub struct Velocity {
    /// m/s
    pub v_x: f64,
    /// rad/s
    pub v_w: f64,
}

/// The command sent.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Default)]
pub struct Command {
    /// m/s
    pub v_x: f64,
    /// rad/s
    pub w: f64,
}

/// P, I and D increments, rad/s.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Default)]
pub struct Terms {
    pub p: f64,
    pub i: f64,
    pub d: f64,
}

/// Ground-truth pose (simulated recordings only).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Pose2 {
    /// m
    pub x: f64,
    pub y: f64,
    /// rad
    pub theta: f64,
}

/// `/sacpid/step`: one control period. The frame on `/camera/image` with the same log time
/// is the one `state` was computed from; `command` is what the controller answered to it;
/// `reward` and `status` are the environment's answer to that command.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct StepMsg {
    pub episode: u32,
    pub step: u32,
    /// Simulated time of the frame, s.
    pub t: f64,
    /// None when the line is lost.
    pub state: Option<[f32; 13]>,
    /// Odometry the vision pipeline was given.
    pub measured: Velocity,
    pub gains: [f64; 6],
    pub main: Terms,
    pub aux: Terms,
    pub command: Command,
    pub reward: Option<f64>,
    pub status: Option<String>,
    pub pose: Option<Pose2>,
    /// m
    pub offset: Option<f64>,
}

impl StepMsg {
    /// The step message of the controller's answer `out` to `state` (computed from a frame
    /// at simulated time `t`, s, with odometry `measured`); reward, status and ground truth
    /// left empty for the caller that has them.
    pub fn from_output(
        episode: u32,
        step: u32,
        t: f64,
        measured: Velocity,
        state: Option<&crate::vision::State>,
        out: &crate::control::Output,
    ) -> Self {
        Self {
            episode,
            step,
            t,
            state: state.map(|s| s.0),
            measured,
            gains: out.gains,
            main: (&out.main).into(),
            aux: (&out.aux).into(),
            command: Command {
                v_x: out.v,
                w: out.w,
            },
            reward: None,
            status: None,
            pose: None,
            offset: None,
        }
    }
}

/// `/sacpid/episode`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct EpisodeMsg {
    pub episode: u32,
    /// "start", "end", or "interrupted" (Ctrl-C: the episode was cut).
    pub event: String,
    pub path: String,
    pub controller: String,
    pub seed: u64,
    pub metrics: Option<serde_json::Value>,
}

/// `foxglove.CompressedImage`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CompressedImage {
    pub timestamp: Time,
    pub frame_id: String,
    /// base64 of the encoded image.
    pub data: String,
    pub format: String,
}

impl From<&crate::control::pid::PidTerms> for Terms {
    fn from(t: &crate::control::pid::PidTerms) -> Self {
        Self {
            p: t.p,
            i: t.i,
            d: t.d,
        }
    }
}
