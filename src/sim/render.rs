//! Off-screen renderer of the front camera: the floor seen through the pinhole model.
//!
//! The tape is pre-rasterised once per track into an anti-aliased coverage map (5 mm cells).
//! For a camera with pitch only, every image row meets the floor on a straight line at one
//! depth, so a row is two floor points and a linear walk: each of the n x n supersamples of a
//! pixel costs one map lookup. Appearance randomisation (brightness, lighting gradient, floor
//! speckle, blur, sensor noise) is applied when enabled, from a caller-supplied seeded RNG.
//! The renderer reads ground truth (that is its job); the vision pipeline never sees it.

use super::appearance::{box_blur3, hash_noise, realistic};
use crate::camera::Calibration;
use crate::config::{CameraConfig, Randomize};
use crate::track::{P2, Pose, Track};
use image::RgbImage;
use rand::Rng;
use rand_distr::{Distribution, Normal};

/// Cell size of the coverage map, m.
const CELL: f64 = 0.005;
/// Margin of floor around the track bounds, m.
const MARGIN: f64 = 2.0;

/// Anti-aliased tape coverage on a regular grid (0 = floor, 255 = tape), row-major.
#[derive(Debug, Clone)]
pub struct FloorMap {
    origin: P2,
    inv_cell: f64,
    /// Size in cells.
    w: usize,
    h: usize,
    data: Vec<u8>,
    /// Coarse occupancy: one flag per 16 x 16 cells (8 cm), set where tape lies within one
    /// coarse cell (dilated), so a pixel whose samples start in an empty coarse cell is floor.
    coarse: Vec<bool>,
    cw: usize,
}

/// log2 of the coarse cell size in fine cells.
const COARSE_SHIFT: u32 = 4;

impl FloorMap {
    /// Rasterise every tape line of `track`.
    pub fn new(track: &Track) -> Self {
        let (lo, hi) = track.bounds();
        let origin = [lo[0] - MARGIN, lo[1] - MARGIN];
        let w = (((hi[0] - lo[0] + 2.0 * MARGIN) / CELL).ceil() as usize + 1).next_multiple_of(8);
        let h = (((hi[1] - lo[1] + 2.0 * MARGIN) / CELL).ceil() as usize + 1).next_multiple_of(8);
        let mut map = Self {
            origin,
            inv_cell: 1.0 / CELL,
            w,
            h,
            data: vec![0; w * h],
            coarse: Vec::new(),
            cw: 0,
        };
        let r = track.line_width / 2.0;
        let lines = std::iter::once(&track.main).chain(track.branches.iter().map(|b| &b.line));
        for line in lines {
            let n = line.pts.len();
            let segs = if line.closed { n } else { n - 1 };
            for i in 0..segs {
                map.stamp_capsule(line.pts[i], line.pts[(i + 1) % n], r);
            }
        }
        map.build_coarse();
        map
    }

    fn build_coarse(&mut self) {
        let (cw, ch) = ((self.w >> COARSE_SHIFT) + 1, (self.h >> COARSE_SHIFT) + 1);
        let mut occ = vec![false; cw * ch];
        for iy in 0..self.h {
            for ix in 0..self.w {
                if self.data[iy * self.w + ix] > 0 {
                    occ[(iy >> COARSE_SHIFT) * cw + (ix >> COARSE_SHIFT)] = true;
                }
            }
        }
        let mut dil = vec![false; cw * ch];
        for cy in 0..ch {
            for cx in 0..cw {
                if occ[cy * cw + cx] {
                    for y in cy.saturating_sub(1)..(cy + 2).min(ch) {
                        for x in cx.saturating_sub(1)..(cx + 2).min(cw) {
                            dil[y * cw + x] = true;
                        }
                    }
                }
            }
        }
        self.coarse = dil;
        self.cw = cw;
    }

