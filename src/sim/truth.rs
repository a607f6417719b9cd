//! Ground truth for judging the vision pipeline: where the main loop's centreline really
//! crosses an image row, and the loop's curvature ahead. Used by `vision-eval` and tests only;
//! the pipeline itself never calls this.

use crate::camera::Calibration;
use crate::track::{Pose, Track};

/// Main-loop centreline point `p` (world, m) in the robot frame of `pose`.
fn to_robot(pose: &Pose, p: [f64; 2]) -> [f64; 2] {
    let (s, c) = pose.theta.sin_cos();
    let (dx, dy) = (p[0] - pose.x, p[1] - pose.y);
    [c * dx + s * dy, -s * dx + c * dy]
}

/// Normalised x (as in the state) where the main loop crosses image row `row` (pixel centre
/// row + 0.5), following the loop forward from the robot's arc length `s` for up to 3 m.
/// None if the loop does not cross that row inside the image.
pub fn x_at_row(
    track: &Track,
    pose: &Pose,
    s: f64,
    calib: &Calibration,
    row: usize,
) -> Option<f64> {
    let v_row = row as f64 + 0.5;
    let step = 0.005;
    let mut prev: Option<[f64; 2]> = None;
    let mut k = 0.0;
    while k <= 3.0 {
        let p = to_robot(pose, track.main.point_at(s + k));
        let uv = calib.project(p);
        if let (Some(a), Some(b)) = (prev, uv)
            && (a[1] - v_row) * (b[1] - v_row) <= 0.0
            && (a[1] - b[1]).abs() > 1e-12
        {
            let t = (v_row - a[1]) / (b[1] - a[1]);
            let u = a[0] + t * (b[0] - a[0]);
            let w = calib.width as f64;
            if (0.0..w).contains(&u) {
                return Some((u - w / 2.0) / (w / 2.0));
            }
        }
        prev = uv;
        k += step;
    }
    None
}

/// Mean signed curvature of the main loop over [s + near, s + far], 1/m.
pub fn curvature_ahead(track: &Track, s: f64, near: f64, far: f64) -> f64 {
    track.main.mean_curvature(s + near, s + far)
}

/// The main loop's vertex curvatures (1/m) over [s + near, s + far].
fn vertex_curvatures(track: &Track, s: f64, near: f64, far: f64) -> impl Iterator<Item = f64> {
    let m = &track.main;
    let (i0, i1) = (m.index_at(s + near), m.index_at(s + far));
    let n = m.pts.len();
    let count = (i1 + n - i0) % n;
    (0..=count).map(move |d| m.curvature[(i0 + d) % n])
}

/// Whether the main loop over [s + near, s + far] is one curve: every vertex curvature has
/// the sign of the mean and |mean| > `min_k` (1/m). Transitions (S-bends, curve entries) are
/// not curves in this sense.
pub fn is_curve(track: &Track, s: f64, near: f64, far: f64, min_k: f64) -> bool {
    let k = curvature_ahead(track, s, near, far);
    k.abs() > min_k && vertex_curvatures(track, s, near, far).all(|c| c * k.signum() > 0.0)
}

/// Whether the main loop over [s + near, s + far] is straight: every vertex curvature is
/// below `max_k` (1/m) in magnitude.
pub fn is_straight(track: &Track, s: f64, near: f64, far: f64, max_k: f64) -> bool {
    vertex_curvatures(track, s, near, far).all(|c| c.abs() < max_k)
}

/// Arc length of the nearest junction (fork or crossing) ahead of `s` within `range` m.
pub fn junction_ahead(track: &Track, s: f64, range: f64) -> Option<f64> {
    let l = track.main.length;
    track
        .junctions()
        .iter()
        .map(|j| (j - s).rem_euclid(l))
        .filter(|d| *d <= range)
        .min_by(|a, b| a.partial_cmp(b).unwrap())
}
