//! Pinhole camera calibration: intrinsics and the mount on the robot (extrinsics).
//!
//! Frames: robot x forward, y left, z up (m); camera looks along its optical axis, image u to
//! the right and v down (px, pixel centres at +0.5). The floor is z = 0. This type is what the
//! vision pipeline gets from the camera; it carries no simulator state, so a real robot's
//! calibration can be loaded from TOML (`CameraConfig`) the same way.

use crate::config::CameraConfig;

/// Intrinsics + extrinsics of the front camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Image size, px.
    pub width: u32,
    pub height: u32,
    /// Focal lengths, px.
    pub fx: f64,
    pub fy: f64,
    /// Principal point, px.
    pub cx: f64,
    pub cy: f64,
    /// Camera centre in the robot frame, m (x forward, y left, z up).
    pub pos: [f64; 3],
    /// Optical axis, right and down unit vectors in the robot frame.
    pub axis: [f64; 3],
    pub right: [f64; 3],
    pub down: [f64; 3],
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Calibration {
    /// Calibration of the configured camera.
    pub fn from_config(c: &CameraConfig) -> Self {
        let f = (c.width as f64 / 2.0) / (c.hfov_deg.to_radians() / 2.0).tan();
        let (fx, fy, cx, cy) = match &c.intrinsics {
            Some(k) => k.in_frame(c.width, c.height),
            None => (f, f, c.width as f64 / 2.0, c.height as f64 / 2.0),
        };
        let (sp, cp) = c.pitch_deg.to_radians().sin_cos();
        Self {
            width: c.width,
            height: c.height,
            fx,
            fy,
            cx,
            cy,
            pos: [c.mount_forward, c.mount_left, c.mount_height],
            axis: [cp, 0.0, -sp],
            right: [0.0, -1.0, 0.0],
            down: [-sp, 0.0, -cp],
        }
    }

    /// Project a floor point in the robot frame (m) to image coordinates (px);
    /// `None` behind the camera.
    pub fn project(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        let rel = [p[0] - self.pos[0], p[1] - self.pos[1], -self.pos[2]];
        let z = dot(rel, self.axis);
        if z <= 1e-6 {
            return None;
        }
        Some([
            self.cx + self.fx * dot(rel, self.right) / z,
            self.cy + self.fy * dot(rel, self.down) / z,
        ])
    }

    /// Ray direction (robot frame, not normalised) through image point (u, v) px.
    pub fn ray(&self, u: f64, v: f64) -> [f64; 3] {
        let a = (u - self.cx) / self.fx;
        let b = (v - self.cy) / self.fy;
        [
            self.axis[0] + a * self.right[0] + b * self.down[0],
            self.axis[1] + a * self.right[1] + b * self.down[1],
            self.axis[2] + a * self.right[2] + b * self.down[2],
        ]
    }

    /// Floor point (robot frame, m) seen at image point (u, v); `None` at or above the horizon.
    pub fn unproject(&self, u: f64, v: f64) -> Option<[f64; 2]> {
        let d = self.ray(u, v);
        if d[2] >= -1e-9 {
            return None;
        }
        let t = -self.pos[2] / d[2];
        Some([self.pos[0] + t * d[0], self.pos[1] + t * d[1]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calibrated_intrinsics_map_through_padding_and_scaling() {
        // A 640x480 calibration equal to the ideal 70-degree pinhole of the padded frame:
        // the padded frame is 853x480 (pad 106 px left), so fx = 426.5 / tan(35 deg). The
        // padded width rounds to whole pixels: equal to 0.1 % and 0.1 px.
        let ideal = Calibration::from_config(&CameraConfig::default());
        let f = 426.5 / 35f64.to_radians().tan();
        let c = CameraConfig {
            intrinsics: Some(crate::config::Intrinsics {
                fx: f,
                fy: f,
                cx: 320.0,
                cy: 240.0,
                width: 640,
                height: 480,
            }),
            ..CameraConfig::default()
        };
        let cal = Calibration::from_config(&c);
        assert!((cal.fx / ideal.fx - 1.0).abs() < 1e-3 && (cal.fy / ideal.fy - 1.0).abs() < 1e-3);
        assert!((cal.cx - ideal.cx).abs() < 0.1, "{} {}", cal.cx, ideal.cx);
        assert!((cal.cy - ideal.cy).abs() < 0.1, "{} {}", cal.cy, ideal.cy);
        // A wider-than-16:9 calibration is padded at the top: its principal point moves down.
        let wide = crate::config::Intrinsics {
            fx: 500.0,
            fy: 500.0,
            cx: 500.0,
            cy: 200.0,
            width: 1000,
            height: 400,
        };
        let (_, _, cx, cy) = wide.in_frame(128, 72);
        assert!(
            (cx - 64.0).abs() < 1e-9 && (cy - (200.0 + 163.0) * 72.0 / 563.0).abs() < 1e-9,
            "{cx} {cy}"
        );
    }

    #[test]
    fn project_inverts_unproject() {
        let cal = Calibration::from_config(&CameraConfig::default());
        for (u, v) in [(0.5, 0.5), (64.0, 36.0), (127.5, 71.5), (10.0, 60.0)] {
            let p = cal.unproject(u, v).unwrap();
            let q = cal.project(p).unwrap();
            assert!((q[0] - u).abs() < 1e-9 && (q[1] - v).abs() < 1e-9, "{q:?}");
        }
    }

    #[test]
    fn image_centre_looks_ahead_and_right_is_negative_y() {
        let cal = Calibration::from_config(&CameraConfig::default());
        let c = cal.unproject(64.0, 36.0).unwrap();
        let expect = 0.22 + 0.30 / 35f64.to_radians().tan();
        assert!((c[0] - expect).abs() < 1e-9 && c[1].abs() < 1e-12);
        let r = cal.unproject(120.0, 36.0).unwrap();
        assert!(r[1] < 0.0);
        // Bottom rows are nearer than top rows.
        assert!(cal.unproject(64.0, 71.5).unwrap()[0] < cal.unproject(64.0, 0.5).unwrap()[0]);
    }
}
