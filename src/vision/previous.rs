//! The previous frame's line on the floor, carried into the current robot frame by odometry:
//! the heading rule's memory of which tape was the line (`vision.track_weight`, see
//! [`super::junction`]).
//!
//! Where a fork has come close to the camera, the line below the split is a V of both tapes
//! merged, whose centre and heading lie between them, and a branch can lie nearer the image
//! centre than the line (leaving a corner the robot still turns, so the line lies toward the
//! corner's outside). The frames before, with the split higher up and a clean line below it,
//! chose well; 100 ms later the robot has moved a few centimetres, so the line is where that
//! frame's line was, moved by the odometry.

use super::span::Trace;
use crate::track::polyline::segment_distance;

/// A traced row wider than this many times the trace's median width holds more than the line.
const ONE_TAPE_WIDTH: f64 = 1.5;

/// The previous frames' traced centre points on the floor (m, robot frame: x forward, y
/// left), the most recent last: up to `depth` frames ([`PreviousLine::with_depth`]).
#[derive(Debug, Clone)]
pub struct PreviousLine {
    lines: Vec<Vec<[f64; 2]>>,
    depth: usize,
}

impl PreviousLine {
    /// A memory of the last `depth` frames' lines (at least 1).
    pub fn with_depth(depth: usize) -> Self {
        Self {
            lines: Vec::new(),
            depth: depth.max(1),
        }
    }

    /// Remember these floor points as the line of the latest frame (no points: that frame
    /// expects nothing).
    #[cfg(test)]
    pub fn remember(&mut self, floor: &[[f64; 2]]) {
        self.push_line().extend_from_slice(floor);
    }

    /// A new, empty latest line (the oldest dropped beyond `depth`).
    fn push_line(&mut self) -> &mut Vec<[f64; 2]> {
        let mut line = if self.lines.len() >= self.depth {
            self.lines.remove(0)
        } else {
            Vec::new()
        };
        line.clear();
        self.lines.push(line);
        self.lines.last_mut().unwrap()
    }

    /// Remember the rows of `trace` where the line was seen as one tape: not bridged across a
    /// junction, and at most [`ONE_TAPE_WIDTH`] times the trace's median width (a crossing
    /// band under the camera, or both tapes of a fork, is no part of the line to follow);
    /// `floor` maps an image point (px) to the floor (robot frame, m).
    pub fn remember_trace(&mut self, trace: &Trace, floor: impl Fn(f64, f64) -> Option<[f64; 2]>) {
        let points = self.push_line();
        let mut widths: Vec<f64> = trace.spans.iter().map(|s| s.width()).collect();
        if widths.is_empty() {
            return;
        }
        widths.sort_by(f64::total_cmp);
        let limit = ONE_TAPE_WIDTH * widths[widths.len() / 2];
        points.extend(
            trace
                .spans
                .iter()
                .filter(|s| !s.fitted && s.width() <= limit)
                .filter_map(|s| floor(s.centre() + 0.5, s.row as f64 + 0.5)),
        );
    }

    pub fn clear(&mut self) {
        self.lines.clear();
    }

    /// The latest frame's remembered points (m, robot frame), nearest the camera first.
    pub fn points(&self) -> &[[f64; 2]] {
        self.lines.last().map_or(&[], |l| l.as_slice())
    }

    /// Carry the remembered points into the robot frame after driving `dt` s at forward speed
    /// `v` (m/s) and yaw rate `w` (rad/s): a chord of the arc driven, then the turn.
    pub fn advance(&mut self, v: f64, w: f64, dt: f64) {
        let turn = w * dt;
        if !(v.is_finite() && turn.is_finite() && dt > 0.0) {
            self.lines.clear();
            return;
        }
        let chord = if turn.abs() > 1e-9 {
            2.0 * v / w * (turn / 2.0).sin()
        } else {
            v * dt
        };
        let (tx, ty) = (chord * (turn / 2.0).cos(), chord * (turn / 2.0).sin());
        let (s, c) = turn.sin_cos();
        for p in self.lines.iter_mut().flatten() {
            let (dx, dy) = (p[0] - tx, p[1] - ty);
            *p = [c * dx + s * dy, -s * dx + c * dy];
        }
    }

    /// Distance (m) from `p` (robot frame, m) to the remembered line (its polyline) and the
    /// line's heading there (rad, > 0 left: the chord over [`HEADING_SPAN`] points each side,
    /// as one row's centre is quantised to half a pixel); `None` with fewer than two points.
    ///
    /// With several frames remembered, the answer is the median frame's (by distance; of
    /// two, the farther): one frame that traced a branch or a crossing band does not make
    /// the next frame follow it, as long as the frames before it saw the line.
    pub fn nearest(&self, p: (f64, f64)) -> Option<(f64, f64)> {
        let mut near: Vec<(f64, f64)> =
            self.lines.iter().filter_map(|l| nearest_on(l, p)).collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        near.get(near.len() / 2).copied()
    }
}