    fn stamp_capsule(&mut self, a: P2, b: P2, r: f64) {
        let reach = r + CELL;
        let x0 =
            (((a[0].min(b[0]) - reach - self.origin[0]) * self.inv_cell).floor() as isize).max(0);
        let x1 = (((a[0].max(b[0]) + reach - self.origin[0]) * self.inv_cell).ceil() as isize)
            .min(self.w as isize - 1);
        let y0 =
            (((a[1].min(b[1]) - reach - self.origin[1]) * self.inv_cell).floor() as isize).max(0);
        let y1 = (((a[1].max(b[1]) + reach - self.origin[1]) * self.inv_cell).ceil() as isize)
            .min(self.h as isize - 1);
        let ab = [b[0] - a[0], b[1] - a[1]];
        let len2 = (ab[0] * ab[0] + ab[1] * ab[1]).max(1e-18);
        for iy in y0..=y1 {
            for ix in x0..=x1 {
                let p = [
                    self.origin[0] + (ix as f64 + 0.5) * CELL,
                    self.origin[1] + (iy as f64 + 0.5) * CELL,
                ];
                let ap = [p[0] - a[0], p[1] - a[1]];
                let t = ((ap[0] * ab[0] + ap[1] * ab[1]) / len2).clamp(0.0, 1.0);
                let d = (ap[0] - t * ab[0]).hypot(ap[1] - t * ab[1]);
                let cov = ((r - d) / CELL + 0.5).clamp(0.0, 1.0);
                let v = (cov * 255.0).round() as u8;
                let cell = &mut self.data[iy as usize * self.w + ix as usize];
                *cell = (*cell).max(v);
            }
        }
    }

    /// Add the coverage of `n` consecutive samples per entry of `acc`, walking from world
    /// point `p` by `step` per sample. Fixed-point (16.16 cells) walk: no float conversion or
    /// signed bounds test per sample.
    #[inline]
    pub fn accumulate_row(&self, p: P2, step: P2, n: usize, acc: &mut [u32]) {
        const ONE: f64 = 65536.0;
        let mut fx = ((p[0] - self.origin[0]) * self.inv_cell * ONE) as i64;
        let mut fy = ((p[1] - self.origin[1]) * self.inv_cell * ONE) as i64;
        let dx = (step[0] * self.inv_cell * ONE) as i64;
        let dy = (step[1] * self.inv_cell * ONE) as i64;
        let (w, h) = (self.w as u64, self.h as u64);
        let data = &self.data[..];
        let (cw, coarse) = (self.cw as u64, &self.coarse[..]);
        let sh = 16 + COARSE_SHIFT;
        for a in acc.iter_mut() {
            // Skip pixels whose samples start in floor-only coarse cells (the dilation covers
            // a pixel footprint of up to one coarse cell).
            let (cx, cy) = ((fx >> sh) as u64, (fy >> sh) as u64);
            if cx >= cw
                || (cy * cw + cx) as usize >= coarse.len()
                || !coarse[(cy * cw + cx) as usize]
            {
                fx += dx * n as i64;
                fy += dy * n as i64;
                continue;
            }
            let mut sum = 0u32;
            for _ in 0..n {
                let (ix, iy) = ((fx >> 16) as u64, (fy >> 16) as u64);
                if ix < w && iy < h {
                    sum += data[(iy * w + ix) as usize] as u32;
                }
                fx += dx;
                fy += dy;
            }
            *a += sum;
        }
    }

    /// Coverage at world point (x, y), 0..255 (0 outside the map).
    #[inline(always)]
    pub fn coverage(&self, x: f64, y: f64) -> u8 {
        let ix = ((x - self.origin[0]) * self.inv_cell) as isize;
        let iy = ((y - self.origin[1]) * self.inv_cell) as isize;
        if ix < 0 || iy < 0 || ix >= self.w as isize || iy >= self.h as isize {
            return 0;
        }
        self.data[iy as usize * self.w + ix as usize]
    }
}

/// Per-row floor walk, precomputed from the calibration (robot frame, m).
#[derive(Debug, Clone, Copy)]
struct RowRay {
    /// Floor point of the first sample in the row (None above the horizon).
    start: Option<P2>,
    /// Floor step per sample along the row.
    step: P2,
}

/// Renders frames of one camera over one track.
#[derive(Debug, Clone)]
pub struct Renderer {
    pub calib: Calibration,
    /// Shared by the renderers of one track seen through other cameras ([`Self::with_camera`]).
    floor: std::sync::Arc<FloorMap>,
    ss: usize,
    rows: Vec<RowRay>,
    floor_rgb: [f32; 3],
    tape_rgb: [f32; 3],
    /// Colour for every possible coverage sum of one pixel (0..=255 * ss^2).
    lut: Vec<[u8; 3]>,
    randomize: Randomize,
}

impl Renderer {
    pub fn new(track: &Track, cam: &CameraConfig) -> Self {
        Self::on_floor(std::sync::Arc::new(FloorMap::new(track)), cam)
    }

    /// The same track seen through another camera (the floor's tape map is shared).
    pub fn with_camera(&self, cam: &CameraConfig) -> Self {
        Self::on_floor(self.floor.clone(), cam)
    }

