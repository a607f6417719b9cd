//! Tracks: the tape on the floor, loaded from `paths/*.toml` (metres).
//!
//! A track is a closed main loop (start = goal) plus open branches (forks and crossings).
//! This module owns the file format, the sampled geometry and the ground-truth queries
//! (closest point, lateral offset, heading, progress along the main loop). It does not render
//! and it is never read by the vision pipeline.

pub mod build;
pub mod model;
pub mod polyline;
pub mod registry;
pub mod spec;

pub use model::{Branch, Pose, Track};
pub use polyline::{P2, Polyline, Projection};
pub use registry::{
    GROUPS, SHIPPED, group_names, group_of, is_heldout, load_many, refuse_heldout, shipped_names,
};
pub use spec::PathError;

impl Track {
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

    /// The same tape driven the other way round: the main loop reversed, the start pose
    /// turned by 180 degrees (forks become merges; the renderer sees the same tape).
    pub fn reversed(&self) -> Track {
        let mut pts = self.main.pts.clone();
        pts.reverse();
        let mut t = Track {
            main: Polyline::from_points(&pts, true, build::SPACING),
            start: Pose {
                theta: polyline::wrap_angle(self.start.theta + std::f64::consts::PI),
                ..self.start
            },
            junction_s: Vec::new(),
            ..self.clone()
        };
        t.junction_s = t.find_junctions();
        t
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
    fn the_suite_has_8_train_and_5_heldout_paths_that_build() {
        assert!(group_names("suite/train").len() >= 8);
        assert!(group_names("suite/heldout").len() >= 5);
        for name in group_names("suite") {
            let t = Track::load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(t.name, name, "file name and name field agree");
            assert!(
                (9.0..=40.0).contains(&t.main.length),
                "{name}: {}",
                t.main.length
            );
            assert!((0.019..=0.05).contains(&t.line_width), "{name}");
        }
        // What the suite covers: hairpins, wide and narrow tape, a self-crossing loop.
        let all: Vec<Track> = load_many("suite").unwrap();
        assert!(all.iter().any(|t| t.main.min_radius() <= 0.46));
        // The tightest hairpin (R = 0.4 m, the lower end) is a training path.
        assert!(Track::load("hairpin_tight").unwrap().main.min_radius() <= 0.401);
        assert!(!is_heldout("hairpin_tight"));
        assert!(all.iter().any(|t| t.line_width >= 0.05));
        assert!(all.iter().any(|t| t.line_width <= 0.019));
        assert!(is_heldout("hairpin_s") && !is_heldout("hairpin_oval") && !is_heldout("path4"));
    }

    #[test]
    fn path_lists_take_names_groups_files_and_folders() {
        let names = |arg: &str| -> Vec<String> {
            load_many(arg)
                .unwrap()
                .into_iter()
                .map(|t| t.name)
                .collect()
        };
        assert_eq!(names("path1, path3"), ["path1", "path3"]);
        assert_eq!(names("paper").len(), 5);
        assert_eq!(names("suite/heldout/"), group_names("suite/heldout"));
        let dir = tempfile::tempdir().unwrap();
        for n in ["b", "a"] {
            std::fs::write(
                dir.path().join(format!("{n}.toml")),
                include_str!("../../paths/path1.toml").replace("\"path1\"", &format!("\"{n}\"")),
            )
            .unwrap();
        }
        let folder = dir.path().to_string_lossy().into_owned();
        assert_eq!(names(&format!("{folder},test")), ["a", "b", "test"]);
        let msg = load_many("path1,nope").unwrap_err().to_string();
        assert!(
            msg.contains("nope") && msg.contains("suite/heldout"),
            "{msg}"
        );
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
    fn a_reversed_track_runs_the_same_loop_the_other_way() {
        let t = Track::load("path4").unwrap();
        let r = t.reversed();
        assert!((r.main.length - t.main.length).abs() < 0.02);
        assert_eq!(r.junctions().len(), t.junctions().len());
        let (a, b) = (t.start_s(), r.start_s());
        let dh = polyline::wrap_angle(r.main.heading_at(b) - t.main.heading_at(a));
        assert!((dh.abs() - std::f64::consts::PI).abs() < 0.05, "{dh}");
        assert!((polyline::wrap_angle(r.start.theta - r.main.heading_at(b))).abs() < 0.05);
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
