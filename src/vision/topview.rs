//! Top view: inverse perspective mapping of the frame onto the floor, and the centreline
//! curvature measured there.
//!
//! The top view is `size` x `size` px covering the floor from `topview_near` to `topview_far`
//! metres ahead of the robot centre, centred laterally, with square cells of
//! (far - near) / size metres (1.25 cm with the defaults; 0.9 m x 0.9 m). Row 0 is the far edge,
//! column 0 the left edge. The map from top-view pixels to source pixels (bilinear) is built
//! once from the calibration; floor outside the camera's view reads as floor (255).

use super::polyfit::{Poly, circle_curvature, fit};
use super::span::Trace;
use crate::camera::Calibration;
use crate::config::{CurvatureFit, VisionConfig};
use multiversion::multiversion;

/// Precomputed inverse perspective map.
#[derive(Debug, Clone)]
pub struct TopView {
    pub size: usize,
    /// Metres per top-view pixel.
    pub res: f64,
    /// Floor distance ahead of the robot centre at the far edge, m.
    pub far: f64,
    /// Per top-view pixel: source index of the top-left neighbour and 4 weights (x256);
    /// index u32::MAX = outside the camera view.
    taps: Vec<(u32, [u16; 4])>,
    src_width: usize,
}

impl TopView {
    pub fn new(calib: &Calibration, cfg: &VisionConfig) -> Self {
        let size = cfg.topview_size as usize;
        let res = (cfg.topview_far - cfg.topview_near) / size as f64;
        let (w, h) = (calib.width as usize, calib.height as usize);
        let mut taps = Vec::with_capacity(size * size);
        for j in 0..size {
            for i in 0..size {
                let (x, y) =
                    Self::floor_of(size, res, cfg.topview_far, i as f64 + 0.5, j as f64 + 0.5);
                let tap = calib.project([x, y]).and_then(|[u, v]| {
                    // Pixel centres are at +0.5.
                    let (fu, fv) = (u - 0.5, v - 0.5);
                    if fu < 0.0 || fv < 0.0 || fu > (w - 1) as f64 || fv > (h - 1) as f64 {
                        return None;
                    }
                    let (u0, v0) = (
                        (fu.floor() as usize).min(w - 2),
                        (fv.floor() as usize).min(h - 2),
                    );
                    let (a, b) = (fu - u0 as f64, fv - v0 as f64);
                    let q = |x: f64| (x * 256.0).round() as u16;
                    Some((
                        (v0 * w + u0) as u32,
                        [
                            q((1.0 - a) * (1.0 - b)),
                            q(a * (1.0 - b)),
                            q((1.0 - a) * b),
                            q(a * b),
                        ],
                    ))
                });
                taps.push(tap.unwrap_or((u32::MAX, [0; 4])));
            }
        }
        Self {
            size,
            res,
            far: cfg.topview_far,
            taps,
            src_width: w,
        }
    }

    /// Floor point (robot frame: x forward, y left, m) at top-view coordinates (u, v).
    fn floor_of(size: usize, res: f64, far: f64, u: f64, v: f64) -> (f64, f64) {
        (far - v * res, (size as f64 / 2.0 - u) * res)
    }

    /// Column (px) where the floor polyline `pts` (robot frame, m, in order of distance
    /// ahead) crosses top-view row `row`, by linear interpolation; `None` if it does not reach
    /// that row's distance.
    pub fn column_of(&self, pts: &[[f64; 2]], row: usize) -> Option<f64> {
        let x = self.far - (row as f64 + 0.5) * self.res;
        let lateral = lateral_at(pts, x)?;
        Some(self.size as f64 / 2.0 - lateral / self.res - 0.5)
    }

    /// Floor point of a top-view pixel position (px, pixel centres at +0.5).
    pub fn floor_point(&self, u: f64, v: f64) -> (f64, f64) {
        Self::floor_of(self.size, self.res, self.far, u, v)
    }