/// Distance (m) from `p` to the polyline `pts` and its heading there (rad), as
/// [`PreviousLine::nearest`] for one frame.
fn nearest_on(pts: &[[f64; 2]], p: (f64, f64)) -> Option<(f64, f64)> {
    let (i, d) = pts
        .windows(2)
        .enumerate()
        .map(|(i, w)| (i, segment_distance(w[0], w[1], [p.0, p.1])))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let (a, b) = (
        pts[i.saturating_sub(HEADING_SPAN)],
        pts[(i + 1 + HEADING_SPAN).min(pts.len() - 1)],
    );
    Some((d, (b[1] - a[1]).atan2(b[0] - a[0])))
}

/// Points each side of the nearest segment the previous line's heading is taken over.
const HEADING_SPAN: usize = 4;

#[cfg(test)]
mod tests {
    use super::*;

    fn dist(line: &PreviousLine, p: (f64, f64)) -> Option<f64> {
        line.nearest(p).map(|(d, _)| d)
    }

    #[test]
    fn a_straight_line_ahead_moves_back_as_the_robot_drives_on() {
        let mut p = PreviousLine::with_depth(1);
        assert_eq!(dist(&p, (0.5, 0.0)), None, "nothing remembered");
        // A line 0.1 m to the left, from 0.4 to 1.0 m ahead.
        let line: Vec<[f64; 2]> = (0..=6).map(|i| [0.4 + 0.1 * i as f64, 0.1]).collect();
        p.remember(&line);
        assert!((dist(&p, (0.7, 0.0)).unwrap() - 0.1).abs() < 1e-12);
        // Straight on for 0.1 s at 0.3 m/s: the line starts 0.03 m nearer.
        p.advance(0.3, 0.0, 0.1);
        assert!((dist(&p, (0.37, 0.1)).unwrap()).abs() < 1e-12);
        assert!((dist(&p, (0.34, 0.1)).unwrap() - 0.03).abs() < 1e-12);
        p.remember(&[]);
        assert_eq!(dist(&p, (0.5, 0.0)), None, "a lost line expects nothing");
    }

    #[test]
    fn turning_left_moves_a_point_ahead_to_the_right() {
        let mut p = PreviousLine::with_depth(1);
        p.remember(&[[1.0, 0.0], [1.0, 0.0]]);
        assert_eq!(p.nearest((1.0, 0.0)).map(|n| n.0), Some(0.0));
        // On the spot, 0.1 rad left: the point ahead now lies 0.1 rad to the right.
        p.advance(0.0, 1.0, 0.1);
        let (s, c) = (-0.1f64).sin_cos();
        assert!(dist(&p, (c, s)).unwrap() < 1e-12);
        // An arc of R = 1 m for a quarter turn ends at (1, 1) heading left: a point
        // remembered at (1, 1) ... is now on the robot.
        let mut q = PreviousLine::with_depth(1);
        q.remember(&[[1.0, 1.0], [1.0, 2.0]]);
        q.advance(1.0, 1.0, std::f64::consts::FRAC_PI_2);
        assert!(dist(&q, (0.0, 0.0)).unwrap() < 1e-9);
        // The line ran to the left (+y); the robot now heads that way: it runs ahead.
        let (_, heading) = q.nearest((0.5, 0.0)).unwrap();
        assert!(heading.abs() < 1e-9);
        p.advance(f64::NAN, 0.0, 0.1);
        assert_eq!(dist(&p, (0.0, 0.0)), None, "bad odometry forgets the line");
    }

    #[test]
    fn one_frame_on_a_crossing_band_does_not_move_the_median_of_five() {
        let along =
            |y: f64| -> Vec<[f64; 2]> { (0..=6).map(|i| [0.4 + 0.1 * i as f64, y]).collect() };
        // A band crossing at 35 deg through (0.4, 0).
        let band: Vec<[f64; 2]> = (0..=6)
            .map(|i| {
                let t = 0.1 * i as f64;
                [
                    0.4 + t * 35f64.to_radians().cos(),
                    t * 35f64.to_radians().sin(),
                ]
            })
            .collect();
        let mut p = PreviousLine::with_depth(5);
        for _ in 0..3 {
            p.remember(&along(0.0));
        }
        p.remember(&band);
        // Three frames saw the line, one the band: the line's point is on the memory, the
        // band's is not, and the heading there is the line's.
        let on_band = (
            0.4 + 0.5 * 35f64.to_radians().cos(),
            0.5 * 35f64.to_radians().sin(),
        );
        let (d_line, h_line) = p.nearest((0.9, 0.0)).unwrap();
        assert!(d_line < 1e-12 && h_line.abs() < 1e-12);
        assert!(p.nearest(on_band).unwrap().0 > 0.2);
        assert_eq!(
            p.points(),
            band.as_slice(),
            "the debug picture shows the latest"
        );
        // Beyond the depth the oldest frames go: five frames of the band are the band.
        for _ in 0..5 {
            p.remember(&band);
        }
        assert!(p.nearest(on_band).unwrap().0 < 1e-12);
        // With only one frame kept (depth 1), the band frame alone decides.
        let mut one = PreviousLine::with_depth(1);
        one.remember(&along(0.0));
        one.remember(&band);
        assert!(one.nearest(on_band).unwrap().0 < 1e-12);
    }
}