    fn on_floor(floor: std::sync::Arc<FloorMap>, cam: &CameraConfig) -> Self {
        let calib = Calibration::from_config(cam);
        let ss = cam.supersample as usize;
        let (w, h) = (calib.width as usize, calib.height as usize);
        let rows = (0..h * ss)
            .map(|r| {
                let v = (r as f64 + 0.5) / ss as f64;
                let u0 = 0.5 / ss as f64;
                let u1 = u0 + 1.0 / ss as f64;
                match (calib.unproject(u0, v), calib.unproject(u1, v)) {
                    (Some(a), Some(b)) => RowRay {
                        start: Some(a),
                        step: [b[0] - a[0], b[1] - a[1]],
                    },
                    _ => RowRay {
                        start: None,
                        step: [0.0, 0.0],
                    },
                }
            })
            .collect();
        let _ = w;
        let f = cam.floor_albedo as f32 * 255.0;
        let t = cam.tape_albedo as f32 * 255.0;
        let floor_rgb = [f, f * 0.98, f * 0.95];
        let tape_rgb = [t, t, t * 1.05];
        let lut = (0..=255 * ss * ss)
            .map(|a| {
                let k = a as f32 / (255 * ss * ss) as f32;
                [0, 1, 2].map(|c| {
                    (floor_rgb[c] + (tape_rgb[c] - floor_rgb[c]) * k).clamp(0.0, 255.0) as u8
                })
            })
            .collect();
        Self {
            lut,
            calib,
            floor,
            ss,
            rows,
            floor_rgb,
            tape_rgb,
            randomize: cam.randomize.clone(),
        }
    }

    /// A blank frame of the right size.
    pub fn blank(&self) -> RgbImage {
        RgbImage::new(self.calib.width, self.calib.height)
    }

    /// Render the view from robot pose `pose` into `out` (no randomisation).
    pub fn render_into(&self, pose: &Pose, out: &mut RgbImage) {
        self.render_core(pose, out, 0.0);
    }

    /// Render with the configured randomisation when it is enabled.
    pub fn render_random<R: Rng>(&self, pose: &Pose, out: &mut RgbImage, rng: &mut R) {
        if !self.randomize.enabled {
            return self.render_into(pose, out);
        }
        let rz = &self.randomize;
        self.render_core(pose, out, rz.floor_texture as f32);
        let b = 1.0 + rng.random_range(-rz.brightness..=rz.brightness);
        let gx = rng.random_range(-rz.gradient..=rz.gradient);
        let gy = rng.random_range(-rz.gradient..=rz.gradient);
        let blur = rng.random_bool(rz.blur_prob.clamp(0.0, 1.0));
        if blur {
            box_blur3(out);
        }
        let noise = Normal::new(0.0, rz.noise_std.max(1e-9)).expect("finite std");
        let (w, h) = (out.width() as f64, out.height() as f64);
        for (x, y, px) in out.enumerate_pixels_mut() {
            let gain = b
                * (1.0
                    + gx * ((x as f64 + 0.5) / w - 0.5) * 2.0
                    + gy * ((y as f64 + 0.5) / h - 0.5) * 2.0);
            for c in px.0.iter_mut() {
                let v = *c as f64 * gain + noise.sample(rng);
                *c = v.clamp(0.0, 255.0) as u8;
            }
        }
        if rz.realism > 0.0 && rng.random_bool(rz.realism.clamp(0.0, 1.0)) {
            realistic(out, rng);
        }
    }

