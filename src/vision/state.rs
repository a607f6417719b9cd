//! The 13-dim state s_t the vision hands the controller (paper section 3.1), and what else
//! one frame produced.

use super::presence;
use super::span::Span;

/// State s_t = [x1, y1, ..., x5, y5, e_c, v_x, v_w] (paper section 3.1).
///
/// Contract, on every frame (property-tested on random and adversarial frames): x_d, y_d and
/// e_c lie in [-1, 1] and are finite; a centre point whose bridged boundary fit leaves the
/// image is clamped to the image edge (the line is then at the edge, not lost); a frame
/// with no tape gives `None`.
///
/// x_d, y_d: centre point d in image coordinates normalised to [-1, 1]: x = (u - W/2)/(W/2),
/// positive right of the image centre; y = (v - H/2)/(H/2), positive towards the bottom.
/// Point 1 is at the line's top row, 5 at its bottom row, 4 at 3/4 (x4 is the main error e_m).
/// e_c: (c_r - c_l) / `ec_scale`, clamped to [-1, 1]. v_x: forward speed, m/s. v_w: yaw rate,
/// rad/s (odometry).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct State(pub [f32; STATE_DIM]);

/// Entries of the state s_t (the paper's 13: five centre points, e_c, v_x, v_w).
pub const STATE_DIM: usize = 13;

impl State {
    pub fn x4(&self) -> f64 {
        self.0[6] as f64
    }
    pub fn ec(&self) -> f64 {
        self.0[10] as f64
    }
    /// Centre point d (1-based), normalised.
    pub fn point(&self, d: usize) -> (f64, f64) {
        (self.0[2 * (d - 1)] as f64, self.0[2 * (d - 1) + 1] as f64)
    }
}

/// Everything one frame produced (the state and the intermediate results for debugging).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Perception {
    /// None when the line is lost.
    pub state: Option<State>,
    /// Image row (px) of each centre point, 1..5.
    pub rows: [usize; 5],
    /// Line curvature from the top view, 1/m (None if the top view found no line).
    pub c_line: Option<f64>,
    /// Robot curvature w / v, 1/m.
    pub c_robot: f64,
    /// The line-presence measures of the traced region (None with `vision.presence` off or
    /// nothing traced); a rejected region leaves `state` None.
    pub presence: Option<presence::Verdict>,
}

/// The state from the traced `spans` (bottom row first) of an image of `size` (width,
/// height, px): five centre points (clamped to [-1, 1]), `ec` (clamped; 0 where not finite)
/// and the odometry `v`, `w`; `None` (line lost) with no trace or a non-finite point. Also
/// the rows of the five points.
pub(super) fn from_trace(
    spans: &[Span],
    size: (f64, f64),
    ec: f64,
    v: f64,
    w: f64,
) -> (Option<State>, [usize; 5]) {
    let (wd, ht) = size;
    if spans.is_empty() {
        return (None, [0; 5]);
    }
    let bottom = spans[0].row;
    let top = spans[spans.len() - 1].row;
    let mut s = [0f32; STATE_DIM];
    let mut rows = [0usize; 5];
    for d in 0..5 {
        // Point 1 at the top (min row), 5 at the bottom (max row).
        let row = top + ((bottom - top) as f64 * d as f64 / 4.0).round() as usize;
        let span = &spans[bottom - row];
        rows[d] = row;
        // A bridged span (fitted across a fork) can reach past the image edge: clamped,
        // so the state contract (every x_d, y_d in [-1, 1]) holds on any frame.
        let x = (span.centre() + 0.5 - wd / 2.0) / (wd / 2.0);
        s[2 * d] = x.clamp(-1.0, 1.0) as f32;
        s[2 * d + 1] = ((row as f64 + 0.5 - ht / 2.0) / (ht / 2.0)) as f32;
    }
    // NaN (a degenerate fit, or NaN odometry) would pass a clamp: e_c is then 0.
    s[10] = if ec.is_finite() {
        ec.clamp(-1.0, 1.0) as f32
    } else {
        0.0
    };
    if s[..10].iter().any(|v| !v.is_finite()) {
        return (None, rows);
    }
    s[11] = v as f32;
    s[12] = w as f32;
    (Some(State(s)), rows)
}
