//! The track as data: a closed main loop, open branches, the start pose, the junctions.

use super::polyline::Polyline;

/// A planar pose: position (m) and heading (rad, counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

/// An open line of tape: a fork leaving the loop or a crossing.
#[derive(Debug, Clone)]
pub struct Branch {
    pub name: String,
    pub line: Polyline,
}

/// A whole track.
#[derive(Debug, Clone)]
pub struct Track {
    pub name: String,
    pub description: String,
    /// Tape width, m.
    pub line_width: f64,
    /// The closed main loop the robot must follow.
    pub main: Polyline,
    pub branches: Vec<Branch>,
    /// Start pose on the main loop (also the goal).
    pub start: Pose,
    /// Arc lengths on the main loop where a branch meets or crosses it, m (sorted).
    pub junction_s: Vec<f64>,
}
