//! The 13-dim state s_t the vision hands the controller (paper section 3.1).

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