    fn render_core(&self, pose: &Pose, out: &mut RgbImage, speckle: f32) {
        let (w, h) = (self.calib.width as usize, self.calib.height as usize);
        assert_eq!((out.width() as usize, out.height() as usize), (w, h));
        let (s, c) = pose.theta.sin_cos();
        let ss = self.ss;
        let inv = 1.0 / (ss * ss) as f32;
        let buf: &mut [u8] = out.as_mut();
        let mut acc = vec![0u32; w];
        let mut noise = vec![0f32; if speckle > 0.0 { w } else { 0 }];
        let wall = [200.0f32, 200.0, 205.0];
        for py in 0..h {
            acc.iter_mut().for_each(|a| *a = 0);
            noise.iter_mut().for_each(|a| *a = 0.0);
            let mut above_horizon = false;
            for sy in 0..ss {
                let row = self.rows[py * ss + sy];
                let Some(p0) = row.start else {
                    above_horizon = true;
                    continue;
                };
                // Robot frame -> world frame.
                let mut x = pose.x + c * p0[0] - s * p0[1];
                let mut y = pose.y + s * p0[0] + c * p0[1];
                let dx = c * row.step[0] - s * row.step[1];
                let dy = s * row.step[0] + c * row.step[1];
                if speckle > 0.0 {
                    // Speckle is fixed to the floor: a hash of the 2 cm floor cell.
                    for (a, nz) in acc.iter_mut().zip(noise.iter_mut()) {
                        for _ in 0..ss {
                            *a += self.floor.coverage(x, y) as u32;
                            let cell = ((x * 50.0).floor() as i64, (y * 50.0).floor() as i64);
                            *nz += hash_noise(
                                (cell.0 as u64).wrapping_mul(73_856_093) ^ (cell.1 as u64),
                            );
                            x += dx;
                            y += dy;
                        }
                    }
                } else {
                    self.floor.accumulate_row([x, y], [dx, dy], ss, &mut acc);
                }
            }
            let row_px = &mut buf[py * w * 3..(py + 1) * w * 3];
            for (i, (px, a)) in row_px.chunks_exact_mut(3).zip(acc.iter()).enumerate() {
                if above_horizon {
                    px.copy_from_slice(&[wall[0] as u8, wall[1] as u8, wall[2] as u8]);
                    continue;
                }
                if speckle <= 0.0 {
                    px.copy_from_slice(&self.lut[*a as usize]);
                    continue;
                }
                let t = *a as f32 * inv / 255.0;
                let mut f = self.floor_rgb;
                {
                    let n = noise[i] * inv * speckle * 255.0;
                    f = [f[0] + n, f[1] + n, f[2] + n];
                }
                for k in 0..3 {
                    px[k] = (f[k] + (self.tape_rgb[k] - f[k]) * t).clamp(0.0, 255.0) as u8;
                }
            }
        }
    }

    /// Convenience: render into a new image.
    pub fn render(&self, pose: &Pose) -> RgbImage {
        let mut img = self.blank();
        self.render_into(pose, &mut img);
        img
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::Track;

    fn grey(img: &RgbImage, u: f64, v: f64) -> u8 {
        let p = img.get_pixel(u as u32, v as u32).0;
        ((p[0] as u32 + p[1] as u32 + p[2] as u32) / 3) as u8
    }

    #[test]
    fn projected_tape_centre_points_are_dark() {
        let track = Track::load("path1").unwrap();
        let cam = CameraConfig::default();
        let r = Renderer::new(&track, &cam);
        let pose = track.pose_at(1.0, 0.02, 0.05);
        let img = r.render(&pose);
        let (s, c) = pose.theta.sin_cos();
        let mut checked = 0;
        for k in 0..200 {
            let p = track.main.point_at(1.0 + k as f64 * 0.01);
            let rel = [p[0] - pose.x, p[1] - pose.y];
            let local = [c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1]];
            if let Some([u, v]) = r.calib.project(local)
                && (1.0..127.0).contains(&u)
                && (1.0..71.0).contains(&v)
            {
                assert!(
                    grey(&img, u, v) < 100,
                    "tape centre at ({u:.1},{v:.1}) is light"
                );
                checked += 1;
            }
        }
        assert!(checked > 50, "only {checked} tape points in view");
    }

    #[test]
    fn frame_at_a_crossing_shows_both_lines() {
        let track = Track::load("path4").unwrap();
        let r = Renderer::new(&track, &CameraConfig::default());
        // The south crossing is at x = 2.5 on the bottom straight (start at x = 1).
        let pose = track.pose_at(0.8, 0.0, 0.0);
        let img = r.render(&pose);
        // Some row shows a dark run far wider than one tape: the crossing line.
        let widest = (0..72)
            .map(|v| {
                (0..128)
                    .filter(|&u| grey(&img, u as f64, v as f64) < 100)
                    .count()
            })
            .max()
            .unwrap();
        assert!(widest > 60, "widest dark run {widest}");
        // And the bottom row still shows the main line alone.
        let bottom = (0..128)
            .filter(|&u| grey(&img, u as f64, 71.0) < 100)
            .count();
        assert!((1..20).contains(&bottom), "bottom row dark count {bottom}");
    }

    #[test]
    fn frame_far_off_the_line_shows_no_tape() {
        let track = Track::load("path1").unwrap();
        let r = Renderer::new(&track, &CameraConfig::default());
        let pose = track.pose_at(3.0, -1.5, 0.0);
        let img = r.render(&pose);
        let dark = img.pixels().filter(|p| p.0[0] < 128).count();
        assert_eq!(dark, 0);
    }
}