    /// Warp a grey source frame into the top view.
    pub fn warp(&self, grey: &[u8], out: &mut Vec<u8>) {
        warp(&self.taps, self.src_width, grey, out);
    }

    /// Fit the centreline y(x) of a top-view trace (robot frame, m) and return its signed
    /// curvature (> 0 turning left, 1/m) at the nearest traced point, with the fit: the
    /// parabola's (`Quadratic`) or the least-squares circle's (`Circle`; the parabola is still
    /// returned, for the debug picture).
    pub fn curvature(&self, trace: &Trace, how: CurvatureFit) -> Option<(f64, Poly)> {
        if trace.spans.len() < 6 {
            return None;
        }
        let (xs, ys): (Vec<f64>, Vec<f64>) = trace
            .spans
            .iter()
            .map(|s| self.floor_point(s.centre() + 0.5, s.row as f64 + 0.5))
            .unzip();
        let poly = fit(&xs, &ys, 2)?;
        let x0 = xs[0];
        let c = match how {
            CurvatureFit::Quadratic => poly.curvature(x0),
            CurvatureFit::Circle => circle_curvature(&xs, &ys).unwrap_or(0.0),
        };
        Some((c, poly))
    }
}

/// Bilinear warp through `taps` (see [`TopView`]) of a grey frame `w` px wide.
#[multiversion(targets("x86_64+avx2", "x86_64+sse4.2"))]
fn warp(taps: &[(u32, [u16; 4])], w: usize, grey: &[u8], out: &mut Vec<u8>) {
    out.clear();
    out.resize(taps.len(), 255);
    for (o, &(idx, wt)) in out.iter_mut().zip(taps) {
        if idx == u32::MAX {
            continue;
        }
        let i = idx as usize;
        let s = grey[i] as u32 * wt[0] as u32
            + grey[i + 1] as u32 * wt[1] as u32
            + grey[i + w] as u32 * wt[2] as u32
            + grey[i + w + 1] as u32 * wt[3] as u32;
        *o = ((s + 128) >> 8).min(255) as u8;
    }
}

/// Lateral position (m) of the floor polyline `pts` at distance `x` ahead, by linear
/// interpolation on the first segment that spans `x`.
fn lateral_at(pts: &[[f64; 2]], x: f64) -> Option<f64> {
    pts.windows(2).find_map(|p| {
        let ([x0, y0], [x1, y1]) = (p[0], p[1]);
        let (lo, hi) = (x0.min(x1), x0.max(x1));
        if x < lo || x > hi || hi - lo < 1e-9 {
            return None;
        }
        Some(y0 + (y1 - y0) * (x - x0) / (x1 - x0))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::CameraConfig;

    #[test]
    fn top_view_centre_column_maps_to_the_straight_ahead_floor() {
        let cal = Calibration::from_config(&CameraConfig::default());
        let tv = TopView::new(&cal, &VisionConfig::default());
        let (x, y) = tv.floor_point(36.0, 36.0);
        assert!((x - 0.9).abs() < 1e-9 && y.abs() < 1e-9);
        // A source image dark in its centre column is dark in the top view's centre column.
        let mut grey = vec![255u8; 128 * 72];
        for v in 0..72 {
            grey[v * 128 + 63] = 0;
            grey[v * 128 + 64] = 0;
        }
        let mut out = Vec::new();
        tv.warp(&grey, &mut out);
        assert!(out[36 * 72 + 35] < 128 || out[36 * 72 + 36] < 128);
        assert!(out[36 * 72 + 10] == 255);
    }

    #[test]
    fn polylines_interpolate() {
        let pts = [[0.4, 0.0], [0.6, 0.1], [0.8, 0.1]];
        assert!((lateral_at(&pts, 0.5).unwrap() - 0.05).abs() < 1e-12);
        assert_eq!(lateral_at(&pts, 0.9), None);
    }
}
