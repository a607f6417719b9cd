//! Tracks: the tape on the floor, loaded from `paths/*.toml` (metres).
//!
//! A track is a closed main loop (start = goal) plus open branches (forks and crossings).
//! This module owns the file format, the sampled geometry and the ground-truth queries
//! (closest point, lateral offset, heading, progress along the main loop). It does not render
//! and it is never read by the vision pipeline.

pub mod build;
pub mod polyline;
pub mod spec;

pub use polyline::{P2, Polyline, Projection};
pub use spec::PathError;

use std::path::Path;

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

/// The paths shipped with sacpid, compiled into the binary.
pub const SHIPPED: &[(&str, &str)] = &[
    ("path1", include_str!("../../paths/path1.toml")),
    ("path2", include_str!("../../paths/path2.toml")),
    ("path3", include_str!("../../paths/path3.toml")),
    ("path4", include_str!("../../paths/path4.toml")),
    ("test", include_str!("../../paths/test.toml")),
];

/// Names of the shipped paths.
pub fn shipped_names() -> Vec<&'static str> {
    SHIPPED.iter().map(|(n, _)| *n).collect()
}

impl Track {
    /// Parse and build a track from TOML text.
    pub fn from_toml(text: &str, file: &str, fallback_name: &str) -> Result<Self, PathError> {
        let spec = spec::PathSpec::parse(text, file)?;
        build::build(&spec, file, fallback_name)
    }

    /// `--path` semantics: a shipped name (`path4`) or a path to a TOML file.
    pub fn load(name_or_file: &str) -> Result<Self, PathError> {
        if let Some((name, text)) = SHIPPED.iter().find(|(n, _)| *n == name_or_file) {
            return Self::from_toml(text, &format!("paths/{name}.toml"), name);
        }
        let p = Path::new(name_or_file);
        let looks_like_file = name_or_file.ends_with(".toml") || name_or_file.contains('/');
        if !looks_like_file && !p.is_file() {
            return Err(PathError::UnknownName {
                name: name_or_file.to_string(),
                known: shipped_names().join(", "),
            });
        }
        let text = std::fs::read_to_string(p).map_err(|source| PathError::Io {
            file: name_or_file.to_string(),
            source,
        })?;
        let stem = p
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("custom")
            .to_string();
        Self::from_toml(&text, name_or_file, &stem)
    }

    /// Pose on the main loop at arc length `s`, displaced `offset` m to the left and rotated
    /// `heading_err` rad from the loop tangent.
    pub fn pose_at(&self, s: f64, offset: f64, heading_err: f64) -> Pose {
        let p = self.main.point_at(s);
        let h = self.main.heading_at(s);
        Pose {
            x: p[0] - offset * h.sin(),
            y: p[1] + offset * h.cos(),
            theta: h + heading_err,
        }
    }

    /// Arc length of the start pose on the main loop, m.
    pub fn start_s(&self) -> f64 {
        self.main.project([self.start.x, self.start.y]).s
    }

    /// Arc lengths on the main loop where a branch meets or crosses it, m (sorted).
    pub fn junctions(&self) -> &[f64] {
        &self.junction_s
    }

    /// Compute the junctions (done once when the track is built).
    pub(crate) fn find_junctions(&self) -> Vec<f64> {
        let mut out = Vec::new();
        let reach = self.line_width;
        for b in &self.branches {
            let mut inside = false;
            for p in &b.line.pts {
                let pr = self.main.project(*p);
                let near = pr.dist < reach;
                if near && !inside {
                    out.push(pr.s);
                }
                inside = near;
            }
        }
        out.sort_by(|a, b| a.partial_cmp(b).unwrap());
        out
    }

    /// Axis-aligned bounds of all tape, m: (min, max).
    pub fn bounds(&self) -> (P2, P2) {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let all = self
            .main
            .pts
            .iter()
            .chain(self.branches.iter().flat_map(|b| b.line.pts.iter()));
        for p in all {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_path_builds_and_is_a_15_to_40_m_loop() {
        for name in shipped_names() {
            let t = Track::load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(
                (15.0..=40.0).contains(&t.main.length),
                "{name}: {}",
                t.main.length
            );
            let s0 = t.start_s();
            assert!(
                s0 < 0.02 || s0 > t.main.length - 0.02,
                "{name}: start at s={s0}"
            );
        }
    }

    #[test]
    fn path4_has_many_forks_and_a_tight_turn() {
        let t = Track::load("path4").unwrap();
        assert!(t.branches.len() >= 5);
        assert!(t.main.min_radius() <= 0.62, "{}", t.main.min_radius());
        assert!(t.junctions().len() >= 5, "{:?}", t.junctions());
    }

    #[test]
    fn unknown_name_lists_the_known_ones() {
        let msg = Track::load("path9").unwrap_err().to_string();
        assert!(msg.contains("path9") && msg.contains("path4") && msg.contains("test"));
    }

    #[test]
    fn open_loop_is_rejected() {
        let text = "line_width = 0.03\n[start]\nx = 0.0\ny = 0.0\nheading = 0.0\n\
                    [[main]]\nkind = \"line\"\nlength = 3.0\n";
        let msg = Track::from_toml(text, "open.toml", "open")
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("does not close") && msg.contains("open.toml"),
            "{msg}"
        );
    }

    #[test]
    fn pose_at_offset_is_left_of_the_loop() {
        let t = Track::load("path1").unwrap();
        let p = t.pose_at(1.0, 0.05, 0.0);
        let pr = t.main.project([p.x, p.y]);
        assert!((pr.offset - 0.05).abs() < 1e-3);
        assert!((pr.s - 1.0).abs() < 1e-2);
    }
}
